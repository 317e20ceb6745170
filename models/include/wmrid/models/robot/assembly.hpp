// The generic model of a wheeled robot assembled from its units by Kane's five steps (thesis
// §3.3.3), for any RobotDescription (description.hpp), templated on the scalar (double, Jet):
//
//   M(q) u_dot = D(q, u) + tau_g(q, u) + B(q) tau_motors + f(q, u, Q3(u_dot))
//
// Step 1 (non-holonomic equations). The body's full planar speeds are U = (u1 forward, u2 lateral,
// u6 yaw) of G in the vehicle frame, plus u7 = zeta_dot of the load. Each drive-only or fixed
// wheel forbids lateral slip of its contact: -s_b (u1 - y u6) + c_b (u2 + x u6) = 0. These rows
// are eliminated by Gaussian elimination, taking u2 as the dependent speed first, then u6, then
// u1, so the independent speeds u keep their physical names (differential drive: (u1, u6);
// tricycle: (u1, u6) with u2 = -x_rear u6, Eq. 3.50; omni and skid steer: (u1, u2, u6)); then u7.
// U = C u with C constant. Every wheel rate theta_dot = h . v_mount / r (no longitudinal slip)
// and steer rate phi_dot = -u6 + a . v_mount / d (Eq. 3.18 with x_w = -d) is a dependent speed,
// h the wheel's heading and a its axle direction in the vehicle frame.
// Step 2 (partial velocities) by construction: the velocity of every mass centre and contact is
// linear in U with coefficients written out below (holonomic partial velocities, Tables 3.2, 3.3,
// 3.8, 3.9); the non-holonomic ones are those times C (Eq. 3.3).
// Steps 3-5: per body, M += m V'V + W'IW, D -= m V'a0 + W'(I alpha0 + w x Iw) (Eqs. 3.5, 3.6,
// a0, alpha0 the speed-dependent accelerations); generalised active forces of gravity, pivot
// damping, drive and steer torques (tau theta_dot_u, tau_s phi_dot_u: the reactions act on the
// body, Table 3.24) and friction, summed over the units (Eq. 3.7). u'D = -1/2 u' M_dot u.
//
// Constraint forces (§3.3.4; the 'virtual' speeds u3, u4, u5 and the eliminated lateral speeds)
// are the Newton-Euler balance of the whole system about G:
//   vertical  sum Q3 = sum m (a_z + g)
//   roll      sum (y_c - r rho a_x) Q3 = H_x - h F_y + g sum m y      (F, H: sum m a, sum of
//   pitch     sum (x_c + r rho a_y) Q3 = -H_y - h F_x + g sum m x       p x m a + dH/dt about G)
// with the rolling resistance as a couple -r rho Q3 a on each wheel (Eq. 3.23) and every horizontal
// contact force at floor level (so only their totals F_x, F_y enter). With more than three
// contacts the loads are statically indeterminate (the thesis uses symmetry, §3.3.4); here the
// part of the loads beyond each unit's own weight is required to have no component in the null
// space of the mount-point statics [1; x; y] (the minimum-norm split of a rigid floor without
// trail and rolling couples). For the differential drive with castors at (+-l, 0) this is the
// thesis's split (Eqs. 3.79, 3.80: the drive pair carries the wheel units and half the rest).
// Lateral forces of the constrained units: the minimum-norm solution of sum Q2_k c_k = r_full,
// r_full the residual of Kane's equations in the full speeds U (the thesis's equal split for the
// differential drive). Tractions from each wheel's spin balance I2 theta_ddot = tau - r rho Q3 - r F1;
// a massless steered unit's lateral force from its steer balance tau_s = d F2.
// The loads are affine in u_dot and the friction linear in the loads, so the forward dynamics
// folds them into one linear solve and the inverse dynamics is its exact inverse. The thesis's
// constraint equations (3.55, 3.64, 3.69) put the drive torque's reaction on the body instead of
// the traction force at the floor (arm h); the balance above keeps the traction, as dynamics.hpp.
//
// Friction (Eq. 3.8) at each wheel: F = sign(v) C_f (1 + D_f |v|) Q3, v = r theta_dot; castors
// opposing their swivel point's velocity; slipping wheels' lateral law of description.hpp.
// Signs and magnitudes are smoothed below kSmoothSpeed_mps (slip: its own smoothing speed).
//
// Inverse dynamics: the motor currents for (q, u, u_dot). Speeds no motor acts on (the load's
// swing, a skid steer's lateral speed) return their equation's residual instead. With more motors
// than actuated speeds (the omni's eight, a skid steer's four) the currents are the
// minimum-norm ||I|| solution: I = G'(G G')^-1 b. The structure (C, the lateral pseudo-inverse,
// the load null space, which speeds are actuated) is computed once by Assemble from the values of
// the geometry, so derivatives with respect to unit positions do not flow through it.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "wmrid/models/robot/description.hpp"
#include "wmrid/models/scalar.hpp"

