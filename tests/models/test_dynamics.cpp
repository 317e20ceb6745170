// Tests of the one model (models/dynamics.hpp): Jet vs double, gradient checks, closed-form
// cases, the energy of the free pendulum on the vehicle, and the exact inverse.
#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <cmath>

#include "fixture.hpp"
#include "wmrid/models/dynamics.hpp"
#include "wmrid/models/plant.hpp"

namespace wmrid {
namespace {

using test::Conservative;
using test::TestRobot;

// Parameters varied by the gradient checks: m_D, I3D, C_f, D_f, K_t(left), m_E, z, I1E.
template <typename T>
RobotParams<T> WithVaried(const RobotParams<double>& base, const T* v) {
  RobotParams<T> p = base.Cast<T>();
  p.body.mass_kg = v[0];
  p.body.yaw_inertia_kgm2 = v[1];
  p.tire.rolling_coefficient = v[2];
  p.tire.speed_coefficient_s_per_m = v[3];
  p.left.torque_constant_Nm_per_A = v[4];
  p.load.mass_kg = v[5];
  p.load.arm_length_m = v[6];
  p.load.inertia_kgm2[0] = v[7];
  return p;
}

struct ForwardFunctor {
  RobotParams<double> base;
  template <typename T>
  bool operator()(const T* params, const T* state, const T* currents, T* ud) const {
    const RobotParams<T> p = WithVaried(base, params);
    Motion<T> m{state[3], Vec3<T>(state[0], state[1], state[2])};
    DriveInput<T> in{currents[0], currents[1]};
    const Vec3<T> a = ForwardDynamics(p, m, in);
    for (int i = 0; i < 3; ++i) ud[i] = a[i];
    return true;
  }
};

struct InverseFunctor {
  RobotParams<double> base;
  template <typename T>
  bool operator()(const T* params, const T* state, const T* accel, T* out) const {
    const RobotParams<T> p = WithVaried(base, params);
    Motion<T> m{state[3], Vec3<T>(state[0], state[1], state[2])};
    const InverseResult<T> r = InverseDynamics(p, m, Vec3<T>(accel[0], accel[1], accel[2]));
    out[0] = r.current_left_A;
    out[1] = r.current_right_A;
    out[2] = r.swing_residual_Nm;
    out[3] = r.loads.vertical_front_N;
    return true;
  }
};

// GradientChecker differentiates numerically with Ridders' method; from its default 1 % initial
// step the extrapolation disagreed with central differences taken at 1e-3..1e-7 (which agree with
// the Jets to 6 digits), so the checks start from a 1e-4 relative step.
ceres::NumericDiffOptions CheckerOptions() {
  ceres::NumericDiffOptions nd;
  nd.ridders_relative_initial_step_size = 1e-4;
  return nd;
}

const double kParams[8] = {148.5, 29.41, 0.004, 0.2, 0.17, 20.0, 0.4, 0.2};
const double kState[4] = {0.4, 0.05, 0.1, 0.08};  // u1, u6, u7, zeta

TEST(Dynamics, GradientCheckForward) {
  auto* cost = new ceres::AutoDiffCostFunction<ForwardFunctor, 3, 8, 4, 2>(
      new ForwardFunctor{TestRobot()});
  ceres::NumericDiffOptions nd = CheckerOptions();
  ceres::GradientChecker checker(cost, static_cast<const std::vector<const ceres::Manifold*>*>(nullptr), nd);
  const double currents[2] = {3.0, 4.5};
  std::vector<const double*> blocks = {kParams, kState, currents};
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(blocks.data(), 1e-6, &results)) << results.error_log;
  delete cost;
}

TEST(Dynamics, GradientCheckInverse) {
  auto* cost = new ceres::AutoDiffCostFunction<InverseFunctor, 4, 8, 4, 3>(
      new InverseFunctor{TestRobot()});
  ceres::NumericDiffOptions nd = CheckerOptions();
  ceres::GradientChecker checker(cost, static_cast<const std::vector<const ceres::Manifold*>*>(nullptr), nd);
  const double accel[3] = {0.12, -0.01, 0.3};
  std::vector<const double*> blocks = {kParams, kState, accel};
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(blocks.data(), 1e-6, &results)) << results.error_log;
  delete cost;
}

