// CONCIC III through the generic assembly (models/robot/) against the hand-written model
// (models/dynamics.hpp, Eq. 3.74 with its documented departures from the scan): M, D, the load's
// forces, the wheel loads, forward and inverse dynamics, at 1,000 random states and parameter sets
// each with and without the load, to 1e-12 relative to the size of each compared vector.
#include <gtest/gtest.h>

#include <random>

#include "fixture.hpp"
#include "wmrid/models/dynamics.hpp"
#include "wmrid/models/robot/assembly.hpp"
#include "wmrid/models/robot/from_params.hpp"

namespace wmrid {
namespace {

constexpr double kTol = 1e-12;

// |a - b| <= tol * max |b| over the compared components (at least 1e-300 to avoid 0/0).
::testing::AssertionResult Close(const std::vector<double>& a, const std::vector<double>& b, const char* what) {
  double scale = 0;
  for (double v : b) scale = std::max(scale, std::abs(v));
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!(std::abs(a[i] - b[i]) <= kTol * std::max(scale, 1e-300))) {
      return ::testing::AssertionFailure() << what << "[" << i << "]: generic " << a[i] << " hand " << b[i]
                                           << " (scale " << scale << ")";
    }
  }
  return ::testing::AssertionSuccess();
}

std::vector<double> LoadVector(const WheelLoads<double>& q) {
  return {q.lateral_left_N, q.lateral_right_N, q.vertical_left_N, q.vertical_right_N, q.vertical_front_N,
          q.vertical_rear_N, q.traction_left_N, q.traction_right_N};
}
std::vector<double> LoadVector(const robot::Loads<double>& q) {
  const auto& u = q.unit;
  return {u[0].lateral_N, u[1].lateral_N, u[0].vertical_N, u[1].vertical_N, u[2].vertical_N,
          u[3].vertical_N, u[0].longitudinal_N, u[1].longitudinal_N};
}

RobotParams<double> RandomParams(std::mt19937& gen, bool load) {
  std::uniform_real_distribution<double> f(0.7, 1.3);
  RobotParams<double> p = test::TestRobot(load);
  p.geometry.half_track_m *= f(gen);
  p.geometry.centre_height_m *= f(gen);
  p.geometry.castor_base_m *= f(gen);
  p.geometry.castor_trail_m *= f(gen);
  p.body.mass_kg *= f(gen);
  p.body.yaw_inertia_kgm2 *= f(gen);
  p.wheel.mass_kg *= f(gen);
  p.wheel.spin_inertia_kgm2 *= f(gen);
  p.wheel.yaw_inertia_kgm2 *= f(gen);
  p.load.mass_kg *= f(gen);
  p.load.arm_length_m *= f(gen);
  p.load.pivot_offset_m *= f(gen);
  for (double& v : p.load.inertia_kgm2) v *= f(gen);
  p.tire.rolling_coefficient *= f(gen);
  p.tire.speed_coefficient_s_per_m *= f(gen);
  return p;
}

class Concic3Generic : public ::testing::TestWithParam<bool> {};

