#include "wmrid/datasets/robot_description.hpp"

#include <cctype>
#include <cmath>
#include <map>
#include <opencv2/core.hpp>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/structured_file.hpp"
#include "wmrid/models/robot/assembly.hpp"

namespace wmrid {
namespace {

using robot::UnitType;
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool IsJson(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  const auto dot = base.find_last_of('.');
  const std::string ext = dot == std::string::npos ? "" : Lower(base.substr(dot + 1));
  if (ext == "json") return true;
  if (ext == "yaml" || ext == "yml") return false;
  throw InputError(path, 0, 0, "", "unsupported parameter file extension '" + ext + "' (use .yaml, .yml or .json)");
}

std::string TypeName(const cv::FileNode& n) {
  if (n.isInt() || n.isReal()) return "a number";
  if (n.isString()) return "a string";
  if (n.isSeq()) return "a sequence";
  if (n.isMap()) return "a map";
  return "nothing";
}

std::string Show(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return FormatNumber(v);
}

// One map of the file: values by key, every key accounted for by Finish().
class MapReader {
 public:
  MapReader(const std::string& path, const cv::FileNode& node, std::string prefix,
            std::map<std::string, int>* numeric = nullptr)
      : path_(path), prefix_(std::move(prefix)), numeric_(numeric) {
    if (!node.isMap()) {
      throw InputError(path_, 0, 0, prefix_.empty() ? "" : prefix_,
                       prefix_.empty() ? "the top level must be a map of keys" : "expected a map, got " + TypeName(node));
    }
    for (auto it = node.begin(); it != node.end(); ++it) {
      const cv::FileNode c = *it;
      const std::string name = c.name();
      if (nodes_.count(name)) throw InputError(path_, 0, 0, Key(name), "duplicate key");
      nodes_[name] = c;
      order_.push_back(name);
    }
  }
  std::string Key(const std::string& name) const { return prefix_.empty() ? name : prefix_ + "." + name; }
  bool Has(const std::string& name) const { return nodes_.count(name) > 0; }
  const std::vector<std::string>& Order() const { return order_; }
  const cv::FileNode& Node(const std::string& name) {
    used_.insert(name);
    return nodes_.at(name);
  }
  cv::FileNode Require(const std::string& name, const std::string& what) {
    if (!Has(name)) throw InputError(path_, 0, 0, Key(name), "missing (" + what + ")");
    return Node(name);
  }
  double NumberOf(const std::string& name, const cv::FileNode& n, double lo, double hi, int element = -1) const {
    double v;
    if (n.isInt()) {
      v = static_cast<double>(static_cast<int>(n));
    } else if (n.isReal()) {
      v = static_cast<double>(n);
    } else {
      throw InputError(path_, 0, 0, Key(name), "expected a number, got " + TypeName(n));
    }
    const std::string where = element >= 0 ? "element " + std::to_string(element) + ": " : "";
    if (!std::isfinite(v)) throw InputError(path_, 0, 0, Key(name), where + "value " + Show(v) + " is not finite");
    if (v < lo || v > hi) {
      throw InputError(path_, 0, 0, Key(name),
                       where + "value " + Show(v) + " outside its domain [" + Show(lo) + ", " + Show(hi) + "]");
    }
    return v;
  }
  double Number(const std::string& name, double lo, double hi) {
    Record(name, 1);
    return NumberOf(name, Require(name, "a number"), lo, hi);
  }
  double Number(const std::string& name, double lo, double hi, double fallback) {
    if (!Has(name)) return fallback;
    Record(name, 1);
    return NumberOf(name, Node(name), lo, hi);
  }
  std::vector<double> Numbers(const std::string& name, int count, double lo, double hi) {
    Record(name, count);
    const cv::FileNode n = Require(name, "a sequence of " + std::to_string(count) + " numbers");
    if (!n.isSeq() || static_cast<int>(n.size()) != count) {
      throw InputError(path_, 0, 0, Key(name),
                       "expected a sequence of " + std::to_string(count) + " numbers, got " +
                           (n.isSeq() ? std::to_string(n.size()) + " elements" : TypeName(n)));
    }
    std::vector<double> v;
    int k = 0;
    for (auto it = n.begin(); it != n.end(); ++it) v.push_back(NumberOf(name, *it, lo, hi, k++));
    return v;
  }
  std::string String(const std::string& name) {
    const cv::FileNode n = Require(name, "a string");
    if (!n.isString()) throw InputError(path_, 0, 0, Key(name), "expected a string, got " + TypeName(n));
    const std::string v = static_cast<std::string>(n);
    // The writer escapes only \n and \t: other control characters would not be written back.
    for (char c : v) {
      if (static_cast<unsigned char>(c) < 0x20 && c != '\n' && c != '\t') {
        throw InputError(path_, 0, 0, Key(name), "control character in a string");
      }
    }
    return v;
  }
  bool Flag(const std::string& name) {
    const cv::FileNode n = Require(name, "true or false");
    if (n.isInt()) {
      const int v = static_cast<int>(n);
      if (v == 0 || v == 1) return v == 1;
    } else if (n.isString()) {
      const std::string s = static_cast<std::string>(n);
      if (s == "true" || s == "false") return s == "true";
    }
    throw InputError(path_, 0, 0, Key(name), "expected 0, 1, true or false");
  }
  MapReader Sub(const std::string& name) { return MapReader(path_, Require(name, "a map"), Key(name), numeric_); }
  void Finish() const {
    for (const std::string& name : order_) {
      if (!used_.count(name)) throw InputError(path_, 0, 0, Key(name), "unknown key");
    }
  }

