#include "wmrid/datasets/mcap.hpp"

#include <lz4frame.h>
#include <zstd.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <map>

#include "wmrid/datasets/error.hpp"

namespace wmrid {
namespace {

const std::string kMagic("\x89MCAP0\r\n", 8);
constexpr std::uint64_t kMaxUncompressed = 1ull << 30;  // a bound on one chunk's declared size

enum Op : std::uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
  kStatistics = 0x0B, kDataEnd = 0x0F
};

// A bounds-checked little-endian cursor over one record's content.
class Cursor {
 public:
  Cursor(const std::string& path, const char* data, std::size_t size, long long base)
      : path_(path), d_(data), n_(size), base_(base) {}
  std::uint64_t U(std::size_t bytes) {
    Need(bytes);
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(d_[pos_ + i])) << (8 * i);
    pos_ += bytes;
    return v;
  }
  std::string Bytes(std::size_t length_bytes) {
    const std::uint64_t len = U(length_bytes);
    Need(len);
    std::string s(d_ + pos_, static_cast<std::size_t>(len));
    pos_ += static_cast<std::size_t>(len);
    return s;
  }
  std::string Str() { return Bytes(4); }
  std::string Rest() {
    std::string s(d_ + pos_, n_ - pos_);
    pos_ = n_;
    return s;
  }
  void Skip(std::uint64_t len) {
    Need(len);
    pos_ += static_cast<std::size_t>(len);
  }
  [[noreturn]] void Fail(const std::string& what) const {
    throw InputError(path_, 0, 0, "", "MCAP: " + what + " (byte " + std::to_string(base_ + static_cast<long long>(pos_)) + ")");
  }

 private:
  void Need(std::uint64_t len) const {
    if (len > n_ - pos_) Fail("record content ends " + std::to_string(len - (n_ - pos_)) + " bytes early");
  }
  std::string path_;
  const char* d_;
  std::size_t n_, pos_ = 0;
  long long base_;
};

std::string Decompress(const std::string& path, const std::string& how, const std::string& in, std::uint64_t size,
                       long long offset) {
  const auto fail = [&](const std::string& m) {
    throw InputError(path, 0, 0, "", "MCAP: chunk at byte " + std::to_string(offset) + ": " + m);
  };
  if (how.empty()) {
    if (in.size() != size) fail("uncompressed_size " + std::to_string(size) + " but " + std::to_string(in.size()) + " bytes of records");
    return in;
  }
  if (size > kMaxUncompressed) fail("declared uncompressed size " + std::to_string(size) + " exceeds 1 GiB");
  // Streamed into a growing buffer: a declared size is not trusted with an allocation.
  std::string out;
  char buf[1 << 16];
  if (how == "zstd") {
    ZSTD_DStream* z = ZSTD_createDStream();
    if (!z) fail("zstd: cannot create a stream");
    ZSTD_inBuffer src{in.data(), in.size(), 0};
    std::size_t rc = 1;
    std::string error;
    while (error.empty() && (src.pos < src.size || rc != 0)) {
      ZSTD_outBuffer dst{buf, sizeof buf, 0};
      rc = ZSTD_decompressStream(z, &dst, &src);
      if (ZSTD_isError(rc)) error = std::string("zstd: ") + ZSTD_getErrorName(rc);
      out.append(buf, dst.pos);
      if (out.size() > size) error = "more than the declared uncompressed_size " + std::to_string(size);
      if (error.empty() && dst.pos == 0 && src.pos == src.size && rc != 0) error = "zstd: the frame is truncated";
    }
    ZSTD_freeDStream(z);
    if (!error.empty()) fail(error);
    if (out.size() != size) fail("zstd gave " + std::to_string(out.size()) + " bytes, uncompressed_size is " + std::to_string(size));
    return out;
  }
  if (how == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) fail("lz4: cannot create a context");
    std::size_t src_pos = 0, hint = 1;
    std::string error;
    while (error.empty() && hint != 0) {
      std::size_t src_n = in.size() - src_pos, dst_n = sizeof buf;
      hint = LZ4F_decompress(ctx, buf, &dst_n, in.data() + src_pos, &src_n, nullptr);
      if (LZ4F_isError(hint)) {
        error = std::string("lz4: ") + LZ4F_getErrorName(hint);
        break;
      }
      src_pos += src_n;
      out.append(buf, dst_n);
      if (out.size() > size) error = "more than the declared uncompressed_size " + std::to_string(size);
      if (error.empty() && hint != 0 && src_n == 0 && dst_n == 0) error = "lz4: the frame is truncated";
    }
    LZ4F_freeDecompressionContext(ctx);
    if (!error.empty()) fail(error);
    if (out.size() != size) fail("lz4 gave " + std::to_string(out.size()) + " bytes, uncompressed_size is " + std::to_string(size));
    return out;
  }
  fail("unsupported compression '" + how + "' (zstd, lz4 or none)");
  return {};
}

