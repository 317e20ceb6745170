// ROS 2 bags for the importer (import.hpp, rosbag2.hpp): sqlite3 storage through the sqlite3 C
// API, MCAP through mcap.cpp, messages through cdr.cpp.
#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>

#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/cdr.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/import.hpp"
#include "wmrid/datasets/mcap.hpp"
#include "wmrid/datasets/rosbag2.hpp"

namespace wmrid {
namespace {

struct Db {
  sqlite3* db = nullptr;
  ~Db() { sqlite3_close(db); }
};
struct Stmt {
  sqlite3_stmt* s = nullptr;
  ~Stmt() { sqlite3_finalize(s); }
};

std::string Text(sqlite3_stmt* s, int col) {
  const unsigned char* t = sqlite3_column_text(s, col);
  return t ? reinterpret_cast<const char*>(t) : "";
}

std::string Join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

}  // namespace

BagContent ReadRosbag2Sqlite(const std::string& path) {
  Db db;
  const auto fail = [&](const std::string& what) {
    throw InputError(path, 0, 0, "", "rosbag2 sqlite3: " + what + (db.db ? std::string(": ") + sqlite3_errmsg(db.db) : ""));
  };
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, 0, 0, "", "no such file");
  if (sqlite3_open_v2(path.c_str(), &db.db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) fail("cannot open");
  BagContent bag;
  std::map<long long, std::size_t> by_id;
  {
    Stmt st;
    if (sqlite3_prepare_v2(db.db, "SELECT id, name, type, serialization_format FROM topics ORDER BY id", -1, &st.s, nullptr) != SQLITE_OK)
      fail("no readable 'topics' table (is this a rosbag2 sqlite3 file?)");
    int rc;
    while ((rc = sqlite3_step(st.s)) == SQLITE_ROW) {
      by_id[sqlite3_column_int64(st.s, 0)] = bag.topics.size();
      bag.topics.push_back({Text(st.s, 1), Text(st.s, 2), Text(st.s, 3)});
    }
    if (rc != SQLITE_DONE) fail("reading the topics");
  }
  Stmt st;
  if (sqlite3_prepare_v2(db.db, "SELECT id, topic_id, timestamp, data FROM messages ORDER BY timestamp, id", -1, &st.s, nullptr) != SQLITE_OK)
    fail("no readable 'messages' table");
  int rc;
  while ((rc = sqlite3_step(st.s)) == SQLITE_ROW) {
    BagMessage m;
    m.label = sqlite3_column_int64(st.s, 0);
    const auto topic = by_id.find(sqlite3_column_int64(st.s, 1));
    if (topic == by_id.end()) {
      throw InputError(path, 0, 0, "", "rosbag2 sqlite3: message " + std::to_string(m.label) + " refers to topic id " +
                                           std::to_string(sqlite3_column_int64(st.s, 1)) + ", not in the topics table");
    }
    m.topic = topic->second;
    m.time_ns = sqlite3_column_int64(st.s, 2);
    const void* blob = sqlite3_column_blob(st.s, 3);
    m.data.assign(static_cast<const char*>(blob ? blob : ""), static_cast<std::size_t>(sqlite3_column_bytes(st.s, 3)));
    bag.messages.push_back(std::move(m));
  }
  if (rc != SQLITE_DONE) fail("reading the messages");
  return bag;
}

BagContent ReadMcapBag(const std::string& path) {
  const McapContent mc = ReadMcap(path, ReadFileBytes(path));
  BagContent bag;
  std::map<std::uint16_t, std::size_t> by_id;
  for (const auto& c : mc.channels) {
    by_id[c.id] = bag.topics.size();
    bag.topics.push_back({c.topic, c.schema_name, c.message_encoding});
  }
  long long n = 0;
  for (const auto& m : mc.messages) {
    BagMessage b;
    b.topic = by_id.at(m.channel_id);
    b.time_ns = static_cast<std::int64_t>(m.log_time_ns);
    b.data = m.data;
    b.label = ++n;
    bag.messages.push_back(std::move(b));
  }
  std::stable_sort(bag.messages.begin(), bag.messages.end(),
                   [](const BagMessage& a, const BagMessage& b) { return a.time_ns < b.time_ns; });
  return bag;
}

BagContent ReadBag(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".db3") return ReadRosbag2Sqlite(path);
  if (ext == ".mcap") return ReadMcapBag(path);
  throw InputError(path, 0, 0, "", "not a bag: expected a .db3 (rosbag2 sqlite3) or .mcap file");
}

