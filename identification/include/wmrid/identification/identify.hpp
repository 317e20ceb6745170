// Identification of the inertial, tire-friction and load parameters from logged runs (issue 5,
// DESIGN.md §2-§4, §9): equation-error and output-error least squares over many runs with shared
// parameters, covariance, identifiability in named parameters, validation by simulation.
//
// Equation error (DESIGN.md §9). At each sample k of a run, from the quantized encoder angles:
//   wheel rates     w_k  = (theta_{k+1} - theta_{k-1}) / (2 T)
//   accelerations   a_k  = (theta_{k+1} - 2 theta_k + theta_{k-1}) / T^2,  likewise for the swing.
// The second difference is the triangular (hat) average of the true acceleration over
// [t_{k-1}, t_{k+1}], so it is matched against the same average of the input, the mean of the two
// currents held around the sample, (I_{k-1} + I_k) / 2, the current known from the DAC through the
// calibrated amplifier line I = clamp(g V + o) (or the read-back, by config). Residuals:
//   wheels  (I_{k-1} + I_k)/2 - InverseDynamics(p, (zeta_k, u_k), u_dot_k).current      [A]
//   swing   M33 zeta_ddot_k + (s_{k-1} + 10 s_k + s_{k+1}) / 12                           [N m]
// with s_j the load's equation without its inertia term (InverseDynamics' swing residual minus
// M33 zeta_ddot_j). The 1-10-1 weights (Numerov) average the right-hand side the way the second
// difference averages the left: without them the 10 Hz sampling of a 4.8 rad/s pendulum biases
// omega0^2 by -2 %. Wheel residuals are used only where every contact rolls faster than
// min_contact_speed_mps over the stencil (not at rest: stiction holds any current there).
//
// Errors in variables: the second difference of quantized angles carries its own noise into the
// regressor (the acceleration), which biases the inertias towards zero by var(noise)/var(signal):
// -4 % on the yaw inertia of a 20 s lane change at 10 Hz. The wheel accelerations are therefore
// taken over a span of s periods, (theta_{k+s} - 2 theta_k + theta_{k-s}) / (s T)^2, the hat
// average of theta_ddot over [t_{k-s}, t_{k+s}], and matched against the same hat average of
// the held current, sum_m w_m I_{k+m}, w_m = (s - |m + 1/2|) / s^2, m = -s .. s-1 (s = 1: the mean
// of the two held currents). The quantization noise falls as 1/s^2, its bias as 1/s^4. The state
// terms (friction, no-load current) take the wheel rates hat-averaged over the same window (s = 1:
// the central difference), an O((s T)^2) approximation; rates over one period would carry their
// quantization into the friction regressors (measured at 100 Hz, s = 30: yaw inertia 61 instead of
// 27.8 kg m^2).
// The swing keeps s = 1 (its signal is large against its quantization), its rate a five-point
// difference (the two-point one attenuates the pendulum's rate by 3.8 % at 10 Hz, which the pivot
// damping absorbed: +5.2 %, now +1.4 %). Its residual is Numerov's with the next term,
// J D2(zeta) - (f_{k-1} + 10 f_k + f_{k+1}) / 12 + (f_{k-2} - 4 f_{k-1} + 6 f_k - 4 f_{k+1} +
// f_{k+2}) / 240, f = J zeta_ddot from the load's equation. Least squares on it kept a bias of many
// spreads in the swing's parameters, measured over 20 seeds with the swing encoder changed in a copy
// of the datasets (first moment): 256 lines (CONCIC's) -0.084 %, 2560 lines -0.025 %, 25600 lines
// -0.023 % with the three-point Numerov residual; with the delta^4 term -0.062 % and -0.001 % (256,
// 25600 lines). The floor was the stencil's truncation at w T = 0.48 (for a harmonic swing
// 12 (2 - 2 cos wT) / ((wT)^2 (10 + 2 cos wT)) = 1 - 0.020 % in w^2); the rest is the quantization's
// errors in variables (the same quantized angles enter sin(zeta) and the second difference),
// falling with the square of the resolution. The instrumental variables (below) therefore take the
// swing rows' instruments from the model's swing (SimulatedSwing: driven by the reference, or at
// rest), free of the encoder: 256 lines -0.034 % over 20 seeds, -0.032 % over 50 (spread 0.011 %,
// sigma 0.053 %); the output error has neither bias.
// What remained was the encoder's floor: it reads half a count (0.51 mrad) below the angle on
// average, and the angle enters the load's gravity sin(zeta). Each run with a logged swing
// therefore has its own swing offset, logged less true angle (the encoder's zero as mounted, and
// that half count), estimated beside the shared parameters as a nuisance parameter (config
// swing_offset: per_run; none for the old model) and marginalized out of their covariance
// (detail::Marginal). It starts at the run's mean logged angle and stays within 0.2 rad of it.
// Over 50 seeds: first moment -0.004 % (was -0.032 %), pivot damping +0.2 % (+1.5 %), pendulum
// frequency -0.002 %; an encoder zero shifted by 0.05 rad changes no estimate (test
// SwingOffsetAbsorbsAShiftedEncoderZero; without the offsets it moves the first moment by many
// sigma). Reading the middle of each count instead removed the bias as well, but where the swing
// spans a few counts around a resting load it made the first moment confidently wrong (11.2 +-
// 0.35 kg m, truth 8) instead of not identifiable.
//
// Residual form of the wheels. The form, current - InverseDynamics(measured u_dot), regresses
// the current on the measured acceleration; under a floor disturbance d the acceleration contains
// M^-1 d at the same instant, so the fit is biased by -cov(d, u_dot)/var(u_dot) (measured: yaw
// inertia -3.3 %, 7 sigma; effective mass -0.4 %, 3 sigma, on the test runs). The acceleration
// form, measured wheel acceleration - ForwardDynamics(p, state_k, hat-averaged current), has the
// disturbance only in its residual and the exactly known current as regressor, so it carries
// neither that bias nor the errors-in-variables one. acceleration_form: false selects the current
// form (same stencils) for comparison.
//
// Closed loop: the current inside the stencil's window reacts to the disturbance of the same
// window (the controller corrects within a period), so current and residual are correlated and the
// least-squares fit leans towards larger inertias; measured over 100 seeds of the test runs (FF + PD
// with stiff gains): yaw inertia +2.4 % (0.7 of its spread; 95 % coverage 74 %), effective mass
// +0.05 %. It falls with the span (s = 1: +0.5 % without whitening, against +3 % at s = 3) while
// the noise grows; s = 3 is the default. The default therefore refines the least-squares estimate by
// instrumental variables (instruments: reference): the moment equations Z'r(x) = 0 are solved by
// chord steps (G = Z'J of the least-squares estimate), Z the Jacobian of the same whitened
// residuals computed along the logs' references (reference wheel motion, the --params model's
// currents for it, the model's swing driven by that motion: see the swing above), fixed at the
// least-squares estimate. The reference does not see the floor disturbance, so Z is uncorrelated
// with the residual; a run without reference columns instruments its wheel rows by themselves (least
// squares for it). Measured over the same 100 seeds: yaw inertia +0.02 %, coverage 83 %; the
// covariance is the instrumental sandwich G^-1 M G^-T, G = Z'J, M the HAC covariance of the scores
// z_k r_k (below). A straight line's reference excites no turning, so its runs carry no weight
// for the yaw inertia here (the shipped runs' yaw sigma grows from 0.33 to 0.44 kg m^2).
//
// Noise and covariance (so that the sigma mean something). A first pass weights the residuals by
// the noise propagated from the encoder quantization through the second difference (and the
// read-back noise when it is used). The residuals also carry the floor disturbance, a coloured
// process the first pass does not know, so the residuals of that pass are fitted, per run and
// channel, by an AR(p) model (Yule-Walker, Levinson-Durbin), and the second pass minimises the
// whitened innovations (the first samples of every contiguous stretch use the lower-order
// predictors). A low-order AR cannot whiten the stencils' moving average (2 s + 1 rows), and the
// channels of a row are correlated (one disturbance moves both wheels through the coupled mass
// matrix), so (J'J)^-1 is too small (measured: sigma / spread 0.55-0.61). The covariance is the
// sandwich
//   F^-1 M F^-1,  F = J'J (its inverse by detail::InverseFisher: for this one dense parameter
//                 block the matrix ceres::Covariance's SPARSE_QR gives, without its QR of the
//                 whole Jacobian, which took 1.65 s of a 1-hour log's 6.1 s),
// M = the covariance of the score (detail::ComputeInformation): per run the wheel score terms
// g_k = sum over both wheels of J_kc' r_kc of row k and their lagged products up to hac_lags rows
// with flat-top weights, plus the swing's with Bartlett weights; r the cluster-jackknife residuals
// (I - P_cc)^-1 r_c, which undo the part of the errors the estimate has fitted. The swing rows'
// part of M comes from the swing encoder's quantization through the residuals' linear map to the
// angles (swing_covariance: quantization, the default; SwingQuantizationMeat in
// equation_error.cpp), not from their scores, whose kernel estimate is dominated by lags 1-2 of a
// second difference of the quantization (Bartlett: sigma 3-4x the spread). Measured over 50 seeds
// (bench --seeds 50): sigma / spread 0.86-0.94 for the wheel-driven parameters (0.79-0.85 without
// the jackknife), 0.93-0.94 for the swing's, coverage of the 95 % intervals 88-96 % for all eight.
// The identifiability decisions use the same sandwich. ar_order 0 (no whitening) gives sigma / spread
// 0.84-1.09 but moves the shipped runs' yaw inertia to +14 %: the weighting changes how much the
// closed-loop correlation above weighs, so the default keeps AR(2).
//
// Identifiability also asks what the logs' references excite (where the logs have them): the
// information of the same problem with the reference's motion and the currents the model needs
// for it. A parameter that the reference leaves undetermined (relative std above
// max_relative_std) while the logged motion determines it 3 times better is excited only by the
// controller's corrections of the disturbance, and is reported not identifiable (measured:
// straight lines under PD give the yaw inertia +16 % with a relative std of 8.8 %).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "wmrid/datasets/params_io.hpp"
#include "wmrid/datasets/run_log.hpp"
#include "wmrid/identification/parameters.hpp"

