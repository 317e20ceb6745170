#include "wmrid/control/jobs.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/error.hpp"

namespace wmrid::control {
namespace {

// A number as the user would write it back ("nan", "-10", "1e+09"), for messages.
std::string Show(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

TrajectoryPeaks Peaks(const Reference& ref) {
  if (ref.trajectory()) return FindPeaks(*ref.trajectory());
  TrajectoryPeaks p;
  for (double t = 0; t <= ref.duration_s() + 1e-9; t += 0.01) {
    const DesiredState d = ref.At(t);
    p.u1_mps = std::max(p.u1_mps, std::abs(d.u1_mps));
    p.du1_mps2 = std::max(p.du1_mps2, std::abs(d.du1_mps2));
    p.u6_radps = std::max(p.u6_radps, std::abs(d.u6_radps));
    p.du6_radps2 = std::max(p.du6_radps2, std::abs(d.du6_radps2));
  }
  return p;
}

std::string TableCsv(const Reference& ref, const RobotConfig* cfg, double T, const std::string& command) {
  std::vector<std::pair<std::string, std::string>> meta = {{"format", "wmrid-desired-trajectory 1"},
                                                           {"trajectory", ref.name()},
                                                           {"control_period_s", FormatNumber(T)},
                                                           {"synthetic", "computed: " + command}};
  if (ref.load().present) {
    meta.emplace_back("load_mass_kg", FormatNumber(ref.load().mass_kg));
    meta.emplace_back("load_arm_length_m", FormatNumber(ref.load().arm_length_m));
    meta.emplace_back("load_pivot_height_m", FormatNumber(ref.load().pivot_height_m));
  }
  std::vector<std::string> header = {"t_s", "s_m", "psi_rad", "u1_mps", "u6_radps", "du1_mps2", "du6_radps2", "x_m", "y_m"};
  std::vector<std::vector<double>> cols;
  if (ref.trajectory()) {
    const double r = cfg ? cfg->physical.geometry.wheel_radius_m : 1.0;
    const double b = cfg ? cfg->physical.geometry.half_track_m : 1.0;
    const TrajectoryTable t = Sample(*ref.trajectory(), r, b, T);
    cols = {t.t_s, t.s_m, t.psi_rad, t.u1_mps, t.u6_radps, t.du1_mps2, t.du6_radps2, t.x_m, t.y_m};
    if (cfg) {
      for (const char* h : {"theta_left_rad", "theta_right_rad", "dtheta_left_radps", "dtheta_right_radps",
                            "ddtheta_left_radps2", "ddtheta_right_radps2"}) {
        header.emplace_back(h);
      }
      for (const auto* c : {&t.theta_left_rad, &t.theta_right_rad, &t.dtheta_left_radps, &t.dtheta_right_radps,
                            &t.ddtheta_left_radps2, &t.ddtheta_right_radps2}) {
        cols.push_back(*c);
      }
    }
  } else {
    cols.assign(9, {});
    const int n = static_cast<int>(std::ceil(ref.duration_s() / T - 1e-9)) + 1;
    for (int k = 0; k < n; ++k) {
      const DesiredState d = ref.At(k * T);
      const double v[9] = {k * T, d.s_m, d.psi_rad, d.u1_mps, d.u6_radps, d.du1_mps2, d.du6_radps2, d.x_m, d.y_m};
      for (int j = 0; j < 9; ++j) cols[j].push_back(v[j]);
    }
  }
  return FormatCsv(meta, header, cols);
}

// The first sample at which either DAC channel sits at its end code, or -1.
double FirstDacClamp(const RobotConfig& plant, const RunLog& log) {
  const double lsb = 2 * plant.sensors.dac_range_V / std::ldexp(1.0, static_cast<int>(plant.sensors.dac_bits));
  for (std::size_t i = 0; i < log.size(); ++i) {
    if (std::abs(log.dac_left_V[i]) >= plant.sensors.dac_range_V - 1.5 * lsb ||
        std::abs(log.dac_right_V[i]) >= plant.sensors.dac_range_V - 1.5 * lsb) {
      return log.t_s[i];
    }
  }
  return -1;
}

}  // namespace

void RequireValidParams(const RobotConfig& config, const std::string& source) {
  std::string why;
  if (!config.physical.IsValid(&why)) throw std::invalid_argument(source + ": key '" + why + "': out of its domain");
}

RunOutcome RunController(const RunRequest& q) {
  if (!q.reference) throw std::invalid_argument("RunController: no reference trajectory");
  const Reference& ref = *q.reference;
  RobotConfig plant = q.plant;
  RobotConfig est = q.controller_params;
  ApplyLoad(ref.load(), &plant);
  ApplyLoad(ref.load(), &est);
  RequireValidParams(plant, q.plant_source);
  RequireValidParams(est, q.controller_source);
  if (std::abs(plant.control.period_s - est.control.period_s) > 1e-12 * plant.control.period_s) {
    throw std::invalid_argument("control.period_s differs between " + q.plant_source + " and " + q.controller_source);
  }
  if (!(q.settle_s >= 0) || !std::isfinite(q.settle_s)) {
    throw std::invalid_argument("--settle " + Show(q.settle_s) + ": must be a finite number of seconds >= 0");
  }
  if (!(q.gains.kp > 0) || !std::isfinite(q.gains.kp)) {
    throw std::invalid_argument("--kp " + Show(q.gains.kp) + ": must be a finite gain > 0");
  }
  if (!(q.gains.kd >= 0) || !std::isfinite(q.gains.kd)) {
    throw std::invalid_argument("--kd " + Show(q.gains.kd) + ": must be a finite gain >= 0");
  }
  if (!(q.friction_coefficient > 0) || !std::isfinite(q.friction_coefficient)) {
    throw std::invalid_argument("--mu " + Show(q.friction_coefficient) + ": must be a finite coefficient > 0");
  }
  try {
    RunSamples(ref.duration_s(), plant.control.period_s, q.settle_s);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("--trajectory " + (q.reference_source.empty() ? ref.name() : q.reference_source) +
                                " with --settle " + Show(q.settle_s) + ": " + e.what());
  }

  RunOutcome out;
  out.controller = q.controller;
  out.gains = q.gains;
  out.trajectory = ref.name();
  out.duration_s = ref.duration_s();
  out.settle_s = q.settle_s;
  out.log_path = q.log_path;
  out.plant_source = q.plant_source;
  out.controller_source = q.controller_source;

  // What the controller's own model says about the trajectory (§4.3, §6.2): refuse an
  // infeasible one unless asked to run it anyway.
  FeasibilityOptions fo;
  fo.friction_coefficient = q.friction_coefficient;
  fo.dac_range_V = est.sensors.dac_range_V;
  out.feasibility = CheckFeasibility(est.physical, ref, fo);
  if (!out.feasibility.feasible()) {
    std::string msg = "trajectory " + ref.name() + " is infeasible for " + q.controller_source + ":";
    for (const FeasibilityProblem& p : out.feasibility.problems) msg += "\n  " + p.message;
    if (!q.force) {
      throw NoUsableResult(msg + "\n(stretch it with `wmrid trajectory --stretch`, or pass --force to run it anyway)");
    }
    out.warnings.push_back(msg + "\n(running anyway: --force)");
  }

  const double T = plant.control.period_s;
  out.samples = RunSamples(ref.duration_s(), T, q.settle_s);
  auto ctrl = MakeController(q.controller, est, ref, q.gains, out.samples);
  const DesiredColumns desired = MakeDesiredColumns(ref, T, out.samples);
  RunOptions o;
  o.seed = q.seed;
  o.samples = out.samples;
  o.trajectory = ref.name();
  o.synthetic_note = "simulated: " + q.command_line;
  o.desired = &desired;
  out.run = RunClosedLoop(plant, *ctrl, o);
  RunLog& log = out.run.log;
  auto meta = [&](const std::string& k, const std::string& v) { log.extra_metadata.emplace_back(k, v); };
  meta("plant_params", q.plant_source);
  meta("controller_params", q.controller_source);
  if (!q.calibration_source.empty()) meta("calibration", q.calibration_source);
  meta("gain_kp", FormatNumber(q.gains.kp));
  meta("gain_kd", FormatNumber(q.gains.kd));
  // The geometry the controller dead-reckons with, so `wmrid score` can use the log alone.
  meta("wheel_radius_m", FormatNumber(est.physical.geometry.wheel_radius_m));
  meta("half_track_m", FormatNumber(est.physical.geometry.half_track_m));
  meta("dac_clamped_samples", std::to_string(out.run.dac_clamped_samples));

  if (q.controller == ControllerKind::kFF) {
    const auto& ff = static_cast<const FeedForwardController&>(*ctrl).table();
    out.ff_table = ff;
    out.ff_table_path = q.ff_table_path;
    out.ff_table_csv = FormatCsv({{"format", "wmrid-feedforward-table 1"},
                                  {"trajectory", ref.name()},
                                  {"controller_params", q.controller_source},
                                  {"control_period_s", FormatNumber(T)},
                                  {"synthetic", "computed: " + q.command_line}},
                                 {"t_s", "dac_left_V", "dac_right_V"}, {ff.t_s, ff.dac_left_V, ff.dac_right_V});
  }
  out.indices = ScoreRun(log, est.physical.geometry.wheel_radius_m, est.physical.geometry.half_track_m);
  if (out.run.dac_clamped_samples > 0) {
    out.first_dac_clamp_t_s = FirstDacClamp(plant, log);
    std::ostringstream os;
    os << "the controller drove the plant into the DAC clamp (+-" << plant.sensors.dac_range_V << " V) at "
       << out.run.dac_clamped_samples << " of " << out.samples << " samples, first at t = " << out.first_dac_clamp_t_s
       << " s; the log records it (dac_clamped_samples)";
    out.warnings.push_back(os.str());
  }
  if (out.run.peak_clamped_samples > 0) {
    out.warnings.push_back("the amplifier current was clamped at its peak limit at " +
                           std::to_string(out.run.peak_clamped_samples) + " samples");
  }
  return out;
}

TrajectoryReport DescribeTrajectory(const TrajectoryRequest& q) {
  if (!q.reference) throw std::invalid_argument("DescribeTrajectory: no reference trajectory");
  TrajectoryReport out;
  out.reference = q.reference;
  out.params_source = q.params_source;
  out.friction_coefficient = q.friction_coefficient;
  out.fraction = q.fraction;
  std::optional<RobotConfig> cfg = q.params;
  if (cfg) {
    ApplyLoad(q.reference->load(), &*cfg);
    RequireValidParams(*cfg, q.params_source);
  } else if (q.stretch) {
    throw std::invalid_argument("--stretch needs --params (the inverse dynamics gives the currents)");
  }
  if (!(q.fraction > 0 && q.fraction <= 1)) throw std::invalid_argument("--fraction must be in (0, 1]");
  if (q.period_s && (!(*q.period_s > 0) || !std::isfinite(*q.period_s))) {
    throw std::invalid_argument("--period " + Show(*q.period_s) + ": must be a finite number of seconds > 0");
  }
  out.period_s = q.period_s ? *q.period_s : cfg ? cfg->control.period_s : 0.1;
  out.original_duration_s = q.reference->duration_s();
  if (q.table) {
    const double rows = std::ceil(q.reference->duration_s() / out.period_s - 1e-9) + 1;
    if (!(rows <= kMaxTableRows)) {
      std::ostringstream os;
      os << "--out: trajectory " << (q.reference_source.empty() ? q.reference->name() : q.reference_source) << " of " << q.reference->duration_s() << " s at a period of "
         << out.period_s << " s would be " << rows << " rows (about " << rows * 300 / 1e9
         << " GB of text), more than the limit of " << kMaxTableRows
         << " rows (check --period and the trajectory's duration)";
      throw std::invalid_argument(os.str());
    }
  }
  if (q.stretch) {
    if (!q.reference->trajectory()) throw std::invalid_argument("--stretch needs a preset or a spec, not a table");
    out.stretch = StretchToCurrentLimit(cfg->physical, *q.reference->trajectory(), q.fraction);
    out.reference = Reference(ScaleDuration(*q.reference->trajectory(), out.stretch->factor));
  }
  const Reference& ref = *out.reference;
  out.peaks = Peaks(ref);
  if (cfg) {
    FeasibilityOptions fo;
    fo.friction_coefficient = q.friction_coefficient;
    fo.dac_range_V = cfg->sensors.dac_range_V;
    try {
      out.feasibility = CheckFeasibility(cfg->physical, ref, fo);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument((q.reference_source.empty() ? ref.name() : q.reference_source) + ": " + e.what());
    }
  }
  if (q.table) out.table_csv = TableCsv(ref, cfg ? &*cfg : nullptr, out.period_s, q.command_line);
  return out;
}

ScoreResult ScoreLog(const ScoreRequest& q) {
  double r = 0, b = 0;
  if (q.wheel_radius_m && q.half_track_m) {
    r = *q.wheel_radius_m;
    b = *q.half_track_m;
  } else if (!LogGeometry(q.log, &r, &b)) {
    throw std::invalid_argument(q.log_source +
                                ": metadata 'wheel_radius_m' and 'half_track_m' are missing; pass --params for the "
                                "geometry to dead-reckon with");
  }
  if (q.log.size() < 2) throw std::invalid_argument(q.log_source + ": the log needs at least 2 rows to be scored");
  ScoreResult out;
  out.motion = SummarizeMotion(q.log, r, b);
  out.tracking_defined = q.reference || q.log.has_desired();
  out.reference_source = q.reference_source.empty() && q.reference ? q.reference->name() : q.reference_source;
  if (q.reference) {
    // A reference that contradicts the log's metadata is probably the wrong one.
    const Reference& ref = *q.reference;
    if (!q.log.trajectory.empty() && q.log.trajectory != ref.name()) {
      out.warnings.push_back("--trajectory " + out.reference_source + " is '" + ref.name() + "' but " + q.log_source +
                             " was run on '" + q.log.trajectory + "' (metadata 'trajectory')");
    }
    const double logged_s = q.log.t_s.empty() ? 0.0 : q.log.t_s.back();
    if (logged_s + q.log.control_period_s < ref.duration_s()) {
      std::ostringstream os;
      os << "--trajectory " << out.reference_source << " lasts " << ref.duration_s() << " s but " << q.log_source
         << " ends at " << logged_s << " s: the indices cover only part of it";
      out.warnings.push_back(os.str());
    }
  }
  out.log_source = q.log_source;
  out.trajectory = q.reference ? q.reference->name() : q.log.trajectory;
  out.controller = q.log.controller;
  out.samples = q.log.size();
  if (!out.tracking_defined) return out;
  if (q.reference) {
    // An explicit reference wins over the log's own columns.
    RunLog scored = q.log;
    scored.s_d_m.clear();
    scored.psi_d_rad.clear();
    scored.u1_d_mps.clear();
    scored.u6_d_radps.clear();
    out.indices = ScoreRun(scored, r, b, &*q.reference);
  } else {
    out.indices = ScoreRun(q.log, r, b);
  }
  return out;
}

void CheckCommandTimes(const std::vector<double>& t_s, const std::vector<int>& row_line, double T,
                       const std::string& commands_source, const std::string& plant_source) {
  for (std::size_t i = 0; i < t_s.size(); ++i) {
    if (std::abs(t_s[i] - static_cast<double>(i) * T) > 1e-6 * T * static_cast<double>(i + 1)) {
      std::ostringstream os;
      os << "t_s must run 0, " << T << ", " << 2 * T << ", ... at the control period of " << plant_source
         << " (control.period_s = " << T << "); found " << t_s[i];
      throw InputError(commands_source, i < row_line.size() ? row_line[i] : 0, 1, "t_s", os.str());
    }
  }
}

double OpenLoopSamples(std::size_t table_rows, double settle_s, double T) {
  if (!(settle_s >= 0) || !std::isfinite(settle_s)) {
    throw std::invalid_argument("--settle " + Show(settle_s) + ": must be a finite number of seconds >= 0");
  }
  const double samples = static_cast<double>(table_rows) + std::round(settle_s / T);
  if (!(samples <= kMaxRunSamples)) {
    std::ostringstream os;
    os << "--settle " << settle_s << ": the run would have " << samples << " samples at the period of " << T
       << " s (about " << samples * 1e3 / 1e9 << " GB), more than the limit of " << kMaxRunSamples;
    throw std::invalid_argument(os.str());
  }
  return samples;
}

std::string DacRangeWarning(const std::vector<double>& v, const std::string& column, double range_V,
                            const std::vector<int>& row_line, const std::string& commands_source) {
  std::size_t outside = 0, worst = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (std::abs(v[i]) > range_V) {
      if (outside++ == 0 || std::abs(v[i]) > std::abs(v[worst])) worst = i;
    }
  }
  if (outside == 0) return "";
  std::ostringstream os;
  os << commands_source << ": " << outside << " of " << v.size() << " values of " << column
     << " are outside the DAC range of +-" << range_V << " V (the largest, " << v[worst] << " V, at line "
     << (worst < row_line.size() ? row_line[worst] : 0) << "): the DAC writes its end code, so those samples are clamped";
  return os.str();
}

SimulateResult Simulate(const SimulateRequest& q) {
  RobotConfig cfg = q.params;
  if (q.no_load) cfg.physical.load.present = false;
  const double T = cfg.control.period_s;
  if (q.dac_left_V.size() != q.t_s.size() || q.dac_right_V.size() != q.t_s.size()) {
    throw std::invalid_argument("Simulate: the command columns differ in length");
  }
  CheckCommandTimes(q.t_s, q.row_line, T, q.commands_source, q.params_source);
  const double samples = OpenLoopSamples(q.t_s.size(), q.settle_s, T);
  SimulateResult out;
  // The DAC writes its end code for anything beyond its range: say so instead of simulating a
  // different command silently.
  for (const auto& [column, name] : {std::pair{&q.dac_left_V, "dac_left_V"}, std::pair{&q.dac_right_V, "dac_right_V"}}) {
    const std::string w = DacRangeWarning(*column, name, cfg.sensors.dac_range_V, q.row_line, q.commands_source);
    if (!w.empty()) out.warnings.push_back(w);
  }
  ReplayController ctrl(q.dac_left_V, q.dac_right_V);
  RunOptions o;
  o.seed = q.seed;
  o.samples = static_cast<int>(samples);
  o.trajectory = "open-loop:" + q.commands_source;
  o.synthetic_note = "simulated: " + q.command_line;
  if (q.initial_swing_rad != 0) {
    if (!cfg.physical.load.present) {
      throw std::invalid_argument("--initial-swing needs a load (the parameter file has load.present: 0)");
    }
    o.initial.swing_rad = q.initial_swing_rad;
  }
  out.run = RunClosedLoop(cfg, ctrl, o);
  out.log_path = q.log_path;
  out.params_source = q.params_source;
  out.period_s = T;
  return out;
}

void CheckTuneOptions(const TuneOptions& o) {
  if (o.scan_points < 3 || o.scan_points > kMaxScanPoints) {
    throw std::invalid_argument("--points " + std::to_string(o.scan_points) + ": must be between 3 and " +
                                std::to_string(kMaxScanPoints) + " (each point is one or two closed-loop runs)");
  }
  if (!(o.kp_min > 0) || !std::isfinite(o.kp_min)) throw std::invalid_argument("--kp-min: must be a positive number");
  if (!(o.kp_max > o.kp_min) || !std::isfinite(o.kp_max)) {
    throw std::invalid_argument("--kp-max " + Show(o.kp_max) + ": must be larger than --kp-min " + Show(o.kp_min));
  }
  if (!(o.kd_over_kp > 0) || !std::isfinite(o.kd_over_kp)) {
    throw std::invalid_argument("--ratio " + Show(o.kd_over_kp) + ": Kd / Kp must be a positive number");
  }
  if (!(o.inertia_check_scale > 0) || !std::isfinite(o.inertia_check_scale)) {
    throw std::invalid_argument("--inertia-check: must be a positive number");
  }
}

}  // namespace wmrid::control
