// wmrid simulate: a parameter file and a DAC command table -> a run log (open loop).
#include <cmath>
#include <sstream>

#include "common.hpp"
#include "option_checks.hpp"
#include "wmrid/control/reference.hpp"
#include "wmrid/control/runner.hpp"
#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/datasets/run_log.hpp"

namespace wmrid::app {
namespace {

struct SimulateArgs {
  std::string params, calibration, commands, log;
  std::uint64_t seed = 1;
  double settle_s = 0;
  double initial_swing_rad = 0;
  bool no_load = false;
  bool json = false;
};

void RunSimulate(const SimulateArgs& a, const std::string& command_line) {
  CheckOutputsAreNotInputs({{"--params", a.params}, {"--calibration", a.calibration}, {"--commands", a.commands}},
                           {{"--log", a.log}});
  RobotConfig cfg = ReadParams(a.params);
  if (!a.calibration.empty()) ApplyParamOverlay(a.calibration, cfg);
  if (a.no_load) cfg.physical.load.present = false;
  const CsvTable table = ReadCsv(a.commands, CsvReadOptions{{"t_s", "dac_left_V", "dac_right_V"}, {}, 1});
  const auto& t = table.Column("t_s");
  const double T = cfg.control.period_s;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (std::abs(t[i] - static_cast<double>(i) * T) > 1e-6 * T * static_cast<double>(i + 1)) {
      std::ostringstream os;
      os << "t_s must run 0, " << T << ", " << 2 * T << ", ... at the control period of " << a.params
         << " (control.period_s = " << T << "); found " << t[i];
      throw InputError(a.commands, table.row_line[i], 1, "t_s", os.str());
    }
  }
  if (!(a.settle_s >= 0) || !std::isfinite(a.settle_s)) {
    throw BadArgument("--settle " + ShowValue(a.settle_s) + ": must be a finite number of seconds >= 0");
  }
  const double samples = static_cast<double>(t.size()) + std::round(a.settle_s / T);
  if (!(samples <= kMaxRunSamples)) {
    std::ostringstream os;
    os << "--settle " << a.settle_s << ": the run would have " << samples << " samples at the period of " << T
       << " s (about " << samples * 1e3 / 1e9 << " GB), more than the limit of " << kMaxRunSamples;
    throw BadArgument(os.str());
  }
  // The DAC writes its end code for anything beyond its range: say so instead of simulating a
  // different command silently.
  for (const char* col : {"dac_left_V", "dac_right_V"}) {
    const auto& v = table.Column(col);
    std::size_t outside = 0, worst = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (std::abs(v[i]) > cfg.sensors.dac_range_V) {
        if (outside++ == 0 || std::abs(v[i]) > std::abs(v[worst])) worst = i;
      }
    }
    if (outside > 0) {
      std::ostringstream os;
      os << "wmrid: warning: " << a.commands << ": " << outside << " of " << v.size() << " values of " << col
         << " are outside the DAC range of +-" << cfg.sensors.dac_range_V << " V (the largest, " << v[worst]
         << " V, at line " << table.row_line[worst] << "): the DAC writes its end code, so those samples are clamped";
      Progress(os.str());
    }
  }
  ReplayController ctrl(table.Column("dac_left_V"), table.Column("dac_right_V"));
  RunOptions o;
  o.seed = a.seed;
  o.samples = static_cast<int>(samples);
  o.trajectory = "open-loop:" + a.commands;
  o.synthetic_note = "simulated: " + command_line;
  if (a.initial_swing_rad != 0) {
    if (!cfg.physical.load.present) throw BadArgument("--initial-swing needs a load (the parameter file has load.present: 0)");
    o.initial.swing_rad = a.initial_swing_rad;
  }
  const RunResult r = RunClosedLoop(cfg, ctrl, o);
  WriteRunLog(a.log, r.log);

  const PlantState& end = r.states.back();
  if (a.json) {
    Json j = Json::Object();
    j["log"] = a.log;
    j["samples"] = r.log.size();
    j["final"]["x_m"] = end.x_m;
    j["final"]["y_m"] = end.y_m;
    j["final"]["psi_rad"] = end.psi_rad;
    j["final"]["s_m"] = end.s_m;
    j["peak_current_A"]["left"] = r.peak_current_A[0];
    j["peak_current_A"]["right"] = r.peak_current_A[1];
    j["peak_clamped_samples"] = r.peak_clamped_samples;
    j["over_continuous_samples"] = r.over_continuous_samples;
    PrintJson(j);
  } else {
    std::ostringstream os;
    os << "simulated " << r.log.size() << " samples (" << r.log.size() * T << " s) of " << a.params
       << "\n  final pose: x " << end.x_m << " m, y " << end.y_m << " m, heading " << end.psi_rad
       << " rad, path " << end.s_m << " m\n  peak current: left " << r.peak_current_A[0] << " A, right "
       << r.peak_current_A[1] << " A; samples over the continuous limit: " << r.over_continuous_samples
       << ", clamped at the peak: " << r.peak_clamped_samples << "\n  log: " << a.log << "\n";
    Say(false, os.str());
  }
}

}  // namespace

void AddSimulateCommand(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* sub = app.add_subcommand("simulate", "Simulate the plant under a DAC command table (open loop) and write a run log");
  sub->add_option("--params", args->params, "plant parameter file (YAML/JSON)")->required();
  sub->add_option("--calibration", args->calibration, "calibration file applied on top of --params");
  sub->add_option("--commands", args->commands, "CSV with t_s, dac_left_V, dac_right_V at the control period")->required();
  sub->add_option("--log", args->log, "run log to write")->required();
  AddSeedOption(sub, "--seed", &args->seed, "seed of the floor disturbance and sensor noise");
  sub->add_option("--settle", args->settle_s, "seconds to keep simulating with 0 V after the table");
  sub->add_flag("--no-load", args->no_load, "simulate without the suspended load");
  sub->add_option("--initial-swing", args->initial_swing_rad, "swing angle the load is released from [rad]")
      ->check(CLI::Range(-1.5, 1.5));
  sub->add_flag("--json", args->json, "print a JSON summary on stdout");
  sub->callback([args, &app] {
    std::string cmd = "wmrid simulate --params " + args->params + " --commands " + args->commands +
                      " --log " + args->log + " --seed " + std::to_string(args->seed) +
                      (args->settle_s != 0 ? " --settle " + CLI::detail::to_string(args->settle_s) : "") +
                      (args->no_load ? " --no-load" : "") +
                      (args->initial_swing_rad != 0 ? " --initial-swing " + CLI::detail::to_string(args->initial_swing_rad) : "");
    (void)app;
    RunSimulate(*args, cmd);
  });
}

}  // namespace wmrid::app
