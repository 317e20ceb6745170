// Definitions of the equation error's residual rows (equation_error_internal.hpp), included only by
// the two translation units that instantiate them: equation_error_rows_double.cpp and
// equation_error_rows_jet.cpp.
//
// RawRows is flattened: every call of the model's Jet arithmetic is inlined into it (without it
// GCC leaves the 8-wide Jet operations of the wheel loads as calls, and a Jacobian evaluation of
// the shipped runs takes about 3.5 times as long). Inlining changes no result: no FMA contraction,
// no fast-math.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include "equation_error_internal.hpp"
#include "wmrid/models/dynamics.hpp"

namespace wmrid::id::ee {

template <typename T>
[[gnu::flatten]] void RawRows(const ParamTable& table, const T* x, const T& swing_offset, const ConditionedRun& run,
                           int lo, int hi, std::vector<T> e[3]) {
  const RobotParams<T> p = table.Make<T>(x, run.load);
  const int jlo = std::max(lo - 2, run.first_row - 2), jhi = std::min(hi + 1, run.end_row + 1);  // model rows, inclusive
  for (auto* v : {&e[0], &e[1], &e[2]}) v->assign(static_cast<std::size_t>(hi - lo), T(0));
  std::vector<T> s(run.swing ? static_cast<std::size_t>(jhi - jlo + 1) : 0, T(0));
  T M33(0);
  if (run.swing) {
    const T& z = p.load.arm_length_m;
    M33 = p.load.mass_kg * z * z + p.load.inertia_kgm2[0];
  }
  for (int j = jlo; j <= jhi; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    const bool wheel_row = j >= lo && j < hi && run.wheel_ok[uj];
    if (!wheel_row && !run.swing) continue;
    Motion<T> m;
    m.swing_rad = T(run.swing_rad[uj]) - swing_offset;
    BodyFromWheelRates(p, T(run.wheel_rate_left_radps[uj]), T(run.wheel_rate_right_radps[uj]), &m.u[0], &m.u[1]);
    m.u[2] = T(run.swing_rate_radps[uj]);
    Vec3<T> ud;
    BodyFromWheelRates(p, T(run.wheel_accel_left_radps2[uj]), T(run.wheel_accel_right_radps2[uj]), &ud[0], &ud[1]);
    ud[2] = T(run.swing_accel_radps2[uj]);
    if (wheel_row && run.acceleration_form) {
      const Vec3<T> f = ForwardDynamics(p, m, DriveInput<T>{T(run.current_left_A[uj]), T(run.current_right_A[uj])});
      const T& r = p.geometry.wheel_radius_m;
      const T& b = p.geometry.half_track_m;
      e[0][uj - static_cast<std::size_t>(lo)] = T(run.wheel_accel_left_radps2[uj]) - (f[0] - b * f[1]) / r;
      e[1][uj - static_cast<std::size_t>(lo)] = T(run.wheel_accel_right_radps2[uj]) - (f[0] + b * f[1]) / r;
      if (!run.swing) continue;
    }
    if (wheel_row && !run.acceleration_form) {
      const InverseResult<T> id = InverseDynamics(p, m, ud);
      e[0][uj - static_cast<std::size_t>(lo)] = T(run.current_left_A[uj]) - id.current_left_A;
      e[1][uj - static_cast<std::size_t>(lo)] = T(run.current_right_A[uj]) - id.current_right_A;
    }
    if (run.swing) s[static_cast<std::size_t>(j - jlo)] = SwingResidual(p, m, ud) - M33 * T(run.swing_accel_radps2[uj]);
  }
  if (!run.swing) return;
  for (int k = lo; k < hi; ++k) {
    if (!run.swing_ok[static_cast<std::size_t>(k)]) continue;
    const auto i = static_cast<std::size_t>(k - jlo);
    // Numerov with the next term of delta^2 = T^2 D^2 (1 + delta^2 / 12 - delta^4 / 240 + ...), so
    // that the stencil's truncation at the pendulum's w T stays far below the estimates' sigma.
    e[2][static_cast<std::size_t>(k - lo)] =
        M33 * T(run.swing_accel_radps2[static_cast<std::size_t>(k)]) + (s[i - 1] + T(10) * s[i] + s[i + 1]) / T(12) -
        (s[i - 2] - T(4) * s[i - 1] + T(6) * s[i] - T(4) * s[i + 1] + s[i + 2]) / T(240);
  }
}

template <typename T>
bool ChunkResidual::operator()(T const* const* x, T* residuals) const {
  const int lo = std::max(a - history, run->first_row);
  std::vector<T> e[3];
  RawRows(*table, x[0], with_offset ? x[1][0] : T(0), *run, lo, b, e);
  const int nch = run->swing ? 3 : 2;
  for (int k = a; k < b; ++k) {
    for (int c = 0; c < nch; ++c) {
      const auto& mask = c < 2 ? run->wheel_ok : run->swing_ok;
      T& out = residuals[(k - a) * nch + c];
      if (!mask[static_cast<std::size_t>(k)]) {
        out = T(0);
        continue;
      }
      out = Whiten(e[c], lo, k, noise->channel[c], [&mask](int j) { return mask[static_cast<std::size_t>(j)] != 0; });
    }
  }
  return true;
}

}  // namespace wmrid::id::ee
