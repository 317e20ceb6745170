// Feasibility of a desired trajectory for a parameter set, from the inverse dynamics along it
// (thesis §4.3, §6.2, §6.5, §6.6): the feed-forward currents against the amplifier limits and the
// DAC range, the drive force against the friction limit mu Q3 of each drive wheel, and each drive
// wheel's peak side force and peak ratio of dynamic to static vertical load. With a load, the
// swing follows from the load's own equation under the desired motion (as FF predicts it).
//
// The §6.3 procedure (stretch the duration until the peak feed-forward current is at most 90 %
// of the continuous limit) is StretchToCurrentLimit: every segment's duration is scaled by one
// factor and its end speeds by the inverse, so the path stays the same.
#pragma once

#include <string>
#include <vector>

#include "wmrid/control/reference.hpp"
#include "wmrid/models/params.hpp"

namespace wmrid {

struct FeasibilityOptions {
  double friction_coefficient = 0.6;  // mu, tire on floor (rubber on concrete: 0.6-0.8; conservative)
  double step_s = 0.01;               // evaluation grid over [0, duration]
  double dac_range_V = 10.0;          // the controllers' clamp
};

struct FeasibilityProblem {
  std::string kind;    // peak_current | continuous_current | rms_current | dac_range | wheel_slip
  std::string wheel;   // left | right
  double t_s = 0;      // first time it happens
  double value = 0;    // the worst value
  double limit = 0;
  double duration_s = 0;  // how long it lasts in total (0 for rms_current)
  std::string message;
};

struct FeasibilityReport {
  // index 0 left, 1 right
  double peak_current_A[2] = {0, 0}, peak_current_t_s[2] = {0, 0};
  double rms_current_A[2] = {0, 0};
  double peak_dac_V[2] = {0, 0};
  double peak_side_force_N[2] = {0, 0}, peak_side_force_t_s[2] = {0, 0};
  double static_vertical_load_N[2] = {0, 0};
  double peak_vertical_load_ratio[2] = {0, 0}, peak_vertical_load_ratio_t_s[2] = {0, 0};
  double peak_slip_ratio[2] = {0, 0};  // |traction| / (mu Q3)
  std::vector<FeasibilityProblem> problems;
  bool feasible() const { return problems.empty(); }
};

// Throws std::invalid_argument for invalid parameters or options.
FeasibilityReport CheckFeasibility(const RobotParams<double>& p, const Reference& reference,
                                   const FeasibilityOptions& options = {});

// Peak |feed-forward current| over both wheels along the trajectory (the §6.3 quantity).
double PeakFeedForwardCurrent(const RobotParams<double>& p, const Reference& reference, double step_s = 0.01);

// The trajectory with every duration scaled by `factor` (> 0) and the end speeds by 1 / factor.
Trajectory ScaleDuration(const Trajectory& trajectory, double factor);

struct StretchResult {
  double factor = 1;           // duration scale found
  double duration_s = 0;       // the new total duration
  double peak_current_A = 0;   // at the factor found
  double target_current_A = 0; // fraction x min continuous limit of the two drives
  int iterations = 0;
};
// The smallest duration factor whose peak feed-forward current is at most `fraction` of the
// continuous limit (bisection on the factor to 1e-5; the peak falls as the factor grows). Throws
// std::invalid_argument if even 100x the duration cannot meet it (the friction alone exceeds it).
StretchResult StretchToCurrentLimit(const RobotParams<double>& p, const Trajectory& trajectory,
                                    double fraction = 0.9, double step_s = 0.01);

}  // namespace wmrid
