// RobotDescription<T>: any wheeled robot as the thesis's Chapter 3 builds it (§3.3-3.4): a body,
// wheel units of the Table 3.1 types plus a slipping wheel for skid steering, an optional
// suspended load (§3.4.7), the tire friction of Eq. 3.8 per unit, the drives (DAC-amplifier-motor
// chain per motor, DriveParams of params.hpp) and gravity. SI units, named in the field.
//
// Frames (thesis §3.3.2): vehicle frame 1n at the reference point G, n1 forward, n2 left, n3 up;
// G is `centre_height_m` above the floor. A unit's mount point (x_m, y_m) is its steer or swivel
// axis for steered units and castors with swivel, its wheel centre (above the contact) for fixed
// ones. A steered wheel's heading is its steer angle phi (a state); a fixed one's is heading_rad.
//
// Unit types and the constraints they impose (no slip at the contact, §3.3.1):
//   kSteerDrive  steer axis at the mount, wheel centre a trail `offset_m` (> 0, thesis x_w = -d)
//                behind it; steer and drive motors. phi_dot and theta_dot follow from the body's
//                speeds (Eq. 3.18, Delta_A = r x_w != 0), so it does not constrain the body.
//   kSteerOnly   the same without a drive motor (free-rolling wheel).
//   kCastor      castor with swivel, trail `offset_m`; aligned with its swivel point's velocity
//                (the quasi-static castor of the CONCIC III model, DESIGN.md §2); friction opposes
//                that velocity.
//   kDrive       drive-only wheel, fixed heading: no lateral slip (Eq. 3.30).
//   kFixed       castor without swivel: kDrive without a motor.
//   kSlipping    a fixed-heading wheel (driven or not) without the no-lateral-slip constraint:
//                its lateral force is a friction law of the lateral slip speed v (beyond the
//                thesis, for skid steering): F = -(mu Q3 sign_eps(v) + c v).
// Steered units and castors are massless here (as in all four case studies of §3.5); the mass and
// inertia of fixed-heading units (rotating part: mass at the wheel centre, spin inertia about the
// axle, yaw inertia about the vertical, equal to the other diametral one) enter the dynamics.
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <type_traits>
#include <vector>

#include "wmrid/models/params.hpp"
#include "wmrid/models/scalar.hpp"

namespace wmrid::robot {

using ::wmrid::kStandardGravity_mps2;
inline constexpr int kMaxUnits = 8;   // wheel units per robot
inline constexpr int kMaxMotors = 8;  // drive and steer motors per robot

// A scalar as another scalar type: double from a Jet takes its value, everything else converts.
template <typename U, typename T>
U ScalarCast(const T& x) {
  if constexpr (std::is_same_v<U, double>) {
    return Value(x);
  } else {
    return U(x);
  }
}

enum class UnitType { kSteerDrive, kSteerOnly, kCastor, kDrive, kFixed, kSlipping };

// File names of the types (datasets/robots/README.md).
inline const char* UnitTypeName(UnitType t) {
  switch (t) {
    case UnitType::kSteerDrive: return "steer_drive";
    case UnitType::kSteerOnly: return "steer_only";
    case UnitType::kCastor: return "castor";
    case UnitType::kDrive: return "drive";
    case UnitType::kFixed: return "fixed";
    case UnitType::kSlipping: return "slipping";
  }
  return "?";
}
inline bool IsSteered(UnitType t) { return t == UnitType::kSteerDrive || t == UnitType::kSteerOnly; }
inline bool HasFixedHeading(UnitType t) {
  return t == UnitType::kDrive || t == UnitType::kFixed || t == UnitType::kSlipping;
}
// Units whose contact forbids lateral slip of the body (constraint rows of Step 1).
inline bool ConstrainsBody(UnitType t) { return t == UnitType::kDrive || t == UnitType::kFixed; }

// Eq. 3.8: F = sign(v) C_f (1 + D_f |v|) Q3 at the contact, v the rolling speed.
template <typename T>
struct TireFriction {
  T rolling_coefficient = T(0);        // C_f [-]
  T speed_coefficient_s_per_m = T(0);  // D_f [s/m]
};

// Lateral friction of a slipping wheel: F = -(mu Q3 v / sqrt(v^2 + eps^2) + c v).
template <typename T>
struct LateralFriction {
  T coulomb_coefficient = T(0);        // mu [-]
  T viscous_Ns_per_m = T(0);           // c [N s/m]
  double smoothing_speed_mps = 0.01;   // eps: structural, not differentiated
};

template <typename T>
struct WheelUnit {
  std::string name;
  UnitType type = UnitType::kDrive;
  T x_m = T(0), y_m = T(0);            // mount point in the vehicle frame
  T heading_rad = T(0);                // fixed-heading units: wheel heading from n1 (0 = forward)
  T radius_m = T(0);                   // r > 0
  T offset_m = T(0);                   // steered units and castors: trail d > 0
  T mass_kg = T(0);                    // fixed-heading units: rotating part
  T spin_inertia_kgm2 = T(0);          // about the axle (rotor reflected through the gear)
  T yaw_inertia_kgm2 = T(0);           // about a vertical axis through the wheel centre
  TireFriction<T> tire;
  LateralFriction<T> lateral;          // kSlipping only
  int drive = -1;                      // index into drives of the wheel's drive motor, -1 none
  int steer = -1;                      // index into drives of the steer motor, -1 none
};

template <typename T>
struct BodyParams {
  T mass_kg = T(0);                    // m_D
  T yaw_inertia_kgm2 = T(0);           // I3D about n3 through D
  std::array<T, 3> com_m{T(0), T(0), T(0)};  // D relative to G in the vehicle frame
  T centre_height_m = T(0);            // h: G above the floor
};

template <typename T>
struct RobotDescription {
  std::string name;
  BodyParams<T> body;
  std::vector<WheelUnit<T>> units;
  LoadParams<T> load;                  // §3.4.7, as in params.hpp (pivot at (i, 0, k), swing about n1)
  std::vector<std::string> drive_names;
  std::vector<DriveParams<T>> drives;  // one per motor (drive or steer)
  T gravity_mps2 = T(kStandardGravity_mps2);

