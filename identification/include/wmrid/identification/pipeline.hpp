// One identification job as one library call: id::Identify(request) -> result.
//
// The request holds what is already read (datasets/ reads the files): the --params model with the
// calibration applied, the runs to fit and the runs held out, the config, the estimator and the
// options. Identify conditions the runs, fits them (equation error; output error started from the
// equation-error estimate), computes the residual whiteness of each fitted run, validates by
// simulation where asked, and gives every result a verdict: it throws NoResult ("no usable
// result", exit 3 at the command line) or adds named warnings (kWarning* below). The JSON
// (json.hpp: ToJson) and the text report (TextReport) are built from the result alone.
#pragma once

#include <string>
#include <vector>

#include "wmrid/datasets/params_io.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/run_log.hpp"
#include "wmrid/identification/identify.hpp"

namespace wmrid::id {

// No usable result (exit 3): what() says why.
using NoResult = ::wmrid::NoUsableResult;

// Warning kinds (an API: the JSON's warnings[].kind), each with its meaning. What is not usable
// is no warning but NoResult: an estimate on a bound of its domain, a sigma above an estimate's
// magnitude, a failed adequacy gate (unless adequacy.on_failure: warn).
// A parameter's relative sigma is above identifiability.weak_relative_std (still estimated).
inline constexpr const char* kWarningWeaklyExcited = "weakly_excited";
// An estimate lies within its sigma of a bound of its domain (its interval is one-sided), or the
// load mass sits on its physical bound F^2 / J.
inline constexpr const char* kWarningAtBound = "at_bound";
// The instrumental-variables refinement failed: the least-squares estimate is reported.
inline constexpr const char* kWarningInstrumentsFailed = "instruments_failed";
// The output error's account of its segments, noise passes and timings.
inline constexpr const char* kWarningOutputErrorSummary = "output_error_summary";
// The output error met segments it could not simulate (non-finite values), counted per run;
// Ceres rejected those steps. A solve that cannot go on is NoResult naming the runs.
inline constexpr const char* kWarningNonFiniteEvaluations = "non_finite_evaluations";
// Any other remark of an estimator.
inline constexpr const char* kWarningEstimator = "estimator";
// adequacy.on_failure: warn: a fitted run's whitened residuals fail the gate (rms or lag 1).
inline constexpr const char* kWarningResidualNotWhite = "residual_not_white";
// adequacy.on_failure: warn: a validated run's simulation fit is below the gate.
inline constexpr const char* kWarningPoorValidationFit = "poor_validation_fit";
// Logged read-back currents differ from the calibrated DAC line (I = clamp(g V + o)) on average.
inline constexpr const char* kWarningReadbackDisagrees = "readback_disagrees_with_dac";
// Samples with a DAC channel at its end code; the equation error drops the rows that use them.
inline constexpr const char* kWarningDacClamped = "dac_clamped";
// calibration_covariance: include, but the request's calibration has no covariance (nominal or
// datasheet drive constants, a hand-written file): sigma are the fit's alone and leave out the
// calibration's uncertainty.
inline constexpr const char* kWarningCalibrationCovarianceMissing = "calibration_covariance_missing";

struct Warning {
  std::string kind;     // one of kWarning* above
  std::string message;  // what and how much
};

// One run log, with the name the results use for it (unique within a request).
struct NamedRun {
  std::string name;
  RunLog log;
};

// Where the inputs came from, for the text report only.
struct IdentifySources {
  std::string params, calibration, config;  // config "" = the built-in default
};

struct IdentifyRequest {
  RobotConfig reference;            // --params with the calibration applied: start values and all held
  std::vector<NamedRun> runs;       // fitted jointly
  std::vector<NamedRun> hold_out;   // validation only
  IdentifyConfig config;            // DefaultConfig() or ReadIdentifyConfig(path)
  std::string config_name = "default config";  // names the config in InputError messages
  Method method = Method::kEquationError;
  bool validate = false;            // simulate every run under its logged input (the per-run fit %)
  IdentifySources sources;
  // The covariance of the calibration's drive constants (ReadCalibrationCovariance of the file
  // applied to `reference`); empty when it has none. Included in sigma unless the config says
  // calibration_covariance: ignore (calibration_covariance.hpp).
  CalibrationCovariance calibration;
};

// Sample autocorrelation of one fitted run's whitened residual channel.
struct Whiteness {
  int rows = 0;                    // residual rows (0: channel absent)
  double whitened_rms = NAN;       // 1 when the noise model holds
  double band95 = NAN;             // 1.96 / sqrt(rows)
  std::vector<double> lags;        // lags 1 .. kWhitenessLags
  int lags_outside_band = 0;
};
inline constexpr int kWhitenessLags = 10;
// The whiteness of a whitened residual series (NaN entries skipped), for every estimator's report.
Whiteness MeasureWhiteness(const std::vector<double>& whitened);
inline constexpr const char* kWhitenessChannelNames[3] = {"wheel_left", "wheel_right", "swing"};

struct RunReport {
  std::string name, log_path;
  bool used = false;               // fitted (false: held out)
  std::size_t samples = 0;
  int index = -1;                  // into the fitted (or held-out) runs
  int wheel_rows = 0, swing_rows = 0;               // rows the estimate uses (fitted runs)
  double swing_offset_rad = NAN, swing_offset_std_rad = NAN;  // NaN: none estimated
  bool validated = false;          // identified / nominal hold the simulations
  Simulation identified, nominal;  // under the logged DAC input (or currents: see Simulation)
  Whiteness whiteness[3];          // fitted runs: wheel left, right, swing
};

// The output error's agreement with its equation-error start, per estimated name.
struct Agreement {
  std::string name;
  double start_value = 0, start_std = 0;
  double difference = 0, combined_std = 0;  // output - equation error, hypot of both sigma
  bool within_combined_std = false;
};

struct IdentifyResult {
  Method method = Method::kEquationError;
  CurrentSource current = CurrentSource::kDac;
  FitResult fit;                           // the final estimate
  bool has_start = false;                  // output error: `start` is its equation-error start
  FitResult start;                         // equation error (the swing offsets come from it)
  std::vector<Agreement> agreement;        // output error only
  std::vector<std::string> not_identifiable;  // names, without repeats
  std::vector<RunReport> runs;             // fitted runs first, then the held-out ones
  std::vector<ConditionedRun> conditioned; // the fitted runs, as the equation error saw them
  bool validated = false;                  // request.validate
  bool acceleration_form = true;           // config residual form (for the residual plots)
  std::vector<Warning> warnings;
  IdentifySources sources;
  int fitted_runs = 0, held_out_runs = 0;
  // What sigma includes, in words (the JSON's "sigma.includes", the text's σ line); true where the
  // calibration's covariance is in it (fit.calibration_names not empty).
  std::string sigma_includes;
  bool calibration_included = false;
};

// The checks of the config against the model that need no log: a parameter the table cannot take,
// a robust loss with the output error. Throws InputError naming config_name and the key.
void CheckConfig(const RobotConfig& reference, const IdentifyConfig& config, Method method,
                 const std::string& config_name);

// Runs the identification. Throws InputError (bad logs or config, naming the file and key or
// line), std::invalid_argument (a bad request) or NoResult.
IdentifyResult Identify(const IdentifyRequest& request);

// The text report (the same figures as ToJson).
std::string TextReport(const IdentifyResult& result);

}  // namespace wmrid::id