namespace wmrid::robot {

template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Mat3 = Eigen::Matrix<T, 3, 3>;
template <typename T>
using Vec4 = Eigen::Matrix<T, 4, 1>;
template <typename T>
using Mat4 = Eigen::Matrix<T, 4, 4>;
template <typename T>
using Mat34 = Eigen::Matrix<T, 3, 4>;
template <typename T>
using MotorVec = Eigen::Matrix<T, kMaxMotors, 1>;

// Indices of the full speeds U.
enum FullSpeed { kFullU1 = 0, kFullU2 = 1, kFullU6 = 2, kFullU7 = 3 };

// Configuration the dynamics depend on: the load's swing angle and each steered unit's steer
// angle (indexed like the units; unused entries ignored).
template <typename T>
struct Configuration {
  T swing_rad = T(0);
  std::array<T, kMaxUnits> steer_rad{};
};

// Motor inputs, indexed like RobotDescription::drives: amplifier current and an external torque.
template <typename T>
struct MotorInput {
  MotorVec<T> current_A = MotorVec<T>::Zero();
  MotorVec<T> disturbance_Nm = MotorVec<T>::Zero();
};

// Floor forces on one unit [N] in the unit's own frame: longitudinal along its heading (traction
// or castor friction), lateral along its axle (left of the heading), vertical up.
template <typename T>
struct UnitLoad {
  T longitudinal_N = T(0);
  T lateral_N = T(0);
  T vertical_N = T(0);
  T heading_rad = T(0);  // heading of the wheel in the vehicle frame
};

template <typename T>
struct Loads {
  std::array<UnitLoad<T>, kMaxUnits> unit{};
};

// What of M and of the constraint-force balance depends on neither q nor u: the contributions of
// the body D and of every fixed-heading unit's rotating part (constant partial velocities and
// inertias), summed by Assemble with AddBody at rest; and each such body's mass, position and spin
// inertia for the speed-dependent terms that Evaluate adds.
template <typename T>
struct FixedBodies {
  Mat4<T> M = Mat4<T>::Zero();
  Vec4<T> G = Vec4<T>::Zero();
  Mat34<T> dF = Mat34<T>::Zero(), dH = Mat34<T>::Zero();
  T weight = T(0), weight_x = T(0), weight_y = T(0);
  int count = 0;
  std::array<int, kMaxUnits + 1> unit{};  // the unit, -1 for the body
  std::array<T, kMaxUnits + 1> mass_kg{}, x_m{}, y_m{}, z_m{}, spin_inertia_kgm2{};
};

// The assembled robot: the description and the structure of Step 1. A model is not edited after
// Assemble (it holds values computed from desc); to change a parameter, assemble again.
template <typename T>
struct RobotModel {
  RobotDescription<T> desc;
  int n = 0;                                 // independent speeds
  int n_units = 0;
  int n_motors = 0;
  std::array<int, 4> full_index{};           // full speed of independent speed j
  Mat4<T> C = Mat4<T>::Zero();               // U = C u (columns >= n zero)
  std::array<bool, 4> actuated{};            // some motor acts on independent speed j
  int n_lat = 0;                             // units with a lateral constraint
  std::array<int, kMaxUnits> lat_unit{};
  Eigen::Matrix<double, kMaxUnits, 4> lat_pinv = Eigen::Matrix<double, kMaxUnits, 4>::Zero();
  int n_null = 0;                            // indeterminacy rows of the vertical loads
  Eigen::Matrix<double, kMaxUnits, kMaxUnits> null_rows = Eigen::Matrix<double, kMaxUnits, kMaxUnits>::Zero();
  std::vector<std::string> speed_names;      // "u1_forward_mps", "u2_lateral_mps", "u6_yaw_radps", "u7_swing_radps"
  std::array<T, kMaxUnits> heading_cos{}, heading_sin{};  // fixed-heading units' cos, sin of heading_rad
  FixedBodies<T> fixed;                      // the constant parts of Evaluate
};

// The first problem of a description, or false when it can be assembled: fewer than three units,
// a unit without a radius, a steered unit or castor without a trail or with mass, a motor index
// out of range or on a unit type that has none, two units at one point, contacts on one line, or
// fixed wheels that leave the body no motion.
template <typename T>
bool FindProblem(const RobotDescription<T>& d, DescriptionProblem* p);

// Assembles the model (Step 1 and the load structure). Throws std::invalid_argument with the
// problem's text when FindProblem finds one.
template <typename T>
RobotModel<T> Assemble(const RobotDescription<T>& d);

// ---------------------------------------------------------------------------------------------
namespace detail {

inline constexpr double kSlipEps = 1e-12;

template <typename T>
Vec3<T> Cross(const Vec3<T>& a, const Vec3<T>& b) {
  return Vec3<T>(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]);
}

// No-load current of one motor at rate w (App. B), blended across w = 0 as dynamics.hpp does.
template <typename T>
T NoLoad(const DriveParams<T>& d, const T& w, double eps) {
  const T s = SmoothSign(w, eps);
  const T wf = T(0.5) * (T(1) + s);
  const auto& f = d.noload_forward_A;
  const auto& b = d.noload_reverse_A;
  return wf * (f[0] + f[1] * w + f[2] * w * w) + (T(1) - wf) * (b[0] + b[1] * w + b[2] * w * w);
}

// A X = B for a small fixed N by Gaussian elimination with partial pivoting (pivots chosen on the
// values, so a Jet takes the double's path): Eigen's PartialPivLU in a few loops, without its
// dynamic-size kernels.
template <typename T, int N, int K>
Eigen::Matrix<T, N, K> SolveSmall(Eigen::Matrix<T, N, N> A, Eigen::Matrix<T, N, K> B) {
  for (int k = 0; k < N; ++k) {
    int p = k;
    double best = std::abs(Value(A(k, k)));
    for (int i = k + 1; i < N; ++i) {
      const double v = std::abs(Value(A(i, k)));
      if (v > best) best = v, p = i;
    }
    if (p != k) {
      A.row(k).swap(A.row(p));
      B.row(k).swap(B.row(p));
    }
    const T inv = T(1) / A(k, k);
    A(k, k) = inv;
    for (int i = k + 1; i < N; ++i) {
      const T f = A(i, k) * inv;
      for (int j = k + 1; j < N; ++j) A(i, j) -= f * A(k, j);
      for (int j = 0; j < K; ++j) B(i, j) -= f * B(k, j);
    }
  }
  for (int k = N - 1; k >= 0; --k) {
    for (int i = k + 1; i < N; ++i)
      for (int j = 0; j < K; ++j) B(k, j) -= A(k, i) * B(i, j);
    for (int j = 0; j < K; ++j) B(k, j) *= A(k, k);  // the pivot's reciprocal
  }
  return B;
}

// A fixed-heading unit with a rotating part of its own (mass or inertia).
template <typename T>
bool HasRotatingPart(const WheelUnit<T>& w) {
  return HasFixedHeading(w.type) &&
         (Value(w.mass_kg) > 0 || Value(w.spin_inertia_kgm2) > 0 || Value(w.yaw_inertia_kgm2) > 0);
}

// Everything one evaluation at (q, U) needs, in the full speeds.
template <typename T>
struct Eval {
  Mat4<T> M = Mat4<T>::Zero();     // full mass matrix
  Vec4<T> D = Vec4<T>::Zero();     // full Coriolis and centrifugal terms
  Vec4<T> G = Vec4<T>::Zero();     // gravity and pivot damping
  Vec3<T> F0 = Vec3<T>::Zero(), H0 = Vec3<T>::Zero();   // sum m a0, sum p x m a0 + dH0
  Mat34<T> dF = Mat34<T>::Zero(), dH = Mat34<T>::Zero(); // their derivatives with respect to U_dot
  T weight = T(0), weight_x = T(0), weight_y = T(0);     // sum m g, sum m g x, sum m g y
  // Per unit.
  std::array<T, kMaxUnits> hx{}, hy{}, cx{}, cy{};       // heading, contact point
  std::array<T, kMaxUnits> heading{};                    // heading angle (castors: filled by FillLoads)
  std::array<T, kMaxUnits> rate{}, steer_rate{};         // theta_dot, phi_dot
  std::array<Vec4<T>, kMaxUnits> rate_u{}, steer_u{};    // their partials in U
  std::array<T, kMaxUnits> rho{};                        // rolling friction per newton (signed)
  std::array<T, kMaxUnits> castor_speed{};               // castor: smoothed swivel speed
  std::array<T, kMaxUnits> own_weight{};                 // unit's own weight [N]
  std::array<T, kMaxUnits> slip_perQ{}, slip_indep{};    // slipping: lateral force = perQ Q3 + indep
  Eigen::Matrix<T, 4, kMaxUnits> Phi = Eigen::Matrix<T, 4, kMaxUnits>::Zero();  // friction per Q3
  Vec4<T> f_indep = Vec4<T>::Zero();                     // friction independent of the loads
  Vec4<T> U = Vec4<T>::Zero();
};

// Adds one rigid body: mass m at p (from G), partial velocities V and angular velocities W in U,
// speed-dependent accelerations a0, alpha0, angular velocity w, central inertia I (vehicle frame).
// Without `speed_terms` (a body at rest) D, F0 and H0 are left alone.
template <typename T>
void AddBody(Eval<T>& e, const T& m, const Vec3<T>& p, const Mat34<T>& V, const Mat34<T>& W,
             const Vec3<T>& a0, const Mat3<T>& I, const Vec3<T>& alpha0, const Vec3<T>& w, const T& g,
             bool speed_terms) {
  const Mat34<T> IW = I * W;
  e.M.noalias() += m * V.transpose() * V + W.transpose() * IW;
  if (speed_terms) {
    const Vec3<T> Iw = I * w;
    const Vec3<T> dH0 = I * alpha0 + Cross(w, Iw);
    e.D.noalias() -= m * V.transpose() * a0 + W.transpose() * dH0;
    const Vec3<T> ma0 = m * a0;
    e.F0 += ma0;
    e.H0 += Cross(p, ma0) + dH0;
  }
  e.G.noalias() -= (m * g) * V.row(2).transpose();
  e.dF += m * V;
  for (int j = 0; j < 4; ++j) {
    const Vec3<T> mv = m * V.col(j);
    e.dH.col(j) += Cross(p, mv) + IW.col(j);
  }
  e.weight += m * g;
  e.weight_x += m * g * p[0];
  e.weight_y += m * g * p[1];
}

template <typename T>
void Evaluate(const RobotModel<T>& model, const Configuration<T>& q, const Vec4<T>& u, Eval<T>& e) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const RobotDescription<T>& d = model.desc;
  const T& g = d.gravity_mps2;
  e.U = model.C * u;
  const T& u1 = e.U[0];
  const T& u2 = e.U[1];
  const T& u6 = e.U[2];
  const T& u7 = e.U[3];

