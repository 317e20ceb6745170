// Robot descriptions for the generic-model tests, built in code with the thesis's geometry
// symbols (§3.5, Tables 3.11, 3.16, 3.21) so the closed forms can be written in the same symbols.
#pragma once

#include <random>

#include "wmrid/models/robot/description.hpp"

namespace wmrid::test {

inline DriveParams<double> TestDrive(double kt, std::mt19937* gen = nullptr) {
  DriveParams<double> d;
  std::uniform_real_distribution<double> f(0.8, 1.2);
  auto s = [&]() { return gen ? f(*gen) : 1.0; };
  d.torque_constant_Nm_per_A = kt * s();
  d.noload_forward_A = {0.6 * s(), 0.07 * s(), -0.002 * s()};
  d.noload_reverse_A = {-0.55 * s(), 0.06 * s(), 0.0015 * s()};
  d.amplifier_gain_A_per_V = 1.27;
  d.amplifier_offset_A = -0.01;
  d.peak_current_A = 25;
  d.continuous_current_A = 12.5;
  d.gear_ratio = 9.9;
  d.armature_resistance_ohm = 0.6;
  d.stiction_torque_Nm = 0.05;
  return d;
}

struct Symbols {
  double r = 0.075, h = 0.30, b = 0.25, l = 0.45, d = 0.03, c = 0.20;
  double md = 148.5, I3d = 29.41, mw = 17.5, I2w = 0.057, I1w = 0.23;
  double Cf = 0.004, Df = 0.2;
};

inline Symbols RandomSymbols(std::mt19937& gen) {
  std::uniform_real_distribution<double> f(0.6, 1.4);
  Symbols s;
  s.r *= f(gen), s.h *= f(gen), s.b *= f(gen), s.l *= f(gen), s.d *= f(gen), s.c *= f(gen);
  s.md *= f(gen), s.I3d *= f(gen), s.mw *= f(gen), s.I2w *= f(gen), s.I1w *= f(gen);
  s.Cf *= f(gen), s.Df *= f(gen);
  return s;
}

inline robot::WheelUnit<double> Unit(const char* name, robot::UnitType type, double x, double y, const Symbols& s) {
  robot::WheelUnit<double> w;
  w.name = name;
  w.type = type;
  w.x_m = x;
  w.y_m = y;
  w.radius_m = s.r;
  w.tire = {s.Cf, s.Df};
  return w;
}

// §3.5.2, Table 3.16: drive-only wheels at (0, +-b) with mass, castors with swivel at (+-l, 0).
inline robot::RobotDescription<double> DifferentialDrive(const Symbols& s, std::mt19937* gen = nullptr) {
  using robot::UnitType;
  robot::RobotDescription<double> d;
  d.name = "differential_drive";
  d.body.mass_kg = s.md;
  d.body.yaw_inertia_kgm2 = s.I3d;
  d.body.centre_height_m = s.h;
  for (int side : {1, -1}) {
    auto w = Unit(side > 0 ? "left" : "right", UnitType::kDrive, 0, side * s.b, s);
    w.mass_kg = s.mw;
    w.spin_inertia_kgm2 = s.I2w;
    w.yaw_inertia_kgm2 = s.I1w;
    w.drive = side > 0 ? 0 : 1;
    d.units.push_back(w);
  }
  for (int side : {1, -1}) {
    auto w = Unit(side > 0 ? "front" : "rear", UnitType::kCastor, side * s.l, 0, s);
    w.offset_m = s.d;
    d.units.push_back(w);
  }
  d.drive_names = {"left", "right"};
  d.drives = {TestDrive(0.13, gen), TestDrive(0.13, gen)};
  return d;
}

// §3.5.1, Table 3.11: steer-drive unit, steer axis at (l, 0), trail d; castors without swivel at
// (-c, +-b); massless units, D at G.
inline robot::RobotDescription<double> Tricycle(const Symbols& s, std::mt19937* gen = nullptr) {
  using robot::UnitType;
  robot::RobotDescription<double> d;
  d.name = "tricycle";
  d.body.mass_kg = s.md;
  d.body.yaw_inertia_kgm2 = s.I3d;
  d.body.centre_height_m = s.h;
  auto f = Unit("front", UnitType::kSteerDrive, s.l, 0, s);
  f.offset_m = s.d;
  f.drive = 0;
  f.steer = 1;
  d.units.push_back(f);
  d.units.push_back(Unit("right", UnitType::kFixed, -s.c, -s.b, s));
  d.units.push_back(Unit("left", UnitType::kFixed, -s.c, s.b, s));
  d.drive_names = {"drive", "steer"};
  d.drives = {TestDrive(0.13, gen), TestDrive(0.05, gen)};
  return d;
}

// §3.5.3, Table 3.21: four steer-drive units at (+-l, +-b), trail d, massless; D at G.
inline robot::RobotDescription<double> Omni(const Symbols& s, std::mt19937* gen = nullptr) {
  using robot::UnitType;
  robot::RobotDescription<double> d;
  d.name = "omni";
  d.body.mass_kg = s.md;
  d.body.yaw_inertia_kgm2 = s.I3d;
  d.body.centre_height_m = s.h;
  const char* names[4] = {"left_front", "right_front", "left_rear", "right_rear"};
  const double xs[4] = {s.l, s.l, -s.l, -s.l}, ys[4] = {s.b, -s.b, s.b, -s.b};
  for (int k = 0; k < 4; ++k) {
    auto w = Unit(names[k], UnitType::kSteerDrive, xs[k], ys[k], s);
    w.offset_m = s.d;
    w.drive = 2 * k;
    w.steer = 2 * k + 1;
    d.units.push_back(w);
    d.drive_names.push_back(std::string(names[k]) + "_drive");
    d.drive_names.push_back(std::string(names[k]) + "_steer");
    d.drives.push_back(TestDrive(0.13, gen));
    d.drives.push_back(TestDrive(0.05, gen));
  }
  return d;
}

}  // namespace wmrid::test
