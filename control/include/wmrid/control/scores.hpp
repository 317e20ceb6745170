// Tracking scores from a run log alone (thesis §8.3, Tables 8.1-8.4; DESIGN.md §7 vocabulary).
//
// Dead reckoning from the logged encoder angles, as the thesis reconstructed its paths (§8.3.1):
//   s = r (theta_L + theta_R) / 2,   psi = r (theta_R - theta_L) / (2 b),
// speeds by first differences at the log's period. The desired speeds are taken as the same
// first difference of the desired s and psi columns, so that both sides are means over the same
// period (an instantaneous desired speed against a backward difference would show a lag of
// u_dot T / 2 as an error: 8 mm/s at SL_2's peak acceleration, more than CT's real error).
// Errors are desired - actual. rms and max (of |e|) run over every row (speeds from the second);
// ss is |e| at the last row, i.e. after the settling time the run continued for (§7.3.1).
#pragma once

#include <string>
#include <vector>

#include "wmrid/control/reference.hpp"
#include "wmrid/datasets/run_log.hpp"

namespace wmrid {

struct ErrorIndex {
  double rms = 0;
  double max = 0;
  double ss = 0;
};

// RMS and max of |e[first..]| and the steady-state |e.back()| (all 0 when e has no row from first on).
ErrorIndex ErrorIndexOf(const std::vector<double>& e, std::size_t first);

struct TrackingIndices {
  ErrorIndex path_length_m, forward_speed_mps, heading_rad, yaw_rate_radps;
};

struct DeadReckoning {
  std::vector<double> s_m, psi_rad, u1_mps, u6_radps;  // u by first difference, 0 at the first row
};
DeadReckoning DeadReckon(const RunLog& log, double wheel_radius_m, double half_track_m);

// What a run did, by the same dead reckoning, for any log (a hand-driven one has no desired
// trajectory to score against): duration, distance travelled (sum of |delta s|), net path and
// heading change, peak |u1| and |u6|.
struct MotionSummary {
  double duration_s = 0, distance_m = 0, net_path_m = 0, heading_change_rad = 0;
  double peak_speed_mps = 0, peak_yaw_rate_radps = 0;
};
MotionSummary SummarizeMotion(const RunLog& log, double wheel_radius_m, double half_track_m);

// Scores against the log's desired columns, or, when the log has none, against `reference`
// evaluated at the log's times. Throws std::invalid_argument when neither is available or the
// geometry is not positive.
TrackingIndices ScoreRun(const RunLog& log, double wheel_radius_m, double half_track_m,
                         const Reference* reference = nullptr);

// The geometry a run log records for dead reckoning (metadata wheel_radius_m, half_track_m,
// written by `wmrid run`); false if either is absent or not a positive number.
bool LogGeometry(const RunLog& log, double* wheel_radius_m, double* half_track_m);

// The layout of Tables 8.1-8.4: one row per trajectory parameter, columns RMS, maximum, steady state.
std::string FormatIndicesTable(const TrackingIndices& indices, const std::string& title);

}  // namespace wmrid
