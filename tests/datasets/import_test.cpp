// The importer: mapping file, CSV of other layouts, CDR, MCAP, rosbag2 sqlite3, resampling, the
// data-quality report, and (when ../shared/real/borealtc is present) the BorealTC logs.
#include "wmrid/datasets/import.hpp"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <cstdio>
#include <set>

#include "test_util.hpp"
#include "wmrid/datasets/cdr.hpp"
#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/mcap.hpp"
#include "wmrid/datasets/quality.hpp"
#include "wmrid/datasets/rosbag2.hpp"

namespace wmrid {
namespace {

using test::ExpectInputError;
using test::ScratchDir;

// ---------------------------------------------------------------- CDR

TEST(Cdr, JointStateLayoutFollowsTheAlignmentRules) {
  JointStateMsg m;
  m.stamp = {1, 2};
  m.name = {"a"};
  m.position = {1.5};
  const std::string b = EncodeJointState(m);
  // header 4 | sec 0..3 | nanosec 4..7 | frame_id len 8..11, NUL 12, pad 13..15 | name count
  // 16..19 | len 20..23, "a\0" 24..25, pad 26..27 | position count 28..31 | 1.5 at 32..39 (8-aligned)
  // | velocity count 40..43 | effort count 44..47 (offsets after the header).
  ASSERT_EQ(b.size(), 4u + 48u);
  EXPECT_EQ(b.substr(0, 4), std::string("\x00\x01\x00\x00", 4));
  double x;
  std::memcpy(&x, b.data() + 4 + 32, 8);
  EXPECT_EQ(x, 1.5);
  EXPECT_EQ(b[4 + 24], 'a');
  const JointStateMsg back = DecodeJointState(b);
  EXPECT_EQ(back.name, m.name);
  EXPECT_EQ(back.position, m.position);
  EXPECT_TRUE(back.velocity.empty());
  EXPECT_EQ(back.stamp.sec, 1);
  EXPECT_EQ(back.stamp.nanosec, 2u);
}

TEST(Cdr, BigAndLittleEndianRoundTrip) {
  JointStateMsg m;
  m.stamp = {1700000000, 123456789};
  m.frame_id = "base_link";
  m.name = {"front_left_wheel", "rear_left_wheel", "front_right_wheel", "rear_right_wheel"};
  m.position = {0.1, 0.2, -0.3, 4e10};
  m.velocity = {1, 2, 3, 4};
  m.effort = {-1.25, 0, 5e-324, 7};
  for (const bool le : {true, false}) {
    const std::string b = EncodeJointState(m, le);
    EXPECT_EQ(static_cast<int>(b[1]), le ? 1 : 0);
    const JointStateMsg back = DecodeJointState(b);
    EXPECT_EQ(back.frame_id, m.frame_id);
    EXPECT_EQ(back.name, m.name);
    EXPECT_EQ(back.position, m.position);
    EXPECT_EQ(back.velocity, m.velocity);
    EXPECT_EQ(back.effort, m.effort);
    EXPECT_EQ(back.stamp.nanosec, m.stamp.nanosec);
  }
  const std::string le = EncodeJointState(m, true), be = EncodeJointState(m, false);
  EXPECT_EQ(le.size(), be.size());
  EXPECT_NE(le, be);
  for (const char* type : {"geometry_msgs/msg/Twist", "geometry_msgs/msg/TwistStamped", "nav_msgs/msg/Odometry", "sensor_msgs/msg/Imu"}) {
    FlatMsg f;
    f.stamp = {5, 6};
    const std::string prefix = std::string(type) == "nav_msgs/msg/Odometry" ? "twist.twist." : "";
    if (std::string(type) == "sensor_msgs/msg/Imu") {
      f.fields = {{"angular_velocity.z", 0.25}, {"linear_acceleration.x", -9.5}, {"orientation.w", 0.5}};
    } else {
      f.fields = {{prefix + "linear.x", 0.75}, {prefix + "angular.z", -0.125}};
    }
    for (const bool little : {true, false}) {
      const FlatMsg back = DecodeFlat(type, EncodeFlat(type, f, little));
      for (const auto& kv : f.fields) EXPECT_EQ(back.fields.at(kv.first), kv.second) << type << " " << kv.first;
      EXPECT_EQ(back.has_stamp, std::string(type) != "geometry_msgs/msg/Twist") << type;
    }
  }
  EXPECT_EQ(EncodeFlat("geometry_msgs/msg/Twist", FlatMsg{}).size(), 4u + 48u);
}

TEST(Cdr, MalformedBuffersAreRefused) {
  JointStateMsg m;
  m.name = {"left_wheel_joint"};
  m.velocity = {1};
  const std::string b = EncodeJointState(m);
  EXPECT_THROW(DecodeJointState(b.substr(0, b.size() - 3)), CdrError);
  EXPECT_THROW(DecodeJointState(b.substr(0, 2)), CdrError);
  std::string xcdr2 = b;
  xcdr2[1] = 0x07;
  try {
    DecodeJointState(xcdr2);
    ADD_FAILURE() << "XCDR2 accepted";
  } catch (const CdrError& e) {
    EXPECT_NE(std::string(e.what()).find("0x0007"), std::string::npos) << e.what();
  }
  std::string huge = b;
  huge[4 + 16] = '\xff', huge[4 + 17] = '\xff', huge[4 + 18] = '\xff', huge[4 + 19] = '\x7f';  // name count
  EXPECT_THROW(DecodeJointState(huge), CdrError);
  EXPECT_THROW(DecodeFlat("std_msgs/msg/String", b), std::invalid_argument);
}

// ---------------------------------------------------------------- MCAP

TEST(Mcap, Crc32CheckValue) { EXPECT_EQ(Crc32("123456789"), 0xCBF43926u); }

TEST(Mcap, WriterAndReaderAgreeWithEveryLayout) {
  struct Case {
    bool chunked;
    McapCompression compression;
    bool summary;
  };
  for (const Case c : {Case{false, McapCompression::kNone, false}, Case{true, McapCompression::kNone, true},
                       Case{true, McapCompression::kZstd, true}, Case{true, McapCompression::kLz4, false},
                       Case{true, McapCompression::kZstd, false}}) {
    McapWriteOptions o;
    o.chunked = c.chunked;
    o.compression = c.compression;
    o.summary = c.summary;
    o.chunk_messages = 7;
    McapWriter w(o);
    const auto a = w.AddChannel("/joint_states", "sensor_msgs/msg/JointState");
    const auto b = w.AddChannel("/cmd_vel", "geometry_msgs/msg/Twist");
    for (int i = 0; i < 50; ++i) w.Write(i % 3 ? a : b, 1000u * static_cast<unsigned>(i), std::string(static_cast<std::size_t>(10 * i), 'x') + "payload");
    const std::string bytes = w.Finish();
    const McapContent r = ReadMcap("t.mcap", bytes);
    ASSERT_EQ(r.channels.size(), 2u);
    EXPECT_EQ(r.Channel(a)->topic, "/joint_states");
    EXPECT_EQ(r.Channel(b)->schema_name, "geometry_msgs/msg/Twist");
    EXPECT_EQ(r.Channel(b)->message_encoding, "cdr");
    ASSERT_EQ(r.messages.size(), 50u);
    for (int i = 0; i < 50; ++i) {
      EXPECT_EQ(r.messages[static_cast<std::size_t>(i)].log_time_ns, 1000u * static_cast<unsigned>(i));
      EXPECT_EQ(r.messages[static_cast<std::size_t>(i)].data, std::string(static_cast<std::size_t>(10 * i), 'x') + "payload");
    }
    // Chunks of these repetitive payloads compress to less than the payloads themselves.
    std::size_t payload = 0;
    for (const auto& m : r.messages) payload += m.data.size();
    if (c.compression != McapCompression::kNone) EXPECT_LT(bytes.size(), payload) << static_cast<int>(c.compression);
    else EXPECT_GT(bytes.size(), payload);
  }
}

TEST(Mcap, DamagedFilesNameTheProblem) {
  McapWriteOptions o;
  o.compression = McapCompression::kNone;
  McapWriter w(o);
  const auto a = w.AddChannel("/t", "geometry_msgs/msg/Twist");
  for (int i = 0; i < 5; ++i) w.Write(a, static_cast<std::uint64_t>(i), "abcdefgh");
  const std::string good = w.Finish();
  ExpectInputError([&] { ReadMcap("f", good.substr(0, good.size() - 1)); }, {"f", 0, 0, "", "no trailing magic"});
  ExpectInputError([&] { ReadMcap("f", "not an mcap file at all"); }, {"f", 0, 0, "", "not an MCAP file"});
  std::string flipped = good;
  flipped[flipped.find("abcdefgh")] = 'A';  // inside the chunk: its CRC no longer matches
  ExpectInputError([&] { ReadMcap("f", flipped); }, {"f", 0, 0, "", "chunk CRC mismatch"});
  // A record length running past the end of the file.
  std::string longer = good;
  const std::size_t chunk = longer.find('\x06', 8 + 9);
  ASSERT_NE(chunk, std::string::npos);
  longer[chunk + 8] = '\x7f';
  ExpectInputError([&] { ReadMcap("f", longer); }, {"f", 0, 0, "", "runs past the end"});
}

// ---------------------------------------------------------------- bags end to end

// A bag of a 4-wheel skid-steer robot: JointState at 50 Hz with wheel speeds w(t) = a t (left)
// and -a t (right), efforts as currents; Twist commands at 10 Hz; an IMU at 100 Hz.
BagContent MakeBag(double a) {
  BagContent bag;
  bag.topics = {{"/joint_states", "sensor_msgs/msg/JointState", "cdr"},
                {"/cmd_vel", "geometry_msgs/msg/Twist", "cdr"},
                {"/imu/data", "sensor_msgs/msg/Imu", "cdr"}};
  const std::int64_t t0 = 1700000000LL * 1000000000LL;
  for (int k = 0; k <= 300; ++k) {  // 3 s at 100 Hz
    const std::int64_t t = t0 + k * 10000000LL;
    const double ts = k * 0.01;
    if (k % 2 == 0) {
      JointStateMsg j;
      j.stamp = {static_cast<std::int32_t>(t / 1000000000), static_cast<std::uint32_t>(t % 1000000000)};
      j.name = {"rear_right_wheel", "front_left_wheel", "front_right_wheel", "rear_left_wheel"};
      j.position = {0, 0, 0, 0};
      j.velocity = {-a * ts, a * ts, -a * ts, a * ts};
      j.effort = {-1.0 - ts, 1.0 + ts, -1.0 - ts, 1.0 + ts};
      bag.messages.push_back({0, t + 300000, EncodeJointState(j), 0});
    }
    if (k % 10 == 0) {
      FlatMsg c;
      c.fields = {{"linear.x", 0.1 * k}, {"angular.z", -0.01 * k}};
      bag.messages.push_back({1, t, EncodeFlat("geometry_msgs/msg/Twist", c), 0});
    }
    FlatMsg imu;
    imu.stamp = {static_cast<std::int32_t>(t / 1000000000), static_cast<std::uint32_t>(t % 1000000000)};
    imu.fields = {{"angular_velocity.z", 0.5}, {"linear_acceleration.x", k % 2 ? 1.0 : -1.0}};
    bag.messages.push_back({2, t, EncodeFlat("sensor_msgs/msg/Imu", imu, /*little_endian=*/k % 3 != 0), 0});
  }
  return bag;
}

std::string WriteMcapBag(const std::string& path, const BagContent& bag, McapCompression compression) {
  McapWriteOptions o;
  o.compression = compression;
  o.chunk_messages = 64;
  McapWriter w(o);
  std::vector<std::uint16_t> ids;
  for (const auto& t : bag.topics) ids.push_back(w.AddChannel(t.name, t.type));
  for (const auto& m : bag.messages) w.Write(ids[m.topic], static_cast<std::uint64_t>(m.time_ns), m.data);
  std::ofstream(path, std::ios::binary) << w.Finish();
  return path;
}

const char* kBagMapping = R"(format: "wmrid-import-mapping 1"
robot: skid4
robot_description: datasets/robots/skid4.yaml
period_s: 0.1
wheel_radius: 0.1
wheel_separation: 0.5
left_wheel_names: [front_left_wheel, rear_left_wheel]
right_wheel_names: [front_right_wheel, rear_right_wheel]
rosbag2:
  topics:
    - topic: /joint_states
      type: sensor_msgs/msg/JointState
      channels:
        - { field: velocity, quantity: wheel_speed, unit: rad/s }
        - { field: effort, quantity: current, unit: A, scale: 2 }
    - topic: /cmd_vel
      stamp: receive
      channels:
        - { field: linear.x, quantity: cmd_forward_speed, unit: m/s }
        - { field: angular.z, quantity: cmd_yaw_rate, unit: rad/s }
    - topic: /imu/data
      channels:
        - { field: angular_velocity.z, quantity: imu_yaw_rate, unit: rad/s }
        - { field: linear_acceleration.x, quantity: imu_accel_forward, unit: m/s2 }
    - topic: /odom
      optional: true
      channels:
        - { field: twist.twist.linear.x, quantity: odom_forward_speed, unit: m/s }
)";

void CheckBagLog(const ImportedRun& run, double a) {
  const RunLog& log = run.log;
  // Common range: JointState from 0.0003 s (the header stamps are on the 10 ms grid, the IMU
  // too), so the grid starts at 0 and ends at 3 s: 31 rows.
  ASSERT_EQ(log.size(), 31u);
  EXPECT_FALSE(log.has_dac());
  EXPECT_FALSE(log.has_desired());
  for (std::size_t k = 0; k < log.size(); ++k) {
    const double t = 0.1 * static_cast<double>(k);
    EXPECT_EQ(log.t_s[k], static_cast<double>(k) * 0.1);
    // The trapezoid rule is exact for a speed linear in time: angle = a t^2 / 2.
    EXPECT_NEAR(log.wheel_left_rad[k], a * t * t / 2, 1e-12) << k;
    EXPECT_NEAR(log.wheel_right_rad[k], -a * t * t / 2, 1e-12) << k;
    EXPECT_NEAR(log.current_left_A[k], 2 * (1 + t), 1e-12) << k;
    EXPECT_NEAR(log.current_right_A[k], -2 * (1 + t), 1e-12) << k;
  }
  const auto* cmd = log.Extra("cmd_u1_mps");
  ASSERT_NE(cmd, nullptr);
  // Held: the command of 0.1 s k is 0.1 * 10 k, received on the grid.
  for (std::size_t k = 0; k < log.size(); ++k) EXPECT_NEAR((*cmd)[k], static_cast<double>(k), 1e-12);
  const auto* yaw = log.Extra("imu_yaw_rate_radps");
  const auto* ax = log.Extra("imu_accel_forward_mps2");
  ASSERT_NE(yaw, nullptr);
  ASSERT_NE(ax, nullptr);
  EXPECT_EQ(log.Extra("odom_u1_mps"), nullptr);
  for (std::size_t k = 1; k + 1 < log.size(); ++k) {
    EXPECT_NEAR((*yaw)[k], 0.5, 1e-12);
    // The mean over [t - 0.05, t + 0.05): 10 samples alternating -1 and +1.
    EXPECT_NEAR((*ax)[k], 0.0, 1e-12) << k;
  }
  bool noted = false;
  for (const auto& n : run.notes) noted = noted || n.find("/odom is not in the bag") != std::string::npos;
  EXPECT_TRUE(noted);
  // The quality report sees the source rates.
  bool js = false;
  for (const auto& c : run.quality.channels) {
    if (c.column == "wheel_left_rad") {
      js = true;
      EXPECT_NEAR(c.rate_hz, 50, 1e-6);
      EXPECT_EQ(c.label_name, "message");
    }
    if (c.column == "imu_yaw_rate_radps") {
      EXPECT_NEAR(c.rate_hz, 100, 1e-6);
    }
  }
  EXPECT_TRUE(js);
}

TEST(ImportBag, Rosbag2SqliteAndMcapGiveTheSameLog) {
  ScratchDir dir;
  const double a = 2.0;
  const BagContent bag = MakeBag(a);
  std::filesystem::create_directories(dir.File("bags"));
  WriteRosbag2Sqlite(dir.File("bags/run_a.db3"), bag);
  WriteMcapBag(dir.File("bags/run_b.mcap"), bag, McapCompression::kZstd);
  WriteMcapBag(dir.File("bags/run_c.mcap"), bag, McapCompression::kLz4);
  const std::string mapping = dir.Write("bag.yaml", kBagMapping);
  // The sqlite file reads back what was written.
  const BagContent back = ReadRosbag2Sqlite(dir.File("bags/run_a.db3"));
  ASSERT_EQ(back.topics.size(), 3u);
  EXPECT_EQ(back.topics[2].type, "sensor_msgs/msg/Imu");
  ASSERT_EQ(back.messages.size(), bag.messages.size());

  const ImportRequest req{mapping, dir.File("bags"), dir.File("out")};
  ImportResult r = ImportRuns(req);
  ASSERT_EQ(r.runs.size(), 3u);
  EXPECT_EQ(r.runs[0].name, "run_a");
  for (const auto& run : r.runs) CheckBagLog(run, a);
  WriteImportedRuns(req, &r);
  const std::string first = test::ReadAll(dir.File("out/run_a.csv"));
  for (const char* other : {"out/run_b.csv", "out/run_c.csv"}) {
    std::string text = test::ReadAll(dir.File(other));
    // Only the source metadata differ.
    const auto strip = [](std::string s) {
      const auto at = s.find("# source: ");
      return s.erase(at, s.find('\n', at) - at);
    };
    EXPECT_EQ(strip(text), strip(first)) << other;
  }
  const RunLog reread = ReadRunLog(dir.File("out/run_a.csv"));
  EXPECT_EQ(reread.robot, "skid4");
  EXPECT_NE(FormatRunLog(reread).find("# robot_description: datasets/robots/skid4.yaml"), std::string::npos);
}

TEST(ImportBag, MissingTopicsJointsAndFieldsAreNamed) {
  ScratchDir dir;
  BagContent bag = MakeBag(1);
  const std::string db = dir.File("b.db3");
  WriteRosbag2Sqlite(db, bag);
  std::string text = kBagMapping;
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    return dir.Write("m.yaml", t);
  };
  ImportRequest req{with("topic: /cmd_vel", "topic: /cmd_vel_nav"), db, dir.File("out")};
  ExpectInputError([&] { ImportRuns(req); }, {db, 0, 0, "", "topic '/cmd_vel_nav' (the mapping's rosbag2.topics[1]) is not in the bag"});
  req.mapping_path = with("rear_right_wheel]", "rear_rigth_wheel]");
  ExpectInputError([&] { ImportRuns(req); }, {db, 0, 0, "", "no joint 'rear_rigth_wheel'"});
  req.mapping_path = with("field: angular.z", "field: angular.w");
  ExpectInputError([&] { ImportRuns(req); }, {db, 0, 0, "", "field 'angular.w' (the mapping's rosbag2.topics[1].channels[1].field) is not in"});
  req.mapping_path = with("type: sensor_msgs/msg/JointState", "type: sensor_msgs/msg/Imu");
  ExpectInputError([&] { ImportRuns(req); }, {req.mapping_path, 0, 0, "rosbag2.topics[0].channels[0].side", "missing"});
  // A damaged message names its number.
  bag.messages[0].data.resize(10);
  WriteRosbag2Sqlite(db, bag);
  req.mapping_path = dir.Write("m.yaml", text);
  ExpectInputError([&] { ImportRuns(req); }, {db, 0, 0, "", "message 1 on /joint_states: CDR: message ends"});
  const std::string notbag = dir.Write("x.db3", "plain text");
  ExpectInputError([&] { ReadRosbag2Sqlite(notbag); }, {notbag, 0, 0, "", "rosbag2 sqlite3"});
}

