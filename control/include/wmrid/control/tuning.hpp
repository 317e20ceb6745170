// The gain choice of §8.2.2 as a procedure: the independent-joint PD tuned for minimum RMS
// path-length error (scored from the log, as every index is) on one trajectory, with Kd / Kp
// held at a fixed ratio. A log-spaced scan of Kp brackets the minimum, then golden-section search
// refines it.
//
// Admissible gains only: on the nominal model alone the RMS path error keeps falling until the
// 10 Hz loop is at the edge of instability (friction holds the limit cycle small), and those gains
// ring into the +-10 V clamp on a plant 17 % lighter. The thesis tuned on the robot, where such
// gains show themselves; here a gain is admissible when the tuning run does not touch the DAC
// clamp, neither on the model nor on the model with its inertial parameters (body and wheel
// masses and inertias) scaled by `inertia_check_scale` (0.8: the 20 % error size of §6.7).
#pragma once

#include <vector>

#include "wmrid/control/controllers.hpp"

namespace wmrid {

// The scan's bound: each point is one or two closed-loop runs of the trajectory.
inline constexpr int kMaxScanPoints = 1000;

// Option names in the messages are those of `wmrid tune-gains`.
struct TuneOptions {
  double kd_over_kp = 0.5;     // §8.2.2: Kp = 1.0, Kd = 0.5
  double kp_min = 0.1;         // scan range of Kp [N m / rad]
  double kp_max = 1000.0;
  int scan_points = 25;        // log-spaced
  double relative_tolerance = 1e-3;  // on Kp, for the golden-section search
  double settle_s = 10.0;
  std::uint64_t seed = 1;
  double inertia_check_scale = 0.8;  // 1 disables the robustness check
};

struct TuneResult {
  Gains gains;
  double rms_path_error_m = 0;
  std::vector<double> scan_kp, scan_rms_m;  // the scan, for the record
  std::vector<int> scan_clamped;            // DAC-clamped samples (model + scaled model) per scan point
  int runs = 0;
};

// `plant` and `estimated` are usually the same nominal set (§8.2.2 tuned on the robot; here the
// nominal model stands in for it). Throws std::invalid_argument for bad options.
TuneResult TuneGains(const RobotConfig& plant, const RobotConfig& estimated, const Reference& reference,
                     const TuneOptions& options = {});

// One closed-loop run of `kind` on `plant`, scored from its log (helper for tuning and tests).
struct ScoredRun {
  RunResult run;
  double rms_path_error_m = 0;
};
ScoredRun RunAndScore(const RobotConfig& plant, const RobotConfig& estimated, const Reference& reference,
                      ControllerKind kind, Gains gains, double settle_s = 10.0, std::uint64_t seed = 1);

}  // namespace wmrid
