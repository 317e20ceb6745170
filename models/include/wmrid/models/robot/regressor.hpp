// The generalised force the motors must supply for a given motion, in the independent speeds u of
// the assembled model (assembly.hpp):
//
//   need(q, u, u_dot) = C' [ M U_dot - D - G - f(q, u, Q3(u_dot)) ],   U = C u,
//
// M, D, G the full mass matrix, Coriolis and centrifugal terms, gravity and pivot damping, f the
// tire and slip friction at the wheel loads Q3 of the same motion (Eq. 3.8, §3.3.4). Rows of speeds
// some motor acts on equal C' B tau (the motor torques' generalised force); the others (the load's
// swing, a skid steer's lateral speed) equal zero: their equations hold without any motor.
// With the friction coefficients zero, need is linear in the inertial parameters (masses, the
// load's first moment m_E z, inertias about the pivot): this is the identification regressor's
// source (identification/base_parameters.hpp differentiates it with Jets along the parameters).
#pragma once

#include "wmrid/models/robot/assembly.hpp"

namespace wmrid::robot {

template <typename T>
Vec4<T> RequiredGeneralisedForce(const RobotModel<T>& model, const Configuration<T>& q, const Vec4<T>& u,
                                 const Vec4<T>& u_dot) {
  detail::Eval<T> e;
  detail::Evaluate(model, q, u, e);
  detail::VerticalSolve<T> vs;
  detail::SolveVertical(model, e, &vs);
  const int nc = model.n_units;
  const Vec4<T> Ud = model.C * u_dot;
  const Eigen::Matrix<T, kMaxUnits, 1> Q3 = vs.Q0 + vs.JQ * Ud;
  const Vec4<T> need_full = e.M * Ud - e.D - e.G - e.f_indep - e.Phi.leftCols(nc) * Q3.head(nc);
  Vec4<T> need = model.C.transpose() * need_full;
  for (int j = model.n; j < 4; ++j) need[j] = T(0);
  return need;
}

// The generalised force of the motors under `in` at (q, u): C' B tau, tau = K_t (I - I0(rate)) +
// disturbance per motor (the no-load current at each motor's own rate, App. B). The equations of
// motion are RequiredGeneralisedForce = MotorGeneralisedForce.
template <typename T>
Vec4<T> MotorGeneralisedForce(const RobotModel<T>& model, const Configuration<T>& q, const Vec4<T>& u,
                              const MotorInput<T>& in) {
  detail::Eval<T> e;
  detail::Evaluate(model, q, u, e);
  Eigen::Matrix<T, 4, kMaxMotors> Bm;
  detail::MotorPartials(model, e, &Bm);
  MotorVec<T> rate, i0;
  detail::MotorRates(model, e, &rate, &i0);
  const MotorVec<T> tau = detail::MotorTorques(model, i0, in);
  Vec4<T> f = model.C.transpose() * (Bm * tau);
  for (int j = model.n; j < 4; ++j) f[j] = T(0);
  return f;
}

}  // namespace wmrid::robot
