// Identification of any described robot from its run logs (datasets/robot_log.hpp) as one library
// call: IdentifyRobot(request) -> result, the generic counterpart of pipeline.hpp's Identify.
//
// Stages: ConditionRobotRuns -> EstimateRobotRows (robot_equation_error.hpp: two passes, AR
// whitening, sandwich covariance) -> CheckRobotEstimates (identifiability, adequacy) ->
// ValidateRobotRun (hold-out runs) -> the identified description.
//
// Conditioning (10 Hz logs, the held-input discretisation of DESIGN.md §9 carried to any robot).
// The amplifier current of row m is held over the control period [t_m, t_m+1) ("interval" m).
// The interval's mean encoder rates, (theta_{m+1} - theta_m) / T for every driven wheel and steer
// angle (and the swing), are the measured rates y_m = A(q_m) u_m of the interval's mean
// independent speeds u_m, A the non-holonomic rates' partials (models/robot/assembly.hpp: wheel
// rate h . v / r, steer rate -u6 + a . v / d) at the interval's mean steer angles q_m; u_m is the
// least-squares solution (every speed must be determined by the encoders: a skid steer's lateral
// speed is not, and its logs are refused with exit 3 saying so). Row k takes the window of the
// 2 s intervals k - s .. k + s - 1 (s = difference_span); the hat average of u_dot over
// [t_{k-s}, t_{k+s}] is exactly (mean of u over [t_k, t_{k+s}] - mean over [t_{k-s}, t_k]) / (s T),
// matched against the same hat weights w_m = (s - |m - k + 1/2|) / s^2 over the intervals' model
// terms (robot_equation_error.hpp), each evaluated at its own interval's speeds and held current.
// Rows whose window has a wheel rolling slower than min_contact_speed_mps are left out (the
// smoothed friction signs and the no-load current's blend around zero speed), and so are rows
// whose window has a steer motor reversing (skip_steer_reversals): its no-load current changes sign
// inside an interval, where the interval's mean rate does not give the mean no-load current.
//
// Discretisation correction (discretisation_correction, on by default). The stencil's averages of
// the nonlinear terms (speed products, the no-load curves, the steer-dependent rate maps) are
// evaluated at interval means, which leaves a bias of the order of the noise's sigma on 30 s runs
// (the tricycle's yaw inertia +0.07 %, about 1.6 sigma, over 50 seed sets). It is estimated by the
// same estimator on the logs simulated under the estimate (each run's logged currents held over its
// periods from its logged first angles, read through the encoders), started at the estimate:
// beta_c = beta - (beta_sim - beta). The sigma is the fit's (beta_sim follows beta one to one).
//
// Currents: the logged current_<motor>_A columns (the amplifier's output), with the motors' K_t and
// no-load curves held at the description (the calibration's: `wmrid calibrate all --robot`, put on
// the description by id::ApplyCalibration).
//
// The calibration's covariance Sigma_c (calibration_covariance.hpp) is propagated as CONCIC III's
// pipeline does: Cov = Cov_fit + S Sigma_c S', S = d beta / d c by central differences at
// c +- sigma_c of each entry, each a single solver iteration of the estimator from the estimate
// (noise model re-estimated, a second-order effect) under the description with that entry moved.
// The amplifier lines are not used (the currents are the logged read-back), so their entries have
// no sensitivity and are skipped; the discretisation correction's sensitivity to c is neglected.
//
// Verdict (NoResult, exit 3 at the command line): the solver's result not usable; the information
// of the free parameters singular; an estimate's relative sigma above max_relative_std (not
// determined by these logs: the message names it and says how to hold it, status: fixed in
// --config); a fitted run's whitened residuals with an rms above adequacy.max_whitened_rms or a
// lag-1 autocorrelation beyond +-adequacy.max_lag1_autocorrelation (or warnings of kind
// residual_not_white when adequacy.fail_is_error is false); a hold-out run's simulation fit below
// adequacy.min_validation_fit_percent. Warnings (pipeline.hpp's kinds): weakly_excited above
// weak_relative_std.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "wmrid/datasets/robot_description.hpp"
#include "wmrid/datasets/robot_log.hpp"
#include "wmrid/identification/identify.hpp"
#include "wmrid/identification/pipeline.hpp"
#include "wmrid/identification/robot_config.hpp"
#include "wmrid/identification/robot_equation_error.hpp"

