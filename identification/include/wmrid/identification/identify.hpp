// Identification of the inertial, tire-friction and load parameters from logged runs (DESIGN.md
// §2-§4, §9): equation-error and output-error least squares over many runs with shared
// parameters, covariance, identifiability in named parameters, validation by simulation.
//
// Equation error (DESIGN.md §9). At each sample k of a run, from the quantized encoder angles:
//   wheel rates     w_k  = (theta_{k+1} - theta_{k-1}) / (2 T)
//   accelerations   a_k  = (theta_{k+1} - 2 theta_k + theta_{k-1}) / T^2,  likewise for the swing.
// The second difference is the triangular (hat) average of the true acceleration over
// [t_{k-1}, t_{k+1}], so it is matched against the same average of the input, the mean of the two
// currents held around the sample, (I_{k-1} + I_k) / 2, the current known from the DAC through the
// calibrated amplifier line I = clamp(g V + o) (or the read-back, by config).
//
// Wheel residuals, acceleration form (the default): measured wheel acceleration -
// ForwardDynamics(p, state_k, hat-averaged current) [rad/s^2]. The floor disturbance then enters
// the residual only, and the exactly known current is the regressor, so neither the disturbance's
// correlation with the measured acceleration nor the acceleration's quantization noise biases the
// fit. acceleration_form: false selects the current form, current - InverseDynamics(p, state_k,
// measured acceleration) [A], with the same stencils. Wheel residuals are used only where every
// contact rolls faster than min_contact_speed_mps over the stencil (not at rest: stiction holds any
// current there).
//
// Span. The wheel accelerations are taken over a span of s periods (wheel_difference_span),
// (theta_{k+s} - 2 theta_k + theta_{k-s}) / (s T)^2, the hat average of theta_ddot over
// [t_{k-s}, t_{k+s}], matched against the same hat average of the held current, sum_m w_m I_{k+m},
// w_m = (s - |m + 1/2|) / s^2, m = -s .. s-1 (s = 1: the mean of the two held currents). The
// quantization noise of the acceleration falls as 1/s^2. The state terms (friction, no-load
// current) take the wheel rates hat-averaged over the same window, an O((s T)^2) approximation.
//
// Swing residual (s = 1; its signal is large against its quantization), Numerov's form with the
// next term of delta^2 = T^2 D^2 (1 + delta^2 / 12 - delta^4 / 240 + ...):
//   J zeta_ddot_k - (f_{k-1} + 10 f_k + f_{k+1}) / 12 + (f_{k-2} - 4 f_{k-1} + 6 f_k - 4 f_{k+1} + f_{k+2}) / 240
// [N m], f the load's equation without its inertia term, so that the right-hand side is averaged
// the way the second difference averages the left. The swing rate is a five-point difference (the
// two-point one attenuates the pendulum's rate by sin(w T) / (w T)). Each run with a logged swing
// has its own swing offset, logged less true angle (the encoder's zero as mounted, and the floor
// quantization's half count), estimated beside the shared parameters as a nuisance parameter
// (swing_offset: per_run; none: the logged angle is the angle) and marginalized out of their
// covariance (detail::Marginal). It starts at the run's mean logged angle and stays within 0.2 rad
// of it.
//
// Closed loop and instrumental variables. The current inside the stencil's window reacts to the
// disturbance of the same window (the controller corrects within a period), so current and
// residual are correlated and least squares leans towards larger inertias. The default therefore
// refines the least-squares estimate by instrumental variables (instruments: reference): the
// moment equations Z'r(x) = 0 are solved by chord steps (G = Z'J of the least-squares estimate), Z
// the Jacobian of the same whitened residuals computed along the logs' references (reference
// wheel motion, the --params model's currents for it, the model's swing driven by that motion,
// free of the swing encoder's quantization), fixed at the least-squares estimate. The reference
// does not see the floor disturbance, so Z is uncorrelated with the residual; a run without
// reference columns instruments its wheel rows by themselves (least squares for it). A straight
// line's reference excites no turning, so its runs carry no weight for the yaw inertia there.
//
// Noise and covariance. A first pass weights the residuals by the noise propagated from the
// encoder quantization through the second difference (and the read-back noise when it is used).
// The residuals also carry the floor disturbance, a coloured process, so the residuals of that
// pass are fitted, per run and channel, by an AR(p) model (ar_order; Yule-Walker,
// Levinson-Durbin), and the second pass minimises the whitened innovations (the first samples of
// every contiguous stretch use the lower-order predictors). A low-order AR cannot whiten the
// stencils' moving average (2 s + 1 rows), and the channels of a row are correlated (one
// disturbance moves both wheels through the coupled mass matrix), so (J'J)^-1 would be too small.
// The covariance is the sandwich
//   F^-1 M F^-1 (least squares; F = J'J, inverted by detail::InverseFisher)   or
//   G^-1 M G^-T (instrumental variables; G = Z'J),
// M the covariance of the score (detail::ComputeInformation): per run the wheel score terms
// g_k = sum over both wheels of J_kc' r_kc of row k (z_kc' r_kc with instruments) and their lagged
// products up to hac_lags rows with flat-top weights, r the cluster-jackknife residuals
// (I - P_cc)^-1 r_c, which undo the part of the errors the estimate has fitted. The swing rows'
// part of M comes from the swing encoder's quantization through the residuals' linear map to the
// angles (swing_covariance: quantization, the default; SwingQuantizationMeat), or from their
// scores' Bartlett kernel (kernel: conservative). The identifiability decisions use the same
// sandwich.
//
// Identifiability: while the information is singular or some parameter's relative std exceeds
// max_relative_std, the parameter that dominates the weakest direction is fixed at its --params
// value and the fit repeated. Where the logs have references, the information of the same problem
// with the reference's motion and the currents the model needs for it tells what the reference
// excites: a parameter that the reference leaves undetermined while the logged motion determines
// it 3 times better is excited only by the controller's corrections of the disturbance, and is
// reported not identifiable. A parameter the instruments leave undetermined is fixed likewise.
#pragma once

