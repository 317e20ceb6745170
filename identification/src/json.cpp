// ToJson of an IdentifyResult: method, current, parameters and base (value, std, with the
// calibration's covariance included its parts std_fit and std_calibration, nominal, estimated,
// identifiable, interval95, relative_std, note), what sigma includes, the output error's start and
// agreement, not_identifiable, directions, warnings, correlation, relative singular values, the
// per-run fit (rows, swing offset, validation fit % and, for a run simulated under its logged
// currents because it has no DAC columns, "validation_input": "logged_currents"; residual
// autocorrelation; without a
// validation "validation": "not run" and no fit_percent) and the solver summary.
#include "wmrid/identification/json.hpp"

#include <cmath>

namespace wmrid::id {
namespace {

using json = nlohmann::ordered_json;

json EstimateJson(const Estimate& e) {
  json j = json::object();
  j["value"] = e.value;
  j["std"] = e.std;
  if (std::isfinite(e.std_fit)) {
    j["std_fit"] = e.std_fit;
    j["std_calibration"] = e.std_calibration;
  }
  j["nominal"] = e.nominal;
  j["estimated"] = e.estimated;
  j["identifiable"] = e.identifiable;
  if (e.estimated) {
    j["interval95"] = json::array({e.value - 1.96 * e.std, e.value + 1.96 * e.std});
    j["relative_std"] = e.value != 0 ? e.std / std::abs(e.value) : NAN;
  }
  if (!e.note.empty()) j["note"] = e.note;
  return j;
}

void Estimates(const FitResult& f, json* j) {
  for (const auto& e : f.parameters) (*j)["parameters"][e.name] = EstimateJson(e);
  for (const auto& e : f.base) (*j)["base"][e.name] = EstimateJson(e);
}

json RunJson(const RunReport& d) {
  json f = json::object();
  f["log"] = d.log_path;
  f["used"] = d.used;
  f["samples"] = d.samples;
  if (d.used) {
    f["wheel_rows"] = d.wheel_rows;
    f["swing_rows"] = d.swing_rows;
    if (std::isfinite(d.swing_offset_rad)) {
      f["swing_offset_rad"]["value"] = d.swing_offset_rad;
      f["swing_offset_rad"]["std"] = d.swing_offset_std_rad;
    }
  }
  if (d.validated) {
    if (d.identified.driven_by_currents) f["validation_input"] = "logged_currents";
    for (int ch = 0; ch < 3; ++ch) {
      if (ch == kFitSwing && d.identified.channel[ch].empty()) continue;
      f["fit_percent"]["identified"][kFitChannelNames[ch]] = d.identified.fit_percent[ch];
      f["fit_percent"]["nominal"][kFitChannelNames[ch]] = d.nominal.fit_percent[ch];
    }
  }
  if (d.used) {
    for (int ch = 0; ch < 3; ++ch) {
      const Whiteness& w = d.whiteness[ch];
      if (w.rows == 0) continue;
      json ac = json::object();
      ac["rows"] = w.rows;
      ac["whitened_rms"] = w.whitened_rms;
      ac["band95"] = w.band95;
      ac["lags_1_to_10"] = w.lags;
      ac["lags_outside_band"] = w.lags_outside_band;
      f["residual_autocorrelation"][kWhitenessChannelNames[ch]] = ac;
    }
  }
  return f;
}

json SolverJson(const SolverReport& r) {
  json s = json::object();
  s["method"] = r.method;
  s["linear_solver"] = r.linear_solver;
  s["termination"] = r.termination;
  if (!r.estimator.empty()) s["estimator"] = r.estimator;
  s["usable"] = r.usable;
  s["iterations"] = r.iterations;
  s["residuals"] = r.residuals;
  s["residual_blocks"] = r.residual_blocks;
  s["parameters"] = r.parameters;
  s["initial_cost"] = r.initial_cost;
  s["final_cost"] = r.final_cost;
  s["time_s"] = r.time_s;
  return s;
}

}  // namespace

json ToJson(const IdentifyResult& r) {
  const FitResult& res = r.fit;
  json j = json::object();
  j["method"] = r.method == Method::kOutputError ? "output-error" : "equation-error";
  j["current"] = r.current == CurrentSource::kDac ? "dac" : "readback";
  Estimates(res, &j);
  j["sigma"] = {{"includes", r.sigma_includes}, {"calibration_entries", res.calibration_names}};
  if (r.has_start) {
    json st = json::object();
    st["method"] = "equation-error";
    Estimates(r.start, &st);
    j["start"] = st;
    json ag = json::object();
    for (const auto& a : r.agreement) {
      ag[a.name]["difference"] = a.difference;
      ag[a.name]["combined_std"] = a.combined_std;
      ag[a.name]["within_combined_std"] = a.within_combined_std;
    }
    j["agreement"] = ag;
  }
  j["not_identifiable"] = r.not_identifiable;
  j["directions"] = res.directions;
  json warnings = json::array();
  for (const auto& w : r.warnings) warnings.push_back({{"kind", w.kind}, {"message", w.message}});
  j["warnings"] = warnings;
  json corr = json::object();
  corr["names"] = res.estimated_names;
  json m = json::array();
  for (int row = 0; row < res.correlation.rows(); ++row) {
    json line = json::array();
    for (int c = 0; c < res.correlation.cols(); ++c) line.push_back(res.correlation(row, c));
    m.push_back(line);
  }
  corr["matrix"] = m;
  j["correlation"] = corr;
  json sv = json::array();
  for (int k = 0; k < res.singular_values.size(); ++k) sv.push_back(res.singular_values[k]);
  j["relative_singular_values"] = sv;
  j["fit"] = json::object();
  for (const auto& d : r.runs) j["fit"][d.name] = RunJson(d);
  if (!r.validated) j["validation"] = "not run";
  j["solver"] = SolverJson(res.solver);
  return j;
}

}  // namespace wmrid::id
