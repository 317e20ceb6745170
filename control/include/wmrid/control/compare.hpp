// Before / after / oracle: the same controllers, built once from parameters B ("before", e.g.
// nominal), once from A ("after", e.g. identified) and once from the plant's own parameters
// ("oracle": the best these controllers can do), run on the same plant along the same trajectories
// with the same seeds, and scored from the logs alone (DESIGN.md §6-§8).
#pragma once

#include <string>
#include <vector>

#include "wmrid/control/controllers.hpp"
#include "wmrid/control/scores.hpp"

namespace wmrid {

enum class ParamSet { kBefore, kAfter, kOracle };
const char* ParamSetName(ParamSet s);  // "before", "after", "oracle"

struct CompareOptions {
  std::vector<std::string> trajectories{"SL_1", "SL_2", "LC_1", "LC_2"};
  // Controller names of controllers.hpp, plus "FFOL": FF's table replayed open loop (no PD).
  std::vector<std::string> controllers{"PD", "FF", "CT"};
  std::uint64_t seed = 1;           // run k uses seed + k (k over trajectory x controller); the
                                    // three parameter sets of one run share it
  bool disturbance = true;          // the plant's floor disturbance
  Gains gains = kThesisGains;
};

// One closed-loop run of the comparison, with the error signals for plotting.
struct CompareRun {
  std::string trajectory, controller;
  ParamSet params = ParamSet::kBefore;
  TrackingIndices indices;
  std::vector<double> t_s;
  std::vector<double> path_error_m, speed_error_mps, heading_error_rad, yaw_rate_error_radps;
  std::vector<double> desired_du1_mps2;       // to tell accelerating from decelerating phases
  std::vector<double> floor_x_m, floor_y_m;   // the plant's true path (simulation only)
  std::vector<double> desired_x_m, desired_y_m;
  int dac_clamped_samples = 0;
  double peak_current_A = 0;
  FeedForwardTable ff_table;                  // FF / FFOL only
};

struct CompareResult {
  std::vector<CompareRun> runs;
  const CompareRun* Find(const std::string& trajectory, const std::string& controller, ParamSet p) const;
};

// Runs every controller on every trajectory on `plant` with controllers from before, after and
// the plant (oracle). Throws std::invalid_argument for an unknown trajectory or controller name
// (listing the valid ones) or parameter sets of different robots.
CompareResult Compare(const RobotConfig& plant, const RobotConfig& before, const RobotConfig& after,
                      const CompareOptions& options);

// The thesis's §8.3 reading of the nominal controllers on the real robot, tested on `result`'s
// "before" runs: FF ahead of the desired path while accelerating and behind while decelerating,
// FF's RMS path error close to PD's, CT's about half of PD's.
struct ThesisPattern {
  struct PerTrajectory {
    std::string trajectory;
    double ff_mean_error_accel_m = 0, ff_mean_error_decel_m = 0;  // e = s - s_d over the phases
    bool ff_ahead_then_behind = false;
    double ff_over_pd_rms = 0, ct_over_pd_rms = 0;
  };
  std::vector<PerTrajectory> rows;
  bool ahead_then_behind = false;  // on every trajectory
  bool ff_close_to_pd = false;     // FF/PD RMS within [0.67, 1.5] on every trajectory
  bool ct_about_half = false;      // CT/PD RMS within [0.3, 0.7] on every trajectory
  std::string summary;             // one paragraph, for the report
};
ThesisPattern CheckThesisPattern(const CompareResult& result);

}  // namespace wmrid