TEST(Dynamics, JetAndDoubleAgree) {
  using J = ceres::Jet<double, 8>;
  J v[8];
  for (int i = 0; i < 8; ++i) v[i] = J(kParams[i], i);
  const RobotParams<J> pj = WithVaried(TestRobot(), v);
  const RobotParams<double> pd = WithVaried(TestRobot(), kParams);
  Motion<J> mj{J(kState[3]), Vec3<J>(J(kState[0]), J(kState[1]), J(kState[2]))};
  Motion<double> md{kState[3], Vec3<double>(kState[0], kState[1], kState[2])};
  const Vec3<J> aj = ForwardDynamics(pj, mj, DriveInput<J>{J(3.0), J(4.5)});
  const Vec3<double> ad = ForwardDynamics(pd, md, DriveInput<double>{3.0, 4.5});
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(aj[i].a, ad[i], 1e-14 * (1 + std::abs(ad[i])));
  const auto ij = InverseDynamics(pj, mj, Vec3<J>(J(0.1), J(0.02), J(-0.3)));
  const auto id = InverseDynamics(pd, md, Vec3<double>(0.1, 0.02, -0.3));
  EXPECT_NEAR(ij.current_left_A.a, id.current_left_A, 1e-12);
  EXPECT_NEAR(ij.current_right_A.a, id.current_right_A, 1e-12);
  EXPECT_NEAR(ij.loads.vertical_rear_N.a, id.loads.vertical_rear_N, 1e-9);
}

TEST(Dynamics, InverseOfForwardReturnsTheCurrents) {
  const RobotParams<double> p = TestRobot();
  for (double zeta : {-0.3, 0.0, 0.2}) {
    for (double u1 : {-0.5, 0.0, 0.3, 1.0}) {
      Motion<double> m{zeta, Vec3<double>(u1, 0.07, -0.2)};
      DriveInput<double> in{5.0, -2.0, 0.1, -0.05};
      const Vec3<double> ud = ForwardDynamics(p, m, in);
      const auto inv = InverseDynamics(p, m, ud, 0.1, -0.05);
      EXPECT_NEAR(inv.current_left_A, 5.0, 1e-9) << "zeta " << zeta << " u1 " << u1;
      EXPECT_NEAR(inv.current_right_A, -2.0, 1e-9);
      EXPECT_NEAR(inv.swing_residual_Nm, 0.0, 1e-9);
    }
  }
}

TEST(Dynamics, SwingAccelerationSolvesTheLoadEquation) {
  const RobotParams<double> p = TestRobot();
  Motion<double> m{0.15, Vec3<double>(0.4, 0.03, 0.1)};
  const double u7d = SwingAcceleration(p, m, 0.1, -0.02);
  const auto inv = InverseDynamics(p, m, Vec3<double>(0.1, -0.02, u7d));
  EXPECT_NEAR(inv.swing_residual_Nm, 0.0, 1e-12);
}

// SwingResidual is the inverse dynamics' third row on its own (the equation error's swing rows).
TEST(Dynamics, SwingResidualIsTheInverseDynamicsThirdRow) {
  const RobotParams<double> p = TestRobot();
  for (double zeta : {-0.4, 0.0, 0.25})
    for (double u7 : {-0.3, 0.2}) {
      const Motion<double> m{zeta, Vec3<double>(0.5, -0.1, u7)};
      const Vec3<double> ud(0.2, 0.3, -1.1);
      EXPECT_NEAR(SwingResidual(p, m, ud), InverseDynamics(p, m, ud).swing_residual_Nm, 1e-12);
    }
  EXPECT_EQ(SwingResidual(TestRobot(false), Motion<double>{0.1, Vec3<double>(0.5, 0.0, 0.0)}, Vec3<double>(1, 1, 1)), 0.0);
}

