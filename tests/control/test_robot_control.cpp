// Control on any described robot (control/robot_trajectory.hpp, robot_control.hpp): the desired
// motions' closed forms against their own numerical derivatives and the model's kinematics, the
// omni's and the tricycle's own motions in closed loop on the generic simulator, feasibility per
// unit, FF / CT from the truth beating PD, and the before / after / oracle ordering of CompareRobot
// with an identified description.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "wmrid/control/robot_control.hpp"
#include "wmrid/control/robot_excitation.hpp"
#include "wmrid/identification/robot_identify.hpp"

namespace wmrid::control {
namespace {

RobotFile Truth(const std::string& robot) { return ReadRobotDescription(RobotTruthPath(robot)); }
RobotFile Nominal(const std::string& robot) { return ReadRobotDescription(RobotNominalPath(robot)); }

struct Closed {
  RobotRunResult run;
  RobotScore score;
};

Closed RunOn(const RobotFile& plant, const RobotFile& est, const std::string& trajectory, const std::string& controller,
             std::uint64_t seed = 3) {
  const robot::RobotModel<double> model = robot::Assemble(plant.model);
  const RobotTrajectorySpec spec = ParseRobotTrajectory(trajectory, model);
  const RobotReference ref(model, spec);
  const int samples = RunSamples(ref.duration_s(), plant.control.period_s);
  RobotController c(ParseControllerKind(controller), est, spec, kThesisGains, samples);
  Closed out;
  out.run = RunRobotClosedLoop(plant, c, samples, seed);
  out.score = ScoreRobotRun(model, ref, out.run, plant.control.period_s);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Desired motions.

class DesiredMotion : public ::testing::TestWithParam<std::pair<const char*, const char*>> {};

// U = C u (the model's own constraint), and dU is the derivative of U, the pose's derivative the
// body speeds rotated to the floor: central differences at 1e-5 s.
TEST_P(DesiredMotion, IsConsistentWithTheModelAndItsOwnDerivatives) {
  const auto [robot_name, trajectory] = GetParam();
  const robot::RobotModel<double> model = robot::Assemble(Nominal(robot_name).model);
  const RobotReference ref(model, ParseRobotTrajectory(trajectory, model));
  const double h = 1e-5;
  for (double t : {0.7, 3.1, 7.9, 12.4, 18.3, 26.0}) {
    SCOPED_TRACE(std::string(robot_name) + " " + trajectory + " t " + std::to_string(t));
    const RobotDesired d = ref.At(t), a = ref.At(t - h), b = ref.At(t + h);
    EXPECT_LT((model.C * d.u - d.U).norm(), 1e-12);
    EXPECT_LT(((b.U - a.U) / (2 * h) - d.dU).norm(), 1e-6);
    const double c = std::cos(d.psi_rad), s = std::sin(d.psi_rad);
    EXPECT_NEAR((b.x_m - a.x_m) / (2 * h), c * d.U[robot::kFullU1] - s * d.U[robot::kFullU2], 1e-7);
    EXPECT_NEAR((b.y_m - a.y_m) / (2 * h), s * d.U[robot::kFullU1] + c * d.U[robot::kFullU2], 1e-7);
    EXPECT_NEAR((b.psi_rad - a.psi_rad) / (2 * h), d.U[robot::kFullU6], 1e-7);
  }
  const RobotDesired start = ref.At(0);
  EXPECT_EQ(start.x_m, 0.0);
  EXPECT_EQ(start.y_m, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Shipped, DesiredMotion,
                         ::testing::Values(std::make_pair("tricycle", "LC_1"), std::make_pair("omni", "LC_1"),
                                           std::make_pair("omni", "LC_1_lateral"), std::make_pair("omni", "SL_1_spin"),
                                           std::make_pair("skid_steer_4w", "LC_2")));

TEST(DesiredMotion, OmniLateralAndSpinMotionsAndWhatOtherRobotsRefuse) {
  const robot::RobotModel<double> omni = robot::Assemble(Nominal("omni").model);
  const RobotReference lateral(omni, ParseRobotTrajectory("LC_1_lateral", omni));
  double peak_lateral = 0;
  for (double t = 0; t <= 30; t += 0.5) {
    const RobotDesired d = lateral.At(t);
    EXPECT_EQ(d.psi_rad, 0.0);
    peak_lateral = std::max(peak_lateral, std::abs(d.U[robot::kFullU2]));
  }
  EXPECT_GT(peak_lateral, 0.05);  // it crabs: the body's lateral speed carries the lane change
  EXPECT_NEAR(lateral.At(30).y_m, 2.0, 1e-9);
  const RobotReference spin(omni, ParseRobotTrajectory("SL_1_spin", omni));
  EXPECT_NEAR(spin.At(40).psi_rad, 1.5707963267948966, 1e-9);
  EXPECT_NEAR(spin.At(40).x_m, 15.0, 1e-9);
  for (double t = 0; t <= 40; t += 1) EXPECT_NEAR(spin.At(t).y_m, 0.0, 1e-12);
  const robot::RobotModel<double> tricycle = robot::Assemble(Nominal("tricycle").model);
  EXPECT_THROW(ParseRobotTrajectory("LC_1_lateral", tricycle), std::invalid_argument);
  const robot::RobotModel<double> skid = robot::Assemble(Nominal("skid_steer_4w").model);
  EXPECT_THROW(ParseRobotTrajectory("SL_1_spin", skid), std::invalid_argument);  // u2 not driven
  EXPECT_THROW(ParseRobotTrajectory("LC_9", omni), std::invalid_argument);
}

// phi_A is the Ackermann angle of the curvature (the trail's share included), and the model's own
// steer rate vanishes there.
TEST(DesiredMotion, TricycleSteerIsTheAckermannAngleOfTheCurvature) {
  const robot::RobotModel<double> m = robot::Assemble(Nominal("tricycle").model);
  const double l = 0.5, c = 0.3, d = 0.05;  // datasets/robots/tricycle.yaml
  for (double kappa : {-0.5, -0.1, 0.02, 0.3, 1.0}) {
    const double v = 0.7;
    robot::Vec4<double> U = robot::Vec4<double>::Zero();
    U[robot::kFullU1] = v, U[robot::kFullU2] = c * kappa * v, U[robot::kFullU6] = kappa * v;
    const double phi = SteadySteer(m, 0, U);
    const double L = l + c;
    EXPECT_NEAR(phi, std::atan(L * kappa) - std::asin(d * kappa / std::sqrt(1 + L * L * kappa * kappa)), 1e-12);
    robot::Configuration<double> q;
    q.steer_rad[0] = phi;
    robot::Vec4<double> u = robot::Vec4<double>::Zero();
    u[0] = U[robot::kFullU1], u[1] = U[robot::kFullU6];
    EXPECT_NEAR(robot::ConfigurationRates(m, q, u).steer_radps[0], 0.0, 1e-12) << kappa;
  }
}

TEST(RobotFeasibility, TheTricycleCannotGiveSl2sAccelerationButSl1Fits) {
  const RobotFile tricycle = Nominal("tricycle");
  const robot::RobotModel<double> m = robot::Assemble(tricycle.model);
  const RobotFeasibility sl2 = CheckRobotFeasibility(m, RobotReference(m, ParseRobotTrajectory("SL_2", m)));
  ASSERT_FALSE(sl2.feasible());
  EXPECT_NE(sl2.problems[0].find("front_drive"), std::string::npos) << sl2.problems[0];
  EXPECT_NE(sl2.problems[0].find("DAC"), std::string::npos) << sl2.problems[0];
  const RobotFeasibility sl1 = CheckRobotFeasibility(m, RobotReference(m, ParseRobotTrajectory("SL_1", m)));
  EXPECT_TRUE(sl1.feasible()) << (sl1.problems.empty() ? "" : sl1.problems[0]);
  EXPECT_GT(sl1.peak_current_A[0], 5.0);       // the drive does the work
  EXPECT_LT(sl1.peak_slip_ratio[0], 0.5);
  const robot::RobotModel<double> omni = robot::Assemble(Nominal("omni").model);
  const RobotFeasibility lat = CheckRobotFeasibility(omni, RobotReference(omni, ParseRobotTrajectory("LC_1_lateral", omni)));
  EXPECT_TRUE(lat.feasible()) << (lat.problems.empty() ? "" : lat.problems[0]);
  EXPECT_GT(lat.peak_steer_rate_radps[0], 0.01);  // the units steer to the crab angle
  RobotFeasibilityOptions tight;
  tight.steer_rate_limit_radps = lat.peak_steer_rate_radps[0] / 2;
  const RobotFeasibility slow = CheckRobotFeasibility(omni, RobotReference(omni, ParseRobotTrajectory("LC_1_lateral", omni)), tight);
  ASSERT_FALSE(slow.feasible());
  EXPECT_NE(slow.problems[0].find("steer rate"), std::string::npos) << slow.problems[0];
}

// ---------------------------------------------------------------------------------------------
// Closed loop.

class EveryRobot : public ::testing::TestWithParam<const char*> {};

TEST_P(EveryRobot, FeedForwardAndComputedTorqueFromTheTruthBeatPdOnTheLaneChange) {
  const RobotFile truth = Truth(GetParam());
  double rms[3];
  const char* names[3] = {"PD", "FF", "CT"};
  for (int i = 0; i < 3; ++i) {
    const Closed r = RunOn(truth, truth, "LC_1", names[i]);
    rms[i] = r.score.indices.path_length_m.rms;
    std::printf("%s LC_1 %s: rms path error %.3f mm, heading %.3f mrad, true position %.3f mm\n", GetParam(), names[i],
                1e3 * rms[i], 1e3 * r.score.indices.heading_rad.rms, 1e3 * r.score.position_m.rms);
  }
  EXPECT_LT(rms[1], rms[0] / 2);
  EXPECT_LT(rms[2], rms[0] / 2);
}

INSTANTIATE_TEST_SUITE_P(Shipped, EveryRobot, ::testing::Values("tricycle", "omni", "skid_steer_4w"));

TEST(RobotClosedLoop, OmniLateralLaneChangeHoldsItsHeading) {
  const RobotFile truth = Truth("omni");
  const Closed lateral = RunOn(truth, truth, "LC_1_lateral", "CT");
  const Closed tangent = RunOn(truth, truth, "LC_1", "CT");
  double peak_lateral = 0, peak_tangent = 0;
  for (const auto& s : lateral.run.states) peak_lateral = std::max(peak_lateral, std::abs(s.psi_rad));
  for (const auto& s : tangent.run.states) peak_tangent = std::max(peak_tangent, std::abs(s.psi_rad));
  std::printf("omni LC_1: peak |heading| %.4f rad along the tangent, %.6f rad with constant heading\n", peak_tangent,
              peak_lateral);
  EXPECT_LT(peak_lateral, 2e-3);
  EXPECT_GT(peak_tangent, 0.15);
  EXPECT_NEAR(lateral.run.states.back().y_m, 2.0, 0.02);
  EXPECT_NEAR(lateral.run.states.back().x_m, 15.0, 0.02);
}

TEST(RobotClosedLoop, TricycleSteerFollowsTheCurvature) {
  const RobotFile truth = Truth("tricycle");
  const robot::RobotModel<double> model = robot::Assemble(truth.model);
  const RobotReference ref(model, ParseRobotTrajectory("LC_1", model));
  const Closed r = RunOn(truth, truth, "LC_1", "CT");
  double peak = 0, worst = 0;
  for (std::size_t k = 0; k < r.run.t_s.size(); ++k) {
    const double want = ref.At(r.run.t_s[k]).steer_rad[0];
    peak = std::max(peak, std::abs(want));
    worst = std::max(worst, std::abs(r.run.measurements[k].steer_rad[0] - want));
  }
  std::printf("tricycle LC_1: peak Ackermann steer %.4f rad, worst measured difference %.4f rad\n", peak, worst);
  EXPECT_GT(peak, 0.02);
  EXPECT_LT(worst, 0.15 * peak);
}

// The acceptance of the comparison on each robot's synthetic runs: an identification from three
// runs of its truth, then FF and CT after below before and within max(15 %, 2 mm) of the oracle,
// and FF after <= FF before / 3 where the oracle reaches that, on every default trajectory.
class CompareOrdering : public ::testing::TestWithParam<const char*> {};

TEST_P(CompareOrdering, IdentifiedParametersBringFfAndCtToTheirOracle) {
  const std::string robot = GetParam();
  const RobotFile nominal = Nominal(robot), truth = Truth(robot);
  id::RobotIdentifyRequest rq;
  rq.robot = nominal;
  rq.robot_source = RobotNominalPath(robot);
  rq.options.config = id::DeriveIdentifyConfig(nominal, rq.robot_source);
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    rq.runs.push_back({"seed" + std::to_string(seed), SyntheticRobotRun(truth, RobotTruthPath(robot), seed)});
  }
  const RobotFile identified = id::IdentifyRobot(rq).identified;
  const RobotCompareResult c = CompareRobot(truth, nominal, &identified, {});
  for (const auto& t : c.trajectories) {
    for (const char* k : {"FF", "CT"}) {
      const double before = c.Find(t, k, ParamSet::kBefore)->score.indices.path_length_m.rms;
      const double after = c.Find(t, k, ParamSet::kAfter)->score.indices.path_length_m.rms;
      const double oracle = c.Find(t, k, ParamSet::kOracle)->score.indices.path_length_m.rms;
      std::printf("%s %-13s %s: before %.3f after %.3f oracle %.3f mm\n", robot.c_str(), t.c_str(), k, 1e3 * before,
                  1e3 * after, 1e3 * oracle);
      EXPECT_LE(after, std::max(1.15 * oracle, oracle + 0.002)) << t << " " << k;
      EXPECT_LT(after, before) << t << " " << k;
      // FF to a third of its nominal error, where the oracle itself gets there (on the omni's
      // SL_1_spin the nominal FF is already within 1.2x of its oracle: the third is out of reach).
      if (std::string(k) == "FF" && oracle <= before / 3) {
        EXPECT_LE(after, before / 3) << t;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Identifiable, CompareOrdering, ::testing::Values("tricycle", "omni"));

TEST(CompareRobot, RefusesAnotherRobotAndUnknownNames) {
  const RobotFile omni = Truth("omni"), tricycle = Truth("tricycle");
  EXPECT_THROW(CompareRobot(omni, tricycle, nullptr, {}), std::invalid_argument);
  RobotCompareOptions o;
  o.trajectories = {"SL_7"};
  EXPECT_THROW(CompareRobot(omni, omni, nullptr, o), std::invalid_argument);
  o.trajectories = {"SL_1"};
  o.controllers = {"JCT"};
  EXPECT_THROW(CompareRobot(omni, omni, nullptr, o), std::invalid_argument);
}

}  // namespace
}  // namespace wmrid::control
