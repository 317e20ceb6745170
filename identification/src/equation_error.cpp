// Equation-error estimation (see identify.hpp for the method).
#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "internal.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/identification/identify.hpp"
#include "wmrid/models/actuator.hpp"
#include "wmrid/models/dynamics.hpp"
#include "wmrid/models/sensors.hpp"

namespace wmrid::id {
namespace {

constexpr int kMinRows = 10;
// Jet width of the residual blocks: the 8 estimated parameters of the default config in one pass,
// a run's swing offset in a second. Measured on the shipped runs (bench EquationErrorShipped,
// median of 5): a width of 9, one pass for both, 85.5 ms; 8, 77.5 ms. (A one-wide Jet for the
// offset's column after the 8-wide pass was no faster: CPU 139-159 ms against 130-151, interleaved.)
constexpr int kStride = 8;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Raw residuals of the rows k in [lo, hi) of `run` (see identify.hpp): e[c][k - lo], c = left,
// right, swing; the swing angle is the logged one less the run's swing offset. Rows outside the
// masks are left at zero. Flattened (internal.hpp): with every Jet
// operation of the model inlined here, a Jacobian evaluation of the shipped runs takes 5 ms instead
// of 18 (GCC left the 8-wide Jet arithmetic of the wheel loads as calls). Inlining changes no
// result: no FMA contraction, no fast-math.
template <typename T>
WMRID_FLATTEN void RawRows(const ParamTable& table, const T* x, const T& swing_offset, const ConditionedRun& run,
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
    m.swing_rad = T(run.zeta[uj]) - swing_offset;
    BodyFromWheelRates(p, T(run.wl[uj]), T(run.wr[uj]), &m.u[0], &m.u[1]);
    m.u[2] = T(run.u7[uj]);
    Vec3<T> ud;
    BodyFromWheelRates(p, T(run.al[uj]), T(run.ar[uj]), &ud[0], &ud[1]);
    ud[2] = T(run.a7[uj]);
    if (wheel_row && run.acceleration_form) {
      const Vec3<T> f = ForwardDynamics(p, m, DriveInput<T>{T(run.cur_l[uj]), T(run.cur_r[uj])});
      const T& r = p.geometry.wheel_radius_m;
      const T& b = p.geometry.half_track_m;
      e[0][uj - static_cast<std::size_t>(lo)] = T(run.al[uj]) - (f[0] - b * f[1]) / r;
      e[1][uj - static_cast<std::size_t>(lo)] = T(run.ar[uj]) - (f[0] + b * f[1]) / r;
      if (!run.swing) continue;
    }
    if (wheel_row && !run.acceleration_form) {
      const InverseResult<T> id = InverseDynamics(p, m, ud);
      e[0][uj - static_cast<std::size_t>(lo)] = T(run.cur_l[uj]) - id.current_left_A;
      e[1][uj - static_cast<std::size_t>(lo)] = T(run.cur_r[uj]) - id.current_right_A;
    }
    if (run.swing) s[static_cast<std::size_t>(j - jlo)] = SwingResidual(p, m, ud) - M33 * T(run.a7[uj]);
  }
  if (!run.swing) return;
  for (int k = lo; k < hi; ++k) {
    if (!run.swing_ok[static_cast<std::size_t>(k)]) continue;
    const auto i = static_cast<std::size_t>(k - jlo);
    // Numerov with the next term of delta^2 = T^2 D^2 (1 + delta^2 / 12 - delta^4 / 240 + ...):
    // without it the truncation biased the first moment -0.023 % at w T = 0.48 (with it, computed
    // for a harmonic swing: -0.002 % in w^2).
    e[2][static_cast<std::size_t>(k - lo)] =
        M33 * T(run.a7[static_cast<std::size_t>(k)]) + (s[i - 1] + T(10) * s[i] + s[i + 1]) / T(12) -
        (s[i - 2] - T(4) * s[i - 1] + T(6) * s[i] - T(4) * s[i + 1] + s[i + 2]) / T(240);
  }
}

// Whitened innovation at row k from raw residuals e (indexed from lo) and the AR model; `ok`
// tells which rows are used.
template <typename T, typename Ok>
T Whiten(const std::vector<T>& e, int lo, int k, const ChannelNoise& nz, Ok ok) {
  int h = 0;
  while (h < nz.order() && k - h - 1 >= lo && ok(k - h - 1)) ++h;
  T w = e[static_cast<std::size_t>(k - lo)];
  for (int i = 1; i <= h; ++i) w -= T(nz.phi[static_cast<std::size_t>(h)][static_cast<std::size_t>(i - 1)]) *
                                    e[static_cast<std::size_t>(k - i - lo)];
  return w / T(nz.sigma[static_cast<std::size_t>(h)]);
}

// One residual block: the whitened residuals of rows [a, b) of one run, all channels, at the
// estimated parameters x and the run's swing offset [rad]: with_offset, the second parameter
// block; else 0.
struct ChunkResidual {
  const ParamTable* table;
  const ConditionedRun* run;
  const RunNoise* noise;
  int a, b, history;
  bool with_offset;

