#include "wmrid/report/demo_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <sstream>

#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/models/dynamics.hpp"
#include "wmrid/report/html.hpp"

namespace wmrid::report {
namespace {

std::string Num(double v, int sig = 5) {
  char b[48];
  std::snprintf(b, sizeof b, "%.*g", sig, v);
  return b;
}

// Values of every schema key of a config, by dotted name with [i] for vector entries.
std::map<std::string, double> Flatten(const RobotConfig& c) {
  std::map<std::string, double> out;
  RobotParams<double> p = c.physical;
  ForEachPhysical(p, [&](const char* name, double* v, int n, Domain) {
    for (int i = 0; i < n; ++i) out[n == 1 ? name : std::string(name) + "[" + std::to_string(i) + "]"] = v[i];
  });
  return out;
}

std::map<std::string, double> FlattenStd(const ParamStd& s) {
  std::map<std::string, double> out;
  for (const auto& [k, v] : s.std)
    for (std::size_t i = 0; i < v.size(); ++i) out[v.size() == 1 ? k : k + "[" + std::to_string(i) + "]"] = v[i];
  return out;
}

std::string Z(double value, double target, double sigma) {
  if (!(sigma > 0)) return "";
  char b[32];
  std::snprintf(b, sizeof b, "%+.2f", (value - target) / sigma);
  return b;
}

std::string Pct(double value, double target) {
  if (target == 0) return "";
  char b[32];
  std::snprintf(b, sizeof b, "%+.2f %%", 100 * (value - target) / target);
  return b;
}

}  // namespace

std::string FormatSummaryTable(const SummaryTable& t) {
  std::vector<std::size_t> w(t.header.size(), 0);
  for (std::size_t i = 0; i < t.header.size(); ++i) w[i] = t.header[i].size();
  for (const auto& r : t.rows)
    for (std::size_t i = 0; i < r.size() && i < w.size(); ++i) w[i] = std::max(w[i], r[i].size());
  std::ostringstream os;
  os << t.title << "\n";
  auto line = [&](const std::vector<std::string>& cells) {
    os << " ";
    for (std::size_t i = 0; i < w.size(); ++i) {
      const std::string c = i < cells.size() ? cells[i] : "";
      if (i == 0) os << ' ' << c << std::string(w[i] - c.size(), ' ');
      else os << "  " << std::string(w[i] - c.size(), ' ') << c;
    }
    os << "\n";
  };
  line(t.header);
  for (const auto& r : t.rows) line(r);
  for (const auto& n : t.notes) os << "  " << n << "\n";
  return os.str();
}

SummaryTable CalibrationSummary(const RobotConfig& nominal, const RobotConfig& truth, const RobotConfig& calibrated,
                                const ParamStd& st, const std::string& label) {
  const auto n = Flatten(nominal), t = Flatten(truth), f = Flatten(calibrated);
  SummaryTable tab;
  tab.title = "Calibration: bench coefficients +- sigma (" + label + ")";
  tab.header = {"coefficient", "thesis App. B", "truth (synthetic)", "fitted", "sigma", "z vs App. B", "z vs truth"};
  for (const auto& [key, sigma] : FlattenStd(st)) {
    if (key.find("peak_current") != std::string::npos) continue;
    const bool thesis_has = key.find("torque_constant") == std::string::npos;  // K_t: derived, not in App. B
    tab.rows.push_back({key, thesis_has ? Num(n.at(key)) : "(not given)", Num(t.at(key)), Num(f.at(key), 6),
                        Num(sigma, 2), thesis_has ? Z(f.at(key), n.at(key), sigma) : "", Z(f.at(key), t.at(key), sigma)});
  }
  tab.notes.push_back("left drive = AMP_A / Set_A, right = AMP_B / Set_B; sigma from ceres::Covariance scaled by the "
                      "residual variance; the bench data are synthetic, generated from truth.yaml (App. B lines and curves)");
  return tab;
}

SummaryTable IdentificationSummary(const RobotConfig& nominal, const RobotConfig& truth, const id::IdentifyResult& r,
                                   const std::string& label, std::vector<std::string>* remarks) {
  const ParamStd& st = r.fit.identified_std;
  const RobotConfig& id = r.fit.identified;
  const auto n = Flatten(nominal), t = Flatten(truth), v = Flatten(id);
  SummaryTable tab;
  tab.title = "Identification: parameters +- sigma (" + label + ")";
  tab.header = {"parameter", "nominal", "truth", "identified", "sigma", "error vs truth", "z vs truth"};
  // Base combinations first, with the sigma the identification gives them.
  std::map<std::string, std::pair<double, double>> json_params;
  for (const auto* estimates : {&r.fit.parameters, &r.fit.base})
    for (const auto& e : *estimates) json_params[e.name] = {e.value, e.std};
  if (remarks) {
    for (const auto& name : r.not_identifiable)
      remarks->push_back("not identifiable from these runs (held at its nominal value): " + name);
    for (const auto& w : r.warnings) remarks->push_back(w.kind + ": " + w.message);
  }
  struct Base {
    const char* name;
    double (*f)(const RobotParams<double>&);
  };
  const Base bases[] = {
      {"base.effective_mass_kg", [](const RobotParams<double>& p) { return EffectiveMass(p); }},
      {"base.effective_yaw_inertia_kgm2", [](const RobotParams<double>& p) { return EffectiveYawInertia(p); }},
      {"base.load_first_moment_kgm", [](const RobotParams<double>& p) { return LoadFirstMoment(p); }},
      {"base.load_swing_inertia_kgm2", [](const RobotParams<double>& p) { return LoadSwingInertia(p); }},
      {"base.load_pendulum_frequency_radps", [](const RobotParams<double>& p) { return LoadPendulumFrequency(p); }},
  };
  for (const auto& b : bases) {
    const double vn = b.f(nominal.physical), vt = b.f(truth.physical), vi = b.f(id.physical);
    const auto it = json_params.find(b.name);
    const double s = it != json_params.end() ? it->second.second : NAN;
    tab.rows.push_back({b.name, Num(vn), Num(vt), Num(vi, 6), s == 0 ? "held" : std::isfinite(s) ? Num(s, 2) : "", Pct(vi, vt),
                        std::isfinite(s) ? Z(vi, vt, s) : ""});
  }
  for (const auto& [key, sigma] : FlattenStd(st)) {
    if (key.rfind("drive.", 0) == 0) continue;  // the calibration's, not identified here
    tab.rows.push_back({key, Num(n.at(key)), Num(t.at(key)), Num(v.at(key), 6), Num(sigma, 2), Pct(v.at(key), t.at(key)),
                        Z(v.at(key), t.at(key), sigma)});
  }
  tab.notes.push_back("sigma: " + r.sigma_includes);
  tab.notes.push_back("truth.yaml is the answer key of the synthetic data; on a real robot only the nominal column exists");
  return tab;
}

SummaryTable TrackingSummary(const CompareResult& r, const CompareOptions& o) {
  SummaryTable tab;
  tab.title = "Tracking: RMS path-length error [mm], controllers from nominal (before), identified (after), truth (oracle)";
  tab.header = {"trajectory", "controller", "before", "after", "oracle", "after/before", "after/oracle", "acceptance"};
  for (const auto& t : o.trajectories) {
    for (const auto& c : o.controllers) {
      const CompareRun* b = r.Find(t, c, ParamSet::kBefore);
      const CompareRun* a = r.Find(t, c, ParamSet::kAfter);
      const CompareRun* q = r.Find(t, c, ParamSet::kOracle);
      if (!b || !a || !q) continue;
      const double eb = b->indices.path_length_m.rms, ea = a->indices.path_length_m.rms, eq = q->indices.path_length_m.rms;
      std::string check;
      const bool near_oracle = ea <= std::max(1.15 * eq, eq + 0.002);
      if (c == "FF") check = (ea <= eb / 3 && near_oracle) ? "pass" : "FAIL";
      else if (c == "CT") check = near_oracle ? "pass" : "FAIL";
      char rb[32], ra[32];
      std::snprintf(rb, sizeof rb, "%.2f", ea / eb);
      std::snprintf(ra, sizeof ra, "%.2f", ea / eq);
      tab.rows.push_back({t, c, Num(1e3 * eb, 3), Num(1e3 * ea, 3), Num(1e3 * eq, 3), rb, ra, check});
    }
  }
  tab.notes.push_back("acceptance: FF after <= before/3 and after <= max(1.15 oracle, oracle + 2 mm); CT after <= "
                      "max(1.15 oracle, oracle + 2 mm); same seeds for the three parameter sets");
  return tab;
}

namespace {

// The tables of the report, built once.
struct DemoTables {
  SummaryTable calibration, identification, tracking;
  std::vector<std::string> identification_remarks;
  std::string thesis_pattern, compare_text;
};

DemoTables Tables(const DemoResult& r) {
  DemoTables t;
  t.calibration = CalibrationSummary(r.nominal, r.truth, r.calibrated, r.calibration_std, r.calibration_file);
  t.identification =
      IdentificationSummary(r.nominal, r.truth, r.identification, r.identified_file, &t.identification_remarks);
  t.tracking = TrackingSummary(r.compare, r.compare_options);
  t.thesis_pattern = CheckThesisPattern(r.compare).summary;
  t.compare_text = control::FormatCompareTables(r.compare, r.compare_options, r.compare_sources);
  return t;
}

// The headline lines at the top of the report, from the tables themselves.
std::vector<std::string> Headlines(const DemoTables& t) {
  std::vector<std::string> lines;
  int pass = 0, checks = 0;
  for (const auto& row : t.tracking.rows)
    if (!row.back().empty()) checks++, pass += row.back() == "pass";
  lines.push_back("Tracking: " + std::to_string(pass) + " of " + std::to_string(checks) +
                  " before/after acceptance checks pass (FF to a third of its nominal error and within 15 % or 2 mm "
                  "of the oracle; CT within 15 % or 2 mm of its oracle).");
  for (const auto& row : t.identification.rows)
    if (row[0] == "base.effective_mass_kg" || row[0] == "base.effective_yaw_inertia_kgm2" ||
        row[0] == "tire.rolling_coefficient")
      lines.push_back("Identified " + row[0] + " = " + row[3] + " +- " + row[4] + " (nominal " + row[1] + ", truth " +
                      row[2] + ", error " + row[5] + ").");
  lines.push_back(t.thesis_pattern.substr(0, t.thesis_pattern.find(" Ratios:")));
  return lines;
}

// The figures the report shows, relative to its folder.
struct Figures {
  std::vector<std::string> calibration, identification, compare;
};

Figures FindFigures(const DemoResult& r, const std::string& folder) {
  namespace fs = std::filesystem;
  Figures f;
  std::error_code ec;
  const fs::path dir = fs::path(folder) / "calibration";
  if (fs::is_directory(dir, ec))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".png") f.calibration.push_back(fs::relative(e.path(), folder).generic_string());
  std::sort(f.calibration.begin(), f.calibration.end());
  for (const char* run : {"LC_2_FF_equation_error", "LC_2_FF_simulation", "swing_release_simulation"}) {
    const fs::path p = fs::path(folder) / "identification" / (std::string(run) + ".png");
    if (fs::exists(p)) f.identification.push_back(fs::relative(p, folder).generic_string());
  }
  for (const auto& p : r.compare_plots) f.compare.push_back("compare/" + p);
  return f;
}

}  // namespace