  // The body D (Table 3.8) and the fixed-heading units' rotating parts: the parts of AddBody that
  // do not depend on the speeds come from Assemble (FixedBodies); their speed terms follow the units.
  const FixedBodies<T>& fb = model.fixed;
  e.M = fb.M;
  e.G = fb.G;
  e.dF = fb.dF;
  e.dH = fb.dH;
  e.weight = fb.weight;
  e.weight_x = fb.weight_x;
  e.weight_y = fb.weight_y;

  // Suspended load (§3.4.7, Table 3.9, Eqs. 3.70-3.73): E at (i, z s, k - z c), w = (u7, 0, u6).
  if (d.load.present) {
    const T s = sin(q.swing_rad), c = cos(q.swing_rad);
    const T& mE = d.load.mass_kg;
    const T& z = d.load.arm_length_m;
    const T& i = d.load.pivot_offset_m;
    const T& k = d.load.pivot_height_m;
    const auto& IE = d.load.inertia_kgm2;
    Mat34<T> V = Mat34<T>::Zero();
    V(0, 0) = T(1);
    V(0, 2) = -z * s;
    V(1, 1) = T(1);
    V(1, 2) = i;
    V(1, 3) = z * c;
    V(2, 3) = z * s;
    Mat34<T> W = Mat34<T>::Zero();
    W(0, 3) = T(1);
    W(2, 2) = T(1);
    const T vx = u1 - z * s * u6, vy = u2 + i * u6 + z * c * u7;
    const Vec3<T> a0(-z * c * u6 * u7 - u6 * vy, -z * s * u7 * u7 + u6 * vx, z * c * u7 * u7);
    Mat3<T> I = Mat3<T>::Zero();
    I(0, 0) = IE[0];
    I(1, 1) = IE[1] * c * c + IE[2] * s * s;
    I(2, 2) = IE[1] * s * s + IE[2] * c * c;
    I(1, 2) = I(2, 1) = (IE[1] - IE[2]) * s * c;
    AddBody(e, mE, Vec3<T>(i, z * s, k - z * c), V, W, a0, I, Vec3<T>(T(0), u6 * u7, T(0)),
            Vec3<T>(u7, T(0), u6), g, true);
    e.G[3] -= d.load.pivot_damping_Nms * u7;
  }

  // Units.
  for (int n = 0; n < model.n_units; ++n) {
    const WheelUnit<T>& w = d.units[n];
    const T& r = w.radius_m;
    // Velocity of the mount point (u1 - y u6, u2 + x u6) and its partials in U.
    const T vx = u1 - w.y_m * u6, vy = u2 + w.x_m * u6;
    const Vec4<T> Vx(T(1), T(0), -w.y_m, T(0)), Vy(T(0), T(1), w.x_m, T(0));
    T hx, hy;
    e.own_weight[n] = T(0);
    e.steer_rate[n] = T(0);
    e.steer_u[n].setZero();
    e.castor_speed[n] = T(0);
    e.slip_perQ[n] = e.slip_indep[n] = T(0);
    const TireFriction<T>& tf = w.tire;
    if (w.type == UnitType::kCastor) {
      const T v = sqrt(vx * vx + vy * vy + T(kSmoothSpeed_mps * kSmoothSpeed_mps));
      hx = vx / v;
      hy = vy / v;
      e.cx[n] = w.x_m - w.offset_m * hx;
      e.cy[n] = w.y_m - w.offset_m * hy;
      e.castor_speed[n] = v;
      e.rate[n] = v / r;
      e.rate_u[n].setZero();
      e.rho[n] = T(0);  // no rolling couple: the castor's friction is a force at its contact
      const T kappa = tf.rolling_coefficient * (T(1) + tf.speed_coefficient_s_per_m * v) / v;
      e.Phi.col(n) = -kappa * (vx * Vx + vy * Vy);
    } else {
      if (IsSteered(w.type)) {
        hx = cos(q.steer_rad[n]);
        hy = sin(q.steer_rad[n]);
        e.heading[n] = q.steer_rad[n];
        e.cx[n] = w.x_m - w.offset_m * hx;
        e.cy[n] = w.y_m - w.offset_m * hy;
        // phi_dot = -u6 + a . v_s / d, a = (-hy, hx).
        e.steer_u[n] = (-hy * Vx + hx * Vy) / w.offset_m;
        e.steer_u[n][2] -= T(1);
        e.steer_rate[n] = e.steer_u[n].dot(e.U);
      } else {
        hx = model.heading_cos[n];
        hy = model.heading_sin[n];
        e.heading[n] = w.heading_rad;
        e.cx[n] = w.x_m;
        e.cy[n] = w.y_m;
      }
      const Vec4<T> roll_u = hx * Vx + hy * Vy;  // partials of r theta_dot
      const T vroll = hx * vx + hy * vy;
      const T inv_r = T(1) / r;
      e.rate_u[n] = roll_u * inv_r;
      e.rate[n] = vroll * inv_r;
      const T av = SmoothAbs(vroll, kSmoothSpeed_mps);
      e.rho[n] = (vroll / av) * tf.rolling_coefficient * (T(1) + tf.speed_coefficient_s_per_m * av);
      e.Phi.col(n) = -e.rho[n] * roll_u;
      if (w.type == UnitType::kSlipping) {
        const Vec4<T> lat_u = -hy * Vx + hx * Vy;
        const T vlat = -hy * vx + hx * vy;
        const double eps = w.lateral.smoothing_speed_mps;
        e.slip_perQ[n] = -w.lateral.coulomb_coefficient * SmoothSign(vlat, eps);
        e.slip_indep[n] = -w.lateral.viscous_Ns_per_m * vlat;
        e.Phi.col(n) += e.slip_perQ[n] * lat_u;
        e.f_indep += e.slip_indep[n] * lat_u;
      }
      if (HasRotatingPart(w)) e.own_weight[n] = w.mass_kg * g;
    }
    e.hx[n] = hx;
    e.hy[n] = hy;
  }

