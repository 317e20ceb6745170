// Logged runs for the identification tests, made here with the closed-loop runner on the truth
// plant (datasets/concic3/truth.yaml: inertial parameters at nominal/1.2, tire friction x2, floor
// disturbance, quantization and read-back noise). The controller is a small one of the test's own:
// feed-forward currents from the nominal inverse dynamics of the preset plus an independent-joint
// PD on the wheel angles (gains in A/rad and A s/rad), volts through the nominal amplifier line.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "wmrid/control/controllers.hpp"
#include "wmrid/control/reference.hpp"
#include "wmrid/control/runner.hpp"
#include "wmrid/control/trajectory.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/models/actuator.hpp"
#include "wmrid/models/dynamics.hpp"

namespace wmrid::test {

inline RobotConfig Truth() { return ReadParams("datasets/concic3/truth.yaml"); }
inline RobotConfig Nominal() { return ReadParams("datasets/concic3/nominal.yaml"); }

class FeedForwardPd : public Controller {
 public:
  FeedForwardPd(const RobotConfig& estimated, TrajectoryTable table, bool load)
      : p_(estimated.physical), table_(std::move(table)), T_(estimated.control.period_s) {
    p_.load.present = load;
  }
  std::string Name() const override { return "test-ff-pd"; }
  DacCommand Update(const ControlSample& s) override {
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(s.k), table_.size() - 1);
    const double tl = s.measurement.wheel_left_rad, tr = s.measurement.wheel_right_rad;
    const double wl = s.k == 0 ? 0.0 : (tl - prev_l_) / T_, wr = s.k == 0 ? 0.0 : (tr - prev_r_) / T_;
    prev_l_ = tl;
    prev_r_ = tr;
    Motion<double> m{0.0, Vec3<double>(table_.u1_mps[k], table_.u6_radps[k], 0.0)};
    const auto id = InverseDynamics(p_, m, Vec3<double>(table_.du1_mps2[k], table_.du6_radps2[k], 0.0));
    const double il = id.current_left_A + kp_ * (table_.theta_left_rad[k] - tl) + kd_ * (table_.dtheta_left_radps[k] - wl);
    const double ir = id.current_right_A + kp_ * (table_.theta_right_rad[k] - tr) + kd_ * (table_.dtheta_right_radps[k] - wr);
    auto volts = [](double v) { return std::clamp(v, -10.0, 10.0); };
    return {volts(AmplifierVoltage(p_.left, il)), volts(AmplifierVoltage(p_.right, ir))};
  }

 private:
  RobotParams<double> p_;
  TrajectoryTable table_;
  double T_;
  double kp_ = 30.0, kd_ = 10.0;
  double prev_l_ = 0, prev_r_ = 0;
};

// A preset under the test controller; `settle_s` of hold at the end.
inline RunLog MakePresetRun(const std::string& preset, const RobotConfig& truth, const RobotConfig& nominal,
                            std::uint64_t seed, double settle_s = 2.0, PlantOptions plant_options = {}) {
  const Trajectory traj = MakePreset(preset);
  const bool load = traj.load().present;
  RobotConfig plant = truth;
  plant.physical.load.present = load;
  const double T = truth.control.period_s;
  TrajectoryTable table = Sample(traj, nominal.physical.geometry.wheel_radius_m, nominal.physical.geometry.half_track_m, T);
  FeedForwardPd ctrl(nominal, table, load);
  RunOptions o;
  o.seed = seed;
  o.samples = static_cast<int>(table.size()) + static_cast<int>(settle_s / T);
  o.trajectory = preset;
  o.plant = plant_options;
  o.synthetic_note = "tests/identification: test FF+PD on truth.yaml";
  const DesiredColumns desired = MakeDesiredColumns(Reference(traj), T, o.samples);
  o.desired = &desired;
  RunLog log = RunClosedLoop(plant, ctrl, o).log;
  log.path = preset + "#" + std::to_string(seed);
  return log;
}

// Robot at rest, load released from `swing0_rad`, DAC at zero.
inline RunLog MakeSwingRelease(const RobotConfig& truth, std::uint64_t seed, double swing0_rad = 0.1,
                               double duration_s = 20.0) {
  RobotConfig plant = truth;
  plant.physical.load.present = true;
  const int n = static_cast<int>(duration_s / truth.control.period_s);
  ReplayController ctrl(std::vector<double>(static_cast<std::size_t>(n), 0.0), std::vector<double>(static_cast<std::size_t>(n), 0.0));
  RunOptions o;
  o.seed = seed;
  o.samples = n;
  o.trajectory = "swing-release";
  o.initial.swing_rad = swing0_rad;
  RunLog log = RunClosedLoop(plant, ctrl, o).log;
  log.path = "swing-release#" + std::to_string(seed);
  return log;
}

// Standing still: zero DAC, no load.
inline RunLog MakeStill(const RobotConfig& truth, std::uint64_t seed, double duration_s = 10.0) {
  RobotConfig plant = truth;
  plant.physical.load.present = false;
  const int n = static_cast<int>(duration_s / truth.control.period_s);
  ReplayController ctrl(std::vector<double>(static_cast<std::size_t>(n), 0.0), std::vector<double>(static_cast<std::size_t>(n), 0.0));
  RunOptions o;
  o.seed = seed;
  o.samples = n;
  o.trajectory = "still";
  RunLog log = RunClosedLoop(plant, ctrl, o).log;
  log.path = "still#" + std::to_string(seed);
  return log;
}

// Open loop on `plant` for `rows` control periods: two sums of sines on the DAC (forward and turning),
// so that forward motion and yaw are both excited (the long logs of bench_identification).
inline RunLog SinesLog(const RobotConfig& plant, int rows, std::uint64_t seed) {
  const double T = plant.control.period_s;
  std::vector<double> vl(static_cast<std::size_t>(rows)), vr(static_cast<std::size_t>(rows));
  for (int k = 0; k < rows; ++k) {
    const double t = T * k;
    const double forward = 4.0 * std::sin(2 * M_PI * t / 23.0) + 1.5 * std::sin(2 * M_PI * t / 5.3);
    const double turn = 2.5 * std::sin(2 * M_PI * t / 7.7) + 1.0 * std::sin(2 * M_PI * t / 2.9);
    vl[static_cast<std::size_t>(k)] = forward - turn;
    vr[static_cast<std::size_t>(k)] = forward + turn;
  }
  ReplayController ctrl(vl, vr);
  RunOptions o;
  o.seed = seed;
  o.samples = rows;
  o.trajectory = "bench-sines";
  return RunClosedLoop(plant, ctrl, o).log;
}

// The joint set, the shipped runs' presets under one controller: straight lines without load, lane
// changes with the 20 kg load, and the swing release. (MLC_1 and HLC_1 saturate the DAC at +-10 V
// on the truth plant under this controller: both wheels at the same rail excite no yaw.)
inline std::vector<RunLog> JointRuns(const RobotConfig& truth, const RobotConfig& nominal, std::uint64_t seed) {
  return {MakePresetRun("SL_1", truth, nominal, seed),     MakePresetRun("SL_2", truth, nominal, seed + 1),
          MakePresetRun("LC_1", truth, nominal, seed + 2),     MakePresetRun("LC_2", truth, nominal, seed + 3),
          MakeSwingRelease(truth, seed + 4)};
}

}  // namespace wmrid::test
