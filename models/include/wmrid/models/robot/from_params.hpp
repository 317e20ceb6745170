// The CONCIC III parameter set (params.hpp, DESIGN.md §3) as a robot description: the
// differential drive of thesis §3.5.2 / §3.5.4 with the load. Units in this order: drive-only
// wheels "left" at (0, b) and "right" at (0, -b), castors with swivel "front" at (l, 0) and
// "rear" at (-l, 0) with trail d; drives "left" (Set_A) and "right" (Set_B); the body's mass
// centre at G, G at the centre height h; the shared tire friction on every unit.
//
// ParamsFromDescription is its inverse: a description of that layout (the units and drives found
// by those names, in any order) back to the parameter set, so every CONCIC III job reads one
// schema. Anything the hand-written model cannot represent (another unit, a wheel off the axle,
// unequal radii or wheel masses, per-unit tires, a body mass centre off G, a steer motor) is a
// DescriptionProblem naming the unit and field.
#pragma once

#include <string>

#include "wmrid/models/params.hpp"
#include "wmrid/models/robot/description.hpp"

namespace wmrid::robot {

template <typename T>
RobotDescription<T> DescriptionFromParams(const RobotParams<T>& p, const std::string& name = "concic3") {
  RobotDescription<T> d;
  d.name = name;
  d.body.mass_kg = p.body.mass_kg;
  d.body.yaw_inertia_kgm2 = p.body.yaw_inertia_kgm2;
  d.body.com_m = {T(0), T(0), T(0)};
  d.body.centre_height_m = p.geometry.centre_height_m;
  TireFriction<T> tire{p.tire.rolling_coefficient, p.tire.speed_coefficient_s_per_m};
  auto wheel = [&](const char* n, const T& y, int drive) {
    WheelUnit<T> w;
    w.name = n;
    w.type = UnitType::kDrive;
    w.x_m = T(0);
    w.y_m = y;
    w.radius_m = p.geometry.wheel_radius_m;
    w.mass_kg = p.wheel.mass_kg;
    w.spin_inertia_kgm2 = p.wheel.spin_inertia_kgm2;
    w.yaw_inertia_kgm2 = p.wheel.yaw_inertia_kgm2;
    w.tire = tire;
    w.drive = drive;
    d.units.push_back(w);
  };
  auto castor = [&](const char* n, const T& x) {
    WheelUnit<T> w;
    w.name = n;
    w.type = UnitType::kCastor;
    w.x_m = x;
    w.y_m = T(0);
    w.radius_m = p.geometry.wheel_radius_m;
    w.offset_m = p.geometry.castor_trail_m;
    w.tire = tire;
    d.units.push_back(w);
  };
  wheel("left", p.geometry.half_track_m, 0);
  wheel("right", -p.geometry.half_track_m, 1);
  castor("front", p.geometry.castor_base_m);
  castor("rear", -p.geometry.castor_base_m);
  d.load = p.load;
  d.drive_names = {"left", "right"};
  d.drives = {p.left, p.right};
  d.gravity_mps2 = p.site.gravity_mps2;
  return d;
}

// The description in the layout above as the parameter set; false (and *problem) if it is not.
template <typename T>
bool ParamsFromDescription(const RobotDescription<T>& d, RobotParams<T>* p, DescriptionProblem* problem) {
  auto fail = [problem](int unit, std::string field, std::string msg) {
    if (problem) *problem = DescriptionProblem{unit, std::move(field), std::move(msg)};
    return false;
  };
  const std::string layout =
      "the CONCIC III model takes drive wheels 'left' at (0, b) and 'right' at (0, -b) and castors 'front' at "
      "(l, 0) and 'rear' at (-l, 0) (datasets/robots/README.md); for any other robot use --robot";
  auto find = [&d](const char* name) {
    for (std::size_t k = 0; k < d.units.size(); ++k) {
      if (d.units[k].name == name) return static_cast<int>(k);
    }
    return -1;
  };
  static const char* const kNames[] = {"left", "right", "front", "rear"};
  int idx[4];
  for (int k = 0; k < 4; ++k) {
    idx[k] = find(kNames[k]);
    if (idx[k] < 0) return fail(-1, std::string("wheels.") + kNames[k], std::string("missing: ") + layout);
  }
  if (d.units.size() != 4) {
    for (std::size_t k = 0; k < d.units.size(); ++k) {
      const std::string& n = d.units[k].name;
      if (n != "left" && n != "right" && n != "front" && n != "rear") {
        return fail(static_cast<int>(k), "type", "an extra unit: " + layout);
      }
    }
  }
  const WheelUnit<T>& L = d.units[idx[0]];
  const WheelUnit<T>& R = d.units[idx[1]];
  const WheelUnit<T>& F = d.units[idx[2]];
  const WheelUnit<T>& B = d.units[idx[3]];
  const UnitType want[4] = {UnitType::kDrive, UnitType::kDrive, UnitType::kCastor, UnitType::kCastor};
  for (int k = 0; k < 4; ++k) {
    if (d.units[idx[k]].type != want[k]) {
      return fail(idx[k], "type", std::string("must be ") + UnitTypeName(want[k]) + ": " + layout);
    }
  }
  auto same = [](const T& a, const T& b) { return Value(a) == Value(b); };
  if (!same(L.x_m, T(0)) || !(Value(L.y_m) > 0)) return fail(idx[0], "position_m", "must be (0, b), b > 0: " + layout);
  if (!same(R.x_m, T(0)) || !same(R.y_m, -L.y_m)) {
    return fail(idx[1], "position_m", "must be (0, -b), the mirror of wheels.left.position_m: " + layout);
  }
  if (!(Value(F.x_m) > 0) || !same(F.y_m, T(0))) return fail(idx[2], "position_m", "must be (l, 0), l > 0: " + layout);
  if (!same(B.x_m, -F.x_m) || !same(B.y_m, T(0))) {
    return fail(idx[3], "position_m", "must be (-l, 0), the mirror of wheels.front.position_m: " + layout);
  }
  for (int k : {idx[0], idx[1]}) {
    if (!same(d.units[k].heading_rad, T(0))) return fail(k, "heading_rad", "must be 0 (facing forward): " + layout);
  }
  for (int k : {idx[1], idx[2], idx[3]}) {
    if (!same(d.units[k].radius_m, L.radius_m)) {
      return fail(k, "radius_m", "differs from wheels.left.radius_m: the CONCIC III model has one wheel radius");
    }
  }
  if (!same(R.mass_kg, L.mass_kg)) return fail(idx[1], "mass_kg", "differs from wheels.left.mass_kg: the CONCIC III model has one wheel mass");
  if (!same(R.spin_inertia_kgm2, L.spin_inertia_kgm2)) {
    return fail(idx[1], "spin_inertia_kgm2", "differs from wheels.left.spin_inertia_kgm2: the CONCIC III model has one wheel inertia");
  }
  if (!same(R.yaw_inertia_kgm2, L.yaw_inertia_kgm2)) {
    return fail(idx[1], "yaw_inertia_kgm2", "differs from wheels.left.yaw_inertia_kgm2: the CONCIC III model has one wheel inertia");
  }
  if (!same(B.offset_m, F.offset_m)) return fail(idx[3], "offset_m", "differs from wheels.front.offset_m: the CONCIC III model has one castor trail");
  for (int k : {idx[1], idx[2], idx[3]}) {
    const WheelUnit<T>& w = d.units[k];
    if (!same(w.tire.rolling_coefficient, L.tire.rolling_coefficient) ||
        !same(w.tire.speed_coefficient_s_per_m, L.tire.speed_coefficient_s_per_m)) {
      return fail(k, "tire", "differs from the left wheel's: the CONCIC III model has one tire law");
    }
  }
  for (int k = 0; k < 3; ++k) {
    if (!same(d.body.com_m[k], T(0))) return fail(-1, "body.centre_of_mass_m", "must be (0, 0, 0): the CONCIC III model has D at G");
  }
  auto drive = [&d](const char* name) {
    for (std::size_t m = 0; m < d.drive_names.size(); ++m) {
      if (d.drive_names[m] == name) return static_cast<int>(m);
    }
    return -1;
  };
  const int dl = drive("left"), dr = drive("right");
  if (dl < 0) return fail(-1, "drives.left", "missing: the CONCIC III model has drives 'left' and 'right'");
  if (dr < 0) return fail(-1, "drives.right", "missing: the CONCIC III model has drives 'left' and 'right'");
  if (d.drives.size() != 2) return fail(-1, "drives", "the CONCIC III model has exactly the drives 'left' and 'right'");
  if (L.drive != dl) return fail(idx[0], "drive", "must be 'left'");
  if (R.drive != dr) return fail(idx[1], "drive", "must be 'right'");
  for (int k = 0; k < 4; ++k) {
    if (d.units[idx[k]].steer >= 0) return fail(idx[k], "steer", "the CONCIC III model has no steer motor");
  }
  p->geometry.wheel_radius_m = L.radius_m;
  p->geometry.half_track_m = L.y_m;
  p->geometry.centre_height_m = d.body.centre_height_m;
  p->geometry.castor_base_m = F.x_m;
  p->geometry.castor_trail_m = F.offset_m;
  p->body.mass_kg = d.body.mass_kg;
  p->body.yaw_inertia_kgm2 = d.body.yaw_inertia_kgm2;
  p->wheel.mass_kg = L.mass_kg;
  p->wheel.spin_inertia_kgm2 = L.spin_inertia_kgm2;
  p->wheel.yaw_inertia_kgm2 = L.yaw_inertia_kgm2;
  p->load = d.load;
  p->tire.rolling_coefficient = L.tire.rolling_coefficient;
  p->tire.speed_coefficient_s_per_m = L.tire.speed_coefficient_s_per_m;
  p->left = d.drives[dl];
  p->right = d.drives[dr];
  p->site.gravity_mps2 = d.gravity_mps2;
  return true;
}

}  // namespace wmrid::robot