  // Speed terms of the fixed bodies, AddBody's with their constant V and W: a point p fixed in the
  // body has a0 = (-u6 v_y, u6 v_x, 0), so V'a0 = (a0_x, a0_y, -p_y a0_x + p_x a0_y, 0). The body's
  // dH0 = I alpha0 + w x Iw is zero (yaw inertia only, w = u6 n3, alpha0 = 0); a wheel's is
  // -I2 theta_dot u6 h (I alpha0 = -I1 theta_dot u6 h, w x Iw = (I1 - I2) theta_dot u6 h), and
  // W'dH0 = 0 for both (dH0 is horizontal and normal to the axle a).
  for (int k = 0; k < fb.count; ++k) {
    const T& px = fb.x_m[k];
    const T& py = fb.y_m[k];
    const T& pz = fb.z_m[k];
    const T& m = fb.mass_kg[k];
    const T ma0x = -m * u6 * (u2 + px * u6), ma0y = m * u6 * (u1 - py * u6);
    e.D[0] -= ma0x;
    e.D[1] -= ma0y;
    e.D[2] -= px * ma0y - py * ma0x;
    e.F0[0] += ma0x;
    e.F0[1] += ma0y;
    e.H0[0] -= pz * ma0y;
    e.H0[1] += pz * ma0x;
    e.H0[2] += px * ma0y - py * ma0x;
    const int n = fb.unit[k];
    if (n >= 0) {
      const T gyro = fb.spin_inertia_kgm2[k] * e.rate[n] * u6;
      e.H0[0] -= gyro * e.hx[n];
      e.H0[1] -= gyro * e.hy[n];
    }
  }
}

// The constant parts of Evaluate (FixedBodies): AddBody at rest for the body D and for every
// fixed-heading unit's rotating part (Eqs. 3.60-3.62: w = u6 n3 + theta_dot a, alpha0 =
// -theta_dot u6 h, I = I1 (1 - a a') + I2 a a', I1 the diametral inertia, I2 the spin inertia).
template <typename T>
void FillFixedBodies(RobotModel<T>* model) {
  const RobotDescription<T>& d = model->desc;
  FixedBodies<T>& fb = model->fixed;
  fb = FixedBodies<T>();
  Eval<T> e;
  const T& g = d.gravity_mps2;
  const Vec3<T> zero = Vec3<T>::Zero();
  Mat34<T> Wbody = Mat34<T>::Zero();
  Wbody(2, 2) = T(1);
  auto point_partials = [](const T& x, const T& y) {
    Mat34<T> V = Mat34<T>::Zero();
    V(0, 0) = T(1);
    V(0, 2) = -y;
    V(1, 1) = T(1);
    V(1, 2) = x;
    return V;
  };
  auto add = [&fb](int unit, const T& m, const Vec3<T>& p, const T& spin) {
    const int k = fb.count++;
    fb.unit[k] = unit;
    fb.mass_kg[k] = m;
    fb.x_m[k] = p[0];
    fb.y_m[k] = p[1];
    fb.z_m[k] = p[2];
    fb.spin_inertia_kgm2[k] = spin;
  };
  {
    const auto& c = d.body.com_m;
    Mat3<T> I = Mat3<T>::Zero();
    I(2, 2) = d.body.yaw_inertia_kgm2;
    const Vec3<T> p(c[0], c[1], c[2]);
    AddBody(e, d.body.mass_kg, p, point_partials(c[0], c[1]), Wbody, zero, I, zero, zero, g, false);
    add(-1, d.body.mass_kg, p, T(0));
  }
  for (int n = 0; n < model->n_units; ++n) {
    const WheelUnit<T>& w = d.units[n];
    if (!HasRotatingPart(w)) continue;
    const T& hx = model->heading_cos[n];
    const T& hy = model->heading_sin[n];
    const Mat34<T> V = point_partials(w.x_m, w.y_m);
    const Vec4<T> rate_u = (hx * V.row(0).transpose() + hy * V.row(1).transpose()) / w.radius_m;
    const Vec3<T> a(-hy, hx, T(0));
    Mat34<T> W = Wbody;
    W.row(0) += a[0] * rate_u.transpose();
    W.row(1) += a[1] * rate_u.transpose();
    const Mat3<T> I = w.yaw_inertia_kgm2 * Mat3<T>::Identity() +
                      (w.spin_inertia_kgm2 - w.yaw_inertia_kgm2) * (a * a.transpose());
    const Vec3<T> p(w.x_m, w.y_m, w.radius_m - d.body.centre_height_m);
    AddBody(e, w.mass_kg, p, V, W, zero, I, zero, zero, g, false);
    add(n, w.mass_kg, p, w.spin_inertia_kgm2);
  }
  fb.M = e.M;
  fb.G = e.G;
  fb.dF = e.dF;
  fb.dH = e.dH;
  fb.weight = e.weight;
  fb.weight_x = e.weight_x;
  fb.weight_y = e.weight_y;
}

// Vertical-load system S Q3 = rhs0 + R U_dot (see the header comment), solved: Q3 = Q0 + JQ U_dot.
template <typename T>
struct VerticalSolve {
  Eigen::Matrix<T, kMaxUnits, 1> Q0;
  Eigen::Matrix<T, kMaxUnits, 4> JQ;
};

template <typename T>
void SolveVertical(const RobotModel<T>& model, const Eval<T>& e, VerticalSolve<T>* out) {
  const int nc = model.n_units;
  const T& h = model.desc.body.centre_height_m;
  using MatS = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxUnits, kMaxUnits>;
  using MatR = Eigen::Matrix<T, Eigen::Dynamic, 5, 0, kMaxUnits, 5>;
  MatS S(nc, nc);
  MatR R(nc, 5);
  R.setZero();
  for (int c = 0; c < nc; ++c) {
    const T rr = model.desc.units[c].radius_m * e.rho[c];
    S(0, c) = T(1);
    S(1, c) = e.cy[c] + rr * e.hy[c];
    S(2, c) = e.cx[c] + rr * e.hx[c];
  }
  R(0, 4) = e.F0[2] + e.weight;
  R(1, 4) = e.H0[0] - h * e.F0[1] + e.weight_y;
  R(2, 4) = -e.H0[1] - h * e.F0[0] + e.weight_x;
  for (int j = 0; j < 4; ++j) {
    R(0, j) = e.dF(2, j);
    R(1, j) = e.dH(0, j) - h * e.dF(1, j);
    R(2, j) = -e.dH(1, j) - h * e.dF(0, j);
  }
  for (int k = 0; k < model.n_null; ++k) {
    T own(0);
    for (int c = 0; c < nc; ++c) {
      S(3 + k, c) = T(model.null_rows(k, c));
      own += T(model.null_rows(k, c)) * e.own_weight[c];
    }
    R(3 + k, 4) = own;
  }
  out->Q0.setZero();
  out->JQ.setZero();
  // Fixed-size solves for the usual three and four contacts.
  auto store = [&](const auto& X) {
    out->Q0.head(nc) = X.col(4);
    out->JQ.topRows(nc) = X.leftCols(4);
  };
  if (nc == 3) {
    const Eigen::Matrix<T, 3, 3> S3 = S.template topLeftCorner<3, 3>();
    const Eigen::Matrix<T, 3, 5> R3 = R.template topRows<3>();
    store(SolveSmall<T, 3, 5>(S3, R3));
  } else if (nc == 4) {
    const Eigen::Matrix<T, 4, 4> S4 = S.template topLeftCorner<4, 4>();
    const Eigen::Matrix<T, 4, 5> R4 = R.template topRows<4>();
    store(SolveSmall<T, 4, 5>(S4, R4));
  } else {
    store(MatR(S.partialPivLu().solve(R)));
  }
}

