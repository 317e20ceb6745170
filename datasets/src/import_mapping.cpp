// The import mapping file (import.hpp): YAML or JSON through OpenStructuredFile.
#include <cmath>
#include <map>
#include <set>

#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/import.hpp"
#include "wmrid/datasets/structured_file.hpp"

namespace wmrid {
namespace {

struct QuantityInfo {
  std::string column;     // with "{side}" for wheel quantities
  std::string dimension;  // of its SI unit
  Resample resample;
  bool sided;
};

const std::map<std::string, QuantityInfo>& Quantities() {
  static const std::map<std::string, QuantityInfo> q = {
      {"wheel_angle", {"wheel_{side}_rad", "angle", Resample::kLinear, true}},
      {"wheel_speed", {"wheel_{side}_rad", "angular_speed", Resample::kLinear, true}},
      {"current", {"current_{side}_A", "current", Resample::kLinear, true}},
      {"dac", {"dac_{side}_V", "voltage", Resample::kHold, true}},
      {"swing_angle", {"swing_rad", "angle", Resample::kLinear, false}},
      {"imu_roll_rate", {"imu_roll_rate_radps", "angular_speed", Resample::kMean, false}},
      {"imu_pitch_rate", {"imu_pitch_rate_radps", "angular_speed", Resample::kMean, false}},
      {"imu_yaw_rate", {"imu_yaw_rate_radps", "angular_speed", Resample::kMean, false}},
      {"imu_accel_forward", {"imu_accel_forward_mps2", "acceleration", Resample::kMean, false}},
      {"imu_accel_lateral", {"imu_accel_lateral_mps2", "acceleration", Resample::kMean, false}},
      {"imu_accel_vertical", {"imu_accel_vertical_mps2", "acceleration", Resample::kMean, false}},
      {"cmd_forward_speed", {"cmd_u1_mps", "speed", Resample::kHold, false}},
      {"cmd_yaw_rate", {"cmd_u6_radps", "angular_speed", Resample::kHold, false}},
      {"odom_forward_speed", {"odom_u1_mps", "speed", Resample::kLinear, false}},
      {"odom_yaw_rate", {"odom_u6_radps", "angular_speed", Resample::kLinear, false}},
      {"extra", {"", "", Resample::kLinear, false}},
  };
  return q;
}

struct UnitInfo {
  std::string dimension;
  double factor;  // to SI
};

const std::map<std::string, UnitInfo>& Units() {
  static const double kPi = std::acos(-1.0);
  static const std::map<std::string, UnitInfo> u = {
      {"s", {"time", 1}},           {"ms", {"time", 1e-3}},
      {"us", {"time", 1e-6}},       {"ns", {"time", 1e-9}},
      {"rad", {"angle", 1}},        {"deg", {"angle", kPi / 180}},
      {"rev", {"angle", 2 * kPi}},  {"rad/s", {"angular_speed", 1}},
      {"deg/s", {"angular_speed", kPi / 180}}, {"rpm", {"angular_speed", 2 * kPi / 60}},
      {"rps", {"angular_speed", 2 * kPi}},     {"m/s", {"speed", 1}},
      {"A", {"current", 1}},        {"mA", {"current", 1e-3}},
      {"V", {"voltage", 1}},        {"mV", {"voltage", 1e-3}},
      {"m/s2", {"acceleration", 1}}, {"g", {"acceleration", 9.80665}},
      {"1", {"", 1}},
  };
  return u;
}

std::string List(const std::set<std::string>& words) {
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : ", ") + w;
  return out;
}

// The shared typed reads, plus one channel of the mapping.
struct Reader : StructuredReader {
  ImportChannel Channel(const cv::FileNode& n, const std::string& key, bool bag, bool joint_state) const {
    Keys(n, key, {"column", "field", "quantity", "side", "unit", "scale", "sign", "resample", "name"});
    ImportChannel c;
    c.key = key;
    const char* src = bag ? "field" : "column";
    if (n[src].isNone()) Fail(Join(key, src), std::string("missing: the ") + (bag ? "message field" : "CSV column") + " to read");
    if (!n[bag ? "column" : "field"].isNone()) Fail(Join(key, bag ? "column" : "field"), bag ? "a bag channel names a 'field'" : "a CSV channel names a 'column'");
    c.source = Str(n[src], Join(key, src));
    std::set<std::string> qs;
    for (const auto& kv : Quantities()) qs.insert(kv.first);
    if (n["quantity"].isNone()) Fail(Join(key, "quantity"), "missing (one of: " + List(qs) + ")");
    c.quantity = OneOf(n["quantity"], Join(key, "quantity"), qs);
    const QuantityInfo& qi = Quantities().at(c.quantity);
    if (qi.sided && !joint_state) {
      if (n["side"].isNone()) Fail(Join(key, "side"), "missing: which wheel side (left or right) '" + c.quantity + "' belongs to");
      c.side = OneOf(n["side"], Join(key, "side"), {"left", "right"});
    } else if (!n["side"].isNone()) {
      Fail(Join(key, "side"), joint_state ? "the sides of a JointState come from left_wheel_names and right_wheel_names"
                                          : "'" + c.quantity + "' has no wheel side");
    }
    if (joint_state && !qi.sided) Fail(Join(key, "quantity"), "a JointState field is a wheel quantity (wheel_angle, wheel_speed, current, dac)");
    if (c.quantity == "extra") {
      if (n["name"].isNone()) Fail(Join(key, "name"), "missing: the run-log column of an 'extra' channel");
      c.column = Str(n["name"], Join(key, "name"));
      static const std::set<std::string> taken = {"t_s", "wheel_left_rad", "wheel_right_rad", "dac_left_V", "dac_right_V",
                                                  "current_left_A", "current_right_A", "swing_rad", "s_d_m", "psi_d_rad",
                                                  "u1_d_mps", "u6_d_radps"};
      if (taken.count(c.column) || c.column.empty() || c.column[0] == '#' ||
          c.column.find_first_of(",\"\n\r") != std::string::npos) {
        Fail(Join(key, "name"), "'" + c.column + "' cannot be an extra column's name (a standard column, or not a plain name)");
      }
    } else {
      if (!n["name"].isNone()) Fail(Join(key, "name"), "only an 'extra' channel names its column");
      c.column = qi.column;
      const auto at = c.column.find("{side}");
      if (at != std::string::npos && !c.side.empty()) c.column.replace(at, 6, c.side);
    }
    std::set<std::string> us;
    for (const auto& kv : Units()) us.insert(kv.first);
    if (n["unit"].isNone()) Fail(Join(key, "unit"), "missing (one of: " + List(us) + ")");
    c.unit = Str(n["unit"], Join(key, "unit"));
    double unit_factor = 1;
    const auto u = Units().find(c.unit);
    if (c.quantity != "extra") {
      if (u == Units().end()) Fail(Join(key, "unit"), "'" + c.unit + "' is not one of: " + List(us));
      unit_factor = u->second.factor;
      const bool speed_for_wheel = c.quantity == "wheel_speed" && u->second.dimension == "speed";
      if (u->second.dimension != qi.dimension && !speed_for_wheel) {
        Fail(Join(key, "unit"), "'" + c.unit + "' is not a unit of " + c.quantity + " (" + qi.dimension + ")");
      }
    } else if (u != Units().end()) {
      unit_factor = u->second.factor;
    }
    const double scale = n["scale"].isNone() ? 1.0 : Num(n["scale"], Join(key, "scale"));
    if (scale == 0) Fail(Join(key, "scale"), "must not be 0");
    double sign = 1;
    if (!n["sign"].isNone()) {
      sign = Num(n["sign"], Join(key, "sign"));
      if (sign != 1 && sign != -1) Fail(Join(key, "sign"), "expected 1 or -1");
    }
    c.factor = sign * scale * unit_factor;
    c.resample = qi.resample;
    if (!n["resample"].isNone()) {
      const std::string r = OneOf(n["resample"], Join(key, "resample"), {"linear", "hold", "mean"});
      c.resample = r == "linear" ? Resample::kLinear : r == "hold" ? Resample::kHold : Resample::kMean;
    }
    c.integrate = c.quantity == "wheel_speed";
    if (c.integrate && c.resample != Resample::kLinear) Fail(Join(key, "resample"), "a wheel speed is resampled linearly, then integrated");
    return c;
  }
};

// The m/s wheel speeds need the radius: applied once it is known.
void ApplyWheelRadius(const Reader& rd, const ImportMapping& m, ImportChannel* c) {
  if (c->quantity != "wheel_speed" || Units().at(c->unit).dimension != "speed") return;
  if (!(m.wheel_radius_m > 0)) rd.Fail(c->key + ".unit", "a wheel speed in m/s needs wheel_radius (m) in the mapping");
  c->factor /= m.wheel_radius_m;
}

}  // namespace