  template <typename U>
  RobotDescription<U> Cast() const {
    RobotDescription<U> o;
    o.name = name;
    o.body.mass_kg = ScalarCast<U>(body.mass_kg);
    o.body.yaw_inertia_kgm2 = ScalarCast<U>(body.yaw_inertia_kgm2);
    for (int i = 0; i < 3; ++i) o.body.com_m[i] = ScalarCast<U>(body.com_m[i]);
    o.body.centre_height_m = ScalarCast<U>(body.centre_height_m);
    for (const auto& u : units) {
      WheelUnit<U> w;
      w.name = u.name;
      w.type = u.type;
      w.x_m = ScalarCast<U>(u.x_m);
      w.y_m = ScalarCast<U>(u.y_m);
      w.heading_rad = ScalarCast<U>(u.heading_rad);
      w.radius_m = ScalarCast<U>(u.radius_m);
      w.offset_m = ScalarCast<U>(u.offset_m);
      w.mass_kg = ScalarCast<U>(u.mass_kg);
      w.spin_inertia_kgm2 = ScalarCast<U>(u.spin_inertia_kgm2);
      w.yaw_inertia_kgm2 = ScalarCast<U>(u.yaw_inertia_kgm2);
      w.tire.rolling_coefficient = ScalarCast<U>(u.tire.rolling_coefficient);
      w.tire.speed_coefficient_s_per_m = ScalarCast<U>(u.tire.speed_coefficient_s_per_m);
      w.lateral.coulomb_coefficient = ScalarCast<U>(u.lateral.coulomb_coefficient);
      w.lateral.viscous_Ns_per_m = ScalarCast<U>(u.lateral.viscous_Ns_per_m);
      w.lateral.smoothing_speed_mps = u.lateral.smoothing_speed_mps;
      w.drive = u.drive;
      w.steer = u.steer;
      o.units.push_back(w);
    }
    o.load.present = load.present;
    o.load.mass_kg = ScalarCast<U>(load.mass_kg);
    o.load.arm_length_m = ScalarCast<U>(load.arm_length_m);
    o.load.pivot_height_m = ScalarCast<U>(load.pivot_height_m);
    o.load.pivot_offset_m = ScalarCast<U>(load.pivot_offset_m);
    for (int i = 0; i < 3; ++i) o.load.inertia_kgm2[i] = ScalarCast<U>(load.inertia_kgm2[i]);
    o.load.pivot_damping_Nms = ScalarCast<U>(load.pivot_damping_Nms);
    o.drive_names = drive_names;
    for (const auto& d : drives) {
      DriveParams<U> e;
      e.torque_constant_Nm_per_A = ScalarCast<U>(d.torque_constant_Nm_per_A);
      for (int i = 0; i < 3; ++i) {
        e.noload_forward_A[i] = ScalarCast<U>(d.noload_forward_A[i]);
        e.noload_reverse_A[i] = ScalarCast<U>(d.noload_reverse_A[i]);
      }
      e.amplifier_gain_A_per_V = ScalarCast<U>(d.amplifier_gain_A_per_V);
      e.amplifier_offset_A = ScalarCast<U>(d.amplifier_offset_A);
      e.peak_current_A = ScalarCast<U>(d.peak_current_A);
      e.continuous_current_A = ScalarCast<U>(d.continuous_current_A);
      e.gear_ratio = ScalarCast<U>(d.gear_ratio);
      e.armature_resistance_ohm = ScalarCast<U>(d.armature_resistance_ohm);
      e.stiction_torque_Nm = ScalarCast<U>(d.stiction_torque_Nm);
      o.drives.push_back(e);
    }
    o.gravity_mps2 = ScalarCast<U>(gravity_mps2);
    return o;
  }
};

// What is wrong with a description, if anything: the unit (-1 for the robot as a whole), the field
// (a dotted name below the unit, e.g. "radius_m", or a robot-level name such as "wheels") and why.
struct DescriptionProblem {
  int unit = -1;
  std::string field;
  std::string message;
};

}  // namespace wmrid::robot
