// wmrid score: tracking indices of a run log, from the log alone (dead reckoning, thesis §8.3).
#include "common.hpp"
#include "wmrid/control/output.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/datasets/run_log.hpp"

namespace wmrid::app {
namespace {

struct ScoreArgs {
  std::string log, trajectory, params;
  bool json = false;
};

void RunScore(const ScoreArgs& a) {
  control::ScoreRequest q;
  q.log = ReadRunLog(a.log);
  q.log_source = a.log;
  if (!a.params.empty()) {
    const RobotConfig cfg = ReadParams(a.params);
    q.wheel_radius_m = cfg.physical.geometry.wheel_radius_m;
    q.half_track_m = cfg.physical.geometry.half_track_m;
  }
  if (!a.trajectory.empty()) q.reference = LoadReference(a.trajectory);
  q.reference_source = a.trajectory;
  const control::ScoreResult r = control::ScoreLog(q);
  for (const auto& w : r.warnings) Progress("wmrid: warning: " + w);
  if (a.json) PrintJson(control::ToJson(r));
  else Say(false, control::FormatText(r));
}

}  // namespace

void AddScoreCommand(CLI::App& app) {
  auto a = std::make_shared<ScoreArgs>();
  CLI::App* sub = app.add_subcommand("score", "Tracking indices (RMS, maximum, steady state) of a run log, by dead reckoning");
  sub->add_option("--log", a->log, "run log (DESIGN.md §4)")->required();
  sub->add_option("--trajectory", a->trajectory, "score against this preset / table / spec instead of the log's desired columns");
  sub->add_option("--params", a->params, "parameter file for the geometry (default: the log's metadata)");
  sub->add_flag("--json", a->json, "print a JSON object on stdout");
  sub->callback([a] { RunScore(*a); });
}

}  // namespace wmrid::app
