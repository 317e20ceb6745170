// The control layer's jobs, one call each (STYLE.md "Library and command line"): a request with
// the inputs already read (parameter sets with their calibration applied, the reference) and the
// options, a result with everything the command line, the demo, the Python module and a user's
// program show of it. Nothing here reads or writes a file; the `*_source` strings only name the
// inputs in metadata and messages.
//
// Errors: std::invalid_argument for a bad option or a parameter set out of its domain (the
// message names the option or the key), wmrid::NoUsableResult for a valid request without a
// result (an infeasible trajectory without `force`).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "wmrid/control/compare.hpp"
#include "wmrid/control/controllers.hpp"
#include "wmrid/control/feasibility.hpp"
#include "wmrid/control/reference.hpp"
#include "wmrid/control/runner.hpp"
#include "wmrid/control/scores.hpp"
#include "wmrid/control/tuning.hpp"
#include "wmrid/models/params.hpp"

namespace wmrid::control {

using ::wmrid::Compare;
using ::wmrid::CompareOptions;
using ::wmrid::CompareResult;
using ::wmrid::TuneGains;

// ---------------------------------------------------------------------------------------------
// One closed-loop run (`wmrid run`).

struct RunRequest {
  RobotConfig plant;                 // the plant; its load is replaced by the reference's
  RobotConfig controller_params;     // what the controller is built from (calibration applied)
  std::optional<Reference> reference;
  std::string reference_source;      // how the caller named it (a preset or a file), for messages
  ControllerKind controller = ControllerKind::kPD;
  Gains gains = kThesisGains;
  std::uint64_t seed = 1;
  double settle_s = 10.0;            // the loop runs on after the trajectory (§7.3.1)
  double friction_coefficient = FeasibilityOptions{}.friction_coefficient;  // for the slip check
  bool force = false;                // run an infeasible trajectory anyway (with a warning)
  std::string plant_source, controller_source, calibration_source;  // for the log's metadata
  std::string command_line;          // how the log was made, for its `synthetic` metadata
  std::string log_path, ff_table_path;  // where the caller writes them (named in the JSON)
};

struct RunOutcome {
  RunResult run;                     // the log, with the run's metadata, and the plant's states
  FeasibilityReport feasibility;     // of the reference for the controller's parameters
  TrackingIndices indices;           // from the log alone (dead reckoning)
  ControllerKind controller = ControllerKind::kPD;
  Gains gains;
  std::string trajectory;
  double duration_s = 0, settle_s = 0;
  int samples = 0;
  double first_dac_clamp_t_s = -1;   // -1: never
  std::optional<FeedForwardTable> ff_table;  // FF only
  std::string ff_table_csv;          // the table as written for the robot (FF only)
  std::string log_path, ff_table_path, plant_source, controller_source;
  std::vector<std::string> warnings;
};

RunOutcome RunController(const RunRequest& request);

// ---------------------------------------------------------------------------------------------
// A desired trajectory's peaks, feasibility, table and §6.3 stretch (`wmrid trajectory`).

struct TrajectoryRequest {
  std::optional<Reference> reference;
  std::string reference_source;       // how the caller named it (a preset or a file), for messages
  std::optional<RobotConfig> params;  // feasibility and the joint table need one
  std::string params_source;
  std::optional<double> period_s;     // table period (default: the parameter set's, else 0.1 s)
  double friction_coefficient = FeasibilityOptions{}.friction_coefficient;
  bool stretch = false;               // to `fraction` of the continuous current limit
  double fraction = 0.9;
  bool table = false;                 // build the DESIGN.md §4 table
  std::string command_line;           // for the table's `synthetic` metadata
};

struct TrajectoryReport {
  std::optional<Reference> reference;   // after the stretch, if any
  std::optional<StretchResult> stretch;
  double original_duration_s = 0;
  TrajectoryPeaks peaks;
  std::optional<FeasibilityReport> feasibility;
  double period_s = 0;
  std::string table_csv;                // when asked
  std::string params_source;
  double friction_coefficient = 0, fraction = 0;
  bool feasible() const { return !feasibility || feasibility->feasible(); }
};

TrajectoryReport DescribeTrajectory(const TrajectoryRequest& request);

// ---------------------------------------------------------------------------------------------
// Tracking indices of a logged run (`wmrid score`).

struct ScoreRequest {
  RunLog log;
  std::string log_source;
  std::optional<double> wheel_radius_m, half_track_m;  // default: the log's metadata
  std::optional<Reference> reference;                  // default: the log's desired columns
  std::string reference_source;                        // how the caller named it (messages)
};

// A log without a desired trajectory (driven by hand) and no `reference` has no tracking indices:
// tracking_defined is false and `indices` stays zero (not printed); `motion` is always filled.
struct ScoreResult {
  bool tracking_defined = true;
  TrackingIndices indices;
  MotionSummary motion;
  std::string log_source, trajectory, controller;
  std::size_t samples = 0;
  std::vector<std::string> warnings;  // a reference whose name or duration contradicts the log
  std::string reference_source;       // the reference as the caller named it, for the warnings
};

ScoreResult ScoreLog(const ScoreRequest& request);

// ---------------------------------------------------------------------------------------------
// The plant under a DAC table, open loop (`wmrid simulate`).

struct SimulateRequest {
  RobotConfig params;                 // the plant (calibration applied)
  std::string params_source;
  std::vector<double> t_s, dac_left_V, dac_right_V;  // at the control period from 0
  std::vector<int> row_line;          // file line of each row, for messages (may be empty)
  std::string commands_source;
  std::uint64_t seed = 1;
  double settle_s = 0;                // 0 V after the table
  bool no_load = false;
  double initial_swing_rad = 0;       // the load is released from this angle
  std::string command_line;
  std::string log_path;
};

struct SimulateResult {
  RunResult run;
  std::string log_path, params_source;
  double period_s = 0;
  std::vector<std::string> warnings;  // commands beyond the DAC's range (it writes its end code)
};

SimulateResult Simulate(const SimulateRequest& request);

// The checks of an open-loop command table, shared by Simulate and SimulateRobot.
// t_s must run 0, T, 2T, ... (1e-6 relative): InputError naming the commands file, the row's line
// and t_s, and the plant's file with its control.period_s.
void CheckCommandTimes(const std::vector<double>& t_s, const std::vector<int>& row_line, double period_s,
                       const std::string& commands_source, const std::string& plant_source);
// Samples of the run, the table's plus round(settle_s / T) at 0 V: std::invalid_argument naming
// --settle for a negative or non-finite settle time or a run over kMaxRunSamples.
double OpenLoopSamples(std::size_t table_rows, double settle_s, double period_s);
// The warning for a DAC column with values beyond the DAC's range (the DAC then writes its end
// code), or "" when there are none.
std::string DacRangeWarning(const std::vector<double>& values, const std::string& column, double range_V,
                            const std::vector<int>& row_line, const std::string& commands_source);

// The longest desired table DescribeTrajectory builds: 10^7 rows (about 3 GB of text).
inline constexpr double kMaxTableRows = 1e7;

// Throws std::invalid_argument naming the option (--points, --kp-min, --kp-max, --ratio,
// --inertia-check) of a tuning request that cannot run.
void CheckTuneOptions(const TuneOptions& options);

// ---------------------------------------------------------------------------------------------
// Throws std::invalid_argument "<source>: key '<name>': out of its domain" if `config` is not valid.
void RequireValidParams(const RobotConfig& config, const std::string& source);

}  // namespace wmrid::control
