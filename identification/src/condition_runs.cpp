// Conditioning of the logs for the equation error (identify.hpp): wheel and swing rates and
// accelerations by the difference stencils, the hat-averaged held current, the rows in use, the
// analytic noise levels, and the reference motion with its model currents.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "equation_error_internal.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/models/actuator.hpp"
#include "wmrid/models/dynamics.hpp"
#include "wmrid/models/sensors.hpp"

namespace wmrid::id {
namespace ee {

double SwingOffsetStart(const ConditionedRun& run) {
  double sum = 0;
  int n = 0;
  for (int k = run.first_row; k < run.end_row; ++k) {
    sum += run.swing_rad[static_cast<std::size_t>(k)];
    ++n;
  }
  return n > 0 ? sum / n : 0.0;
}

// Swing rate and acceleration of rows 1 .. n-2 from the angles (identify.hpp): the rate a
// five-point difference where the log allows it (the two-point one attenuates the pendulum's rate
// by sin(w T) / (w T), which the pivot damping would absorb), the acceleration the second
// difference.
void SwingDifferenceAt(const std::vector<double>& z, double T, std::size_t j, double* u7, double* a7) {
  const std::size_t un = z.size();
  if (j < 1 || j + 1 >= un) {
    *u7 = *a7 = 0.0;
    return;
  }
  *u7 = j >= 2 && j + 2 < un ? (z[j - 2] - 8 * z[j - 1] + 8 * z[j + 1] - z[j + 2]) / (12 * T)
                             : (z[j + 1] - z[j - 1]) / (2 * T);
  *a7 = (z[j + 1] - 2 * z[j] + z[j - 1]) / (T * T);
}

void SwingDifferences(const std::vector<double>& z, double T, std::vector<double>* u7, std::vector<double>* a7) {
  u7->assign(z.size(), 0.0);
  a7->assign(z.size(), 0.0);
  for (std::size_t j = 0; j < z.size(); ++j) SwingDifferenceAt(z, T, j, &(*u7)[j], &(*a7)[j]);
}

}  // namespace ee
namespace {

using ee::HasOffset;
using ee::SwingDifferences;
using ee::SwingOffsetStart;

constexpr int kMinRows = 10;

double Sensitivity(const RobotParams<double>& p, double al, double ar, bool left) {
  Motion<double> m{0.0, Vec3<double>(0.3, 0.0, 0.0)};
  auto current = [&](double a_l, double a_r) {
    Vec3<double> ud(0, 0, 0);
    BodyFromWheelRates(p, a_l, a_r, &ud[0], &ud[1]);
    const auto id = InverseDynamics(p, m, ud);
    return left ? id.current_left_A : id.current_right_A;
  };
  return current(al, ar) - current(0, 0);
}

// d theta_ddot / d I of one wheel (its own current).
double AccelerationPerAmp(const RobotParams<double>& p, bool left) {
  Motion<double> m{0.0, Vec3<double>(0.3, 0.0, 0.0)};
  auto acc = [&](double i) {
    const Vec3<double> f = ForwardDynamics(p, m, DriveInput<double>{left ? i : 0.0, left ? 0.0 : i});
    const double r = p.geometry.wheel_radius_m, b = p.geometry.half_track_m;
    return left ? (f[0] - b * f[1]) / r : (f[0] + b * f[1]) / r;
  };
  return acc(1.0) - acc(0.0);
}

// The log's validity for the equation error against the parameters; throws InputError naming the
// log and the key.
void ValidateLog(const RunLog& log, const RobotConfig& ref) {
  const double T = ref.control.period_s;
  if (!log.robot.empty() && log.robot != ref.robot)
    throw InputError(log.path, 0, 0, "robot",
                     "log of robot '" + log.robot + "', but the parameters are for '" + ref.robot + "'");
  if (std::abs(log.control_period_s - T) > 1e-9 * T) {
    std::ostringstream os;
    os << "control period " << log.control_period_s << " s differs from the parameters' control.period_s = " << T
       << " s (all logs must share the control period of --params)";
    throw InputError(log.path, 0, 0, "control_period_s", os.str());
  }
  const int n = static_cast<int>(log.size());
  if (n < kMinRows)
    throw InputError(log.path, 0, 0, "t_s", "too short: " + std::to_string(n) + " samples, at least " +
                                             std::to_string(kMinRows) + " are needed for the differences");
  if (log.load_present && !log.has_swing())
    throw InputError(log.path, 0, 0, "swing_rad", "load_present is set but the log has no swing_rad column");
}

// The held current of every period [A]: from the DAC through the calibrated amplifier line, or the
// read-back (config.current).
void HeldCurrents(const RunLog& log, const RobotParams<double>& p, const IdentifyConfig& config, std::vector<double>* il,
                  std::vector<double>* ir) {
  const std::size_t un = log.size();
  il->assign(un, 0.0);
  ir->assign(un, 0.0);
  if (config.current == CurrentSource::kDac) RequireDac(log, "the equation error with current: dac (current: readback uses the logged currents)");
  for (std::size_t k = 0; k < un; ++k) {
    if (config.current == CurrentSource::kDac) {
      (*il)[k] = AmplifierCurrent(p.left, log.dac_left_V[k]);
      (*ir)[k] = AmplifierCurrent(p.right, log.dac_right_V[k]);
    } else {
      (*il)[k] = log.current_left_A[k];
      (*ir)[k] = log.current_right_A[k];
    }
  }
}

// Hat weight of the held current of period k + m in the average over [k - s, k + s].
double HatWeight(int m, int sp) { return (sp - std::abs(m + 0.5)) / (sp * sp); }

// The hat average of the held currents i over [j - sp, j + sp) (WheelSignals' current).
double HatAverage(const std::vector<double>& i, int j, int sp) {
  double sum = 0;
  for (int m = -sp; m < sp; ++m) sum += HatWeight(m, sp) * i[static_cast<std::size_t>(j + m)];
  return sum;
}

// Wheel rates, accelerations over the span sp and the hat-averaged held currents (identify.hpp).
void WheelSignals(const RunLog& log, const std::vector<double>& il, const std::vector<double>& ir, int sp, double T,
                  ConditionedRun* c) {
  const auto& tl = log.wheel_left_rad;
  const auto& tr = log.wheel_right_rad;
  const int n = static_cast<int>(log.size());
  const auto un = static_cast<std::size_t>(n);
  const double hs = sp * T;
  for (std::size_t j = 1; j + 1 < un; ++j) {
    c->wheel_rate_left_radps[j] = (tl[j + 1] - tl[j - 1]) / (2 * T);
    c->wheel_rate_right_radps[j] = (tr[j + 1] - tr[j - 1]) / (2 * T);
    const int jj = static_cast<int>(j);
    if (jj < sp || jj + sp >= n) continue;
    const auto a = static_cast<std::size_t>(jj - sp), b = static_cast<std::size_t>(jj + sp);
    c->wheel_accel_left_radps2[j] = (tl[b] - 2 * tl[j] + tl[a]) / (hs * hs);
    c->wheel_accel_right_radps2[j] = (tr[b] - 2 * tr[j] + tr[a]) / (hs * hs);
    // The rates for the state terms are hat-averaged over the same window as the current (s = 1:
    // the central difference): a central difference over one period would carry the encoders'
    // quantization into the friction regressors, which the AR whitening then amplifies.
    double rl = 0, rr = 0;
    for (int m = -sp; m < sp; ++m) {
      const double w = HatWeight(m, sp);
      const auto i = static_cast<std::size_t>(jj + m);
      rl += w * (tl[i + 1] - tl[i]);
      rr += w * (tr[i + 1] - tr[i]);
    }
    c->current_left_A[j] = HatAverage(il, jj, sp);
    c->current_right_A[j] = HatAverage(ir, jj, sp);
    c->wheel_rate_left_radps[j] = rl / T;
    c->wheel_rate_right_radps[j] = rr / T;
  }
}

// Reference wheel motion and the model currents for it, on the same stencils (the load swing as
// measured, less its offset's start value where one is estimated: a shifted encoder zero changes
// nothing).
void ReferenceSignals(const RunLog& log, const RobotParams<double>& p, const IdentifyConfig& config, int sp, double T,
                      ConditionedRun* c) {
  const int n = static_cast<int>(log.size());
  const auto un = static_cast<std::size_t>(n);
  const double hs = sp * T;
  const double zeta0 = HasOffset(*c, config) ? SwingOffsetStart(*c) : 0.0;
  for (auto* v : {&c->reference_wheel_rate_left_radps, &c->reference_wheel_rate_right_radps, &c->reference_wheel_accel_left_radps2, &c->reference_wheel_accel_right_radps2, &c->reference_current_left_A, &c->reference_current_right_A}) v->assign(un, 0.0);
  std::vector<double> ril(un, 0.0), rir(un, 0.0);
  for (std::size_t j = 0; j < un; ++j) {
    const WheelRates<double> w = WheelRatesFromBody(p, log.u1_d_mps[j], log.u6_d_radps[j]);
    c->reference_wheel_rate_left_radps[j] = w.left_radps;
    c->reference_wheel_rate_right_radps[j] = w.right_radps;
  }
  for (std::size_t j = 1; j + 1 < un; ++j) {
    Motion<double> m;
    m.swing_rad = c->swing ? c->swing_rad[j] - zeta0 : 0.0;
    m.u = Vec3<double>(log.u1_d_mps[j], log.u6_d_radps[j], c->swing_rate_radps[j]);
    const Vec3<double> ud((log.u1_d_mps[j + 1] - log.u1_d_mps[j - 1]) / (2 * T),
                          (log.u6_d_radps[j + 1] - log.u6_d_radps[j - 1]) / (2 * T), c->swing_accel_radps2[j]);
    RobotParams<double> pl = p;
    pl.load.present = c->load;
    const InverseResult<double> id = InverseDynamics(pl, m, ud);
    ril[j] = id.current_left_A;
    rir[j] = id.current_right_A;
  }
  for (int jj = sp; jj + sp < n; ++jj) {
    const auto j = static_cast<std::size_t>(jj);
    const auto a = static_cast<std::size_t>(jj - sp), b = static_cast<std::size_t>(jj + sp);
    c->reference_wheel_accel_left_radps2[j] = (c->reference_wheel_rate_left_radps[b] - c->reference_wheel_rate_left_radps[a]) / (2 * hs);
    c->reference_wheel_accel_right_radps2[j] = (c->reference_wheel_rate_right_radps[b] - c->reference_wheel_rate_right_radps[a]) / (2 * hs);
    double sl = 0, sr = 0;
    for (int m = -sp; m < sp; ++m) {
      const double w = HatWeight(m, sp);
      sl += w * ril[static_cast<std::size_t>(jj + m)];
      sr += w * rir[static_cast<std::size_t>(jj + m)];
    }
    c->reference_current_left_A[j] = sl;
    c->reference_current_right_A[j] = sr;
  }
}

// The rows in use: wheel rows where every period of the stencil rolls faster than
// min_contact_speed_mps, swing rows wherever the swing is logged.
void UsableRows(const RunLog& log, double wheel_radius_m, const IdentifyConfig& config, int sp, double T,
                ConditionedRun* c) {
  const auto& tl = log.wheel_left_rad;
  const auto& tr = log.wheel_right_rad;
  const double vmin = config.min_contact_speed_mps;
  const double r = wheel_radius_m;
  for (int k = c->first_row; k < c->end_row; ++k) {
    bool moving = true;
    for (int j = k - sp; j < k + sp && moving; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      moving = std::abs(tl[uj + 1] - tl[uj]) * r / T >= vmin && std::abs(tr[uj + 1] - tr[uj]) * r / T >= vmin;
    }
    c->wheel_ok[static_cast<std::size_t>(k)] = moving;
    c->swing_ok[static_cast<std::size_t>(k)] = c->swing;
    c->used_wheel += moving;
    c->used_swing += c->swing;
  }
}

// Analytic noise of one residual: uniform quantization (q^2 / 12) through the second difference
// (1, -2, 1: x6), and the read-back noise of the averaged current where it is used.
void AnalyticNoiseLevels(const RobotConfig& ref, const IdentifyConfig& config, int sp, ConditionedRun* c) {
  const RobotParams<double>& p = ref.physical;
  const double T = ref.control.period_s;
  const double hs = sp * T;
  const double qw = 1.0 / CountsPerRad(ref.sensors.wheel_encoder_lines, p.left.gear_ratio);
  const double sa = qw / std::sqrt(12.0) * std::sqrt(6.0) / (hs * hs);
  RobotParams<double> pn = p;
  pn.load.present = false;
  double w2 = 0;  // sum of the squared hat weights: read-back noise of the averaged current
  for (int m = -sp; m < sp; ++m) w2 += std::pow(HatWeight(m, sp), 2);
  const double rb = config.current == CurrentSource::kReadback
                        ? ref.sensors.current_noise_A / std::sqrt(ref.sensors.current_average_samples) * std::sqrt(w2)
                        : 0.0;
  for (int side = 0; side < 2; ++side) {
    double var = 0;
    if (c->acceleration_form) {
      const double g = AccelerationPerAmp(pn, side == 0);
      var = sa * sa + rb * rb * g * g;
    } else {
      const double s1 = Sensitivity(pn, 1, 0, side == 0), s2 = Sensitivity(pn, 0, 1, side == 0);
      var = sa * sa * (s1 * s1 + s2 * s2) + rb * rb;
    }
    c->wheel_residual_std[side] = std::sqrt(var);
  }
  const double qs = 1.0 / CountsPerRad(ref.sensors.swing_encoder_lines, ref.sensors.swing_gear_ratio);
  const double J = LoadSwingInertia(p);
  c->swing_residual_std_Nm = J * qs / std::sqrt(12.0) * std::sqrt(6.0) / (T * T);
  c->swing_step_rad = qs;
}

ConditionedRun ConditionRun(const RunLog& log, const RobotConfig& ref, const IdentifyConfig& config) {
  ValidateLog(log, ref);
  const RobotParams<double>& p = ref.physical;
  const double T = ref.control.period_s;
  const int n = static_cast<int>(log.size());
  ConditionedRun c;
  c.name = log.path;
  c.load = log.load_present;
  c.swing = log.load_present && log.has_swing();
  c.period_s = T;
  c.acceleration_form = config.acceleration_form;
  const auto un = static_cast<std::size_t>(n);
  for (auto* v : {&c.wheel_rate_left_radps, &c.wheel_rate_right_radps, &c.wheel_accel_left_radps2, &c.wheel_accel_right_radps2, &c.swing_rad, &c.swing_rate_radps, &c.swing_accel_radps2, &c.current_left_A, &c.current_right_A}) v->assign(un, 0.0);
  c.wheel_ok.assign(un, 0);
  c.swing_ok.assign(un, 0);
  std::vector<double> il, ir;
  HeldCurrents(log, p, config, &il, &ir);
  const int sp = std::max(1, config.wheel_difference_span);
  c.first_row = std::max(sp + 1, 3);  // the swing residual reaches two rows either side
  c.end_row = n - c.first_row;
  if (c.end_row <= c.first_row)
    throw InputError(log.path, 0, 0, "t_s", "too short: " + std::to_string(n) + " samples for a difference span of " +
                                             std::to_string(sp));
  if (c.swing) {
    c.swing_rad = log.swing_rad;
    SwingDifferences(c.swing_rad, T, &c.swing_rate_radps, &c.swing_accel_radps2);
  }
  WheelSignals(log, il, ir, sp, T, &c);
  if (log.has_desired()) ReferenceSignals(log, p, config, sp, T, &c);
  UsableRows(log, p.geometry.wheel_radius_m, config, sp, T, &c);
  AnalyticNoiseLevels(ref, config, sp, &c);
  return c;
}

}  // namespace

namespace ee {

void ConditionedCurrents(const RunLog& log, const RobotConfig& ref, const IdentifyConfig& config,
                         std::vector<double>* left, std::vector<double>* right) {
  std::vector<double> il, ir;
  HeldCurrents(log, ref.physical, config, &il, &ir);
  const int n = static_cast<int>(log.size()), sp = std::max(1, config.wheel_difference_span);
  left->assign(log.size(), 0.0);
  right->assign(log.size(), 0.0);
  for (int j = std::max(1, sp); j + sp < n && j + 1 < n; ++j) {
    (*left)[static_cast<std::size_t>(j)] = HatAverage(il, j, sp);
    (*right)[static_cast<std::size_t>(j)] = HatAverage(ir, j, sp);
  }
}

}  // namespace ee

std::vector<ConditionedRun> ConditionRuns(const std::vector<RunLog>& logs, const RobotConfig& ref,
                                          const IdentifyConfig& config) {
  std::vector<ConditionedRun> runs;
  for (const RunLog& log : logs) runs.push_back(ConditionRun(log, ref, config));
  return runs;
}

}  // namespace wmrid::id
