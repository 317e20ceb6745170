// Output-error estimation with multiple shooting (issue 5, DESIGN.md §2, §9).
//
// Each run is cut into shooting segments of up to K = output_error.segment_samples control periods.
// Segment j starts at row a_j with its own free initial state
//   s_j = (theta_L, theta_R, zeta, u1, u6, u7)
// and is simulated period by period under the logged input, the held amplifier current of each
// period (I_k = clamp(g V_k + o) from the calibrated line, or the logged read-back, by config),
// with output_error.substeps RK4 steps per period (models/integrators.hpp, ForwardDynamics).
// Residuals of segment j (one Ceres block over the shared parameters x, s_j and s_{j+1}):
//   encoder angles  (theta_sim(t_k) - theta_meas_k - q/2) / (q / sqrt 12)     rows a_j .. a_j+K-1
//   swing angle     likewise with the swing encoder's count q_s
//   continuity      (x_sim(t_{a_j+K}) - s_{j+1}) / sigma: angles by continuity_angle_std_rad,
//                   wheel rates (u1 -+ b u6)/r and u7 by continuity_rate_std_radps
// (the encoder floors to whole counts, so the mid-count is theta_meas + q/2). The last segment of a
// stretch measures its end row as well and has no continuity residuals.
//
// Which rows: a period is "moving" when both wheels roll faster than min_contact_speed_mps (from
// encoder first differences) over it and its two neighbours; moving stretches are cut into
// segments (the smooth friction is stiff near rest, so standing-still stretches are skipped). With
// a logged swing, stretches where neither encoder changes are "held" segments: the vehicle is at
// rest (stiction, as the plant holds it) and only the load swings, SwingAcceleration(p, m, 0, 0);
// their wheel states are constant and only the swing is measured. A stretch's tail shorter than 3
// periods joins the segment before it (a stretch shorter than 3 periods is dropped).
//
// Unknowns: x (the named-parameter table of the equation error, its bounds and priors) and one
// state block per segment (the unused components, zeta and u7 without a load, the wheel states of
// a held segment, are held constant by a SubsetManifold). The Jacobian is block sparse (segment
// blocks + the shared x), the Schur complement eliminates the segment states: SPARSE_SCHUR through
// SuiteSparse by default (output_error.linear_solver).
//
// Covariance of x: ceres::Covariance (SPARSE_QR, SuiteSparse) of the whole problem, which
// marginalises the segment states, scaled by the reduced chi-square 2 cost / (m - n) when it
// exceeds 1: the floor disturbance is not modelled, so the angle residuals carry more than the
// quantization (the factor is reported in the warnings). The identifiability loop of the
// equation error is not run here; AssembleEstimates still flags large relative σ.
#pragma once

#include <vector>

#include "wmrid/datasets/params_io.hpp"
#include "wmrid/datasets/run_log.hpp"
#include "wmrid/identification/identify.hpp"

namespace ceres {
class CostFunction;
}

namespace wmrid::id {

// One shooting segment: periods [first_row, first_row + periods) of log `run`.
struct ShootingSegment {
  int run = 0;
  int first_row = 0;
  int periods = 0;
  bool held = false;       // vehicle at rest, only the load swings
  bool has_next = false;   // the next segment starts at first_row + periods (continuity residuals)
};

// The segments of the logs (see above). Rows with K = config.output_error.segment_samples.
std::vector<ShootingSegment> MakeSegments(const std::vector<RunLog>& logs, const RobotConfig& reference,
                                          const IdentifyConfig& config);

// Per-log inputs and measurements as the output error uses them.
struct ShootingRun {
  bool load = false, swing = false;
  double period_s = 0.1;
  std::vector<double> cur_l, cur_r;           // held current of period k [A]
  std::vector<double> wl, wr, zeta;           // encoder angles at mid-count [rad]
  double sigma_wheel_rad = 0, sigma_swing_rad = 0;
};
ShootingRun MakeShootingRun(const RunLog& log, const RobotConfig& reference, const IdentifyConfig& config);

// Initial segment state from the log (angles, rates by central differences) with `p`'s geometry.
Eigen::Matrix<double, 6, 1> InitialSegmentState(const ShootingRun& run, const ShootingSegment& seg,
                                                const RobotParams<double>& p);

// The residual block of one segment: parameter blocks x (table->num_estimated()), s_j (6) and,
// with seg.has_next, s_{j+1} (6). Pointers must outlive the cost function.
ceres::CostFunction* MakeOutputErrorCost(const ParamTable* table, const ShootingRun* run, const ShootingSegment* seg,
                                         const OutputErrorConfig* config);

// Joint output-error estimate over the logs. Starts from `start` (an equation-error result; its
// dropped, not-identifiable parameters stay fixed at their values) or from the config/--params.
// result.solver reports the solve alone (time_s = Ceres' total time, iterations, costs, solver).
// Throws InputError for bad logs (ConditionRuns' checks), NotIdentifiable without a usable segment
// or with a failed solve or a rank-deficient covariance.
IdentifyResult EstimateOutputError(const std::vector<RunLog>& logs, const RobotConfig& reference,
                                   const IdentifyConfig& config, const IdentifyResult* start = nullptr);

}  // namespace wmrid::id
