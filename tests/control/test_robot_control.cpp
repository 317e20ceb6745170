// Control on any described robot (control/robot_trajectory.hpp, robot_control.hpp): the desired
// motions' closed forms, the omni's and the tricycle's own motions, and FF / CT from the truth
// beating PD in closed loop on the generic simulator.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "wmrid/control/robot_control.hpp"
#include "wmrid/control/robot_excitation.hpp"

namespace wmrid::control {
namespace {

RobotFile Truth(const std::string& robot) { return ReadRobotDescription(RobotTruthPath(robot)); }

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

class EveryRobot : public ::testing::TestWithParam<const char*> {};

TEST_P(EveryRobot, FeedForwardAndComputedTorqueFromTheTruthBeatPdOnTheLaneChange) {
  const RobotFile truth = Truth(GetParam());
  double rms[3];
  const char* names[3] = {"PD", "FF", "CT"};
  for (int i = 0; i < 3; ++i) {
    const Closed r = RunOn(truth, truth, "LC_2", names[i]);
    rms[i] = r.score.indices.path_length_m.rms;
    std::printf("%s LC_2 %s: rms path error %.3f mm, heading %.3f mrad, true position %.3f mm\n", GetParam(), names[i],
                1e3 * rms[i], 1e3 * r.score.indices.heading_rad.rms, 1e3 * r.score.position_m.rms);
  }
  EXPECT_LT(rms[1], rms[0]);
  EXPECT_LT(rms[2], rms[0]);
}

INSTANTIATE_TEST_SUITE_P(Shipped, EveryRobot, ::testing::Values("tricycle", "omni", "skid_steer_4w"));

}  // namespace
}  // namespace wmrid::control
