// PNG encoding of the rendered figures: 8-bit RGB, zlib-deflated, one filter per row chosen by
// the minimum-sum-of-absolute-differences heuristic of the PNG specification (§12.8). Written
// here instead of calling OpenCV's imgcodecs, whose codec stack (GDAL, DICOM, HEIF, ...) would
// be loaded by every wmrid process, including the ones that never draw.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace wmrid::plot {

// `image` is CV_8UC3 in OpenCV's BGR order (what the renderer draws); the PNG stores RGB.
// Throws std::invalid_argument for any other type or an empty image, std::runtime_error if zlib
// fails.
std::vector<std::uint8_t> EncodePng(const cv::Mat& image);

}  // namespace wmrid::plot