  template <typename T>
  bool operator()(T const* const* x, T* residuals) const {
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

  static ceres::CostFunction* Create(const ParamTable* table, const ConditionedRun* run, const RunNoise* noise,
                                     int a, int b, bool with_offset);
};

ceres::CostFunction* ChunkResidual::Create(const ParamTable* table, const ConditionedRun* run, const RunNoise* noise,
                                           int a, int b, bool with_offset) {
  int history = 0;
  for (const auto& c : noise->channel) history = std::max(history, c.order());
  const ChunkResidual f{table, run, noise, a, b, history, with_offset};
  auto* d = new ceres::DynamicAutoDiffCostFunction<ChunkResidual, kStride>(new ChunkResidual(f));
  d->AddParameterBlock(table->num_estimated());
  if (with_offset) d->AddParameterBlock(1);
  d->SetNumResiduals((b - a) * (run->swing ? 3 : 2));
  return d;
}

struct Built {
  std::unique_ptr<ceres::Problem> problem;
  std::vector<ceres::ResidualBlockId> data_blocks;
  std::vector<detail::BlockLayout> layout;  // one per data block
  int residuals = 0;
  // The parameter blocks in the order of the Jacobian's columns: x, then the swing offsets of the
  // runs that have one (offset_column: its column, or -1).
  std::vector<double*> parameters;
  std::vector<int> offset_column;
};

// The runs whose swing offset is estimated (config.swing_offset): those with a logged swing.
bool HasOffset(const ConditionedRun& run, const IdentifyConfig& config) { return config.swing_offset && run.swing; }

// A swing offset starts at the mean logged angle (the pendulum swings about its rest) and stays
// within kSwingOffsetRange of it: where the data cannot tell the offset (a first moment near zero
// takes the angle out of the equation) it wandered to -34316 rad, a pendulum upside down.
constexpr double kSwingOffsetRange = 0.2;  // rad
double SwingOffsetStart(const ConditionedRun& run) {
  double sum = 0;
  int n = 0;
  for (int k = run.first_row; k < run.end_row; ++k) {
    sum += run.zeta[static_cast<std::size_t>(k)];
    ++n;
  }
  return n > 0 ? sum / n : 0.0;
}

// offsets: one per run (held at 0 for runs without HasOffset).
Built BuildProblem(const ParamTable& table, const std::vector<ConditionedRun>& runs,
                   const std::vector<RunNoise>& noise, const IdentifyConfig& config, double* x,
                   std::vector<double>* offsets) {
  Built out;
  out.problem = std::make_unique<ceres::Problem>();
  out.parameters = {x};
  out.offset_column.assign(runs.size(), -1);
  ceres::LossFunction* loss = nullptr;
  if (config.robust_loss == "huber") loss = new ceres::HuberLoss(config.robust_scale);
  if (config.robust_loss == "cauchy") loss = new ceres::CauchyLoss(config.robust_scale);
  const int chunk = std::max(1, config.chunk_samples);
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const ConditionedRun& run = runs[r];
    for (int a = run.first_row; a < run.end_row; a += chunk) {
      const int b = std::min(a + chunk, run.end_row);
      bool any = false;
      for (int k = a; k < b && !any; ++k)
        any = run.wheel_ok[static_cast<std::size_t>(k)] || run.swing_ok[static_cast<std::size_t>(k)];
      if (!any) continue;
      const bool off = HasOffset(run, config);
      ceres::CostFunction* f = ChunkResidual::Create(&table, &run, &noise[r], a, b, off);
      out.residuals += f->num_residuals();
      std::vector<double*> blocks = {x};
      if (off) {
        blocks.push_back(&(*offsets)[r]);
        if (out.offset_column[r] < 0) {
          out.offset_column[r] = table.num_estimated() + static_cast<int>(out.parameters.size()) - 1;
          out.parameters.push_back(&(*offsets)[r]);
        }
      }
      out.data_blocks.push_back(out.problem->AddResidualBlock(f, loss, blocks));
      out.layout.push_back(detail::BlockLayout{static_cast<int>(r), a, b, run.swing ? 3 : 2});
    }
  }
  if (out.data_blocks.empty()) {
    delete loss;
    return out;
  }
  detail::AddBoundsAndPriors(table, x, out.problem.get());
  for (std::size_t r = 0; r < runs.size(); ++r) {
    if (out.offset_column[r] < 0) continue;
    const double c = SwingOffsetStart(runs[r]);
    out.problem->SetParameterLowerBound(&(*offsets)[r], 0, c - kSwingOffsetRange);
    out.problem->SetParameterUpperBound(&(*offsets)[r], 0, c + kSwingOffsetRange);
  }
  return out;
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

// The swing the model predicts for a run, free of the swing encoder's quantization: the load's
// equation (SwingAcceleration) integrated by RK4 (4 steps per period) from the measured angle and
// rate at row 2, driven by the reference's body motion where the run has one, else by the
// measured wheel rates (the swing release: at rest). Rates and accelerations of the drive are
// interpolated linearly between rows. The instruments of the swing rows (see
// EstimateEquationError). Angles as logged: the swing simulated from the logged angle less the
// run's swing offset, and the offset added back.
std::vector<double> SimulatedSwing(const ConditionedRun& run, const RobotParams<double>& p, double offset) {
  const std::size_t un = run.zeta.size();
  const double T = run.period_s;
  std::vector<double> u1(un), u6(un), d1(un, 0.0), d6(un, 0.0), z(un, 0.0);
  const std::vector<double>& wl = run.has_reference() ? run.ref_wl : run.wl;
  const std::vector<double>& wr = run.has_reference() ? run.ref_wr : run.wr;
  for (std::size_t j = 0; j < un; ++j) BodyFromWheelRates(p, wl[j], wr[j], &u1[j], &u6[j]);
  for (std::size_t j = 1; j + 1 < un; ++j) {
    d1[j] = (u1[j + 1] - u1[j - 1]) / (2 * T);
    d6[j] = (u6[j + 1] - u6[j - 1]) / (2 * T);
  }
  if (un < 4) return run.zeta;
  auto lerp = [](const std::vector<double>& v, std::size_t j, double f) { return v[j] + f * (v[j + 1] - v[j]); };
  auto accel = [&](double zeta, double rate, std::size_t j, double f) {
    const Motion<double> m{zeta, Vec3<double>(lerp(u1, j, f), lerp(u6, j, f), rate)};
    return SwingAcceleration(p, m, lerp(d1, j, f), lerp(d6, j, f));
  };
  double zeta = run.zeta[2] - offset, rate = run.u7[2];
  z[0] = run.zeta[0];
  z[1] = run.zeta[1];
  z[2] = run.zeta[2];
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
// and 2 decide the result, Bartlett's left sigma 3.6-4.9x the spread of the estimates and a flat
// top's estimate was negative (50 seeds). The wheel encoders' quantization, which the swing rows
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
      const double zj = run.zeta[uj];
      double keep_u7[5], keep_a7[5];
      const int dlo = std::max(0, j - 2), dhi = std::min(rows - 1, j + 2);
      for (int i = dlo; i <= dhi; ++i) {
        keep_u7[i - dlo] = run.u7[static_cast<std::size_t>(i)];
        keep_a7[i - dlo] = run.a7[static_cast<std::size_t>(i)];
      }
      run.zeta[uj] = zj + kStep;
      for (int i = dlo; i <= dhi; ++i)
        SwingDifferenceAt(run.zeta, run.period_s, static_cast<std::size_t>(i), &run.u7[static_cast<std::size_t>(i)],
                          &run.a7[static_cast<std::size_t>(i)]);
      RawRows(table, x.data(), off, run, lo, khi, e1);
      run.zeta[uj] = zj;
      for (int i = dlo; i <= dhi; ++i) {
        run.u7[static_cast<std::size_t>(i)] = keep_u7[i - dlo];
        run.a7[static_cast<std::size_t>(i)] = keep_a7[i - dlo];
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

// LU of a square matrix equilibrated by rows, then columns (their largest entries 1): its columns
// are of different units (kg, kg m^2, rad of a swing offset), so an invertibility test on G itself
// would follow the units. Solves G y = b and inverts G.
class EquilibratedLU {
 public:
  explicit EquilibratedLU(const Eigen::MatrixXd& G) : dr_(G.rows()), dc_(G.cols()) {
    for (Eigen::Index i = 0; i < G.rows(); ++i) {
      const double m = G.row(i).cwiseAbs().maxCoeff();
      dr_[i] = m > 0 && std::isfinite(m) ? 1 / m : 1.0;
    }
    const Eigen::MatrixXd R = dr_.asDiagonal() * G;
    for (Eigen::Index j = 0; j < G.cols(); ++j) {
      const double m = R.col(j).cwiseAbs().maxCoeff();
      dc_[j] = m > 0 && std::isfinite(m) ? 1 / m : 1.0;
    }
    lu_.compute(R * dc_.asDiagonal());
  }
  bool isInvertible() const { return lu_.isInvertible(); }
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const { return dc_.asDiagonal() * lu_.solve(dr_.asDiagonal() * b); }
  Eigen::MatrixXd inverse() const { return dc_.asDiagonal() * lu_.inverse() * dr_.asDiagonal(); }

 private:
  Eigen::VectorXd dr_, dc_;
  Eigen::FullPivLU<Eigen::MatrixXd> lu_;
};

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

ceres::CostFunction* MakeEquationErrorCost(const ParamTable* table, const ConditionedRun* run, const RunNoise* noise,
                                           int a, int b, bool with_swing_offset) {
  return ChunkResidual::Create(table, run, noise, a, b, with_swing_offset && run->swing);
}

RunNoise AnalyticNoise(const ConditionedRun& run) {
  RunNoise n;
  const double s[3] = {run.sigma_wheel_A[0], run.sigma_wheel_A[1], run.sigma_swing_Nm};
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

namespace {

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

ceres::Solver::Summary Solve(ceres::Problem* problem, const IdentifyConfig& config) {
  ceres::Solver::Options o = detail::SolverOptions(config.solver, detail::ParseLinearSolver(config.solver.linear_solver));
  ceres::Solver::Summary s;
  ceres::Solve(o, problem, &s);
  return s;
}

}  // namespace

FitResult EstimateEquationError(const std::vector<ConditionedRun>& runs, const RobotConfig& reference,
                                     const IdentifyConfig& config) {
  const auto t0 = std::chrono::steady_clock::now();
  ParamTable table(reference.physical, config.parameters, config.distribution);
  if (table.num_estimated() == 0) throw std::invalid_argument("the config estimates no parameter");
  std::vector<RunNoise> noise;
  for (const auto& r : runs) noise.push_back(AnalyticNoise(r));
  std::vector<double> x = table.InitialValues();
  // The runs' swing offsets (HasOffset), nuisance parameters estimated with x: columns after x's
  // in every Jacobian (Built::offset_column), marginalized out of what is reported of x
  // (detail::Marginal).
  std::vector<double> off(runs.size(), 0.0);
  for (std::size_t r = 0; r < runs.size(); ++r)
    if (HasOffset(runs[r], config)) off[r] = SwingOffsetStart(runs[r]);
  auto columns = [&](const Built& b) { return table.num_estimated() + static_cast<int>(b.parameters.size()) - 1; };

  // Pass 1 (with an AR noise model only): analytic noise levels, then the AR noise of its residuals.
  FitResult res;
  std::vector<std::string> dropped, directions;
  int total_iterations = 0;
  if (config.ar_order > 0) {
    Built b1 = BuildProblem(table, runs, noise, config, x.data(), &off);
    if (b1.data_blocks.empty())
      throw NotIdentifiable("no sample is usable: the robot never moves faster than min_contact_speed_mps and no swing is logged");
    // Only the residuals' correlation is taken from this pass: it stops at 1e-6 relative changes.
    IdentifyConfig loose = config;
    loose.solver.function_tolerance = std::max(config.solver.function_tolerance, 1e-6);
    loose.solver.parameter_tolerance = std::max(config.solver.parameter_tolerance, 1e-6);
    ceres::Solver::Summary s1 = Solve(b1.problem.get(), loose);
    if (!s1.IsSolutionUsable()) throw NotIdentifiable("the first equation-error pass failed: " + s1.message);
    total_iterations += s1.iterations.empty() ? 0 : static_cast<int>(s1.iterations.size()) - 1;
    for (std::size_t r = 0; r < runs.size(); ++r) {
      const RawResiduals raw = EvaluateRaw(table, x, runs[r], off[r]);
      noise[r].channel[0] = FitArNoise(raw.left, config.ar_order, runs[r].sigma_wheel_A[0]);
      noise[r].channel[1] = FitArNoise(raw.right, config.ar_order, runs[r].sigma_wheel_A[1]);
      noise[r].channel[2] = FitArNoise(raw.swing, config.ar_order, runs[r].sigma_swing_Nm);
    }
  }
  // The runs as if the robot had followed its reference (where the log has one): what the
  // reference excites. In closed loop, motion the reference does not ask for (a turn on a straight
  // line) comes from the controller correcting the floor disturbance; it makes the current and the
  // residual correlated, so a parameter excited only by it is biased however long the log (measured:
  // yaw inertia +16 % from straight lines, with a relative std of 8.8 %).
  std::vector<ConditionedRun> by_reference;
  bool any_reference = false;
  for (const ConditionedRun& r : runs) {
    by_reference.push_back(r);
    if (!r.has_reference()) continue;
    any_reference = true;
    ConditionedRun& c = by_reference.back();
    c.wl = r.ref_wl;
    c.wr = r.ref_wr;
    c.al = r.ref_al;
    c.ar = r.ref_ar;
    c.cur_l = r.ref_cur_l;
    c.cur_r = r.ref_cur_r;
  }
  // Solve, then fix what the data cannot determine (by the sandwich's relative std) or what only
  // the controller's corrections excite, and solve again.
  ceres::Solver::Summary s2;
  Built b2;
  detail::Information info, info_full;  // of x alone (the offsets marginalized), of all columns
  const int threads = config.solver.threads;
  // The logged runs' Jacobian at the least-squares estimate (and the x and offsets it was evaluated
  // at), kept for the instrumental-variables refinement; Z: the instruments.
  ceres::CRSMatrix J_ls, Z;
  std::vector<double> x_at_J, off_at_J;
  // Fix the named parameters at their starting values (not identifiable) and go on without them.
  auto fix_parameters = [&](const std::vector<std::string>& fix) {
    std::vector<double> keep;
    ParamTable next = table;
    for (const auto& name : fix) {
      for (const auto& e : table.entries())
        if (e.name == name) next = next.WithFixed(name, e.value);
      dropped.push_back(name);
    }
    for (int e : next.estimated()) {
      const auto& est = table.estimated();
      const auto it = std::find(est.begin(), est.end(), e);
      keep.push_back(x[static_cast<std::size_t>(it - est.begin())]);
    }
    table = next;
    x = keep;
    for (std::size_t r = 0; r < runs.size(); ++r)  // the offsets start afresh too
      if (HasOffset(runs[r], config)) off[r] = SwingOffsetStart(runs[r]);
    if (table.num_estimated() == 0) {
      std::string list;
      for (const auto& d : directions) list += "\n  " + d;
      throw NotIdentifiable("no estimated parameter is determined by these data:" + list);
    }
  };
  // The swing rows' part of the meat from the swing encoder's quantization (SwingQuantizationMeat),
  // in place of their scores' kernel estimate; z the rows of `rows` (J, or the instruments).
  auto model_swing = [&](detail::Information* inf, const ceres::CRSMatrix& rows, const std::vector<double>& at) {
    if (config.hac_lags <= 0 || !config.swing_quantization_covariance) return;
    inf->meat += SwingQuantizationMeat(table, at, off, runs, noise, b2.layout, rows) - inf->swing_scores;
  };
  // The least-squares information at x and the offsets, of all columns and of x alone.
  auto ls_information = [&]() {
    std::vector<double> r_ls;
    detail::EvaluateOrdered(b2.problem.get(), b2.data_blocks, b2.parameters, threads, &r_ls, &J_ls);
    x_at_J = x;
    off_at_J = off;
    info_full = detail::ComputeInformation(J_ls, r_ls, b2.layout, columns(b2), config.hac_lags);
    model_swing(&info_full, J_ls, x);
    info = detail::Marginal(info_full, table.num_estimated());
  };
  Eigen::MatrixXd cov, cov_full;  // of x; of all columns
  std::string estimator, bound_note;
  // Passes: least squares with its identifiability loop, then the instrumental variables; a
  // parameter the instruments leave undetermined is fixed and the whole fit repeated.
  for (int pass = 0;; ++pass) {
  bound_note.clear();
  for (int round = 0;; ++round) {
    b2 = BuildProblem(table, runs, noise, config, x.data(), &off);
    if (b2.data_blocks.empty())
      throw NotIdentifiable("no sample is usable: the robot never moves faster than min_contact_speed_mps and no swing is logged");
    s2 = Solve(b2.problem.get(), config);
    total_iterations += s2.iterations.empty() ? 0 : static_cast<int>(s2.iterations.size()) - 1;
    if (!s2.IsSolutionUsable()) throw NotIdentifiable("the equation-error solve failed: " + s2.message);
    Eigen::VectorXd sv;
    ls_information();
    std::vector<std::string> fix =
        detail::Unidentifiable(info, x.data(), table, config.max_relative_std, &directions, &sv);
    res.singular_values = sv;
    if (fix.empty() && any_reference) {
      // The information the reference alone would give (same noise weights) against that of the
      // logged motion: a parameter the reference leaves undetermined (relative std above
      // max_relative_std) that the logged motion determines 3 times better is excited only by the
      // corrections.
      Built br = BuildProblem(table, by_reference, noise, config, x.data(), &off);
      if (!br.data_blocks.empty()) {
        std::vector<double> r_ref;
        ceres::CRSMatrix Jr;
        detail::EvaluateOrdered(br.problem.get(), br.data_blocks, br.parameters, threads, &r_ref, &Jr);
        const Eigen::MatrixXd Fr =
            detail::Marginal(detail::ComputeInformation(Jr, r_ref, br.layout, columns(br), 0), table.num_estimated())
                .fisher;
        const Eigen::VectorXd ref_rel = detail::MarginalRelativeStd(Fr, x.data(), table);
        const Eigen::VectorXd log_rel = detail::MarginalRelativeStd(info.fisher, x.data(), table);
        for (int j = 0; j < table.num_estimated(); ++j) {
          if (!(ref_rel[j] > config.max_relative_std && ref_rel[j] > 3 * log_rel[j])) continue;
          const auto& e = table.entries()[static_cast<std::size_t>(table.estimated()[static_cast<std::size_t>(j)])];
          std::ostringstream os;
          os.precision(2);
          os << e.name << ": not excited by the logs' references, only by the controller's corrections (relative std "
             << ref_rel[j] << " from the reference motion against " << log_rel[j] << " from the logged motion)";
          directions.push_back(os.str());
          fix.push_back(e.name);
        }
      }
    }
    if (fix.empty()) break;
    fix_parameters(fix);
    if (round > 20) throw NotIdentifiable("identifiability analysis did not settle");
  }

  // A rigid load's central inertia J - F^2 / m_E is positive: with the swing inertia J held and
  // m_E, F free, an estimate below m_E = F^2 / J is impossible. Put the load's mass on that bound
  // (F moves little: it is far better determined) and solve again.
  for (int attempt = 0; attempt < 3; ++attempt) {
    if (!detail::PutLoadMassOnItsBound(table, &x, b2.problem.get(), &bound_note)) break;
    s2 = Solve(b2.problem.get(), config);
    if (!s2.IsSolutionUsable()) throw NotIdentifiable("the equation-error solve failed: " + s2.message);
    ls_information();
  }

  bool any_swing = false;
  for (const ConditionedRun& r : runs) any_swing = any_swing || r.swing;
  const bool use_instruments = config.instruments == Instruments::kReference && (any_reference || any_swing);
  // The least-squares covariance, the sandwich F^-1 M F^-1. F = J'J is formed with the meat; its
  // inverse is what ceres::Covariance (SuiteSparse QR) gives for this one dense parameter block,
  // and its QR of the whole Jacobian took 1.65 s of the 1-hour log's 6.1 s (24 ms of the shipped fit).
  if (!detail::InverseFisher(info_full.fisher, &cov_full))
    throw NotIdentifiable("the covariance is rank deficient at the solution");
  if (config.hac_lags > 0) cov_full = cov_full * info_full.meat * cov_full;
  cov = cov_full.topLeftCorner(table.num_estimated(), table.num_estimated());

  // Instrumental variables (see identify.hpp): from the least-squares estimate, chord (simplified
  // Gauss-Newton) steps on the moment equations Z'r(x) = 0 with G = Z'J fixed at the least-squares
  // estimate, Z the Jacobian of the same residuals on instrument data (also fixed there): the logs'
  // references for the wheels (free of the floor disturbance the controller reacts to) and the
  // model's swing driven by them (free of the swing encoder's quantization, which otherwise enters
  // both sides of the swing equation). The steps need residuals only; G changes by the relative
  // size of the step, so convergence is linear and fast.
  estimator = "least squares";
  std::vector<std::string> weak;
  if (use_instruments) {
    const int n = table.num_estimated(), N = columns(b2);
    {
      std::vector<ConditionedRun> by_instrument = by_reference;
      const RobotParams<double> p_ls = table.Make<double>(x.data(), true);
      for (std::size_t r = 0; r < by_instrument.size(); ++r) {
        ConditionedRun& c = by_instrument[r];
        if (!c.swing) continue;
        RobotParams<double> p = p_ls;
        p.load.present = true;
        c.zeta = SimulatedSwing(c, p, off[r]);
        SwingDifferences(c.zeta, c.period_s, &c.u7, &c.a7);
      }
      Built bz = BuildProblem(table, by_instrument, noise, config, x.data(), &off);
      if (bz.offset_column != b2.offset_column) throw std::logic_error("instruments and residuals differ in their columns");
      std::vector<double> r_z;
      detail::EvaluateOrdered(bz.problem.get(), bz.data_blocks, bz.parameters, threads, &r_z, &Z);
    }
    if (x_at_J != x || off_at_J != off)
      detail::EvaluateOrdered(b2.problem.get(), b2.data_blocks, b2.parameters, threads, nullptr, &J_ls);
    if (J_ls.num_rows != Z.num_rows) throw std::logic_error("instruments and residuals differ in their rows");
    // Iterate on x and the offsets themselves (the parameter blocks of both problems); the
    // least-squares estimate is kept.
    const std::vector<double> x_ls = x, off_ls = off;
    std::vector<double>& xi = x;
    // Column j's value (x, then the offsets), and a scale for its convergence test.
    std::vector<double*> column(static_cast<std::size_t>(N));
    std::vector<double> column_scale(static_cast<std::size_t>(N), 1e-12);
    for (int j = 0; j < n; ++j) column[static_cast<std::size_t>(j)] = &xi[static_cast<std::size_t>(j)];
    for (std::size_t r = 0; r < runs.size(); ++r) {
      const int j = b2.offset_column[r];
      if (j < 0) continue;
      column[static_cast<std::size_t>(j)] = &off[r];
      column_scale[static_cast<std::size_t>(j)] = runs[r].swing_step_rad;
    }
    auto offsets_inside = [&]() {
      for (std::size_t r = 0; r < runs.size(); ++r)
        if (b2.offset_column[r] >= 0 && !(std::abs(off[r] - SwingOffsetStart(runs[r])) <= kSwingOffsetRange)) return false;
      return true;
    };
    std::vector<double> r;
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(N, N);
    {
      Eigen::VectorXd zrow(N), jrow(N);
      for (int i = 0; i < J_ls.num_rows; ++i) {
        detail::CrsRow(Z, i, &zrow);
        detail::CrsRow(J_ls, i, &jrow);
        G.noalias() += zrow * jrow.transpose();
      }
    }
    const EquilibratedLU lu(G);
    int steps = 0;
    bool converged = false, inside = lu.isInvertible();
    for (; inside && steps < config.instrument_iterations && !converged; ++steps) {
      detail::EvaluateOrdered(b2.problem.get(), b2.data_blocks, b2.parameters, threads, &r, nullptr);
      Eigen::VectorXd g = Eigen::VectorXd::Zero(N), zrow(N);
      for (int i = 0; i < Z.num_rows; ++i) {
        detail::CrsRow(Z, i, &zrow);
        g += zrow * r[static_cast<std::size_t>(i)];
      }
      const Eigen::VectorXd dx = -lu.solve(g);
      converged = true;
      for (int j = 0; j < N; ++j) {
        double& v = *column[static_cast<std::size_t>(j)];
        v += dx[j];
        converged = converged && std::abs(dx[j]) <= 1e-10 * std::max(std::abs(v), column_scale[static_cast<std::size_t>(j)]);
        inside = inside && std::isfinite(v);
      }
      for (int j = 0; j < n; ++j) {
        const auto& e = table.entries()[static_cast<std::size_t>(table.estimated()[static_cast<std::size_t>(j)])];
        inside = inside && xi[static_cast<std::size_t>(j)] >= e.domain.lower && xi[static_cast<std::size_t>(j)] <= e.domain.upper;
      }
      inside = inside && std::all_of(xi.begin(), xi.end(), [](double v) { return std::isfinite(v); }) && offsets_inside();
    }
    if (inside) {
      const RobotParams<double> p = table.Make<double>(xi.data(), true);
      // The load's physical bound (above) and the schema's domains of the distributed physical
      // parameters: an instrumental step across them is refused.
      std::string why;
      inside = !(LoadFirstMoment(p) * LoadFirstMoment(p) / LoadSwingInertia(p) > p.load.mass_kg) &&
               table.Make<double>(xi.data(), reference.physical.load.present).IsValid(&why);
    }
    Eigen::MatrixXd iv_cov, iv_cov_full;
    if (inside) {
      detail::Information iv = detail::ComputeInformation(b2.problem.get(), b2.data_blocks, b2.layout, b2.parameters, N,
                                                          config.hac_lags, &Z, threads);
      model_swing(&iv, Z, xi);
      const EquilibratedLU lu_iv(iv.fisher);
      if (lu_iv.isInvertible()) {
        const Eigen::MatrixXd Gi = lu_iv.inverse();
        iv_cov_full = Gi * iv.meat * Gi.transpose();
        iv_cov = iv_cov_full.topLeftCorner(n, n);
        inside = iv_cov_full.allFinite();
      } else {
        inside = false;
      }
    }
    std::ostringstream os;
    if (inside) {
      // A parameter the instruments leave undetermined had its least-squares sigma only from the
      // errors in variables or the closed-loop correlation they remove (measured: the load's first
      // moment from lane changes alone, whose swing is a few encoder counts: least squares 3.79 +-
      // 0.37 kg m, truth 8; instruments 3.5 +- 10.8): not identifiable. One at a time, the least
      // determined first, then the whole fit again: an instrument that fails (the lane change's
      // swing at a first moment near zero) leaves every parameter it touches poorly determined
      // (measured: the yaw inertia's relative std 50 beside the first moment's 250 there, 0.054
      // once the first moment is held).
      int worst = -1;
      double worst_rel = 0, worst_rel_ls = 0;
      for (int j = 0; j < n; ++j) {
        double rel = std::sqrt(std::max(iv_cov(j, j), 0.0)) / std::max(std::abs(xi[static_cast<std::size_t>(j)]), 1e-300);
        if (std::isnan(rel)) rel = INFINITY;
        if (rel <= config.max_relative_std || (worst >= 0 && !(rel > worst_rel))) continue;
        worst = j;
        worst_rel = rel;
        worst_rel_ls = std::sqrt(std::max(cov(j, j), 0.0)) / std::max(std::abs(x_ls[static_cast<std::size_t>(j)]), 1e-300);
      }
      if (worst >= 0) {
        const auto& e = table.entries()[static_cast<std::size_t>(table.estimated()[static_cast<std::size_t>(worst)])];
        std::ostringstream d;
        d.precision(2);
        d << e.name << ": not determined once the instruments remove the errors in variables and the closed-loop "
                       "correlation (relative std "
          << worst_rel << " with instruments against " << worst_rel_ls << " by least squares)";
        directions.push_back(d.str());
        weak.push_back(e.name);
      }
      cov_full = (iv_cov_full + iv_cov_full.transpose()) / 2;
      cov = cov_full.topLeftCorner(n, n);
      os << "instrumental variables (the Jacobian along the logs' references and the model's swing), " << steps
         << " chord steps from the least-squares estimate" << (converged ? "" : " (not converged)");
      estimator = os.str();
    } else {
      os << "instrumental variables failed (instruments too weak, or a step left the parameter domains); the "
            "least-squares estimate is reported, which leans with the closed loop";
      res.warnings.push_back(os.str());
      x = x_ls;
      off = off_ls;
    }
  }
  if (weak.empty()) break;
  fix_parameters(weak);
  if (pass > 10) throw NotIdentifiable("identifiability analysis did not settle");
  }

  res.method = Method::kEquationError;
  res.current = config.current;
  res.directions = directions;
  res.noise = noise;
  detail::FillSolverReport(s2, "equation-error", &res);
  res.solver.iterations = total_iterations;
  res.solver.residuals = b2.residuals;
  res.solver.residual_blocks = static_cast<int>(b2.data_blocks.size());
  res.solver.estimator = estimator;
  detail::AssembleEstimates(table, x, cov, reference, config, dropped, &res);
  if (!bound_note.empty()) res.warnings.push_back(bound_note);
  res.swing_offset_rad.assign(runs.size(), kNaN);
  res.swing_offset_std_rad.assign(runs.size(), kNaN);
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const int j = b2.offset_column[r];
    if (j < 0 || j >= cov_full.rows()) continue;
    res.swing_offset_rad[r] = off[r];
    res.swing_offset_std_rad[r] = std::sqrt(std::max(cov_full(j, j), 0.0));
  }
  for (std::size_t r = 0; r < runs.size(); ++r) {
    RawResiduals raw = EvaluateRaw(table, x, runs[r], off[r]);
    res.whitened[0].push_back(WhitenAll(raw.left, noise[r].channel[0]));
    res.whitened[1].push_back(WhitenAll(raw.right, noise[r].channel[1]));
    res.whitened[2].push_back(WhitenAll(raw.swing, noise[r].channel[2]));
    res.residuals.push_back(std::move(raw));
  }
  res.solver.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace wmrid::id
