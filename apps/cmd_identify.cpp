// wmrid identify: logged runs -> identified parameter file (+ std), JSON summary, text report, plots.
// Parses the options, reads the files through datasets/, calls id::Identify, prints and writes.
#include <algorithm>
#include <filesystem>
#include <set>

#include "common.hpp"
#include "folder_jobs.hpp"
#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/log_folder.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/datasets/robot_description_write.hpp"
#include "wmrid/datasets/robot_log.hpp"
#include "wmrid/datasets/run_log.hpp"
#include "wmrid/identification/json.hpp"
#include "wmrid/identification/pipeline.hpp"
#include "wmrid/identification/robot_config.hpp"
#include "wmrid/identification/robot_identify.hpp"
#include "wmrid/identification/solver_threads.hpp"
#include "wmrid/report/identification_report.hpp"

namespace wmrid::app {
namespace {

namespace fs = std::filesystem;

struct IdentifyArgs {
  std::string params, calibration, log_dir, method = "equation-error", config, current, out, report, robot;
  std::vector<std::string> logs, hold_out;
  bool json = false, validate = false;
  int threads = 0;  // --threads; 0: WMRID_THREADS, else the config's solver.threads
};

std::vector<std::string> CollectLogs(const IdentifyArgs& a) { return CollectRunLogs(a.logs, a.log_dir, a.hold_out); }

// Outputs must be writable before any work is done (and nothing is written on error).
void CheckOutputs(const IdentifyArgs& a, const std::vector<std::string>& logs) {
  std::vector<NamedPath> inputs = {{"--params", a.params}, {"--calibration", a.calibration}, {"--config", a.config}, {"--robot", a.robot}};
  for (const auto& l : logs) inputs.push_back({"--log", l});
  for (const auto& h : a.hold_out) inputs.push_back({"--hold-out", h});
  std::vector<NamedPath> folders;
  if (!a.report.empty()) folders.push_back({"--report", a.report});
  CheckOutputsAreNotInputs(inputs, {{"--out", a.out}}, folders);
  std::error_code ec;
  const fs::path out_dir = fs::path(a.out).parent_path();
  if (!out_dir.empty() && !fs::is_directory(out_dir, ec))
    throw BadArgument("--out " + a.out + ": folder " + out_dir.string() + " does not exist");
  if (a.report.empty()) return;
  const fs::path rp = fs::path(a.report);
  const fs::path parent = rp.has_parent_path() ? rp.parent_path() : fs::path(".");
  if (fs::exists(rp, ec) && !fs::is_directory(rp, ec)) throw BadArgument("--report " + a.report + ": exists and is not a folder");
  if (!fs::is_directory(parent, ec)) throw BadArgument("--report " + a.report + ": folder " + parent.string() + " does not exist");
}

id::IdentifyRequest ReadRequest(const IdentifyArgs& a) {
  id::IdentifyRequest rq;
  rq.reference = ReadParams(a.params);
  ApplyParamOverlay(a.calibration, rq.reference);
  rq.calibration = id::ReadCalibrationCovariance(a.calibration);
  rq.config = a.config.empty() ? id::DefaultConfig() : id::ReadIdentifyConfig(a.config);
  if (!a.current.empty()) rq.config.current = a.current == "dac" ? id::CurrentSource::kDac : id::CurrentSource::kReadback;
  rq.config_name = a.config.empty() ? "default config" : a.config;
  rq.config.solver.threads = a.threads > 0 ? a.threads : id::SolverThreadsFromEnvironment(rq.config.solver.threads);
  rq.method = a.method == "output-error" ? id::Method::kOutputError : id::Method::kEquationError;
  rq.validate = a.validate || !a.report.empty();
  rq.sources = {a.params, a.calibration, a.config};
  id::CheckConfig(rq.reference, rq.config, rq.method, rq.config_name);
  const std::vector<std::string> logs = CollectLogs(a);
  CheckOutputs(a, logs);
  std::set<std::string> taken;
  for (const auto& p : logs) rq.runs.push_back({"", ReadRunLog(p)}), rq.runs.back().name = UniqueRunName(p, &taken);
  for (const auto& p : a.hold_out) rq.hold_out.push_back({"", ReadRunLog(p)}), rq.hold_out.back().name = UniqueRunName(p, &taken);
  return rq;
}

struct IdentifyOutputs {
  id::IdentifyResult result;
  std::string json_text, text;
};

// Reads, identifies, and writes the parameter file (and the report folder); prints nothing.
IdentifyOutputs IdentifyAndWrite(const IdentifyArgs& a) {
  const id::IdentifyRequest rq = ReadRequest(a);
  IdentifyOutputs o{id::Identify(rq), "", ""};
  const id::IdentifyResult& r = o.result;
  // The library's JSON with the parameter file's path after "current".
  const nlohmann::ordered_json library_json = id::ToJson(r);
  nlohmann::ordered_json j;
  for (const auto& [key, value] : library_json.items()) {
    j[key] = value;
    if (key == "current") j["out"] = a.out;
  }
  o.text = id::TextReport(r);
  o.json_text = j.dump(2) + "\n";
  // The parameter file is formatted first (so a bad value fails before any file exists), the
  // report written next (its figures rendered before its first file), the parameter file last.
  (void)FormatParams(r.fit.identified, fs::path(a.out).extension().string(), &r.fit.identified_std);
  if (!a.report.empty()) report::WriteIdentificationReport(rq, r, o.json_text, a.report);
  WriteParams(a.out, r.fit.identified, &r.fit.identified_std);
  return o;
}

// --print-config: the default config derived from --robot, on stdout (YAML, or JSON with --json).
void PrintDerivedConfig(const IdentifyArgs& a) {
  if (a.robot.empty()) throw BadArgument("--print-config needs --robot <description.yaml>");
  const id::RobotIdentifyConfig c = id::DeriveIdentifyConfig(ReadRobotDescription(a.robot), a.robot);
  if (a.json) {
    PrintJson(id::IdentifyConfigJson(c));
  } else {
    std::fputs(id::FormatIdentifyConfigYaml(c).c_str(), stdout);
  }
}

// --robot: any described robot from its run logs (identification/robot_identify.hpp).
void RunRobotIdentify(const IdentifyArgs& a) {
  if (!a.params.empty() || !a.report.empty() || a.method != "equation-error" || !a.current.empty())
    throw BadArgument("--robot identifies from the description (and --calibration): --params, --report, --method and --current are for CONCIC III's parameter files");
  id::RobotIdentifyRequest rq{ReadRobotDescription(a.robot), a.robot, {}, {}, {}, {}};
  if (!a.calibration.empty()) rq.calibration = id::ApplyCalibration(a.calibration, rq.robot);  // the calibrated drives
  const id::RobotIdentifyConfig derived = id::DeriveIdentifyConfig(rq.robot, a.robot);
  rq.options = a.config.empty() ? id::RobotIdentifyOptions{derived, {}, {}, "default config"} : id::ReadRobotIdentifyConfig(a.config, derived);
  const std::vector<std::string> logs = CollectLogs(a);
  CheckOutputs(a, logs);
  std::set<std::string> taken;
  for (const auto& p : logs) rq.runs.push_back({UniqueRunName(p, &taken), ReadRobotLog(p, rq.robot, a.robot)});
  for (const auto& p : a.hold_out) rq.hold_out.push_back({UniqueRunName(p, &taken), ReadRobotLog(p, rq.robot, a.robot)});
  const id::RobotIdentifyResult r = id::IdentifyRobot(rq);
  WriteRobotDescription(a.out, r.identified, id::IdentifiedDescriptionHeader(r));
  if (a.json) PrintJson(id::ToJson(r));
  Say(a.json, id::TextReport(r) + "\nidentified description: " + a.out + "\n");
}

void RunIdentify(const IdentifyArgs& a) {
  if (!a.robot.empty()) return RunRobotIdentify(a);
  if (a.params.empty() || a.calibration.empty()) throw CLI::RequiredError("--params and --calibration (or --robot)");
  const IdentifyOutputs o = IdentifyAndWrite(a);
  if (a.json) {
    std::fputs(o.json_text.c_str(), stdout);
    Say(true, o.text);
  } else {
    Say(false, o.text + "\nidentified parameters: " + a.out + (a.report.empty() ? "" : "\nreport: " + a.report) + "\n");
  }
}

}  // namespace

id::IdentifyResult IdentifyLogFolder(const std::string& params, const std::string& calibration,
                                     const std::string& log_dir, const std::string& out, const std::string& report) {
  IdentifyArgs a;
  a.params = params;
  a.calibration = calibration;
  a.log_dir = log_dir;
  a.out = out;
  a.report = report;
  return IdentifyAndWrite(a).result;
}

void AddIdentifyCommand(CLI::App& app) {
  auto args = std::make_shared<IdentifyArgs>();
  CLI::App* sub = app.add_subcommand("identify", "Identify inertial, tire-friction and load parameters from logged runs");
  sub->add_option("--params", args->params, "nominal parameter file (YAML/JSON): start values and everything held");
  sub->add_option("--calibration", args->calibration,
                  "calibration file (wmrid calibrate all): amplifier lines, no-load curves, torque constant");
  sub->add_option("--log", args->logs, "run log to fit (repeatable)");
  sub->add_option("--log-dir", args->log_dir, "fit every *.csv run log in this folder (sorted by name)");
  sub->add_option("--hold-out", args->hold_out, "run log used for validation only (repeatable)");
  sub->add_option("--method", args->method,
                  "estimator: equation-error, or output-error (multiple shooting, started from the equation error)")
      ->check(CLI::IsMember({"equation-error", "output-error"}));
  sub->add_option("--config", args->config, "identification config (YAML/JSON; default datasets/concic3/identify.yaml)");
  sub->add_option("--current", args->current, "current input: dac (calibrated line) or readback; overrides the config")
      ->check(CLI::IsMember({"dac", "readback"}));
  sub->add_option("--out", args->out, "identified parameter file to write (YAML/JSON, with a std section)")->required();
  sub->add_option("--report", args->report, "folder for identification.json, identification.txt and PNG plots (validates)");
  sub->add_flag("--validate", args->validate,
                "simulate every run under its logged DAC input and report the fit % (--report implies it)");
  sub->add_option("--threads", args->threads, "solver threads (default: the environment variable WMRID_THREADS, "
                  "else the config's solver.threads)")->check(CLI::Range(1, 256));
  sub->add_flag("--json", args->json, "print the JSON summary on stdout (text goes to stderr)");
  sub->add_option("--robot", args->robot,
                  "robot description (datasets/robots/*.yaml): identify it from its --log run logs (with its "
                  "calibrate all --robot file as --calibration; --out is the identified description), or --print-config");
  // Added last: its callback runs after the options above have their values; CLI::Success ends the
  // command before the required options are checked.
  sub->add_flag_callback(
      "--print-config",
      [args] {
        PrintDerivedConfig(*args);
        throw CLI::Success();
      },
      "print the default identification config derived from --robot and exit");
  sub->callback([args] { RunIdentify(*args); });
}

}  // namespace wmrid::app
