// Noise models of the equation error's residuals: the analytic levels, the AR fit of a first
// pass's residuals (Yule-Walker, Levinson-Durbin), the raw residuals and their whitening.
#include <algorithm>
#include <cmath>
#include <limits>

#include "equation_error_internal.hpp"

namespace wmrid::id {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

using ee::RawRows;

RunNoise AnalyticNoise(const ConditionedRun& run) {
  RunNoise n;
  const double s[3] = {run.wheel_residual_std[0], run.wheel_residual_std[1], run.swing_residual_std_Nm};
  for (int c = 0; c < 3; ++c) {
    n.channel[c].phi = {{}};
    n.channel[c].sigma = {std::max(s[c], 1e-12)};
  }
  return n;
}

ChannelNoise FitArNoise(const std::vector<double>& raw, int order, double fallback_sigma) {
  ChannelNoise nz;
  const int n = static_cast<int>(raw.size());
  std::vector<double> g(static_cast<std::size_t>(order + 1), 0.0);
  int used = 0;
  for (int h = 0; h <= order; ++h) {
    double sum = 0;
    int cnt = 0;
    for (int k = h; k < n; ++k) {
      const double a = raw[static_cast<std::size_t>(k)], b = raw[static_cast<std::size_t>(k - h)];
      if (std::isnan(a) || std::isnan(b)) continue;
      sum += a * b;
      ++cnt;
    }
    if (h == 0) used = cnt;
    g[static_cast<std::size_t>(h)] = cnt > 0 ? sum / cnt : 0.0;
  }
  if (used < 20 || !(g[0] > 0)) {
    nz.phi = {{}};
    nz.sigma = {std::max(fallback_sigma, 1e-12)};
    return nz;
  }
  nz.phi = {{}};
  nz.sigma = {std::sqrt(g[0])};
  double v = g[0];
  std::vector<double> phi;
  for (int m = 1; m <= order; ++m) {
    double num = g[static_cast<std::size_t>(m)];
    for (int i = 1; i < m; ++i) num -= phi[static_cast<std::size_t>(i - 1)] * g[static_cast<std::size_t>(m - i)];
    const double kappa = num / v;
    if (!(std::abs(kappa) < 0.999)) break;
    std::vector<double> next(static_cast<std::size_t>(m));
    for (int i = 1; i < m; ++i)
      next[static_cast<std::size_t>(i - 1)] = phi[static_cast<std::size_t>(i - 1)] - kappa * phi[static_cast<std::size_t>(m - i - 1)];
    next[static_cast<std::size_t>(m - 1)] = kappa;
    phi = next;
    v *= 1 - kappa * kappa;
    nz.phi.push_back(phi);
    nz.sigma.push_back(std::sqrt(v));
  }
  return nz;
}

RawResiduals EvaluateRaw(const ParamTable& table, const std::vector<double>& x, const ConditionedRun& run,
                         double swing_offset_rad) {
  const int n = static_cast<int>(run.size());
  std::vector<double> e[3];
  RawRows(table, x.data(), swing_offset_rad, run, run.first_row, run.end_row, e);
  RawResiduals out;
  std::vector<double>* dst[3] = {&out.left, &out.right, &out.swing};
  for (int c = 0; c < 3; ++c) {
    dst[c]->assign(static_cast<std::size_t>(n), kNaN);
    const auto& mask = c < 2 ? run.wheel_ok : run.swing_ok;
    for (int k = run.first_row; k < run.end_row; ++k)
      if (mask[static_cast<std::size_t>(k)])
        (*dst[c])[static_cast<std::size_t>(k)] = e[c][static_cast<std::size_t>(k - run.first_row)];
  }
  return out;
}

namespace ee {

std::vector<double> WhitenAll(const std::vector<double>& raw, const ChannelNoise& nz) {
  const int n = static_cast<int>(raw.size());
  std::vector<double> w(raw.size(), kNaN);
  std::vector<double> e(raw);
  for (double& v : e)
    if (std::isnan(v)) v = 0;
  for (int k = 0; k < n; ++k) {
    if (std::isnan(raw[static_cast<std::size_t>(k)])) continue;
    w[static_cast<std::size_t>(k)] =
        Whiten(e, 0, k, nz, [&raw](int j) { return !std::isnan(raw[static_cast<std::size_t>(j)]); });
  }
  return w;
}

}  // namespace ee
}  // namespace wmrid::id
