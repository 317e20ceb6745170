// Output-error estimation with multiple shooting (DESIGN.md §2, §9), the floor
// disturbance treated as process noise.
//
// Each run is cut into shooting segments of up to K = output_error.segment_samples control periods.
// Segment j starts at row a_j with its own free initial state
//   s_j = (theta_L, theta_R, zeta, u1, u6, u7)
// and is simulated period by period under the logged input, the held amplifier current of each
// period (I_k = clamp(g V_k + o) from the calibrated line, or the logged read-back, by config),
// with output_error.substeps RK4 steps per period (models/integrators.hpp, ForwardDynamics).
// Raw residuals of segment j (one Ceres block over the shared parameters x, s_j and s_{j+1}), in
// time order:
//   measured rows  theta_sim(t_k) - (theta_meas_k + q/2) per wheel, likewise the swing (count q_s),
//                  rows a_j .. a_j+K-1
//   defects        x_sim(t_{a_j+K}) - s_{j+1}: the angles, the wheel rates (u1 -+ b u6)/r and u7
// (the encoder floors to whole counts, so the mid-count is theta_meas + q/2). The last segment of a
// stretch measures its end row as well and has no defects.
//
// Weights (output_error.noise: process, the default). The residual vector r_j is weighted by its
// covariance, W r_j with W = L^-1, C_j = L L' (Cholesky, in the time order above):
//   C_j = D + sigma_d^2 G Q0 G'
// D: the quantization q^2/12 on the measured rows; continuity_angle_std_rad^2 and
// continuity_rate_std_radps^2 on the defects (what the model misses beyond the disturbance, e.g.
// the integration error). G: the sensitivity of r_j to the floor torque of each wheel in each
// period, the model's linearisation along the simulated segment (Jets through IntegrateHeld and
// DriveInput's disturbance torques), at the start and again at each re-estimation. Q0: the torque's
// Gauss-Markov correlation, phi^|k - l| with phi = exp(-T / tau), tau the correlation time of the
// --params file (disturbance.correlation_time_s), the torque held over each period as the plant
// holds it (SegmentCovarianceMatchesMonteCarlo checks sigma_d^2 G Q0 G' against the plant's draws).
// Why: the floor torque is process noise, and the controllers react to it, so the logged input
// correlates with the disturbance accumulated in the residual. Weighted by the measurement noise
// alone (noise: measurement, the former method, with hard-ish continuity 1e-4 rad, 5e-3 rad/s) the
// fit is an output-error fit of a closed-loop system, which is biased (Ljung, System
// Identification, 2nd ed. 1999, ch. 13, identification in closed loop). With C_j, the whitened residuals are the innovations of the
// segment's measurements given the earlier ones: for a noise linear in the disturbance that is the
// exact Gaussian likelihood of the segment given s_j also in closed loop (each factor conditions on
// the past, which fixes the past inputs), and the fit is a weak-constraint smoother (states at the
// segment boundaries, the disturbance within a segment marginalised) rather than an output error.
// Left out: the torque's correlation across a segment boundary (phi = 0.135 at 10 Hz and 0.05 s).
//
// Disturbance level. sigma_d is not known (nominal.yaml says 0). It starts at disturbance_std_Nm;
// after disturbance_pass_iterations solver iterations it is re-estimated from the residuals of the
// moving segments (the held ones do not see it): the sigma_d at which sum_j r_j' C_j^-1 r_j equals
// their degrees of freedom (residuals minus free state components), with G re-linearised at that
// solution; disturbance_passes times, then the last solve runs to convergence. The sequence is in
// the warnings.
//
// Which rows: a period is "moving" when both wheels roll faster than min_contact_speed_mps (from
// encoder first differences) over it and its two neighbours; moving stretches are cut into
// segments (the smooth friction is stiff near rest, so standing-still stretches are skipped). With
// a logged swing, stretches where neither encoder changes are "held" segments: the vehicle is at
// rest (stiction, as the plant holds it: the floor torque moves nothing, G = 0) and only the load
// swings, SwingAcceleration(p, m, 0, 0); their wheel states are constant and only the swing is
// measured. They take 4 x substeps RK4 steps (cheap: the swing equation alone): a long swing
// release determines the pendulum frequency to 1e-5, which needs the RK4 phase error well below
// that. Moving segments take 1 step per period: the input is held over the period and the motion
// smooth, so more steps do not change the estimates.
// A stretch's tail shorter than 3 periods joins the segment before it (a stretch shorter than 3
// periods is dropped).
//
// Unknowns: x (the named-parameter table of the equation error, its bounds and priors) and one
// state block per segment (the unused components, zeta and u7 without a load, the wheel states of
// a held segment, are held constant by a SubsetManifold). The cost's Jacobians are forward-mode
// Jets of 16 columns per pass over (x, s_j) (one pass for the default 7 parameters), the next
// state's analytic. The Jacobian is block sparse (segment blocks + the shared x); the Schur
// solvers eliminate an independent set of segment states. Linear solver: output_error.linear_solver,
// sparse_schur by default. The Jacobians (the simulation in Jets) take nearly all of a solve, so
// the sparse solvers take about the same time and dense_qr, which ignores the sparsity, is far
// slower on more than a few runs.
//
// Covariance of x: ceres::Covariance (SPARSE_QR, SuiteSparse) of the whole problem, which
// marginalises the segment states, scaled by the reduced chi-square 2 cost / (m - n) when it
// exceeds 1. The identifiability loop of the equation error is not run here; AssembleEstimates
// still flags large relative sigma.
#pragma once