void WriteRosbag2Sqlite(const std::string& path, const BagContent& bag) {
  std::error_code ec;
  std::filesystem::remove(path, ec);
  Db db;
  const auto check = [&](int rc, const char* what) {
    if (rc != SQLITE_OK && rc != SQLITE_DONE) throw InputError(path, 0, 0, "", std::string("rosbag2 sqlite3: ") + what + ": " + sqlite3_errmsg(db.db));
  };
  check(sqlite3_open_v2(path.c_str(), &db.db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr), "cannot create");
  check(sqlite3_exec(db.db,
                     "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);"
                     "INSERT INTO schema VALUES (4, 'humble');"
                     "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,"
                     " serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
                     "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL,"
                     " timestamp INTEGER NOT NULL, data BLOB NOT NULL);"
                     "CREATE INDEX timestamp_idx ON messages (timestamp ASC);"
                     "BEGIN;",
                     nullptr, nullptr, nullptr),
        "creating the tables");
  {
    Stmt st;
    check(sqlite3_prepare_v2(db.db, "INSERT INTO topics VALUES (?, ?, ?, ?, '')", -1, &st.s, nullptr), "prepare");
    for (std::size_t i = 0; i < bag.topics.size(); ++i) {
      sqlite3_reset(st.s);
      sqlite3_bind_int64(st.s, 1, static_cast<sqlite3_int64>(i + 1));
      sqlite3_bind_text(st.s, 2, bag.topics[i].name.c_str(), -1, SQLITE_TRANSIENT);
      sqlite3_bind_text(st.s, 3, bag.topics[i].type.c_str(), -1, SQLITE_TRANSIENT);
      sqlite3_bind_text(st.s, 4, bag.topics[i].serialization_format.c_str(), -1, SQLITE_TRANSIENT);
      check(sqlite3_step(st.s), "inserting a topic");
    }
  }
  {
    Stmt st;
    check(sqlite3_prepare_v2(db.db, "INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)", -1, &st.s, nullptr), "prepare");
    for (const auto& m : bag.messages) {
      sqlite3_reset(st.s);
      sqlite3_bind_int64(st.s, 1, static_cast<sqlite3_int64>(m.topic + 1));
      sqlite3_bind_int64(st.s, 2, m.time_ns);
      sqlite3_bind_blob(st.s, 3, m.data.data(), static_cast<int>(m.data.size()), SQLITE_TRANSIENT);
      check(sqlite3_step(st.s), "inserting a message");
    }
  }
  check(sqlite3_exec(db.db, "COMMIT;", nullptr, nullptr, nullptr), "commit");
}