// ---------------------------------------------------------------- CSV

// Wheel encoder file: 2 lines of preamble, ';'-separated, time in ms, angles in degrees with the
// right wheel mounted mirrored (sign -1), currents in mA. IMU file: sec + nsec at 4x the rate.
void WriteCsvRun(const ScratchDir& dir, const std::string& id, bool with_imu) {
  std::string enc = "logger v2\nrecorded by hand\nstamp_ms;encL_deg;encR_deg;iL_mA;iR_mA\n";
  for (int k = 0; k <= 40; ++k) {
    const double t = 50.0 * k;  // 20 Hz
    enc += FormatNumber(1000 + t) + ";" + FormatNumber(0.18 * k) + ";" + FormatNumber(-0.36 * k) + ";" +
           FormatNumber(k % 7 == 3 ? 0.0 : 500 + 10 * k) + ";" + FormatNumber(800) + "\n";
  }
  dir.Write("robot/enc_" + id + ".txt", enc);
  if (!with_imu) return;
  std::string imu = "sec,nsec,gz\n";
  for (int k = 0; k <= 160; ++k) {
    const long long ns = 1000000000LL + 12500000LL * k;  // 80 Hz from 1 s
    imu += std::to_string(ns / 1000000000) + "," + std::to_string(ns % 1000000000) + "," + FormatNumber(0.01 * k) + "\n";
  }
  dir.Write("robot/imu_" + id + ".csv", imu);
}

