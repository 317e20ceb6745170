// wmrid identify: logged runs -> identified parameter file (+ std), JSON summary, text report, plots.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <set>
#include <sstream>

#include "common.hpp"
#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/datasets/run_log.hpp"
#include "wmrid/identification/identify.hpp"
#include "wmrid/identification/output_error.hpp"
#include "wmrid/report/plot.hpp"

namespace wmrid::app {
namespace {

namespace fs = std::filesystem;

struct IdentifyArgs {
  std::string params, calibration, log_dir, method = "equation-error", config, current, out, report;
  std::vector<std::string> logs, hold_out;
  bool json = false;
};

constexpr int kAcfLags = 10;
const char* const kResidualChannels[3] = {"wheel_left", "wheel_right", "swing"};

struct RunData {
  std::string name;
  RunLog log;
  bool used = false;
  int index = -1;  // into the conditioned runs it belongs to
  id::Simulation identified, nominal;
  std::vector<double> acf[3];
  int acf_n[3] = {0, 0, 0};
  double whitened_rms[3] = {NAN, NAN, NAN};
};

std::vector<std::string> CollectLogs(const IdentifyArgs& a) {
  std::vector<std::string> logs = a.logs;
  if (!a.log_dir.empty()) {
    std::error_code ec;
    if (!fs::is_directory(a.log_dir, ec)) throw BadArgument("--log-dir " + a.log_dir + ": not a folder");
    std::vector<std::string> found;
    for (const auto& e : fs::directory_iterator(a.log_dir))
      if (e.is_regular_file() && e.path().extension() == ".csv") found.push_back(e.path().string());
    std::sort(found.begin(), found.end());
    if (found.empty()) throw BadArgument("--log-dir " + a.log_dir + ": no *.csv run log in the folder");
    // A hold-out run found in the folder is held out, not fitted.
    std::set<std::string> held;
    for (const auto& h : a.hold_out) held.insert(fs::weakly_canonical(h, ec).string());
    for (const auto& f : found)
      if (!held.count(fs::weakly_canonical(f, ec).string())) logs.push_back(f);
  }
  if (logs.empty()) throw BadArgument("no run log to fit: give --log F (repeatable) or --log-dir DIR");
  return logs;
}

std::string Num(double v, int prec = 6) {
  if (!std::isfinite(v)) return "n/a";
  std::ostringstream os;
  os << std::setprecision(prec) << v;
  return os.str();
}

std::string UniqueName(const std::string& path, std::set<std::string>* taken) {
  std::string base = fs::path(path).stem().string();
  if (base.empty()) base = "run";
  std::string name = base;
  for (int i = 2; taken->count(name); ++i) name = base + "_" + std::to_string(i);
  taken->insert(name);
  return name;
}

Json EstimateJson(const id::Estimate& e) {
  Json j = Json::Object();
  j["value"] = e.value;
  j["std"] = e.std;
  j["nominal"] = e.nominal;
  j["estimated"] = e.estimated;
  j["identifiable"] = e.identifiable;
  if (e.estimated) {
    Json iv = Json::Array();
    iv.Push(e.value - 1.96 * e.std);
    iv.Push(e.value + 1.96 * e.std);
    j["interval95"] = iv;
    j["relative_std"] = e.value != 0 ? e.std / std::abs(e.value) : NAN;
  }
  if (!e.note.empty()) j["note"] = e.note;
  return j;
}

std::string EstimateLine(const id::Estimate& e) {
  std::ostringstream os;
  os << "  " << std::left << std::setw(36) << e.name << " ";
  if (e.estimated) {
    os << std::setw(26) << (Num(e.value) + " ± " + Num(e.std, 3)) << " nominal " << std::setw(11) << Num(e.nominal)
       << " 95 % [" << Num(e.value - 1.96 * e.std) << ", " << Num(e.value + 1.96 * e.std) << "]";
  } else {
    os << std::setw(26) << Num(e.value) << " nominal " << std::setw(11) << Num(e.nominal);
  }
  if (!e.note.empty()) os << "  (" << e.note << ")";
  os << "\n";
  return os.str();
}

double Rms(const std::vector<double>& v) {
  double s = 0;
  int n = 0;
  for (double x : v)
    if (std::isfinite(x)) s += x * x, ++n;
  return n > 0 ? std::sqrt(s / n) : NAN;
}

std::vector<double> Times(std::size_t n, double T) {
  std::vector<double> t(n);
  for (std::size_t k = 0; k < n; ++k) t[k] = static_cast<double>(k) * T;
  return t;
}

plot::Figure ResidualFigure(const RunData& d, const id::ConditionedRun& c, const id::RawResiduals& raw,
                            bool acceleration_form) {
  plot::Figure f;
  f.title = "equation error: " + d.name;
  const auto t = Times(c.size(), c.period_s);
  const std::vector<double>* meas[2] = {acceleration_form ? &c.al : &c.cur_l, acceleration_form ? &c.ar : &c.cur_r};
  const std::vector<double>* res[2] = {&raw.left, &raw.right};
  plot::Axes top;
  top.ylabel = acceleration_form ? "wheel acceleration (rad/s^2)" : "wheel current (A)";
  plot::Axes bottom;
  bottom.ylabel = acceleration_form ? "residual (rad/s^2)" : "residual (A)";
  bottom.xlabel = "time (s)";
  bottom.zero_line = true;
  const char* side[2] = {"left", "right"};
  for (int s = 0; s < 2; ++s) {
    plot::Series m, model, r;
    m.label = std::string("measured ") + side[s];
    model.label = std::string("model ") + side[s];
    model.style = plot::LineStyle::kDashed;
    r.label = side[s];
    for (std::size_t k = 0; k < c.size(); ++k) {
      const double e = (*res[s])[k];
      if (!std::isfinite(e)) continue;
      m.x.push_back(t[k]), m.y.push_back((*meas[s])[k]);
      model.x.push_back(t[k]), model.y.push_back((*meas[s])[k] - e);
      r.x.push_back(t[k]), r.y.push_back(e);
    }
    top.series.push_back(std::move(m));
    top.series.push_back(std::move(model));
    bottom.series.push_back(std::move(r));
  }
  if (c.swing) {
    f.panels.push_back(std::move(top));
    f.panels.push_back(std::move(bottom));
    plot::Axes sw;
    sw.ylabel = "swing residual (N m)";
    sw.xlabel = "time (s)";
    sw.zero_line = true;
    plot::Series s;
    s.label = "swing";
    for (std::size_t k = 0; k < c.size(); ++k)
      if (std::isfinite(raw.swing[k])) s.x.push_back(t[k]), s.y.push_back(raw.swing[k]);
    sw.series.push_back(std::move(s));
    f.panels.push_back(std::move(sw));
    f.height_ratios = {2, 1, 1};
    f.height = 900;
  } else {
    f.panels.push_back(std::move(top));
    f.panels.push_back(std::move(bottom));
    f.height_ratios = {2, 1};
  }
  bool empty = true;
  for (const auto& p : f.panels)
    for (const auto& s : p.series) empty = empty && s.x.empty();
  if (empty) f.panels.front().notes.push_back("no usable equation-error row in this run");
  return f;
}

// Output error: the angle residuals of the shooting segments (simulated - measured) and their
// innovations (the residuals whitened by the segment's covariance, unit variance when the noise
// model holds).
plot::Figure ShootingFigure(const RunData& d, const id::RawResiduals& raw, const std::vector<double>* innov[3]) {
  plot::Figure f;
  f.title = "output error (multiple shooting): " + d.name;
  const auto t = Times(raw.left.size(), d.log.control_period_s);
  auto series = [&t](std::string label, const std::vector<double>& v, double scale) {
    plot::Series s;
    s.label = std::move(label);
    for (std::size_t k = 0; k < v.size(); ++k)
      if (std::isfinite(v[k])) s.x.push_back(t[k]), s.y.push_back(scale * v[k]);
    return s;
  };
  plot::Axes angles;
  angles.ylabel = "angle residual (mrad)";
  angles.zero_line = true;
  angles.series = {series("left wheel", raw.left, 1e3), series("right wheel", raw.right, 1e3)};
  const bool swing = std::any_of(raw.swing.begin(), raw.swing.end(), [](double v) { return std::isfinite(v); });
  if (swing) angles.series.push_back(series("swing", raw.swing, 1e3));
  plot::Axes white;
  white.ylabel = "innovation (whitened)";
  white.xlabel = "time (s)";
  white.zero_line = true;
  white.series = {series("left wheel", *innov[id::kFitWheelLeft], 1), series("right wheel", *innov[id::kFitWheelRight], 1)};
  if (swing) white.series.push_back(series("swing", *innov[id::kFitSwing], 1));
  bool empty = true;
  for (const auto& s : angles.series) empty = empty && s.x.empty();
  if (empty) angles.notes.push_back("no shooting segment in this run (never moving, no swing)");
  f.panels = {std::move(angles), std::move(white)};
  f.height_ratios = {1, 1};
  return f;
}

plot::Figure SimulationFigure(const RunData& d) {
  plot::Figure f;
  f.title = "simulation under the logged DAC input: " + d.name + (d.used ? "" : " (held out)");
  const auto t = Times(d.log.size(), d.log.control_period_s);
  auto add_channel = [&](const std::string& ylabel, const std::vector<double>& y, int ch) {
    plot::Axes a;
    a.ylabel = ylabel;
    auto series = [&t](std::string label, const std::vector<double>& v) {
      plot::Series s;
      s.label = std::move(label);
      s.x = t;
      s.y = v;
      return s;
    };
    plot::Series sn = series("nominal (fit " + Num(d.nominal.fit_percent[ch], 4) + " %)", d.nominal.channel[ch]);
    sn.style = plot::LineStyle::kDashed;
    a.series = {series("measured", y),
                series("identified (fit " + Num(d.identified.fit_percent[ch], 4) + " %)", d.identified.channel[ch]), sn};
    f.panels.push_back(std::move(a));
  };
  add_channel("left wheel angle (rad)", d.log.wheel_left_rad, id::kFitWheelLeft);
  add_channel("right wheel angle (rad)", d.log.wheel_right_rad, id::kFitWheelRight);
  if (!d.identified.channel[id::kFitSwing].empty()) add_channel("swing angle (rad)", d.log.swing_rad, id::kFitSwing);
  f.panels.back().xlabel = "time (s)";
  f.height = 300 * static_cast<int>(f.panels.size()) + 100;
  return f;
}

int FiniteCount(const std::vector<double>& v) {
  return static_cast<int>(std::count_if(v.begin(), v.end(), [](double x) { return std::isfinite(x); }));
}

void RunIdentify(const IdentifyArgs& a) {
  const bool output_error = a.method == "output-error";
  RobotConfig reference = ReadParams(a.params);
  ApplyParamOverlay(a.calibration, reference);
  id::IdentifyConfig cfg = a.config.empty() ? id::DefaultConfig() : id::ReadIdentifyConfig(a.config);
  if (!a.current.empty()) cfg.current = a.current == "dac" ? id::CurrentSource::kDac : id::CurrentSource::kReadback;
  // A config naming a parameter the schema has but the table cannot take is bad input of the config.
  try {
    id::ParamTable check(reference.physical, cfg.parameters, cfg.distribution);
  } catch (const std::invalid_argument& e) {
    throw InputError(a.config.empty() ? "default config" : a.config, 0, 0, "parameters", e.what());
  }
  // The output error weights whole shooting segments by their covariance: a robust loss (which
  // Ceres applies per residual block) has no meaning there.
  if (output_error && cfg.robust_loss != "none")
    throw InputError(a.config.empty() ? "default config" : a.config, 0, 0, "robust_loss.type",
                     "'" + cfg.robust_loss + "' applies to the equation error only; --method output-error needs none");

  // Outputs must be writable before any work is done (and nothing is written on error).
  {
    std::error_code ec;
    const fs::path out_dir = fs::path(a.out).parent_path();
    if (!out_dir.empty() && !fs::is_directory(out_dir, ec)) throw BadArgument("--out " + a.out + ": folder " + out_dir.string() + " does not exist");
    if (!a.report.empty()) {
      const fs::path rp = fs::path(a.report);
      const fs::path parent = rp.has_parent_path() ? rp.parent_path() : fs::path(".");
      if (fs::exists(rp, ec) && !fs::is_directory(rp, ec)) throw BadArgument("--report " + a.report + ": exists and is not a folder");
      if (!fs::is_directory(parent, ec)) throw BadArgument("--report " + a.report + ": folder " + parent.string() + " does not exist");
    }
  }

  const std::vector<std::string> fit_paths = CollectLogs(a);
  std::vector<RunData> runs;
  std::set<std::string> taken;
  for (const auto& p : fit_paths) {
    RunData d;
    d.log = ReadRunLog(p);
    d.name = UniqueName(p, &taken);
    d.used = true;
    runs.push_back(std::move(d));
  }
  for (const auto& p : a.hold_out) {
    RunData d;
    d.log = ReadRunLog(p);
    d.name = UniqueName(p, &taken);
    runs.push_back(std::move(d));
  }
  std::vector<RunLog> used_logs, held_logs;
  for (auto& d : runs) {
    d.index = static_cast<int>(d.used ? used_logs.size() : held_logs.size());
    (d.used ? used_logs : held_logs).push_back(d.log);
  }
  const auto conditioned = id::ConditionRuns(used_logs, reference, cfg);
  (void)id::ConditionRuns(held_logs, reference, cfg);  // the same checks (robot, period, length) on held-out runs

  // The output error starts from the equation-error estimate (its not-identifiable parameters stay
  // fixed) and refines it; `start` is reported next to it.
  id::IdentifyResult start, res;
  try {
    start = id::EstimateEquationError(conditioned, reference, cfg);
    if (output_error) {
      res = id::EstimateOutputError(used_logs, reference, cfg, &start);
    } else {
      res = start;
    }
  } catch (const id::NotIdentifiable& e) {
    throw NoResult(std::string("not identifiable: ") + e.what());
  }

  // Validation by simulation, and the residual autocorrelation of the fitted runs.
  // A run's swing offset (the equation error's, which the output error holds): the sensor's, the
  // same for both parameter sets; none for held-out runs.
  auto swing_offset = [&start](const RunData& d, double none) {
    if (!d.used) return none;
    const auto i = static_cast<std::size_t>(d.index);
    return i < start.swing_offset_rad.size() && std::isfinite(start.swing_offset_rad[i]) ? start.swing_offset_rad[i] : none;
  };
  for (auto& d : runs) {
    d.identified = id::SimulateLoggedInput(d.log, res.identified, swing_offset(d, 0.0));
    d.nominal = id::SimulateLoggedInput(d.log, reference, swing_offset(d, 0.0));
    if (!d.used) continue;
    for (int c = 0; c < 3; ++c) {
      const auto& w = res.whitened[c][static_cast<std::size_t>(d.index)];
      d.acf[c] = id::Autocorrelation(w, kAcfLags, &d.acf_n[c]);
      d.whitened_rms[c] = Rms(w);
    }
  }

  const std::string current_text = cfg.current == id::CurrentSource::kDac
                                       ? "DAC command through the calibrated amplifier line (I = g V + o, clamped)"
                                       : "amplifier read-back (logged current columns)";

  // JSON (DESIGN.md §7).
  Json j = Json::Object();
  j["method"] = a.method;
  j["current"] = cfg.current == id::CurrentSource::kDac ? "dac" : "readback";
  j["out"] = a.out;
  for (const auto& e : res.parameters) j["parameters"][e.name] = EstimateJson(e);
  for (const auto& e : res.base) j["base"][e.name] = EstimateJson(e);
  // Output error: the equation-error start and, per estimated name, the difference of the methods
  // in their combined sigma (issue 5: both methods agree within their sigma).
  std::vector<std::string> agreement_lines;
  if (output_error) {
    Json st = Json::Object();
    st["method"] = "equation-error";
    for (const auto& e : start.parameters) st["parameters"][e.name] = EstimateJson(e);
    for (const auto& e : start.base) st["base"][e.name] = EstimateJson(e);
    j["start"] = st;
    Json ag = Json::Object();
    std::set<std::string> seen;  // a name can be both a table entry and a base combination
    for (const auto* list : {&res.parameters, &res.base})
      for (const auto& e : *list) {
        if (!e.estimated || !seen.insert(e.name).second) continue;
        const id::Estimate* q = nullptr;
        for (const auto* sl : {&start.parameters, &start.base})
          for (const auto& s2 : *sl)
            if (s2.name == e.name && s2.estimated) q = &s2;
        if (!q) continue;
        const double diff = e.value - q->value, comb = std::hypot(e.std, q->std);
        Json g = Json::Object();
        g["difference"] = diff;
        g["combined_std"] = comb;
        g["within_combined_std"] = std::abs(diff) <= comb;
        ag[e.name] = g;
        std::ostringstream os;
        os << "  " << std::left << std::setw(36) << e.name << " equation error " << std::setw(26)
           << (Num(q->value) + " ± " + Num(q->std, 3)) << " output - equation " << Num(diff / comb, 3) << " σ"
           << (std::abs(diff) <= comb ? "" : "  (outside the combined σ)") << "\n";
        agreement_lines.push_back(os.str());
      }
    j["agreement"] = ag;
  }
  std::vector<std::string> not_identifiable;  // a name can be both a table entry and a base combination
  for (const auto& n : res.not_identifiable)
    if (std::find(not_identifiable.begin(), not_identifiable.end(), n) == not_identifiable.end()) not_identifiable.push_back(n);
  j["not_identifiable"] = Json::Array(not_identifiable);
  j["directions"] = Json::Array(res.directions);
  j["warnings"] = Json::Array(res.warnings);
  {
    Json corr = Json::Object();
    corr["names"] = Json::Array(res.estimated_names);
    Json m = Json::Array();
    for (int r = 0; r < res.correlation.rows(); ++r) {
      Json row = Json::Array();
      for (int c = 0; c < res.correlation.cols(); ++c) row.Push(res.correlation(r, c));
      m.Push(row);
    }
    corr["matrix"] = m;
    j["correlation"] = corr;
    Json sv = Json::Array();
    for (int k = 0; k < res.singular_values.size(); ++k) sv.Push(res.singular_values[k]);
    j["relative_singular_values"] = sv;
  }
  j["fit"] = Json::Object();
  for (const auto& d : runs) {
    Json f = Json::Object();
    f["log"] = d.log.path;
    f["used"] = d.used;
    f["samples"] = d.log.size();
    if (d.used) {
      const auto i = static_cast<std::size_t>(d.index);
      const auto& c = conditioned[i];
      // Rows the estimate uses: equation-error residual rows, or rows the shooting segments measure.
      f["wheel_rows"] = output_error ? FiniteCount(res.residuals[i].left) : c.used_wheel;
      f["swing_rows"] = output_error ? FiniteCount(res.residuals[i].swing) : c.used_swing;
      if (std::isfinite(swing_offset(d, NAN))) {
        f["swing_offset_rad"]["value"] = start.swing_offset_rad[i];
        f["swing_offset_rad"]["std"] = start.swing_offset_std_rad[i];
      }
    }
    for (int ch = 0; ch < 3; ++ch) {
      if (ch == id::kFitSwing && d.identified.channel[ch].empty()) continue;
      f["fit_percent"]["identified"][id::kFitChannelNames[ch]] = d.identified.fit_percent[ch];
      f["fit_percent"]["nominal"][id::kFitChannelNames[ch]] = d.nominal.fit_percent[ch];
    }
    if (d.used) {
      for (int ch = 0; ch < 3; ++ch) {
        if (d.acf_n[ch] == 0) continue;
        Json ac = Json::Object();
        ac["rows"] = d.acf_n[ch];
        ac["whitened_rms"] = d.whitened_rms[ch];
        const double band = 1.96 / std::sqrt(static_cast<double>(d.acf_n[ch]));
        int outside = 0;
        Json lags = Json::Array();
        for (int h = 1; h <= kAcfLags; ++h) {
          lags.Push(d.acf[ch][static_cast<std::size_t>(h)]);
          outside += std::abs(d.acf[ch][static_cast<std::size_t>(h)]) > band;
        }
        ac["band95"] = band;
        ac["lags_1_to_10"] = lags;
        ac["lags_outside_band"] = outside;
        f["residual_autocorrelation"][kResidualChannels[ch]] = ac;
      }
    }
    j["fit"][d.name] = f;
  }
  {
    Json s = Json::Object();
    s["method"] = res.solver.method;
    s["linear_solver"] = res.solver.linear_solver;
    s["termination"] = res.solver.termination;
    if (!res.solver.estimator.empty()) s["estimator"] = res.solver.estimator;
    s["usable"] = res.solver.usable;
    s["iterations"] = res.solver.iterations;
    s["residuals"] = res.solver.residuals;
    s["residual_blocks"] = res.solver.residual_blocks;
    s["parameters"] = res.solver.parameters;
    s["initial_cost"] = res.solver.initial_cost;
    s["final_cost"] = res.solver.final_cost;
    s["time_s"] = res.solver.time_s;
    j["solver"] = s;
  }

  // Text report.
  std::ostringstream tx;
  tx << "wmrid identify: "
     << (output_error ? "output error (multiple shooting, started from the equation-error estimate)" : "equation error")
     << " over " << used_logs.size() << " run(s)";
  if (!held_logs.empty()) tx << ", " << held_logs.size() << " held out";
  tx << "\n  parameters: " << a.params << " + calibration " << a.calibration << "\n  config: "
     << (a.config.empty() ? "built-in default (datasets/concic3/identify.yaml)" : a.config)
     << "\n  current input: " << current_text << "\n\nestimated parameters (value ± σ, nominal = --params + calibration, 95 % interval):\n";
  for (const auto& e : res.parameters) tx << EstimateLine(e);
  tx << "\nbase combinations (DESIGN.md §3):\n";
  for (const auto& e : res.base) tx << EstimateLine(e);
  tx << "\nidentifiability:\n";
  if (not_identifiable.empty()) tx << "  every estimated parameter is determined by these runs\n";
  for (const auto& n : not_identifiable) tx << "  not identifiable from these runs: " << n << "\n";
  for (const auto& d : res.directions) tx << "  weak direction: " << d << "\n";
  for (const auto& w : res.warnings) tx << "  warning: " << w << "\n";
  if (output_error) {
    tx << "\nagreement with the equation-error start (difference in the combined σ of both methods):\n";
    for (const auto& l : agreement_lines) tx << l;
  }
  if (res.correlation.rows() > 0) {
    tx << "\ncorrelation matrix:\n";
    for (int r = 0; r < res.correlation.rows(); ++r) {
      tx << "  " << std::left << std::setw(36) << res.estimated_names[static_cast<std::size_t>(r)];
      for (int c = 0; c < res.correlation.cols(); ++c) tx << " " << std::right << std::setw(6) << std::fixed
                                                          << std::setprecision(3) << res.correlation(r, c);
      tx << std::defaultfloat << "\n";
    }
  }
  tx << "\nvalidation: simulation under the logged DAC input, fit % (100 (1 - |y - y_sim| / |y - mean y|)),\n"
        "identified | nominal, and the residual autocorrelation of the fitted runs (lag 1, lags 1..10 outside ±1.96/√n):\n";
  for (const auto& d : runs) {
    tx << "  " << std::left << std::setw(20) << d.name << (d.used ? " used    " : " held out");
    for (int ch = 0; ch < 3; ++ch) {
      if (ch == id::kFitSwing && d.identified.channel[ch].empty()) continue;
      tx << "  " << id::kFitChannelNames[ch] << " " << Num(d.identified.fit_percent[ch], 4) << " | "
         << Num(d.nominal.fit_percent[ch], 4);
    }
    tx << "\n";
    if (!d.used) continue;
    if (std::isfinite(swing_offset(d, NAN))) {
      const auto i = static_cast<std::size_t>(d.index);
      tx << "      swing offset (logged less pendulum angle" << (output_error ? ", from the equation error, held" : "")
         << "): " << Num(start.swing_offset_rad[i], 4) << " ± " << Num(start.swing_offset_std_rad[i], 2) << " rad\n";
    }
    for (int ch = 0; ch < 3; ++ch) {
      if (d.acf_n[ch] == 0) continue;
      const double band = 1.96 / std::sqrt(static_cast<double>(d.acf_n[ch]));
      int outside = 0;
      for (int h = 1; h <= kAcfLags; ++h) outside += std::abs(d.acf[ch][static_cast<std::size_t>(h)]) > band;
      tx << "      " << kResidualChannels[ch] << " residual: " << d.acf_n[ch] << " rows, whitened rms "
         << Num(d.whitened_rms[ch], 3) << ", lag-1 autocorrelation " << Num(d.acf[ch][1], 3) << ", " << outside
         << "/10 lags outside ±" << Num(band, 2) << "\n";
    }
  }
  tx << "\nsolver: " << res.solver.method << ", " << res.solver.linear_solver << ", " << res.solver.termination << ", "
     << res.solver.iterations << " iterations, " << res.solver.residuals << " residuals, cost "
     << Num(res.solver.initial_cost) << " -> " << Num(res.solver.final_cost) << ", " << Num(res.solver.time_s, 3)
     << " s\n";
  if (!res.solver.estimator.empty()) tx << "estimator: " << res.solver.estimator << "\n";

  // Figures are rendered before anything is written, so a plotting failure leaves no output.
  std::vector<std::pair<std::string, plot::Figure>> figures;
  if (!a.report.empty()) {
    for (const auto& d : runs) {
      if (d.used) {
        const auto i = static_cast<std::size_t>(d.index);
        if (output_error) {
          const std::vector<double>* innov[3] = {&res.whitened[0][i], &res.whitened[1][i], &res.whitened[2][i]};
          figures.emplace_back(d.name + "_output_error.png", ShootingFigure(d, res.residuals[i], innov));
        } else {
          figures.emplace_back(d.name + "_equation_error.png",
                               ResidualFigure(d, conditioned[i], res.residuals[i], cfg.acceleration_form));
        }
      }
      figures.emplace_back(d.name + "_simulation.png", SimulationFigure(d));
    }
    for (const auto& f : figures) (void)plot::Render(f.second);
  }

  // Write: the parameter file is formatted first (so a bad value fails before any file exists),
  // the report next, the parameter file last; each file whole-then-rename.
  (void)FormatParams(res.identified, fs::path(a.out).extension().string(), &res.identified_std);
  const std::string json_text = j.Dump() + "\n";
  if (!a.report.empty()) {
    fs::create_directories(a.report);
    WriteFileAtomic((fs::path(a.report) / "identification.json").string(), json_text);
    WriteFileAtomic((fs::path(a.report) / "identification.txt").string(), tx.str());
    for (const auto& f : figures) plot::SavePng(f.second, (fs::path(a.report) / f.first).string());
  }
  WriteParams(a.out, res.identified, &res.identified_std);

  if (a.json) {
    PrintJson(j);
    Say(true, tx.str());
  } else {
    Say(false, tx.str() + "\nidentified parameters: " + a.out + (a.report.empty() ? "" : "\nreport: " + a.report) + "\n");
  }
}

}  // namespace

void AddIdentifyCommand(CLI::App& app) {
  auto args = std::make_shared<IdentifyArgs>();
  CLI::App* sub = app.add_subcommand("identify", "Identify inertial, tire-friction and load parameters from logged runs");
  sub->add_option("--params", args->params, "nominal parameter file (YAML/JSON): start values and everything held")
      ->required();
  sub->add_option("--calibration", args->calibration,
                  "calibration file (wmrid calibrate all): amplifier lines, no-load curves, torque constant")
      ->required();
  sub->add_option("--log", args->logs, "run log to fit (repeatable)");
  sub->add_option("--log-dir", args->log_dir, "fit every *.csv run log in this folder (sorted by name)");
  sub->add_option("--hold-out", args->hold_out, "run log used for validation only (repeatable)");
  sub->add_option("--method", args->method,
                  "estimator: equation-error, or output-error (multiple shooting, started from the equation error)")
      ->check(CLI::IsMember({"equation-error", "output-error"}));
  sub->add_option("--config", args->config, "identification config (YAML/JSON; default datasets/concic3/identify.yaml)");
  sub->add_option("--current", args->current, "current input: dac (calibrated line) or readback; overrides the config")
      ->check(CLI::IsMember({"dac", "readback"}));
  sub->add_option("--out", args->out, "identified parameter file to write (YAML/JSON, with a std section)")->required();
  sub->add_option("--report", args->report, "folder for identification.json, identification.txt and PNG plots");
  sub->add_flag("--json", args->json, "print the JSON summary on stdout (text goes to stderr)");
  sub->callback([args] { RunIdentify(*args); });
}

}  // namespace wmrid::app
