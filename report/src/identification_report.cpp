#include "wmrid/report/identification_report.hpp"

#include <filesystem>

#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/report/identification_plots.hpp"

namespace wmrid::report {
namespace {

plot::Figure ResidualFigure(const id::IdentifyResult& r, const id::RunReport& d, const RunLog& log) {
  const auto i = static_cast<std::size_t>(d.index);
  const id::RawResiduals& raw = r.fit.residuals[i];
  if (r.method == id::Method::kOutputError) {
    plot::ShootingPlot p;
    p.run = d.name;
    p.period_s = log.control_period_s;
    p.residual_rad[0] = raw.left, p.residual_rad[1] = raw.right, p.residual_rad[2] = raw.swing;
    for (int ch = 0; ch < 3; ++ch) p.innovation[ch] = r.fit.whitened[ch][i];
    return plot::ShootingFigure(p);
  }
  const id::ConditionedRun& c = r.conditioned[i];
  plot::EquationErrorPlot p;
  p.run = d.name;
  p.period_s = c.period_s;
  p.acceleration_form = r.acceleration_form;
  p.measured[0] = r.acceleration_form ? c.wheel_accel_left_radps2 : c.current_left_A;
  p.measured[1] = r.acceleration_form ? c.wheel_accel_right_radps2 : c.current_right_A;
  p.residual[0] = raw.left, p.residual[1] = raw.right;
  p.swing = c.swing;
  p.swing_residual_Nm = raw.swing;
  return plot::EquationErrorFigure(p);
}

plot::Figure RunSimulationFigure(const id::RunReport& d, const RunLog& log) {
  plot::SimulationPlot s;
  s.run = d.name;
  s.held_out = !d.used;
  s.period_s = log.control_period_s;
  s.channels = d.identified.channel[id::kFitSwing].empty() ? 2 : 3;
  s.driven_by_currents = d.identified.driven_by_currents;
  s.measured[0] = log.wheel_left_rad, s.measured[1] = log.wheel_right_rad, s.measured[2] = log.swing_rad;
  for (int ch = 0; ch < 3; ++ch) {
    s.identified[ch] = d.identified.channel[ch], s.nominal[ch] = d.nominal.channel[ch];
    s.identified_fit_percent[ch] = d.identified.fit_percent[ch], s.nominal_fit_percent[ch] = d.nominal.fit_percent[ch];
  }
  return plot::SimulationFigure(s);
}

}  // namespace

std::vector<std::pair<std::string, plot::Figure>> IdentificationFigures(const id::IdentifyRequest& rq,
                                                                        const id::IdentifyResult& r) {
  std::vector<std::pair<std::string, plot::Figure>> figures;
  for (const auto& d : r.runs) {
    const RunLog& log = (d.used ? rq.runs : rq.hold_out)[static_cast<std::size_t>(d.index)].log;
    if (d.used) {
      const char* kind = r.method == id::Method::kOutputError ? "_output_error.png" : "_equation_error.png";
      figures.emplace_back(d.name + kind, ResidualFigure(r, d, log));
    }
    figures.emplace_back(d.name + "_simulation.png", RunSimulationFigure(d, log));
  }
  return figures;
}

void WriteIdentificationReport(const id::IdentifyRequest& rq, const id::IdentifyResult& r, const std::string& json_text,
                               const std::string& folder) {
  namespace fs = std::filesystem;
  const auto figures = IdentificationFigures(rq, r);
  for (const auto& f : figures) (void)plot::Render(f.second);
  fs::create_directories(folder);
  WriteFileAtomic((fs::path(folder) / "identification.json").string(), json_text);
  WriteFileAtomic((fs::path(folder) / "identification.txt").string(), id::TextReport(r));
  for (const auto& f : figures) plot::SavePng(f.second, (fs::path(folder) / f.first).string());
}

}  // namespace wmrid::report
