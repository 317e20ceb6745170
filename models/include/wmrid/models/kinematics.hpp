// Differential-drive kinematics, thesis Eq. 3.30 (drive-only wheels at (0, +-b), radius r):
//   theta_dot_L = (u1 - b u6) / r,   theta_dot_R = (u1 + b u6) / r,   u2 = 0 (no lateral speed).
// u1 forward speed of G [m/s], u6 yaw rate [rad/s], wheel rates positive when rolling forward.
#pragma once

#include "wmrid/models/params.hpp"

namespace wmrid {

template <typename T>
struct WheelRates {
  T left_radps;
  T right_radps;
};

template <typename T>
WheelRates<T> WheelRatesFromBody(const RobotParams<T>& p, const T& u1_mps, const T& u6_radps) {
  const T& r = p.geometry.wheel_radius_m;
  const T& b = p.geometry.half_track_m;
  return {(u1_mps - b * u6_radps) / r, (u1_mps + b * u6_radps) / r};
}

// The inverse of Eq. 3.30: u1 = r (wL + wR) / 2, u6 = r (wR - wL) / (2 b).
template <typename T>
void BodyFromWheelRates(const RobotParams<T>& p, const T& left_radps, const T& right_radps, T* u1_mps,
                        T* u6_radps) {
  const T& r = p.geometry.wheel_radius_m;
  const T& b = p.geometry.half_track_m;
  *u1_mps = r * (left_radps + right_radps) / T(2);
  *u6_radps = r * (right_radps - left_radps) / (T(2) * b);
}

}  // namespace wmrid
