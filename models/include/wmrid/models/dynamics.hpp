// Dynamics of the differential-drive WMR with a suspended pendulum load (thesis §3.5.4, Eq. 3.74):
//
//   M(zeta) u_dot = D(u, zeta) + tau,        u = (u1 forward speed, u6 yaw rate, u7 = zeta_dot)
//
//   M11 = m_D + 2 m_w + 2 I2w/r^2 + m_E     M12 = -z m_E sin(zeta)          M13 = 0
//   M22 = I3D + 2 b^2 (m_w + I2w/r^2) + 2 I1w + m_E (z^2 sin^2 + i^2) + I2E sin^2 + I3E cos^2
//   M23 = z i m_E cos(zeta)                 M33 = z^2 m_E + I1E
//   D1 = i m_E u6^2 + 2 z m_E u7 u6 cos(zeta)
//   D2 = u7 u6 sin(2 zeta) (I3E - I2E - z^2 m_E) - i m_E u1 u6 + z i m_E u7^2 sin(zeta)
//   D3 = -1/2 u6^2 sin(2 zeta) (I3E - I2E - z^2 m_E) - z m_E u1 u6 cos(zeta)
//   tau1 = (tau_L + tau_R)/r + castor terms, tau2 = b (tau_R - tau_L)/r + castor terms,
//   tau3 = -z m_E g sin(zeta) - c_E u7, with g the site's gravity p.site.gravity_mps2 (also in the weights).
// The scanned M22 reads "I3E + 2 I1w": its first term is the body's I3D. M and D were checked by
// the kinetic energy T = 1/2 u'Mu of every body and by u'D = -1/2 u' (dM/dt) u (energy balance).
//
// Wheel loads (§3.5.4, Eqs. 3.64, 3.78-3.83): the lateral force is shared equally by the drive
// wheels; the drive pair carries both wheel units plus half of the dead and live load (with the
// load's vertical inertia force), the castor pair the other half (the thesis's split). The roll
// and pitch differences follow from Newton-Euler moments about G of the whole system. The scanned
// Eq. 3.64 omits the moment of the drive wheels' traction forces about G (arm h); it is kept
// here, so accelerating forward moves load to the rear castor by about m h u1_dot / (2 l).
//
// Friction (Eq. 3.8): F = sign(v) C_f (1 + D_f |v|) Q3 at each contact, v the contact speed;
// drive wheels as a torque r F on the wheel, castors as a force opposing the swivel point's
// velocity (castors aligned with it), which gives the yaw moment -l^2 f u6/|v| (DESIGN.md §9).
// Signs and magnitudes are smoothed below kSmoothSpeed_mps so Ceres can differentiate.
//
// Loads depend on u_dot and friction depends on the loads, linearly, so the forward dynamics
// folds the friction into the linear solve: (M - Phi dQ/du_dot) u_dot = D + tau(Q(0)).
//
// Without a load the third equation is kept as the identity u7_dot = 0 so every function has one
// shape; Eq. 3.63 is then the upper-left 2x2 block.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>

#include "wmrid/models/kinematics.hpp"
#include "wmrid/models/params.hpp"
#include "wmrid/models/scalar.hpp"

