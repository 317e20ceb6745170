#include "wmrid/control/robot_excitation.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include "wmrid/models/rng.hpp"

namespace wmrid::control {

RobotExcitation ExcitationOf(const std::string& robot) {
  if (robot == "tricycle") return {4.0, 3.0, 0.0, 5, 1.5, 0.6, 5, 0.3};
  if (robot == "omni") return {2.2, 1.2, 1.0, 7, 0.8, 0.4, 8, 0.15};
  if (robot == "skid_steer_4w") return {1.2, 0.8, 3.0, 5, 0.8, 0.0, 5, 0.0};
  throw std::invalid_argument("no excitation designed for robot '" + robot + "'");
}

std::string RobotTruthPath(const std::string& robot) { return "tests/data/robots/" + robot + "_truth.yaml"; }
std::string RobotNominalPath(const std::string& robot) { return "datasets/robots/" + robot + ".yaml"; }

SimulateRobotRequest ExcitationRequest(const RobotFile& truth, const std::string& truth_path, std::uint64_t seed,
                                       int samples) {
  constexpr double kTwoPi = 6.283185307179586;
  const RobotExcitation x = ExcitationOf(truth.robot);
  const auto& d = truth.model;
  Rng rng(seed);
  const double p0 = kTwoPi * rng.Uniform(), p1 = kTwoPi * rng.Uniform(), p2 = kTwoPi * rng.Uniform();
  SimulateRobotRequest q;
  q.robot = truth;
  q.robot_source = truth_path;
  q.commands_source = "excitation seed " + std::to_string(seed);
  q.command_line = "robot_excitation.hpp " + truth.robot + " seed " + std::to_string(seed);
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
          current = x.fwd0 + x.fwd1 * std::sin(kTwoPi * t / 6 + p0) -
                    side * x.turn * std::sin(kTwoPi * t / x.turn_period_s + p1) + x.drive_noise * rng.Normal();
        }
        if (u.steer == static_cast<int>(m)) {
          current = x.steer * std::sin(kTwoPi * t / x.steer_period_s + p2) + x.steer_noise * rng.Normal();
        }
      }
      const auto& dr = d.drives[m];
      q.dac_V[m][static_cast<std::size_t>(k)] = (current - dr.amplifier_offset_A) / dr.amplifier_gain_A_per_V;
    }
  }
  return q;
}

RobotLog SyntheticRobotRun(const RobotFile& truth, const std::string& truth_path, std::uint64_t seed) {
  RobotLog log = SimulateRobot(ExcitationRequest(truth, truth_path, seed)).log;
  log.path = truth.robot + "_seed" + std::to_string(seed) + ".csv";
  log.seed = seed;
  return log;
}

}  // namespace wmrid::control
