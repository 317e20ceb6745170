// wmrid trajectory: a desired trajectory (preset, spec or table): its peaks, its DESIGN.md §4
// table, its feasibility for a parameter set, and the §6.3 stretch to 90 % of the continuous
// current limit.
#include "common.hpp"
#include "option_checks.hpp"
#include "wmrid/control/output.hpp"
#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/params_io.hpp"

namespace wmrid::app {
namespace {

struct TrajArgs {
  control::TrajectoryRequest q;
  std::string trajectory, params, calibration, out;
  bool json = false;
};

void RunTrajectory(TrajArgs& a, const std::string& command) {
  if (!a.out.empty()) {
    CheckOutputsAreNotInputs({{"trajectory", a.trajectory}, {"--params", a.params}, {"--calibration", a.calibration}},
                             {{"--out", a.out}});
  }
  control::TrajectoryRequest& q = a.q;
  q.reference = LoadReference(a.trajectory);
  q.reference_source = a.trajectory;
  if (!a.params.empty()) {
    q.params = ReadParams(a.params);
    if (!a.calibration.empty()) ApplyParamOverlay(a.calibration, *q.params);
  }
  q.params_source = a.params;
  q.table = !a.out.empty();
  q.command_line = command;
  const control::TrajectoryReport r = control::DescribeTrajectory(q);
  wmrid::Json j = control::ToJson(r);
  std::string text = control::FormatText(r);
  if (!a.out.empty()) {
    WriteFileAtomic(a.out, r.table_csv);
    j["table"] = a.out;
    text += "  table: " + a.out + "\n";
  }
  if (a.json) PrintJson(j);
  else Say(false, text);
  if (!r.feasible()) {
    throw NoUsableResult("trajectory " + r.reference->name() + " is infeasible for " + a.params + " (" +
                         std::to_string(r.feasibility->problems.size()) + " problems)");
  }
}

}  // namespace

void AddTrajectoryCommand(CLI::App& app) {
  auto a = std::make_shared<TrajArgs>();
  CLI::App* sub = app.add_subcommand("trajectory", "Desired trajectory: peaks, table (DESIGN.md §4), feasibility, §6.3 stretch");
  sub->add_option("trajectory", a->trajectory, "preset name (SL_1, SL_2, LC_1, LC_2, SLC_1, MLC_1, HLC_1, HSLC), YAML/JSON spec, or table CSV")->required();
  sub->add_option("--params", a->params, "parameter file: feasibility from its inverse dynamics, joint table from its geometry");
  sub->add_option("--calibration", a->calibration, "calibration file applied on top of --params");
  sub->add_option("--out", a->out, "write the desired trajectory table (CSV)");
  sub->add_option_function<double>(
      "--period", [a](const double& v) { a->q.period_s = v; }, "table period [s] (default: the parameter file's, else 0.1)");
  sub->add_option("--mu", a->q.friction_coefficient, "tire-floor friction coefficient for the slip check (default 0.6)");
  sub->add_flag("--stretch", a->q.stretch, "stretch the duration until the peak feed-forward current is at most --fraction of the continuous limit (§6.3)");
  sub->add_option("--fraction", a->q.fraction, "fraction of the continuous current limit for --stretch (default 0.9)");
  sub->add_flag("--json", a->json, "print a JSON object on stdout");
  sub->callback([a] {
    std::string cmd = "wmrid trajectory " + a->trajectory + (a->params.empty() ? "" : " --params " + a->params) +
                      (a->q.stretch ? " --stretch" : "") + (a->out.empty() ? "" : " --out " + a->out);
    RunTrajectory(*a, cmd);
  });
}

}  // namespace wmrid::app
