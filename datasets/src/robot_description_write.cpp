// Writing a robot description (robot_description_write.hpp).
#include "wmrid/datasets/robot_description_write.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/error.hpp"

namespace wmrid {
namespace {

std::string Num(double v) {
  if (!std::isfinite(v)) throw std::invalid_argument("robot description: a value is not finite");
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string Quote(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

class Writer {
 public:
  explicit Writer(const std::map<std::string, std::string>& notes) : notes_(notes) {}
  void Line(int indent, const std::string& key, const std::string& value, const std::string& dotted = "") {
    os_ << std::string(static_cast<std::size_t>(3 * indent), ' ') << key << ":";
    if (!value.empty()) os_ << " " << value;
    const auto it = dotted.empty() ? notes_.end() : notes_.find(dotted);
    if (it != notes_.end()) os_ << "   # " << it->second;
    os_ << "\n";
  }
  void Num(int indent, const std::string& key, double v, const std::string& dotted) {
    Line(indent, key, ::wmrid::Num(v), dotted);
  }
  void Raw(const std::string& s) { os_ << s; }
  std::string str() const { return os_.str(); }

 private:
  const std::map<std::string, std::string>& notes_;
  std::ostringstream os_;
};

std::string List(std::initializer_list<double> v) {
  std::string s = "[ ";
  bool first = true;
  for (double x : v) s += (first ? "" : ", ") + Num(x), first = false;
  return s + " ]";
}

}  // namespace

std::string FormatRobotDescription(const RobotFile& f, const std::string& header_comment,
                                   const std::map<std::string, std::string>& notes) {
  const auto& d = f.model;
  Writer w(notes);
  w.Raw("%YAML:1.0\n---\n");
  std::istringstream hc(header_comment);
  for (std::string line; std::getline(hc, line);) w.Raw("# " + line + "\n");
  w.Line(0, "robot", Quote(f.robot));
  if (!f.description.empty()) w.Line(0, "description", Quote(f.description));
  w.Num(0, "gravity_mps2", d.gravity_mps2, "gravity_mps2");
  w.Line(0, "body", "");
  w.Num(1, "mass_kg", d.body.mass_kg, "body.mass_kg");
  w.Num(1, "yaw_inertia_kgm2", d.body.yaw_inertia_kgm2, "body.yaw_inertia_kgm2");
  w.Num(1, "centre_height_m", d.body.centre_height_m, "body.centre_height_m");
  w.Line(1, "centre_of_mass_m", List({d.body.com_m[0], d.body.com_m[1], d.body.com_m[2]}), "body.centre_of_mass_m");
  // The shared tire section: the first unit without a tire section of its own.
  int shared = -1;
  for (std::size_t c = 0; c < d.units.size(); ++c)
    if (c >= f.own_tire.size() || !f.own_tire[c]) {
      shared = static_cast<int>(c);
      break;
    }
  if (shared >= 0) {
    const auto& t = d.units[static_cast<std::size_t>(shared)].tire;
    w.Line(0, "tire", "");
    w.Num(1, "rolling_coefficient", t.rolling_coefficient, "tire.rolling_coefficient");
    w.Num(1, "speed_coefficient_s_per_m", t.speed_coefficient_s_per_m, "tire.speed_coefficient_s_per_m");
  }
  w.Line(0, "wheels", "");
  for (std::size_t c = 0; c < d.units.size(); ++c) {
    const auto& u = d.units[c];
    const std::string k = "wheels." + u.name + ".";
    w.Line(1, u.name, "");
    w.Line(2, "type", robot::UnitTypeName(u.type));
    w.Line(2, "position_m", List({u.x_m, u.y_m}), k + "position_m");
    w.Num(2, "radius_m", u.radius_m, k + "radius_m");
    if (robot::HasFixedHeading(u.type)) {
      w.Num(2, "heading_rad", u.heading_rad, k + "heading_rad");
      w.Num(2, "mass_kg", u.mass_kg, k + "mass_kg");
      w.Num(2, "spin_inertia_kgm2", u.spin_inertia_kgm2, k + "spin_inertia_kgm2");
      w.Num(2, "yaw_inertia_kgm2", u.yaw_inertia_kgm2, k + "yaw_inertia_kgm2");
    }
    if (robot::IsSteered(u.type) || u.type == robot::UnitType::kCastor) w.Num(2, "offset_m", u.offset_m, k + "offset_m");
    if (u.drive >= 0) w.Line(2, "drive", d.drive_names[static_cast<std::size_t>(u.drive)]);
    if (u.steer >= 0) w.Line(2, "steer", d.drive_names[static_cast<std::size_t>(u.steer)]);
    if (c < f.own_tire.size() && f.own_tire[c]) {
      w.Line(2, "tire", "");
      w.Num(3, "rolling_coefficient", u.tire.rolling_coefficient, k + "tire.rolling_coefficient");
      w.Num(3, "speed_coefficient_s_per_m", u.tire.speed_coefficient_s_per_m, k + "tire.speed_coefficient_s_per_m");
    }
    if (u.type == robot::UnitType::kSlipping) {
      w.Line(2, "lateral_friction", "");
      w.Num(3, "coulomb_coefficient", u.lateral.coulomb_coefficient, k + "lateral_friction.coulomb_coefficient");
      w.Num(3, "viscous_Ns_per_m", u.lateral.viscous_Ns_per_m, k + "lateral_friction.viscous_Ns_per_m");
      w.Num(3, "smoothing_speed_mps", u.lateral.smoothing_speed_mps, k + "lateral_friction.smoothing_speed_mps");
    }
  }
  if (d.load.present) {
    const auto& l = d.load;
    w.Line(0, "load", "");
    w.Line(1, "present", "true");
    w.Num(1, "mass_kg", l.mass_kg, "load.mass_kg");
    w.Num(1, "arm_length_m", l.arm_length_m, "load.arm_length_m");
    w.Num(1, "pivot_height_m", l.pivot_height_m, "load.pivot_height_m");
    w.Num(1, "pivot_offset_m", l.pivot_offset_m, "load.pivot_offset_m");
    w.Line(1, "inertia_kgm2", List({l.inertia_kgm2[0], l.inertia_kgm2[1], l.inertia_kgm2[2]}), "load.inertia_kgm2");
    w.Num(1, "pivot_damping_Nms", l.pivot_damping_Nms, "load.pivot_damping_Nms");
  }
  w.Line(0, "drives", "");
  for (std::size_t m = 0; m < d.drives.size(); ++m) {
    const auto& e = d.drives[m];
    const std::string k = "drives." + d.drive_names[m] + ".";
    w.Line(1, d.drive_names[m], "");
    w.Num(2, "torque_constant_Nm_per_A", e.torque_constant_Nm_per_A, k + "torque_constant_Nm_per_A");
    w.Line(2, "noload_current_A", "");
    w.Line(3, "forward", List({e.noload_forward_A[0], e.noload_forward_A[1], e.noload_forward_A[2]}));
    w.Line(3, "reverse", List({e.noload_reverse_A[0], e.noload_reverse_A[1], e.noload_reverse_A[2]}));
    w.Line(2, "amplifier", "");
    w.Num(3, "gain_A_per_V", e.amplifier_gain_A_per_V, k + "amplifier.gain_A_per_V");
    w.Num(3, "offset_A", e.amplifier_offset_A, k + "amplifier.offset_A");
    w.Num(3, "peak_current_A", e.peak_current_A, k + "amplifier.peak_current_A");
    w.Num(3, "continuous_current_A", e.continuous_current_A, k + "amplifier.continuous_current_A");
    w.Num(2, "gear_ratio", e.gear_ratio, k + "gear_ratio");
    w.Num(2, "armature_resistance_ohm", e.armature_resistance_ohm, k + "armature_resistance_ohm");
    w.Num(2, "stiction_torque_Nm", e.stiction_torque_Nm, k + "stiction_torque_Nm");
  }
  // Sensors, disturbance, control: every scalar key of DESIGN.md §3.
  RobotConfig cfg;
  cfg.sensors = f.sensors;
  cfg.disturbance = f.disturbance;
  cfg.control = f.control;
  std::string section;
  ForEachConfig(cfg, [&](const char* name, double* v, int count, Domain) {
    const std::string full(name);
    const std::string sec = full.substr(0, full.find('.'));
    if (count != 1 || (sec != "sensors" && sec != "disturbance" && sec != "control")) return;
    if (sec != section) w.Line(0, sec, ""), section = sec;
    w.Num(1, full.substr(full.find('.') + 1), *v, full);
  });
  return w.str();
}

void WriteRobotDescription(const std::string& path, const RobotFile& file, const std::string& header_comment,
                           const std::map<std::string, std::string>& notes) {
  const auto dot = path.rfind('.');
  const std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  if (ext != "yaml" && ext != "yml") {
    throw InputError(path, 0, 0, "", "an identified description is written as YAML: use .yaml or .yml");
  }
  WriteFileAtomic(path, FormatRobotDescription(file, header_comment, notes));
}

}  // namespace wmrid