std::string FormatDemoSummary(const DemoResult& result) {
  const DemoTables t = Tables(result);
  return FormatSummaryTable(t.calibration) + "\n" + FormatSummaryTable(t.identification) + "\n" +
         FormatSummaryTable(t.tracking) + "\n" + t.thesis_pattern + "\n";
}

void WriteDemoReport(const DemoResult& result, const std::string& folder) {
  const DemoTables in = Tables(result);
  const Figures plots = FindFigures(result, folder);
  report::HtmlReport h("wmrid: CONCIC III calibration, identification and re-scored tracking");
  auto caption = [](const std::string& path) {
    std::string c = std::filesystem::path(path).stem().string();
    std::replace(c.begin(), c.end(), '_', ' ');
    return c + " (" + path + ")";
  };
  auto table = [&](const SummaryTable& t) {
    h.Table(t.header, t.rows, t.title, 1);
    for (const auto& n : t.notes) h.Paragraph(n);
  };
  h.Note("Every measurement in this report is SYNTHETIC: the bench data and the logged runs were simulated from "
         "datasets/concic3/truth.yaml (the thesis's own hypothesis made concrete: inertia at nominal/1.2, tire "
         "friction x2), with the commands and seeds in each data folder's README. Re-scoring runs the controllers on " +
         std::string(result.compare_sources.plant_is_model ? "an IDENTIFIED MODEL standing in for the robot: the before/after differences "
                                         "are predictions, not measurements." :
                                         "that same truth plant, which a real robot would replace."));
  h.Heading("Summary");
  h.List(Headlines(in));
  h.Heading("What was measured");
  h.List({"Bench calibrations (thesis App. B): DAC voltage against amplifier current for AMP_A and AMP_B, ramped up "
          "and down in both polarities; voltage-mode no-load runs of Set_A and Set_B forward and reverse (voltage, "
          "current, hand-tachometer wheel speed).",
          "Logged runs (10 Hz): SL_1, SL_2, LC_1, LC_2 under PD, FF and CT built from the nominal parameters, plus a "
          "swing-release run with the robot at rest. Columns: encoder wheel angles, DAC volts, current read-back, swing "
          "angle."});
  h.Heading("1. Calibration");
  table(in.calibration);
  for (const auto& p : plots.calibration) h.Image(p, caption(p), 800);
  h.Heading("2. Identification");
  table(in.identification);
  if (!in.identification_remarks.empty()) {
    h.Heading("What the data can and cannot determine", 3);
    h.List(in.identification_remarks);
  }
  h.Paragraph("Measured against model for a lane change under FF, and the free swing; every run's plots are in "
              "identification/ beside this report, with identification.txt.");
  for (const auto& p : plots.identification) h.Image(p, caption(p), 900);
  h.Heading("3. Tracking before and after");
  table(in.tracking);
  h.Heading("The thesis's explanation, tested", 3);
  h.Paragraph(in.thesis_pattern);
  for (const auto& p : plots.compare) h.Image(p, caption(p), 1000);
  h.Heading("Full tracking tables (thesis layout)", 3);
  h.Preformatted(in.compare_text);
  h.Heading("Assumptions");
  h.List({"The model is the thesis's Eq. 3.74 with the departures listed in the project README (wheel loads with the "
          "traction moment, smoothed friction signs below 1 mm/s).",
          "Controllers use one set of gains for all (thesis §8.2.2), tuned on SL_1 on the nominal model.",
          "Known limit: the equation-error sigma underestimates the seed-to-seed spread of the estimates (about 0.6 "
          "of it for the effective mass, C_f, D_f and the load mass over 50 seeds, measured with "
          "wmrid_bench_identification --seeds 50); read the intervals as optimistic.",
          "The torque constant comes from the no-load bench runs (V - I R_a = K_t w): currents alone cannot separate "
          "mass from torque constant.",
          "Generated in " + Num(result.seconds, 3) + " s by `wmrid demo`."});
  WriteFileAtomic((std::filesystem::path(folder) / "report.html").string(), h.Render());
}

}  // namespace wmrid::report
