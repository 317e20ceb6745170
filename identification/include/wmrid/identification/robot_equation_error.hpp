// Equation-error identification of the base parameters of any robot description, over the generic
// model (models/robot/assembly.hpp), in the acceleration form: at every row k and independent speed j
//
//   r_kj = a_kj - [ Nbar_k^-1 gbar_k ]_j,   Nbar_k = sum_m w_km N(q_m, u_m),   gbar_k = sum_m w_km g(q_m, u_m, I_m),
//
// N the projected mass matrix with the wheel loads' dependence on the accelerations folded in
// (C'(M - Phi dQ3/dU_dot)C), g the generalised force of motors, Coriolis and centrifugal terms,
// gravity and friction at zero acceleration (so that N u_dot = g is the forward dynamics,
// ForwardFromEval), over "intervals" m (a configuration, speeds and held currents) weighted by w_km,
// and a_k the measured acceleration. theta(beta) is the description with the base parameters beta
// (DescriptionFromBase); the motors' K_t and no-load curves are held at the description.
//
// Why the acceleration form: a noisy measured acceleration inside the regressor (the force form
// need(u_dot) - motor) biases every inertia towards zero by var(noise) / var(u_dot) (errors in
// variables). Here the measured acceleration is the residual's left side, and the regressor is the
// current, known without error; only the speeds inside N and g carry measurement noise, through the
// friction and Coriolis terms.
//
// Two uses: a sample (q, u, u_dot, current) is one row with one interval of weight 1
// (IdentifyRobotEquationError), and a 10 Hz log conditioned by robot_identify.hpp gives rows whose
// intervals are the control periods of the difference stencil with its hat weights.
//
// Noise and covariance (EstimateRobotRows): a first pass with each channel scaled by its rms
// residual; an AR(ar_order) model fitted to that pass's residuals per run and channel
// (FitArNoise, identify.hpp); the second pass minimises the whitened innovations (the first rows of a
// contiguous stretch use the lower-order predictors). The covariance is the sandwich
// F^-1 M F^-1, F = J'J of the whitened residuals, M the covariance of the per-row scores
// g_k = sum_j J_kj' e_kj with their lagged products up to hac_lags rows within a run, flat-top
// weights (1 up to hac_lags / 2, then falling linearly to 0), so that the moving average of the
// difference stencil, which a low-order AR leaves, is counted.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "wmrid/identification/base_parameters.hpp"
#include "wmrid/identification/identify.hpp"
#include "wmrid/models/robot/assembly.hpp"

namespace wmrid::id {

// One interval of the rows' stencils: configuration, speeds and held currents.
struct RobotInterval {
  robot::Configuration<double> q;
  robot::Vec4<double> u = robot::Vec4<double>::Zero();
  robot::MotorVec<double> current_A = robot::MotorVec<double>::Zero();
};

// One residual row: the measured acceleration of every independent speed and the intervals whose
// weighted model it is matched against.
struct RobotRow {
  robot::Vec4<double> accel = robot::Vec4<double>::Zero();
  std::vector<std::pair<int, double>> intervals;  // (index into RobotRowProblem::intervals, weight)
  int run = 0;                                    // rows of one run are consecutive
  int position = 0;                               // sample index in its run (consecutive: contiguous)
};

struct RobotRowProblem {
  std::vector<RobotInterval> intervals;
  std::vector<RobotRow> rows;
  int runs = 1;
};

struct RobotRowOptions {
  int rows_per_block = 50;       // rows per residual block (one model assembly each)
  int max_iterations = 50;
  int ar_order = 2;              // 0: per-channel scaling only
  int hac_lags = 12;             // 0: (J'J)^-1
  int threads = 2;
  std::vector<bool> fixed;       // per base parameter: held at its start (empty: see `held` below)
};

struct RobotRowResult {
  std::vector<double> value, std;     // per base parameter
  std::vector<bool> held;             // held: massless wheels' combinations and options.fixed
  Eigen::MatrixXd covariance;         // base x base (zero rows and columns where held)
  bool usable = false;                // Ceres Summary::IsSolutionUsable of the final pass
  int iterations = 0;
  double time_s = 0;
  // Per run and speed channel: the AR noise and the residuals at the solution (raw in the channel's
  // unit, whitened dimensionless), in row order (NaN where the row has no residual).
  std::vector<std::array<ChannelNoise, 4>> noise;
  std::vector<std::array<std::vector<double>, 4>> raw, whitened;
  std::vector<double> rms_residual;   // per channel over all rows [m/s^2 or rad/s^2]
  double condition = 0;               // of the column-scaled information of the free parameters
};

// The estimate over rows (see the header). `base` and `ref` give beta's meaning and start; speeds
// j < ref's n get rows. Throws std::invalid_argument for an empty problem or nothing to estimate.
RobotRowResult EstimateRobotRows(const BaseParameterResult& base, const robot::RobotDescription<double>& ref,
                                 const RobotRowProblem& problem, const RobotRowOptions& options);

// Samples at points in time (a simulator's states), for the sample form below.
struct RobotSample {
  robot::Configuration<double> q;
  robot::Vec4<double> u = robot::Vec4<double>::Zero();      // independent speeds
  robot::Vec4<double> u_dot = robot::Vec4<double>::Zero();
  robot::MotorVec<double> current_A = robot::MotorVec<double>::Zero();
};

struct RobotEquationErrorRequest {
  BaseParameterRequest base;          // the reference description (start values, held parameters)
  std::vector<RobotSample> samples;   // one run, in time order
  int samples_per_block = 100;        // samples per residual block (one model assembly each)
  int max_iterations = 50;
  int ar_order = 2;
  int hac_lags = 12;
};

struct RobotEquationErrorResult {
  BaseParameterResult base;           // the base parameters estimated (names, combinations)
  std::vector<double> value, std;     // per base parameter
  std::vector<bool> held;             // held at the description: a combination of massless wheels'
                                      // parameters (the model leaves massless wheels out)
  bool usable = false;                // Ceres Summary::IsSolutionUsable
  int iterations = 0;
  double rms_residual = 0;            // over all rows and speeds [m/s^2 or rad/s^2]
};

// Each sample is a row of one interval (q, u, current) of weight 1 matched against u_dot. Throws
// std::invalid_argument for a description the model cannot assemble or no samples.
RobotEquationErrorResult IdentifyRobotEquationError(const RobotEquationErrorRequest& request);

}  // namespace wmrid::id
