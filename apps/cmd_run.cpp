// wmrid run: one closed-loop run of a Chapter 4 controller, built from estimated parameters, on a
// plant, along a desired trajectory; writes the run log (and FF's feed-forward table).
// wmrid tune-gains: the §8.2.2 gain choice (PD tuned for minimum RMS path error, Kd / Kp fixed).
#include <cmath>
#include <sstream>

#include "common.hpp"
#include "option_checks.hpp"
#include "wmrid/control/controllers.hpp"
#include "wmrid/control/feasibility.hpp"
#include "wmrid/control/scores.hpp"
#include "wmrid/control/tuning.hpp"
#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/datasets/run_log.hpp"

namespace wmrid::app {

// Shared with cmd_trajectory.cpp and cmd_score.cpp.
Json IndicesJson(const TrackingIndices& x);
Json FeasibilityJson(const FeasibilityReport& f);

Json IndicesJson(const TrackingIndices& x) {
  Json j = Json::Object();
  auto put = [&](const char* name, const ErrorIndex& e) {
    j[name]["rms"] = e.rms;
    j[name]["max"] = e.max;
    j[name]["ss"] = e.ss;
  };
  put("path_length_m", x.path_length_m);
  put("forward_speed_mps", x.forward_speed_mps);
  put("heading_rad", x.heading_rad);
  put("yaw_rate_radps", x.yaw_rate_radps);
  return j;
}

Json FeasibilityJson(const FeasibilityReport& f) {
  Json j = Json::Object();
  auto pair = [&](const char* key, const double v[2]) {
    j[key]["left"] = v[0];
    j[key]["right"] = v[1];
  };
  pair("peak_current_A", f.peak_current_A);
  pair("peak_current_t_s", f.peak_current_t_s);
  pair("rms_current_A", f.rms_current_A);
  pair("peak_dac_V", f.peak_dac_V);
  pair("peak_side_force_N", f.peak_side_force_N);
  pair("static_vertical_load_N", f.static_vertical_load_N);
  pair("peak_vertical_load_ratio", f.peak_vertical_load_ratio);
  pair("peak_slip_ratio", f.peak_slip_ratio);
  Json probs = Json::Array();
  for (const FeasibilityProblem& p : f.problems) {
    Json q = Json::Object();
    q["kind"] = p.kind;
    q["wheel"] = p.wheel;
    q["t_s"] = p.t_s;
    q["value"] = p.value;
    q["limit"] = p.limit;
    q["duration_s"] = p.duration_s;
    q["message"] = p.message;
    probs.Push(q);
  }
  j["problems"] = probs;
  return j;
}

namespace {

struct RunArgs {
  std::string plant, controller = "PD", controller_params, calibration, trajectory, log, ff_table;
  std::uint64_t seed = 1;
  double settle_s = 10.0;
  double mu = FeasibilityOptions{}.friction_coefficient;
  double kp = kThesisGains.kp, kd = kThesisGains.kd;
  bool force = false;
  bool json = false;
};

std::string FfTablePath(const std::string& log) {
  const std::string suffix = ".csv";
  if (log.size() > suffix.size() && log.compare(log.size() - suffix.size(), suffix.size(), suffix) == 0) {
    return log.substr(0, log.size() - suffix.size()) + "_ff_table.csv";
  }
  return log + "_ff_table.csv";
}

void RequireValid(const RobotConfig& c, const std::string& path) {
  std::string why;
  if (!c.physical.IsValid(&why)) throw BadArgument(path + ": key '" + why + "': out of its domain");
}

void RunRun(const RunArgs& a, const std::string& command_line) {
  const ControllerKind kind = ParseControllerKind(a.controller);
  std::vector<NamedPath> outputs = {{"--log", a.log}};
  if (kind == ControllerKind::kFF) {
    outputs.push_back({a.ff_table.empty() ? "the feed-forward table" : "--ff-table",
                       a.ff_table.empty() ? FfTablePath(a.log) : a.ff_table});
  }
  CheckOutputsAreNotInputs({{"--plant", a.plant},
                            {"--controller-params", a.controller_params},
                            {"--calibration", a.calibration},
                            {"--trajectory", a.trajectory}},
                           outputs);
  RobotConfig plant = ReadParams(a.plant);
  RobotConfig est = ReadParams(a.controller_params);
  if (!a.calibration.empty()) ApplyParamOverlay(a.calibration, est);
  const Reference ref = LoadReference(a.trajectory);
  ApplyLoad(ref.load(), &plant);
  ApplyLoad(ref.load(), &est);
  RequireValid(plant, a.plant);
  RequireValid(est, a.controller_params);
  if (std::abs(plant.control.period_s - est.control.period_s) > 1e-12 * plant.control.period_s) {
    throw BadArgument("control.period_s differs between " + a.plant + " and " + a.controller_params);
  }
  if (!(a.settle_s >= 0) || !std::isfinite(a.settle_s)) {
    throw BadArgument("--settle " + ShowValue(a.settle_s) + ": must be a finite number of seconds >= 0");
  }
  if (!(a.kp > 0) || !std::isfinite(a.kp)) throw BadArgument("--kp " + ShowValue(a.kp) + ": must be a finite gain > 0");
  if (!(a.kd >= 0) || !std::isfinite(a.kd)) throw BadArgument("--kd " + ShowValue(a.kd) + ": must be a finite gain >= 0");
  if (!(a.mu > 0) || !std::isfinite(a.mu)) throw BadArgument("--mu " + ShowValue(a.mu) + ": must be a finite coefficient > 0");
  try {
    RunSamples(ref.duration_s(), plant.control.period_s, a.settle_s);
  } catch (const std::invalid_argument& e) {
    throw BadArgument(std::string("--trajectory ") + a.trajectory + " with --settle " + ShowValue(a.settle_s) +
                      ": " + e.what());
  }

  // What the controller's own model says about the trajectory (§4.3, §6.2): refuse an
  // infeasible one unless asked to run it anyway.
  FeasibilityOptions fo;
  fo.friction_coefficient = a.mu;
  fo.dac_range_V = est.sensors.dac_range_V;
  const FeasibilityReport feas = CheckFeasibility(est.physical, ref, fo);
  if (!feas.feasible()) {
    std::string msg = "trajectory " + ref.name() + " is infeasible for " + a.controller_params + ":";
    for (const FeasibilityProblem& p : feas.problems) msg += "\n  " + p.message;
    if (!a.force) throw NoResult(msg + "\n(stretch it with `wmrid trajectory --stretch`, or pass --force to run it anyway)");
    Progress("wmrid: warning: " + msg + "\n(running anyway: --force)");
  }

  const double T = plant.control.period_s;
  const int n = RunSamples(ref.duration_s(), T, a.settle_s);
  const Gains gains{a.kp, a.kd};
  auto ctrl = MakeController(kind, est, ref, gains, n);
  const DesiredColumns desired = MakeDesiredColumns(ref, T, n);
  RunOptions o;
  o.seed = a.seed;
  o.samples = n;
  o.trajectory = ref.name();
  o.synthetic_note = "simulated: " + command_line;
  o.desired = &desired;
  RunResult r = RunClosedLoop(plant, *ctrl, o);
  RunLog& log = r.log;
  auto meta = [&](const std::string& k, const std::string& v) { log.extra_metadata.emplace_back(k, v); };
  meta("plant_params", a.plant);
  meta("controller_params", a.controller_params);
  if (!a.calibration.empty()) meta("calibration", a.calibration);
  meta("gain_kp", FormatNumber(a.kp));
  meta("gain_kd", FormatNumber(a.kd));
  // The geometry the controller dead-reckons with, so `wmrid score` can use the log alone.
  meta("wheel_radius_m", FormatNumber(est.physical.geometry.wheel_radius_m));
  meta("half_track_m", FormatNumber(est.physical.geometry.half_track_m));
  meta("dac_clamped_samples", std::to_string(r.dac_clamped_samples));

  std::string ff_path;
  std::string ff_text;
  if (kind == ControllerKind::kFF) {
    const auto& ff = static_cast<const FeedForwardController&>(*ctrl).table();
    ff_path = a.ff_table.empty() ? FfTablePath(a.log) : a.ff_table;
    ff_text = FormatCsv({{"format", "wmrid-feedforward-table 1"},
                         {"trajectory", ref.name()},
                         {"controller_params", a.controller_params},
                         {"control_period_s", FormatNumber(T)},
                         {"synthetic", "computed: " + command_line}},
                        {"t_s", "dac_left_V", "dac_right_V"}, {ff.t_s, ff.dac_left_V, ff.dac_right_V});
  }
  const std::string log_text = FormatRunLog(log);
  if (!ff_path.empty()) WriteFileAtomic(ff_path, ff_text);
  WriteFileAtomic(a.log, log_text);

  const TrackingIndices idx = ScoreRun(log, est.physical.geometry.wheel_radius_m, est.physical.geometry.half_track_m);
  double first_clamp = -1;
  for (std::size_t i = 0; i < log.size() && r.dac_clamped_samples > 0; ++i) {
    const double lsb = 2 * plant.sensors.dac_range_V / std::ldexp(1.0, static_cast<int>(plant.sensors.dac_bits));
    if (std::abs(log.dac_left_V[i]) >= plant.sensors.dac_range_V - 1.5 * lsb ||
        std::abs(log.dac_right_V[i]) >= plant.sensors.dac_range_V - 1.5 * lsb) {
      first_clamp = log.t_s[i];
      break;
    }
  }
  if (r.dac_clamped_samples > 0) {
    std::ostringstream os;
    os << "wmrid: warning: the controller drove the plant into the DAC clamp (+-" << plant.sensors.dac_range_V
       << " V) at " << r.dac_clamped_samples << " of " << n << " samples, first at t = " << first_clamp
       << " s; the log records it (dac_clamped_samples)";
    Progress(os.str());
  }
  if (r.peak_clamped_samples > 0) {
    Progress("wmrid: warning: the amplifier current was clamped at its peak limit at " +
             std::to_string(r.peak_clamped_samples) + " samples");
  }
  if (a.json) {
    Json j = Json::Object();
    j["log"] = a.log;
    if (!ff_path.empty()) j["ff_table"] = ff_path;
    j["trajectory"] = ref.name();
    j["controller"] = ControllerName(kind);
    j["samples"] = n;
    j["gains"]["kp"] = a.kp;
    j["gains"]["kd"] = a.kd;
    j["gains"]["units"] = kind == ControllerKind::kCT || kind == ControllerKind::kJCT
                              ? "kp 1/s^2, kd 1/s (resolved acceleration)"
                              : "kp N m/rad, kd N m s/rad (wheel torque)";
    j["peak_dac_V"]["left"] = r.peak_dac_V[0];
    j["peak_dac_V"]["right"] = r.peak_dac_V[1];
    j["peak_current_A"]["left"] = r.peak_current_A[0];
    j["peak_current_A"]["right"] = r.peak_current_A[1];
    j["dac_clamped_samples"] = r.dac_clamped_samples;
    j["peak_clamped_samples"] = r.peak_clamped_samples;
    j["over_continuous_samples"] = r.over_continuous_samples;
    j["feasibility"] = FeasibilityJson(feas);
    j["indices"] = IndicesJson(idx);
    PrintJson(j);
  } else {
    std::ostringstream os;
    os << "ran " << ControllerName(kind) << " on " << ref.name() << ": " << n << " samples (" << ref.duration_s()
       << " s + " << a.settle_s << " s settling), plant " << a.plant << ", controller parameters "
       << a.controller_params << "\n  peak |DAC|: left " << r.peak_dac_V[0] << " V, right " << r.peak_dac_V[1]
       << " V; peak current: left " << r.peak_current_A[0] << " A, right " << r.peak_current_A[1]
       << " A; samples at the DAC clamp: " << r.dac_clamped_samples << "\n  log: " << a.log << "\n";
    if (!ff_path.empty()) os << "  feed-forward table: " << ff_path << "\n";
    os << FormatIndicesTable(idx, "tracking indices (from the log, dead reckoning):");
    Say(false, os.str());
  }
}

struct TuneArgs {
  std::string params, trajectory = "SL_1";
  TuneOptions opt;
  bool json = false;
};

void RunTune(const TuneArgs& a) {
  if (a.opt.scan_points < 3 || a.opt.scan_points > kMaxScanPoints) {
    throw BadArgument("--points " + std::to_string(a.opt.scan_points) + ": must be between 3 and " +
                      std::to_string(kMaxScanPoints) + " (each point is one or two closed-loop runs)");
  }
  if (!(a.opt.kp_min > 0) || !std::isfinite(a.opt.kp_min)) throw BadArgument("--kp-min: must be a positive number");
  if (!(a.opt.kp_max > a.opt.kp_min) || !std::isfinite(a.opt.kp_max)) {
    throw BadArgument("--kp-max " + ShowValue(a.opt.kp_max) + ": must be larger than --kp-min " +
                      ShowValue(a.opt.kp_min));
  }
  if (!(a.opt.kd_over_kp > 0) || !std::isfinite(a.opt.kd_over_kp)) {
    throw BadArgument("--ratio " + ShowValue(a.opt.kd_over_kp) + ": Kd / Kp must be a positive number");
  }
  if (!(a.opt.inertia_check_scale > 0) || !std::isfinite(a.opt.inertia_check_scale)) {
    throw BadArgument("--inertia-check: must be a positive number");
  }
  RobotConfig cfg = ReadParams(a.params);
  const Reference ref = LoadReference(a.trajectory);
  ApplyLoad(ref.load(), &cfg);
  RequireValid(cfg, a.params);
  const TuneResult t = TuneGains(cfg, cfg, ref, a.opt);
  if (a.json) {
    Json j = Json::Object();
    j["trajectory"] = ref.name();
    j["params"] = a.params;
    j["gains"]["kp"] = t.gains.kp;
    j["gains"]["kd"] = t.gains.kd;
    j["gains"]["units"] = "PD: kp N m/rad, kd N m s/rad; CT: kp 1/s^2, kd 1/s";
    j["rms_path_error_m"] = t.rms_path_error_m;
    j["runs"] = t.runs;
    j["scan"]["kp"] = Json::Array(t.scan_kp);
    Json rms = Json::Array();
    for (std::size_t i = 0; i < t.scan_kp.size(); ++i) rms.Push(t.scan_clamped[i] > 0 ? Json() : Json(t.scan_rms_m[i]));
    j["scan"]["rms_path_error_m"] = rms;
    j["scan"]["dac_clamped_samples"] = Json::Array(t.scan_clamped);
    PrintJson(j);
  } else {
    std::ostringstream os;
    os.precision(6);
    os << "PD on " << ref.name() << " (" << a.params << "), Kd/Kp = " << a.opt.kd_over_kp << "\n  scan:\n";
    for (std::size_t i = 0; i < t.scan_kp.size(); ++i) {
      os << "    Kp " << t.scan_kp[i] << "  RMS path error "
         << (t.scan_clamped[i] > 0 ? std::string("inadmissible (DAC clamp at ") + std::to_string(t.scan_clamped[i]) + " samples)"
                                   : FormatNumber(t.scan_rms_m[i]) + " m")
         << "\n";
    }
    os << "  minimum: Kp = " << t.gains.kp << " N m/rad, Kd = " << t.gains.kd << " N m s/rad, RMS path error "
       << t.rms_path_error_m << " m (" << t.runs << " runs)\n";
    Say(false, os.str());
  }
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
  AddSeedOption(sub, "--seed", &a->seed, "seed of the floor disturbance and sensor noise");
  sub->add_option("--settle", a->settle_s, "seconds the loop runs on after the trajectory (default 10, §7.3.1)");
  sub->add_option("--mu", a->mu, "tire-floor friction coefficient for the slip check (default 0.6)");
  sub->add_option("--kp", a->kp, "override Kp (default: the tuned one; N m/rad, or 1/s^2 for CT/JCT)");
  sub->add_option("--kd", a->kd, "override Kd (N m s/rad, or 1/s for CT/JCT)");
  sub->add_flag("--force", a->force, "run even if the trajectory is infeasible for the controller's parameters");
  sub->add_flag("--json", a->json, "print a JSON summary on stdout");
  sub->callback([a] {
    std::ostringstream cmd;
    cmd << "wmrid run --plant " << a->plant << " --controller " << a->controller << " --controller-params "
        << a->controller_params << (a->calibration.empty() ? "" : " --calibration " + a->calibration)
        << " --trajectory " << a->trajectory << " --log " << a->log << " --seed " << a->seed;
    if (a->settle_s != 10.0) cmd << " --settle " << a->settle_s;
    if (a->kp != kThesisGains.kp) cmd << " --kp " << a->kp;
    if (a->kd != kThesisGains.kd) cmd << " --kd " << a->kd;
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
