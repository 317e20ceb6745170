// The CONCIC III parameter set (params.hpp, DESIGN.md §3) as a robot description: the
// differential drive of thesis §3.5.2 / §3.5.4 with the load. Units in this order: drive-only
// wheels "left" at (0, b) and "right" at (0, -b), castors with swivel "front" at (l, 0) and
// "rear" at (-l, 0) with trail d; drives "left" (Set_A) and "right" (Set_B); the body's mass
// centre at G, G at the centre height h; the shared tire friction on every unit.
#pragma once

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

}  // namespace wmrid::robot
