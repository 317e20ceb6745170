// wmrid trajectory: a desired trajectory (preset, spec or table): its peaks, its DESIGN.md §4
// table, its feasibility for a parameter set, and the §6.3 stretch to 90 % of the continuous
// current limit.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "common.hpp"
#include "option_checks.hpp"
#include "wmrid/control/feasibility.hpp"
#include "wmrid/control/reference.hpp"
#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/params_io.hpp"

namespace wmrid::app {

Json FeasibilityJson(const FeasibilityReport& f);  // cmd_run.cpp

namespace {

// The longest table `--out` writes: 10,000,000 rows (about 3 GB of text).
constexpr double kMaxTableRows = 1e7;

struct TrajArgs {
  std::string trajectory, params, calibration, out;
  double period_s = 0;  // without --period: the parameter file's, else 0.1 s
  bool period_given = false;
  double mu = FeasibilityOptions{}.friction_coefficient;
  double fraction = 0.9;
  bool stretch = false;
  bool json = false;
};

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

std::string TableText(const Reference& ref, const RobotConfig* cfg, double T, const std::string& command) {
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

void RunTrajectory(const TrajArgs& a, const std::string& command) {
  if (!a.out.empty()) {
    CheckOutputsAreNotInputs({{"trajectory", a.trajectory}, {"--params", a.params}, {"--calibration", a.calibration}},
                             {{"--out", a.out}});
  }
  Reference ref = LoadReference(a.trajectory);
  std::unique_ptr<RobotConfig> cfg;
  if (!a.params.empty()) {
    cfg = std::make_unique<RobotConfig>(ReadParams(a.params));
    if (!a.calibration.empty()) ApplyParamOverlay(a.calibration, *cfg);
    ApplyLoad(ref.load(), cfg.get());
    std::string why;
    if (!cfg->physical.IsValid(&why)) throw BadArgument(a.params + ": key '" + why + "': out of its domain");
  } else if (a.stretch) {
    throw BadArgument("--stretch needs --params (the inverse dynamics gives the currents)");
  }
  if (!(a.fraction > 0 && a.fraction <= 1)) throw BadArgument("--fraction must be in (0, 1]");
  if (a.period_given && (!(a.period_s > 0) || !std::isfinite(a.period_s))) {
    throw BadArgument("--period " + ShowValue(a.period_s) + ": must be a finite number of seconds > 0");
  }
  const double T = a.period_given ? a.period_s : cfg ? cfg->control.period_s : 0.1;
  if (!a.out.empty()) {
    const double rows = std::ceil(ref.duration_s() / T - 1e-9) + 1;
    if (!(rows <= kMaxTableRows)) {
      std::ostringstream os;
      os << "--out " << a.out << ": trajectory " << a.trajectory << " of " << ref.duration_s() << " s at a period of " << T
         << " s would be " << rows
         << " rows (about " << rows * 300 / 1e9 << " GB of text), more than the limit of " << kMaxTableRows
         << " rows (check --period and the trajectory's duration)";
      throw BadArgument(os.str());
    }
  }

  Json j = Json::Object();
  std::ostringstream os;
  if (a.stretch) {
    if (!ref.trajectory()) throw BadArgument("--stretch needs a preset or a spec, not a table");
    const StretchResult s = StretchToCurrentLimit(cfg->physical, *ref.trajectory(), a.fraction);
    j["stretch"]["factor"] = s.factor;
    j["stretch"]["original_duration_s"] = ref.duration_s();
    j["stretch"]["duration_s"] = s.duration_s;
    j["stretch"]["peak_current_A"] = s.peak_current_A;
    j["stretch"]["target_current_A"] = s.target_current_A;
    os << "stretched " << ref.name() << " from " << ref.duration_s() << " s to " << s.duration_s << " s (factor "
       << s.factor << "): peak feed-forward current " << s.peak_current_A << " A <= " << a.fraction * 100
       << " % of the continuous limit (" << s.target_current_A << " A)\n";
    ref = Reference(ScaleDuration(*ref.trajectory(), s.factor));
  }
  const TrajectoryPeaks pk = Peaks(ref);
  j["trajectory"] = ref.name();
  j["duration_s"] = ref.duration_s();
  j["path_length_m"] = ref.At(ref.duration_s()).s_m;
  j["peak"]["u1_mps"] = pk.u1_mps;
  j["peak"]["du1_mps2"] = pk.du1_mps2;
  j["peak"]["u6_radps"] = pk.u6_radps;
  j["peak"]["du6_radps2"] = pk.du6_radps2;
  os << "trajectory " << ref.name() << ": " << ref.duration_s() << " s, path " << ref.At(ref.duration_s()).s_m
     << " m" << (ref.load().present ? ", load " + FormatNumber(ref.load().mass_kg) + " kg" : "") << "\n  peaks: u1 "
     << pk.u1_mps << " m/s, du1 " << pk.du1_mps2 << " m/s^2, u6 " << pk.u6_radps << " rad/s, du6 " << pk.du6_radps2
     << " rad/s^2\n";
  FeasibilityReport feas;
  if (cfg) {
    FeasibilityOptions fo;
    fo.friction_coefficient = a.mu;
    fo.dac_range_V = cfg->sensors.dac_range_V;
    try {
      feas = CheckFeasibility(cfg->physical, ref, fo);
    } catch (const std::invalid_argument& e) {
      throw BadArgument(a.trajectory + ": " + e.what());
    }
    j["feasibility"] = FeasibilityJson(feas);
    os << "  feasibility for " << a.params << " (mu " << a.mu << "):\n    peak feed-forward current: left "
       << feas.peak_current_A[0] << " A at " << feas.peak_current_t_s[0] << " s, right " << feas.peak_current_A[1]
       << " A at " << feas.peak_current_t_s[1] << " s (RMS " << feas.rms_current_A[0] << ", "
       << feas.rms_current_A[1] << " A)\n    peak DAC: " << feas.peak_dac_V[0] << ", " << feas.peak_dac_V[1]
       << " V\n    peak side force: " << feas.peak_side_force_N[0] << ", " << feas.peak_side_force_N[1]
       << " N\n    peak vertical load / static: " << feas.peak_vertical_load_ratio[0] << ", "
       << feas.peak_vertical_load_ratio[1] << "\n    peak traction / (mu Q3): " << feas.peak_slip_ratio[0] << ", "
       << feas.peak_slip_ratio[1] << "\n";
    for (const FeasibilityProblem& p : feas.problems) os << "    PROBLEM: " << p.message << "\n";
    if (feas.problems.empty()) os << "    feasible\n";
  }
  if (!a.out.empty()) {
    WriteFileAtomic(a.out, TableText(ref, cfg.get(), T, command));
    j["table"] = a.out;
    os << "  table: " << a.out << "\n";
  }
  if (a.json) PrintJson(j);
  else Say(false, os.str());
  if (cfg && !feas.feasible()) {
    throw NoResult("trajectory " + ref.name() + " is infeasible for " + a.params + " (" +
                   std::to_string(feas.problems.size()) + " problems)");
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
      "--period", [a](const double& v) { a->period_s = v; a->period_given = true; },
      "table period [s] (default: the parameter file's, else 0.1)");
  sub->add_option("--mu", a->mu, "tire-floor friction coefficient for the slip check (default 0.6)");
  sub->add_flag("--stretch", a->stretch, "stretch the duration until the peak feed-forward current is at most --fraction of the continuous limit (§6.3)");
  sub->add_option("--fraction", a->fraction, "fraction of the continuous current limit for --stretch (default 0.9)");
  sub->add_flag("--json", a->json, "print a JSON object on stdout");
  sub->callback([a] {
    std::string cmd = "wmrid trajectory " + a->trajectory + (a->params.empty() ? "" : " --params " + a->params) +
                      (a->stretch ? " --stretch" : "") + (a->out.empty() ? "" : " --out " + a->out);
    RunTrajectory(*a, cmd);
  });
}

}  // namespace wmrid::app