 private:
  std::string path_;
  std::string prefix_;
  std::map<std::string, cv::FileNode> nodes_;
  std::vector<std::string> order_;
  std::set<std::string> used_;
  std::map<std::string, int>* numeric_;  // every numeric key of the file read so far, its count

  void Record(const std::string& name, int count) {
    if (numeric_) (*numeric_)[Key(name)] = count;
  }
};

// The first leaf below `n` as a dotted name ("geometry" + ".wheel_radius_m").
std::string FirstLeaf(const cv::FileNode& n, const std::string& prefix) {
  if (!n.isMap() || n.size() == 0) return prefix;
  const cv::FileNode c = *n.begin();
  return FirstLeaf(c, prefix + "." + c.name());
}

// A file of the old CONCIC III parameter schema: its first old key, named in this schema.
void RejectOldSchema(const std::string& path, MapReader& top) {
  for (const std::string& name : top.Order()) {
    if (name == "geometry" || name == "wheel" || name == "drive" || name == "site") {
      const std::string key = FirstLeaf(top.Node(name), name);
      throw InputError(path, 0, 0, key, OldSchemaMessage(key));
    }
  }
}

// The `std` map: every leaf a numeric key of the file, with as many non-negative values.
void ReadStd(const std::string& path, const cv::FileNode& n, const std::string& prefix,
             const std::map<std::string, int>& numeric, std::map<std::string, std::vector<double>>* out) {
  const std::string shown = "std" + (prefix.empty() ? "" : "." + prefix);
  if (!n.isMap()) throw InputError(path, 0, 0, shown, "expected a map, got " + TypeName(n));
  std::set<std::string> seen;
  for (auto it = n.begin(); it != n.end(); ++it) {
    const cv::FileNode c = *it;
    const std::string key = prefix.empty() ? c.name() : prefix + "." + c.name();
    if (!seen.insert(c.name()).second) throw InputError(path, 0, 0, "std." + key, "duplicate key");
    if (c.isMap()) {
      ReadStd(path, c, key, numeric, out);
      continue;
    }
    const auto k = numeric.find(key);
    if (k == numeric.end()) throw InputError(path, 0, 0, "std." + key, "names no numeric key of the description");
    std::vector<double> v;
    if (k->second == 1) {
      if (!(c.isInt() || c.isReal())) throw InputError(path, 0, 0, "std." + key, "expected a number, got " + TypeName(c));
      v.push_back(c.isInt() ? static_cast<double>(static_cast<int>(c)) : static_cast<double>(c));
    } else {
      if (!c.isSeq() || static_cast<int>(c.size()) != k->second) {
        throw InputError(path, 0, 0, "std." + key, "expected a sequence of " + std::to_string(k->second) + " numbers");
      }
      for (auto e = c.begin(); e != c.end(); ++e) {
        const cv::FileNode x = *e;
        if (!(x.isInt() || x.isReal())) throw InputError(path, 0, 0, "std." + key, "expected numbers, got " + TypeName(x));
        v.push_back(x.isInt() ? static_cast<double>(static_cast<int>(x)) : static_cast<double>(x));
      }
    }
    for (double x : v) {
      if (!std::isfinite(x) || x < 0) {
        throw InputError(path, 0, 0, "std." + key, "standard deviation " + Show(x) + " is not a finite number >= 0");
      }
    }
    (*out)[key] = std::move(v);
  }
}

// Unit and motor names become dotted keys and CSV column names: letters, digits, '_' and '-'.
void CheckName(const std::string& path, const std::string& key, const std::string& name) {
  bool ok = !name.empty();
  for (char c : name) ok &= std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  if (!ok) throw InputError(path, 0, 0, key, "a name of letters, digits, '_' and '-' only");
}

bool ParseType(const std::string& s, UnitType* t) {
  static const std::map<std::string, UnitType> kTypes = {
      {"steer_drive", UnitType::kSteerDrive}, {"steer_only", UnitType::kSteerOnly}, {"castor", UnitType::kCastor},
      {"drive", UnitType::kDrive},            {"fixed", UnitType::kFixed},          {"slipping", UnitType::kSlipping}};
  const auto it = kTypes.find(s);
  if (it == kTypes.end()) return false;
  *t = it->second;
  return true;
}

robot::TireFriction<double> ReadTire(MapReader m) {
  robot::TireFriction<double> t;
  t.rolling_coefficient = m.Number("rolling_coefficient", 0, 1);
  t.speed_coefficient_s_per_m = m.Number("speed_coefficient_s_per_m", 0, 100);
  m.Finish();
  return t;
}

DriveParams<double> ReadDrive(MapReader m) {
  DriveParams<double> d;
  d.torque_constant_Nm_per_A = m.Number("torque_constant_Nm_per_A", 1e-6, 1e3);
  {
    MapReader n = m.Sub("noload_current_A");
    const auto f = n.Numbers("forward", 3, -kInf, kInf);
    const auto r = n.Numbers("reverse", 3, -kInf, kInf);
    n.Finish();
    for (int i = 0; i < 3; ++i) d.noload_forward_A[i] = f[i], d.noload_reverse_A[i] = r[i];
  }
  {
    MapReader a = m.Sub("amplifier");
    d.amplifier_gain_A_per_V = a.Number("gain_A_per_V", 1e-6, 1e3);
    d.amplifier_offset_A = a.Number("offset_A", -1e3, 1e3);
    d.peak_current_A = a.Number("peak_current_A", 1e-3, 1e4);
    d.continuous_current_A = a.Number("continuous_current_A", 1e-3, 1e4);
    if (d.continuous_current_A > d.peak_current_A) {
      throw InputError("", 0, 0, a.Key("continuous_current_A"), "");  // replaced below with the path
    }
    a.Finish();
  }
  d.gear_ratio = m.Number("gear_ratio", 1e-3, 1e4);
  d.armature_resistance_ohm = m.Number("armature_resistance_ohm", 0, 1e3);
  d.stiction_torque_Nm = m.Number("stiction_torque_Nm", 0, 1e3);
  m.Finish();
  return d;
}

}  // namespace

RobotFile ReadRobotDescription(const std::string& path) {
  cv::FileStorage fs;
  OpenStructuredFile(path, IsJson(path), &fs);
  const cv::FileNode root = fs.root();
  if (root.isNone() || (root.isMap() && root.size() == 0)) throw InputError(path, 0, 0, "", "empty robot description");
  std::map<std::string, int> numeric;
  MapReader top(path, root, "", &numeric);
  RejectOldSchema(path, top);
  RobotFile out;
  robot::RobotDescription<double>& d = out.model;
  out.robot = top.String("robot");
  if (out.robot.empty()) throw InputError(path, 0, 0, "robot", "must not be empty");
  d.name = out.robot;
  if (top.Has("description")) out.description = top.String("description");
  if (top.Has("gravity_mps2")) {
    const Domain& g = kSiteGravityDomain_mps2;
    const double v = top.NumberOf("gravity_mps2", top.Node("gravity_mps2"), -kInf, kInf);
    if (!g.Contains(v)) {
      throw InputError(path, 0, 0, "gravity_mps2",
                       "value " + Show(v) + " outside the range of local gravity on the Earth's surface [" +
                           Show(g.lower) + ", " + Show(g.upper) + "] m/s^2 (standard gravity " +
                           Show(robot::kStandardGravity_mps2) + ")");
    }
    d.gravity_mps2 = v;
  }

  {
    MapReader b = top.Sub("body");
    d.body.mass_kg = b.Number("mass_kg", 1e-3, 1e6);
    d.body.yaw_inertia_kgm2 = b.Number("yaw_inertia_kgm2", 0, 1e6);
    d.body.centre_height_m = b.Number("centre_height_m", 1e-3, 100);
    if (b.Has("centre_of_mass_m")) {
      const auto c = b.Numbers("centre_of_mass_m", 3, -100, 100);
      d.body.com_m = {c[0], c[1], c[2]};
    }
    b.Finish();
  }
  bool shared_tire = false;
  robot::TireFriction<double> tire;
  if (top.Has("tire")) {
    tire = ReadTire(top.Sub("tire"));
    shared_tire = true;
  }

  // Drives first, so the units can name them.
  std::map<std::string, int> drive_index;
  {
    MapReader dr = top.Sub("drives");
    for (const std::string& name : dr.Order()) {
      CheckName(path, dr.Key(name), name);
      try {
        d.drives.push_back(ReadDrive(dr.Sub(name)));
      } catch (const InputError& e) {
        if (!e.file.empty()) throw;
        throw InputError(path, 0, 0, e.key, "continuous current exceeds the peak current");
      }
      drive_index[name] = static_cast<int>(d.drive_names.size());
      d.drive_names.push_back(name);
    }
    dr.Finish();
  }

  std::vector<std::string> unit_keys;
  {
    MapReader ws = top.Sub("wheels");
    for (const std::string& name : ws.Order()) {
      CheckName(path, ws.Key(name), name);
      MapReader w = ws.Sub(name);
      robot::WheelUnit<double> u;
      u.name = name;
      const std::string type = w.String("type");
      if (!ParseType(type, &u.type)) {
        throw InputError(path, 0, 0, w.Key("type"),
                         "unknown unit type '" + type +
                             "' (steer_drive, steer_only, castor, drive, fixed or slipping: thesis Table 3.1 and the slipping wheel)");
      }
      const auto pos = w.Numbers("position_m", 2, -100, 100);
      u.x_m = pos[0];
      u.y_m = pos[1];
      if (!w.Has("radius_m")) throw InputError(path, 0, 0, w.Key("radius_m"), "missing: the unit needs a radius");
      u.radius_m = w.Number("radius_m", 1e-4, 10);
      const bool steered = robot::IsSteered(u.type) || u.type == UnitType::kCastor;
      if (robot::HasFixedHeading(u.type)) {
        u.heading_rad = w.Number("heading_rad", -10, 10, 0.0);
        u.mass_kg = w.Number("mass_kg", 0, 1e5, 0.0);
        u.spin_inertia_kgm2 = w.Number("spin_inertia_kgm2", 0, 1e4, 0.0);
        u.yaw_inertia_kgm2 = w.Number("yaw_inertia_kgm2", 0, 1e4, 0.0);
      }
      if (steered) {
        if (!w.Has("offset_m")) {
          throw InputError(path, 0, 0, w.Key("offset_m"),
                           "missing: a " + type + " unit needs its trail (wheel centre behind the steer axis, > 0)");
        }
        u.offset_m = w.Number("offset_m", 0, 10);
      }
      for (const char* k : {"drive", "steer"}) {
        if (!w.Has(k)) continue;
        const std::string motor = w.String(k);
        const auto it = drive_index.find(motor);
        if (it == drive_index.end()) {
          throw InputError(path, 0, 0, w.Key(k), "drive '" + motor + "' is named but not described under drives");
        }
        (std::string(k) == "drive" ? u.drive : u.steer) = it->second;
      }
      out.own_tire.push_back(w.Has("tire"));
      if (w.Has("tire")) {
        u.tire = ReadTire(w.Sub("tire"));
      } else if (shared_tire) {
        u.tire = tire;
      } else {
        throw InputError(path, 0, 0, w.Key("tire"), "missing (no shared tire section either)");
      }
      if (u.type == UnitType::kSlipping) {
        MapReader lf = w.Sub("lateral_friction");
        u.lateral.coulomb_coefficient = lf.Number("coulomb_coefficient", 0, 10);
        u.lateral.viscous_Ns_per_m = lf.Number("viscous_Ns_per_m", 0, 1e6);
        u.lateral.smoothing_speed_mps = lf.Number("smoothing_speed_mps", 1e-6, 10);
        lf.Finish();
      }
      w.Finish();
      unit_keys.push_back(w.Key(""));
      d.units.push_back(u);
    }
    ws.Finish();
  }
  std::vector<int> used(d.drives.size(), 0);
  for (const auto& u : d.units) {
    if (u.drive >= 0) used[u.drive]++;
    if (u.steer >= 0) used[u.steer]++;
  }
  for (std::size_t m = 0; m < used.size(); ++m) {
    if (!used[m]) throw InputError(path, 0, 0, "drives." + d.drive_names[m], "described but no unit uses it");
  }

  if (top.Has("load")) {
    MapReader l = top.Sub("load");
    d.load.present = l.Flag("present");
    // Required with a load; without one, all or none (kept for a job that hangs the load back on).
    const bool values = d.load.present || l.Has("mass_kg");
    d.load.mass_kg = d.load.arm_length_m = d.load.pivot_height_m = d.load.pivot_offset_m = 0;
    d.load.inertia_kgm2 = {0, 0, 0};
    d.load.pivot_damping_Nms = 0;
    if (values) {
      d.load.mass_kg = l.Number("mass_kg", 0, 1e4);
      d.load.arm_length_m = l.Number("arm_length_m", 0, 10);
      d.load.pivot_height_m = l.Number("pivot_height_m", -10, 10);
      d.load.pivot_offset_m = l.Number("pivot_offset_m", -10, 10);
      const auto I = l.Numbers("inertia_kgm2", 3, 0, 1e4);
      d.load.inertia_kgm2 = {I[0], I[1], I[2]};
      d.load.pivot_damping_Nms = l.Number("pivot_damping_Nms", 0, 1e4);
    }
    l.Finish();
  } else {
    d.load.present = false;
    d.load.mass_kg = d.load.arm_length_m = d.load.pivot_height_m = d.load.pivot_offset_m = 0;
    d.load.inertia_kgm2 = {0, 0, 0};
    d.load.pivot_damping_Nms = 0;
  }

  // Sensors, disturbance, control: the DESIGN.md §3 names, each optional.
  RobotConfig cfg;
  std::map<std::string, MapReader> sections;
  for (const char* s : {"sensors", "disturbance", "control"}) {
    if (top.Has(s)) sections.emplace(s, top.Sub(s));
  }
  ForEachConfig(cfg, [&](const char* name, double* v, int count, Domain dom) {
    const std::string full(name);
    const std::string sec = full.substr(0, full.find('.'));
    const std::string key = full.substr(full.find('.') + 1);
    auto it = sections.find(sec);
    if (it == sections.end() || !it->second.Has(key)) return;
    if (count != 1) return;
    *v = it->second.Number(key, dom.lower, dom.upper);
  });
  for (auto& [name, m] : sections) m.Finish();
  out.sensors = cfg.sensors;
  out.disturbance = cfg.disturbance;
  out.control = cfg.control;
  if (top.Has("std")) ReadStd(path, top.Node("std"), "", numeric, &out.std);
  top.Finish();

  robot::DescriptionProblem prob;
  if (robot::FindProblem(d, &prob)) {
    const std::string key = prob.unit >= 0 ? "wheels." + d.units[prob.unit].name + "." + prob.field : prob.field;
    const std::string who = prob.unit >= 0 ? "unit '" + d.units[prob.unit].name + "': " : "";
    throw InputError(path, 0, 0, key, who + prob.message);
  }
  return out;
}

std::vector<NewName> NewNamesOfOldKey(const std::string& old_key) {
  const auto starts = [&](const char* p) { return old_key.rfind(p, 0) == 0; };
  const auto rest = [&](const char* p) { return old_key.substr(std::string(p).size()); };
  const auto units = [&](std::initializer_list<const char*> names, const std::string& leaf, int element) {
    std::vector<NewName> v;
    for (const char* n : names) v.push_back({"wheels." + std::string(n) + "." + leaf, element});
    return v;
  };
  if (old_key == "geometry.wheel_radius_m") return units({"left", "right", "front", "rear"}, "radius_m", -1);
  if (old_key == "geometry.half_track_m") return units({"left", "right"}, "position_m", 1);
  if (old_key == "geometry.centre_height_m") return {{"body.centre_height_m", -1}};
  if (old_key == "geometry.castor_base_m") return units({"front", "rear"}, "position_m", 0);
  if (old_key == "geometry.castor_trail_m") return units({"front", "rear"}, "offset_m", -1);
  if (old_key == "wheel.mass_kg" || old_key == "wheel.spin_inertia_kgm2" || old_key == "wheel.yaw_inertia_kgm2") {
    return units({"left", "right"}, rest("wheel."), -1);
  }
  if (starts("drive.left.") || starts("drive.right.")) return {{"drives." + rest("drive."), -1}};
  if (old_key == "site.gravity_mps2") return {{"gravity_mps2", -1}};
  if (old_key == "robot" || old_key == "description" || starts("body.") || starts("load.") || starts("tire.") ||
      starts("sensors.") || starts("disturbance.") || starts("control.")) {
    return {{old_key, -1}};
  }
  return {};
}

std::string OldSchemaMessage(const std::string& old_key) {
  const std::vector<NewName> names = NewNamesOfOldKey(old_key);
  std::string now;
  for (std::size_t k = 0; k < names.size(); ++k) {
    now += (k ? (k + 1 == names.size() ? " and " : ", ") : "") + std::string("'") + names[k].key +
           (names[k].element >= 0 ? "[" + std::to_string(names[k].element) + "]" : "") + "'";
  }
  return "old CONCIC III parameter schema: " +
         (now.empty() ? "this key has no place in the robot-description schema"
                      : "'" + old_key + "' is now " + now + " in the robot-description schema") +
         "; convert the file with `wmrid convert-params --in OLD --out NEW` (datasets/robots/README.md)";
}

namespace {

std::string RealText(double v, const std::string& key) {
  if (!std::isfinite(v)) throw std::invalid_argument("FormatRobotDescription: '" + key + "' is not finite");
  std::string s = FormatNumber(v);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::string RealsText(const double* v, int n, const std::string& key) {
  if (n == 1) return RealText(v[0], key);
  std::string s = "[";
  for (int j = 0; j < n; ++j) s += (j ? ", " : "") + RealText(v[j], key);
  return s + "]";
}

std::string QuotedText(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          throw std::invalid_argument("FormatRobotDescription: control character in a string");
        }
        out += c;
    }
  }
  return out + "\"";
}

