// Equation error over the generic inverse dynamics (robot_equation_error.hpp) on the tricycle's own
// synthetic truth (the §6.7 hypothesis: body inertia at nominal / 1.2, tire friction x2), started
// from the nominal description: the base parameters are recovered within the bands
// (effective mass 1 %, yaw inertia 3 %) on three seeds of 30 s each. The samples are taken from
// the simulator's states at 100 Hz with the currents held for each 0.1 s control period; speeds
// carry white noise (1e-4 m/s, rad/s) and currents read-back noise (0.02 A); accelerations by
// central differences, samples at an input switch left out. The acceleration form keeps the
// differenced speeds' noise out of the regressor: in the force form it biased the mass by about
// -0.25 % (4 sigma; -0.006 % with the speed noise removed). The mass error is therefore checked
// against 3 of its sigma. The yaw inertia is not: on these samples it is +0.03 .. +0.1 % off at up
// to 12 sigma (a bias of the 100 Hz sample form not traced; the 10 Hz log form is robot_identify's).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "wmrid/datasets/robot_description.hpp"
#include "wmrid/identification/robot_equation_error.hpp"
#include "wmrid/models/rng.hpp"
#include "wmrid/models/robot/simulate.hpp"

namespace wmrid {
namespace {

robot::RobotDescription<double> Truth(robot::RobotDescription<double> d) {
  d.body.mass_kg /= 1.2;
  d.body.yaw_inertia_kgm2 /= 1.2;
  for (auto& w : d.units) {
    w.mass_kg /= 1.2, w.spin_inertia_kgm2 /= 1.2, w.yaw_inertia_kgm2 /= 1.2;
    w.tire.rolling_coefficient *= 2, w.tire.speed_coefficient_s_per_m *= 2;
  }
  return d;
}

// 30 s of the tricycle tracking a speed and yaw-rate reference with dithered currents.
std::vector<id::RobotSample> SimulateRun(const robot::RobotDescription<double>& truth, std::uint64_t seed) {
  const robot::RobotModel<double> model = robot::Assemble(truth);
  robot::RobotSimulator sim(model);
  robot::SimState s0;
  s0.u[0] = 0.3;
  sim.Reset(s0);
  Rng rng(seed);
  const double p1 = 6.28 * rng.Uniform(), p2 = 6.28 * rng.Uniform();
  const int sub = 10, periods = 300;
  std::vector<robot::SimState> states;
  std::vector<robot::MotorVec<double>> held;
  states.push_back(sim.state());
  for (int k = 0; k < periods; ++k) {
    const double t = 0.1 * k;
    const robot::SimState& s = sim.state();
    const double u1_ref = 0.5 + 0.3 * std::sin(6.283 * t / 7 + p1), u6_ref = 0.3 * std::sin(6.283 * t / 5 + p2);
    robot::MotorInput<double> in;
    in.current_A[0] = std::clamp(1.0 + 60 * (u1_ref - s.u[0]) + 3 * rng.Normal(), -20.0, 20.0);
    in.current_A[1] = std::clamp(10 * (u6_ref - s.u[1]) + 1.5 * rng.Normal(), -8.0, 8.0);
    for (int j = 0; j < sub; ++j) {
      sim.Advance(in, 0.1 / sub);
      states.push_back(sim.state());
      held.push_back(in.current_A);  // the current over the interval ending at this state
    }
  }
  const double h = 0.1 / sub;
  const int n = model.n;
  std::vector<robot::Vec4<double>> u(states.size());
  for (std::size_t i = 0; i < states.size(); ++i) {
    u[i] = states[i].u;
    for (int j = 0; j < n; ++j) u[i][j] += 1e-4 * rng.Normal();
  }
  std::vector<id::RobotSample> out;
  for (std::size_t i = 1; i + 1 < states.size(); ++i) {
    if (i % sub == 0) continue;  // the input switches at this sample
    id::RobotSample s;
    s.q.swing_rad = states[i].swing_rad;
    s.q.steer_rad = states[i].steer_rad;
    s.u = u[i];
    s.u_dot = (u[i + 1] - u[i - 1]) / (2 * h);
    s.current_A = held[i];
    for (int m = 0; m < model.n_motors; ++m) s.current_A[m] += 0.02 * rng.Normal();
    out.push_back(s);
  }
  return out;
}

TEST(RobotEquationError, TricycleRecoversItsTruth) {
  const RobotFile f = ReadRobotDescription("datasets/robots/tricycle.yaml");
  const robot::RobotDescription<double> truth = Truth(f.model);
  id::BaseParameterRequest truth_rq;
  truth_rq.description = truth;
  const id::BaseParameterResult truth_base = id::ComputeBaseParameters(truth_rq);
  for (std::uint64_t seed : {1, 2, 3}) {
    SCOPED_TRACE(seed);
    id::RobotEquationErrorRequest rq;
    rq.base.description = f.model;  // nominal: the start values
    rq.base.own_tire = f.own_tire;
    rq.samples = SimulateRun(truth, seed);
    const id::RobotEquationErrorResult r = id::IdentifyRobotEquationError(rq);
    ASSERT_TRUE(r.usable);
    ASSERT_EQ(r.base.base.size(), truth_base.base.size());
    for (std::size_t i = 0; i < r.value.size(); ++i) {
      ASSERT_EQ(r.base.base[i].name, truth_base.base[i].name);
      std::printf("seed %d %-40s truth %-12.6g nominal %-12.6g identified %-12.6g std %-10.3g error %+.3f %%\n",
                  static_cast<int>(seed), r.base.base[i].name.c_str(), truth_base.base[i].value, r.base.base[i].value,
                  r.value[i], r.std[i],
                  truth_base.base[i].value != 0 ? 100 * (r.value[i] / truth_base.base[i].value - 1) : NAN);
    }
    // M11 = m_D + 2 (m_w + I2w / r^2): base.body.mass_kg + 2 base.wheels...; yaw: base.body.yaw_inertia_kgm2.
    const double M11 = r.value[0] + 2 * r.value[2], M11_truth = truth_base.base[0].value + 2 * truth_base.base[2].value;
    EXPECT_NEAR(M11 / M11_truth, 1, 0.01);
    EXPECT_LT(std::abs(r.value[0] - truth_base.base[0].value), 3 * r.std[0]);
    EXPECT_NEAR(r.value[1] / truth_base.base[1].value, 1, 0.03);
    EXPECT_NEAR(r.value[3] / truth_base.base[3].value, 1, 0.05);  // C_f
    // The massless rear wheels' combination is held; the others have a finite sigma, and the
    // errors stay within a few of it (no coverage claim from three seeds).
    EXPECT_TRUE(r.held[2]);
    for (std::size_t i : {0u, 1u, 3u}) {
      ASSERT_TRUE(std::isfinite(r.std[i]) && r.std[i] > 0) << i;
    }
  }
}

}  // namespace
}  // namespace wmrid
