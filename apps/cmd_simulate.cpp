// wmrid simulate: a parameter file and a DAC command table -> a run log (open loop).
#include "common.hpp"
#include "option_checks.hpp"
#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/control/output.hpp"
#include "wmrid/control/robot_jobs.hpp"
#include "wmrid/datasets/robot_description.hpp"
#include "wmrid/datasets/robot_log.hpp"
#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/datasets/run_log.hpp"

namespace wmrid::app {
namespace {

struct SimulateArgs {
  std::string params, robot, calibration, commands, log;
  std::uint64_t seed = 1;
  double settle_s = 0;
  double initial_swing_rad = 0;
  bool no_load = false;
  bool json = false;
};

// --robot: any described robot, one dac_<motor>_V column per motor of the description.
void RunSimulateRobot(const SimulateArgs& a, const std::string& command_line) {
  CheckOutputsAreNotInputs({{"--robot", a.robot}, {"--commands", a.commands}}, {{"--log", a.log}});
  control::SimulateRobotRequest q;
  q.robot = ReadRobotDescription(a.robot);
  if (a.no_load) q.robot.model.load.present = false;
  std::vector<std::string> columns = {"t_s"};
  for (const auto& m : q.robot.model.drive_names) columns.push_back("dac_" + m + "_V");
  const CsvTable table = ReadCsv(a.commands, CsvReadOptions{columns, {}, 1});
  q.t_s = table.Column("t_s");
  for (std::size_t m = 1; m < columns.size(); ++m) q.dac_V.push_back(table.Column(columns[m]));
  q.row_line = table.row_line;
  q.robot_source = a.robot;
  q.commands_source = a.commands;
  q.settle_s = a.settle_s;
  q.initial_swing_rad = a.initial_swing_rad;
  q.seed = a.seed;
  q.command_line = command_line;
  const control::SimulateRobotResult r = control::SimulateRobot(q);
  for (const auto& w : r.warnings) Progress("wmrid: warning: " + w);
  WriteRobotLog(a.log, r.log);
  if (a.json) PrintJson(control::ToJson(r, a.log));
  else Say(false, control::FormatText(r, a.log));
}

void RunSimulate(const SimulateArgs& a, const std::string& command_line) {
  CheckOutputsAreNotInputs({{"--params", a.params}, {"--calibration", a.calibration}, {"--commands", a.commands}},
                           {{"--log", a.log}});
  control::SimulateRequest q;
  q.params = ReadParams(a.params);
  if (!a.calibration.empty()) ApplyParamOverlay(a.calibration, q.params);
  const CsvTable table = ReadCsv(a.commands, CsvReadOptions{{"t_s", "dac_left_V", "dac_right_V"}, {}, 1});
  q.t_s = table.Column("t_s");
  q.dac_left_V = table.Column("dac_left_V");
  q.dac_right_V = table.Column("dac_right_V");
  q.row_line = table.row_line;
  q.params_source = a.params;
  q.commands_source = a.commands;
  q.seed = a.seed;
  q.settle_s = a.settle_s;
  q.no_load = a.no_load;
  q.initial_swing_rad = a.initial_swing_rad;
  q.command_line = command_line;
  q.log_path = a.log;
  const control::SimulateResult r = control::Simulate(q);
  for (const auto& w : r.warnings) Progress("wmrid: warning: " + w);
  WriteRunLog(a.log, r.run.log);
  if (a.json) PrintJson(control::ToJson(r));
  else Say(false, control::FormatText(r));
}

}  // namespace

void AddSimulateCommand(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* sub = app.add_subcommand("simulate", "Simulate the plant under a DAC command table (open loop) and write a run log");
  auto* params = sub->add_option("--params", args->params, "CONCIC III plant parameter file (YAML/JSON)");
  auto* robot = sub->add_option("--robot", args->robot, "robot description (datasets/robots/) instead of --params: any robot")
                    ->excludes(params);
  sub->add_option("--calibration", args->calibration, "calibration file applied on top of --params")->excludes(robot);
  sub->add_option("--commands", args->commands,
                  "CSV with t_s and dac_left_V, dac_right_V (--params) or dac_<motor>_V per motor (--robot), at the control period")
      ->required();
  sub->add_option("--log", args->log, "run log to write")->required();
  AddSeedOption(sub, "--seed", &args->seed, "seed of the floor disturbance and sensor noise");
  sub->add_option("--settle", args->settle_s, "seconds to keep simulating with 0 V after the table");
  sub->add_flag("--no-load", args->no_load, "simulate without the suspended load");
  sub->add_option("--initial-swing", args->initial_swing_rad, "swing angle the load is released from [rad]")
      ->check(CLI::Range(-1.5, 1.5));
  sub->add_flag("--json", args->json, "print a JSON summary on stdout");
  sub->callback([args, robot] {
    const bool generic = robot->count() > 0;
    if (!generic && args->params.empty()) throw CLI::RequiredError("--params or --robot");
    const std::string cmd =
        "wmrid simulate " + (generic ? "--robot " + args->robot : "--params " + args->params) + " --commands " +
        args->commands + " --log " + args->log + " --seed " + std::to_string(args->seed) +
        (args->settle_s != 0 ? " --settle " + CLI::detail::to_string(args->settle_s) : "") +
        (args->no_load ? " --no-load" : "") +
        (args->initial_swing_rad != 0 ? " --initial-swing " + CLI::detail::to_string(args->initial_swing_rad) : "");
    if (generic) RunSimulateRobot(*args, cmd);
    else RunSimulate(*args, cmd);
  });
}

}  // namespace wmrid::app