namespace wmrid::id {

struct RobotIdentifySettings {
  int difference_span = 3;              // s (see the header)
  double min_contact_speed_mps = 0.02;  // rows with a slower wheel in their window are left out
  bool skip_steer_reversals = true;     // rows whose window has a steer motor reversing are left out
  bool discretisation_correction = true;  // see the header
  int ar_order = 2;
  int hac_lags = 12;
  int max_iterations = 50;
  int threads = 2;
  int rows_per_block = 50;
  double max_relative_std = 0.10;       // above: not determined (NoResult)
  double weak_relative_std = 0.03;      // above: warning weakly_excited
  AdequacyConfig adequacy;              // identify.hpp's thresholds
};

// The config a user gives (--config): the derived one with some estimated parameters held at the
// description (status: fixed) and the settings. `source` names the file in messages.
struct RobotIdentifyOptions {
  RobotIdentifyConfig config;           // DeriveIdentifyConfig of the description
  std::vector<std::string> fixed;       // estimated names held at the description
  RobotIdentifySettings settings;
  std::string source = "default config";
};

// Reads a config file in the layout of `wmrid identify --print-config --robot` (parameters: a list
// of {name, status: free | fixed}; optional difference_span, min_contact_speed_mps, ar_order,
// hac_lags, discretisation_correction: simulation | none, identifiability.{max_relative_std,
// weak_relative_std}, adequacy.{max_whitened_rms,
// max_lag1_autocorrelation, min_validation_fit_percent, on_failure: error | warn}). InputError
// naming the file and the key for a name that is not a parameter of the description (e.g.
// parameters[2].name), a bad status or value, an unknown key.
RobotIdentifyOptions ReadRobotIdentifyConfig(const std::string& path, const RobotIdentifyConfig& derived);

struct NamedRobotRun {
  std::string name;
  RobotLog log;
};

struct RobotIdentifyRequest {
  RobotFile robot;                      // the reference description: start values, all held
  std::string robot_source;             // its file, for messages
  RobotIdentifyOptions options;
  std::vector<NamedRobotRun> runs;      // fitted jointly
  std::vector<NamedRobotRun> hold_out;  // validation only
  // The covariance of the calibration put on `robot` (id::ApplyCalibration's), empty: none.
  CalibrationCovariance calibration;
};

// The rows of the fitted runs (ConditionRobotRuns) and how many each run gave.
struct ConditionedRobotRuns {
  RobotRowProblem problem;
  std::vector<int> rows_per_run;
  std::vector<std::string> speed_names;
};

// InputError naming the log for a log of another robot (metadata robot), another control period, a
// log too short for the stencil; NoResult for speeds the encoders do not determine.
ConditionedRobotRuns ConditionRobotRuns(const RobotFile& robot, const std::vector<NamedRobotRun>& runs,
                                        const RobotIdentifySettings& settings);

struct RobotEstimate {
  std::string name;          // the config's name (body.mass_kg, base.body.yaw_inertia_kgm2, ...)
  std::string combines;      // the physical parameters it stands for
  double nominal = 0;        // the description's value
  double value = 0, std = 0;
  double std_fit = 0, std_calibration = 0;  // std's parts: std^2 = std_fit^2 + std_calibration^2
  double discretisation_bias = 0;  // subtracted from the fit's value (see the header)
  bool estimated = true;     // false: held (massless wheels' combination, or status: fixed)
};

struct RobotRunReport {
  std::string name;
  bool used = true;          // fitted (false: held out)
  std::size_t samples = 0;
  int rows = 0;
  std::vector<Whiteness> whiteness;     // fitted runs: per speed channel
  // Hold-out runs: fit % per encoder channel (wheel_<unit>_rad, steer_<unit>_rad) of the simulation
  // under the logged currents, with the identified and with the reference description.
  std::vector<std::string> channels;
  std::vector<double> fit_identified_percent, fit_reference_percent;
};

struct RobotIdentifyResult {
  std::string robot, robot_source, config_source;
  std::vector<std::string> speed_names;
  std::vector<RobotEstimate> estimates;
  Eigen::MatrixXd covariance;           // of the estimates, in their order
  std::vector<RobotRunReport> runs;     // fitted first, then held out
  std::vector<Warning> warnings;
  RobotFile identified;                 // the reference with the estimates
  int iterations = 0;
  double time_s = 0;                    // the estimator's wall time
  std::vector<double> rms_residual;     // per speed channel
};

// Runs the stages (see the header). Throws InputError, std::invalid_argument or NoResult.
RobotIdentifyResult IdentifyRobot(const RobotIdentifyRequest& request);

// {"robot", "description_file", "config", "parameters": {"<name>": {"value", "std", "nominal",
//  "combines", "estimated"}}, "fit": {"<run>": {"used", "samples", "rows", "whiteness": {...},
//  "validation": {...}}}, "warnings": [{"kind", "message"}], "solver": {...}}
nlohmann::ordered_json ToJson(const RobotIdentifyResult& result);
// The comment block of the identified description's file: where it comes from and every estimate
// with its sigma and the physical parameters it combines (the description itself has no std keys).
std::string IdentifiedDescriptionHeader(const RobotIdentifyResult& result);
std::string TextReport(const RobotIdentifyResult& result);

}  // namespace wmrid::id
