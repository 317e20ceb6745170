// The swing rows' instruments and the swing encoder's share of the sandwich's meat for the
// equation error (equation_error_internal.hpp).
#include <algorithm>
#include <cstdint>

#include "equation_error_internal.hpp"
#include "wmrid/models/dynamics.hpp"

namespace wmrid::id::ee {

// The swing the model predicts for a run, free of the swing encoder's quantization: the load's
// equation (SwingAcceleration) integrated by RK4 (4 steps per period) from the measured angle and
// rate at row 2, driven by the reference's body motion where the run has one, else by the
// measured wheel rates (the swing release: at rest). Rates and accelerations of the drive are
// interpolated linearly between rows. The instruments of the swing rows (see
// EstimateEquationError). Angles as logged: the swing simulated from the logged angle less the
// run's swing offset, and the offset added back.
std::vector<double> SimulatedSwing(const ConditionedRun& run, const RobotParams<double>& p, double offset) {
  const std::size_t un = run.swing_rad.size();
  const double T = run.period_s;
  std::vector<double> u1(un), u6(un), d1(un, 0.0), d6(un, 0.0), z(un, 0.0);
  const std::vector<double>& wl = run.has_reference() ? run.reference_wheel_rate_left_radps : run.wheel_rate_left_radps;
  const std::vector<double>& wr = run.has_reference() ? run.reference_wheel_rate_right_radps : run.wheel_rate_right_radps;
  for (std::size_t j = 0; j < un; ++j) BodyFromWheelRates(p, wl[j], wr[j], &u1[j], &u6[j]);
  for (std::size_t j = 1; j + 1 < un; ++j) {
    d1[j] = (u1[j + 1] - u1[j - 1]) / (2 * T);
    d6[j] = (u6[j + 1] - u6[j - 1]) / (2 * T);
  }
  if (un < 4) return run.swing_rad;
  auto lerp = [](const std::vector<double>& v, std::size_t j, double f) { return v[j] + f * (v[j + 1] - v[j]); };
  auto accel = [&](double zeta, double rate, std::size_t j, double f) {
    const Motion<double> m{zeta, Vec3<double>(lerp(u1, j, f), lerp(u6, j, f), rate)};
    return SwingAcceleration(p, m, lerp(d1, j, f), lerp(d6, j, f));
  };
  double zeta = run.swing_rad[2] - offset, rate = run.swing_rate_radps[2];
  z[0] = run.swing_rad[0];
  z[1] = run.swing_rad[1];
  z[2] = run.swing_rad[2];
  constexpr int kSteps = 4;
  const double h = T / kSteps;
  for (std::size_t j = 2; j + 1 < un; ++j) {
    for (int q = 0; q < kSteps; ++q) {
      const double f0 = static_cast<double>(q) / kSteps, fh = (q + 0.5) / kSteps, f1 = (q + 1.0) / kSteps;
      const double k1z = rate, k1r = accel(zeta, rate, j, f0);
      const double k2z = rate + h / 2 * k1r, k2r = accel(zeta + h / 2 * k1z, k2z, j, fh);
      const double k3z = rate + h / 2 * k2r, k3r = accel(zeta + h / 2 * k2z, k3z, j, fh);
      const double k4z = rate + h * k3r, k4r = accel(zeta + h * k3z, k4z, j, f1);
      zeta += h / 6 * (k1z + 2 * k2z + 2 * k3z + k4z);
      rate += h / 6 * (k1r + 2 * k2r + 2 * k3r + k4r);
    }
    z[j + 1] = zeta + offset;
  }
  return z;
}

// The swing rows' part of the sandwich's meat, from the swing encoder's quantization: white,
// step^2 / 12 per angle, through the whitened residuals' linear map to the measured angles (each
// angle enters the rate and acceleration stencils, the Numerov combination and the AR whitening of
// the rows near it): sum over the angles j of s2 v_j v_j', v_j = sum_k z_k dw_k / dzeta_j, z the
// rows of Z (the instruments, or J itself) of the swing residuals, over all of Z's columns (the
// parameters, then the runs' swing offsets), at parameters x and the runs' offsets. Why not the scores' kernel
// estimate: the swing residual is close to a second difference of the quantization, whose
// autocovariances (6 : -4 : 1) cancel against the smooth instruments; a kernel's weights at lags 1
// and 2 decide the result (Bartlett's overstates sigma several times; a flat top's can be
// negative). The wheel encoders' quantization, which the swing rows
// see through the vehicle's accelerations, is left out (the swing release, which determines the
// swing most, does not move).
Eigen::MatrixXd SwingQuantizationMeat(const ParamTable& table, const std::vector<double>& x,
                                      const std::vector<double>& offsets, const std::vector<ConditionedRun>& runs,
                                      const std::vector<RunNoise>& noise,
                                      const std::vector<detail::BlockLayout>& layout, const ceres::CRSMatrix& Z) {
  const int n = Z.num_cols;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
  std::vector<std::vector<int>> zrow(runs.size());  // row of Z of run r's swing residual at row k, or -1
  int offset = 0;
  for (const detail::BlockLayout& bl : layout) {
    auto& rows = zrow[static_cast<std::size_t>(bl.run)];
    if (rows.empty()) rows.assign(runs[static_cast<std::size_t>(bl.run)].size(), -1);
    if (bl.channels == 3)
      for (int k = bl.a; k < bl.b; ++k) rows[static_cast<std::size_t>(k)] = offset + (k - bl.a) * 3 + 2;
    offset += (bl.b - bl.a) * bl.channels;
  }
  constexpr double kStep = 1e-6;  // rad: the residuals are smooth in the angle
  Eigen::VectorXd zr(n), v(n);
  std::vector<double> e0[3], e1[3];
  for (std::size_t r = 0; r < runs.size(); ++r) {
    if (!runs[r].swing || zrow[r].empty() || !(runs[r].swing_step_rad > 0)) continue;
    ConditionedRun run = runs[r];  // its angles perturbed one at a time, its swing rows only
    std::fill(run.wheel_ok.begin(), run.wheel_ok.end(), std::uint8_t{0});
    const ChannelNoise& nz = noise[r].channel[2];
    const int h = nz.order();
    const int rows = static_cast<int>(run.size());
    const double s2 = run.swing_step_rad * run.swing_step_rad / 12.0;
    auto ok = [&run](int i) { return run.swing_ok[static_cast<std::size_t>(i)] != 0; };
    const double off = offsets[r];
    RawRows(table, x.data(), off, run, run.first_row, run.end_row, e0);  // unperturbed, once (rows are local)
    for (int j = 0; j < rows; ++j) {
      // Raw rows j - 4 .. j + 4 depend on zeta_j (stencils +-2, Numerov +-2), whitened rows h more.
      const int klo = std::max(run.first_row, j - 4), khi = std::min(run.end_row, j + 5 + h);
      if (klo >= khi) continue;
      const int lo = std::max(run.first_row, klo - h);
      const auto uj = static_cast<std::size_t>(j);
      const double zj = run.swing_rad[uj];
      double keep_u7[5], keep_a7[5];
      const int dlo = std::max(0, j - 2), dhi = std::min(rows - 1, j + 2);
      for (int i = dlo; i <= dhi; ++i) {
        keep_u7[i - dlo] = run.swing_rate_radps[static_cast<std::size_t>(i)];
        keep_a7[i - dlo] = run.swing_accel_radps2[static_cast<std::size_t>(i)];
      }
      run.swing_rad[uj] = zj + kStep;
      for (int i = dlo; i <= dhi; ++i)
        SwingDifferenceAt(run.swing_rad, run.period_s, static_cast<std::size_t>(i), &run.swing_rate_radps[static_cast<std::size_t>(i)],
                          &run.swing_accel_radps2[static_cast<std::size_t>(i)]);
      RawRows(table, x.data(), off, run, lo, khi, e1);
      run.swing_rad[uj] = zj;
      for (int i = dlo; i <= dhi; ++i) {
        run.swing_rate_radps[static_cast<std::size_t>(i)] = keep_u7[i - dlo];
        run.swing_accel_radps2[static_cast<std::size_t>(i)] = keep_a7[i - dlo];
      }
      v.setZero();
      for (int k = klo; k < khi; ++k) {
        const int zi = zrow[r][static_cast<std::size_t>(k)];
        if (!ok(k) || zi < 0) continue;
        const double dw = (Whiten(e1[2], lo, k, nz, ok) - Whiten(e0[2], run.first_row, k, nz, ok)) / kStep;
        detail::CrsRow(Z, zi, &zr);
        v += zr * dw;
      }
      M.noalias() += s2 * v * v.transpose();
    }
  }
  return M;
}

}  // namespace wmrid::id::ee