namespace ceres {
class CostFunction;
}

namespace wmrid::id {

enum class Method { kEquationError, kOutputError };
enum class CurrentSource { kDac, kReadback };

struct SolverConfig {
  int max_iterations = 50;
  int threads = 2;
  double function_tolerance = 1e-10;
  double gradient_tolerance = 1e-12;
  double parameter_tolerance = 1e-10;
  std::string linear_solver = "dense_normal_cholesky";  // equation error: dense_qr | dense_normal_cholesky
};

// Output error with multiple shooting (output_error.hpp explains each field's role).
struct OutputErrorConfig {
  int segment_samples = 10;                // control periods per shooting segment
  int substeps = 1;                        // fixed RK4 steps per control period (4x in held segments)
  std::string linear_solver = "sparse_schur";  // sparse_schur | sparse_normal_cholesky | dense_qr | dense_schur
  std::string noise = "process";           // process: floor torque as process noise | measurement: quantization only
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
// (fail_is_error, on_failure: error) or warnings (on_failure: warn). The shipped runs give rms
// 0.83-1.11 and lag 1 within +-0.48, wheel fits near 99 % and swing fits 57-77 %. Read-back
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
  std::string robust_loss = "none";        // none | huber | cauchy (on whitened residuals)
  double robust_scale = 3.0;
  int ar_order = 2;                        // AR whitening pass (0: analytic noise levels only)
  int hac_lags = 12;                       // rows of the sandwich covariance's flat-top kernel (0: (J'J)^-1)
  // noise.swing_covariance: the swing rows' part of the equation error's sandwich from the swing
  // encoder's quantization ("quantization", the default: sigma 0.93-0.94 of the spread over 50
  // seeds, coverage 90-94 %; SwingQuantizationMeat in equation_error.cpp) or from their scores'
  // Bartlett kernel ("kernel": sigma 3.1-4.0x the spread, conservative).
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
  std::vector<double> wl, wr, al, ar;        // wheel rates [rad/s] and accelerations [rad/s^2]
  std::vector<double> zeta, u7, a7;          // swing angle, rate, acceleration
  std::vector<double> cur_l, cur_r;          // (I_{k-1} + I_k) / 2 [A]
  std::vector<std::uint8_t> wheel_ok, swing_ok;
  bool acceleration_form = true;
  double sigma_wheel_A[2] = {0, 0};          // analytic noise of one wheel residual (rad/s^2 or A)
  double sigma_swing_Nm = 0;                 // analytic noise of one swing residual
  double swing_step_rad = 0;                 // the swing encoder's quantization step
  int first_row = 2, end_row = 0;            // residual rows k in [first_row, end_row)
  int used_wheel = 0, used_swing = 0;
  // The motion the log's reference asks for (DESIGN.md §4 columns s_d .. u6_d), with the currents
  // the --params model needs for it: wheel rates, accelerations (same stencil) and hat-averaged
  // currents as above. Empty without reference columns. Used only to tell what the reference
  // excites from what only the controller's corrections do (see EstimateEquationError).
  std::vector<double> ref_wl, ref_wr, ref_al, ref_ar, ref_cur_l, ref_cur_r;
  bool has_reference() const { return !ref_wl.empty(); }
  std::size_t size() const { return wl.size(); }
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
};

// Joint equation-error estimate over all runs. Throws std::invalid_argument for a bad config and
// NoIdentifiable when no estimated parameter is determined by the data.
struct NotIdentifiable : std::runtime_error {
  using std::runtime_error::runtime_error;
};
FitResult EstimateEquationError(const std::vector<ConditionedRun>& runs, const RobotConfig& reference,
                                     const IdentifyConfig& config);

// Validation by simulation: the plant (models/plant.hpp) under the run's logged DAC commands from
// its logged initial state (wheel and swing angles at the first row, rates from the first
// difference), without floor disturbance, so
// the prediction is the model's alone. Fit per channel as MATLAB's `compare` computes it:
//   fit % = 100 (1 - ||y - y_hat|| / ||y - mean(y)||)
// on the wheel angles and the swing angle (NaN where a channel is absent or constant).
enum FitChannel { kFitWheelLeft = 0, kFitWheelRight = 1, kFitSwing = 2 };
inline constexpr const char* kFitChannelNames[3] = {"wheel_left_rad", "wheel_right_rad", "swing_rad"};
struct Simulation {
  std::vector<double> channel[3];  // simulated wheel left/right and swing angle at each log row
  double fit_percent[3] = {NAN, NAN, NAN};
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
