// id::Identify: the identification job of pipeline.hpp, from read inputs to a result with a verdict.
#include "wmrid/identification/pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <set>
#include <utility>
#include <sstream>

#include "wmrid/datasets/error.hpp"
#include "wmrid/identification/output_error.hpp"
#include "wmrid/models/actuator.hpp"
#include "wmrid/models/sensors.hpp"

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


std::string Fmt(double v, int prec = 4) {
  std::ostringstream os;
  os << std::setprecision(prec) << v;
  return os.str();
}

// The same data twice (a run given twice, or held out and fitted) would count as independent
// evidence: compared by content, not by path.
bool SameData(const RunLog& a, const RunLog& b) {
  return a.wheel_left_rad == b.wheel_left_rad && a.wheel_right_rad == b.wheel_right_rad &&
         a.dac_left_V == b.dac_left_V && a.dac_right_V == b.dac_right_V && a.current_left_A == b.current_left_A &&
         a.current_right_A == b.current_right_A && a.swing_rad == b.swing_rad;
}

// A stretch of one run inside another (a trimmed or re-zeroed copy): sample k of `a` matches
// sample k + shift of `b` when the DAC commands and read-back currents are equal and the angle
// increments agree to rounding (an encoder re-zeroed shifts the angles, not their increments).
struct Overlap {
  std::size_t first_a = 0, first_b = 0, samples = 0;
};

bool SameSample(const RunLog& a, std::size_t i, const RunLog& b, std::size_t j) {
  if (a.current_left_A[i] != b.current_left_A[j] || a.current_right_A[i] != b.current_right_A[j]) return false;
  if (a.has_dac() && b.has_dac() && (a.dac_left_V[i] != b.dac_left_V[j] || a.dac_right_V[i] != b.dac_right_V[j]))
    return false;
  auto same_step = [&](const std::vector<double>& x, const std::vector<double>& y) {
    if (i == 0 || j == 0) return true;
    const double dx = x[i] - x[i - 1], dy = y[j] - y[j - 1];
    return std::abs(dx - dy) <= 1e-9 * (1 + std::abs(x[i]) + std::abs(y[j]));
  };
  return same_step(a.wheel_left_rad, b.wheel_left_rad) && same_step(a.wheel_right_rad, b.wheel_right_rad) &&
         (!a.has_swing() || !b.has_swing() || same_step(a.swing_rad, b.swing_rad));
}

// The overlap of `b` inside `a` (or of `a` inside `b`), found from a window of `b` whose read-back
// currents vary (read-back noise makes such a window unique to one recording); samples 0 if none.
Overlap FindOverlap(const RunLog& a, const RunLog& b) {
  constexpr std::size_t kWindow = 10;
  Overlap none;
  if (a.size() < kWindow || b.size() < kWindow) return none;
  std::size_t anchor = b.size() / 2 - kWindow / 2;
  auto varies = [&](std::size_t j) {
    for (std::size_t d = 1; d < kWindow; ++d)
      if (b.current_left_A[j + d] != b.current_left_A[j] || b.current_right_A[j + d] != b.current_right_A[j]) return true;
    return false;
  };
  while (anchor + kWindow < b.size() && !varies(anchor)) ++anchor;
  if (anchor + kWindow >= b.size()) return none;
  for (std::size_t i = 0; i + kWindow <= a.size(); ++i) {
    bool window = true;
    for (std::size_t d = 0; d < kWindow && window; ++d) window = SameSample(a, i + d, b, anchor + d);
    if (!window) continue;
    const std::size_t back = std::min(i, anchor);
    const std::size_t fa = i - back, fb = anchor - back;
    const std::size_t n = std::min(a.size() - fa, b.size() - fb);
    bool all = true;
    // The first sample's angle increment reaches outside the overlap: compared from the second.
    for (std::size_t d = 1; d < n && all; ++d) all = SameSample(a, fa + d, b, fb + d);
    if (all) return {fa, fb, n};
  }
  return none;
}

