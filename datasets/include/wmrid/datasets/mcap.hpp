// MCAP files (https://mcap.dev/spec, format version 0): a reader of the records the importer
// needs and a small writer, both written from the public specification.
//
// Layout: magic "\x89MCAP0\r\n", records {opcode uint8, content length uint64 LE, content},
// magic. Integers are little endian; a string is a uint32 byte length and the bytes; a map a
// uint32 byte length and key/value strings; "bytes" a uint32 (Schema) or uint64 (Chunk) length.
//   0x01 Header {profile, library}             0x02 Footer {summary_start u64,
//   0x03 Schema {id u16, name, encoding, data}      summary_offset_start u64, summary_crc u32}
//   0x04 Channel {id u16, schema_id u16, topic, message_encoding, metadata map}
//   0x05 Message {channel_id u16, sequence u32, log_time u64, publish_time u64, data (the rest)}
//   0x06 Chunk {message_start_time u64, message_end_time u64, uncompressed_size u64,
//               uncompressed_crc u32 (CRC-32 of the records, 0: not computed), compression
//               ("", "zstd", "lz4": LZ4 frame format), records (u64 length)}
//   0x07..0x0E index, attachment, statistics, metadata, summary offset records; 0x0F DataEnd.
// The reader reads the data section in file order (the summary is optional and not needed),
// decompresses chunks with libzstd / liblz4, checks chunk CRCs that are set, and skips records
// it does not use. Every problem is an InputError naming the file and the byte offset.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace wmrid {

struct McapChannel {
  std::uint16_t id = 0;
  std::string topic, message_encoding, schema_name, schema_encoding;
};

struct McapMessage {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0, publish_time_ns = 0;
  std::string data;
  long long offset = 0;  // byte offset of the record in the file (in its chunk's file offset for chunked ones)
};

struct McapContent {
  std::vector<McapChannel> channels;
  std::vector<McapMessage> messages;  // in file order
  const McapChannel* Channel(std::uint16_t id) const;
};

// `bytes` is the whole file; `path` names it in messages.
McapContent ReadMcap(const std::string& path, const std::string& bytes);

enum class McapCompression { kNone, kZstd, kLz4 };

struct McapWriteOptions {
  bool chunked = true;
  McapCompression compression = McapCompression::kNone;  // of the chunks
  std::size_t chunk_messages = 100;                      // messages per chunk
  bool summary = true;  // a summary section with the schemas, channels and statistics
};

// Writes ROS 2 (profile "ros2", "cdr" messages, "ros2msg" schemas) MCAP bytes.
class McapWriter {
 public:
  explicit McapWriter(McapWriteOptions options = {});
  // Returns the channel id; schema text may be empty.
  std::uint16_t AddChannel(const std::string& topic, const std::string& ros_type);
  void Write(std::uint16_t channel, std::uint64_t log_time_ns, const std::string& cdr);
  std::string Finish();

 private:
  void FlushChunk();
  McapWriteOptions o_;
  std::string out_, chunk_, summary_records_;
  std::size_t in_chunk_ = 0;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0, message_count_ = 0;
  std::uint32_t sequence_ = 0, chunks_ = 0;
  std::uint64_t first_time_ = ~0ull, last_time_ = 0;
  std::vector<std::string> schema_records_, channel_records_;
};

// CRC-32 (IEEE 802.3, as zlib's crc32) of `data`.
std::uint32_t Crc32(const std::string& data);

}  // namespace wmrid
