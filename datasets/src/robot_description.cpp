#include "wmrid/datasets/robot_description.hpp"

#include <cctype>
#include <cmath>
#include <map>
#include <opencv2/core.hpp>
#include <set>
#include <vector>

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
  throw InputError(path, 0, 0, "", "unsupported robot description extension '" + ext + "' (use .yaml, .yml or .json)");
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
  MapReader(const std::string& path, const cv::FileNode& node, std::string prefix)
      : path_(path), prefix_(std::move(prefix)) {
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
    return NumberOf(name, Require(name, "a number"), lo, hi);
  }
  double Number(const std::string& name, double lo, double hi, double fallback) {
    return Has(name) ? NumberOf(name, Node(name), lo, hi) : fallback;
  }
  std::vector<double> Numbers(const std::string& name, int count, double lo, double hi) {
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
    return static_cast<std::string>(n);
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
  MapReader Sub(const std::string& name) { return MapReader(path_, Require(name, "a map"), Key(name)); }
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
};

// The old CONCIC III parameter schema's top-level keys and where their values live now.
void RejectOldSchema(const std::string& path, const MapReader& top) {
  static const std::map<std::string, std::string> kOld = {
      {"geometry", "geometry.* is now per unit: wheels.<unit>.radius_m, wheels.<unit>.position_m "
                   "(half track, castor base), wheels.<castor>.offset_m (trail) and body.centre_height_m"},
      {"wheel", "wheel.* is now per unit: wheels.<unit>.mass_kg, .spin_inertia_kgm2, .yaw_inertia_kgm2"},
      {"drive", "drive.<side>.* is now drives.<motor>.* (the same keys), named by the units' drive: entries"},
  };
  for (const std::string& name : top.Order()) {
    const auto it = kOld.find(name);
    if (it != kOld.end()) {
      throw InputError(path, 0, 0, name,
                       "old CONCIC III parameter schema: " + it->second +
                           " (datasets/robots/concic3.yaml is the nominal set in this schema; see datasets/robots/README.md)");
    }
  }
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
  MapReader top(path, root, "");
  RejectOldSchema(path, top);
  RobotFile out;
  robot::RobotDescription<double>& d = out.model;
  out.robot = top.String("robot");
  if (out.robot.empty()) throw InputError(path, 0, 0, "robot", "must not be empty");
  d.name = out.robot;
  if (top.Has("description")) out.description = top.String("description");
  d.gravity_mps2 = top.Number("gravity_mps2", 0, 100, robot::kStandardGravity_mps2);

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
    if (d.load.present) {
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
  }
  if (!d.load.present) {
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
  top.Finish();

  robot::DescriptionProblem prob;
  if (robot::FindProblem(d, &prob)) {
    const std::string key = prob.unit >= 0 ? "wheels." + d.units[prob.unit].name + "." + prob.field : prob.field;
    const std::string who = prob.unit >= 0 ? "unit '" + d.units[prob.unit].name + "': " : "";
    throw InputError(path, 0, 0, key, who + prob.message);
  }
  return out;
}

}  // namespace wmrid