#include <Eigen/Core>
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
  std::vector<double> current_left_A, current_right_A;  // held current of period k
  std::vector<double> wheel_left_rad, wheel_right_rad, swing_rad;  // encoder angles at mid-count
  double sigma_wheel_rad = 0, sigma_swing_rad = 0;
};
// swing_offset_rad: the run's swing offset (FitResult::swing_offset_rad of the equation error:
// logged less true angle, the floor's half count included), subtracted from the logged swing; NaN:
// the logged swing at mid-count, as the wheels.
ShootingRun MakeShootingRun(const RunLog& log, const RobotConfig& reference, const IdentifyConfig& config,
                            double swing_offset_rad = NAN);

// Initial segment state from the log (angles, rates by central differences) with `p`'s geometry.
Eigen::Matrix<double, 6, 1> InitialSegmentState(const ShootingRun& run, const ShootingSegment& seg,
                                                const RobotParams<double>& p);

// The covariance of one segment's raw residuals (measured rows, then the defects) at parameters x
// and initial state s0 for a floor-torque std per wheel and its correlation time (see above).
Eigen::MatrixXd SegmentResidualCovariance(const ParamTable& table, const double* x, const ShootingRun& run,
                                          const ShootingSegment& seg, const double* s0, const OutputErrorConfig& config,
                                          double disturbance_std_Nm, double correlation_time_s);

// The residual block of one segment: parameter blocks x (table->num_estimated()), s_j (6) and,
// with seg.has_next, s_{j+1} (6); residuals W * raw with W = `whitening` (the inverse Cholesky
// factor of SegmentResidualCovariance, lower triangular), or without it the measurement-noise
// weights. Pointers must outlive the cost function.
ceres::CostFunction* MakeOutputErrorCost(const ParamTable* table, const ShootingRun* run, const ShootingSegment* seg,
                                         const OutputErrorConfig* config, const Eigen::MatrixXd* whitening = nullptr);

// Joint output-error estimate over the logs. Starts from `start` (an equation-error result; its
// dropped, not-identifiable parameters stay fixed at their values, and its swing offsets are
// taken as known: their std, a few microradians, is left out) or from the config/--params.
// result.solver reports the solves (time_s = Ceres' total time summed over them, iterations, the
// first initial and the last final cost); result.residuals holds per run and row the angle
// residuals simulated - measured [rad] (left, right, swing; NaN where no segment measures the row)
// and result.whitened the segments' innovations in the same layout; the warnings say the segments,
// the estimated disturbance std and where the time went. Throws std::invalid_argument for a bad
// output_error config, InputError for bad logs (ConditionRuns' checks), NotIdentifiable without a
// usable segment, with a failed solve, a rank-deficient covariance or a parameter file outside
// the schema domains.
FitResult EstimateOutputError(const std::vector<RunLog>& logs, const RobotConfig& reference,
                                   const IdentifyConfig& config, const FitResult* start = nullptr);

}  // namespace wmrid::id
