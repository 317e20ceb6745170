#include "wmrid/datasets/trajectory_files.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <opencv2/core.hpp>

#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/structured_file.hpp"

namespace wmrid {

TrajectorySegment RestToRest(double along_m, double duration_s, double lateral_offset_m) {
  return {along_m, lateral_offset_m, duration_s, 0.0, 0.0};
}
TrajectorySegment RestToSpeed(double along_m, double duration_s, double end_speed_mps) {
  return {along_m, 0.0, duration_s, 0.0, end_speed_mps};
}
TrajectorySegment ConstantSpeed(double along_m, double duration_s) {
  const double v = along_m / duration_s;
  return {along_m, 0.0, duration_s, v, v};
}
TrajectorySegment SpeedToRest(double along_m, double duration_s, double start_speed_mps) {
  return {along_m, 0.0, duration_s, start_speed_mps, 0.0};
}

namespace {

std::string Num(double v) {
  if (std::isnan(v)) return "NaN";
  std::ostringstream os;
  os << v;
  return os.str();
}

class SpecReader {
 public:
  explicit SpecReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& message, int line = 0,
                         int column = 0) const {
    throw InputError(file_, line, column, key, message);
  }

  // Every key of the map must be one of `allowed`: a misspelt optional key is not ignored.
  void CheckKeys(const cv::FileNode& map, const std::string& prefix,
                 const std::vector<std::string>& allowed) const {
    for (const std::string& k : map.keys()) {
      if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
        std::string list;
        for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
        Fail(prefix + k, "unknown key; expected one of: " + list);
      }
    }
  }

  double Number(const cv::FileNode& map, const std::string& key, const std::string& dotted) const {
    const cv::FileNode n = map[key];
    if (n.empty() || n.isNone()) Fail(dotted, "missing key");
    if (!n.isInt() && !n.isReal()) Fail(dotted, "expected a number");
    const double v = n.real();
    if (!std::isfinite(v)) Fail(dotted, "must be finite, got " + Num(v));
    return v;
  }

  double Positive(const cv::FileNode& map, const std::string& key,
                  const std::string& dotted) const {
    const double v = Number(map, key, dotted);
    if (!(v > 0.0)) Fail(dotted, "must be > 0, got " + Num(v));
    return v;
  }

  std::string String(const cv::FileNode& map, const std::string& key,
                     const std::string& dotted) const {
    const cv::FileNode n = map[key];
    if (n.empty() || n.isNone()) Fail(dotted, "missing key");
    if (!n.isString()) Fail(dotted, "expected a string");
    return n.string();
  }

  LoadSpec Load(const cv::FileNode& n) const {
    if (!n.isMap()) Fail("load", "expected a map {mass_kg, arm_length_m, pivot_height_m}");
    CheckKeys(n, "load.", {"present", "mass_kg", "arm_length_m", "pivot_height_m"});
    LoadSpec load;
    load.present = true;
    if (!n["present"].empty()) {
      const cv::FileNode p = n["present"];
      if (!p.isInt() || (int(p) != 0 && int(p) != 1)) Fail("load.present", "expected 0 or 1");
      load.present = int(p) == 1;
    }
    if (!load.present) return load;
    load.mass_kg = Positive(n, "mass_kg", "load.mass_kg");
    load.arm_length_m = Positive(n, "arm_length_m", "load.arm_length_m");
    load.pivot_height_m = Number(n, "pivot_height_m", "load.pivot_height_m");
    return load;
  }

  TrajectorySegment Segment(const cv::FileNode& n, const std::string& prefix) const {
    if (!n.isMap()) Fail(prefix.substr(0, prefix.size() - 1), "expected a map");
    CheckKeys(n, prefix, {"law", "length_m", "duration_s", "speed_mps"});
    const std::string law = String(n, "law", prefix + "law");
    const double length = Positive(n, "length_m", prefix + "length_m");
    const double duration = Positive(n, "duration_s", prefix + "duration_s");
    const bool has_speed = !n["speed_mps"].empty();
    if (law == "rest_to_rest") {
      if (has_speed) Fail(prefix + "speed_mps", "not used by rest_to_rest");
      return RestToRest(length, duration);
    }
    if (law == "constant_speed") {
      const TrajectorySegment g = ConstantSpeed(length, duration);
      if (has_speed) {
        const double v = Number(n, "speed_mps", prefix + "speed_mps");
        if (std::abs(v - g.start_speed_mps) > 1e-6 * std::max(1.0, v))
          Fail(prefix + "speed_mps", "is " + Num(v) + " but length_m / duration_s is " +
                                         Num(g.start_speed_mps));
      }
      return g;
    }
    if (law == "rest_to_speed" || law == "speed_to_rest") {
      const double v = Positive(n, "speed_mps", prefix + "speed_mps");
      return law == "rest_to_speed" ? RestToSpeed(length, duration, v)
                                    : SpeedToRest(length, duration, v);
    }
    Fail(prefix + "law", "unknown law '" + law +
                             "'; expected rest_to_rest, rest_to_speed, constant_speed or "
                             "speed_to_rest");
  }