const char* kCsvMapping = R"(format: "wmrid-import-mapping 1"
robot: bench_bot
rate_hz: 10
folder_metadata: place
metadata: { operator: test }
csv:
  files:
    - name: "enc_{run}.txt"
      delimiter: ";"
      header_line: 3
      time: { column: stamp_ms, unit: ms }
      channels:
        - { column: encL_deg, quantity: wheel_angle, side: left, unit: deg }
        - { column: encR_deg, quantity: wheel_angle, side: right, unit: deg, sign: -1 }
        - { column: iL_mA, quantity: current, side: left, unit: mA }
        - { column: iR_mA, quantity: current, side: right, unit: mA }
    - name: "imu_{run}.csv"
      optional: true
      time: { sec: sec, nsec: nsec }
      channels:
        - { column: gz, quantity: imu_yaw_rate, unit: deg/s, resample: linear }
)";

TEST(ImportCsv, OtherLayoutsJoinedOnTime) {
  ScratchDir dir;
  std::filesystem::create_directories(dir.File("robot"));
  WriteCsvRun(dir, "01", true);
  WriteCsvRun(dir, "02", false);
  const std::string mapping = dir.Write("m.yaml", kCsvMapping);
  const ImportRequest req{mapping, dir.File("robot"), dir.File("out")};
  ImportResult r = ImportRuns(req);
  ASSERT_EQ(r.runs.size(), 2u);
  const ImportedRun& a = r.runs[0];
  EXPECT_EQ(a.name, "robot_01");
  // Encoders span 1..3 s, the IMU 1..3 s: 21 rows at 10 Hz.
  ASSERT_EQ(a.log.size(), 21u);
  const double deg = std::acos(-1.0) / 180;
  for (std::size_t k = 0; k < a.log.size(); ++k) {
    EXPECT_NEAR(a.log.wheel_left_rad[k], 0.36 * static_cast<double>(k) * deg, 1e-12) << k;
    EXPECT_NEAR(a.log.wheel_right_rad[k], 0.72 * static_cast<double>(k) * deg, 1e-12) << k;
    EXPECT_NEAR(a.log.current_right_A[k], 0.8, 1e-15);
    EXPECT_NEAR((*a.log.Extra("imu_yaw_rate_radps"))[k], 0.01 * 8 * static_cast<double>(k) * deg, 1e-12) << k;
  }
  const ImportedRun& b = r.runs[1];
  EXPECT_EQ(b.log.size(), 21u);
  EXPECT_EQ(b.log.Extra("imu_yaw_rate_radps"), nullptr);
  ASSERT_EQ(b.notes.size(), 1u);
  EXPECT_EQ(b.notes[0], "imu_02.csv is absent: imported without its columns (imu_yaw_rate_radps)");
  WriteImportedRuns(req, &r);
  const RunLog back = ReadRunLog(dir.File("out/robot_02.csv"));
  EXPECT_EQ(back.robot, "bench_bot");
  const std::string text = test::ReadAll(dir.File("out/robot_02.csv"));
  EXPECT_NE(text.find("# place: robot\n"), std::string::npos);
  EXPECT_NE(text.find("# operator: test\n"), std::string::npos);
  EXPECT_NE(text.find("# import_notes: imu_02.csv is absent"), std::string::npos);
  // The zeros of iL_mA (every 7th sample from the 4th) are found, with their file lines.
  const ChannelQuality* il = nullptr;
  for (const auto& c : a.quality.channels) {
    if (c.column == "current_left_A") il = &c;
  }
  ASSERT_NE(il, nullptr);
  ASSERT_EQ(il->zero_runs.size(), 6u);
  EXPECT_EQ(il->zero_runs[0].first_label, 4 + 3);  // data from line 4, sample 3
  EXPECT_EQ(il->zero_runs[1].first_label, 4 + 10);
  EXPECT_NEAR(il->rate_hz, 20, 1e-9);
  const std::string json = FormatImportJson(r);
  EXPECT_NE(json.find("\"out\":" + JsonString(dir.File("out/robot_01.csv"))), std::string::npos);
  EXPECT_NE(json.find("\"zero_samples\":6"), std::string::npos);
}