ImportMapping ReadImportMapping(const std::string& path) {
  Reader rd;
  rd.path = path;
  rd.integers_as_words = true;  // a CSV column may be given by its number
  const bool json = path.size() > 5 && path.compare(path.size() - 5, 5, ".json") == 0;
  cv::FileStorage fs;
  OpenStructuredFile(path, json, &fs);
  const cv::FileNode root = fs.root();
  if (root.isNone() || root.empty()) rd.Fail("", "empty mapping file");
  rd.Keys(root, "", {"format", "robot", "robot_description", "period_s", "rate_hz", "wheel_radius", "wheel_separation",
                     "left_wheel_names", "right_wheel_names", "folder_metadata", "metadata", "csv", "rosbag2"});
  ImportMapping m;
  m.path = path;
  if (root["format"].isNone()) rd.Fail("format", std::string("missing: expected \"") + kImportMappingFormat + "\"");
  if (rd.Str(root["format"], "format") != kImportMappingFormat) {
    rd.Fail("format", "unsupported format '" + root["format"].string() + "' (expected '" + kImportMappingFormat + "')");
  }
  if (!root["robot"].isNone()) m.robot = rd.Str(root["robot"], "robot");
  if (!root["robot_description"].isNone()) m.robot_description = rd.Str(root["robot_description"], "robot_description");
  if (!root["folder_metadata"].isNone()) m.folder_metadata = rd.Str(root["folder_metadata"], "folder_metadata");
  const bool has_period = !root["period_s"].isNone(), has_rate = !root["rate_hz"].isNone();
  if (has_period == has_rate) rd.Fail("period_s", "give the control period as period_s or as rate_hz (one of them)");
  m.period_s = has_period ? rd.Pos(root["period_s"], "period_s") : 1 / rd.Pos(root["rate_hz"], "rate_hz");
  if (!root["wheel_radius"].isNone()) m.wheel_radius_m = rd.Pos(root["wheel_radius"], "wheel_radius");
  if (!root["wheel_separation"].isNone()) m.wheel_separation_m = rd.Pos(root["wheel_separation"], "wheel_separation");
  if (!root["left_wheel_names"].isNone()) m.left_wheel_names = rd.Words(root["left_wheel_names"], "left_wheel_names");
  if (!root["right_wheel_names"].isNone()) m.right_wheel_names = rd.Words(root["right_wheel_names"], "right_wheel_names");
  if (!root["metadata"].isNone()) {
    const cv::FileNode md = root["metadata"];
    if (!md.isMap()) rd.Fail("metadata", "expected a map of key: value");
    for (const auto& kv : md) {
      const std::string k = kv.name();
      m.metadata.emplace_back(k, kv.isString() ? kv.string() : rd.Str(kv, "metadata." + k));
    }
  }
  const bool csv = !root["csv"].isNone(), bag = !root["rosbag2"].isNone();
  if (csv == bag) rd.Fail("csv", "name the sources as 'csv' or as 'rosbag2' (one of them)");
  m.bag = bag;
  if (csv) {
    rd.Keys(root["csv"], "csv", {"files"});
    const cv::FileNode files = rd.Seq(root["csv"]["files"], "csv.files");
    for (std::size_t i = 0; i < files.size(); ++i) {
      const std::string key = "csv.files[" + std::to_string(i) + "]";
      const cv::FileNode f = files[static_cast<int>(i)];
      rd.Keys(f, key, {"name", "optional", "delimiter", "header_line", "data_line", "time", "channels"});
      ImportCsvFile file;
      file.key = key;
      if (f["name"].isNone()) rd.Fail(key + ".name", "missing: the file name pattern, with {run}");
      file.pattern = rd.Str(f["name"], key + ".name");
      const auto at = file.pattern.find("{run}");
      if (at == std::string::npos || file.pattern.find("{run}", at + 1) != std::string::npos ||
          file.pattern.find('/') != std::string::npos) {
        rd.Fail(key + ".name", "a file name pattern holds '{run}' once and no '/', got '" + file.pattern + "'");
      }
      if (!f["optional"].isNone()) file.optional = rd.Bool(f["optional"], key + ".optional");
      if (i == 0 && file.optional) rd.Fail(key + ".optional", "the first file defines the runs: it cannot be optional");
      if (!f["delimiter"].isNone()) {
        const std::string d = rd.Str(f["delimiter"], key + ".delimiter");
        const std::string dd = d == "\\t" || d == "tab" ? "\t" : d;
        if (dd.size() != 1 || dd == "\n" || dd == "\r" || dd == "#" || dd == "." || dd == "-" || (dd[0] >= '0' && dd[0] <= '9'))
          rd.Fail(key + ".delimiter", "expected one character (',', ';', ' ', 'tab'), got '" + d + "'");
        file.delimiter = dd[0];
      }
      if (!f["header_line"].isNone()) file.header_line = rd.Int(f["header_line"], key + ".header_line", 0, 1000);
      file.data_line = file.header_line + 1;
      if (!f["data_line"].isNone()) {
        file.data_line = rd.Int(f["data_line"], key + ".data_line", 1, 1000000);
        if (file.data_line <= file.header_line) rd.Fail(key + ".data_line", "the data start after the header line");
      }
      const std::string tk = key + ".time";
      if (f["time"].isNone()) rd.Fail(tk, "missing: {column, unit} or {sec, nsec}");
      rd.Keys(f["time"], tk, {"column", "unit", "sec", "nsec"});
      const cv::FileNode t = f["time"];
      if (!t["column"].isNone()) {
        if (!t["sec"].isNone() || !t["nsec"].isNone()) rd.Fail(tk, "either column (with unit) or sec and nsec");
        file.time_column = rd.Str(t["column"], tk + ".column");
        const std::string unit = t["unit"].isNone() ? "s" : rd.OneOf(t["unit"], tk + ".unit", {"s", "ms", "us", "ns"});
        file.time_factor = Units().at(unit).factor;
      } else {
        if (t["sec"].isNone() || t["nsec"].isNone()) rd.Fail(tk, "either column (with unit) or sec and nsec");
        if (!t["unit"].isNone()) rd.Fail(tk + ".unit", "sec and nsec columns have their units");
        file.time_sec_column = rd.Str(t["sec"], tk + ".sec");
        file.time_nsec_column = rd.Str(t["nsec"], tk + ".nsec");
      }
      const cv::FileNode ch = rd.Seq(f["channels"], key + ".channels");
      for (std::size_t j = 0; j < ch.size(); ++j) {
        ImportChannel c = rd.Channel(ch[static_cast<int>(j)], key + ".channels[" + std::to_string(j) + "]", false, false);
        ApplyWheelRadius(rd, m, &c);
        file.channels.push_back(std::move(c));
      }
      m.files.push_back(std::move(file));
    }
  } else {
    rd.Keys(root["rosbag2"], "rosbag2", {"topics"});
    const cv::FileNode topics = rd.Seq(root["rosbag2"]["topics"], "rosbag2.topics");
    for (std::size_t i = 0; i < topics.size(); ++i) {
      const std::string key = "rosbag2.topics[" + std::to_string(i) + "]";
      const cv::FileNode tn = topics[static_cast<int>(i)];
      rd.Keys(tn, key, {"topic", "type", "stamp", "optional", "channels"});
      ImportTopic t;
      t.key = key;
      if (tn["topic"].isNone()) rd.Fail(key + ".topic", "missing: the topic name");
      t.topic = rd.Str(tn["topic"], key + ".topic");
      if (!tn["type"].isNone()) {
        t.type = rd.OneOf(tn["type"], key + ".type",
                          {"sensor_msgs/msg/JointState", "geometry_msgs/msg/Twist", "geometry_msgs/msg/TwistStamped",
                           "nav_msgs/msg/Odometry", "sensor_msgs/msg/Imu"});
      }
      if (!tn["stamp"].isNone()) t.header_stamp = rd.OneOf(tn["stamp"], key + ".stamp", {"header", "receive"}) == "header";
      if (!tn["optional"].isNone()) t.optional = rd.Bool(tn["optional"], key + ".optional");
      const cv::FileNode ch = rd.Seq(tn["channels"], key + ".channels");
      const bool joint_state = t.type == "sensor_msgs/msg/JointState" ||
                               (t.type.empty() && !ch[0]["field"].isNone() && ch[0]["field"].isString() &&
                                (ch[0]["field"].string() == "position" || ch[0]["field"].string() == "velocity" ||
                                 ch[0]["field"].string() == "effort"));
      for (std::size_t j = 0; j < ch.size(); ++j) {
        ImportChannel c = rd.Channel(ch[static_cast<int>(j)], key + ".channels[" + std::to_string(j) + "]", true, joint_state);
        ApplyWheelRadius(rd, m, &c);
        t.channels.push_back(std::move(c));
      }
      m.topics.push_back(std::move(t));
    }
  }
  // Two channels feeding one column (a wheel angle and a wheel speed of one side, say) would
  // make the log depend on their order.
  std::map<std::string, std::string> seen;
  const auto check = [&](const ImportChannel& c, const std::string& side) {
    const std::string col = c.column.find("{side}") == std::string::npos
                                ? c.column
                                : c.column.substr(0, c.column.find("{side}")) + side + c.column.substr(c.column.find("{side}") + 6);
    const auto [it, fresh] = seen.emplace(col, c.key);
    if (!fresh) rd.Fail(c.key, "column '" + col + "' is already fed by " + it->second);
  };
  for (const auto& f : m.files)
    for (const auto& c : f.channels) check(c, c.side);
  for (const auto& t : m.topics)
    for (const auto& c : t.channels) {
      if (c.side.empty() && c.column.find("{side}") != std::string::npos) {
        check(c, "left");
        check(c, "right");
      } else {
        check(c, c.side);
      }
    }
  // Every log needs both wheels and both currents.
  for (const char* side : {"left", "right"}) {
    const std::string w = std::string("wheel_") + side + "_rad", i = std::string("current_") + side + "_A";
    if (!seen.count(w)) rd.Fail(m.bag ? "rosbag2.topics" : "csv.files", "no channel gives the " + std::string(side) + " wheel (wheel_angle or wheel_speed)");
    if (!seen.count(i)) rd.Fail(m.bag ? "rosbag2.topics" : "csv.files", "no channel gives the " + std::string(side) + " current");
  }
  return m;
}

}  // namespace wmrid