void CheckDistinct(const std::vector<const NamedRun*>& all) {
  for (std::size_t i = 0; i < all.size(); ++i)
    for (std::size_t j = 0; j < i; ++j) {
      const RunLog &a = all[j]->log, &b = all[i]->log;
      if (SameData(a, b))
        throw InputError(b.path, 0, 0, "",
                         "the same data as " + a.path +
                             " (compared by content): each run counts once, as a fitted or as a held-out run");
      Overlap o = FindOverlap(a, b);
      if (o.samples == 0) {
        o = FindOverlap(b, a);
        std::swap(o.first_a, o.first_b);
      }
      if (o.samples > 0)
        throw InputError(b.path, 0, 0, "",
                         "samples " + std::to_string(o.first_b + 1) + ".." + std::to_string(o.first_b + o.samples) +
                             " are the same data as samples " + std::to_string(o.first_a + 1) + ".." +
                             std::to_string(o.first_a + o.samples) + " of " + a.path +
                             " (compared by content: commands, currents, angle increments): each run counts once, "
                             "as a fitted or as a held-out run");
    }
}

// A swing column that moves by more than its quantization while no load is declared: the load's
// reaction would be fitted as body inertia.
void CheckLoadFlags(const std::vector<const NamedRun*>& all, const RobotConfig& ref) {
  const double step = 1.0 / CountsPerRad(ref.sensors.swing_encoder_lines, ref.sensors.swing_gear_ratio);
  for (const NamedRun* n : all) {
    const RunLog& log = n->log;
    if (log.load_present || !log.has_swing()) continue;
    double lo = INFINITY, hi = -INFINITY;
    for (double z : log.swing_rad)
      if (std::isfinite(z)) lo = std::min(lo, z), hi = std::max(hi, z);
    if (!(hi - lo > 1.5 * step)) continue;
    throw InputError(log.path, 0, 0, "load_present",
                     "the swing_rad column moves by " + Fmt(hi - lo) + " rad (" + Fmt((hi - lo) / step, 3) +
                         " encoder steps) but load_present is false or missing: set load_present: true if the "
                         "load was on the robot, or drop the swing_rad column");
  }
}

// Samples with a DAC channel at its end code (within 1.5 LSB of the range, as the runner counts).
std::vector<std::uint8_t> DacClamped(const RunLog& log, const RobotConfig& ref, int* count) {
  const double range = ref.sensors.dac_range_V;
  const double lsb = 2 * range / std::ldexp(1.0, static_cast<int>(ref.sensors.dac_bits));
  std::vector<std::uint8_t> clamped(log.size(), 0);
  *count = 0;
  for (std::size_t k = 0; k < log.size() && k < log.dac_left_V.size() && k < log.dac_right_V.size(); ++k) {
    clamped[k] = std::abs(log.dac_left_V[k]) >= range - 1.5 * lsb || std::abs(log.dac_right_V[k]) >= range - 1.5 * lsb;
    *count += clamped[k];
  }
  return clamped;
}

// Equation error with the current from the DAC line: a clamped DAC sample says only that the
// controller asked for at least the range, so the wheel rows whose current window
// [k - s, k + s) holds one are dropped. Returns the rows dropped.
int ExcludeClampedRows(const std::vector<std::uint8_t>& clamped, int span, ConditionedRun* c) {
  int dropped = 0;
  const int sp = std::max(1, span);
  for (int k = c->first_row; k < c->end_row; ++k) {
    auto& ok = c->wheel_ok[static_cast<std::size_t>(k)];
    if (!ok) continue;
    bool any = false;
    for (int j = k - sp; j < k + sp && !any; ++j) any = clamped[static_cast<std::size_t>(j)] != 0;
    if (any) ok = 0, ++dropped;
  }
  c->used_wheel -= dropped;
  return dropped;
}

