// TextReport of an IdentifyResult (wmrid identify's text and the report's identification.txt).
#include <cmath>
#include <iomanip>
#include <sstream>

#include "wmrid/identification/pipeline.hpp"

namespace wmrid::id {
namespace {

std::string Num(double v, int prec = 6) {
  if (!std::isfinite(v)) return "n/a";
  std::ostringstream os;
  os << std::setprecision(prec) << v;
  return os.str();
}

std::string EstimateLine(const Estimate& e) {
  std::ostringstream os;
  os << "  " << std::left << std::setw(36) << e.name << " ";
  if (e.estimated) {
    os << std::setw(26) << (Num(e.value) + " ± " + Num(e.std, 3)) << " nominal " << std::setw(11) << Num(e.nominal)
       << " 95 % [" << Num(e.value - 1.96 * e.std) << ", " << Num(e.value + 1.96 * e.std) << "]";
    if (std::isfinite(e.std_fit))
      os << "  σ fit " << Num(e.std_fit, 3) << ", calibration " << Num(e.std_calibration, 3);
  } else {
    os << std::setw(26) << Num(e.value) << " nominal " << std::setw(11) << Num(e.nominal);
  }
  if (!e.note.empty()) os << "  (" << e.note << ")";
  os << "\n";
  return os.str();
}

void Header(const IdentifyResult& r, std::ostream& tx) {
  const bool output_error = r.method == Method::kOutputError;
  tx << "wmrid identify: "
     << (output_error ? "output error (multiple shooting, started from the equation-error estimate)" : "equation error")
     << " over " << r.fitted_runs << " run(s)";
  if (r.held_out_runs > 0) tx << ", " << r.held_out_runs << " held out";
  tx << "\n  parameters: " << r.sources.params << " + calibration " << r.sources.calibration << "\n  config: "
     << (r.sources.config.empty() ? "built-in default (datasets/concic3/identify.yaml)" : r.sources.config)
     << "\n  current input: "
     << (r.current == CurrentSource::kDac ? "DAC command through the calibrated amplifier line (I = g V + o, clamped)"
                                          : "amplifier read-back (logged current columns)")
     << "\n  σ: " << r.sigma_includes
     << "\n\nestimated parameters (value ± σ, nominal = --params + calibration, 95 % interval):\n";
}

void Identifiability(const IdentifyResult& r, std::ostream& tx) {
  tx << "\nidentifiability:\n";
  if (r.not_identifiable.empty()) tx << "  every estimated parameter is determined by these runs\n";
  for (const auto& n : r.not_identifiable) tx << "  not identifiable from these runs: " << n << "\n";
  for (const auto& d : r.fit.directions) tx << "  weak direction: " << d << "\n";
  for (const auto& w : r.warnings) tx << "  warning (" << w.kind << "): " << w.message << "\n";
  if (r.has_start) {
    tx << "\nagreement with the equation-error start (difference in the combined σ of both methods):\n";
    for (const auto& a : r.agreement)
      tx << "  " << std::left << std::setw(36) << a.name << " equation error " << std::setw(26)
         << (Num(a.start_value) + " ± " + Num(a.start_std, 3)) << " output - equation "
         << Num(a.difference / a.combined_std, 3) << " σ" << (a.within_combined_std ? "" : "  (outside the combined σ)")
         << "\n";
  }
}

void Correlation(const FitResult& res, std::ostream& tx) {
  if (res.correlation.rows() == 0) return;
  tx << "\ncorrelation matrix:\n";
  for (int row = 0; row < res.correlation.rows(); ++row) {
    tx << "  " << std::left << std::setw(36) << res.estimated_names[static_cast<std::size_t>(row)];
    for (int c = 0; c < res.correlation.cols(); ++c)
      tx << " " << std::right << std::setw(6) << std::fixed << std::setprecision(3) << res.correlation(row, c);
    tx << std::defaultfloat << "\n";
  }
}

void Runs(const IdentifyResult& r, std::ostream& tx) {
  bool currents = false;
  for (const auto& d : r.runs) currents = currents || (d.validated && d.identified.driven_by_currents);
  if (r.validated && currents)
    tx << "\nvalidation: simulation under the logged input (the DAC commands; the logged currents where a run\n"
          "has no DAC columns, marked 'currents'), fit % (100 (1 - |y - y_sim| / |y - mean y|)),\n"
          "identified | nominal, and the residual autocorrelation of the fitted runs (lag 1, lags 1..10 outside "
          "±1.96/√n):\n";
  else if (r.validated)
    tx << "\nvalidation: simulation under the logged DAC input, fit % (100 (1 - |y - y_sim| / |y - mean y|)),\n"
          "identified | nominal, and the residual autocorrelation of the fitted runs (lag 1, lags 1..10 outside "
          "±1.96/√n):\n";
  else
    tx << "\nvalidation: not run (--validate or --report simulates each run under its logged input);\n"
          "residual autocorrelation of the fitted runs (lag 1, lags 1..10 outside ±1.96/√n):\n";
  for (const auto& d : r.runs) {
    tx << "  " << std::left << std::setw(20) << d.name << (d.used ? " used    " : " held out");
    if (d.validated && d.identified.driven_by_currents) tx << " currents";
    for (int ch = 0; ch < 3 && d.validated; ++ch) {
      if (ch == kFitSwing && d.identified.channel[ch].empty()) continue;
      tx << "  " << kFitChannelNames[ch] << " " << Num(d.identified.fit_percent[ch], 4) << " | "
         << Num(d.nominal.fit_percent[ch], 4);
    }
    tx << "\n";
    if (!d.used) continue;
    if (std::isfinite(d.swing_offset_rad))
      tx << "      swing offset (logged less pendulum angle"
         << (r.method == Method::kOutputError ? ", from the equation error, held" : "")
         << "): " << Num(d.swing_offset_rad, 4) << " ± " << Num(d.swing_offset_std_rad, 2) << " rad\n";
    for (int ch = 0; ch < 3; ++ch) {
      const Whiteness& w = d.whiteness[ch];
      if (w.rows == 0) continue;
      tx << "      " << kWhitenessChannelNames[ch] << " residual: " << w.rows << " rows, whitened rms "
         << Num(w.whitened_rms, 3) << ", lag-1 autocorrelation " << Num(w.lags[0], 3) << ", " << w.lags_outside_band
         << "/10 lags outside ±" << Num(w.band95, 2) << "\n";
    }
  }
}

}  // namespace

std::string TextReport(const IdentifyResult& r) {
  std::ostringstream tx;
  Header(r, tx);
  for (const auto& e : r.fit.parameters) tx << EstimateLine(e);
  tx << "\nbase combinations (DESIGN.md §3):\n";
  for (const auto& e : r.fit.base) tx << EstimateLine(e);
  Identifiability(r, tx);
  Correlation(r.fit, tx);
  Runs(r, tx);
  const SolverReport& s = r.fit.solver;
  tx << "\nsolver: " << s.method << ", " << s.linear_solver << ", " << s.termination << ", " << s.iterations
     << " iterations, " << s.residuals << " residuals, cost " << Num(s.initial_cost) << " -> " << Num(s.final_cost)
     << ", " << Num(s.time_s, 3) << " s\n";
  if (!s.estimator.empty()) tx << "estimator: " << s.estimator << "\n";
  return tx.str();
}

}  // namespace wmrid::id