// Generalised motor torques in U per newton metre of each motor's torque.
template <typename T>
void MotorPartials(const RobotModel<T>& model, const Eval<T>& e, Eigen::Matrix<T, 4, kMaxMotors>* Bm) {
  Bm->setZero();
  for (int n = 0; n < model.n_units; ++n) {
    const WheelUnit<T>& w = model.desc.units[n];
    if (w.drive >= 0) Bm->col(w.drive) += e.rate_u[n];
    if (w.steer >= 0) Bm->col(w.steer) += e.steer_u[n];
  }
}

// Rate of each motor (wheel rate for drives, steer rate for steer motors) and its no-load current.
template <typename T>
void MotorRates(const RobotModel<T>& model, const Eval<T>& e, MotorVec<T>* rate, MotorVec<T>* i0) {
  rate->setZero();
  i0->setZero();
  for (int n = 0; n < model.n_units; ++n) {
    const WheelUnit<T>& w = model.desc.units[n];
    const double eps = kSmoothSpeed_mps / Value(w.radius_m);
    if (w.drive >= 0) {
      (*rate)[w.drive] = e.rate[n];
      (*i0)[w.drive] = NoLoad(model.desc.drives[w.drive], e.rate[n], eps);
    }
    if (w.steer >= 0) {
      (*rate)[w.steer] = e.steer_rate[n];
      (*i0)[w.steer] = NoLoad(model.desc.drives[w.steer], e.steer_rate[n], eps);
    }
  }
}

// Net motor torques K_t (I - I0) + disturbance.
template <typename T>
MotorVec<T> MotorTorques(const RobotModel<T>& model, const MotorVec<T>& i0, const MotorInput<T>& in) {
  MotorVec<T> tau = MotorVec<T>::Zero();
  for (int m = 0; m < model.n_motors; ++m) {
    tau[m] = model.desc.drives[m].torque_constant_Nm_per_A * (in.current_A[m] - i0[m]) + in.disturbance_Nm[m];
  }
  return tau;
}

template <typename T>
Mat4<T> Project(const RobotModel<T>& model, const Mat4<T>& A_full) {
  Mat4<T> A = model.C.transpose() * A_full * model.C;
  for (int j = model.n; j < 4; ++j) A(j, j) = T(1);
  return A;
}

// The floor forces once U_dot, the loads and the motor torques are known.
template <typename T>
void FillLoads(const RobotModel<T>& model, const Eval<T>& e, const Eigen::Matrix<T, kMaxUnits, 1>& Q3,
               const Vec4<T>& Ud, const MotorVec<T>& tau, const Vec4<T>& tau_full, Loads<T>* out) {
  using std::atan2;
  const RobotDescription<T>& d = model.desc;
  Vec4<T> r_full = e.M * Ud - e.D - e.G - tau_full - e.f_indep;
  for (int c = 0; c < model.n_units; ++c) r_full -= e.Phi.col(c) * Q3[c];
  for (int c = 0; c < model.n_units; ++c) {
    const WheelUnit<T>& w = d.units[c];
    UnitLoad<T>& L = out->unit[c];
    L.vertical_N = Q3[c];
    L.heading_rad = w.type == UnitType::kCastor ? atan2(e.hy[c], e.hx[c]) : e.heading[c];
    L.lateral_N = T(0);
    const T td = w.drive >= 0 ? tau[w.drive] : T(0);
    if (w.type == UnitType::kCastor) {
      // -kappa Q3 v_s along the heading: magnitude C_f (1 + D_f v) Q3 |v_s| / v (v smoothed).
      using std::sqrt;
      const T& v = e.castor_speed[c];
      const T vs = sqrt(e.hx[c] * e.hx[c] + e.hy[c] * e.hy[c] + T(1e-300));
      L.longitudinal_N = -w.tire.rolling_coefficient * (T(1) + w.tire.speed_coefficient_s_per_m * v) * Q3[c] * vs;
      continue;
    }
    const T& r = w.radius_m;
    const T theta_dd = e.rate_u[c].dot(Ud);
    L.longitudinal_N = (td - r * e.rho[c] * Q3[c] - w.spin_inertia_kgm2 * theta_dd) / r;
    if (IsSteered(w.type)) L.lateral_N = tau[w.steer] / w.offset_m;
    if (w.type == UnitType::kSlipping) L.lateral_N = e.slip_perQ[c] * Q3[c] + e.slip_indep[c];
  }
  for (int k = 0; k < model.n_lat; ++k) {
    T q2(0);
    for (int j = 0; j < 4; ++j) q2 += T(model.lat_pinv(k, j)) * r_full[j];
    out->unit[model.lat_unit[k]].lateral_N = q2;
  }
}

}  // namespace detail

// ---------------------------------------------------------------------------------------------
// The public functions. Vectors of speeds are Vec4 with the model's n independent speeds first (in
// the order of model.speed_names) and zeros after; motor vectors follow desc.drives.

// M(q) (n x n block; identity on the unused diagonal).
template <typename T>
Mat4<T> MassMatrix(const RobotModel<T>& model, const Configuration<T>& q) {
  detail::Eval<T> e;
  detail::Evaluate(model, q, Vec4<T>::Zero().eval(), e);
  return detail::Project(model, e.M);
}

// D(q, u): Coriolis and centrifugal terms (Eq. 3.74's D).
template <typename T>
Vec4<T> BiasVector(const RobotModel<T>& model, const Configuration<T>& q, const Vec4<T>& u) {
  detail::Eval<T> e;
  detail::Evaluate(model, q, u, e);
  return model.C.transpose() * e.D;
}

// Generalised forces of gravity and the load's pivot damping.
template <typename T>
Vec4<T> GravityAndDamping(const RobotModel<T>& model, const Configuration<T>& q, const Vec4<T>& u) {
  detail::Eval<T> e;
  detail::Evaluate(model, q, u, e);
  return model.C.transpose() * e.G;
}

