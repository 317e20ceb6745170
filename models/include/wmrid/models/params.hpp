// RobotParams<T>: every physical parameter of a differential-drive WMR with two drive-only wheels,
// two swivel castors and an optional suspended pendulum load (thesis §3.5.2, §3.5.4, App. B, C).
//
// SI units, named in the field. Frames (thesis §3.3.2): vehicle frame 1n at the geometric centre G,
// n1 forward, n2 left, n3 up. The body's mass centre D is taken at G.
//
// One table, ForEachPhysical(), names every templated field with its dotted schema name
// (DESIGN.md §3) and its domain. The file readers, the writers, the identification's parameter
// blocks and their bounds all walk that table, so a name means the same thing everywhere.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

#include "wmrid/models/scalar.hpp"

namespace wmrid {

// Domain of one parameter: the closed interval it must lie in to make physical sense.
struct Domain {
  double lower;
  double upper;
  bool Contains(double v) const { return std::isfinite(v) && v >= lower && v <= upper; }
};

// Standard gravity (CGPM 1901), the default of RobotParams::site.gravity_mps2.
inline constexpr double kStandardGravity_mps2 = 9.80665;
// The local gravity of a site on the Earth's surface lies within this range (about 9.78 at the
// equator to 9.83 at the poles, less with altitude): a value outside it is a units or typing error.
inline constexpr Domain kSiteGravityDomain_mps2{9.7, 9.9};

template <typename T>
struct DriveParams {
  T torque_constant_Nm_per_A;                 // K_t, wheel side (gear included)
  std::array<T, 3> noload_forward_A;          // I0(w) = c0 + c1 w + c2 w^2 for w > 0 [A, A s, A s^2]
  std::array<T, 3> noload_reverse_A;          // the same for w < 0 (c0 < 0)
  T amplifier_gain_A_per_V;                   // I = g V + o (current mode)
  T amplifier_offset_A;
  T peak_current_A;                           // clamp of the amplifier output
  T continuous_current_A;                     // checked, not clamped
  T gear_ratio;                               // motor turns per wheel turn
  T armature_resistance_ohm;
  T stiction_torque_Nm;                       // breakaway above the kinetic friction at rest
};

template <typename T>
struct LoadParams {
  bool present = false;                       // structural: not a differentiable parameter
  T mass_kg;                                  // m_E
  T arm_length_m;                             // z: pivot H to load centre E
  T pivot_height_m;                           // k: H above G along n3
  T pivot_offset_m;                           // i: H ahead of G along n1
  std::array<T, 3> inertia_kgm2;              // principal I1E (swing axis), I2E, I3E at E
  T pivot_damping_Nms;                        // viscous pivot friction, tau_E = -c u7
};

template <typename T>
struct RobotParams {
  struct {
    T wheel_radius_m;                         // r
    T half_track_m;                           // b: drive wheels at (0, +-b)
    T centre_height_m;                        // h: G above the floor
    T castor_base_m;                          // l: castor swivels at (+-l, 0)
    T castor_trail_m;                         // d
  } geometry;
  struct {
    T mass_kg;                                // m_D
    T yaw_inertia_kgm2;                       // I3D about n3 through G
  } body;
  struct {
    T mass_kg;                                // m_w, each drive wheel unit
    T spin_inertia_kgm2;                      // I2w about the axle, rotor reflected through the gear
    T yaw_inertia_kgm2;                       // I1w about a vertical axis through the wheel centre
  } wheel;
  LoadParams<T> load;
  struct {
    T rolling_coefficient;                    // C_f (Eq. 3.8)
    T speed_coefficient_s_per_m;              // D_f
  } tire;
  DriveParams<T> left;                        // Set_A / AMP_A on the CONCIC III
  DriveParams<T> right;                       // Set_B / AMP_B
  struct {
    // g, the site's local gravity: weight and the load's pendulum. Optional in a parameter file
    // (default standard gravity); not in ForEachPhysical, so never an identified parameter.
    T gravity_mps2 = T(kStandardGravity_mps2);
  } site;

  template <typename U>
  RobotParams<U> Cast() const;