struct TextNode {
  std::string name;
  std::string value;  // leaves only
  std::vector<TextNode> children;
};

void Insert(TextNode& root, const std::string& dotted, const std::string& value) {
  TextNode* at = &root;
  std::size_t start = 0;
  while (true) {
    const auto dot = dotted.find('.', start);
    const std::string part = dotted.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    TextNode* next = nullptr;
    for (TextNode& ch : at->children) {
      if (ch.name == part) next = &ch;
    }
    if (!next) {
      at->children.push_back({part, "", {}});
      next = &at->children.back();
    }
    at = next;
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  at->value = value;
}

void EmitYaml(const TextNode& n, int depth, std::string* out) {
  for (const TextNode& ch : n.children) {
    out->append(2 * depth, ' ');
    if (ch.children.empty()) {
      *out += ch.name + ": " + ch.value + "\n";
    } else {
      *out += ch.name + ":\n";
      EmitYaml(ch, depth + 1, out);
    }
  }
}

void EmitJson(const TextNode& n, int depth, std::string* out) {
  *out += "{\n";
  for (std::size_t i = 0; i < n.children.size(); ++i) {
    const TextNode& ch = n.children[i];
    out->append(2 * (depth + 1), ' ');
    *out += "\"" + ch.name + "\": ";
    if (ch.children.empty()) {
      *out += ch.value;
    } else {
      EmitJson(ch, depth + 1, out);
    }
    *out += i + 1 < n.children.size() ? ",\n" : "\n";
  }
  out->append(2 * depth, ' ');
  *out += "}";
}

// The file's leaves in the reader's order, and the numeric ones' element counts.
struct Leaves {
  std::vector<std::pair<std::string, std::string>> text;
  std::map<std::string, int> numeric;
  void Str(const std::string& k, const std::string& v) { text.emplace_back(k, QuotedText(v)); }
  // A non-finite value is an error only if it is written (a partial file's other fields may be unset).
  void Num(const std::string& k, const double* v, int n) {
    bool finite = true;
    for (int j = 0; j < n; ++j) finite &= std::isfinite(v[j]);
    text.emplace_back(k, finite ? RealsText(v, n, k) : std::string());
    numeric[k] = n;
  }
  void Num(const std::string& k, double v) { Num(k, &v, 1); }
};

bool SameTire(const robot::TireFriction<double>& a, const robot::TireFriction<double>& b) {
  return a.rolling_coefficient == b.rolling_coefficient && a.speed_coefficient_s_per_m == b.speed_coefficient_s_per_m;
}

Leaves DescriptionLeaves(const RobotFile& f) {
  const robot::RobotDescription<double>& d = f.model;
  Leaves L;
  L.Str("robot", f.robot);
  if (!f.description.empty()) L.Str("description", f.description);
  if (d.gravity_mps2 != robot::kStandardGravity_mps2 || f.std.count("gravity_mps2")) L.Num("gravity_mps2", d.gravity_mps2);
  L.Num("body.mass_kg", d.body.mass_kg);
  L.Num("body.yaw_inertia_kgm2", d.body.yaw_inertia_kgm2);
  L.Num("body.centre_height_m", d.body.centre_height_m);
  L.Num("body.centre_of_mass_m", d.body.com_m.data(), 3);
  const auto owns = [&](std::size_t k) { return k < f.own_tire.size() && f.own_tire[k]; };
  const robot::TireFriction<double>* shared = nullptr;
  for (std::size_t k = 0; k < d.units.size() && !shared; ++k) {
    if (!owns(k)) shared = &d.units[k].tire;
  }
  const bool tire_std = f.std.count("tire.rolling_coefficient") || f.std.count("tire.speed_coefficient_s_per_m");
  const robot::TireFriction<double>* written = shared ? shared : (tire_std && !d.units.empty() ? &d.units[0].tire : nullptr);
  if (written) {
    L.Num("tire.rolling_coefficient", written->rolling_coefficient);
    L.Num("tire.speed_coefficient_s_per_m", written->speed_coefficient_s_per_m);
  }
  for (std::size_t k = 0; k < d.units.size(); ++k) {
    const robot::WheelUnit<double>& u = d.units[k];
    const std::string w = "wheels." + u.name + ".";
    L.Str(w + "type", robot::UnitTypeName(u.type));
    const double pos[2] = {u.x_m, u.y_m};
    L.Num(w + "position_m", pos, 2);
    if (robot::HasFixedHeading(u.type) && (u.heading_rad != 0 || f.std.count(w + "heading_rad"))) {
      L.Num(w + "heading_rad", u.heading_rad);
    }
    L.Num(w + "radius_m", u.radius_m);
    if (robot::IsSteered(u.type) || u.type == UnitType::kCastor) L.Num(w + "offset_m", u.offset_m);
    if (robot::HasFixedHeading(u.type)) {
      L.Num(w + "mass_kg", u.mass_kg);
      L.Num(w + "spin_inertia_kgm2", u.spin_inertia_kgm2);
      L.Num(w + "yaw_inertia_kgm2", u.yaw_inertia_kgm2);
    }
    if (u.drive >= 0) L.Str(w + "drive", d.drive_names.at(u.drive));
    if (u.steer >= 0) L.Str(w + "steer", d.drive_names.at(u.steer));
    if (owns(k) || !shared || !SameTire(u.tire, *shared)) {
      L.Num(w + "tire.rolling_coefficient", u.tire.rolling_coefficient);
      L.Num(w + "tire.speed_coefficient_s_per_m", u.tire.speed_coefficient_s_per_m);
    }
    if (u.type == UnitType::kSlipping) {
      L.Num(w + "lateral_friction.coulomb_coefficient", u.lateral.coulomb_coefficient);
      L.Num(w + "lateral_friction.viscous_Ns_per_m", u.lateral.viscous_Ns_per_m);
      L.Num(w + "lateral_friction.smoothing_speed_mps", u.lateral.smoothing_speed_mps);
    }
  }
  const LoadParams<double>& l = d.load;
  L.text.emplace_back("load.present", l.present ? "true" : "false");
  const bool any = l.mass_kg != 0 || l.arm_length_m != 0 || l.pivot_height_m != 0 || l.pivot_offset_m != 0 ||
                   l.inertia_kgm2[0] != 0 || l.inertia_kgm2[1] != 0 || l.inertia_kgm2[2] != 0 ||
                   l.pivot_damping_Nms != 0;
  bool named = false;
  for (const auto& kv : f.std) named |= kv.first.rfind("load.", 0) == 0;
  if (l.present || any || named) {
    L.Num("load.mass_kg", l.mass_kg);
    L.Num("load.arm_length_m", l.arm_length_m);
    L.Num("load.pivot_height_m", l.pivot_height_m);
    L.Num("load.pivot_offset_m", l.pivot_offset_m);
    L.Num("load.inertia_kgm2", l.inertia_kgm2.data(), 3);
    L.Num("load.pivot_damping_Nms", l.pivot_damping_Nms);
  }
  for (std::size_t m = 0; m < d.drives.size(); ++m) {
    const DriveParams<double>& e = d.drives[m];
    const std::string p = "drives." + d.drive_names.at(m) + ".";
    L.Num(p + "torque_constant_Nm_per_A", e.torque_constant_Nm_per_A);
    L.Num(p + "noload_current_A.forward", e.noload_forward_A.data(), 3);
    L.Num(p + "noload_current_A.reverse", e.noload_reverse_A.data(), 3);
    L.Num(p + "amplifier.gain_A_per_V", e.amplifier_gain_A_per_V);
    L.Num(p + "amplifier.offset_A", e.amplifier_offset_A);
    L.Num(p + "amplifier.peak_current_A", e.peak_current_A);
    L.Num(p + "amplifier.continuous_current_A", e.continuous_current_A);
    L.Num(p + "gear_ratio", e.gear_ratio);
    L.Num(p + "armature_resistance_ohm", e.armature_resistance_ohm);
    L.Num(p + "stiction_torque_Nm", e.stiction_torque_Nm);
  }
  RobotConfig cfg;
  cfg.sensors = f.sensors;
  cfg.disturbance = f.disturbance;
  cfg.control = f.control;
  ForEachConfig(cfg, [&](const char* name, const double* v, int n, Domain) { L.Num(name, v, n); });
  return L;
}

}  // namespace

