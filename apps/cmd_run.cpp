// wmrid run: one closed-loop run of a Chapter 4 controller, built from estimated parameters, on a
// plant, along a desired trajectory; writes the run log (and FF's feed-forward table).
// wmrid tune-gains: the §8.2.2 gain choice (PD tuned for minimum RMS path error, Kd / Kp fixed).
#include <sstream>

#include "common.hpp"
#include "option_checks.hpp"
#include "wmrid/control/output.hpp"
#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/datasets/run_log.hpp"

namespace wmrid::app {
namespace {

struct RunArgs {
  control::RunRequest q;
  std::string plant, controller = "PD", controller_params, calibration, trajectory, log, ff_table;
  bool json = false;
};

std::string FfTablePath(const std::string& log) {
  const std::string suffix = ".csv";
  if (log.size() > suffix.size() && log.compare(log.size() - suffix.size(), suffix.size(), suffix) == 0) {
    return log.substr(0, log.size() - suffix.size()) + "_ff_table.csv";
  }
  return log + "_ff_table.csv";
}

void RunRun(RunArgs& a, const std::string& command_line) {
  control::RunRequest& q = a.q;
  q.controller = ParseControllerKind(a.controller);
  q.ff_table_path = a.ff_table.empty() ? FfTablePath(a.log) : a.ff_table;
  std::vector<NamedPath> outputs = {{"--log", a.log}};
  if (q.controller == ControllerKind::kFF) {
    outputs.push_back({a.ff_table.empty() ? "the feed-forward table" : "--ff-table", q.ff_table_path});
  }
  CheckOutputsAreNotInputs({{"--plant", a.plant},
                            {"--controller-params", a.controller_params},
                            {"--calibration", a.calibration},
                            {"--trajectory", a.trajectory}},
                           outputs);
  q.plant = ReadParams(a.plant);
  q.controller_params = ReadParams(a.controller_params);
  if (!a.calibration.empty()) ApplyParamOverlay(a.calibration, q.controller_params);
  q.reference = LoadReference(a.trajectory);
  q.reference_source = a.trajectory;
  q.plant_source = a.plant;
  q.controller_source = a.controller_params;
  q.calibration_source = a.calibration;
  q.command_line = command_line;
  q.log_path = a.log;
  const control::RunOutcome r = control::RunController(q);
  const std::string log_text = FormatRunLog(r.run.log);
  if (r.ff_table) WriteFileAtomic(r.ff_table_path, r.ff_table_csv);
  WriteFileAtomic(a.log, log_text);
  for (const auto& w : r.warnings) Progress("wmrid: warning: " + w);
  if (a.json) PrintJson(control::ToJson(r));
  else Say(false, control::FormatText(r));
}

struct TuneArgs {
  std::string params, trajectory = "SL_1";
  TuneOptions opt;
  bool json = false;
};

void RunTune(const TuneArgs& a) {
  control::CheckTuneOptions(a.opt);
  RobotConfig cfg = ReadParams(a.params);
  const Reference ref = LoadReference(a.trajectory);
  ApplyLoad(ref.load(), &cfg);
  control::RequireValidParams(cfg, a.params);
  const TuneResult t = control::TuneGains(cfg, cfg, ref, a.opt);
  if (a.json) PrintJson(control::ToJson(t, ref.name(), a.params));
  else Say(false, control::FormatText(t, ref.name(), a.params, a.opt.kd_over_kp));
}

}  // namespace

void AddRunCommand(CLI::App& app) {
  auto a = std::make_shared<RunArgs>();
  CLI::App* sub = app.add_subcommand("run", "Run a controller (built from estimated parameters) on a plant along a trajectory; write the run log");
  sub->add_option("--plant", a->plant, "plant parameter file (YAML/JSON)")->required();
  sub->add_option("--controller", a->controller, "PD, CPD, FF, CT or JCT")->required();
  sub->add_option("--controller-params", a->controller_params, "the controller's estimated parameter file")->required();
  sub->add_option("--calibration", a->calibration, "calibration file applied on top of --controller-params");
  sub->add_option("--trajectory", a->trajectory, "preset name (SL_1, SL_2, LC_1, LC_2, SLC_1, MLC_1, HLC_1, HSLC), desired-trajectory CSV, or YAML/JSON spec")->required();
  sub->add_option("--log", a->log, "run log to write")->required();
  sub->add_option("--ff-table", a->ff_table, "where FF writes its feed-forward table (default: <log>_ff_table.csv)");
  AddSeedOption(sub, "--seed", &a->q.seed, "seed of the floor disturbance and sensor noise");
  sub->add_option("--settle", a->q.settle_s, "seconds the loop runs on after the trajectory (default 10, §7.3.1)");
  sub->add_option("--mu", a->q.friction_coefficient, "tire-floor friction coefficient for the slip check (default 0.6)");
  sub->add_option("--kp", a->q.gains.kp, "override Kp (default: the tuned one; N m/rad, or 1/s^2 for CT/JCT)");
  sub->add_option("--kd", a->q.gains.kd, "override Kd (N m s/rad, or 1/s for CT/JCT)");
  sub->add_flag("--force", a->q.force, "run even if the trajectory is infeasible for the controller's parameters");
  sub->add_flag("--json", a->json, "print a JSON summary on stdout");
  sub->callback([a] {
    std::ostringstream cmd;
    cmd << "wmrid run --plant " << a->plant << " --controller " << a->controller << " --controller-params "
        << a->controller_params << (a->calibration.empty() ? "" : " --calibration " + a->calibration)
        << " --trajectory " << a->trajectory << " --log " << a->log << " --seed " << a->q.seed;
    if (a->q.settle_s != 10.0) cmd << " --settle " << a->q.settle_s;
    if (a->q.gains.kp != kThesisGains.kp) cmd << " --kp " << a->q.gains.kp;
    if (a->q.gains.kd != kThesisGains.kd) cmd << " --kd " << a->q.gains.kd;
    RunRun(*a, cmd.str());
  });

  auto t = std::make_shared<TuneArgs>();
  CLI::App* tune = app.add_subcommand("tune-gains", "Tune the PD gains for minimum RMS path error with Kd/Kp fixed (thesis §8.2.2)");
  tune->add_option("--params", t->params, "parameter file used for plant and controller (the nominal model)")->required();
  tune->add_option("--trajectory", t->trajectory, "trajectory to tune on (default SL_1)");
  tune->add_option("--ratio", t->opt.kd_over_kp, "Kd / Kp (default 0.5)");
  tune->add_option("--kp-min", t->opt.kp_min, "scan start [N m/rad]");
  tune->add_option("--kp-max", t->opt.kp_max, "scan end [N m/rad]");
  tune->add_option("--points", t->opt.scan_points, "log-spaced scan points");
  tune->add_option("--inertia-check", t->opt.inertia_check_scale, "also reject gains that clamp the DAC on a plant with inertias x this (default 0.8; 1 = off)");
  tune->add_flag("--json", t->json, "print a JSON summary on stdout");
  tune->callback([t] { RunTune(*t); });
}

}  // namespace wmrid::app