struct Parser {
  std::string path;
  McapContent* out;
  std::map<std::uint16_t, std::pair<std::string, std::string>> schemas;  // id -> name, encoding
  bool footer = false;

  // The records in data[0, size) at file offset base; chunks recurse once.
  void Records(const char* data, std::size_t size, long long base, bool in_chunk) {
    std::size_t pos = 0;
    while (pos < size) {
      if (footer) {
        throw InputError(path, 0, 0, "", "MCAP: record after the footer (byte " + std::to_string(base + static_cast<long long>(pos)) + ")");
      }
      Cursor head(path, data + pos, size - pos, base + static_cast<long long>(pos));
      const auto op = static_cast<std::uint8_t>(head.U(1));
      const std::uint64_t len = head.U(8);
      if (len > size - pos - 9) head.Fail("record of " + std::to_string(len) + " bytes runs past the end");
      const long long at = base + static_cast<long long>(pos);
      Cursor c(path, data + pos + 9, static_cast<std::size_t>(len), at + 9);
      pos += 9 + static_cast<std::size_t>(len);
      switch (op) {
        case kSchema: {
          const auto id = static_cast<std::uint16_t>(c.U(2));
          std::string name = c.Str(), enc = c.Str();
          schemas[id] = {name, enc};
          break;
        }
        case kChannel: {
          McapChannel ch;
          ch.id = static_cast<std::uint16_t>(c.U(2));
          const auto schema = static_cast<std::uint16_t>(c.U(2));
          ch.topic = c.Str();
          ch.message_encoding = c.Str();
          c.Bytes(4);  // metadata map
          if (schema != 0) {
            const auto it = schemas.find(schema);
            if (it == schemas.end()) c.Fail("channel '" + ch.topic + "' refers to schema " + std::to_string(schema) + ", not defined before it");
            ch.schema_name = it->second.first;
            ch.schema_encoding = it->second.second;
          }
          bool known = false;
          for (auto& existing : out->channels) {
            if (existing.id == ch.id) known = true, existing = ch;
          }
          if (!known) out->channels.push_back(ch);
          break;
        }
        case kMessage: {
          McapMessage m;
          m.channel_id = static_cast<std::uint16_t>(c.U(2));
          m.sequence = static_cast<std::uint32_t>(c.U(4));
          m.log_time_ns = c.U(8);
          m.publish_time_ns = c.U(8);
          m.data = c.Rest();
          m.offset = at;
          if (!out->Channel(m.channel_id)) c.Fail("message on channel " + std::to_string(m.channel_id) + ", not defined before it");
          out->messages.push_back(std::move(m));
          break;
        }
        case kChunk: {
          if (in_chunk) c.Fail("a chunk inside a chunk");
          c.U(8);
          c.U(8);
          const std::uint64_t usize = c.U(8);
          const auto crc = static_cast<std::uint32_t>(c.U(4));
          const std::string how = c.Str();
          const std::string records = Decompress(path, how, c.Bytes(8), usize, at);
          if (crc != 0 && Crc32(records) != crc) c.Fail("chunk CRC mismatch (the file is corrupt)");
          Records(records.data(), records.size(), at, true);
          break;
        }
        case kFooter:
          if (in_chunk) c.Fail("a footer inside a chunk");
          footer = true;
          break;
        case kHeader:
          if (at != static_cast<long long>(kMagic.size())) c.Fail("a second header record");
          break;
        default:
          break;  // indexes, attachments, metadata, statistics, data end: not needed here
      }
    }
  }
};

void PutU(std::string* s, std::uint64_t v, std::size_t bytes) {
  for (std::size_t i = 0; i < bytes; ++i) s->push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void PutStr(std::string* s, const std::string& v) {
  PutU(s, v.size(), 4);
  *s += v;
}
std::string Record(std::uint8_t op, const std::string& content) {
  std::string r(1, static_cast<char>(op));
  PutU(&r, content.size(), 8);
  return r + content;
}

}  // namespace

const McapChannel* McapContent::Channel(std::uint16_t id) const {
  for (const auto& c : channels) {
    if (c.id == id) return &c;
  }
  return nullptr;
}