  TrajectorySpec Read(const cv::FileNode& root, const std::string& default_name) const {
    if (!root.isMap()) Fail("", "expected a map at the top level");
    const std::string type = String(root, "type", "type");
    std::string name = default_name;
    if (!root["name"].empty()) name = String(root, "name", "name");
    LoadSpec load;
    if (!root["load"].empty()) load = Load(root["load"]);

    std::vector<TrajectorySegment> segments;
    std::string construct_key;
    if (type == "lane_change") {
      CheckKeys(root, "", {"type", "name", "load", "length_m", "offset_m", "duration_s"});
      const double length = Positive(root, "length_m", "length_m");
      const double offset = Number(root, "offset_m", "offset_m");
      const double duration = Positive(root, "duration_s", "duration_s");
      segments.push_back(RestToRest(length, duration, offset));
      construct_key = "duration_s";
    } else if (type == "straight") {
      CheckKeys(root, "", {"type", "name", "load", "segments"});
      const cv::FileNode list = root["segments"];
      if (list.empty() || list.isNone()) Fail("segments", "missing key");
      if (!list.isSeq() || list.size() == 0) Fail("segments", "expected a non-empty list");
      for (std::size_t i = 0; i < list.size(); ++i) {
        segments.push_back(Segment(list[static_cast<int>(i)],
                                   "segments[" + std::to_string(i) + "]."));
      }
      construct_key = "segments";
    } else {
      Fail("type", "unknown type '" + type + "'; expected lane_change or straight");
    }
    return TrajectorySpec{file_, name, std::move(segments), load, construct_key};
  }

 private:
  std::string file_;
};

std::string Stem(const std::string& path) {
  const std::size_t slash = path.find_last_of("/\\");
  std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  const std::size_t dot = base.find_last_of('.');
  return dot == std::string::npos || dot == 0 ? base : base.substr(0, dot);
}

}  // namespace

TrajectorySpec ReadTrajectorySpecFile(const std::string& path) {
  const SpecReader reader(path);
  const bool json = path.size() >= 5 && path.compare(path.size() - 5, 5, ".json") == 0;
  cv::FileStorage fs;
  OpenStructuredFile(path, json, &fs);
  return reader.Read(fs.root(), Stem(path));
}

DesiredTable ReadDesiredTable(const std::string& path) {
  const CsvTable t = ReadCsv(path, CsvReadOptions{{"t_s", "s_m", "psi_rad", "u1_mps", "u6_radps",
                                                   "du1_mps2", "du6_radps2"},
                                                  {},
                                                  2});
  const auto& ts = t.Column("t_s");
  const double dt = ts[1] - ts[0];
  if (ts[0] != 0.0) throw InputError(path, t.row_line[0], 1, "t_s", "the table must start at t_s = 0");
  if (!(dt > 0)) throw InputError(path, t.row_line[1], 1, "t_s", "t_s must increase");
  std::vector<DesiredState> rows(ts.size());
  for (std::size_t i = 0; i < ts.size(); ++i) {
    if (std::abs(ts[i] - static_cast<double>(i) * dt) > 1e-6 * dt * static_cast<double>(i + 1)) {
      throw InputError(path, t.row_line[i], 1, "t_s",
                       "t_s must be uniformly spaced (step " + FormatNumber(dt) + " s from the first rows)");
    }
    DesiredState& d = rows[i];
    d.t_s = static_cast<double>(i) * dt;
    d.s_m = t.Column("s_m")[i];
    d.psi_rad = t.Column("psi_rad")[i];
    d.u1_mps = t.Column("u1_mps")[i];
    d.u6_radps = t.Column("u6_radps")[i];
    d.du1_mps2 = t.Column("du1_mps2")[i];
    d.du6_radps2 = t.Column("du6_radps2")[i];
    if (t.Has("x_m")) d.x_m = t.Column("x_m")[i];
    if (t.Has("y_m")) d.y_m = t.Column("y_m")[i];
  }
  LoadSpec load;
  const char* keys[] = {"load_mass_kg", "load_arm_length_m", "load_pivot_height_m"};
  double v[3] = {0, 0, 0};
  int found = 0;
  for (int j = 0; j < 3; ++j) {
    if (auto m = t.Meta(keys[j])) {
      if (!ParseNumber(*m, &v[j]) || v[j] < 0) {
        throw InputError(path, t.MetaLine(keys[j]), 0, keys[j], "not a non-negative number: '" + *m + "'");
      }
      ++found;
    }
  }
  if (found != 0 && found != 3) {
    throw InputError(path, 0, 0, "load_mass_kg", "give all of load_mass_kg, load_arm_length_m, load_pivot_height_m or none");
  }
  if (found == 3 && v[0] > 0) load = LoadSpec{true, v[0], v[1], v[2]};
  return DesiredTable{t.Meta("trajectory").value_or(path), std::move(rows), load};
}

}  // namespace wmrid