#include <ceres/types.h>
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "wmrid/datasets/params_io.hpp"
#include "wmrid/datasets/run_log.hpp"
#include "wmrid/identification/calibration_covariance.hpp"
#include "wmrid/identification/parameters.hpp"

namespace ceres {
class CostFunction;
}

namespace wmrid::id {

enum class Method { kEquationError, kOutputError };
enum class CurrentSource { kDac, kReadback };

// The config's choices, each an enum parsed in one place (config.cpp; the linear solvers by
// Ceres's own ceres::StringToLinearSolverType).
enum class RobustLoss { kNone, kHuber, kCauchy };
const char* RobustLossName(RobustLoss loss);  // "none", "huber", "cauchy": the config's spelling
enum class OutputNoise { kProcess, kMeasurement };

struct SolverConfig {
  int max_iterations = 50;
  int threads = 2;
  double function_tolerance = 1e-10;
  double gradient_tolerance = 1e-12;
  double parameter_tolerance = 1e-10;
  ceres::LinearSolverType linear_solver = ceres::DENSE_NORMAL_CHOLESKY;  // equation error: DENSE_QR or this
  // Equation-error least squares with DENSE_NORMAL_CHOLESKY, no robust loss and no instrumental
  // refinement: Levenberg-Marquardt on J'J and J'r accumulated per residual block across the
  // threads (true), or Ceres's solver (false).
  bool normal_equations = true;
};

// Output error with multiple shooting (output_error.hpp explains each field's role).
struct OutputErrorConfig {
  int segment_samples = 10;                // control periods per shooting segment
  int substeps = 1;                        // fixed RK4 steps per control period (4x in held segments)
  ceres::LinearSolverType linear_solver = ceres::SPARSE_SCHUR;  // or SPARSE_NORMAL_CHOLESKY, DENSE_QR, DENSE_SCHUR
  OutputNoise noise = OutputNoise::kProcess;  // process: floor torque as process noise | measurement: quantization only
  double disturbance_std_Nm = 0.01;        // process: start value of the estimated floor-torque std per wheel [N m]
  int disturbance_passes = 2;              // process: re-estimations of that std from the residuals (0: keep the start)
  int disturbance_pass_iterations = 1;     // process: solver iterations before each re-estimation
  double continuity_angle_std_rad = 1e-5;  // defect std beyond the modelled disturbance (measurement: all of it)
  double continuity_rate_std_radps = 1e-4;
};

// Instruments of the equation error's refinement: none (least squares only) or the Jacobian along
// the logs' references and the model's swing (runs without reference columns instrument their
// wheel rows themselves).
enum class Instruments { kNone, kReference };

// The verdict's thresholds (pipeline.hpp's Identify; config key adequacy). A fitted run whose
// whitened residuals have an rms above max_whitened_rms or a lag-1 autocorrelation beyond
// +-max_lag1_autocorrelation, or a validated run whose simulation fit falls below
// min_validation_fit_percent on a channel, fails the model adequacy gate: no usable result
// (fail_is_error, on_failure: error) or warnings (on_failure: warn). Read-back
// currents whose mean differs from the calibrated DAC line by more than max_readback_offset_A
// (and 5 of its sigma) are warned.
struct AdequacyConfig {
  double max_whitened_rms = 2.0;
  double max_lag1_autocorrelation = 0.6;
  double min_validation_fit_percent = 0.0;
  double max_readback_offset_A = 0.05;
  bool fail_is_error = true;
};

struct IdentifyConfig {
  std::vector<ParamSpec> parameters;
  Distribution distribution = Distribution::kScale;
  CurrentSource current = CurrentSource::kDac;
  RobustLoss robust_loss = RobustLoss::kNone;  // on whitened residuals
  double robust_scale = 3.0;
  int ar_order = 2;                        // AR whitening pass (0: analytic noise levels only)
  int hac_lags = 12;                       // rows of the sandwich covariance's flat-top kernel (0: (J'J)^-1)
  // noise.swing_covariance: the swing rows' part of the equation error's sandwich from the swing
  // encoder's quantization ("quantization", the default; SwingQuantizationMeat) or from their
  // scores' Bartlett kernel ("kernel": conservative).
  bool swing_quantization_covariance = true;
  // swing_offset: per_run (the default) estimates, for each run with a logged swing, a constant
  // offset of the logged swing angle from the pendulum's angle (the encoder's zero; and the floor
  // quantization, half a count low), as a nuisance parameter beside the shared ones | none: the
  // logged angle is taken as the angle.
  bool swing_offset = true;
  double min_contact_speed_mps = 0.01;
  double max_relative_std = 0.10;          // above: "not identifiable from these data"
  double weak_relative_std = 0.03;         // above: identified, but "weakly excited"
  int chunk_samples = 50;                  // samples per residual block (1 with a robust loss)
  int wheel_difference_span = 3;           // s: wheel accelerations over [k - s, k + s] (see above)
  bool acceleration_form = true;           // wheel residual in rad/s^2 from ForwardDynamics (see above)
  Instruments instruments = Instruments::kReference;  // closed-loop refinement (see above)
  // calibration_covariance: include (the default) adds the calibration's covariance, where the
  // request has one, to the estimates' (calibration_covariance.hpp) | ignore: the fit's alone.
  bool calibration_covariance = true;
  int instrument_iterations = 20;          // chord steps of the instrumental-variables refinement (at most)
  SolverConfig solver;
  OutputErrorConfig output_error;          // output_error.hpp
  AdequacyConfig adequacy;
};

// The default: the identifiable set of DESIGN.md §3 (datasets/concic3/identify.yaml says the same).
IdentifyConfig DefaultConfig();
// YAML/JSON through cv::FileStorage. Throws InputError naming the file and the dotted key.
IdentifyConfig ReadIdentifyConfig(const std::string& path);

// One run, conditioned for the equation error: all per-row vectors have the log's length;
// rates and accelerations are valid on rows 1 .. n-2.
struct ConditionedRun {
  std::string name;
  bool load = false;            // the load is on the robot (log metadata)
  bool swing = false;           // and its swing angle is logged
  double period_s = 0.1;
  // Wheel rates, hat-averaged over the stencil's window, and accelerations over the span.
  std::vector<double> wheel_rate_left_radps, wheel_rate_right_radps;
  std::vector<double> wheel_accel_left_radps2, wheel_accel_right_radps2;
  std::vector<double> swing_rad, swing_rate_radps, swing_accel_radps2;  // logged swing angle and its differences
  std::vector<double> current_left_A, current_right_A;                  // hat-averaged held current
  std::vector<std::uint8_t> wheel_ok, swing_ok;
  bool acceleration_form = true;
  // Analytic std of one wheel residual, left and right: rad/s^2 in the acceleration form, A in the
  // current form.
  double wheel_residual_std[2] = {0, 0};
  double swing_residual_std_Nm = 0;          // analytic std of one swing residual
  double swing_step_rad = 0;                 // the swing encoder's quantization step
  int first_row = 2, end_row = 0;            // residual rows k in [first_row, end_row)
  int used_wheel = 0, used_swing = 0;
  // The motion the log's reference asks for (DESIGN.md §4 columns s_d .. u6_d), with the currents
  // the --params model needs for it: wheel rates, accelerations (same stencil) and hat-averaged
  // currents as above. Empty without reference columns. Used only to tell what the reference
  // excites from what only the controller's corrections do (see EstimateEquationError).
  std::vector<double> reference_wheel_rate_left_radps, reference_wheel_rate_right_radps;
  std::vector<double> reference_wheel_accel_left_radps2, reference_wheel_accel_right_radps2;
  std::vector<double> reference_current_left_A, reference_current_right_A;
  bool has_reference() const { return !reference_wheel_rate_left_radps.empty(); }
  std::size_t size() const { return wheel_rate_left_radps.size(); }
};

// Validates the logs against the parameters (robot, control period, length) and conditions them.
// Throws InputError naming the log and the key or line.
std::vector<ConditionedRun> ConditionRuns(const std::vector<RunLog>& logs, const RobotConfig& reference,
                                          const IdentifyConfig& config);

// AR(p) noise of one channel: predictors of order 0..p and their innovation std.
struct ChannelNoise {
  std::vector<std::vector<double>> phi;   // phi[h] has h coefficients
  std::vector<double> sigma;              // sigma[h]
  int order() const { return static_cast<int>(sigma.size()) - 1; }
};
// Per run: left, right, swing.
struct RunNoise {
  ChannelNoise channel[3];
};
RunNoise AnalyticNoise(const ConditionedRun& run);
// Fits AR(order) to raw residuals (NaN where unused).
ChannelNoise FitArNoise(const std::vector<double>& raw, int order, double fallback_sigma);

// Raw (unwhitened) residuals of one run at parameters x: left, right [A], swing [N m]; NaN where
// the row is not used.
struct RawResiduals {
  std::vector<double> left, right, swing;
};
RawResiduals EvaluateRaw(const ParamTable& table, const std::vector<double>& x, const ConditionedRun& run,
                         double swing_offset_rad = 0.0);

// The residual block of rows [a, b) of `run` (the whitened residuals of all channels), for tests
// (ceres::GradientChecker) and benchmarks; with_swing_offset (and a logged swing): a second
// parameter block, the run's swing offset [rad]. The pointers must outlive the cost function.
ceres::CostFunction* MakeEquationErrorCost(const ParamTable* table, const ConditionedRun* run, const RunNoise* noise,
                                           int a, int b, bool with_swing_offset = false);

struct Estimate {
  std::string name;
  double value = 0, std = 0, nominal = 0;   // nominal: the --params value
  // Where the calibration's covariance is included (FitResult::calibration_names not empty):
  // std = hypot(std_fit, std_calibration), the fit's own part and the calibration's; else NaN.
  double std_fit = NAN, std_calibration = NAN;
  double truth = NAN;                       // filled by scoring code only
  bool estimated = false;                   // free or with a prior in the final fit
  bool identifiable = true;
  std::string note;
};

struct SolverReport {
  std::string method, linear_solver, termination;
  std::string estimator;  // equation error: "least squares" or the instrumental-variables refinement
  int iterations = 0, residuals = 0, parameters = 0, residual_blocks = 0;
  double initial_cost = 0, final_cost = 0, time_s = 0;
  bool usable = false;
};

// One estimator's result (EstimateEquationError, EstimateOutputError); pipeline.hpp's Identify
// wraps it with the per-run reports and the verdict.
struct FitResult {
  Method method = Method::kEquationError;
  CurrentSource current = CurrentSource::kDac;
  std::vector<Estimate> parameters;          // table entries
  std::vector<Estimate> base;                // the four base combinations + pendulum frequency
  std::vector<std::string> not_identifiable; // names
  std::vector<std::string> directions;       // the rank-deficient directions, in named parameters
  std::vector<std::string> warnings;
  std::vector<std::string> estimated_names;  // order of the covariance
  Eigen::MatrixXd covariance, correlation;
  Eigen::VectorXd singular_values;           // of the column-scaled Jacobian (relative units)
  RobotConfig identified;                    // complete parameter file
  ParamStd identified_std;                   // for the physical names estimated directly
  SolverReport solver;
  std::vector<RunNoise> noise;
  // Per run: the estimated swing offset (logged less true angle) [rad] and its std; NaN where none
  // was estimated (no swing logged, swing_offset: none, or the output error).
  std::vector<double> swing_offset_rad, swing_offset_std_rad;
  std::vector<RawResiduals> residuals;       // at the solution, per run
  std::vector<std::vector<double>> whitened[3];
  // The calibration's part (calibration_covariance.hpp), empty where it is not included:
  // covariance = covariance_fit + S Sigma_c S', S = calibration_sensitivity (estimated_names x
  // calibration_names, d estimate / d entry; a zero column for an entry that does not act: the
  // amplifier line with read-back currents, an entry the config estimates).
  std::vector<std::string> calibration_names;
  Eigen::MatrixXd calibration_sensitivity, covariance_fit, covariance_calibration;
};

// What the equation error needs to propagate the calibration: its covariance and the logs the
// runs were conditioned from (re-conditioned with each amplifier entry moved; they must outlive
// the call).
struct CalibrationInput {
  CalibrationCovariance covariance;
  const std::vector<RunLog>* logs = nullptr;
};

// Adds S Sigma_c S' to `fit` (covariance, correlation, the std of its parameters and base
// combinations, std_fit and std_calibration, identified_std), the base combinations' part by the
// delta method. `sensitivity` has a row per fit->estimated_names and a column per
// calibration.names. Throws std::invalid_argument when the sizes disagree.
void AddCalibrationCovariance(const Eigen::MatrixXd& sensitivity, const CalibrationCovariance& calibration,
                              const RobotConfig& reference, const IdentifyConfig& config, FitResult* fit);

// Joint equation-error estimate over all runs. Throws std::invalid_argument for a bad config and
// NoIdentifiable when no estimated parameter is determined by the data.
struct NotIdentifiable : std::runtime_error {
  using std::runtime_error::runtime_error;
};
FitResult EstimateEquationError(const std::vector<ConditionedRun>& runs, const RobotConfig& reference,
                                     const IdentifyConfig& config);
// The same with the calibration's covariance included (calibration_covariance.hpp): the
// sensitivity of the final estimate to each calibration entry by central differences at +-sigma,
// each one Newton step of the final estimator's moment equations from the estimate, then
// AddCalibrationCovariance. `calibration.logs` are the logs `runs` were conditioned from, in order.
FitResult EstimateEquationError(const std::vector<ConditionedRun>& runs, const RobotConfig& reference,
                                const IdentifyConfig& config, const CalibrationInput& calibration);

// Validation by simulation: the plant (models/plant.hpp) under the run's logged DAC commands, or,
// in a log without DAC columns (current-only logs, hand-driven robots), under its logged currents
// (each row's current held for one period, as the plant's amplifier holds it), from its logged
// initial state (wheel and swing angles at the first row, rates from the first difference),
// without floor disturbance, so the prediction is the model's alone. Fit per channel as MATLAB's `compare` computes it:
//   fit % = 100 (1 - ||y - y_hat|| / ||y - mean(y)||)
// on the wheel angles and the swing angle (NaN where a channel is absent or constant).
enum FitChannel { kFitWheelLeft = 0, kFitWheelRight = 1, kFitSwing = 2 };
inline constexpr const char* kFitChannelNames[3] = {"wheel_left_rad", "wheel_right_rad", "swing_rad"};
struct Simulation {
  std::vector<double> channel[3];  // simulated wheel left/right and swing angle at each log row
  double fit_percent[3] = {NAN, NAN, NAN};
  bool driven_by_currents = false;  // the logged currents drove it (the log has no DAC columns)
};
double FitPercent(const std::vector<double>& measured, const std::vector<double>& simulated);
// swing_offset_rad: the run's swing offset (logged less true angle): the simulation starts from
// the logged angle less it and the simulated swing channel is the simulated angle plus it, as logged.
Simulation SimulateLoggedInput(const RunLog& log, const RobotConfig& params, double swing_offset_rad = 0.0);

// Sample autocorrelation of a residual series at lags 0..max_lag (NaN entries break the products;
// r[0] = 1). With white residuals about 95 % of r[1..] lie within +-1.96 / sqrt(n).
std::vector<double> Autocorrelation(const std::vector<double>& residual, int max_lag, int* used = nullptr);

// Output error with multiple shooting: output_error.hpp.

}  // namespace wmrid::id
