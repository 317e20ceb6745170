// ROS 2 bags as the importer sees them: topics and time-stamped serialized messages, from the
// rosbag2 sqlite3 storage (.db3) or from MCAP (.mcap).
//
// rosbag2 sqlite3 storage, as known to the author from rosbag2_storage_default_plugins (no
// specification is published): tables
//   topics(id INTEGER PRIMARY KEY, name TEXT, type TEXT, serialization_format TEXT,
//          offered_qos_profiles TEXT[, type_description_hash TEXT])
//   messages(id INTEGER PRIMARY KEY, topic_id INTEGER, timestamp INTEGER (ns), data BLOB)
// (newer bags add tables schema and metadata, which are not needed here). Messages are read in
// (timestamp, id) order.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace wmrid {

struct BagTopic {
  std::string name, type, serialization_format;
};

struct BagMessage {
  std::size_t topic = 0;   // index into BagContent::topics
  std::int64_t time_ns = 0;  // receive (log) time
  std::string data;        // serialized (CDR)
  long long label = 0;     // the message's number in the bag: sqlite row id, MCAP record offset
};

struct BagContent {
  std::vector<BagTopic> topics;
  std::vector<BagMessage> messages;  // in time order
};

// Throws InputError naming the file for anything that is not a readable bag.
BagContent ReadRosbag2Sqlite(const std::string& path);
BagContent ReadMcapBag(const std::string& path);
// By extension (.db3, .mcap).
BagContent ReadBag(const std::string& path);

// A rosbag2 sqlite3 file with these topics and messages (for tests and tools); replaces `path`.
void WriteRosbag2Sqlite(const std::string& path, const BagContent& bag);

}  // namespace wmrid