TEST(ImportCsv, HeaderlessSpaceSeparatedColumnsByNumber) {
  ScratchDir dir;
  std::filesystem::create_directories(dir.File("d"));
  // sec nsec left_rpm right_rpm left_A right_A, runs of spaces between, CRLF line ends.
  std::string text;
  for (int k = 0; k < 11; ++k) {
    text += "  1700000000   " + std::to_string(100000000 * k % 1000000000) + "  60  -30   1.5 " + std::to_string(k) + "\r\n";
  }
  // The nanoseconds wrap at k = 10: the second follows.
  text.replace(text.rfind("1700000000"), 10, "1700000001");
  dir.Write("d/log_7.dat", text);
  const std::string mapping = dir.Write("m.yaml", R"(format: "wmrid-import-mapping 1"
period_s: 0.2
csv:
  files:
    - name: "log_{run}.dat"
      delimiter: " "
      header_line: 0
      time: { sec: 1, nsec: 2 }
      channels:
        - { column: 3, quantity: wheel_speed, side: left, unit: rpm }
        - { column: 4, quantity: wheel_speed, side: right, unit: rpm, sign: -1 }
        - { column: 5, quantity: current, side: left, unit: A }
        - { column: 6, quantity: current, side: right, unit: A }
)");
  const ImportResult r = ImportRuns({mapping, dir.File("d"), dir.File("out")});
  ASSERT_EQ(r.runs.size(), 1u);
  const RunLog& log = r.runs[0].log;
  EXPECT_EQ(r.runs[0].name, "d_7");
  ASSERT_EQ(log.size(), 6u);  // 0 .. 1 s at 0.2 s
  const double two_pi = 2 * std::acos(-1.0);
  for (std::size_t k = 0; k < log.size(); ++k) {
    const double t = 0.2 * static_cast<double>(k);
    EXPECT_NEAR(log.wheel_left_rad[k], two_pi * t, 1e-9) << k;        // 60 rpm = 1 rev/s
    EXPECT_NEAR(log.wheel_right_rad[k], two_pi * t / 2, 1e-9) << k;   // -30 rpm mounted mirrored
    EXPECT_NEAR(log.current_right_A[k], 2.0 * static_cast<double>(k), 1e-6) << k;
  }
  std::string m2 = test::ReadAll(mapping);
  m2.replace(m2.find("column: 6"), 9, "column: iR");
  const std::string bad = dir.Write("m2.yaml", m2);
  ExpectInputError([&] { ImportRuns({bad, dir.File("d"), dir.File("out")}); },
                   {dir.File("d/log_7.dat"), 0, 0, "", "names column 'iR', but the file has no header"});
}

