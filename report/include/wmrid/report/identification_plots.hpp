// Figures of an identification (wmrid identify --report), built from plain vectors that
// identification_report.hpp fills from a result: the equation-error residuals of a fitted run,
// the output error's shooting residuals and innovations, and the simulation of a run under its
// logged DAC input (or the logged currents). Every vector is indexed by log row k (time k * period_s); NaN = no value.
#pragma once

#include <string>
#include <vector>

#include "wmrid/report/plot.hpp"

namespace wmrid::plot {

struct EquationErrorPlot {
  std::string run;
  double period_s = 0.1;
  bool acceleration_form = true;         // residuals in rad/s^2 (else A)
  std::vector<double> measured[2];       // left, right: wheel accelerations or held currents
  std::vector<double> residual[2];       // left, right (measured - model)
  bool swing = false;                    // the run has a swing residual panel
  std::vector<double> swing_residual_Nm;
};
Figure EquationErrorFigure(const EquationErrorPlot& data);

struct ShootingPlot {
  std::string run;
  double period_s = 0.1;
  std::vector<double> residual_rad[3];   // wheel left, right, swing: simulated - measured angle
  std::vector<double> innovation[3];     // the same whitened by the segment covariance
};
Figure ShootingFigure(const ShootingPlot& data);

struct SimulationPlot {
  std::string run;
  bool held_out = false;
  double period_s = 0.1;
  int channels = 2;                      // 2 (wheels) or 3 (and the swing)
  bool driven_by_currents = false;       // simulated under the logged currents (no DAC columns)
  std::vector<double> measured[3], identified[3], nominal[3];  // wheel left, right, swing [rad]
  double identified_fit_percent[3] = {0, 0, 0}, nominal_fit_percent[3] = {0, 0, 0};
};
Figure SimulationFigure(const SimulationPlot& data);

}  // namespace wmrid::plot