TEST(Dynamics, NoLoadReducesToEq363) {
  const RobotParams<double> p = TestRobot(false);
  const double r = p.geometry.wheel_radius_m, b = p.geometry.half_track_m;
  for (double zeta : {-1.0, 0.0, 0.7}) {
    const Mat3<double> M = MassMatrix(p, zeta);
    EXPECT_DOUBLE_EQ(M(0, 0), p.body.mass_kg + 2 * p.wheel.mass_kg + 2 * p.wheel.spin_inertia_kgm2 / (r * r));
    EXPECT_DOUBLE_EQ(M(1, 1), p.body.yaw_inertia_kgm2 + 2 * b * b * p.wheel.mass_kg + 2 * p.wheel.yaw_inertia_kgm2 +
                                  2 * b * b / (r * r) * p.wheel.spin_inertia_kgm2);
    EXPECT_EQ(M(0, 1), 0.0);
    Motion<double> m{zeta, Vec3<double>(0.5, 0.2, 0.0)};
    EXPECT_EQ(BiasVector(p, m).norm(), 0.0);
  }
  // Eq. 3.63 without friction: M11 u1_dot = (tau_L + tau_R)/r, M22 u6_dot = b (tau_R - tau_L)/r.
  RobotParams<double> q = Conservative(p);
  Motion<double> m{0.0, Vec3<double>(0.3, 0.1, 0.0)};
  const Vec3<double> ud = ForwardDynamics(q, m, DriveInput<double>{2.0, 3.0});
  const double tl = q.left.torque_constant_Nm_per_A * 2.0, tr = q.right.torque_constant_Nm_per_A * 3.0;
  EXPECT_NEAR(ud[0], (tl + tr) / r / MassMatrix(q, 0.0)(0, 0), 1e-12);
  EXPECT_NEAR(ud[1], b * (tr - tl) / r / MassMatrix(q, 0.0)(1, 1), 1e-12);
  EXPECT_EQ(ud[2], 0.0);
}

TEST(Dynamics, MassMatrixSymmetricPositiveDefinite) {
  const RobotParams<double> p = TestRobot();
  for (int k = 0; k <= 72; ++k) {
    const double zeta = -M_PI + k * M_PI / 36;
    const Mat3<double> M = MassMatrix(p, zeta);
    EXPECT_EQ((M - M.transpose()).norm(), 0.0);
    Eigen::SelfAdjointEigenSolver<Mat3<double>> es(M);
    EXPECT_GT(es.eigenvalues().minCoeff(), 0.0) << "zeta " << zeta;
  }
}

TEST(WheelLoads, AtRestSumToWeightAndSplitAsTheThesis) {
  RobotParams<double> p = TestRobot();
  p.load.pivot_offset_m = 0;  // load over G: castors share equally
  const double g = p.site.gravity_mps2;
  Motion<double> m{0.0, Vec3<double>::Zero()};
  const WheelLoads<double> q = ComputeWheelLoads(p, m, Vec3<double>(Vec3<double>::Zero()));
  const double total = (p.body.mass_kg + 2 * p.wheel.mass_kg + p.load.mass_kg) * g;
  EXPECT_NEAR(q.vertical_left_N + q.vertical_right_N + q.vertical_front_N + q.vertical_rear_N, total, 1e-9);
  EXPECT_NEAR(q.vertical_left_N + q.vertical_right_N,
              2 * p.wheel.mass_kg * g + 0.5 * (p.body.mass_kg + p.load.mass_kg) * g, 1e-9);
  EXPECT_NEAR(q.vertical_left_N, q.vertical_right_N, 1e-9);
  EXPECT_NEAR(q.vertical_front_N, q.vertical_rear_N, 1e-9);
  EXPECT_NEAR(q.lateral_left_N, 0.0, 1e-12);
  // A load hung ahead of G loads the front castor by i m_E g / l ... split between the castors.
  p.load.pivot_offset_m = 0.1;
  const WheelLoads<double> q2 = ComputeWheelLoads(p, m, Vec3<double>(Vec3<double>::Zero()));
  EXPECT_NEAR(q2.vertical_front_N - q2.vertical_rear_N,
              p.load.pivot_offset_m * p.load.mass_kg * g / p.geometry.castor_base_m, 1e-9);
}