std::uint32_t Crc32(const std::string& data) {
  static const auto table = [] {
    std::vector<std::uint32_t> t(256);
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (const char ch : data) c = table[(c ^ static_cast<unsigned char>(ch)) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

McapContent ReadMcap(const std::string& path, const std::string& bytes) {
  if (bytes.size() < 2 * kMagic.size() || bytes.compare(0, kMagic.size(), kMagic) != 0) {
    throw InputError(path, 0, 0, "", "not an MCAP file (no leading magic \\x89MCAP0\\r\\n)");
  }
  if (bytes.compare(bytes.size() - kMagic.size(), kMagic.size(), kMagic) != 0) {
    throw InputError(path, 0, 0, "", "MCAP: no trailing magic: the file is truncated (was the recording stopped cleanly?)");
  }
  McapContent content;
  Parser p{path, &content, {}, false};
  p.Records(bytes.data() + kMagic.size(), bytes.size() - 2 * kMagic.size(), static_cast<long long>(kMagic.size()), false);
  if (!p.footer) throw InputError(path, 0, 0, "", "MCAP: no footer record before the trailing magic");
  return content;
}

McapWriter::McapWriter(McapWriteOptions options) : o_(options) {
  out_ = kMagic;
  std::string h;
  PutStr(&h, "ros2");
  PutStr(&h, "wmrid");
  out_ += Record(kHeader, h);
}

std::uint16_t McapWriter::AddChannel(const std::string& topic, const std::string& ros_type) {
  const auto id = static_cast<std::uint16_t>(channel_records_.size() + 1);
  std::string s;
  PutU(&s, id, 2);
  PutStr(&s, ros_type);
  PutStr(&s, "ros2msg");
  PutU(&s, 0, 4);  // no schema text: the importer knows its types
  std::string c;
  PutU(&c, id, 2);
  PutU(&c, id, 2);
  PutStr(&c, topic);
  PutStr(&c, "cdr");
  PutU(&c, 0, 4);
  schema_records_.push_back(Record(kSchema, s));
  channel_records_.push_back(Record(kChannel, c));
  (o_.chunked ? chunk_ : out_) += schema_records_.back() + channel_records_.back();
  return id;
}

void McapWriter::Write(std::uint16_t channel, std::uint64_t log_time_ns, const std::string& cdr) {
  std::string m;
  PutU(&m, channel, 2);
  PutU(&m, sequence_++, 4);
  PutU(&m, log_time_ns, 8);
  PutU(&m, log_time_ns, 8);
  m += cdr;
  ++message_count_;
  first_time_ = std::min(first_time_, log_time_ns);
  last_time_ = std::max(last_time_, log_time_ns);
  if (!o_.chunked) {
    out_ += Record(kMessage, m);
    return;
  }
  if (in_chunk_ == 0) chunk_start_ = log_time_ns;
  chunk_start_ = std::min(chunk_start_, log_time_ns);
  chunk_end_ = std::max(chunk_end_, log_time_ns);
  chunk_ += Record(kMessage, m);
  if (++in_chunk_ >= o_.chunk_messages) FlushChunk();
}

void McapWriter::FlushChunk() {
  if (chunk_.empty()) return;
  std::string data;
  std::string how;
  if (o_.compression == McapCompression::kZstd) {
    how = "zstd";
    data.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n = ZSTD_compress(data.data(), data.size(), chunk_.data(), chunk_.size(), 3);
    if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
    data.resize(n);
  } else if (o_.compression == McapCompression::kLz4) {
    how = "lz4";
    data.resize(LZ4F_compressFrameBound(chunk_.size(), nullptr));
    const std::size_t n = LZ4F_compressFrame(data.data(), data.size(), chunk_.data(), chunk_.size(), nullptr);
    if (LZ4F_isError(n)) throw std::runtime_error(std::string("lz4: ") + LZ4F_getErrorName(n));
    data.resize(n);
  } else {
    data = chunk_;
  }
  std::string c;
  PutU(&c, chunk_start_, 8);
  PutU(&c, chunk_end_, 8);
  PutU(&c, chunk_.size(), 8);
  PutU(&c, Crc32(chunk_), 4);
  PutStr(&c, how);
  PutU(&c, data.size(), 8);
  c += data;
  out_ += Record(kChunk, c);
  ++chunks_;
  chunk_.clear();
  in_chunk_ = 0;
  chunk_start_ = chunk_end_ = 0;
}

std::string McapWriter::Finish() {
  FlushChunk();
  std::string de;
  PutU(&de, 0, 4);
  out_ += Record(kDataEnd, de);
  std::uint64_t summary_start = 0;
  if (o_.summary) {
    summary_start = out_.size();
    for (std::size_t i = 0; i < schema_records_.size(); ++i) out_ += schema_records_[i] + channel_records_[i];
    std::string st;
    PutU(&st, message_count_, 8);
    PutU(&st, schema_records_.size(), 2);
    PutU(&st, channel_records_.size(), 4);
    PutU(&st, 0, 4);  // attachments
    PutU(&st, 0, 4);  // metadata
    PutU(&st, chunks_, 4);
    PutU(&st, message_count_ ? first_time_ : 0, 8);
    PutU(&st, last_time_, 8);
    PutU(&st, 0, 4);  // channel message counts: none listed
    out_ += Record(kStatistics, st);
  }
  std::string f;
  PutU(&f, summary_start, 8);
  PutU(&f, 0, 8);
  PutU(&f, 0, 4);
  out_ += Record(kFooter, f);
  out_ += kMagic;
  return out_;
}

}  // namespace wmrid
