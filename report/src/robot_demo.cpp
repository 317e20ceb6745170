#include "wmrid/report/robot_demo.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "wmrid/control/robot_excitation.hpp"
#include "wmrid/identification/base_parameters.hpp"
#include "wmrid/identification/parameters.hpp"
#include "wmrid/identification/robot_identify.hpp"

namespace wmrid::report {
namespace {

Json Optional(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }

std::vector<RobotDemoTracking> TrackingRows(const control::RobotCompareResult& c) {
  std::vector<RobotDemoTracking> rows;
  for (const auto& t : c.trajectories) {
    for (const auto& k : c.controllers) {
      const auto* b = c.Find(t, k, ParamSet::kBefore);
      const auto* a = c.Find(t, k, ParamSet::kAfter);
      const auto* o = c.Find(t, k, ParamSet::kOracle);
      if (!b || !o) continue;
      RobotDemoTracking row{t, k, b->score.indices.path_length_m.rms, o->score.indices.path_length_m.rms, std::nullopt};
      if (a) row.after = a->score.indices.path_length_m.rms;
      rows.push_back(row);
    }
  }
  return rows;
}

}  // namespace

RobotDemoEntry RunRobotDemo(const RobotDemoInput& in, const RobotDemoOptions& o) {
  RobotDemoEntry e;
  e.robot = in.nominal.robot;
  id::RobotIdentifyRequest rq;
  rq.robot = in.nominal;
  rq.robot_source = in.nominal_path;
  rq.options.config = id::DeriveIdentifyConfig(in.nominal, in.nominal_path);
  for (int i = 0; i < o.runs; ++i) {
    const std::uint64_t seed = o.first_seed + static_cast<std::uint64_t>(i);
    rq.runs.push_back({"seed" + std::to_string(seed), control::SyntheticRobotRun(in.truth, in.truth_path, seed)});
  }
  id::BaseParameterRequest base;
  base.description = in.truth.model;
  base.own_tire = in.truth.own_tire;
  const id::BaseParameterResult truth_base = id::ComputeBaseParameters(base);
  const auto& config = rq.options.config;
  for (const auto& p : config.estimated) {
    RobotDemoParameter row;
    row.parameter = p.name;
    row.nominal = config.base.base[static_cast<std::size_t>(p.base)].value;
    row.truth = truth_base.base[static_cast<std::size_t>(p.base)].value;
    e.identification.push_back(row);
  }
  std::optional<RobotFile> identified;
  try {
    const id::RobotIdentifyResult r = id::IdentifyRobot(rq);
    for (auto& row : e.identification) {
      for (const auto& est : r.estimates) {
        if (est.name == row.parameter && est.estimated) row.value = est.value, row.std = est.std;
      }
    }
    identified = r.identified;
  } catch (const id::NoResult& x) {
    e.identification_note = std::string("not identified: ") + x.what();
  }
  const control::RobotCompareResult c =
      control::CompareRobot(in.truth, in.nominal, identified ? &*identified : nullptr, o.compare);
  e.tracking = TrackingRows(c);
  return e;
}

std::vector<RobotDemoEntry> RunRobotDemos(const std::vector<RobotDemoInput>& inputs, const RobotDemoOptions& options) {
  std::vector<RobotDemoEntry> out;
  for (const auto& in : inputs) out.push_back(RunRobotDemo(in, options));
  return out;
}

std::vector<RobotDemoInput> ReadShippedRobots() {
  std::vector<RobotDemoInput> out;
  for (const std::string robot : {"tricycle", "omni", "skid_steer_4w"}) {
    const std::string n = control::RobotNominalPath(robot), t = control::RobotTruthPath(robot);
    out.push_back({ReadRobotDescription(n), ReadRobotDescription(t), n, t});
  }
  return out;
}

RobotDemoEntry Concic3DemoEntry(const DemoResult& r) {
  RobotDemoEntry e;
  e.robot = r.nominal.robot;
  for (const auto* estimates : {&r.identification.fit.base, &r.identification.fit.parameters}) {
    for (const auto& est : *estimates) {
      bool seen = false;
      for (const auto& row : e.identification) seen |= row.parameter == est.name;
      if (!est.estimated || seen) continue;
      RobotDemoParameter row;
      row.parameter = est.name;
      if (!id::ValueOf(r.nominal.physical, est.name, &row.nominal) || !id::ValueOf(r.truth.physical, est.name, &row.truth)) {
        continue;
      }
      row.value = est.value;
      row.std = est.std;
      e.identification.push_back(row);
    }
  }
  for (const auto& t : r.compare_options.trajectories) {
    for (const auto& k : r.compare_options.controllers) {
      const CompareRun* b = r.compare.Find(t, k, ParamSet::kBefore);
      const CompareRun* a = r.compare.Find(t, k, ParamSet::kAfter);
      const CompareRun* o = r.compare.Find(t, k, ParamSet::kOracle);
      if (!b || !a || !o) continue;
      e.tracking.push_back({t, k, b->indices.path_length_m.rms, o->indices.path_length_m.rms, a->indices.path_length_m.rms});
    }
  }
  return e;
}

Json RobotDemoJson(const std::vector<RobotDemoEntry>& entries) {
  Json robots = Json::array();
  for (const auto& e : entries) {
    Json id = Json::array(), tr = Json::array();
    for (const auto& p : e.identification) {
      id.push_back(Json{{"parameter", p.parameter}, {"nominal", p.nominal}, {"truth", p.truth}, {"value", Optional(p.value)},
                        {"std", Optional(p.std)}});
    }
    for (const auto& t : e.tracking) {
      tr.push_back(Json{{"trajectory", t.trajectory}, {"controller", t.controller}, {"before", t.before},
                        {"after", Optional(t.after)}, {"oracle", t.oracle}});
    }
    Json robot{{"robot", e.robot}, {"identification", id}, {"tracking", tr}};
    if (!e.identification_note.empty()) robot["identification_note"] = e.identification_note;
    robots.push_back(robot);
  }
  return Json{{"robots", robots}};
}

Json DemoJson(const DemoResult& concic3, const std::vector<RobotDemoEntry>& others) {
  std::vector<RobotDemoEntry> all{Concic3DemoEntry(concic3)};
  all.insert(all.end(), others.begin(), others.end());
  return RobotDemoJson(all);
}

std::string FormatRobotDemo(const std::vector<RobotDemoEntry>& entries) {
  std::ostringstream os;
  char buf[240];
  for (const auto& e : entries) {
    os << "\n" << e.robot << ": identification from its synthetic runs (nominal description as the start)\n";
    std::snprintf(buf, sizeof buf, "  %-44s %12s %12s %12s %10s %9s\n", "parameter", "nominal", "truth", "identified",
                  "sigma", "error");
    os << buf;
    for (const auto& p : e.identification) {
      if (p.value) {
        std::snprintf(buf, sizeof buf, "  %-44s %12.6g %12.6g %12.6g %10.3g %+8.2f %%\n", p.parameter.c_str(), p.nominal,
                      p.truth, *p.value, *p.std, 100 * (*p.value - p.truth) / p.truth);
      } else {
        std::snprintf(buf, sizeof buf, "  %-44s %12.6g %12.6g %12s %10s %9s\n", p.parameter.c_str(), p.nominal, p.truth,
                      "-", "-", "");
      }
      os << buf;
    }
    if (!e.identification_note.empty()) os << "  " << e.identification_note << "\n";
    os << "  RMS path error [mm] on the truth plant: controllers from nominal (before), identified (after), truth (oracle)\n";
    std::snprintf(buf, sizeof buf, "  %-14s %-4s %10s %10s %10s\n", "trajectory", "", "before", "after", "oracle");
    os << buf;
    for (const auto& t : e.tracking) {
      char after[32] = "-";
      if (t.after) std::snprintf(after, sizeof after, "%.3f", 1e3 * *t.after);
      std::snprintf(buf, sizeof buf, "  %-14s %-4s %10.3f %10s %10.3f\n", t.trajectory.c_str(), t.controller.c_str(),
                    1e3 * t.before, after, 1e3 * t.oracle);
      os << buf;
    }
  }
  return os.str();
}

}  // namespace wmrid::report