namespace wmrid {

template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Mat3 = Eigen::Matrix<T, 3, 3>;

// The configuration and speeds the dynamics need: swing angle zeta and u = (u1, u6, u7).
template <typename T>
struct Motion {
  T swing_rad;
  Vec3<T> u;
};

// Drive inputs: amplifier output current per wheel and an external (floor) torque per wheel.
template <typename T>
struct DriveInput {
  T current_left_A;
  T current_right_A;
  T disturbance_left_Nm = T(0);
  T disturbance_right_Nm = T(0);
};

// Contact forces from the floor on the wheels [N]: lateral (n2) per drive wheel, vertical (n3)
// per wheel and castor, and the traction (n1) of each drive wheel.
template <typename T>
struct WheelLoads {
  T lateral_left_N, lateral_right_N;
  T vertical_left_N, vertical_right_N, vertical_front_N, vertical_rear_N;
  T traction_left_N, traction_right_N;
};

namespace detail {

template <typename T>
T LoadMass(const RobotParams<T>& p) {
  return p.load.present ? p.load.mass_kg : T(0);
}

// One Appendix B quadratic c0 + c1 w + c2 w^2, held at its vertex where it would turn back
// towards zero as the speed grows away from rest in its direction (dir = +1 forward, -1 reverse):
// a curve fitted over the bench's speed range is not extrapolated into a friction that falls
// with speed and then drives the wheel. The shipped curves have c2 < 0 forward (vertex near
// 18 rad/s, 2.7 m/s) and c2 > 0 reverse; extrapolated, 10 V held on both drives ran the speed
// off to infinity in finite time. The held value and its derivatives in w and in the
// coefficients are continuous at the vertex, so the curve stays C1 for Ceres.
template <typename T>
T NoLoadCurve(const std::array<T, 3>& c, const T& w_radps, int dir) {
  if (dir * Value(c[2]) < 0) {
    const T w_vertex = -c[1] / (T(2) * c[2]);
    if (dir * (Value(w_radps) - Value(w_vertex)) > 0) return c[0] + c[1] * w_vertex + c[2] * w_vertex * w_vertex;
  }
  return c[0] + c[1] * w_radps + c[2] * w_radps * w_radps;
}

// No-load current of one drive (App. B): forward curve for w > 0, reverse for w < 0, blended
// smoothly across w = 0 over the wheel-rate equivalent of kSmoothSpeed_mps.
template <typename T>
T NoLoadCurrent(const DriveParams<T>& d, const T& w_radps, const T& r_m) {
  const double eps = kSmoothSpeed_mps / Value(r_m);
  const T s = SmoothSign(w_radps, eps);
  const T wf = T(0.5) * (T(1) + s);
  const T fwd = NoLoadCurve(d.noload_forward_A, w_radps, +1);
  const T rev = NoLoadCurve(d.noload_reverse_A, w_radps, -1);
  return wf * fwd + (T(1) - wf) * rev;
}

// Velocity-dependent pieces shared by the loads, the friction and the dynamics.
template <typename T>
struct Kinematic {
  T s, c;             // sin, cos of the swing angle
  T wl, wr;           // wheel rates [rad/s]
  T rho_l, rho_r;     // drive rolling friction per newton of vertical load, signed: F = rho Q3
  T kappa_f, kappa_b; // castor friction per newton of load per (m/s): force = -kappa Q3 v
  T cf_hat, sf_hat;   // unit vector of the front castor swivel velocity (smoothed at rest)
  T cb_hat, sb_hat;   // the same for the rear castor
};

template <typename T>
Kinematic<T> MakeKinematic(const RobotParams<T>& p, const Motion<T>& m) {
  using std::cos;
  using std::sin;
  Kinematic<T> k;
  const T& r = p.geometry.wheel_radius_m;
  const T& l = p.geometry.castor_base_m;
  const T& u1 = m.u[0];
  const T& u6 = m.u[1];
  k.s = sin(m.swing_rad);
  k.c = cos(m.swing_rad);
  const WheelRates<T> w = WheelRatesFromBody(p, u1, u6);
  k.wl = w.left_radps;
  k.wr = w.right_radps;
  const T& cf = p.tire.rolling_coefficient;
  const T& df = p.tire.speed_coefficient_s_per_m;
  const T vl = r * k.wl, vr = r * k.wr;
  const T avl = SmoothAbs(vl, kSmoothSpeed_mps), avr = SmoothAbs(vr, kSmoothSpeed_mps);
  k.rho_l = (vl / avl) * cf * (T(1) + df * avl);
  k.rho_r = (vr / avr) * cf * (T(1) + df * avr);
  // Castor swivel points at (+-l, 0): velocities (u1, +-l u6), equal speeds.
  using std::sqrt;
  const T v = sqrt(u1 * u1 + l * l * u6 * u6 + T(kSmoothSpeed_mps * kSmoothSpeed_mps));
  k.kappa_f = cf * (T(1) + df * v) / v;
  k.kappa_b = k.kappa_f;
  k.cf_hat = u1 / v;
  k.sf_hat = l * u6 / v;
  k.cb_hat = u1 / v;
  k.sb_hat = -l * u6 / v;
  return k;
}

}  // namespace detail

// The base (identifiable) combinations of DESIGN.md §3.
template <typename T>
T EffectiveMass(const RobotParams<T>& p) {
  const T& r = p.geometry.wheel_radius_m;
  return p.body.mass_kg + T(2) * (p.wheel.mass_kg + p.wheel.spin_inertia_kgm2 / (r * r));
}
template <typename T>
T EffectiveYawInertia(const RobotParams<T>& p) {
  const T& r = p.geometry.wheel_radius_m;
  const T& b = p.geometry.half_track_m;
  return p.body.yaw_inertia_kgm2 + T(2) * b * b * (p.wheel.mass_kg + p.wheel.spin_inertia_kgm2 / (r * r)) +
         T(2) * p.wheel.yaw_inertia_kgm2;
}

// The load's first moment m_E z [kg m] and swing inertia about the pivot I1E + m_E z^2 [kg m^2]
// (M33), and the small-swing pendulum frequency sqrt(g m_E z / (I1E + m_E z^2)) [rad/s] of a
// vehicle held still: the combinations the load's own equation can determine.
template <typename T>
T LoadFirstMoment(const RobotParams<T>& p) {
  return p.load.mass_kg * p.load.arm_length_m;
}
template <typename T>
T LoadSwingInertia(const RobotParams<T>& p) {
  return p.load.inertia_kgm2[0] + p.load.mass_kg * p.load.arm_length_m * p.load.arm_length_m;
}
template <typename T>
T LoadPendulumFrequency(const RobotParams<T>& p) {
  using std::sqrt;
  return sqrt(p.site.gravity_mps2 * LoadFirstMoment(p) / LoadSwingInertia(p));
}

namespace detail {

// M(zeta) from s = sin(zeta), c = cos(zeta) (the dynamics compute them once per evaluation).
template <typename T>
Mat3<T> MassMatrixSC(const RobotParams<T>& p, const T& s, const T& c) {
  Mat3<T> M = Mat3<T>::Zero();
  M(0, 0) = EffectiveMass(p);
  M(1, 1) = EffectiveYawInertia(p);
  if (!p.load.present) {
    M(2, 2) = T(1);
    return M;
  }
  const T& mE = p.load.mass_kg;
  const T& z = p.load.arm_length_m;
  const T& i = p.load.pivot_offset_m;
  const auto& IE = p.load.inertia_kgm2;
  M(0, 0) += mE;
  M(0, 1) = M(1, 0) = -z * mE * s;
  M(1, 1) += mE * (z * z * s * s + i * i) + IE[1] * s * s + IE[2] * c * c;
  M(1, 2) = M(2, 1) = z * i * mE * c;
  M(2, 2) = LoadSwingInertia(p);
  return M;
}

// D(u, zeta) from s = sin(zeta), c = cos(zeta).
template <typename T>
Vec3<T> BiasVectorSC(const RobotParams<T>& p, const Motion<T>& m, const T& s, const T& c) {
  Vec3<T> D = Vec3<T>::Zero();
  if (!p.load.present) return D;
  const T s2 = T(2) * s * c;
  const T& u1 = m.u[0];
  const T& u6 = m.u[1];
  const T& u7 = m.u[2];
  const T& mE = p.load.mass_kg;
  const T& z = p.load.arm_length_m;
  const T& i = p.load.pivot_offset_m;
  const auto& IE = p.load.inertia_kgm2;
  const T A = IE[2] - IE[1] - z * z * mE;
  D[0] = i * mE * u6 * u6 + T(2) * z * mE * u7 * u6 * c;
  D[1] = u7 * u6 * s2 * A - i * mE * u1 * u6 + z * i * mE * u7 * u7 * s;
  D[2] = -T(0.5) * u6 * u6 * s2 * A - z * mE * u1 * u6 * c;
  return D;
}

// tau3 of Eq. 3.74 from s = sin(zeta).
template <typename T>
Vec3<T> LoadForcesS(const RobotParams<T>& p, const Motion<T>& m, const T& s) {
  Vec3<T> f = Vec3<T>::Zero();
  if (!p.load.present) return f;
  f[2] = -p.load.arm_length_m * p.load.mass_kg * p.site.gravity_mps2 * s - p.load.pivot_damping_Nms * m.u[2];
  return f;
}

}  // namespace detail

// M(zeta), Eq. 3.74 (identity third row and column without a load).
template <typename T>
Mat3<T> MassMatrix(const RobotParams<T>& p, const T& swing_rad) {
  using std::cos;
  using std::sin;
  if (!p.load.present) return detail::MassMatrixSC(p, T(0), T(1));
  return detail::MassMatrixSC(p, T(sin(swing_rad)), T(cos(swing_rad)));
}

// D(u, zeta), Eq. 3.74: Coriolis and centrifugal terms (zero without a load).
template <typename T>
Vec3<T> BiasVector(const RobotParams<T>& p, const Motion<T>& m) {
  using std::cos;
  using std::sin;
  if (!p.load.present) return Vec3<T>::Zero();
  return detail::BiasVectorSC(p, m, T(sin(m.swing_rad)), T(cos(m.swing_rad)));
}

// Generalised forces of gravity and pivot damping on the load (tau3 of Eq. 3.74).
template <typename T>
Vec3<T> LoadForces(const RobotParams<T>& p, const Motion<T>& m) {
  using std::sin;
  if (!p.load.present) return Vec3<T>::Zero();
  return detail::LoadForcesS(p, m, T(sin(m.swing_rad)));
}

namespace detail {

// The loads at K accelerations in one pass: every quantity that depends on u_dot is a row over
// K columns, x = x_c one + x_u U, with `one` = (1, ..., 1) (1 x K) carrying the part that does not
// depend on u_dot and U (3 x K) the accelerations. K = 1 evaluates at one u_dot; the forward
// dynamics, which folds the friction into its linear solve, takes K = 4, U = (0 | I): the loads at
// rest acceleration and at each unit acceleration, with the velocity terms computed once. Each
// column is the same arithmetic, in the same order, as a K = 1 evaluation at its acceleration.
template <typename T, int K>
using Row = Eigen::Matrix<T, 1, K>;

template <typename T, int K>
struct LoadRows {
  Row<T, K> lateral_N;  // each drive wheel (the lateral force is shared equally)
  Row<T, K> vertical_left_N, vertical_right_N, vertical_front_N, vertical_rear_N;