TEST(ImportCsv, BadSourcesNameFileLineAndColumn) {
  ScratchDir dir;
  std::filesystem::create_directories(dir.File("robot"));
  WriteCsvRun(dir, "01", true);
  const std::string mapping = dir.Write("m.yaml", kCsvMapping);
  const std::string enc = dir.File("robot/enc_01.txt");
  std::string text = test::ReadAll(enc);
  const ImportRequest req{mapping, dir.File("robot"), dir.File("out")};
  dir.Write("robot/enc_01.txt", std::string(text).replace(text.find("1100;"), 5, "1100;x"));
  ExpectInputError([&] { ImportRuns(req); }, {enc, 6, 6, "", "not a finite number: 'x0.36'"});
  dir.Write("robot/enc_01.txt", std::string(text).replace(text.find("iR_mA"), 5, "iR"));
  ExpectInputError([&] { ImportRuns(req); }, {enc, 3, 0, "", "no column 'iR_mA' (named by the mapping's csv.files[0].channels[3].column)"});
  dir.Write("robot/enc_01.txt", std::string(text).replace(text.find("1100;"), 4, "1000"));
  ExpectInputError([&] { ImportRuns(req); }, {enc, 6, 0, "", "time not strictly increasing"});
  dir.Write("robot/enc_01.txt", std::string(text).replace(text.find(";800\n"), 5, "\n"));
  ExpectInputError([&] { ImportRuns(req); }, {enc, 4, 11, "", "row has 4 cells but the header has 5"});
  dir.Write("robot/enc_01.txt", text);
  // A required companion file is missing.
  std::string m2 = kCsvMapping;
  m2.replace(m2.find("      optional: true\n"), 21, "");
  const std::string mapping2 = dir.Write("m2.yaml", m2);
  std::filesystem::remove(dir.File("robot/imu_01.csv"));
  ExpectInputError([&] { ImportRuns({mapping2, dir.File("robot"), dir.File("out")}); },
                   {dir.File("robot/imu_01.csv"), 0, 0, "", "missing: the mapping's csv.files[1]"});
  ExpectInputError([&] { ImportRuns({mapping, dir.File("nothing"), dir.File("out")}); }, {dir.File("nothing"), 0, 0, "", "no such file or folder"});
}