// Where both are logged, the read-back currents against the calibrated DAC line I = clamp(g V + o)
// on the unclamped samples: a mean difference beyond both the config's tolerance and 5 of its own
// sigma says that the calibration or the read-back is off.
void CheckReadback(const NamedRun& n, const RobotConfig& ref, const std::vector<std::uint8_t>& clamped,
                   const AdequacyConfig& adequacy, std::vector<Warning>* warnings) {
  const RunLog& log = n.log;
  if (log.current_left_A.size() != log.size() || log.dac_left_V.size() != log.size()) return;
  const std::vector<double>* current[2] = {&log.current_left_A, &log.current_right_A};
  const std::vector<double>* dac[2] = {&log.dac_left_V, &log.dac_right_V};
  const char* side[2] = {"left", "right"};
  for (int s = 0; s < 2; ++s) {
    const DriveParams<double>& d = s == 0 ? ref.physical.left : ref.physical.right;
    double sum = 0, sum2 = 0;
    int rows = 0;
    for (std::size_t k = 0; k < log.size(); ++k) {
      if (clamped[k]) continue;
      const double e = (*current[s])[k] - AmplifierCurrent(d, (*dac[s])[k]);
      if (!std::isfinite(e)) continue;
      sum += e, sum2 += e * e, ++rows;
    }
    if (rows < 2) continue;
    const double mean = sum / rows, rms = std::sqrt(sum2 / rows);
    const double sd = std::sqrt(std::max(sum2 / rows - mean * mean, 0.0));
    if (std::abs(mean) <= adequacy.max_readback_offset_A || std::abs(mean) <= 5 * sd / std::sqrt(rows)) continue;
    warnings->push_back({kWarningReadbackDisagrees,
                         n.name + ", " + side[s] + " drive: the read-back current differs from the calibrated DAC line by " +
                             Fmt(mean, 3) + " A on average (rms " + Fmt(rms, 3) + " A over " + std::to_string(rows) +
                             " samples; tolerance " + Fmt(adequacy.max_readback_offset_A, 3) +
                             " A): the calibration or the current read-back is off"});
  }
}

// The estimator's remarks, by what they say.
const char* EstimatorWarningKind(const std::string& w) {
  if (w.find("weakly excited") != std::string::npos) return kWarningWeaklyExcited;
  if (w.find("physical bound") != std::string::npos) return kWarningAtBound;
  if (w.rfind("instrumental variables failed", 0) == 0) return kWarningInstrumentsFailed;
  if (w.rfind("output-error:", 0) == 0) return kWarningOutputErrorSummary;
  if (w.rfind("non-finite evaluations:", 0) == 0) return kWarningNonFiniteEvaluations;
  return kWarningEstimator;
}

// An estimate on a bound of its domain, or whose sigma exceeds its magnitude, is no estimate: the
// result is not usable. Within its sigma of a bound: usable, with a warning (one-sided interval).
void CheckEstimates(const FitResult& fit, const RobotConfig& ref, const IdentifyConfig& cfg,
                    std::vector<Warning>* warnings) {
  const ParamTable table(ref.physical, cfg.parameters, cfg.distribution);
  std::vector<std::string> fatal;
  std::set<std::string> seen;  // a name can be both a table entry and a base combination
  for (const auto* list : {&fit.parameters, &fit.base})
    for (const Estimate& e : *list) {
      if (!e.estimated || !seen.insert(e.name).second) continue;
      bool on_bound = false;
      for (const auto& en : table.entries()) {
        if (en.name != e.name) continue;
        for (const double bound : {en.domain.lower, en.domain.upper}) {
          if (!std::isfinite(bound)) continue;
          const double gap = std::abs(e.value - bound);
          const std::string which = bound == en.domain.lower ? "lower" : "upper";
          if (gap <= 1e-6 * std::max(1.0, std::abs(bound))) {
            on_bound = true;
            fatal.push_back(e.name + " = " + Fmt(e.value) + " is on the " + which + " bound " + Fmt(bound) +
                            " of its domain: the data do not determine it");
          } else if (gap < e.std) {
            warnings->push_back({kWarningAtBound, e.name + " = " + Fmt(e.value) + " ± " + Fmt(e.std, 3) +
                                                      " lies within its sigma of the " + which + " bound " + Fmt(bound) +
                                                      " of its domain: its interval is one-sided"});
          }
        }
      }
      if (!on_bound && e.std > std::abs(e.value))
        fatal.push_back(e.name + " = " + Fmt(e.value) + " ± " + Fmt(e.std, 3) +
                        ": its sigma exceeds its magnitude, so it is not an estimate");
    }
  if (fatal.empty()) return;
  std::string msg;
  for (const auto& f : fatal) msg += (msg.empty() ? "" : "; ") + f;
  throw NoResult(msg);
}

