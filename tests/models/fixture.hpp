// A CONCIC-III-like robot for the model tests: round values near the nominal set, with left and
// right drives different on purpose (tests that need symmetry make them equal).
#pragma once

#include "wmrid/models/params.hpp"

namespace wmrid::test {

inline RobotParams<double> TestRobot(bool with_load = true) {
  RobotParams<double> p;
  p.geometry = {0.075, 0.25, 0.30, 0.45, 0.03};
  p.body = {148.5, 29.41};
  p.wheel = {17.5, 0.057, 0.23};
  p.load.present = with_load;
  p.load.mass_kg = 20;
  p.load.arm_length_m = 0.4;
  p.load.pivot_height_m = 0.65;
  p.load.pivot_offset_m = 0.05;
  p.load.inertia_kgm2 = {0.20, 0.21, 0.196};
  p.load.pivot_damping_Nms = 0.2;
  p.tire = {0.004, 0.2};
  DriveParams<double> d;
  d.torque_constant_Nm_per_A = 0.17;
  d.noload_forward_A = {0.6232, 0.0737, -0.0021};
  d.noload_reverse_A = {-0.5951, 0.0599, 0.0015};
  d.amplifier_gain_A_per_V = 1.2675;
  d.amplifier_offset_A = -0.0094;
  d.peak_current_A = 25;
  d.continuous_current_A = 12.5;
  d.gear_ratio = 9.9;
  d.armature_resistance_ohm = 0.602;
  d.stiction_torque_Nm = 0.05;
  p.left = d;
  d.torque_constant_Nm_per_A = 0.172;
  d.noload_forward_A = {0.5476, 0.0561, -0.0014};
  d.noload_reverse_A = {-0.4798, 0.0547, 0.0013};
  d.amplifier_gain_A_per_V = 1.2695;
  d.amplifier_offset_A = -0.0584;
  p.right = d;
  return p;
}

// The same robot with every dissipation and drive removed (for energy conservation).
inline RobotParams<double> Conservative(RobotParams<double> p) {
  p.tire = {0.0, 0.0};
  p.load.pivot_damping_Nms = 0;
  for (auto* d : {&p.left, &p.right}) {
    d->noload_forward_A = {0, 0, 0};
    d->noload_reverse_A = {0, 0, 0};
    d->stiction_torque_Nm = 0;
  }
  return p;
}

}  // namespace wmrid::test