TEST(ImportCsv, NeverOverwritesAnInput) {
  ScratchDir dir;
  std::filesystem::create_directories(dir.File("X"));
  std::filesystem::create_directories(dir.File("robot"));
  std::string m = kCsvMapping;
  m.replace(m.find("enc_{run}.txt"), 13, "X_{run}.csv");
  const std::string mapping = dir.Write("m.yaml", m);
  WriteCsvRun(dir, "00", false);
  std::filesystem::rename(dir.File("robot/enc_00.txt"), dir.File("X/X_00.csv"));
  const std::string before = test::ReadAll(dir.File("X/X_00.csv"));
  const ImportRequest req{mapping, dir.File("X"), dir.File("X")};  // run X_00 -> X/X_00.csv: the input
  ImportResult r = ImportRuns(req);
  ExpectInputError([&] { WriteImportedRuns(req, &r); }, {dir.File("X/X_00.csv"), 0, 0, "", "would overwrite the input"});
  EXPECT_EQ(test::ReadAll(dir.File("X/X_00.csv")), before);
}

TEST(ImportMapping, ErrorsNameTheKey) {
  ScratchDir dir;
  const auto bad = [&](const std::string& from, const std::string& to, const std::string& key, const std::string& part) {
    std::string t = kCsvMapping;
    const auto at = t.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    t.replace(at, from.size(), to);
    const std::string p = dir.Write("bad.yaml", t);
    ExpectInputError([&] { ReadImportMapping(p); }, {p, 0, 0, key, part});
  };
  bad("robot: bench_bot", "robto: bench_bot", "robto", "unknown key");
  bad("side: left, unit: deg }", "unit: deg }", "csv.files[0].channels[0].side", "which wheel side");
  bad("unit: mA }", "unit: V }", "csv.files[0].channels[2].unit", "'V' is not a unit of current");
  bad("unit: deg, sign: -1", "unit: deg, sign: 2", "csv.files[0].channels[1].sign", "expected 1 or -1");
  bad("quantity: imu_yaw_rate", "quantity: gyro", "csv.files[1].channels[0].quantity", "'gyro' is not one of");
  bad("rate_hz: 10", "rate_hz: -10", "rate_hz", "positive");
  bad("rate_hz: 10", "rate_hz: 10\nperiod_s: 0.1", "period_s", "one of them");
  bad("\"enc_{run}.txt\"", "\"enc.txt\"", "csv.files[0].name", "holds '{run}' once");
  bad("wheel_angle, side: left", "wheel_speed, side: left", "csv.files[0].channels[0].unit", "'deg' is not a unit of wheel_speed");
  bad("quantity: current, side: right, unit: mA", "quantity: current, side: left, unit: mA", "csv.files[0].channels[3]",
      "column 'current_left_A' is already fed by csv.files[0].channels[2]");
  bad("\"wmrid-import-mapping 1\"", "\"wmrid-import-mapping 2\"", "format", "unsupported format");
  const std::string good = dir.Write("good.yaml", kCsvMapping);
  const ImportMapping m = ReadImportMapping(good);
  EXPECT_DOUBLE_EQ(m.period_s, 0.1);
  ASSERT_EQ(m.files.size(), 2u);
  EXPECT_EQ(m.files[0].delimiter, ';');
  EXPECT_EQ(m.files[0].data_line, 4);
  EXPECT_DOUBLE_EQ(m.files[0].channels[1].factor, -std::acos(-1.0) / 180);
  EXPECT_EQ(m.files[0].channels[1].column, "wheel_right_rad");
  EXPECT_EQ(m.files[1].channels[0].resample, Resample::kLinear);
}