// The model adequacy gate (config adequacy): the whitened residuals of every fitted run near
// white, and, where validated, every run's simulation fit above the floor.
void CheckAdequacy(const IdentifyResult& r, const AdequacyConfig& a, std::vector<Warning>* warnings) {
  std::vector<Warning> fails;
  for (const RunReport& d : r.runs) {
    for (int ch = 0; ch < 3 && d.used; ++ch) {
      const Whiteness& w = d.whiteness[ch];
      if (w.rows == 0) continue;
      const std::string where = d.name + " " + kWhitenessChannelNames[ch];
      if (w.whitened_rms > a.max_whitened_rms)
        fails.push_back({kWarningResidualNotWhite, where + ": whitened residual rms " + Fmt(w.whitened_rms, 3) +
                                                        " above adequacy.max_whitened_rms " + Fmt(a.max_whitened_rms, 3)});
      if (std::abs(w.lags[0]) > a.max_lag1_autocorrelation)
        fails.push_back({kWarningResidualNotWhite, where + ": lag-1 autocorrelation " + Fmt(w.lags[0], 3) +
                                                        " beyond adequacy.max_lag1_autocorrelation " +
                                                        Fmt(a.max_lag1_autocorrelation, 3)});
    }
    for (int ch = 0; ch < 3 && d.validated; ++ch) {
      const double f = d.identified.fit_percent[ch];
      if (std::isfinite(f) && f < a.min_validation_fit_percent)
        fails.push_back({kWarningPoorValidationFit,
                         d.name + " " + kFitChannelNames[ch] + ": validation fit " + Fmt(f, 3) +
                             " % below adequacy.min_validation_fit_percent " + Fmt(a.min_validation_fit_percent, 3) +
                             " %"});
    }
  }
  if (fails.empty()) return;
  if (!a.fail_is_error) {
    warnings->insert(warnings->end(), fails.begin(), fails.end());
    return;
  }
  std::string msg = "the model does not fit these data (adequacy gate; adequacy.on_failure: warn reports instead): ";
  constexpr std::size_t kShown = 4;
  for (std::size_t i = 0; i < std::min(fails.size(), kShown); ++i) msg += (i ? "; " : "") + fails[i].message;
  if (fails.size() > kShown) msg += "; and " + std::to_string(fails.size() - kShown) + " more";
  throw NoResult(msg);
}

}  // namespace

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
  if (method == Method::kOutputError && config.robust_loss != RobustLoss::kNone)
    throw InputError(config_name, 0, 0, "robust_loss.type",
                     "'" + std::string(RobustLossName(config.robust_loss)) + "' applies to the equation error only; --method output-error needs none");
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

  std::vector<const NamedRun*> all;
  std::vector<RunLog> used_logs, held_logs;
  for (const auto& n : rq.runs) used_logs.push_back(n.log), all.push_back(&n);
  for (const auto& n : rq.hold_out) held_logs.push_back(n.log), all.push_back(&n);
  CheckDistinct(all);
  CheckLoadFlags(all, rq.reference);
  r.conditioned = ConditionRuns(used_logs, rq.reference, cfg);
  (void)ConditionRuns(held_logs, rq.reference, cfg);  // the same checks (robot, period, length) on held-out runs
  std::vector<Warning> input_warnings;
  for (std::size_t i = 0; i < rq.runs.size(); ++i) {
    int clamped_samples = 0;
    const auto clamped = DacClamped(rq.runs[i].log, rq.reference, &clamped_samples);
    CheckReadback(rq.runs[i], rq.reference, clamped, cfg.adequacy, &input_warnings);
    if (clamped_samples == 0 || cfg.current != CurrentSource::kDac) continue;
    const int dropped = ExcludeClampedRows(clamped, cfg.wheel_difference_span, &r.conditioned[i]);
    input_warnings.push_back(
        {kWarningDacClamped,
         rq.runs[i].name + ": " + std::to_string(clamped_samples) + " of " + std::to_string(rq.runs[i].log.size()) +
             " samples have a DAC channel at its end code (the current is not known there); " +
             (output_error ? "the output error simulates through them, the equation-error start dropped "
                           : "the equation error dropped ") +
             std::to_string(dropped) + " wheel rows that use them"});
  }

  // The output error starts from the equation-error estimate (its not-identifiable parameters stay
  // fixed) and refines it; `start` is reported next to it.
  // The calibration's covariance goes into sigma where there is one (calibration_covariance.hpp);
  // the output error takes its equation-error start's sensitivity.
  bool include_calibration = cfg.calibration_covariance && !rq.calibration.empty();
  try {
    if (include_calibration) {
      r.start = EstimateEquationError(r.conditioned, rq.reference, cfg, CalibrationInput{rq.calibration, &used_logs});
    } else {
      r.start = EstimateEquationError(r.conditioned, rq.reference, cfg);
    }
    if (output_error) {
      r.fit = EstimateOutputError(used_logs, rq.reference, cfg, &r.start);
      if (include_calibration && r.fit.estimated_names != r.start.estimated_names) {
        include_calibration = false;
        r.fit.warnings.push_back("the output error estimates other parameters than its equation-error start, whose "
                                 "sensitivity to the calibration it takes: sigma are the output error's alone");
      } else if (include_calibration) {
        AddCalibrationCovariance(r.start.calibration_sensitivity, rq.calibration, rq.reference, cfg, &r.fit);
      }
      r.has_start = true;
      r.agreement = CompareWithStart(r.fit, r.start);
    } else {
      r.fit = r.start;
    }
  } catch (const NotIdentifiable& e) {
    throw NoResult(std::string("not identifiable: ") + e.what());
  }
  r.calibration_included = include_calibration;
  if (include_calibration) {
    r.sigma_includes = "the fit's covariance and the calibration's (its " + std::to_string(rq.calibration.names.size()) +
                       " drive constants, propagated through the estimate's sensitivity to them" +
                       (output_error ? ", the equation-error start's" : "") + "): std = hypot(std_fit, std_calibration)";
  } else if (cfg.calibration_covariance && !rq.calibration.empty()) {
    r.sigma_includes = "the fit's covariance only: the calibration's could not be included (see the warnings)";
  } else if (!cfg.calibration_covariance) {
    r.sigma_includes = "the fit's covariance only (calibration_covariance: ignore): the calibration's uncertainty is left out";
  } else {
    r.sigma_includes = "the fit's covariance only: the calibration gives no covariance, its uncertainty is left out";
    input_warnings.push_back(
        {kWarningCalibrationCovarianceMissing,
         "the calibration" + (rq.sources.calibration.empty() ? std::string() : " " + rq.sources.calibration) +
             " gives no covariance of its drive constants (no covariance section: nominal or datasheet values, or a "
             "file not written by wmrid calibrate): sigma are the fit's alone and leave out the calibration's "
             "uncertainty"});
  }
  for (const auto& n : r.fit.not_identifiable)
    if (std::find(r.not_identifiable.begin(), r.not_identifiable.end(), n) == r.not_identifiable.end())
      r.not_identifiable.push_back(n);
  for (const auto& w : r.fit.warnings) r.warnings.push_back({EstimatorWarningKind(w), w});
  r.warnings.insert(r.warnings.end(), input_warnings.begin(), input_warnings.end());
  CheckEstimates(r.fit, rq.reference, cfg, &r.warnings);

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
  CheckAdequacy(r, cfg.adequacy, &r.warnings);
  return r;
}

}  // namespace wmrid::id
