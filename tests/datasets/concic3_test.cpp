// The nominal parameter set against the thesis figures it was derived from (datasets/concic3/README.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "wmrid/control/trajectory.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/models/dynamics.hpp"

namespace wmrid {
namespace {

// Peak feed-forward current (inverse dynamics of the desired trajectory at the control samples).
double PeakFeedForwardCurrent(const RobotParams<double>& p, const Trajectory& traj) {
  const TrajectoryTable tab = Sample(traj, p.geometry.wheel_radius_m, p.geometry.half_track_m);
  double peak = 0;
  for (std::size_t k = 0; k < tab.t_s.size(); ++k) {
    Motion<double> m{0.0, Vec3<double>(tab.u1_mps[k], tab.u6_radps[k], 0.0)};
    const auto r = InverseDynamics(p, m, Vec3<double>(tab.du1_mps2[k], tab.du6_radps2[k], 0.0));
    peak = std::max({peak, std::abs(r.current_left_A), std::abs(r.current_right_A)});
  }
  return peak;
}

TEST(NominalParameters, TorqueConstantGivesTheThesisSL2PeakCurrent) {
  RobotConfig nominal = ReadParams("datasets/concic3/nominal.yaml");
  nominal.physical.load.present = false;  // SL_2 runs without the load
  // §6.3: "the maximum feedforward actuator current is 11.6 amps". K_t is given to 4 digits.
  EXPECT_NEAR(PeakFeedForwardCurrent(nominal.physical, MakePreset("SL_2")), 11.6, 0.01);
}

TEST(NominalParameters, TruthPlantFeedForwardStaysBelowTheDacLimit) {
  RobotConfig truth = ReadParams("datasets/concic3/truth.yaml");
  truth.physical.load.present = false;
  const double dac_limit_A = truth.physical.left.amplifier_gain_A_per_V * 10.0 + truth.physical.left.amplifier_offset_A;
  const double peak = PeakFeedForwardCurrent(truth.physical, MakePreset("SL_2"));
  EXPECT_LT(peak, dac_limit_A - 1.0) << "the truth plant must leave headroom for feedback";
}

TEST(NominalParameters, TruthIsTheDesignHypothesis) {
  const RobotConfig n = ReadParams("datasets/concic3/nominal.yaml");
  const RobotConfig t = ReadParams("datasets/concic3/truth.yaml");
  EXPECT_NEAR(EffectiveMass(t.physical), EffectiveMass(n.physical) / 1.2, 1e-9);
  EXPECT_NEAR(EffectiveYawInertia(t.physical), EffectiveYawInertia(n.physical) / 1.2, 1e-9);
  EXPECT_DOUBLE_EQ(t.physical.tire.rolling_coefficient, 2 * n.physical.tire.rolling_coefficient);
  EXPECT_DOUBLE_EQ(t.physical.tire.speed_coefficient_s_per_m, 2 * n.physical.tire.speed_coefficient_s_per_m);
  EXPECT_DOUBLE_EQ(t.physical.left.torque_constant_Nm_per_A, n.physical.left.torque_constant_Nm_per_A);
}

}  // namespace
}  // namespace wmrid