// ---------------------------------------------------------------- quality

QualityInput Channel(const std::string& column, const std::string& quantity, const std::string& side, std::vector<double> v,
                     double period = 0.1) {
  QualityInput q;
  q.column = column;
  q.source = "f.csv:" + column;
  q.quantity = quantity;
  q.side = side;
  q.value = std::move(v);
  for (std::size_t i = 0; i < q.value.size(); ++i) {
    q.t_s.push_back(static_cast<double>(i) * period);
    q.label.push_back(static_cast<long long>(i) + 2);
  }
  return q;
}

TEST(Quality, FindsQuantizationDropoutsUnsignedCurrentsSaturationAndGaps) {
  // Wheel speed on a 0.05 lattice, reversing between samples 10 and 19.
  std::vector<double> w, cur, imu;
  for (int i = 0; i < 100; ++i) {
    const double s = (i >= 10 && i < 20) ? -1.0 : 1.0;
    w.push_back(s * 0.05 * (1 + i % 5));
    cur.push_back(i == 5 || i == 6 || i == 30 ? 0.0 : 0.59 + 0.13 * (i % 4));  // unsigned, biased, dropouts
    imu.push_back(std::sin(0.37 * i) * 0.123456789);
  }
  for (int i = 33; i < 37; ++i) cur[static_cast<std::size_t>(i)] = 25.0;  // clamped at the peak
  cur[20] = 25.0;  // one sample at the peak is not saturation
  QualityInput ql = Channel("current_left_A", "current", "left", cur);
  QualityInput wl = Channel("wheel_left_rad", "wheel_speed", "left", w);
  QualityInput im = Channel("imu_yaw_rate_radps", "imu_yaw_rate", "", imu, 0.01);
  im.t_s[25] += 0.002;                                // jitter
  for (std::size_t i = 30; i < im.t_s.size(); ++i) im.t_s[i] += 0.05;  // a gap after sample 29
  const QualityReport r = AssessQuality("run", {ql, wl, im});
  ASSERT_EQ(r.channels.size(), 3u);
  const ChannelQuality& c = r.channels[0];
  EXPECT_TRUE(c.quantized);
  EXPECT_NEAR(c.quantization_step, 0.13, 1e-9);
  EXPECT_EQ(c.zero_samples, 3u);
  ASSERT_EQ(c.zero_runs.size(), 2u);
  EXPECT_EQ(c.zero_runs[0].first_label, 7);
  EXPECT_EQ(c.zero_runs[0].last_label, 8);
  EXPECT_DOUBLE_EQ(c.zero_runs[1].t_first_s, 3.0);
  EXPECT_TRUE(c.unsigned_current);
  EXPECT_EQ(c.reverse_samples, 10u);
  ASSERT_EQ(c.reverse_runs.size(), 1u);
  EXPECT_EQ(c.reverse_runs[0].first, 10u);
  EXPECT_EQ(c.reverse_runs[0].last, 19u);
  ASSERT_EQ(c.saturation_runs.size(), 1u);
  EXPECT_EQ(c.saturation_value, 25.0);
  EXPECT_EQ(c.saturation_runs[0].first, 33u);
  EXPECT_EQ(c.saturation_runs[0].last, 36u);
  EXPECT_NEAR(c.rate_hz, 10, 1e-9);
  EXPECT_TRUE(c.gaps.empty());
  const ChannelQuality& ws = r.channels[1];
  EXPECT_TRUE(ws.quantized);
  EXPECT_NEAR(ws.quantization_step, 0.05, 1e-12);
  EXPECT_FALSE(ws.unsigned_current);
  const ChannelQuality& g = r.channels[2];
  EXPECT_FALSE(g.quantized);
  EXPECT_NEAR(g.rate_hz, 100, 1e-6);
  ASSERT_EQ(g.gaps.size(), 1u);
  EXPECT_EQ(g.gaps[0].first, 29u);
  EXPECT_EQ(g.gaps[0].last, 30u);
  EXPECT_NEAR(g.max_step_deviation_s, 0.05, 1e-12);
  EXPECT_GT(g.step_std_s, 0);
  // A signed current is not flagged.
  std::vector<double> signed_cur = cur;
  for (int i = 10; i < 20; ++i) signed_cur[static_cast<std::size_t>(i)] = -signed_cur[static_cast<std::size_t>(i)];
  const QualityReport s = AssessQuality("run", {Channel("current_left_A", "current", "left", signed_cur), wl});
  EXPECT_FALSE(s.channels[0].unsigned_current);
  const std::string text = FormatQualityText(r);
  EXPECT_NE(text.find("unsigned current: never negative while the left wheel turns backwards (10 samples: lines 12-21"), std::string::npos) << text;
  EXPECT_NE(text.find("quantized: step 0.13"), std::string::npos) << text;
  EXPECT_NE(text.find("time gaps (1): lines 31-32"), std::string::npos) << text;
  const std::string json = FormatQualityJson(r);
  EXPECT_NE(json.find("\"unsigned_current\":{\"unsigned\":true,\"reverse_samples\":10"), std::string::npos) << json;
  EXPECT_NE(json.find("\"dropouts\":{\"zero_samples\":3,\"runs\":[{\"first\":7,\"last\":8,\"samples\":2"), std::string::npos) << json;
  QualityInput broken = Channel("x", "extra", "", {1, 2, 3});
  broken.label.pop_back();
  EXPECT_THROW(AssessQuality("r", {broken}), std::invalid_argument);
}

