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
    sum += run.zeta[static_cast<std::size_t>(k)];
    ++n;
  }
  return n > 0 ? sum / n : 0.0;
}

// Swing rate and acceleration of rows 1 .. n-2 from the angles (identify.hpp): the rate a
// five-point difference where the log allows it (the two-point one attenuates the pendulum's rate
// by sin(w T) / (w T), -3.8 % at 4.8 rad/s and 10 Hz, which the pivot damping absorbed: +5.2 % over
// 50 seeds; the five-point one -0.4 %), the acceleration the second difference.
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

}  // namespace

std::vector<ConditionedRun> ConditionRuns(const std::vector<RunLog>& logs, const RobotConfig& ref,
                                          const IdentifyConfig& config) {
  std::vector<ConditionedRun> runs;
  const RobotParams<double>& p = ref.physical;
  const double T = ref.control.period_s;
  const double r = p.geometry.wheel_radius_m;
  for (const RunLog& log : logs) {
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
    ConditionedRun c;
    c.name = log.path;
    c.load = log.load_present;
    c.swing = log.load_present && log.has_swing();
    c.period_s = T;
    c.acceleration_form = config.acceleration_form;
    const auto un = static_cast<std::size_t>(n);
    for (auto* v : {&c.wl, &c.wr, &c.al, &c.ar, &c.zeta, &c.u7, &c.a7, &c.cur_l, &c.cur_r}) v->assign(un, 0.0);
    c.wheel_ok.assign(un, 0);
    c.swing_ok.assign(un, 0);
    std::vector<double> il(un), ir(un);
    if (config.current == CurrentSource::kDac) RequireDac(log, "the equation error with current: dac (current: readback uses the logged currents)");
    for (std::size_t k = 0; k < un; ++k) {
      if (config.current == CurrentSource::kDac) {
        il[k] = AmplifierCurrent(p.left, log.dac_left_V[k]);
        ir[k] = AmplifierCurrent(p.right, log.dac_right_V[k]);
      } else {
        il[k] = log.current_left_A[k];
        ir[k] = log.current_right_A[k];
      }
    }
    const auto& tl = log.wheel_left_rad;
    const auto& tr = log.wheel_right_rad;
    const int sp = std::max(1, config.wheel_difference_span);
    c.first_row = std::max(sp + 1, 3);  // the swing residual reaches two rows either side
    c.end_row = n - c.first_row;
    if (c.end_row <= c.first_row)
      throw InputError(log.path, 0, 0, "t_s", "too short: " + std::to_string(n) + " samples for a difference span of " +
                                               std::to_string(sp));
    const double hs = sp * T;
    if (c.swing) {
      c.zeta = log.swing_rad;
      SwingDifferences(c.zeta, T, &c.u7, &c.a7);
    }
    for (std::size_t j = 1; j + 1 < un; ++j) {
      c.wl[j] = (tl[j + 1] - tl[j - 1]) / (2 * T);
      c.wr[j] = (tr[j + 1] - tr[j - 1]) / (2 * T);
      const int jj = static_cast<int>(j);
      if (jj < sp || jj + sp >= n) continue;
      const auto a = static_cast<std::size_t>(jj - sp), b = static_cast<std::size_t>(jj + sp);
      c.al[j] = (tl[b] - 2 * tl[j] + tl[a]) / (hs * hs);
      c.ar[j] = (tr[b] - 2 * tr[j] + tr[a]) / (hs * hs);
      // The rates for the state terms are hat-averaged over the same window as the current (s = 1:
      // the central difference). A central difference over one period would add quantization noise
      // to the friction regressors; at 100 Hz with s = 30 the AR whitening differences the
      // residuals, so that noise is as large as the signal and the yaw inertia is pushed up
      // (measured: 61 instead of 27.8 kg m^2 on the bench's 6 min log).
      double sl = 0, sr = 0, rl = 0, rr = 0;
      for (int m = -sp; m < sp; ++m) {
        const double w = (sp - std::abs(m + 0.5)) / (sp * sp);
        const auto i = static_cast<std::size_t>(jj + m);
        sl += w * il[i];
        sr += w * ir[i];
        rl += w * (tl[i + 1] - tl[i]);
        rr += w * (tr[i + 1] - tr[i]);
      }
      c.cur_l[j] = sl;
      c.cur_r[j] = sr;
      c.wl[j] = rl / T;
      c.wr[j] = rr / T;
    }
    if (log.has_desired()) {
      // Reference wheel motion and the model currents for it (the load swing as measured, less its
      // offset's start value where one is estimated: a shifted encoder zero changes nothing).
      const double zeta0 = HasOffset(c, config) ? SwingOffsetStart(c) : 0.0;
      for (auto* v : {&c.ref_wl, &c.ref_wr, &c.ref_al, &c.ref_ar, &c.ref_cur_l, &c.ref_cur_r}) v->assign(un, 0.0);
      std::vector<double> ril(un, 0.0), rir(un, 0.0);
      for (std::size_t j = 0; j < un; ++j) {
        const WheelRates<double> w = WheelRatesFromBody(p, log.u1_d_mps[j], log.u6_d_radps[j]);
        c.ref_wl[j] = w.left_radps;
        c.ref_wr[j] = w.right_radps;
      }
      for (std::size_t j = 1; j + 1 < un; ++j) {
        Motion<double> m;
        m.swing_rad = c.swing ? c.zeta[j] - zeta0 : 0.0;
        m.u = Vec3<double>(log.u1_d_mps[j], log.u6_d_radps[j], c.u7[j]);
        const Vec3<double> ud((log.u1_d_mps[j + 1] - log.u1_d_mps[j - 1]) / (2 * T),
                              (log.u6_d_radps[j + 1] - log.u6_d_radps[j - 1]) / (2 * T), c.a7[j]);
        RobotParams<double> pl = p;
        pl.load.present = c.load;
        const InverseResult<double> id = InverseDynamics(pl, m, ud);
        ril[j] = id.current_left_A;
        rir[j] = id.current_right_A;
      }
      for (int jj = sp; jj + sp < n; ++jj) {
        const auto j = static_cast<std::size_t>(jj);
        const auto a = static_cast<std::size_t>(jj - sp), b = static_cast<std::size_t>(jj + sp);
        c.ref_al[j] = (c.ref_wl[b] - c.ref_wl[a]) / (2 * hs);
        c.ref_ar[j] = (c.ref_wr[b] - c.ref_wr[a]) / (2 * hs);
        double sl = 0, sr = 0;
        for (int m = -sp; m < sp; ++m) {
          const double w = (sp - std::abs(m + 0.5)) / (sp * sp);
          sl += w * ril[static_cast<std::size_t>(jj + m)];
          sr += w * rir[static_cast<std::size_t>(jj + m)];
        }
        c.ref_cur_l[j] = sl;
        c.ref_cur_r[j] = sr;
      }
    }
    const double vmin = config.min_contact_speed_mps;
    for (int k = c.first_row; k < c.end_row; ++k) {
      bool moving = true;
      for (int j = k - sp; j < k + sp && moving; ++j) {
        const auto uj = static_cast<std::size_t>(j);
        moving = std::abs(tl[uj + 1] - tl[uj]) * r / T >= vmin && std::abs(tr[uj + 1] - tr[uj]) * r / T >= vmin;
      }
      c.wheel_ok[static_cast<std::size_t>(k)] = moving;
      c.swing_ok[static_cast<std::size_t>(k)] = c.swing;
      c.used_wheel += moving;
      c.used_swing += c.swing;
    }
    // Noise: uniform quantization (q^2 / 12) through the second difference (1, -2, 1: x6).
    const double qw = 1.0 / CountsPerRad(ref.sensors.wheel_encoder_lines, p.left.gear_ratio);
    const double sa = qw / std::sqrt(12.0) * std::sqrt(6.0) / (hs * hs);
    RobotParams<double> pn = p;
    pn.load.present = false;
    double w2 = 0;  // sum of the squared hat weights: read-back noise of the averaged current
    for (int m = -sp; m < sp; ++m) w2 += std::pow((sp - std::abs(m + 0.5)) / (sp * sp), 2);
    const double rb = config.current == CurrentSource::kReadback
                          ? ref.sensors.current_noise_A / std::sqrt(ref.sensors.current_average_samples) * std::sqrt(w2)
                          : 0.0;
    for (int side = 0; side < 2; ++side) {
      double var = 0;
      if (c.acceleration_form) {
        const double g = AccelerationPerAmp(pn, side == 0);
        var = sa * sa + rb * rb * g * g;
      } else {
        const double s1 = Sensitivity(pn, 1, 0, side == 0), s2 = Sensitivity(pn, 0, 1, side == 0);
        var = sa * sa * (s1 * s1 + s2 * s2) + rb * rb;
      }
      c.sigma_wheel_A[side] = std::sqrt(var);
    }
    const double qs = 1.0 / CountsPerRad(ref.sensors.swing_encoder_lines, ref.sensors.swing_gear_ratio);
    const double J = LoadSwingInertia(p);
    c.sigma_swing_Nm = J * qs / std::sqrt(12.0) * std::sqrt(6.0) / (T * T);
    c.swing_step_rad = qs;
    runs.push_back(std::move(c));
  }
  return runs;
}

}  // namespace wmrid::id
