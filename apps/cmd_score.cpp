// wmrid score: tracking indices of a run log, from the log alone (dead reckoning, thesis §8.3).
#include <sstream>
#include <string>
#include <vector>

#include "common.hpp"
#include "wmrid/control/scores.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/datasets/run_log.hpp"

namespace wmrid::app {

Json IndicesJson(const TrackingIndices& x);  // cmd_run.cpp

namespace {

struct ScoreArgs {
  std::string log, trajectory, params;
  bool json = false;
};

void RunScore(const ScoreArgs& a) {
  const RunLog log = ReadRunLog(a.log);
  double r = 0, b = 0;
  if (!a.params.empty()) {
    const RobotConfig cfg = ReadParams(a.params);
    r = cfg.physical.geometry.wheel_radius_m;
    b = cfg.physical.geometry.half_track_m;
  } else if (!LogGeometry(log, &r, &b)) {
    throw BadArgument(a.log + ": metadata 'wheel_radius_m' and 'half_track_m' are missing; pass --params for the geometry to dead-reckon with");
  }
  std::unique_ptr<Reference> ref;
  if (!a.trajectory.empty()) ref = std::make_unique<Reference>(LoadReference(a.trajectory));
  else if (!log.has_desired()) {
    throw BadArgument(a.log + ": no desired trajectory columns (s_d_m, psi_d_rad, u1_d_mps, u6_d_radps); pass --trajectory NAME");
  }
  // An explicit trajectory wins over the log's own columns; one that contradicts the log's
  // metadata is probably the wrong one.
  std::vector<std::string> warnings;
  if (ref) {
    if (!log.trajectory.empty() && log.trajectory != ref->name()) {
      warnings.push_back("--trajectory " + a.trajectory + " is '" + ref->name() + "' but " + a.log +
                         " was run on '" + log.trajectory + "' (metadata 'trajectory')");
    }
    const double logged_s = log.t_s.empty() ? 0.0 : log.t_s.back();
    if (logged_s + log.control_period_s < ref->duration_s()) {
      std::ostringstream os;
      os << "--trajectory " << a.trajectory << " lasts " << ref->duration_s() << " s but " << a.log << " ends at "
         << logged_s << " s: the indices cover only part of it";
      warnings.push_back(os.str());
    }
  }
  for (const auto& w : warnings) Progress("wmrid: warning: " + w);
  RunLog scored = log;
  if (ref) {
    scored.s_d_m.clear();
    scored.psi_d_rad.clear();
    scored.u1_d_mps.clear();
    scored.u6_d_radps.clear();
  }
  const TrackingIndices idx = ScoreRun(scored, r, b, ref.get());
  if (a.json) {
    Json j = Json::Object();
    j["log"] = a.log;
    j["trajectory"] = ref ? ref->name() : log.trajectory;
    j["controller"] = log.controller;
    j["samples"] = log.size();
    j["indices"] = IndicesJson(idx);
    j["warnings"] = Json::Array(warnings);
    PrintJson(j);
  } else {
    std::ostringstream title;
    title << a.log << ": " << (log.controller.empty() ? "?" : log.controller) << " on "
          << (ref ? ref->name() : log.trajectory) << " (" << log.size() << " samples)";
    Say(false, FormatIndicesTable(idx, title.str()));
  }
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
