#include "wmrid/control/output.hpp"

#include <cstdio>
#include <sstream>

#include "wmrid/datasets/csv.hpp"

namespace wmrid::control {
namespace {

Json LeftRight(const double v[2]) { return Json{{"left", v[0]}, {"right", v[1]}}; }

const ParamSet kSets[] = {ParamSet::kBefore, ParamSet::kAfter, ParamSet::kOracle};

std::string CompareRow(const CompareRun& r) {
  char b[256];
  const auto& x = r.indices;
  std::snprintf(b, sizeof b, "  %-5s %-7s %8.2f %8.2f %8.2f | %8.2f %8.2f %8.2f | %8.2f %8.2f %8.2f | %8.2f %8.2f %8.2f\n",
                r.controller.c_str(), ParamSetName(r.params), 1e3 * x.path_length_m.rms, 1e3 * x.path_length_m.max,
                1e3 * x.path_length_m.ss, 1e3 * x.forward_speed_mps.rms, 1e3 * x.forward_speed_mps.max,
                1e3 * x.forward_speed_mps.ss, 1e3 * x.heading_rad.rms, 1e3 * x.heading_rad.max, 1e3 * x.heading_rad.ss,
                1e3 * x.yaw_rate_radps.rms, 1e3 * x.yaw_rate_radps.max, 1e3 * x.yaw_rate_radps.ss);
  return b;
}

std::string Ratio(double a, double b) {
  char buf[32];
  if (!(b > 0)) return "n/a";
  std::snprintf(buf, sizeof buf, "%.2f", a / b);
  return buf;
}

}  // namespace

Json ToJson(const TrackingIndices& x) {
  Json j = Json::object();
  auto put = [&](const char* name, const ErrorIndex& e) { j[name] = Json{{"rms", e.rms}, {"max", e.max}, {"ss", e.ss}}; };
  put("path_length_m", x.path_length_m);
  put("forward_speed_mps", x.forward_speed_mps);
  put("heading_rad", x.heading_rad);
  put("yaw_rate_radps", x.yaw_rate_radps);
  return j;
}

Json ToJson(const FeasibilityReport& f) {
  Json j = Json::object();
  j["peak_current_A"] = LeftRight(f.peak_current_A);
  j["peak_current_t_s"] = LeftRight(f.peak_current_t_s);
  j["rms_current_A"] = LeftRight(f.rms_current_A);
  j["peak_dac_V"] = LeftRight(f.peak_dac_V);
  j["peak_side_force_N"] = LeftRight(f.peak_side_force_N);
  j["static_vertical_load_N"] = LeftRight(f.static_vertical_load_N);
  j["peak_vertical_load_ratio"] = LeftRight(f.peak_vertical_load_ratio);
  j["peak_slip_ratio"] = LeftRight(f.peak_slip_ratio);
  Json problems = Json::array();
  for (const FeasibilityProblem& p : f.problems) {
    problems.push_back(Json{{"kind", p.kind}, {"wheel", p.wheel}, {"t_s", p.t_s}, {"value", p.value},
                            {"limit", p.limit}, {"duration_s", p.duration_s}, {"message", p.message}});
  }
  j["problems"] = problems;
  return j;
}

Json ToJson(const RunOutcome& o) {
  Json j = Json::object();
  j["log"] = o.log_path;
  if (o.ff_table) j["ff_table"] = o.ff_table_path;
  j["trajectory"] = o.trajectory;
  j["controller"] = ControllerName(o.controller);
  j["samples"] = o.samples;
  const bool resolved = o.controller == ControllerKind::kCT || o.controller == ControllerKind::kJCT;
  j["gains"] = Json{{"kp", o.gains.kp},
                    {"kd", o.gains.kd},
                    {"units", resolved ? "kp 1/s^2, kd 1/s (resolved acceleration)" : "kp N m/rad, kd N m s/rad (wheel torque)"}};
  j["peak_dac_V"] = LeftRight(o.run.peak_dac_V);
  j["peak_current_A"] = LeftRight(o.run.peak_current_A);
  j["dac_clamped_samples"] = o.run.dac_clamped_samples;
  j["peak_clamped_samples"] = o.run.peak_clamped_samples;
  j["over_continuous_samples"] = o.run.over_continuous_samples;
  j["feasibility"] = ToJson(o.feasibility);
  j["indices"] = ToJson(o.indices);
  return j;
}

std::string FormatText(const RunOutcome& o) {
  std::ostringstream os;
  os << "ran " << ControllerName(o.controller) << " on " << o.trajectory << ": " << o.samples << " samples ("
     << o.duration_s << " s + " << o.settle_s << " s settling), plant " << o.plant_source << ", controller parameters "
     << o.controller_source << "\n  peak |DAC|: left " << o.run.peak_dac_V[0] << " V, right " << o.run.peak_dac_V[1]
     << " V; peak current: left " << o.run.peak_current_A[0] << " A, right " << o.run.peak_current_A[1]
     << " A; samples at the DAC clamp: " << o.run.dac_clamped_samples << "\n  log: " << o.log_path << "\n";
  if (o.ff_table) os << "  feed-forward table: " << o.ff_table_path << "\n";
  os << FormatIndicesTable(o.indices, "tracking indices (from the log, dead reckoning):");
  return os.str();
}

Json ToJson(const TrajectoryReport& r) {
  Json j = Json::object();
  if (r.stretch) {
    j["stretch"] = Json{{"factor", r.stretch->factor},
                        {"original_duration_s", r.original_duration_s},
                        {"duration_s", r.stretch->duration_s},
                        {"peak_current_A", r.stretch->peak_current_A},
                        {"target_current_A", r.stretch->target_current_A}};
  }
  const Reference& ref = *r.reference;
  j["trajectory"] = ref.name();
  j["duration_s"] = ref.duration_s();
  j["path_length_m"] = ref.At(ref.duration_s()).s_m;
  j["peak"] = Json{{"u1_mps", r.peaks.u1_mps},
                   {"du1_mps2", r.peaks.du1_mps2},
                   {"u6_radps", r.peaks.u6_radps},
                   {"du6_radps2", r.peaks.du6_radps2}};
  if (r.feasibility) j["feasibility"] = ToJson(*r.feasibility);
  return j;
}

std::string FormatText(const TrajectoryReport& r) {
  std::ostringstream os;
  const Reference& ref = *r.reference;
  if (r.stretch) {
    os << "stretched " << ref.name() << " from " << r.original_duration_s << " s to " << r.stretch->duration_s
       << " s (factor " << r.stretch->factor << "): peak feed-forward current " << r.stretch->peak_current_A
       << " A <= " << r.fraction * 100 << " % of the continuous limit (" << r.stretch->target_current_A << " A)\n";
  }
  const TrajectoryPeaks& pk = r.peaks;
  os << "trajectory " << ref.name() << ": " << ref.duration_s() << " s, path " << ref.At(ref.duration_s()).s_m
     << " m" << (ref.load().present ? ", load " + FormatNumber(ref.load().mass_kg) + " kg" : "") << "\n  peaks: u1 "
     << pk.u1_mps << " m/s, du1 " << pk.du1_mps2 << " m/s^2, u6 " << pk.u6_radps << " rad/s, du6 " << pk.du6_radps2
     << " rad/s^2\n";
  if (r.feasibility) {
    const FeasibilityReport& feas = *r.feasibility;
    os << "  feasibility for " << r.params_source << " (mu " << r.friction_coefficient
       << "):\n    peak feed-forward current: left " << feas.peak_current_A[0] << " A at " << feas.peak_current_t_s[0]
       << " s, right " << feas.peak_current_A[1] << " A at " << feas.peak_current_t_s[1] << " s (RMS "
       << feas.rms_current_A[0] << ", " << feas.rms_current_A[1] << " A)\n    peak DAC: " << feas.peak_dac_V[0]
       << ", " << feas.peak_dac_V[1] << " V\n    peak side force: " << feas.peak_side_force_N[0] << ", "
       << feas.peak_side_force_N[1] << " N\n    peak vertical load / static: " << feas.peak_vertical_load_ratio[0]
       << ", " << feas.peak_vertical_load_ratio[1] << "\n    peak traction / (mu Q3): " << feas.peak_slip_ratio[0]
       << ", " << feas.peak_slip_ratio[1] << "\n";
    for (const FeasibilityProblem& p : feas.problems) os << "    PROBLEM: " << p.message << "\n";
    if (feas.problems.empty()) os << "    feasible\n";
  }
  return os.str();
}

Json ToJson(const ScoreResult& r) {
  const MotionSummary& m = r.motion;
  return Json{{"log", r.log_source},
              {"trajectory", r.trajectory},
              {"controller", r.controller},
              {"samples", r.samples},
              {"indices", r.tracking_defined ? ToJson(r.indices) : Json(nullptr)},
              {"motion", Json{{"duration_s", m.duration_s},
                              {"distance_m", m.distance_m},
                              {"net_path_m", m.net_path_m},
                              {"heading_change_rad", m.heading_change_rad},
                              {"peak_speed_mps", m.peak_speed_mps},
                              {"peak_yaw_rate_radps", m.peak_yaw_rate_radps}}},
              {"warnings", r.warnings}};
}

std::string FormatText(const ScoreResult& r) {
  if (!r.tracking_defined) {
    const MotionSummary& m = r.motion;
    std::ostringstream os;
    os << r.log_source << ": no desired trajectory (" << r.samples
       << " samples): tracking indices are not defined (pass --trajectory NAME to score against one)\n"
       << "  dead-reckoned motion: " << m.duration_s << " s, " << m.distance_m << " m travelled (net "
       << m.net_path_m << " m), heading change " << m.heading_change_rad << " rad, peak speed " << m.peak_speed_mps
       << " m/s, peak yaw rate " << m.peak_yaw_rate_radps << " rad/s\n";
    return os.str();
  }
  std::ostringstream title;
  title << r.log_source << ": " << (r.controller.empty() ? "?" : r.controller) << " on " << r.trajectory << " ("
        << r.samples << " samples)";
  return FormatIndicesTable(r.indices, title.str());
}

Json ToJson(const SimulateResult& r) {
  const PlantState& end = r.run.states.back();
  return Json{{"log", r.log_path},
              {"samples", r.run.log.size()},
              {"final", Json{{"x_m", end.x_m}, {"y_m", end.y_m}, {"psi_rad", end.psi_rad}, {"s_m", end.s_m}}},
              {"peak_current_A", LeftRight(r.run.peak_current_A)},
              {"peak_clamped_samples", r.run.peak_clamped_samples},
              {"over_continuous_samples", r.run.over_continuous_samples}};
}

std::string FormatText(const SimulateResult& r) {
  const PlantState& end = r.run.states.back();
  std::ostringstream os;
  os << "simulated " << r.run.log.size() << " samples (" << r.run.log.size() * r.period_s << " s) of "
     << r.params_source << "\n  final pose: x " << end.x_m << " m, y " << end.y_m << " m, heading " << end.psi_rad
     << " rad, path " << end.s_m << " m\n  peak current: left " << r.run.peak_current_A[0] << " A, right "
     << r.run.peak_current_A[1] << " A; samples over the continuous limit: " << r.run.over_continuous_samples
     << ", clamped at the peak: " << r.run.peak_clamped_samples << "\n  log: " << r.log_path << "\n";
  return os.str();
}

Json ToJson(const TuneResult& t, const std::string& trajectory, const std::string& params) {
  Json rms = Json::array();
  for (std::size_t i = 0; i < t.scan_kp.size(); ++i) rms.push_back(t.scan_clamped[i] > 0 ? Json() : Json(t.scan_rms_m[i]));
  return Json{{"trajectory", trajectory},
              {"params", params},
              {"gains", Json{{"kp", t.gains.kp}, {"kd", t.gains.kd}, {"units", "PD: kp N m/rad, kd N m s/rad; CT: kp 1/s^2, kd 1/s"}}},
              {"rms_path_error_m", t.rms_path_error_m},
              {"runs", t.runs},
              {"scan", Json{{"kp", t.scan_kp}, {"rms_path_error_m", rms}, {"dac_clamped_samples", t.scan_clamped}}}};
}

std::string FormatText(const TuneResult& t, const std::string& trajectory, const std::string& params,
                       double kd_over_kp) {
  std::ostringstream os;
  os.precision(6);
  os << "PD on " << trajectory << " (" << params << "), Kd/Kp = " << kd_over_kp << "\n  scan:\n";
  for (std::size_t i = 0; i < t.scan_kp.size(); ++i) {
    os << "    Kp " << t.scan_kp[i] << "  RMS path error "
       << (t.scan_clamped[i] > 0 ? std::string("inadmissible (DAC clamp at ") + std::to_string(t.scan_clamped[i]) + " samples)"
                                 : FormatNumber(t.scan_rms_m[i]) + " m")
       << "\n";
  }
  os << "  minimum: Kp = " << t.gains.kp << " N m/rad, Kd = " << t.gains.kd << " N m s/rad, RMS path error "
     << t.rms_path_error_m << " m (" << t.runs << " runs)\n";
  return os.str();
}

Json ToJson(const CompareResult& r, const CompareSources& s) {
  Json results = Json::array();
  for (const auto& run : r.runs) {
    results.push_back(Json{{"trajectory", run.trajectory},
                           {"controller", run.controller},
                           {"params", ParamSetName(run.params)},
                           {"indices", ToJson(run.indices)},
                           {"dac_clamped_samples", run.dac_clamped_samples},
                           {"peak_current_A", run.peak_current_A}});
  }
  return Json{{"plant", s.plant},
              {"plant_is_model", s.plant_is_model},
              {"before", s.before},
              {"after", s.after},
              {"results", results}};
}

std::string FormatCompareTables(const CompareResult& r, const CompareOptions& o, const CompareSources& s) {
  std::ostringstream os;
  os << "Tracking on the plant " << s.plant << (s.plant_is_model ? " (an identified MODEL, not the robot: "
                                                                   "the before/after differences are predictions)" : "")
     << "\n  before = controllers built from " << s.before << "\n  after  = controllers built from " << s.after
     << "\n  oracle = controllers built from the plant's own parameters (the best these controllers can do)\n"
     << "  same seeds for the three; errors from dead reckoning of the logged encoder angles (thesis Tables 8.1-8.4)\n";
  for (const auto& t : o.trajectories) {
    os << "\n" << t << "              path length [mm]       |   forward speed [mm/s]     |      heading [mrad]        |    yaw rate [mrad/s]\n"
       << "  ctrl  params       RMS      max       ss |      RMS      max       ss |      RMS      max       ss |      RMS      max       ss\n";
    for (const auto& c : o.controllers)
      for (ParamSet p : kSets)
        if (const CompareRun* run = r.Find(t, c, p)) os << CompareRow(*run);
    os << "  RMS path error ratios:";
    for (const auto& c : o.controllers) {
      const CompareRun* b = r.Find(t, c, ParamSet::kBefore);
      const CompareRun* a = r.Find(t, c, ParamSet::kAfter);
      const CompareRun* q = r.Find(t, c, ParamSet::kOracle);
      if (!b || !a || !q) continue;
      os << "  " << c << " after/before " << Ratio(a->indices.path_length_m.rms, b->indices.path_length_m.rms)
         << ", after/oracle " << Ratio(a->indices.path_length_m.rms, q->indices.path_length_m.rms) << ";";
    }
    os << "\n";
    for (const auto& run : r.runs)
      if (run.trajectory == t && run.dac_clamped_samples > 0)
        os << "  note: " << run.controller << " " << ParamSetName(run.params) << " held the DAC at its limit for "
           << run.dac_clamped_samples << " samples\n";
  }
  return os.str();
}

}  // namespace wmrid::control