// Forward dynamics: motor currents (and external torques) -> u_dot, the wheel loads and the
// friction they scale solved together with the accelerations. `loads_out` receives the floor forces.
namespace detail {

// Forward dynamics from an evaluation already made at (q, u).
template <typename T>
Vec4<T> ForwardFromEval(const RobotModel<T>& model, const Eval<T>& e, const MotorInput<T>& in, Loads<T>* loads_out,
                        T* power_out) {
  VerticalSolve<T> vs;
  SolveVertical(model, e, &vs);
  Eigen::Matrix<T, 4, kMaxMotors> Bm;
  MotorPartials(model, e, &Bm);
  MotorVec<T> rate, i0;
  MotorRates(model, e, &rate, &i0);
  const MotorVec<T> tau = MotorTorques(model, i0, in);
  const Vec4<T> tau_full = Bm * tau;
  const int nc = model.n_units;
  Mat4<T> A_full = e.M;
  Vec4<T> b_full = e.D + e.G + tau_full + e.f_indep;
  for (int c = 0; c < nc; ++c) {
    A_full.noalias() -= e.Phi.col(c) * vs.JQ.row(c);
    b_full += e.Phi.col(c) * vs.Q0[c];
  }
  const Mat4<T> A = Project(model, A_full);
  const Vec4<T> b = model.C.transpose() * b_full;
  const Vec4<T> ud = SolveSmall<T, 4, 1>(A, b);
  if (loads_out || power_out) {
    const Vec4<T> Ud = model.C * ud;
    const Eigen::Matrix<T, kMaxUnits, 1> Q3 = vs.Q0 + vs.JQ * Ud;
    if (loads_out) FillLoads(model, e, Q3, Ud, tau, tau_full, loads_out);
    if (power_out) {
      Vec4<T> f = tau_full + e.f_indep;
      for (int c = 0; c < nc; ++c) f += e.Phi.col(c) * Q3[c];
      if (model.desc.load.present) f[3] -= model.desc.load.pivot_damping_Nms * e.U[3];
      *power_out = e.U.dot(f);
    }
  }
  return ud;
}

}  // namespace detail

// `power_out` receives the power of the motors, the friction and the pivot damping [W].
template <typename T>
Vec4<T> ForwardDynamics(const RobotModel<T>& model, const Configuration<T>& q, const Vec4<T>& u,
                        const MotorInput<T>& in, Loads<T>* loads_out = nullptr, T* power_out = nullptr) {
  detail::Eval<T> e;
  detail::Evaluate(model, q, u, e);
  return detail::ForwardFromEval(model, e, in, loads_out, power_out);
}

template <typename T>
struct InverseResult {
  MotorVec<T> current_A = MotorVec<T>::Zero();   // amplifier currents, no-load current included
  MotorVec<T> torque_Nm = MotorVec<T>::Zero();   // net motor torques K_t (I - I0)
  Vec4<T> residual = Vec4<T>::Zero();            // M u_dot - D - tau on speeds no motor acts on
  Loads<T> loads;
};

// Inverse dynamics: (q, u, u_dot) -> the currents (minimum norm when over-actuated; see the header).
template <typename T>
InverseResult<T> InverseDynamics(const RobotModel<T>& model, const Configuration<T>& q, const Vec4<T>& u,
                                 const Vec4<T>& u_dot, const MotorVec<T>& disturbance_Nm = MotorVec<T>::Zero()) {
  detail::Eval<T> e;
  detail::Evaluate(model, q, u, e);
  detail::VerticalSolve<T> vs;
  detail::SolveVertical(model, e, &vs);
  Eigen::Matrix<T, 4, kMaxMotors> Bm;
  detail::MotorPartials(model, e, &Bm);
  MotorVec<T> rate, i0;
  detail::MotorRates(model, e, &rate, &i0);
  const int nc = model.n_units;
  const int nm = model.n_motors;
  const Vec4<T> Ud = model.C * u_dot;
  const Eigen::Matrix<T, kMaxUnits, 1> Q3 = vs.Q0 + vs.JQ * Ud;
  const Vec4<T> need_full = e.M * Ud - e.D - e.G - e.f_indep - e.Phi.leftCols(nc) * Q3.head(nc);
  const Vec4<T> need = model.C.transpose() * need_full;
  const Eigen::Matrix<T, 4, kMaxMotors> B = model.C.transpose() * Bm;  // per N m of motor torque
  // Rows of the actuated speeds: G I = b with G = B K, b = need + B (K I0 - disturbance).
  using MatG = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, 0, 4, kMaxMotors>;
  using VecB = Eigen::Matrix<T, Eigen::Dynamic, 1, 0, 4, 1>;
  int na = 0;
  std::array<int, 4> rows{};
  for (int j = 0; j < model.n; ++j)
    if (model.actuated[j]) rows[na++] = j;
  InverseResult<T> out;
  MotorVec<T> shift = MotorVec<T>::Zero();
  for (int m = 0; m < nm; ++m) {
    shift[m] = model.desc.drives[m].torque_constant_Nm_per_A * i0[m] - disturbance_Nm[m];
  }
  if (na > 0 && nm > 0) {
    MatG Gm(na, nm);
    VecB b(na);
    for (int k = 0; k < na; ++k) {
      T bk = need[rows[k]];
      for (int m = 0; m < nm; ++m) {
        Gm(k, m) = B(rows[k], m) * model.desc.drives[m].torque_constant_Nm_per_A;
        bk += B(rows[k], m) * shift[m];
      }
      b[k] = bk;
    }
    Eigen::Matrix<T, Eigen::Dynamic, 1, 0, kMaxMotors, 1> I(nm);
    if (nm == na && nm == 2) {
      const Eigen::Matrix<T, 2, 2> G2 = Gm.template topLeftCorner<2, 2>();
      I = G2.inverse() * Eigen::Matrix<T, 2, 1>(b.template head<2>());
    } else if (nm == na) {
      I = Gm.partialPivLu().solve(b);
    } else if (nm > na && na == 3) {
      const Eigen::Matrix<T, 3, 3> GG = Gm * Gm.transpose();
      I = Gm.transpose() * (GG.inverse() * Eigen::Matrix<T, 3, 1>(b.template head<3>()));
    } else if (nm > na && na == 2) {
      const Eigen::Matrix<T, 2, 2> GG = Gm * Gm.transpose();
      I = Gm.transpose() * (GG.inverse() * Eigen::Matrix<T, 2, 1>(b.template head<2>()));
    } else if (nm > na) {
      const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, 0, 4, 4> GG = Gm * Gm.transpose();
      I = Gm.transpose() * GG.partialPivLu().solve(b);
    } else {  // fewer motors than actuated speeds: least squares
      const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxMotors, kMaxMotors> GG = Gm.transpose() * Gm;
      I = GG.partialPivLu().solve(Gm.transpose() * b);
    }
    for (int m = 0; m < nm; ++m) out.current_A[m] = I[m];
  }
  MotorInput<T> in;
  in.current_A = out.current_A;
  in.disturbance_Nm = disturbance_Nm;
  const MotorVec<T> tau = detail::MotorTorques(model, i0, in);
  for (int m = 0; m < nm; ++m) out.torque_Nm[m] = tau[m] - disturbance_Nm[m];
  const Vec4<T> tau_full = Bm * tau;
  const Vec4<T> res = need - model.C.transpose() * tau_full;
  for (int j = 0; j < model.n; ++j) out.residual[j] = model.actuated[j] ? T(0) : res[j];
  detail::FillLoads(model, e, Q3, Ud, tau, tau_full, &out.loads);
  return out;
}