  // Every field finite and inside its domain. `why`, if given, receives the first offending key.
  bool IsValid(std::string* why = nullptr) const;
};

// Parameters that never enter a derivative: sensors, disturbance, control period.
struct SensorParams {
  double wheel_encoder_lines = 1024;          // per motor turn, read in quadrature (x4)
  double swing_encoder_lines = 256;           // read in quadrature
  double swing_gear_ratio = 6;                // encoder turns per swing turn (1:6 step-up)
  double current_noise_A = 0.05;              // std of one read-back sample
  double current_average_samples = 16;        // block average (§7.3.1)
  double dac_bits = 12;
  double dac_range_V = 10;                    // bipolar +-range
};

struct DisturbanceParams {
  double torque_std_Nm = 0;                   // floor-disturbance torque per wheel (0 = off)
  double correlation_time_s = 0.5;            // first-order (Gauss-Markov) correlation time
};

struct ControlParams {
  double period_s = 0.1;                      // 10 Hz (§8.2.3)
};

// A whole parameter file.
struct RobotConfig {
  std::string robot = "concic3";
  std::string description;
  RobotParams<double> physical;
  SensorParams sensors;
  DisturbanceParams disturbance;
  ControlParams control;
};

namespace detail {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace detail

// Visits every templated field: f(const char* dotted_name, T* values, int count, Domain domain).
// The order is the schema order of DESIGN.md §3. `load.present` is not visited (it is structural).
template <typename P, typename F>
void ForEachPhysical(P& p, F&& f) {
  using detail::kInf;
  f("geometry.wheel_radius_m", &p.geometry.wheel_radius_m, 1, Domain{1e-3, 5.0});
  f("geometry.half_track_m", &p.geometry.half_track_m, 1, Domain{1e-3, 10.0});
  f("geometry.centre_height_m", &p.geometry.centre_height_m, 1, Domain{1e-3, 10.0});
  f("geometry.castor_base_m", &p.geometry.castor_base_m, 1, Domain{1e-3, 10.0});
  f("geometry.castor_trail_m", &p.geometry.castor_trail_m, 1, Domain{0.0, 1.0});
  f("body.mass_kg", &p.body.mass_kg, 1, Domain{1e-3, 1e5});
  f("body.yaw_inertia_kgm2", &p.body.yaw_inertia_kgm2, 1, Domain{1e-6, 1e5});
  f("wheel.mass_kg", &p.wheel.mass_kg, 1, Domain{0.0, 1e4});
  f("wheel.spin_inertia_kgm2", &p.wheel.spin_inertia_kgm2, 1, Domain{0.0, 1e3});
  f("wheel.yaw_inertia_kgm2", &p.wheel.yaw_inertia_kgm2, 1, Domain{0.0, 1e3});
  f("load.mass_kg", &p.load.mass_kg, 1, Domain{0.0, 1e4});
  f("load.arm_length_m", &p.load.arm_length_m, 1, Domain{0.0, 10.0});
  f("load.pivot_height_m", &p.load.pivot_height_m, 1, Domain{-10.0, 10.0});
  f("load.pivot_offset_m", &p.load.pivot_offset_m, 1, Domain{-10.0, 10.0});
  f("load.inertia_kgm2", p.load.inertia_kgm2.data(), 3, Domain{0.0, 1e4});
  f("load.pivot_damping_Nms", &p.load.pivot_damping_Nms, 1, Domain{0.0, 1e4});
  f("tire.rolling_coefficient", &p.tire.rolling_coefficient, 1, Domain{0.0, 1.0});
  f("tire.speed_coefficient_s_per_m", &p.tire.speed_coefficient_s_per_m, 1, Domain{0.0, 100.0});
  auto drive = [&f](const char* const* n, auto& d) {
    f(n[0], &d.torque_constant_Nm_per_A, 1, Domain{1e-6, 1e3});
    f(n[1], d.noload_forward_A.data(), 3, Domain{-kInf, kInf});
    f(n[2], d.noload_reverse_A.data(), 3, Domain{-kInf, kInf});
    f(n[3], &d.amplifier_gain_A_per_V, 1, Domain{1e-6, 1e3});
    f(n[4], &d.amplifier_offset_A, 1, Domain{-1e3, 1e3});
    f(n[5], &d.peak_current_A, 1, Domain{1e-3, 1e4});
    f(n[6], &d.continuous_current_A, 1, Domain{1e-3, 1e4});
    f(n[7], &d.gear_ratio, 1, Domain{1e-3, 1e4});
    f(n[8], &d.armature_resistance_ohm, 1, Domain{0.0, 1e3});
    f(n[9], &d.stiction_torque_Nm, 1, Domain{0.0, 1e3});
  };
  static const char* const kLeft[] = {
      "drive.left.torque_constant_Nm_per_A", "drive.left.noload_current_A.forward",
      "drive.left.noload_current_A.reverse", "drive.left.amplifier.gain_A_per_V",
      "drive.left.amplifier.offset_A", "drive.left.amplifier.peak_current_A",
      "drive.left.amplifier.continuous_current_A", "drive.left.gear_ratio",
      "drive.left.armature_resistance_ohm", "drive.left.stiction_torque_Nm"};
  static const char* const kRight[] = {
      "drive.right.torque_constant_Nm_per_A", "drive.right.noload_current_A.forward",
      "drive.right.noload_current_A.reverse", "drive.right.amplifier.gain_A_per_V",
      "drive.right.amplifier.offset_A", "drive.right.amplifier.peak_current_A",
      "drive.right.amplifier.continuous_current_A", "drive.right.gear_ratio",
      "drive.right.armature_resistance_ohm", "drive.right.stiction_torque_Nm"};
  drive(kLeft, p.left);
  drive(kRight, p.right);
}

// Visits the double-only fields of a RobotConfig the same way.
template <typename C, typename F>
void ForEachConfig(C& c, F&& f) {
  using detail::kInf;
  f("sensors.wheel_encoder_lines", &c.sensors.wheel_encoder_lines, 1, Domain{1, 1e7});
  f("sensors.swing_encoder_lines", &c.sensors.swing_encoder_lines, 1, Domain{1, 1e7});
  f("sensors.swing_gear_ratio", &c.sensors.swing_gear_ratio, 1, Domain{1e-3, 1e3});
  f("sensors.current_noise_A", &c.sensors.current_noise_A, 1, Domain{0, 100});
  f("sensors.current_average_samples", &c.sensors.current_average_samples, 1, Domain{1, 1e4});
  f("sensors.dac_bits", &c.sensors.dac_bits, 1, Domain{1, 24});
  f("sensors.dac_range_V", &c.sensors.dac_range_V, 1, Domain{1e-3, 1e3});
  f("disturbance.torque_std_Nm", &c.disturbance.torque_std_Nm, 1, Domain{0, 1e3});
  f("disturbance.correlation_time_s", &c.disturbance.correlation_time_s, 1, Domain{1e-6, 1e6});
  f("control.period_s", &c.control.period_s, 1, Domain{1e-5, 100});
}

template <typename T>
template <typename U>
RobotParams<U> RobotParams<T>::Cast() const {
  RobotParams<U> out;
  out.load.present = load.present;
  out.site.gravity_mps2 = U(site.gravity_mps2);
  // Walk both tables in lock step: same order, same counts.
  struct Slot {
    const T* src;
    int n;
  };
  std::array<Slot, 64> slots{};
  std::size_t k = 0;
  ForEachPhysical(*this, [&](const char*, const T* v, int n, Domain) { slots[k++] = {v, n}; });
  k = 0;
  ForEachPhysical(out, [&](const char*, U* v, int n, Domain) {
    for (int j = 0; j < n; ++j) v[j] = U(slots[k].src[j]);
    ++k;
  });
  return out;
}

template <typename T>
bool RobotParams<T>::IsValid(std::string* why) const {
  bool ok = true;
  ForEachPhysical(*this, [&](const char* name, const T* v, int n, Domain d) {
    if (!ok) return;
    for (int j = 0; j < n; ++j) {
      const double x = Value(v[j]);
      if (!d.Contains(x)) {
        ok = false;
        if (why) *why = std::string(name) + (n > 1 ? "[" + std::to_string(j) + "]" : "");
        return;
      }
    }
  });
  if (ok && Value(left.continuous_current_A) > Value(left.peak_current_A)) {
    ok = false;
    if (why) *why = "drive.left.amplifier.continuous_current_A";
  }
  if (ok && Value(right.continuous_current_A) > Value(right.peak_current_A)) {
    ok = false;
    if (why) *why = "drive.right.amplifier.continuous_current_A";
  }
  if (ok && !kSiteGravityDomain_mps2.Contains(Value(site.gravity_mps2))) {
    ok = false;
    if (why) *why = "site.gravity_mps2";
  }
  return ok;
}

}  // namespace wmrid
