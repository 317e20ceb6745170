#include "wmrid/report/calibration_figures.hpp"

#include "wmrid/calibration/format.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

namespace wmrid::report {

using calibration::FitResult;
using calibration::FormatValueStd;
using calibration::Loss;
using calibration::LossName;
namespace {

const cv::Scalar kGrey(150, 150, 150);
const cv::Scalar kRed(0, 0, 200);

// " + 0.0737 w" / " - 0.0021 w^2"
std::string Term(double c, int decimals, const std::string& var) {
  return (c < 0 ? " - " : " + ") + calibration::FormatFixed(std::fabs(c), decimals) + (var.empty() ? "" : " " + var);
}

plot::Series Points(const std::string& label, plot::Marker marker, std::vector<double> x, std::vector<double> y,
                    std::optional<cv::Scalar> color = std::nullopt) {
  plot::Series s;
  s.label = label;
  s.x = std::move(x);
  s.y = std::move(y);
  s.style = plot::LineStyle::kMarkers;
  s.marker = marker;
  s.color = color;
  return s;
}

plot::Series Curve(const std::string& label, const FitResult& f, double lo, double hi,
                   std::optional<cv::Scalar> color = std::nullopt) {
  plot::Series s;
  s.label = label;
  s.color = color;
  for (int k = 0; k <= 200; ++k) {
    const double x = lo + (hi - lo) * k / 200.0;
    s.x.push_back(x);
    s.y.push_back(f.Eval(x));
  }
  return s;
}

// Residual panel limits: the bulk of the points visible; outliers are drawn at the edge.
double ResidualLimit(const FitResult& f) { return std::max(6.0 * f.robust_scale, 1e-9); }

void ClipToEdge(std::vector<double>* y, double lim, int* clipped) {
  for (double& v : *y) {
    if (std::fabs(v) > lim) {
      v = std::copysign(0.97 * lim, v);
      ++*clipped;
    }
  }
}

plot::Axes ResidualAxes(const std::string& xlabel, const std::string& ylabel, double lim) {
  plot::Axes r;
  r.xlabel = xlabel;
  r.ylabel = ylabel;
  r.zero_line = true;
  r.ylim = std::make_pair(-lim, lim);
  return r;
}

std::string StatsLine(const FitResult& f, const char* unit) {
  char b[160];
  std::snprintf(b, sizeof b, "R^2 %.6f, s = %.2g %s, n = %zu", f.r_squared, f.residual_std, unit, f.n);
  return b;
}

std::string ResidualLine(const FitResult& f, const char* unit) {
  char b[160];
  std::snprintf(b, sizeof b, "max |residual| %.3g %s, %zu outlier%s", f.max_abs_residual, unit, f.outliers.size(),
                f.outliers.size() == 1 ? "" : "s");
  return b;
}

std::string LossLine(const FitResult& f) {
  if (f.loss == Loss::kNone) return "least squares; sigma from residual var.";
  return std::string(LossName(f.loss)) + " loss; sigma from residual var.";
}

// Room above or below the points for the notes box: the y range grown to `grow` times the data's,
// on the side away from the curve's far end.
std::pair<double, double> Room(const std::vector<double>& y, double grow, bool below) {
  const auto [lo, hi] = std::minmax_element(y.begin(), y.end());
  const double span = std::max(*hi - *lo, 1e-9);
  const double pad = 0.05 * span;
  return below ? std::make_pair(*hi - grow * span, *hi + pad) : std::make_pair(*lo - pad, *lo + grow * span);
}

}  // namespace

plot::Figure AmplifierFigure(const AmplifierData& d, const AmplifierFit& fit) {
  const FitResult& f = fit.line.fit;
  plot::Figure fig;
  fig.width = 1100;
  fig.height = 850;
  fig.title = "Calibration of DAC - power amplifier " + (d.name.empty() ? d.path : d.name) +
              (d.serial.empty() ? "" : " (" + d.serial + ")");
  fig.height_ratios = {3, 1};
  plot::Axes top;
  top.ylabel = "amplifier current I (A)";
  top.zero_line = true;
  std::vector<bool> sat(d.dac_V.size(), false);
  for (std::size_t i : fit.saturated) sat[i] = true;
  std::vector<double> ux, uy, dx, dy, sx, sy;
  for (std::size_t i = 0; i < d.dac_V.size(); ++i) {
    if (sat[i]) { sx.push_back(d.dac_V[i]); sy.push_back(d.current_A[i]); continue; }
    const bool down = !d.branch.empty() && d.branch[i] < 0;
    (down ? dx : ux).push_back(d.dac_V[i]);
    (down ? dy : uy).push_back(d.current_A[i]);
  }
  top.series.push_back(Points(d.branch.empty() ? "measured" : "ramp up", plot::Marker::kCircle, ux, uy));
  if (!dx.empty()) top.series.push_back(Points("ramp down", plot::Marker::kTriangle, dx, dy));
  if (!sx.empty()) top.series.push_back(Points("on the clamp (excluded)", plot::Marker::kCross, sx, sy, kGrey));
  std::vector<double> ox, oy;
  for (std::size_t j : f.outliers) {
    ox.push_back(d.dac_V[fit.line.index[j]]);
    oy.push_back(d.current_A[fit.line.index[j]]);
  }
  if (!ox.empty()) {
    auto s = Points("outlier (down-weighted)", plot::Marker::kSquare, ox, oy, kRed);
    s.marker_size = 8;
    top.series.push_back(s);
  }
  const auto [vmin, vmax] = std::minmax_element(d.dac_V.begin(), d.dac_V.end());
  top.series.push_back(Curve("fit I = g V + o", f, *vmin, *vmax, cv::Scalar(0, 0, 0)));
  const int dec = calibration::DecimalsForStd(std::min(f.std[0], f.std[1]));
  top.notes.push_back("I = " + calibration::FormatFixed(f.coef[1], dec) + " V" + Term(f.coef[0], dec, ""));
  top.notes.push_back("g = " + FormatValueStd(f.coef[1], f.std[1]) + " A/V");
  top.notes.push_back("o = " + FormatValueStd(f.coef[0], f.std[0]) + " A");
  top.notes.push_back(StatsLine(f, "A"));
  top.notes.push_back(ResidualLine(f, "A"));
  top.notes.push_back(std::to_string(fit.saturated.size()) + " points on the clamp excluded");
  if (fit.up && fit.down) {
    top.notes.push_back("o_up - o_down = " + FormatValueStd(fit.hysteresis_offset_A, fit.hysteresis_offset_std_A) +
                        " A");
  }
  top.notes.push_back(LossLine(f));
  fig.panels.push_back(top);

  const double lim = ResidualLimit(f);
  plot::Axes res = ResidualAxes("DAC voltage V (V)", "residual (A)", lim);
  std::vector<double> rux, ruy, rdx, rdy;
  for (std::size_t j = 0; j < fit.line.index.size(); ++j) {
    const std::size_t i = fit.line.index[j];
    const bool down = !d.branch.empty() && d.branch[i] < 0;
    (down ? rdx : rux).push_back(d.dac_V[i]);
    (down ? rdy : ruy).push_back(f.residuals[j]);
  }
  int clipped = 0;
  ClipToEdge(&ruy, lim, &clipped);
  ClipToEdge(&rdy, lim, &clipped);
  res.series.push_back(Points("", plot::Marker::kCircle, rux, ruy));
  if (!rdx.empty()) res.series.push_back(Points("", plot::Marker::kTriangle, rdx, rdy));
  res.legend = false;
  if (clipped > 0) res.notes.push_back(std::to_string(clipped) + " beyond the panel, drawn at its edge");
  fig.panels.push_back(res);
  return fig;
}

plot::Figure NoloadFigure(const NoloadData& d, const NoloadFit& fit, int direction) {
  const auto& df = direction > 0 ? fit.forward : fit.reverse;
  if (!df) throw std::invalid_argument("NoloadFigure: no fit for that direction");
  const FitResult& f = df->fit;
  plot::Figure fig;
  fig.width = 1100;
  fig.height = 850;
  fig.title = "No-load (friction) current vs " + std::string(direction > 0 ? "forward" : "reverse") +
              " wheel speed, " + d.motor_set;
  fig.height_ratios = {3, 1};
  plot::Axes top;
  top.ylabel = "no-load current I (A)";
  std::vector<double> x, y, ox, oy;
  for (std::size_t i : df->index) {
    x.push_back(d.wheel_speed_radps[i]);
    y.push_back(d.current_A[i]);
  }
  for (std::size_t j : f.outliers) {
    ox.push_back(x[j]);
    oy.push_back(y[j]);
  }
  top.series.push_back(Points(direction > 0 ? "forward runs" : "reverse runs",
                              direction > 0 ? plot::Marker::kCircle : plot::Marker::kTriangle, x, y));
  if (!ox.empty()) {
    auto s = Points("outlier (down-weighted)", plot::Marker::kSquare, ox, oy, kRed);
    s.marker_size = 8;
    top.series.push_back(s);
  }
  const auto [wmin, wmax] = std::minmax_element(x.begin(), x.end());
  top.series.push_back(Curve("fit I0 = c0 + c1 w + c2 w^2", f, std::min(0.0, *wmin), std::max(0.0, *wmax),
                             cv::Scalar(0, 0, 0)));
  const int dec = calibration::DecimalsForStd(*std::min_element(f.std.begin(), f.std.end()));
  top.notes.push_back("I0 = " + calibration::FormatFixed(f.coef[0], dec) + Term(f.coef[1], dec, "w") + Term(f.coef[2], dec, "w^2"));
  top.notes.push_back("c0 = " + FormatValueStd(f.coef[0], f.std[0]) + " A");
  top.notes.push_back("c1 = " + FormatValueStd(f.coef[1], f.std[1]) + " A s");
  top.notes.push_back("c2 = " + FormatValueStd(f.coef[2], f.std[2]) + " A s^2");
  top.notes.push_back(StatsLine(f, "A"));
  top.notes.push_back(ResidualLine(f, "A"));
  char b[200];
  std::snprintf(b, sizeof b, "P_f = VI - I^2 R_a <= %.3g W (R_a %g ohm)", std::fabs(df->max_friction_power_W),
                d.armature_resistance_ohm);
  top.notes.push_back(b);
  // The curve rises away from w = 0: room for the notes on the side of zero current.
  top.ylim = Room(y, 2.2, direction > 0);
  top.notes.push_back(LossLine(f));
  fig.panels.push_back(top);
  const double lim = ResidualLimit(f);
  plot::Axes res = ResidualAxes("wheel speed w (rad/s), signed", "residual (A)", lim);
  std::vector<double> ry = f.residuals;
  int clipped = 0;
  ClipToEdge(&ry, lim, &clipped);
  res.series.push_back(Points("", direction > 0 ? plot::Marker::kCircle : plot::Marker::kTriangle, x, ry));
  res.legend = false;
  if (clipped > 0) res.notes.push_back(std::to_string(clipped) + " beyond the panel, drawn at its edge");
  fig.panels.push_back(res);
  return fig;
}

plot::Figure TorqueConstantFigure(const NoloadData& d, const NoloadFit& fit) {
  const FitResult& f = fit.torque_constant;
  plot::Figure fig;
  fig.width = 1100;
  fig.height = 850;
  fig.title = "Back-EMF line V - I R_a = K_t w, " + d.motor_set;
  fig.height_ratios = {3, 1};
  plot::Axes top;
  top.ylabel = "V - I R_a (V)";
  top.zero_line = true;
  std::vector<double> fx, fy, rx, ry, fr, rr;
  for (std::size_t j = 0; j < fit.torque_constant_index.size(); ++j) {
    const double w = d.wheel_speed_radps[fit.torque_constant_index[j]];
    (w > 0 ? fx : rx).push_back(w);
    (w > 0 ? fy : ry).push_back(fit.back_emf_V[j]);
    (w > 0 ? fr : rr).push_back(f.residuals[j]);
  }
  top.series.push_back(Points("forward", plot::Marker::kCircle, fx, fy));
  top.series.push_back(Points("reverse", plot::Marker::kTriangle, rx, ry));
  std::vector<double> all = fx;
  all.insert(all.end(), rx.begin(), rx.end());
  const auto [wmin, wmax] = std::minmax_element(all.begin(), all.end());
  top.series.push_back(Curve("fit K_t w", f, *wmin, *wmax, cv::Scalar(0, 0, 0)));
  top.notes.push_back("K_t = " + FormatValueStd(f.coef[0], f.std[0]) + " N m/A (wheel side)");
  top.notes.push_back("motor side K_t / " + calibration::FormatFixed(d.gear_ratio, 1) + " = " +
                      FormatValueStd(fit.motor_torque_constant_Nm_per_A, fit.motor_torque_constant_std) + " N m/A");
  top.notes.push_back(StatsLine(f, "V"));
  top.notes.push_back(ResidualLine(f, "V"));
  top.notes.push_back(LossLine(f));
  fig.panels.push_back(top);
  const double lim = ResidualLimit(f);
  plot::Axes res = ResidualAxes("wheel speed w (rad/s), signed", "residual (V)", lim);
  int clipped = 0;
  ClipToEdge(&fr, lim, &clipped);
  ClipToEdge(&rr, lim, &clipped);
  res.series.push_back(Points("", plot::Marker::kCircle, fx, fr));
  res.series.push_back(Points("", plot::Marker::kTriangle, rx, rr));
  res.legend = false;
  if (clipped > 0) res.notes.push_back(std::to_string(clipped) + " beyond the panel, drawn at its edge");
  fig.panels.push_back(res);
  return fig;
}

namespace {
std::string FileName(const std::string& base) {
  std::string s;
  for (char c : base) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-') ? c : '_';
  return s + ".png";
}
}  // namespace

std::vector<std::pair<std::string, plot::Figure>> CalibrationFigures(const calibration::CalibrateResult& r) {
  std::vector<std::pair<std::string, plot::Figure>> out;
  for (const auto& a : r.amplifiers) out.emplace_back(FileName(a.name), AmplifierFigure(a.data, a.fit));
  for (const auto& n : r.noload) {
    for (const auto* df : {&n.fit.forward, &n.fit.reverse}) {
      if (!*df) continue;
      const int direction = (*df)->direction;
      out.emplace_back(FileName(n.data.motor_set + "_" + (direction > 0 ? "forward" : "reverse")),
                       NoloadFigure(n.data, n.fit, direction));
    }
    out.emplace_back(FileName(n.data.motor_set + "_torque_constant"), TorqueConstantFigure(n.data, n.fit));
  }
  return out;
}

}  // namespace wmrid::report