// Floor forces for a known acceleration (e.g. a desired trajectory's) and motor input.
template <typename T>
Loads<T> WheelLoads(const RobotModel<T>& model, const Configuration<T>& q, const Vec4<T>& u,
                    const Vec4<T>& u_dot, const MotorInput<T>& in = MotorInput<T>()) {
  detail::Eval<T> e;
  detail::Evaluate(model, q, u, e);
  detail::VerticalSolve<T> vs;
  detail::SolveVertical(model, e, &vs);
  Eigen::Matrix<T, 4, kMaxMotors> Bm;
  detail::MotorPartials(model, e, &Bm);
  MotorVec<T> rate, i0;
  detail::MotorRates(model, e, &rate, &i0);
  const MotorVec<T> tau = detail::MotorTorques(model, i0, in);
  const Vec4<T> Ud = model.C * u_dot;
  const Eigen::Matrix<T, kMaxUnits, 1> Q3 = vs.Q0 + vs.JQ * Ud;
  Loads<T> out;
  detail::FillLoads(model, e, Q3, Ud, tau, Vec4<T>(Bm * tau), &out);
  return out;
}

// Kinetic energy 1/2 u'Mu plus the load's potential energy m_E g (k - z cos zeta) [J].
template <typename T>
T MechanicalEnergy(const RobotModel<T>& model, const Configuration<T>& q, const Vec4<T>& u) {
  using std::cos;
  detail::Eval<T> e;
  detail::Evaluate(model, q, u, e);
  const Vec4<T> U = model.C * u;
  T E = T(0.5) * U.dot(e.M * U);
  const auto& L = model.desc.load;
  if (L.present) E += L.mass_kg * model.desc.gravity_mps2 * (L.pivot_height_m - L.arm_length_m * cos(q.swing_rad));
  return E;
}

// Power of the motor torques, the friction and the pivot damping [W] under `in` (with the loads of
// the forward dynamics): what d/dt MechanicalEnergy equals.
template <typename T>
T NonConservativePower(const RobotModel<T>& model, const Configuration<T>& q, const Vec4<T>& u,
                       const MotorInput<T>& in) {
  T power(0);
  ForwardDynamics(model, q, u, in, static_cast<Loads<T>*>(nullptr), &power);
  return power;
}

// Rates of the configuration for a simulator: full body speeds U, wheel rates theta_dot per unit
// (a castor's from its swivel speed), steer rates phi_dot per steered unit.
template <typename T>
struct Rates {
  Vec4<T> U = Vec4<T>::Zero();
  std::array<T, kMaxUnits> wheel_radps{};
  std::array<T, kMaxUnits> steer_radps{};
};
template <typename T>
Rates<T> ConfigurationRates(const RobotModel<T>& model, const Configuration<T>& q, const Vec4<T>& u) {
  detail::Eval<T> e;
  detail::Evaluate(model, q, u, e);
  Rates<T> r;
  r.U = e.U;
  for (int c = 0; c < model.n_units; ++c) {
    r.wheel_radps[c] = e.rate[c];
    r.steer_radps[c] = e.steer_rate[c];
  }
  return r;
}

// ---------------------------------------------------------------------------------------------
template <typename T>
bool FindProblem(const RobotDescription<T>& d, DescriptionProblem* p) {
  auto fail = [p](int unit, std::string field, std::string msg) {
    if (p) *p = DescriptionProblem{unit, std::move(field), std::move(msg)};
    return true;
  };
  const int nu = static_cast<int>(d.units.size());
  const int nm = static_cast<int>(d.drives.size());
  if (nu < 3) {
    return fail(-1, "wheels", "the robot has " + std::to_string(nu) +
                                  " contact point(s): it needs at least three to stand on the floor");
  }
  if (nu > kMaxUnits) return fail(-1, "wheels", "more than " + std::to_string(kMaxUnits) + " units");
  if (nm > kMaxMotors) return fail(-1, "drives", "more than " + std::to_string(kMaxMotors) + " motors");
  if (!(Value(d.body.mass_kg) > 0)) return fail(-1, "body.mass_kg", "must be > 0");
  if (!(Value(d.body.yaw_inertia_kgm2) >= 0)) return fail(-1, "body.yaw_inertia_kgm2", "must be >= 0");
  if (!(Value(d.body.centre_height_m) > 0)) return fail(-1, "body.centre_height_m", "must be > 0");
  std::vector<int> used(nm, 0);
  for (int n = 0; n < nu; ++n) {
    const WheelUnit<T>& w = d.units[n];
    if (!(Value(w.radius_m) > 0) || !std::isfinite(Value(w.radius_m))) {
      return fail(n, "radius_m", "the unit needs a radius > 0");
    }
    if (Value(w.radius_m) > Value(d.body.centre_height_m) + 1e-9 && HasFixedHeading(w.type) &&
        Value(w.mass_kg) > 0) {
      return fail(n, "radius_m", "wheel centre above G: the radius exceeds body.centre_height_m");
    }
    const bool steered = IsSteered(w.type) || w.type == UnitType::kCastor;
    if (steered && !(Value(w.offset_m) > 0)) {
      return fail(n, "offset_m",
                  "a steered unit or castor needs a trail offset_m > 0 (with none its wheel cannot follow the "
                  "body's motion: thesis Eq. 3.18 needs Delta_A = r x_w != 0)");
    }
    if (steered && (Value(w.mass_kg) != 0 || Value(w.spin_inertia_kgm2) != 0 || Value(w.yaw_inertia_kgm2) != 0)) {
      return fail(n, "mass_kg", "steered units and castors are massless in this model: put their mass in the body");
    }
    if (Value(w.mass_kg) < 0) return fail(n, "mass_kg", "must be >= 0");
    if (Value(w.spin_inertia_kgm2) < 0) return fail(n, "spin_inertia_kgm2", "must be >= 0");
    if (Value(w.yaw_inertia_kgm2) < 0) return fail(n, "yaw_inertia_kgm2", "must be >= 0");
    const bool needs_drive = w.type == UnitType::kSteerDrive || w.type == UnitType::kDrive;
    const bool may_drive = needs_drive || w.type == UnitType::kSlipping;
    const bool needs_steer = IsSteered(w.type);
    if (w.drive >= nm) return fail(n, "drive", "motor index out of range");
    if (w.steer >= nm) return fail(n, "steer", "motor index out of range");
    if (needs_drive && w.drive < 0) return fail(n, "drive", std::string("a ") + UnitTypeName(w.type) + " unit needs a drive motor");
    if (!may_drive && w.drive >= 0) return fail(n, "drive", std::string("a ") + UnitTypeName(w.type) + " unit has no drive motor");
    if (needs_steer && w.steer < 0) return fail(n, "steer", std::string("a ") + UnitTypeName(w.type) + " unit needs a steer motor");
    if (!needs_steer && w.steer >= 0) return fail(n, "steer", std::string("a ") + UnitTypeName(w.type) + " unit has no steer motor");
    if (w.drive >= 0 && used[w.drive]++) return fail(n, "drive", "motor already used by another unit");
    if (w.steer >= 0 && used[w.steer]++) return fail(n, "steer", "motor already used by another unit");
    for (int k = 0; k < n; ++k) {
      const double dx = Value(w.x_m) - Value(d.units[k].x_m), dy = Value(w.y_m) - Value(d.units[k].y_m);
      if (dx * dx + dy * dy < 1e-12) {
        return fail(n, "position_m", "at the same point as unit '" + d.units[k].name + "'");
      }
    }
  }
  // Contacts on one line: the statics [1; x; y] of the mount points has rank < 3.
  Eigen::MatrixXd Gs(3, nu);
  for (int n = 0; n < nu; ++n) Gs.col(n) << 1.0, Value(d.units[n].x_m), Value(d.units[n].y_m);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Gs);
  if (svd.singularValues()[2] < 1e-9 * svd.singularValues()[0]) {
    return fail(-1, "wheels", "the units stand on one line: the robot would tip over about it");
  }
  // Fixed wheels that leave no motion.
  Eigen::MatrixXd A(nu, 3);
  int rows = 0;
  std::string names;
  for (int n = 0; n < nu; ++n) {
    const WheelUnit<T>& w = d.units[n];
    if (!ConstrainsBody(w.type)) continue;
    const double b = Value(w.heading_rad), x = Value(w.x_m), y = Value(w.y_m);
    A.row(rows++) << -std::sin(b), std::cos(b), std::sin(b) * y + std::cos(b) * x;
    names += (names.empty() ? "'" : ", '") + w.name + "'";
  }
  if (rows > 0) {
    Eigen::FullPivLU<Eigen::MatrixXd> lu(A.topRows(rows));
    lu.setThreshold(1e-9);
    if (lu.rank() >= 3) {
      return fail(-1, "wheels",
                  "the fixed wheels " + names +
                      " leave the body no motion: without lateral slip their axles must meet in one point "
                      "(or be parallel), so this robot cannot move");
    }
  }
  return false;
}