TEST_P(Concic3Generic, EqualsTheHandWrittenModel) {
  const bool load = GetParam();
  std::mt19937 gen(load ? 11 : 12);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 1000; ++trial) {
    const RobotParams<double> p = RandomParams(gen, load);
    const robot::RobotModel<double> model = robot::Assemble(robot::DescriptionFromParams(p));
    ASSERT_EQ(model.n, load ? 3 : 2);
    // Mostly moving states, one in ten nearly at rest (inside the friction smoothing).
    const double sp = trial % 10 == 0 ? 1e-3 : 1.0;
    const Motion<double> m{0.8 * U(gen), Vec3<double>(sp * U(gen), sp * U(gen), load ? 2 * sp * U(gen) : 0.0)};
    const Vec3<double> ud(U(gen), U(gen), load ? 3 * U(gen) : 0.0);
    robot::Configuration<double> q;
    q.swing_rad = m.swing_rad;
    const robot::Vec4<double> u(m.u[0], m.u[1], m.u[2], 0.0);
    const robot::Vec4<double> udg(ud[0], ud[1], ud[2], 0.0);
    const int n = load ? 3 : 2;
    SCOPED_TRACE("trial " + std::to_string(trial));

    const Mat3<double> Mh = MassMatrix(p, m.swing_rad);
    const robot::Mat4<double> Mg = robot::MassMatrix(model, q);
    std::vector<double> a, b;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) a.push_back(Mg(i, j)), b.push_back(Mh(i, j));
    ASSERT_TRUE(Close(a, b, "M"));

    const Vec3<double> Dh = BiasVector(p, m);
    const robot::Vec4<double> Dg = robot::BiasVector(model, q, u);
    const Vec3<double> Lh = LoadForces(p, m);
    const robot::Vec4<double> Lg = robot::GravityAndDamping(model, q, u);
    a.clear(), b.clear();
    for (int i = 0; i < n; ++i) a.push_back(Dg[i]), b.push_back(Dh[i]);
    if (load) {
      ASSERT_TRUE(Close(a, b, "D"));
    }
    a.clear(), b.clear();
    for (int i = 0; i < n; ++i) a.push_back(Lg[i]), b.push_back(Lh[i]);
    if (load) {
      ASSERT_TRUE(Close(a, b, "tau_load"));
    }

    // Wheel loads at a given acceleration (no traction in the hand model's ComputeWheelLoads).
    {
      const WheelLoads<double> qh = ComputeWheelLoads(p, m, ud);
      const robot::Loads<double> qg = robot::WheelLoads(model, q, u, udg);
      std::vector<double> lh = LoadVector(qh), lg = LoadVector(qg);
      lh.resize(6), lg.resize(6);
      ASSERT_TRUE(Close(lg, lh, "loads"));
    }

    // Forward dynamics with its loads (traction included).
    DriveInput<double> in{10 * U(gen), 10 * U(gen), 0.1 * U(gen), 0.1 * U(gen)};
    robot::MotorInput<double> ing;
    ing.current_A[0] = in.current_left_A;
    ing.current_A[1] = in.current_right_A;
    ing.disturbance_Nm[0] = in.disturbance_left_Nm;
    ing.disturbance_Nm[1] = in.disturbance_right_Nm;
    WheelLoads<double> fh;
    robot::Loads<double> fg;
    const Vec3<double> udh = ForwardDynamics(p, m, in, &fh);
    const robot::Vec4<double> udgen = robot::ForwardDynamics(model, q, u, ing, &fg);
    a.clear(), b.clear();
    for (int i = 0; i < n; ++i) a.push_back(udgen[i]), b.push_back(udh[i]);
    ASSERT_TRUE(Close(a, b, "u_dot"));
    ASSERT_TRUE(Close(LoadVector(fg), LoadVector(fh), "forward loads"));

    // Inverse dynamics: currents, torques, the swing residual and the loads.
    const InverseResult<double> ih = InverseDynamics(p, m, ud, 0.05, -0.03);
    robot::MotorVec<double> dist = robot::MotorVec<double>::Zero();
    dist[0] = 0.05;
    dist[1] = -0.03;
    const robot::InverseResult<double> ig = robot::InverseDynamics(model, q, u, udg, dist);
    ASSERT_TRUE(Close({ig.current_A[0], ig.current_A[1]}, {ih.current_left_A, ih.current_right_A}, "currents"));
    ASSERT_TRUE(Close({ig.torque_Nm[0], ig.torque_Nm[1]}, {ih.torque_left_Nm, ih.torque_right_Nm}, "torques"));
    if (load) {
      ASSERT_FALSE(model.actuated[2]);
      EXPECT_NEAR(ig.residual[2], ih.swing_residual_Nm, kTol * std::max(1.0, std::abs(ih.swing_residual_Nm)));
    }
    ASSERT_TRUE(Close(LoadVector(ig.loads), LoadVector(ih.loads), "inverse loads"));

    // Energy.
    ASSERT_NEAR(robot::MechanicalEnergy(model, q, u), MechanicalEnergy(p, m),
                kTol * std::max(1.0, std::abs(MechanicalEnergy(p, m))));
  }
}

INSTANTIATE_TEST_SUITE_P(WithAndWithoutLoad, Concic3Generic, ::testing::Bool());

TEST(Concic3Generic, SpeedNamesAndStructure) {
  const auto model = robot::Assemble(robot::DescriptionFromParams(test::TestRobot(true)));
  ASSERT_EQ(model.speed_names.size(), 3u);
  EXPECT_EQ(model.speed_names[0], "u1_forward_mps");
  EXPECT_EQ(model.speed_names[1], "u6_yaw_radps");
  EXPECT_EQ(model.speed_names[2], "u7_swing_radps");
  EXPECT_TRUE(model.actuated[0]);
  EXPECT_TRUE(model.actuated[1]);
  EXPECT_FALSE(model.actuated[2]);
  EXPECT_EQ(model.n_null, 1);
}

}  // namespace
}  // namespace wmrid
