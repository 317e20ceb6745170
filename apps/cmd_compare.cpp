// wmrid compare: re-score PD / FF / CT from "before" and "after" parameters against the oracle (the
// plant's own), same plant, same seeds; --robot: on descriptions (control/robot_control.hpp).
#include <filesystem>
#include <optional>

#include "common.hpp"
#include "option_checks.hpp"
#include "wmrid/control/compare.hpp"
#include "wmrid/control/robot_control.hpp"
#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/report/compare_report.hpp"

namespace wmrid::app {
namespace {

namespace fs = std::filesystem;

struct CompareArgs {
  std::string plant, before, after, calibration, out, robot;
  std::string trajectories;  // default: SL_1,SL_2,LC_1,LC_2 (CONCIC III), DefaultRobotTrajectories (--robot)
  std::string controllers = "PD,FF,CT";
  std::uint64_t seed = 1;
  bool plant_is_model = false;
  bool json = false, trajectories_given = false;
};

void RunRobotCompare(const CompareArgs& a) {
  if (!a.out.empty() || !a.calibration.empty()) throw BadArgument("--robot: --out and --calibration are not supported yet");
  const RobotFile plant = ReadRobotDescription(a.plant), before = ReadRobotDescription(a.robot);
  const std::optional<RobotFile> after = a.after.empty() ? std::nullopt : std::optional(ReadRobotDescription(a.after));
  control::RobotCompareOptions o;
  if (a.trajectories_given) o.trajectories = control::SplitNameList(a.trajectories, "--trajectories");
  o.controllers = control::SplitNameList(a.controllers, "--controllers");
  o.seed = a.seed;
  const control::RobotCompareResult res = control::CompareRobot(plant, before, after ? &*after : nullptr, o);
  if (a.json) PrintJson(control::ToJson(res));
  Say(a.json, control::FormatText(res));
}

void RunCompare(const CompareArgs& a) {
  if (!a.robot.empty()) return RunRobotCompare(a);
  if (a.before.empty() || a.after.empty()) throw BadArgument("--before and --after are required (without --robot)");
  RobotConfig plant = ReadParams(a.plant);
  RobotConfig before = ReadParams(a.before);
  RobotConfig after = ReadParams(a.after);
  if (!a.calibration.empty()) {
    ApplyParamOverlay(a.calibration, before);
    ApplyParamOverlay(a.calibration, after);
  }
  CompareOptions o;
  o.trajectories = control::SplitNameList(a.trajectories_given ? a.trajectories : "SL_1,SL_2,LC_1,LC_2", "--trajectories");
  o.controllers = control::SplitNameList(a.controllers, "--controllers");
  if (!a.out.empty()) {
    std::vector<NamedPath> inputs = {
        {"--plant", a.plant}, {"--before", a.before}, {"--after", a.after}, {"--calibration", a.calibration}};
    for (const auto& t : o.trajectories) inputs.push_back({"--trajectories", t});
    const fs::path out(a.out);
    CheckOutputsAreNotInputs(inputs, {{"--out", (out / "compare.txt").string()}, {"--out", (out / "compare.json").string()}},
                             {{"--out", (out / "ff_tables").string()}, {"--out", (out / "plots").string()}});
    PrepareOutputFolder(a.out);
  }
  o.seed = a.seed;
  Progress("compare: " + std::to_string(o.trajectories.size() * o.controllers.size() * 3) + " closed-loop runs on " +
           a.plant + (a.plant_is_model ? " (an identified model used as the plant: differences are predictions)" : ""));
  const CompareResult res = control::Compare(plant, before, after, o);
  control::CompareSources src{a.plant, a.before, a.after, a.plant_is_model};
  const std::string text = control::FormatCompareTables(res, o, src);
  if (!a.out.empty()) report::WriteCompareReport(res, o, src, a.out);
  if (a.json) PrintJson(control::ToJson(res, src));
  Say(a.json, text);
}

}  // namespace

void AddCompareCommand(CLI::App& app) {
  auto args = std::make_shared<CompareArgs>();
  CLI::App* sub = app.add_subcommand(
      "compare", "Re-score PD/FF/CT with controllers from --before and --after parameters against the oracle");
  sub->add_option("--plant", args->plant, "plant parameter file (the truth, or an identified model)")->required();
  sub->add_option("--before", args->before, "controller parameters before (e.g. nominal); required without --robot");
  sub->add_option("--after", args->after, "controller parameters after (e.g. identified); optional with --robot");
  sub->add_option("--robot", args->robot, "a robot description (datasets/robots/), the before set: --plant and --after "
                  "are descriptions too, compared on the generic model");
  sub->add_option("--calibration", args->calibration, "calibration file applied on top of --before and --after");
  CLI::Option* t = sub->add_option("--trajectories", args->trajectories, "comma-separated presets or trajectory files (--robot: also "
                  "<preset>_lateral, <preset>_spin where the robot drives u2)");
  sub->add_option("--controllers", args->controllers, "comma-separated: PD, CPD, FF, CT, JCT, FFOL (FF table open loop)")
      ->capture_default_str();
  sub->add_option("--out", args->out, "folder for the tables, JSON, FF tables and plots");
  AddSeedOption(sub, "--seed", &args->seed, "base seed of the plant's disturbance and noise")
      ->default_str(std::to_string(args->seed));
  sub->add_flag("--plant-is-model", args->plant_is_model,
                "the plant is an identified model, not the robot: the before/after difference is a prediction");
  sub->add_flag("--json", args->json, "print the results as JSON on stdout");
  sub->callback([args, t] { args->trajectories_given = t->count() > 0, RunCompare(*args); });
}

}  // namespace wmrid::app