std::string FormatRobotDescription(const RobotFile& file, const std::string& ext,
                                   const std::vector<std::string>* only_keys) {
  std::string e = Lower(ext);
  if (!e.empty() && e.front() == '.') e.erase(0, 1);
  if (e != "yaml" && e != "yml" && e != "json") {
    throw std::invalid_argument("FormatRobotDescription: unsupported extension '" + ext + "'");
  }
  const Leaves L = DescriptionLeaves(file);
  const auto wanted = [&](const std::string& key) {
    if (!only_keys || key == "robot") return true;
    for (const std::string& k : *only_keys) {
      if (key == k || key.rfind(k + ".", 0) == 0) return true;
    }
    return false;
  };
  if (only_keys) {
    for (const std::string& k : *only_keys) {
      if (k == "description" || k == "gravity_mps2") continue;  // written when set
      bool found = false;
      for (const auto& [key, text] : L.text) found |= key == k || key.rfind(k + ".", 0) == 0;
      if (!found) throw std::invalid_argument("FormatRobotDescription: unknown key '" + k + "'");
    }
  }
  TextNode root;
  for (const auto& [key, text] : L.text) {
    if (!wanted(key)) continue;
    if (text.empty()) throw std::invalid_argument("FormatRobotDescription: '" + key + "' is not finite");
    Insert(root, key, text);
  }
  for (const auto& [key, values] : file.std) {
    const auto it = L.numeric.find(key);
    if (it == L.numeric.end()) throw std::invalid_argument("FormatRobotDescription: std of unknown key '" + key + "'");
    if (static_cast<int>(values.size()) != it->second) {
      throw std::invalid_argument("FormatRobotDescription: std of '" + key + "' has the wrong size");
    }
    for (double v : values) {
      if (!(v >= 0) || !std::isfinite(v)) throw std::invalid_argument("FormatRobotDescription: std of '" + key + "' is invalid");
    }
  }
  for (const auto& [key, text] : L.text) {  // std in the file's order
    const auto it = file.std.find(key);
    if (it != file.std.end() && wanted(key)) Insert(root, "std." + key, RealsText(it->second.data(), it->second.size(), key));
  }
  std::string out;
  if (e == "json") {
    EmitJson(root, 0, &out);
    out += "\n";
  } else {
    out = "%YAML:1.0\n---\n";
    EmitYaml(root, 0, &out);
  }
  return out;
}

void WriteRobotDescription(const std::string& path, const RobotFile& file, const std::vector<std::string>* only_keys) {
  const auto slash = path.find_last_of('/');
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  const auto dot = base.find_last_of('.');
  const std::string ext = dot == std::string::npos ? "" : base.substr(dot + 1);
  (void)IsJson(path);  // InputError for an unsupported extension
  WriteFileAtomic(path, FormatRobotDescription(file, ext, only_keys));
}

}  // namespace wmrid
