// Fixed-step integration of the vehicle state under a held drive input (DESIGN.md §2), for the
// output-error estimator: the same model as the adaptive plant (ForwardDynamics, Eq. 3.74),
// templated on the scalar so Ceres differentiates through the simulation.
//
//   x = (theta_L, theta_R, zeta, u1, u6, u7)     [rad, rad, rad, m/s, rad/s, rad/s]
//   theta_L_dot = (u1 - b u6)/r, theta_R_dot = (u1 + b u6)/r            (Eq. 3.30)
//   zeta_dot = u7,  u_dot = ForwardDynamics(p, (zeta, u), input)         (Eq. 3.74)
//
// The DAC is held for a control period (zero-order hold), so the amplifier current is constant
// over it: one call integrates one period with `substeps` classical RK4 steps. Without a load,
// ForwardDynamics keeps u7_dot = 0 and zeta stays where it is. `held` integrates the vehicle at
// rest (stiction, as Plant does while stuck): only the load swings, by SwingAcceleration(p, m, 0, 0).
// No branch depends on the parameters or the state, so the result is smooth in both.
#pragma once

#include <Eigen/Core>

#include "wmrid/models/dynamics.hpp"
#include "wmrid/models/kinematics.hpp"

namespace wmrid {

template <typename T>
using VehicleState = Eigen::Matrix<T, 6, 1>;

// Indices into VehicleState.
enum VehicleStateIndex { kThetaLeft = 0, kThetaRight = 1, kSwing = 2, kU1 = 3, kU6 = 4, kU7 = 5 };

// Time derivative of the vehicle state for a constant drive input.
template <typename T>
VehicleState<T> VehicleDerivative(const RobotParams<T>& p, const VehicleState<T>& x, const DriveInput<T>& in,
                                  bool held = false) {
  VehicleState<T> dx;
  const Motion<T> m{x[kSwing], Vec3<T>(x[kU1], x[kU6], x[kU7])};
  if (held) {
    dx[kThetaLeft] = dx[kThetaRight] = dx[kU1] = dx[kU6] = T(0);
    dx[kSwing] = x[kU7];
    dx[kU7] = SwingAcceleration(p, m, T(0), T(0));
    return dx;
  }
  const WheelRates<T> w = WheelRatesFromBody(p, x[kU1], x[kU6]);
  const Vec3<T> ud = ForwardDynamics(p, m, in);
  dx[kThetaLeft] = w.left_radps;
  dx[kThetaRight] = w.right_radps;
  dx[kSwing] = x[kU7];
  dx[kU1] = ud[0];
  dx[kU6] = ud[1];
  dx[kU7] = ud[2];
  return dx;
}

// One classical RK4 step of length h.
template <typename T>
VehicleState<T> Rk4Step(const RobotParams<T>& p, const VehicleState<T>& x, const DriveInput<T>& in, const T& h,
                        bool held = false) {
  const VehicleState<T> k1 = VehicleDerivative(p, x, in, held);
  const VehicleState<T> k2 = VehicleDerivative(p, VehicleState<T>(x + (h / T(2)) * k1), in, held);
  const VehicleState<T> k3 = VehicleDerivative(p, VehicleState<T>(x + (h / T(2)) * k2), in, held);
  const VehicleState<T> k4 = VehicleDerivative(p, VehicleState<T>(x + h * k3), in, held);
  return x + (h / T(6)) * (k1 + T(2) * k2 + T(2) * k3 + k4);
}

// Integrates over one held period of `duration_s` with `substeps` RK4 steps.
template <typename T>
VehicleState<T> IntegrateHeld(const RobotParams<T>& p, const VehicleState<T>& x0, const DriveInput<T>& in,
                              double duration_s, int substeps, bool held = false) {
  const T h(duration_s / substeps);
  VehicleState<T> x = x0;
  for (int i = 0; i < substeps; ++i) x = Rk4Step(p, x, in, h, held);
  return x;
}

}  // namespace wmrid
