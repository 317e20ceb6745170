// Synthetic runs of a described robot for the identification tests and the bench Monte Carlo: what
// `wmrid simulate --robot tests/data/robots/<robot>_truth.yaml --commands C --log L` writes
// (control::SimulateRobot, in-process), under an open-loop DAC table drawn from a seed.
//
// Truth: tests/data/robots/<robot>_truth.yaml, the shipped description under the §6.7 hypothesis
// (inertias / 1.2, tire friction x 2, slipping wheels' lateral friction x 0.8). The simulator adds
// no noise of its own beyond the encoders' and the DAC's quantization (the generic simulator has no
// floor disturbance or read-back noise yet): that is all the noise these runs carry.
//
// Excitation (T = 0.1 s, 300 samples = 30 s): each drive motor's current is
//   fwd0 + fwd1 sin(2 pi t / 6 + p0) - side_sign(unit) turn sin(2 pi t / turn_period + p1) + drive_noise N(0, 1)
// and each steer motor's  steer sin(2 pi t / steer_period + p2) + steer_noise N(0, 1),
// the phases and the white parts drawn from the seed, turned into DAC volts through the amplifier
// line. The tricycle steers (its front unit's steer motor), the omni moves sideways (its steer
// torques push the body across, and the trailing units follow) and turns, the skid steer turns
// (left against right).
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "wmrid/control/robot_jobs.hpp"
#include "wmrid/datasets/robot_description.hpp"
#include "wmrid/models/rng.hpp"

namespace wmrid::test {

struct RobotExcitation {
  double fwd0 = 0, fwd1 = 0, turn = 0, turn_period_s = 5, drive_noise = 0, steer = 0, steer_period_s = 5, steer_noise = 0;
};

inline RobotExcitation ExcitationOf(const std::string& robot) {
  if (robot == "tricycle") return {4.0, 3.0, 0.0, 5, 1.5, 0.6, 5, 0.3};
  if (robot == "omni") return {2.2, 1.2, 1.0, 7, 0.8, 0.4, 8, 0.15};
  if (robot == "skid_steer_4w") return {1.2, 0.8, 3.0, 5, 0.8, 0.0, 5, 0.0};
  throw std::invalid_argument("no excitation designed for robot '" + robot + "'");
}

inline std::string TruthPath(const std::string& robot) { return "tests/data/robots/" + robot + "_truth.yaml"; }
inline std::string NominalPath(const std::string& robot) { return "datasets/robots/" + robot + ".yaml"; }

// The DAC table of one run.
inline control::SimulateRobotRequest ExcitationRequest(const RobotFile& truth, const std::string& truth_path,
                                                       std::uint64_t seed, int samples = 300) {
  const RobotExcitation x = ExcitationOf(truth.robot);
  const auto& d = truth.model;
  Rng rng(seed);
  const double p0 = 6.283185307179586 * rng.Uniform(), p1 = 6.283185307179586 * rng.Uniform(),
               p2 = 6.283185307179586 * rng.Uniform();
  control::SimulateRobotRequest q;
  q.robot = truth;
  q.robot_source = truth_path;
  q.commands_source = "excitation seed " + std::to_string(seed);
  q.command_line = "robot_runs.hpp " + truth.robot + " seed " + std::to_string(seed);
  const double T = truth.control.period_s;
  q.dac_V.assign(d.drives.size(), std::vector<double>(static_cast<std::size_t>(samples)));
  for (int k = 0; k < samples; ++k) {
    const double t = k * T;
    q.t_s.push_back(t);
    for (std::size_t m = 0; m < d.drives.size(); ++m) {
      double current = 0;
      for (const auto& u : d.units) {
        const double side = u.y_m > 1e-9 ? 1.0 : u.y_m < -1e-9 ? -1.0 : 0.0;
        if (u.drive == static_cast<int>(m)) {
          current = x.fwd0 + x.fwd1 * std::sin(6.283185307179586 * t / 6 + p0) -
                    side * x.turn * std::sin(6.283185307179586 * t / x.turn_period_s + p1) + x.drive_noise * rng.Normal();
        }
        if (u.steer == static_cast<int>(m)) {
          current = x.steer * std::sin(6.283185307179586 * t / x.steer_period_s + p2) + x.steer_noise * rng.Normal();
        }
      }
      const auto& dr = d.drives[m];
      q.dac_V[m][static_cast<std::size_t>(k)] = (current - dr.amplifier_offset_A) / dr.amplifier_gain_A_per_V;
    }
  }
  return q;
}

// One synthetic run log of `robot` (its truth) for `seed`; log.path names it for messages.
inline RobotLog SyntheticRun(const RobotFile& truth, const std::string& truth_path, std::uint64_t seed) {
  RobotLog log = control::SimulateRobot(ExcitationRequest(truth, truth_path, seed)).log;
  log.path = truth.robot + "_seed" + std::to_string(seed) + ".csv";
  log.seed = seed;
  return log;
}

}  // namespace wmrid::test