TEST(WheelLoads, SteadyTurnLateralForceIsCentripetal) {
  RobotParams<double> p = Conservative(TestRobot(false));
  const double u1 = 0.8, u6 = 0.3;
  Motion<double> m{0.0, Vec3<double>(u1, u6, 0)};
  const WheelLoads<double> q = ComputeWheelLoads(p, m, Vec3<double>(Vec3<double>::Zero()));
  const double mass = p.body.mass_kg + 2 * p.wheel.mass_kg;
  EXPECT_NEAR(q.lateral_left_N + q.lateral_right_N, mass * u1 * u6, 1e-9);
  EXPECT_DOUBLE_EQ(q.lateral_left_N, q.lateral_right_N);
  // The outer (right) wheel of a left turn carries more.
  EXPECT_GT(q.vertical_right_N, q.vertical_left_N);
}

TEST(WheelLoads, ForwardAccelerationLoadsTheRearCastor) {
  RobotParams<double> p = TestRobot(false);
  Motion<double> m{0.0, Vec3<double>(0.2, 0, 0)};
  const WheelLoads<double> q = ComputeWheelLoads(p, m, Vec3<double>(0.5, 0, 0));
  EXPECT_GT(q.vertical_rear_N, q.vertical_front_N);
}

TEST(Dynamics, LeftTurnMirrorsRightTurn) {
  RobotParams<double> p = TestRobot();
  p.right = p.left;
  Motion<double> m{0.12, Vec3<double>(0.4, 0.05, 0.2)};
  Motion<double> mm{-0.12, Vec3<double>(0.4, -0.05, -0.2)};
  const Vec3<double> a = ForwardDynamics(p, m, DriveInput<double>{3.0, 5.0});
  const Vec3<double> b = ForwardDynamics(p, mm, DriveInput<double>{5.0, 3.0});
  EXPECT_NEAR(a[0], b[0], 1e-12);
  EXPECT_NEAR(a[1], -b[1], 1e-12);
  EXPECT_NEAR(a[2], -b[2], 1e-12);
}