  // The loads of column j (traction not filled in).
  WheelLoads<T> Column(int j) const {
    WheelLoads<T> q;
    q.lateral_left_N = q.lateral_right_N = lateral_N[j];
    q.vertical_left_N = vertical_left_N[j];
    q.vertical_right_N = vertical_right_N[j];
    q.vertical_front_N = vertical_front_N[j];
    q.vertical_rear_N = vertical_rear_N[j];
    q.traction_left_N = q.traction_right_N = T(0);
    return q;
  }
};

// Vertical, lateral loads at the K accelerations U (see above; the traction needs the drive
// torques and is filled in by InverseDynamics).
template <typename T, int K>
LoadRows<T, K> LoadRowsAt(const RobotParams<T>& p, const Motion<T>& m, const Kinematic<T>& k,
                          const Row<T, K>& one, const Eigen::Matrix<T, 3, K>& U) {
  using R = Row<T, K>;
  const T& g = p.site.gravity_mps2;
  const T& r = p.geometry.wheel_radius_m;
  const T& b = p.geometry.half_track_m;
  const T& h = p.geometry.centre_height_m;
  const T& l = p.geometry.castor_base_m;
  const T& d = p.geometry.castor_trail_m;
  const T& mD = p.body.mass_kg;
  const T& mw = p.wheel.mass_kg;
  const T& I2w = p.wheel.spin_inertia_kgm2;
  const T& u1 = m.u[0];
  const T& u6 = m.u[1];
  const T& u7 = m.u[2];
  const R ud0 = U.row(0);
  const R ud1 = U.row(1);
  const R ud2 = U.row(2);

  // Newton-Euler sums over the bodies: sum m a (x, y), sum (r x m a + dH/dt) (x, y), from each
  // body's position, acceleration a and rate of angular momentum dH/dt (x, y components; the
  // vertical dH/dt enters no moment about a horizontal axis).
  // Terms that do not depend on u_dot enter as (term) * one: multiplying by 1 changes no bit.
  R sum_max = R::Zero(), sum_may = R::Zero(), mom_x = R::Zero(), mom_y = R::Zero(), mE_aEz = R::Zero();
  auto add_body = [&](const T& mass, const Vec3<T>& pos, const R& ax, const R& ay, const R& az, const R& hx,
                      const R& hy) {
    const R max = mass * ax, may = mass * ay, maz = mass * az;
    sum_max += max;
    sum_may += may;
    mom_x += (pos[1] * maz - pos[2] * may) + hx;
    mom_y += (pos[2] * max - pos[0] * maz) + hy;
  };
  add_body(mD, Vec3<T>::Zero(), ud0, (u1 * u6) * one, R::Zero(), R::Zero(), R::Zero());  // a = (u1_dot, u1 u6, 0)
  for (int side = -1; side <= 1; side += 2) {  // -1 right, +1 left
    const T y = T(side) * b;
    const T w = side > 0 ? k.wl : k.wr;
    const R ax = ud0 - y * ud1;  // a = (u1_dot - y u6_dot, u1 u6 - y u6^2, 0)
    const R wdot = ax / r;
    add_body(mw, Vec3<T>(T(0), y, -(h - r)), ax, (u1 * u6 - y * u6 * u6) * one, R::Zero(),
             (-I2w * w * u6) * one, I2w * wdot);
  }
  T mE(0), zs(0), ig(0);
  if (p.load.present) {
    mE = p.load.mass_kg;
    const T& z = p.load.arm_length_m;
    const T& i = p.load.pivot_offset_m;
    const T& kh = p.load.pivot_height_m;
    const auto& IE = p.load.inertia_kgm2;
    const T& s = k.s;
    const T& c = k.c;
    const R ax = ud0 - (z * s) * ud1 - (i * u6 * u6) * one - (T(2) * z * c * u6 * u7) * one;
    const R ay = i * ud1 + (z * c) * ud2 + (u1 * u6) * one - (z * s * (u6 * u6 + u7 * u7)) * one;
    const R az = (z * s) * ud2 + (z * c * u7 * u7) * one;
    // Inertia of the load in the vehicle frame: R_x(zeta) diag(I1E, I2E, I3E) R_x(zeta)'.
    Mat3<T> Iv = Mat3<T>::Zero();
    Iv(0, 0) = IE[0];
    Iv(1, 1) = IE[1] * c * c + IE[2] * s * s;
    Iv(2, 2) = IE[1] * s * s + IE[2] * c * c;
    Iv(1, 2) = Iv(2, 1) = (IE[1] - IE[2]) * s * c;
    // dH/dt = Iv alpha + omega x (Iv omega), omega = (u7, 0, u6), alpha = (u7_dot, u6 u7, u6_dot).
    const Vec3<T> omega(u7, T(0), u6);
    Eigen::Matrix<T, 3, K> alpha;
    alpha.row(0) = ud2;
    alpha.row(1) = (u6 * u7) * one;
    alpha.row(2) = ud1;
    const Eigen::Matrix<T, 3, K> hdot = Iv * alpha + omega.cross(Iv * omega) * one;
    add_body(mE, Vec3<T>(i, z * s, kh - z * c), ax, ay, az, hdot.row(0), hdot.row(1));
    mE_aEz = mE * az;
    zs = z * s;
    ig = i * mE * g;
  }
  const Row<T, K> R0 = sum_may;
  const Row<T, K> R3 = mom_x + (zs * mE * g) * one;
  const Row<T, K> R4 = mom_y + h * sum_max - ig * one;
  const Row<T, K> Sc = T(0.5) * (((mD + mE) * g) * one + mE_aEz);
  const Row<T, K> Sd = (T(2) * mw * g) * one + Sc;

  // Roll and pitch give a 2x2 system in delta = Q3L - Q3R and e = Q3B - Q3F.
  const T a11 = b, a12 = d * (k.sf_hat - k.sb_hat) / T(2);
  const T a21 = -r * (k.rho_l - k.rho_r) / T(2), a22 = (T(2) * l + d * (k.cb_hat - k.cf_hat)) / T(2);
  const Row<T, K> r1 = R3 - h * R0 + (d * Sc) * (k.sf_hat + k.sb_hat) / T(2);
  const Row<T, K> r2 = R4 - Sc * d * (k.cf_hat + k.cb_hat) / T(2) + r * (k.rho_l + k.rho_r) * Sd / T(2);
  const T det = a11 * a22 - a12 * a21;
  const Row<T, K> delta = (a22 * r1 - a12 * r2) / det;
  const Row<T, K> e = (a11 * r2 - a21 * r1) / det;

  LoadRows<T, K> q;
  q.vertical_left_N = (Sd + delta) / T(2);
  q.vertical_right_N = (Sd - delta) / T(2);
  q.vertical_front_N = (Sc - e) / T(2);
  q.vertical_rear_N = (Sc + e) / T(2);
  // Lateral balance: 2 Q2 + castor lateral friction = sum m a_y.
  const Row<T, K> f_front_y = -k.kappa_f * q.vertical_front_N * l * u6;
  const Row<T, K> f_rear_y = k.kappa_b * q.vertical_rear_N * l * u6;
  q.lateral_N = (R0 - f_front_y - f_rear_y) / T(2);
  return q;
}

// Vertical, lateral loads for a given u_dot (traction not filled in).
template <typename T>
WheelLoads<T> LoadsAt(const RobotParams<T>& p, const Motion<T>& m, const Kinematic<T>& k,
                      const Vec3<T>& ud) {
  return LoadRowsAt<T, 1>(p, m, k, Row<T, 1>::Constant(T(1)), ud).Column(0);
}

// The loads at u_dot = 0 (column 0) and at the unit accelerations e_1, e_2, e_3 (columns 1..3).
template <typename T>
LoadRows<T, 4> LoadsAtRestAndUnit(const RobotParams<T>& p, const Motion<T>& m, const Kinematic<T>& k) {
  Eigen::Matrix<T, 3, 4> U = Eigen::Matrix<T, 3, 4>::Zero();
  U.template rightCols<3>().setIdentity();
  return LoadRowsAt<T, 4>(p, m, k, Row<T, 4>::Constant(T(1)), U);
}

// Generalised tire and castor friction forces for given loads (third component zero).
template <typename T>
Vec3<T> FrictionForces(const RobotParams<T>& p, const Motion<T>& m, const Kinematic<T>& k,
                       const WheelLoads<T>& q) {
  const T& b = p.geometry.half_track_m;
  const T& l = p.geometry.castor_base_m;
  const T castor = k.kappa_f * q.vertical_front_N + k.kappa_b * q.vertical_rear_N;
  Vec3<T> f;
  f[0] = -k.rho_l * q.vertical_left_N - k.rho_r * q.vertical_right_N - castor * m.u[0];
  f[1] = b * (k.rho_l * q.vertical_left_N - k.rho_r * q.vertical_right_N) - castor * l * l * m.u[1];
  f[2] = T(0);
  return f;
}

// Traction of each drive wheel from its spin equation: I2w theta_ddot = tau - r rho Q3 - r F1.
template <typename T>
void FillTraction(const RobotParams<T>& p, const Kinematic<T>& k, const Vec3<T>& ud, const T& tl,
                  const T& tr, WheelLoads<T>* q) {
  const T& r = p.geometry.wheel_radius_m;
  const T& b = p.geometry.half_track_m;
  const T& I2w = p.wheel.spin_inertia_kgm2;
  q->traction_left_N = (tl - r * k.rho_l * q->vertical_left_N - I2w * (ud[0] - b * ud[1]) / r) / r;
  q->traction_right_N = (tr - r * k.rho_r * q->vertical_right_N - I2w * (ud[0] + b * ud[1]) / r) / r;
}

// Motor torque per wheel K_t (I - I0(w)) plus the floor disturbance [N m].
template <typename T>
void MotorTorques(const RobotParams<T>& p, const Kinematic<T>& k, const DriveInput<T>& in, T* tl,
                  T* tr) {
  const T& r = p.geometry.wheel_radius_m;
  *tl = p.left.torque_constant_Nm_per_A * (in.current_left_A - NoLoadCurrent(p.left, k.wl, r)) +
        in.disturbance_left_Nm;
  *tr = p.right.torque_constant_Nm_per_A * (in.current_right_A - NoLoadCurrent(p.right, k.wr, r)) +
        in.disturbance_right_Nm;
}

}  // namespace detail

namespace detail {

// M u_dot - D - tau_load: Eq. 3.74 without the friction and the drive torques (the inverse
// dynamics subtracts the friction; its third row is the load's equation).
template <typename T>
Vec3<T> MotionTermsSC(const RobotParams<T>& p, const Motion<T>& m, const T& s, const T& c, const Vec3<T>& u_dot) {
  return MassMatrixSC(p, s, c) * u_dot - BiasVectorSC(p, m, s, c) - LoadForcesS(p, m, s);
}
template <typename T>
Vec3<T> MotionTerms(const RobotParams<T>& p, const Motion<T>& m, const Vec3<T>& u_dot) {
  using std::cos;
  using std::sin;
  if (!p.load.present) return MotionTermsSC(p, m, T(0), T(1), u_dot);
  return MotionTermsSC(p, m, T(sin(m.swing_rad)), T(cos(m.swing_rad)), u_dot);
}

}  // namespace detail

// Wheel loads for a known acceleration (e.g. the desired trajectory's), without traction.
template <typename T>
WheelLoads<T> ComputeWheelLoads(const RobotParams<T>& p, const Motion<T>& m, const Vec3<T>& u_dot) {
  const auto k = detail::MakeKinematic(p, m);
  return detail::LoadsAt(p, m, k, u_dot);
}

// Forward dynamics: amplifier currents (and floor torques) -> u_dot, with the dynamic wheel loads
// and the friction they scale solved together with the accelerations.
template <typename T>
Vec3<T> ForwardDynamics(const RobotParams<T>& p, const Motion<T>& m, const DriveInput<T>& in,
                        WheelLoads<T>* loads_out = nullptr) {
  const auto k = detail::MakeKinematic(p, m);
  const T& r = p.geometry.wheel_radius_m;
  const T& b = p.geometry.half_track_m;
  T tl, tr;
  detail::MotorTorques(p, k, in, &tl, &tr);
  Vec3<T> rhs = detail::BiasVectorSC(p, m, k.s, k.c) + detail::LoadForcesS(p, m, k.s);
  rhs[0] += (tl + tr) / r;
  rhs[1] += b * (tr - tl) / r;

  // Friction is affine in u_dot through the loads: f = f0 + F u_dot.
  const detail::LoadRows<T, 4> q = detail::LoadsAtRestAndUnit(p, m, k);
  const Vec3<T> f0 = detail::FrictionForces(p, m, k, q.Column(0));
  Mat3<T> A = detail::MassMatrixSC(p, k.s, k.c);
  const int n = p.load.present ? 3 : 2;
  for (int j = 0; j < n; ++j) {
    const Vec3<T> fj = detail::FrictionForces(p, m, k, q.Column(j + 1)) - f0;
    A.col(j) -= fj;
  }
  rhs += f0;
  const Vec3<T> ud = A.partialPivLu().solve(rhs);
  if (loads_out) {
    *loads_out = detail::LoadsAt(p, m, k, ud);
    detail::FillTraction(p, k, ud, tl, tr, loads_out);
  }
  return ud;
}

// Result of the inverse dynamics.
template <typename T>
struct InverseResult {
  T current_left_A;          // amplifier current needed, no-load current included
  T current_right_A;
  T torque_left_Nm;          // net motor torque K_t (I - I0)
  T torque_right_Nm;
  T swing_residual_Nm;       // M3 u_dot - D3 - tau3: zero when u_dot[2] obeys the load's equation
  WheelLoads<T> loads;
};

// Inverse dynamics: (zeta, u, u_dot) -> the two currents. The exact inverse of ForwardDynamics
// for the first two equations; the third is returned as a residual (zero for a consistent
// u_dot[2], e.g. from SwingAcceleration or a measured swing).
template <typename T>
InverseResult<T> InverseDynamics(const RobotParams<T>& p, const Motion<T>& m, const Vec3<T>& u_dot,
                                 const T& disturbance_left_Nm = T(0),
                                 const T& disturbance_right_Nm = T(0)) {
  const auto k = detail::MakeKinematic(p, m);
  const T& r = p.geometry.wheel_radius_m;
  const T& b = p.geometry.half_track_m;
  InverseResult<T> out;
  out.loads = detail::LoadsAt(p, m, k, u_dot);
  const Vec3<T> motion = detail::MotionTermsSC(p, m, k.s, k.c, u_dot);
  const Vec3<T> need = motion - detail::FrictionForces(p, m, k, out.loads);
  // need[0] = (tl + tr)/r, need[1] = b (tr - tl)/r.
  const T tl = r / T(2) * (need[0] - need[1] / b);
  const T tr = r / T(2) * (need[0] + need[1] / b);
  out.torque_left_Nm = tl - disturbance_left_Nm;
  out.torque_right_Nm = tr - disturbance_right_Nm;
  out.current_left_A = out.torque_left_Nm / p.left.torque_constant_Nm_per_A +
                       detail::NoLoadCurrent(p.left, k.wl, r);
  out.current_right_A = out.torque_right_Nm / p.right.torque_constant_Nm_per_A +
                        detail::NoLoadCurrent(p.right, k.wr, r);
  out.swing_residual_Nm = p.load.present ? motion[2] : T(0);  // the friction has no third component
  detail::FillTraction(p, k, u_dot, tl, tr, &out.loads);
  return out;
}

// The load's own equation (third row of Eq. 3.74) solved for the swing acceleration given the
// vehicle's accelerations: what a computed-torque controller uses for zeta_ddot.
template <typename T>
T SwingAcceleration(const RobotParams<T>& p, const Motion<T>& m, const T& u1_dot, const T& u6_dot) {
  using std::cos;
  using std::sin;
  if (!p.load.present) return T(0);
  const T s = sin(m.swing_rad), c = cos(m.swing_rad);
  const Mat3<T> M = detail::MassMatrixSC(p, s, c);
  const T rhs = detail::BiasVectorSC(p, m, s, c)[2] + detail::LoadForcesS(p, m, s)[2] - M(2, 0) * u1_dot -
                M(2, 1) * u6_dot;
  return rhs / M(2, 2);
}

// The load's equation as a residual, M3 u_dot - D3 - tau3 [N m] (InverseDynamics'
// swing_residual_Nm): zero when u_dot[2] obeys it. It needs no wheel loads (the friction has no
// third component), so the equation error's swing rows use it instead of the whole inverse.
template <typename T>
T SwingResidual(const RobotParams<T>& p, const Motion<T>& m, const Vec3<T>& u_dot) {
  return p.load.present ? detail::MotionTerms(p, m, u_dot)[2] : T(0);
}

// Kinetic energy 1/2 u'Mu plus the load's potential energy m_E g (k - z cos zeta) [J].
template <typename T>
T MechanicalEnergy(const RobotParams<T>& p, const Motion<T>& m) {
  using std::cos;
  Mat3<T> M = MassMatrix(p, m.swing_rad);
  if (!p.load.present) M(2, 2) = T(0);
  T E = T(0.5) * m.u.dot(M * m.u);
  if (p.load.present) {
    E += p.load.mass_kg * p.site.gravity_mps2 *
         (p.load.pivot_height_m - p.load.arm_length_m * cos(m.swing_rad));
  }
  return E;
}

}  // namespace wmrid
