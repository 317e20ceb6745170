// Synthetic runs of a shipped robot under a seeded open-loop excitation: what
// `wmrid simulate --robot tests/data/robots/<robot>_truth.yaml --commands C --log L --seed S` writes
// (SimulateRobot of robot_jobs.hpp, in-process), for the identification tests, the Monte Carlo
// bench and the demo.
//
// Truth: tests/data/robots/<robot>_truth.yaml, the shipped description under the §6.7 hypothesis
// (inertias / 1.2, tire friction x 2, slipping wheels' lateral friction x 0.8). The seed draws the
// excitation; the simulator's own draws (floor disturbance, current read-back noise) keep
// SimulateRobotRequest's default seed, the same for every run, as the identification tests and
// bench were calibrated with. Stiction and the DAC's and encoders' quantization act as always.
//
// Excitation (T = 0.1 s, 300 samples = 30 s): each drive motor's current is
//   fwd0 + fwd1 sin(2 pi t / 6 + p0) - side_sign(unit) turn sin(2 pi t / turn_period + p1) + drive_noise N(0, 1)
// and each steer motor's  steer sin(2 pi t / steer_period + p2) + steer_noise N(0, 1),
// the phases and the white parts drawn from the seed, turned into DAC volts through the amplifier
// line. The tricycle steers (its front unit's steer motor), the omni moves sideways (its steer
// torques push the body across, and the trailing units follow) and turns, the skid steer turns
// (left against right).
#pragma once

#include <cstdint>
#include <string>

#include "wmrid/control/robot_jobs.hpp"
#include "wmrid/datasets/robot_description.hpp"

namespace wmrid::control {

struct RobotExcitation {
  double fwd0 = 0, fwd1 = 0, turn = 0, turn_period_s = 5, drive_noise = 0, steer = 0, steer_period_s = 5, steer_noise = 0;
};

// The excitation designed for a shipped robot (tricycle, omni, skid_steer_4w); std::invalid_argument
// for another.
RobotExcitation ExcitationOf(const std::string& robot);

// Shipped files, relative to the project root.
std::string RobotTruthPath(const std::string& robot);    // tests/data/robots/<robot>_truth.yaml
std::string RobotNominalPath(const std::string& robot);  // datasets/robots/<robot>.yaml

// The DAC table of one run of `samples` periods.
SimulateRobotRequest ExcitationRequest(const RobotFile& truth, const std::string& truth_path, std::uint64_t seed,
                                       int samples = 300);

// One synthetic run log of `truth` for `seed`; log.path names it (<robot>_seed<seed>.csv) for messages.
RobotLog SyntheticRobotRun(const RobotFile& truth, const std::string& truth_path, std::uint64_t seed);

}  // namespace wmrid::control
