// id::Identify: the identification job of pipeline.hpp, from read inputs to a result with a verdict.
#include "wmrid/identification/pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "wmrid/datasets/error.hpp"
#include "wmrid/identification/output_error.hpp"

namespace wmrid::id {
namespace {

double Rms(const std::vector<double>& v) {
  double s = 0;
  int n = 0;
  for (double x : v)
    if (std::isfinite(x)) s += x * x, ++n;
  return n > 0 ? std::sqrt(s / n) : NAN;
}

int FiniteCount(const std::vector<double>& v) {
  return static_cast<int>(std::count_if(v.begin(), v.end(), [](double x) { return std::isfinite(x); }));
}

Whiteness MeasureWhiteness(const std::vector<double>& whitened) {
  Whiteness w;
  const std::vector<double> acf = Autocorrelation(whitened, kWhitenessLags, &w.rows);
  if (w.rows == 0) return w;
  w.whitened_rms = Rms(whitened);
  w.band95 = 1.96 / std::sqrt(static_cast<double>(w.rows));
  for (int h = 1; h <= kWhitenessLags; ++h) {
    const double r = acf[static_cast<std::size_t>(h)];
    w.lags.push_back(r);
    w.lags_outside_band += std::abs(r) > w.band95;
  }
  return w;
}

// The output error's difference from its equation-error start, per estimated name (a name can be
// both a table entry and a base combination: once).
std::vector<Agreement> CompareWithStart(const FitResult& fit, const FitResult& start) {
  std::vector<Agreement> out;
  std::set<std::string> seen;
  for (const auto* list : {&fit.parameters, &fit.base})
    for (const auto& e : *list) {
      if (!e.estimated || !seen.insert(e.name).second) continue;
      const Estimate* q = nullptr;
      for (const auto* sl : {&start.parameters, &start.base})
        for (const auto& s : *sl)
          if (s.name == e.name && s.estimated) q = &s;
      if (!q) continue;
      Agreement a;
      a.name = e.name;
      a.start_value = q->value;
      a.start_std = q->std;
      a.difference = e.value - q->value;
      a.combined_std = std::hypot(e.std, q->std);
      a.within_combined_std = std::abs(a.difference) <= a.combined_std;
      out.push_back(a);
    }
  return out;
}


}  // namespace

void CheckConfig(const RobotConfig& reference, const IdentifyConfig& config, Method method,
                 const std::string& config_name) {
  // A config naming a parameter the schema has but the table cannot take is bad input of the config.
  try {
    ParamTable check(reference.physical, config.parameters, config.distribution);
  } catch (const std::invalid_argument& e) {
    throw InputError(config_name, 0, 0, "parameters", e.what());
  }
  // The output error weights whole shooting segments by their covariance: a robust loss (which
  // Ceres applies per residual block) has no meaning there.
  if (method == Method::kOutputError && config.robust_loss != "none")
    throw InputError(config_name, 0, 0, "robust_loss.type",
                     "'" + config.robust_loss + "' applies to the equation error only; --method output-error needs none");
}

IdentifyResult Identify(const IdentifyRequest& rq) {
  const IdentifyConfig& cfg = rq.config;
  const bool output_error = rq.method == Method::kOutputError;
  CheckConfig(rq.reference, cfg, rq.method, rq.config_name);
  if (rq.runs.empty()) throw std::invalid_argument("Identify: no run to fit");

  IdentifyResult r;
  r.method = rq.method;
  r.current = cfg.current;
  r.validated = rq.validate;
  r.acceleration_form = cfg.acceleration_form;
  r.sources = rq.sources;
  r.fitted_runs = static_cast<int>(rq.runs.size());
  r.held_out_runs = static_cast<int>(rq.hold_out.size());

  std::vector<RunLog> used_logs, held_logs;
  for (const auto& n : rq.runs) used_logs.push_back(n.log);
  for (const auto& n : rq.hold_out) held_logs.push_back(n.log);
  r.conditioned = ConditionRuns(used_logs, rq.reference, cfg);
  (void)ConditionRuns(held_logs, rq.reference, cfg);  // the same checks (robot, period, length) on held-out runs

  // The output error starts from the equation-error estimate (its not-identifiable parameters stay
  // fixed) and refines it; `start` is reported next to it.
  try {
    r.start = EstimateEquationError(r.conditioned, rq.reference, cfg);
    if (output_error) {
      r.fit = EstimateOutputError(used_logs, rq.reference, cfg, &r.start);
      r.has_start = true;
      r.agreement = CompareWithStart(r.fit, r.start);
    } else {
      r.fit = r.start;
    }
  } catch (const NotIdentifiable& e) {
    throw NoResult(std::string("not identifiable: ") + e.what());
  }
  for (const auto& n : r.fit.not_identifiable)
    if (std::find(r.not_identifiable.begin(), r.not_identifiable.end(), n) == r.not_identifiable.end())
      r.not_identifiable.push_back(n);
  for (const auto& w : r.fit.warnings) r.warnings.push_back({kWarningEstimator, w});

  // Per run: the rows used, the swing offset (the equation error's, which the output error holds:
  // the sensor's, the same for both parameter sets; none for held-out runs), the residual
  // whiteness of the fitted runs and, where asked, the validation by simulation.
  auto add_run = [&](const NamedRun& n, bool used, int index) {
    RunReport d;
    d.name = n.name;
    d.log_path = n.log.path;
    d.used = used;
    d.samples = n.log.size();
    d.index = index;
    if (used) {
      const auto i = static_cast<std::size_t>(index);
      const auto& c = r.conditioned[i];
      // Rows the estimate uses: equation-error residual rows, or rows the shooting segments measure.
      d.wheel_rows = output_error ? FiniteCount(r.fit.residuals[i].left) : c.used_wheel;
      d.swing_rows = output_error ? FiniteCount(r.fit.residuals[i].swing) : c.used_swing;
      if (i < r.start.swing_offset_rad.size() && std::isfinite(r.start.swing_offset_rad[i])) {
        d.swing_offset_rad = r.start.swing_offset_rad[i];
        d.swing_offset_std_rad = r.start.swing_offset_std_rad[i];
      }
      for (int ch = 0; ch < 3; ++ch) d.whiteness[ch] = MeasureWhiteness(r.fit.whitened[ch][i]);
    }
    if (rq.validate) {
      const double offset = std::isfinite(d.swing_offset_rad) ? d.swing_offset_rad : 0.0;
      d.identified = SimulateLoggedInput(n.log, r.fit.identified, offset);
      d.nominal = SimulateLoggedInput(n.log, rq.reference, offset);
      d.validated = true;
    }
    r.runs.push_back(std::move(d));
  };
  for (std::size_t i = 0; i < rq.runs.size(); ++i) add_run(rq.runs[i], true, static_cast<int>(i));
  for (std::size_t i = 0; i < rq.hold_out.size(); ++i) add_run(rq.hold_out[i], false, static_cast<int>(i));
  return r;
}

}  // namespace wmrid::id