template <typename T>
RobotModel<T> Assemble(const RobotDescription<T>& d) {
  DescriptionProblem prob;
  if (FindProblem(d, &prob)) {
    const std::string who = prob.unit >= 0 ? "unit '" + d.units[prob.unit].name + "' " : "";
    throw std::invalid_argument(who + prob.field + ": " + prob.message);
  }
  RobotModel<T> m;
  m.desc = d;
  m.n_units = static_cast<int>(d.units.size());
  m.n_motors = static_cast<int>(d.drives.size());
  for (int n = 0; n < m.n_units; ++n) {
    using std::cos;
    using std::sin;
    m.heading_cos[n] = cos(d.units[n].heading_rad);
    m.heading_sin[n] = sin(d.units[n].heading_rad);
  }
  detail::FillFixedBodies(&m);
  // Step 1: constraint rows over (u1, u2, u6), eliminated with pivots preferred u2, u6, u1.
  Eigen::Matrix<T, kMaxUnits, 3> A = Eigen::Matrix<T, kMaxUnits, 3>::Zero();
  Eigen::Matrix<double, kMaxUnits, 4> Crows = Eigen::Matrix<double, kMaxUnits, 4>::Zero();
  int rows = 0;
  for (int n = 0; n < m.n_units; ++n) {
    const WheelUnit<T>& w = d.units[n];
    if (!ConstrainsBody(w.type)) continue;
    using std::cos;
    using std::sin;
    const T s = sin(w.heading_rad), c = cos(w.heading_rad);
    A(rows, 0) = -s;
    A(rows, 1) = c;
    A(rows, 2) = s * w.y_m + c * w.x_m;
    for (int j = 0; j < 3; ++j) Crows(rows, j) = Value(A(rows, j));
    m.lat_unit[rows] = n;
    ++rows;
  }
  m.n_lat = rows;
  const int pref[3] = {1, 2, 0};
  std::array<int, 3> pivot_of_row{};
  std::array<bool, 3> dependent{false, false, false};
  int rank = 0;
  for (int pc = 0; pc < 3 && rank < rows; ++pc) {
    const int col = pref[pc];
    int best = -1;
    double bestv = 1e-9;
    for (int r = rank; r < rows; ++r) {
      if (std::abs(Value(A(r, col))) > bestv) {
        bestv = std::abs(Value(A(r, col)));
        best = r;
      }
    }
    if (best < 0) continue;
    A.row(rank).swap(A.row(best));
    const T pivot = A(rank, col);
    A.row(rank) /= pivot;
    for (int r = 0; r < rows; ++r) {
      if (r == rank) continue;
      const T factor = A(r, col);
      A.row(r) -= factor * A.row(rank);
    }
    pivot_of_row[rank] = col;
    dependent[col] = true;
    ++rank;
  }
  static const char* kNames[4] = {"u1_forward_mps", "u2_lateral_mps", "u6_yaw_radps", "u7_swing_radps"};
  for (int col : {0, 1, 2}) {
    if (dependent[col]) continue;
    m.full_index[m.n] = col;
    m.C(col, m.n) = T(1);
    for (int r = 0; r < rank; ++r) m.C(pivot_of_row[r], m.n) = -A(r, col);
    m.speed_names.push_back(kNames[col]);
    ++m.n;
  }
  if (d.load.present) {
    m.full_index[m.n] = 3;
    m.C(3, m.n) = T(1);
    m.speed_names.push_back(kNames[3]);
    ++m.n;
  }
  // Lateral constraint forces: minimum-norm solution of sum Q2_k c_k = r_full.
  if (m.n_lat > 0) {
    const Eigen::MatrixXd Ct = Crows.topRows(m.n_lat).transpose();  // 4 x n_lat
    const Eigen::MatrixXd P = Ct.completeOrthogonalDecomposition().pseudoInverse();
    m.lat_pinv.topRows(m.n_lat) = P;
  }
  // Vertical loads: null space of the mount-point statics.
  if (m.n_units > 3) {
    Eigen::MatrixXd Gs(3, m.n_units);
    for (int n = 0; n < m.n_units; ++n) Gs.col(n) << 1.0, Value(d.units[n].x_m), Value(d.units[n].y_m);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(Gs, Eigen::ComputeFullV);
    m.n_null = m.n_units - 3;
    m.null_rows.topLeftCorner(m.n_null, m.n_units) = svd.matrixV().rightCols(m.n_null).transpose();
  }
  // Actuated speeds: some motor's partial is non-zero at some steer angle.
  {
    RobotModel<double> md;
    RobotDescription<double> dd = d.template Cast<double>();
    md.desc = dd;
    md.n = m.n;
    md.n_units = m.n_units;
    md.n_motors = m.n_motors;
    for (int n = 0; n < m.n_units; ++n) {
      md.heading_cos[n] = Value(m.heading_cos[n]);
      md.heading_sin[n] = Value(m.heading_sin[n]);
    }
    detail::FillFixedBodies(&md);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) md.C(i, j) = Value(m.C(i, j));
    std::mt19937 gen(1);
    std::uniform_real_distribution<double> ang(-3.0, 3.0);
    for (int trial = 0; trial < 4; ++trial) {
      Configuration<double> q;
      for (auto& a : q.steer_rad) a = ang(gen);
      detail::Eval<double> e;
      detail::Evaluate(md, q, Vec4<double>::Zero().eval(), e);
      Eigen::Matrix<double, 4, kMaxMotors> Bm;
      detail::MotorPartials(md, e, &Bm);
      const Eigen::Matrix<double, 4, kMaxMotors> B = md.C.transpose() * Bm;
      for (int j = 0; j < m.n; ++j) {
        if (B.row(j).cwiseAbs().maxCoeff() > 1e-12) m.actuated[j] = true;
      }
    }
  }
  return m;
}

}  // namespace wmrid::robot