// ---------------------------------------------------------------- BorealTC (real logs)

TEST(ImportBorealTC, EveryRunWithTheShippedMapping) {
  const std::string in = "../shared/real/borealtc";
  if (!std::filesystem::is_directory(in)) GTEST_SKIP() << in << " is absent: the BorealTC logs are not part of the project";
  ScratchDir dir;
  const ImportRequest req{"datasets/borealtc/mapping.yaml", in, dir.File("out")};
  ImportResult r = ImportRuns(req);
  // 7 + 10 + 13 + 1 + 14 + 27 pro_NN.csv files.
  ASSERT_EQ(r.runs.size(), 72u);
  std::set<std::string> without_imu, terrains;
  double current_step_min = INFINITY, current_step_max = 0;
  std::size_t fine_current = 0;
  std::size_t quantized_speed = 0, fine_speed = 0, few_speeds = 0, quantized_current = 0, dropouts = 0, unsigned_current = 0;
  const double speed_step = 1.0 / 127 / 0.13;
  for (const auto& run : r.runs) {
    terrains.insert(run.folder);
    if (!run.log.Extra("imu_yaw_rate_radps")) without_imu.insert(run.name);
    EXPECT_EQ(run.log.control_period_s, 1 / 6.5);
    for (const auto& c : run.quality.channels) {
      if (c.quantity == "wheel_speed" && c.quantized) {
        // The 1/127 m/s lattice, or a coarser one where a run holds few speeds.
        ++quantized_speed;
        const double multiple = c.quantization_step / speed_step;
        EXPECT_NEAR(multiple, std::round(multiple), 1e-6) << run.name << " " << c.column;
        fine_speed += std::round(multiple) == 1 ? 1 : 0;
      }
      if (c.quantity == "wheel_speed" && c.distinct_values < 5) ++few_speeds;
      if (c.quantity == "current") {
        if (c.quantized) {
          // Steps of about 0.13 A (0.59 A + k 0.13 A, printed to 0.01 A upstream), or a coarser
          // lattice of them where a run holds few currents.
          ++quantized_current;
          const double multiple = c.quantization_step / 0.1307;
          EXPECT_NEAR(multiple, std::round(multiple), 0.15) << run.name << " " << c.column << " " << c.quantization_step;
          if (std::round(multiple) == 1) {
            ++fine_current;
            current_step_min = std::min(current_step_min, c.quantization_step);
            current_step_max = std::max(current_step_max, c.quantization_step);
          }
        }
        dropouts += c.zero_runs.empty() ? 0 : 1;
        unsigned_current += c.unsigned_current ? 1 : 0;
        EXPECT_GE(c.min_value, 0) << run.name;
      }
    }
  }
  EXPECT_EQ(terrains, (std::set<std::string>{"ASPHALT", "FLOORING", "ICE", "MIXED", "SANDY_LOAM", "SNOW"}));
  EXPECT_EQ(without_imu, (std::set<std::string>{"FLOORING_04", "FLOORING_06", "ICE_01", "MIXED_00"}));
  // What the report finds on these files (printed for the README), against what the dataset's
  // README says: side speeds on the 1/127 m/s lattice, some runs with a handful of speeds,
  // currents in ~0.13 A steps, exact zeros, never negative.
  std::printf("BorealTC: %zu runs, %zu side-speed channels quantized (%zu on the 1/127 m/s lattice itself), %zu with < 5 "
              "distinct values; %zu current channels quantized (%zu in steps of %.4f-%.4f A), %zu with exact zeros, %zu unsigned "
              "while the wheel reverses\n",
              r.runs.size(), quantized_speed, fine_speed, few_speeds, quantized_current, fine_current, current_step_min,
              current_step_max, dropouts, unsigned_current);
  EXPECT_EQ(quantized_speed + few_speeds, 2 * r.runs.size());
  EXPECT_GT(fine_speed, r.runs.size());
  EXPECT_GT(few_speeds, 0u);
  EXPECT_GT(fine_current, r.runs.size() / 2);
  EXPECT_GT(dropouts, r.runs.size() / 2);
  EXPECT_GT(unsigned_current, 10u);
  for (const auto& run : r.runs) {
    if (!without_imu.count(run.name)) continue;
    ASSERT_FALSE(run.notes.empty()) << run.name;
    EXPECT_NE(run.notes[0].find("is absent: imported without its columns"), std::string::npos) << run.notes[0];
  }
  WriteImportedRuns(req, &r);
  const RunLog log = ReadRunLog(dir.File("out/ASPHALT_00.csv"));
  EXPECT_FALSE(log.has_dac());
  EXPECT_FALSE(log.has_desired());
  EXPECT_EQ(log.robot, "husky_a200");
  const std::string text = test::ReadAll(dir.File("out/ASPHALT_00.csv"));
  EXPECT_NE(text.find("# terrain: ASPHALT\n"), std::string::npos);
  EXPECT_NE(text.find("# robot_description: datasets/borealtc/husky.yaml\n"), std::string::npos);
  EXPECT_NE(text.find("# wheel_radius_m: 0.13\n# half_track_m: 0.275\n"), std::string::npos);
  // The grid is the upstream one: the first row's wheel speed (0.19685 m/s = 25/127) gives the
  // first angle step by the trapezoid rule.
  EXPECT_NEAR(log.wheel_left_rad[1], 0.5 / 6.5 * (25.0 + 30.0) / 127 / 0.13, 1e-12);
}

}  // namespace
}  // namespace wmrid
