#include "wmrid/control/scores.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "wmrid/datasets/csv.hpp"

namespace wmrid {

ErrorIndex ErrorIndexOf(const std::vector<double>& e, std::size_t first) {
  ErrorIndex out;
  if (e.size() <= first) return out;
  double sum = 0;
  for (std::size_t i = first; i < e.size(); ++i) {
    sum += e[i] * e[i];
    out.max = std::max(out.max, std::abs(e[i]));
  }
  out.rms = std::sqrt(sum / static_cast<double>(e.size() - first));
  out.ss = std::abs(e.back());
  return out;
}

DeadReckoning DeadReckon(const RunLog& log, double r, double b) {
  if (!(r > 0) || !(b > 0)) throw std::invalid_argument("DeadReckon: wheel radius and half track must be > 0");
  const std::size_t n = log.size();
  DeadReckoning d;
  d.s_m.resize(n);
  d.psi_rad.resize(n);
  d.u1_mps.assign(n, 0.0);
  d.u6_radps.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    d.s_m[i] = r * (log.wheel_left_rad[i] + log.wheel_right_rad[i]) / 2;
    d.psi_rad[i] = r * (log.wheel_right_rad[i] - log.wheel_left_rad[i]) / (2 * b);
    if (i > 0) {
      const double T = log.t_s[i] - log.t_s[i - 1];
      d.u1_mps[i] = (d.s_m[i] - d.s_m[i - 1]) / T;
      d.u6_radps[i] = (d.psi_rad[i] - d.psi_rad[i - 1]) / T;
    }
  }
  return d;
}

MotionSummary SummarizeMotion(const RunLog& log, double r, double b) {
  const DeadReckoning d = DeadReckon(log, r, b);
  MotionSummary m;
  const std::size_t n = log.size();
  if (n == 0) return m;
  m.duration_s = log.t_s.back() - log.t_s.front();
  m.net_path_m = d.s_m.back() - d.s_m.front();
  m.heading_change_rad = d.psi_rad.back() - d.psi_rad.front();
  for (std::size_t i = 1; i < n; ++i) {
    m.distance_m += std::abs(d.s_m[i] - d.s_m[i - 1]);
    m.peak_speed_mps = std::max(m.peak_speed_mps, std::abs(d.u1_mps[i]));
    m.peak_yaw_rate_radps = std::max(m.peak_yaw_rate_radps, std::abs(d.u6_radps[i]));
  }
  return m;
}

TrackingIndices ScoreRun(const RunLog& log, double r, double b, const Reference* reference) {
  const std::size_t n = log.size();
  if (n < 2) throw std::invalid_argument("ScoreRun: the log needs at least 2 rows");
  std::vector<double> s_d(n), psi_d(n);
  if (log.has_desired()) {
    s_d = log.s_d_m;
    psi_d = log.psi_d_rad;
  } else if (reference) {
    for (std::size_t i = 0; i < n; ++i) {
      const DesiredState d = reference->At(log.t_s[i]);
      s_d[i] = d.s_m;
      psi_d[i] = d.psi_rad;
    }
  } else {
    throw std::invalid_argument("the log has no desired trajectory columns (s_d_m, psi_d_rad, u1_d_mps, u6_d_radps); name the trajectory it ran");
  }
  const DeadReckoning a = DeadReckon(log, r, b);
  std::vector<double> es(n), epsi(n), eu1(n, 0.0), eu6(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    es[i] = s_d[i] - a.s_m[i];
    epsi[i] = psi_d[i] - a.psi_rad[i];
    if (i > 0) {
      const double T = log.t_s[i] - log.t_s[i - 1];
      eu1[i] = (s_d[i] - s_d[i - 1]) / T - a.u1_mps[i];
      eu6[i] = (psi_d[i] - psi_d[i - 1]) / T - a.u6_radps[i];
    }
  }
  TrackingIndices out;
  out.path_length_m = ErrorIndexOf(es, 0);
  out.heading_rad = ErrorIndexOf(epsi, 0);
  out.forward_speed_mps = ErrorIndexOf(eu1, 1);
  out.yaw_rate_radps = ErrorIndexOf(eu6, 1);
  return out;
}

bool LogGeometry(const RunLog& log, double* r, double* b) {
  bool have_r = false, have_b = false;
  for (const auto& [key, value] : log.extra_metadata) {
    double v = 0;
    if (key == "wheel_radius_m" && ParseNumber(value, &v) && v > 0) {
      *r = v;
      have_r = true;
    }
    if (key == "half_track_m" && ParseNumber(value, &v) && v > 0) {
      *b = v;
      have_b = true;
    }
  }
  return have_r && have_b;
}

std::string FormatIndicesTable(const TrackingIndices& x, const std::string& title) {
  std::ostringstream os;
  char line[160];
  os << title << "\n";
  std::snprintf(line, sizeof line, "  %-26s %12s %12s %12s\n", "trajectory parameter", "RMS", "maximum", "steady state");
  os << line;
  auto row = [&](const char* name, const ErrorIndex& e) {
    std::snprintf(line, sizeof line, "  %-26s %12.3e %12.3e %12.3e\n", name, e.rms, e.max, e.ss);
    os << line;
  };
  row("path length [m]", x.path_length_m);
  row("forward speed [m/s]", x.forward_speed_mps);
  row("heading [rad]", x.heading_rad);
  row("yaw rate [rad/s]", x.yaw_rate_radps);
  return os.str();
}

}  // namespace wmrid
