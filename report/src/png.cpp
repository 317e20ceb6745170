#include "wmrid/report/png.hpp"

#include <array>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include <zlib.h>

namespace wmrid::plot {
namespace {

void PutU32(std::vector<std::uint8_t>* out, std::uint32_t v) {
  out->push_back(static_cast<std::uint8_t>(v >> 24));
  out->push_back(static_cast<std::uint8_t>(v >> 16));
  out->push_back(static_cast<std::uint8_t>(v >> 8));
  out->push_back(static_cast<std::uint8_t>(v));
}

// A chunk: length, type, data, CRC-32 of type and data.
void PutChunk(std::vector<std::uint8_t>* out, const char (&type)[5], const std::uint8_t* data,
              std::size_t size) {
  PutU32(out, static_cast<std::uint32_t>(size));
  const std::size_t type_at = out->size();
  out->insert(out->end(), type, type + 4);
  if (size > 0) out->insert(out->end(), data, data + size);
  const uLong crc = crc32(0L, out->data() + type_at, static_cast<uInt>(size + 4));
  PutU32(out, static_cast<std::uint32_t>(crc));
}

// The Paeth predictor of the PNG specification (§9.4).
std::uint8_t Paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a);
  const int pb = std::abs(p - b);
  const int pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return static_cast<std::uint8_t>(a);
  if (pb <= pc) return static_cast<std::uint8_t>(b);
  return static_cast<std::uint8_t>(c);
}

// Filters one row (RGB bytes, `prior` the unfiltered previous row or zeros) with each of the
// five filter types and appends the one whose output has the least sum of absolute values
// (bytes read as signed), preceded by its type byte.
void FilterRow(const std::uint8_t* row, const std::uint8_t* prior, std::size_t n,
               std::vector<std::uint8_t>* scratch, std::vector<std::uint8_t>* out) {
  constexpr std::size_t kBpp = 3;
  scratch->resize(5 * n);
  std::array<long, 5> cost{};
  for (std::size_t i = 0; i < n; ++i) {
    const int x = row[i];
    const int a = i >= kBpp ? row[i - kBpp] : 0;
    const int b = prior[i];
    const int c = i >= kBpp ? prior[i - kBpp] : 0;
    const std::array<std::uint8_t, 5> f{
        static_cast<std::uint8_t>(x), static_cast<std::uint8_t>(x - a),
        static_cast<std::uint8_t>(x - b), static_cast<std::uint8_t>(x - (a + b) / 2),
        static_cast<std::uint8_t>(x - Paeth(a, b, c))};
    for (std::size_t k = 0; k < 5; ++k) {
      (*scratch)[k * n + i] = f[k];
      cost[k] += std::abs(static_cast<int>(static_cast<std::int8_t>(f[k])));
    }
  }
  std::size_t best = 0;
  for (std::size_t k = 1; k < 5; ++k) {
    if (cost[k] < cost[best]) best = k;
  }
  out->push_back(static_cast<std::uint8_t>(best));
  out->insert(out->end(), scratch->begin() + static_cast<long>(best * n),
              scratch->begin() + static_cast<long>((best + 1) * n));
}

}  // namespace

std::vector<std::uint8_t> EncodePng(const cv::Mat& image) {
  if (image.empty() || image.type() != CV_8UC3) {
    throw std::invalid_argument("EncodePng: expects a non-empty 8-bit, 3-channel (BGR) image");
  }
  const auto width = static_cast<std::size_t>(image.cols);
  const auto height = static_cast<std::size_t>(image.rows);
  const std::size_t stride = 3 * width;

  std::vector<std::uint8_t> filtered;
  filtered.reserve(height * (stride + 1));
  std::vector<std::uint8_t> rgb(stride), prior(stride, 0), scratch;
  for (std::size_t y = 0; y < height; ++y) {
    const std::uint8_t* bgr = image.ptr<std::uint8_t>(static_cast<int>(y));
    for (std::size_t x = 0; x < width; ++x) {
      rgb[3 * x] = bgr[3 * x + 2];
      rgb[3 * x + 1] = bgr[3 * x + 1];
      rgb[3 * x + 2] = bgr[3 * x];
    }
    FilterRow(rgb.data(), prior.data(), stride, &scratch, &filtered);
    prior.swap(rgb);
  }

  uLongf deflated_size = compressBound(static_cast<uLong>(filtered.size()));
  std::vector<std::uint8_t> deflated(deflated_size);
  const int rc = compress2(deflated.data(), &deflated_size, filtered.data(),
                           static_cast<uLong>(filtered.size()), 6);
  if (rc != Z_OK) {
    throw std::runtime_error("EncodePng: zlib compress2 failed (" + std::to_string(rc) + ")");
  }

  std::vector<std::uint8_t> png{0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<std::uint8_t> header;
  PutU32(&header, static_cast<std::uint32_t>(width));
  PutU32(&header, static_cast<std::uint32_t>(height));
  header.insert(header.end(), {8, 2, 0, 0, 0});  // 8 bits, truecolour, deflate, adaptive, no interlace
  PutChunk(&png, "IHDR", header.data(), header.size());
  PutChunk(&png, "IDAT", deflated.data(), deflated_size);
  PutChunk(&png, "IEND", nullptr, 0);
  return png;
}

}  // namespace wmrid::plot