TEST(Plant, ConservesEnergyWithoutFrictionDampingOrDrive) {
  RobotConfig cfg;
  cfg.physical = Conservative(TestRobot());
  PlantOptions opt;
  opt.stiction = false;
  opt.abs_tol = 1e-12;
  opt.rel_tol = 1e-12;
  Plant plant(cfg, 1, opt);
  PlantState s;
  s.stuck = false;
  s.u1_mps = 0.5;
  s.u6_radps = 0.3;
  s.swing_rad = 0.3;
  s.u7_radps = 0.5;
  plant.Reset(s);
  auto energy = [&] {
    const PlantState& x = plant.state();
    return MechanicalEnergy(cfg.physical, Motion<double>{x.swing_rad, Vec3<double>(x.u1_mps, x.u6_radps, x.u7_radps)});
  };
  const double e0 = energy();
  double worst = 0;
  for (int k = 0; k < 200; ++k) {
    plant.Advance(DriveInput<double>{0, 0}, 0.1);
    worst = std::max(worst, std::abs(energy() - e0) / e0);
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(std::abs(plant.state().swing_rad - 0.3) + std::abs(plant.state().u7_radps - 0.5), 1e-3);
}


// The Appendix B quadratics turn back towards zero beyond their vertex (forward c2 < 0, reverse
// c2 > 0); extrapolated, friction would fall with speed and then drive the wheel. They are held at
// the vertex instead, continuously and with a continuous slope, and untouched below it.
TEST(Dynamics, NoLoadCurrentIsHeldBeyondTheVertex) {
  const RobotParams<double> p = TestRobot();
  const auto& f = p.left.noload_forward_A;
  const auto& b = p.left.noload_reverse_A;
  const double r = p.geometry.wheel_radius_m;
  const double wf = -f[1] / (2 * f[2]), wb = -b[1] / (2 * b[2]);
  ASSERT_GT(wf, 0);
  ASSERT_LT(wb, 0);
  const auto quad = [](const std::array<double, 3>& c, double w) { return c[0] + c[1] * w + c[2] * w * w; };
  for (double w : {0.5, 5.0, 0.999 * wf}) EXPECT_EQ(detail::NoLoadCurve(f, w, +1), quad(f, w)) << w;
  for (double w : {-0.5, -5.0, 0.999 * wb}) EXPECT_EQ(detail::NoLoadCurve(b, w, -1), quad(b, w)) << w;
  for (double w : {1.001 * wf, 2 * wf, 10 * wf, 1e6}) EXPECT_DOUBLE_EQ(detail::NoLoadCurve(f, w, +1), quad(f, wf)) << w;
  for (double w : {1.001 * wb, 2 * wb, 10 * wb, -1e6}) EXPECT_DOUBLE_EQ(detail::NoLoadCurve(b, w, -1), quad(b, wb)) << w;
  // The blended current keeps the sign of the speed at any speed.
  for (double w : {1.0, 30.0, 300.0, 3e4}) {
    EXPECT_GT(detail::NoLoadCurrent(p.left, w, r), 0.5) << w;
    EXPECT_LT(detail::NoLoadCurrent(p.left, -w, r), -0.5) << w;
  }
  // Slope in w and in the coefficients continuous at the vertex (C1 for Ceres).
  using J = ceres::Jet<double, 4>;
  for (double side : {-1e-7, 1e-7}) {
    const std::array<J, 3> c = {J(f[0], 0), J(f[1], 1), J(f[2], 2)};
    const J v = detail::NoLoadCurve(c, J(wf + side, 3), +1);
    EXPECT_NEAR(v.v[0], 1.0, 1e-9);
    EXPECT_NEAR(v.v[1], wf, 1e-5);
    EXPECT_NEAR(v.v[2], wf * wf, 1e-3);
    EXPECT_NEAR(v.v[3], 0.0, 1e-6);
  }
}

// 10 V held on both drives (12.7 A, more than the continuous limit, an ordinary user mistake):
// with the curves extrapolated the speed ran off to infinity in finite time (about 70 s on the
// shipped truth plant) and the RK45 step-size control shrank its steps after it, so 120 s took
// minutes. Held at the vertex, the vehicle reaches the speed where the tire friction balances
// the drive and stays there; 600 s take a bounded number of derivative evaluations.
TEST(Plant, HeldFullVoltageReachesATerminalSpeed) {
  RobotConfig cfg;
  cfg.physical = TestRobot(false);
  const RobotParams<double>& p = cfg.physical;
  Plant plant(cfg, 1);
  PlantState s0;
  plant.Reset(s0);
  const int periods = static_cast<int>(600.0 / cfg.control.period_s);
  double peak_u1 = 0;
  for (int k = 0; k < periods; ++k) {
    plant.Step(10.0, 10.0);
    const PlantState& s = plant.state();
    ASSERT_TRUE(std::isfinite(s.u1_mps) && std::isfinite(s.u6_radps) && std::isfinite(s.x_m)) << "period " << k;
    peak_u1 = std::max(peak_u1, s.u1_mps);
  }
  // The forward speed where the model's own acceleration vanishes under the held currents,
  // driving straight (bisection on ForwardDynamics).
  const DriveInput<double> in{AmplifierCurrent(p.left, QuantizeDac(10.0, cfg.sensors.dac_bits, cfg.sensors.dac_range_V)),
                              AmplifierCurrent(p.right, QuantizeDac(10.0, cfg.sensors.dac_bits, cfg.sensors.dac_range_V))};
  double lo = 0.1, hi = 1000;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    const double du1 = ForwardDynamics(p, Motion<double>{0.0, Vec3<double>(mid, 0, 0)}, in)[0];
    (du1 > 0 ? lo : hi) = mid;
  }
  const double terminal = 0.5 * (lo + hi);
  EXPECT_LT(terminal, 100.0);
  EXPECT_LT(peak_u1, 1.05 * terminal);
  EXPECT_NEAR(plant.state().u1_mps, terminal, 0.05 * terminal);
  const double per_period = static_cast<double>(plant.derivative_evaluations()) / periods;
  EXPECT_LT(per_period, 60.0) << plant.derivative_evaluations() << " evaluations in " << periods << " periods";
}

}  // namespace
}  // namespace wmrid
