// Validation of identified parameters by simulation under the logged input (see identify.hpp).
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "wmrid/identification/identify.hpp"
#include "wmrid/models/kinematics.hpp"
#include "wmrid/models/plant.hpp"

namespace wmrid::id {

double FitPercent(const std::vector<double>& y, const std::vector<double>& yhat) {
  if (y.size() != yhat.size()) throw std::invalid_argument("FitPercent: lengths differ");
  if (y.empty()) return NAN;
  double mean = 0;
  for (double v : y) mean += v;
  mean /= static_cast<double>(y.size());
  double num = 0, den = 0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    num += (y[k] - yhat[k]) * (y[k] - yhat[k]);
    den += (y[k] - mean) * (y[k] - mean);
  }
  if (!(den > 0)) return NAN;
  return 100.0 * (1.0 - std::sqrt(num / den));
}

Simulation SimulateLoggedInput(const RunLog& log, const RobotConfig& params, double swing_offset_rad) {
  const std::size_t n = log.size();
  if (n < 3) throw std::invalid_argument("SimulateLoggedInput: at least 3 rows are needed");
  RobotConfig cfg = params;
  cfg.physical.load.present = log.load_present;
  const double T = cfg.control.period_s;
  // The plant of models/ without floor disturbance, from the logged initial state, each logged DAC
  // pair held for one period (the DAC quantizes them again: a no-op on logged codes).
  PlantOptions options;
  options.disturbance = false;
  Plant plant(cfg, log.seed, options);
  PlantState initial;
  initial.theta_left_rad = log.wheel_left_rad[0];
  initial.theta_right_rad = log.wheel_right_rad[0];
  const double wl = (log.wheel_left_rad[1] - log.wheel_left_rad[0]) / T;
  const double wr = (log.wheel_right_rad[1] - log.wheel_right_rad[0]) / T;
  BodyFromWheelRates(cfg.physical, wl, wr, &initial.u1_mps, &initial.u6_radps);
  initial.stuck = wl == 0 && wr == 0;
  if (log.load_present && log.has_swing()) {
    initial.swing_rad = log.swing_rad[0] - swing_offset_rad;
    initial.u7_radps = (log.swing_rad[1] - log.swing_rad[0]) / T;
  }
  plant.Reset(initial);
  Simulation s;
  s.driven_by_currents = !log.has_dac();
  for (auto& c : s.channel) c.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const PlantState& x = plant.state();
    s.channel[kFitWheelLeft][k] = x.theta_left_rad;
    s.channel[kFitWheelRight][k] = x.theta_right_rad;
    s.channel[kFitSwing][k] = x.swing_rad + swing_offset_rad;
    if (k + 1 == n) break;
    if (s.driven_by_currents)
      plant.Advance(DriveInput<double>{log.current_left_A[k], log.current_right_A[k], 0.0, 0.0}, T);
    else
      plant.Step(log.dac_left_V[k], log.dac_right_V[k]);
  }
  s.fit_percent[kFitWheelLeft] = FitPercent(log.wheel_left_rad, s.channel[kFitWheelLeft]);
  s.fit_percent[kFitWheelRight] = FitPercent(log.wheel_right_rad, s.channel[kFitWheelRight]);
  if (log.load_present && log.has_swing()) s.fit_percent[kFitSwing] = FitPercent(log.swing_rad, s.channel[kFitSwing]);
  else s.channel[kFitSwing].clear();
  return s;
}

std::vector<double> Autocorrelation(const std::vector<double>& e, int max_lag, int* used) {
  const int n = static_cast<int>(e.size());
  double mean = 0;
  int cnt = 0;
  for (double v : e)
    if (std::isfinite(v)) mean += v, ++cnt;
  if (used) *used = cnt;
  std::vector<double> r(static_cast<std::size_t>(std::max(max_lag, 0) + 1), NAN);
  if (cnt < 2) return r;
  mean /= cnt;
  double c0 = 0;
  for (double v : e)
    if (std::isfinite(v)) c0 += (v - mean) * (v - mean);
  if (!(c0 > 0)) return r;
  for (int h = 0; h <= max_lag; ++h) {
    double c = 0;
    for (int k = h; k < n; ++k) {
      const double a = e[static_cast<std::size_t>(k)], b = e[static_cast<std::size_t>(k - h)];
      if (std::isfinite(a) && std::isfinite(b)) c += (a - mean) * (b - mean);
    }
    r[static_cast<std::size_t>(h)] = c / c0;
  }
  return r;
}

}  // namespace wmrid::id