std::vector<ImportSignal> ReadBagSignals(const ImportMapping& m, const std::string& path, std::vector<std::string>* notes) {
  const BagContent bag = ReadBag(path);
  std::vector<std::string> names;
  for (const auto& t : bag.topics) names.push_back(t.name + " (" + t.type + ")");
  const auto fail = [&](const std::string& what) { throw InputError(path, 0, 0, "", what); };
  struct Pending {
    ImportSignal signal;
    std::vector<std::int64_t> t_ns;
  };
  std::vector<Pending> pending;
  for (const ImportTopic& spec : m.topics) {
    std::size_t ti = bag.topics.size();
    for (std::size_t i = 0; i < bag.topics.size(); ++i) {
      if (bag.topics[i].name == spec.topic) ti = i;
    }
    if (ti == bag.topics.size()) {
      if (spec.optional) {
        notes->push_back("topic " + spec.topic + " is not in the bag: imported without its columns");
        continue;
      }
      fail("topic '" + spec.topic + "' (the mapping's " + spec.key + ") is not in the bag; it has: " + Join(names));
    }
    const BagTopic& topic = bag.topics[ti];
    if (!spec.type.empty() && topic.type != spec.type)
      fail("topic '" + spec.topic + "' is of type '" + topic.type + "', the mapping's " + spec.key + ".type says '" + spec.type + "'");
    if (!IsSupportedRosType(topic.type))
      fail("topic '" + spec.topic + "' is of type '" + topic.type +
           "'; the importer reads sensor_msgs/msg/JointState, geometry_msgs/msg/Twist, geometry_msgs/msg/TwistStamped, "
           "nav_msgs/msg/Odometry, sensor_msgs/msg/Imu");
    if (topic.serialization_format != "cdr")
      fail("topic '" + spec.topic + "' is serialized as '" + topic.serialization_format + "', not cdr");
    const bool js = topic.type == "sensor_msgs/msg/JointState";
    for (const auto& c : spec.channels) {
      if (js != (c.source == "position" || c.source == "velocity" || c.source == "effort")) {
        fail("field '" + c.source + "' (the mapping's " + c.key + ".field) is not a field of " + topic.type +
             (js ? " (position, velocity or effort)" : ""));
      }
    }
    const std::size_t first = pending.size();
    for (const auto& c : spec.channels) {
      const std::vector<std::string> sides = c.column.find("{side}") != std::string::npos ? std::vector<std::string>{"left", "right"}
                                                                                          : std::vector<std::string>{c.side};
      for (const auto& side : sides) {
        Pending p;
        p.signal.channel = c;
        p.signal.channel.side = side;
        std::string col = c.column;
        if (const auto at = col.find("{side}"); at != std::string::npos) col.replace(at, 6, side);
        p.signal.channel.column = col;
        p.signal.samples.column = col;
        p.signal.samples.source = spec.topic + ":" + c.source + (js ? "[" + side + "]" : "");
        p.signal.samples.quantity = c.quantity;
        p.signal.samples.side = side;
        p.signal.samples.label_name = "message";
        pending.push_back(std::move(p));
      }
    }
    for (const BagMessage& msg : bag.messages) {
      if (msg.topic != ti) continue;
      const std::string where = "message " + std::to_string(msg.label) + " on " + spec.topic;
      try {
        if (js) {
          const JointStateMsg j = DecodeJointState(msg.data);
          const std::int64_t t = spec.header_stamp ? std::int64_t{j.stamp.sec} * 1000000000 + j.stamp.nanosec : msg.time_ns;
          for (std::size_t k = first; k < pending.size(); ++k) {
            Pending& p = pending[k];
            const auto& joints = p.signal.channel.side == "left" ? m.left_wheel_names : m.right_wheel_names;
            const std::vector<double>& field = p.signal.channel.source == "position" ? j.position
                                               : p.signal.channel.source == "velocity" ? j.velocity
                                                                                       : j.effort;
            double sum = 0;
            for (const auto& name : joints) {
              const auto it = std::find(j.name.begin(), j.name.end(), name);
              if (it == j.name.end()) fail(where + ": no joint '" + name + "' (it has: " + Join(j.name) + "); set left_wheel_names / right_wheel_names");
              const auto idx = static_cast<std::size_t>(it - j.name.begin());
              if (idx >= field.size()) fail(where + ": no " + p.signal.channel.source + " for joint '" + name + "' (" + std::to_string(field.size()) + " values)");
              sum += field[idx];
            }
            const double v = p.signal.channel.factor * sum / static_cast<double>(joints.size());
            if (!std::isfinite(v)) fail(where + ": " + p.signal.channel.source + " of the " + p.signal.channel.side + " wheels is not finite");
            p.t_ns.push_back(t);
            p.signal.samples.value.push_back(v);
            p.signal.samples.label.push_back(msg.label);
          }
        } else {
          const FlatMsg f = DecodeFlat(topic.type, msg.data);
          const std::int64_t t = spec.header_stamp && f.has_stamp ? std::int64_t{f.stamp.sec} * 1000000000 + f.stamp.nanosec : msg.time_ns;
          for (std::size_t k = first; k < pending.size(); ++k) {
            Pending& p = pending[k];
            const auto it = f.fields.find(p.signal.channel.source);
            if (it == f.fields.end()) {
              std::vector<std::string> have;
              for (const auto& kv : f.fields) have.push_back(kv.first);
              fail("field '" + p.signal.channel.source + "' (the mapping's " + p.signal.channel.key + ".field) is not in " + topic.type + " (" + Join(have) + ")");
            }
            const double v = p.signal.channel.factor * it->second;
            if (!std::isfinite(v)) fail(where + ": field '" + p.signal.channel.source + "' is not finite");
            p.t_ns.push_back(t);
            p.signal.samples.value.push_back(v);
            p.signal.samples.label.push_back(msg.label);
          }
        }
      } catch (const CdrError& e) {
        fail(where + ": " + e.what());
      }
    }
  }
  // One clock origin for the run; samples in time order, a repeated time keeps its first sample.
  std::int64_t origin = INT64_MAX;
  for (const auto& p : pending)
    for (auto t : p.t_ns) origin = std::min(origin, t);
  std::vector<ImportSignal> out;
  for (auto& p : pending) {
    std::vector<std::size_t> order(p.t_ns.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p.t_ns[a] < p.t_ns[b]; });
    QualityInput q = p.signal.samples;
    q.t_s.clear();
    q.value.clear();
    q.label.clear();
    std::size_t repeated = 0;
    for (std::size_t k = 0; k < order.size(); ++k) {
      const std::size_t i = order[k];
      if (k > 0 && p.t_ns[i] == p.t_ns[order[k - 1]]) {
        ++repeated;
        continue;
      }
      q.t_s.push_back(static_cast<double>(p.t_ns[i] - origin) * 1e-9);
      q.value.push_back(p.signal.samples.value[i]);
      q.label.push_back(p.signal.samples.label[i]);
    }
    if (repeated > 0) notes->push_back(q.source + ": " + std::to_string(repeated) + " messages with a repeated time stamp dropped");
    p.signal.samples = std::move(q);
    out.push_back(std::move(p.signal));
  }
  return out;
}

}  // namespace wmrid
