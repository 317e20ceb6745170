#include "wmrid/report/identification_plots.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace wmrid::plot {
namespace {

std::vector<double> Times(std::size_t n, double T) {
  std::vector<double> t(n);
  for (std::size_t k = 0; k < n; ++k) t[k] = static_cast<double>(k) * T;
  return t;
}

std::string Num(double v, int prec) {
  if (!std::isfinite(v)) return "n/a";
  std::ostringstream os;
  os << std::setprecision(prec) << v;
  return os.str();
}

// The finite samples of v (scaled) against t.
Series Finite(std::string label, const std::vector<double>& t, const std::vector<double>& v, double scale) {
  Series s;
  s.label = std::move(label);
  for (std::size_t k = 0; k < v.size(); ++k)
    if (std::isfinite(v[k])) s.x.push_back(t[k]), s.y.push_back(scale * v[k]);
  return s;
}

}  // namespace

Figure EquationErrorFigure(const EquationErrorPlot& d) {
  Figure f;
  f.title = "equation error: " + d.run;
  const std::size_t n = d.measured[0].size();
  const auto t = Times(n, d.period_s);
  Axes top;
  top.ylabel = d.acceleration_form ? "wheel acceleration (rad/s^2)" : "wheel current (A)";
  Axes bottom;
  bottom.ylabel = d.acceleration_form ? "residual (rad/s^2)" : "residual (A)";
  bottom.xlabel = "time (s)";
  bottom.zero_line = true;
  const char* side[2] = {"left", "right"};
  for (int s = 0; s < 2; ++s) {
    Series m, model, r;
    m.label = std::string("measured ") + side[s];
    model.label = std::string("model ") + side[s];
    model.style = LineStyle::kDashed;
    r.label = side[s];
    for (std::size_t k = 0; k < n; ++k) {
      const double e = d.residual[s][k];
      if (!std::isfinite(e)) continue;
      m.x.push_back(t[k]), m.y.push_back(d.measured[s][k]);
      model.x.push_back(t[k]), model.y.push_back(d.measured[s][k] - e);
      r.x.push_back(t[k]), r.y.push_back(e);
    }
    top.series.push_back(std::move(m));
    top.series.push_back(std::move(model));
    bottom.series.push_back(std::move(r));
  }
  f.panels.push_back(std::move(top));
  f.panels.push_back(std::move(bottom));
  if (d.swing) {
    Axes sw;
    sw.ylabel = "swing residual (N m)";
    sw.xlabel = "time (s)";
    sw.zero_line = true;
    sw.series.push_back(Finite("swing", t, d.swing_residual_Nm, 1));
    f.panels.push_back(std::move(sw));
    f.height_ratios = {2, 1, 1};
    f.height = 900;
  } else {
    f.height_ratios = {2, 1};
  }
  bool empty = true;
  for (const auto& p : f.panels)
    for (const auto& s : p.series) empty = empty && s.x.empty();
  if (empty) f.panels.front().notes.push_back("no usable equation-error row in this run");
  return f;
}

Figure ShootingFigure(const ShootingPlot& d) {
  Figure f;
  f.title = "output error (multiple shooting): " + d.run;
  const auto t = Times(d.residual_rad[0].size(), d.period_s);
  Axes angles;
  angles.ylabel = "angle residual (mrad)";
  angles.zero_line = true;
  angles.series = {Finite("left wheel", t, d.residual_rad[0], 1e3), Finite("right wheel", t, d.residual_rad[1], 1e3)};
  const auto& sw = d.residual_rad[2];
  const bool swing = std::any_of(sw.begin(), sw.end(), [](double v) { return std::isfinite(v); });
  if (swing) angles.series.push_back(Finite("swing", t, sw, 1e3));
  Axes white;
  white.ylabel = "innovation (whitened)";
  white.xlabel = "time (s)";
  white.zero_line = true;
  white.series = {Finite("left wheel", t, d.innovation[0], 1), Finite("right wheel", t, d.innovation[1], 1)};
  if (swing) white.series.push_back(Finite("swing", t, d.innovation[2], 1));
  bool empty = true;
  for (const auto& s : angles.series) empty = empty && s.x.empty();
  if (empty) angles.notes.push_back("no shooting segment in this run (never moving, no swing)");
  f.panels = {std::move(angles), std::move(white)};
  f.height_ratios = {1, 1};
  return f;
}

Figure SimulationFigure(const SimulationPlot& d) {
  Figure f;
  f.title = std::string(d.driven_by_currents ? "simulation under the logged currents: " : "simulation under the logged DAC input: ") + d.run + (d.held_out ? " (held out)" : "");
  const auto t = Times(d.measured[0].size(), d.period_s);
  const char* ylabel[3] = {"left wheel angle (rad)", "right wheel angle (rad)", "swing angle (rad)"};
  for (int ch = 0; ch < d.channels; ++ch) {
    auto series = [&t](std::string label, const std::vector<double>& v) {
      Series s;
      s.label = std::move(label);
      s.x = t;
      s.y = v;
      return s;
    };
    Axes a;
    a.ylabel = ylabel[ch];
    Series sn = series("nominal (fit " + Num(d.nominal_fit_percent[ch], 4) + " %)", d.nominal[ch]);
    sn.style = LineStyle::kDashed;
    a.series = {series("measured", d.measured[ch]),
                series("identified (fit " + Num(d.identified_fit_percent[ch], 4) + " %)", d.identified[ch]), sn};
    f.panels.push_back(std::move(a));
  }
  f.panels.back().xlabel = "time (s)";
  f.height = 300 * static_cast<int>(f.panels.size()) + 100;
  return f;
}

}  // namespace wmrid::plot
