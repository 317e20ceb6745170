// Output-error estimation with multiple shooting (see output_error.hpp for the method).
#include "wmrid/identification/output_error.hpp"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>
#include <thread>

#include "internal.hpp"
#include "wmrid/models/actuator.hpp"
#include "wmrid/models/integrators.hpp"
#include "wmrid/models/kinematics.hpp"
#include "wmrid/models/sensors.hpp"

namespace wmrid::id {
namespace {

constexpr int kMinPeriods = 3;
constexpr int kStateSize = 6;
// Derivative columns carried per simulation pass: the default table (7 parameters) and the
// segment's initial state fit in one pass.
constexpr int kJetColumns = 16;

bool ProcessNoise(const OutputErrorConfig& c) { return c.noise == "process"; }

// A held segment integrates the swing alone (SwingAcceleration, cheap) and, over a long
// swing release, resolves the pendulum frequency to 1e-5: with 2 RK4 steps per 0.1 s its phase
// error alone moved the frequency by +0.003 % (2.7 sigma) on the shipped runs, so it takes 4x.
constexpr int kHeldSubstepFactor = 4;

// The unweighted residuals of one segment (see output_error.hpp): measured rows, then the defects.
struct SegmentModel {
  const ParamTable* table;
  const ShootingRun* run;
  const ShootingSegment* seg;
  int substeps;

  int MeasuredRows() const { return seg->has_next ? seg->periods : seg->periods + 1; }
  int Channels() const { return seg->held ? 1 : (run->swing ? 3 : 2); }
  int NumMeasured() const { return MeasuredRows() * Channels(); }
  int NumResiduals() const { return NumMeasured() + (seg->has_next ? kStateSize : 0); }

  template <typename T>
  void Measure(const VehicleState<T>& s, int row, T* out) const {
    const auto k = static_cast<std::size_t>(row);
    int c = 0;
    if (!seg->held) {
      out[c++] = s[kThetaLeft] - T(run->wl[k]);
      out[c++] = s[kThetaRight] - T(run->wr[k]);
    }
    if (run->swing) out[c] = s[kSwing] - T(run->zeta[k]);
  }

  // x: the estimated parameters, s0: the segment's initial state, s1: the next segment's (may be
  // null without a successor; held constant here, its Jacobian is analytic).
  template <typename T>
  void Raw(const T* x, const T* s0, const double* s1, T* out) const {
    const RobotParams<T> p = table->Make<T>(x, run->load);
    VehicleState<T> s;
    for (int i = 0; i < kStateSize; ++i) s[i] = s0[i];
    const int nch = Channels();
    const int rows = MeasuredRows();
    for (int i = 0; i <= seg->periods; ++i) {
      const int row = seg->first_row + i;
      if (i < rows) Measure(s, row, out + i * nch);
      if (i == seg->periods) break;
      const auto k = static_cast<std::size_t>(row);
      const DriveInput<T> in{T(run->cur_l[k]), T(run->cur_r[k])};
      s = IntegrateHeld(p, s, in, run->period_s, substeps, seg->held);
    }
    if (!seg->has_next) return;
    T* c = out + rows * nch;
    const T& r = p.geometry.wheel_radius_m;
    const T& b = p.geometry.half_track_m;
    c[0] = s[kThetaLeft] - T(s1[kThetaLeft]);
    c[1] = s[kThetaRight] - T(s1[kThetaRight]);
    c[2] = s[kSwing] - T(s1[kSwing]);
    const T du1 = s[kU1] - T(s1[kU1]), du6 = s[kU6] - T(s1[kU6]);
    c[3] = (du1 - b * du6) / r;
    c[4] = (du1 + b * du6) / r;
    c[5] = s[kU7] - T(s1[kU7]);
  }

  // d(raw)/d(s1): -1 on the angle and swing-rate defects, the wheel-rate map on (u1, u6).
  Eigen::MatrixXd NextStateJacobian(const double* x) const {
    const RobotParams<double> p = table->Make<double>(x, run->load);
    const double r = p.geometry.wheel_radius_m, b = p.geometry.half_track_m;
    Eigen::MatrixXd D = Eigen::MatrixXd::Zero(NumResiduals(), kStateSize);
    const int m = NumMeasured();
    D(m + 0, kThetaLeft) = D(m + 1, kThetaRight) = D(m + 2, kSwing) = D(m + 5, kU7) = -1;
    D(m + 3, kU1) = D(m + 4, kU1) = -1 / r;
    D(m + 3, kU6) = b / r;
    D(m + 4, kU6) = -b / r;
    return D;
  }
};

SegmentModel MakeModel(const ParamTable& table, const ShootingRun& run, const ShootingSegment& seg,
                       const OutputErrorConfig& c) {
  const int substeps = std::max(1, c.substeps) * (seg.held ? kHeldSubstepFactor : 1);
  return SegmentModel{&table, &run, &seg, substeps};
}

// One segment's weighted residuals W * raw, W the lower-triangular inverse Cholesky factor of the
// segment's residual covariance. Jacobians by forward-mode Jets of kJetColumns columns per pass
// over (x, s0); the next state enters linearly.
class SegmentCost final : public ceres::CostFunction {
 public:
  // non_finite (may be null): counts the evaluations this segment could not simulate (returned
  // as failed, so Ceres rejects the step without a dump).
  SegmentCost(const SegmentModel& model, Eigen::MatrixXd whitening, std::atomic<long>* non_finite = nullptr)
      : model_(model), w_(std::move(whitening)), non_finite_(non_finite) {
    mutable_parameter_block_sizes()->push_back(model.table->num_estimated());
    mutable_parameter_block_sizes()->push_back(kStateSize);
    if (model.seg->has_next) mutable_parameter_block_sizes()->push_back(kStateSize);
    set_num_residuals(model.NumResiduals());
  }

  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const int n = model_.table->num_estimated();
    const int m = num_residuals();
    const bool next = model_.seg->has_next;
    const double* s1 = next ? params[2] : nullptr;
    const bool want = jacobians && (jacobians[0] || jacobians[1] || (next && jacobians[2]));
    Eigen::VectorXd raw(m);
    Eigen::MatrixXd J;
    if (!want) {
      model_.Raw<double>(params[0], params[1], s1, raw.data());
    } else {
      using Jet = ceres::Jet<double, kJetColumns>;
      const int cols = n + kStateSize;
      J.resize(m, cols);
      std::vector<Jet> xj(static_cast<std::size_t>(n)), sj(kStateSize), rj(static_cast<std::size_t>(m));
      for (int c0 = 0; c0 < cols; c0 += kJetColumns) {
        auto seed = [c0](double v, int col) {
          Jet j(v);
          if (col >= c0 && col < c0 + kJetColumns) j.v[col - c0] = 1;
          return j;
        };
        for (int i = 0; i < n; ++i) xj[static_cast<std::size_t>(i)] = seed(params[0][i], i);
        for (int i = 0; i < kStateSize; ++i) sj[static_cast<std::size_t>(i)] = seed(params[1][i], n + i);
        model_.Raw<Jet>(xj.data(), sj.data(), s1, rj.data());
        const int width = std::min(kJetColumns, cols - c0);
        for (int k = 0; k < m; ++k) {
          const Jet& e = rj[static_cast<std::size_t>(k)];
          raw[k] = e.a;
          for (int c = 0; c < width; ++c) J(k, c0 + c) = e.v[c];
        }
      }
    }
    if (!raw.allFinite() || (want && !J.allFinite())) {
      if (non_finite_) non_finite_->fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    const auto W = w_.triangularView<Eigen::Lower>();
    Eigen::Map<Eigen::VectorXd>(residuals, m) = W * raw;
    if (!want) return true;
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    if (jacobians[0]) Eigen::Map<RowMajor>(jacobians[0], m, n) = W * J.leftCols(n);
    if (jacobians[1]) Eigen::Map<RowMajor>(jacobians[1], m, kStateSize) = W * J.rightCols(kStateSize);
    if (next && jacobians[2]) Eigen::Map<RowMajor>(jacobians[2], m, kStateSize) = W * model_.NextStateJacobian(params[0]);
    return true;
  }

 private:
  SegmentModel model_;
  Eigen::MatrixXd w_;
  std::atomic<long>* non_finite_ = nullptr;
};

std::vector<int> ConstantComponents(const ShootingRun& run, const ShootingSegment& seg) {
  if (seg.held) return {kThetaLeft, kThetaRight, kU1, kU6};
  if (!run.load) return {kSwing, kU7};
  return {};
}

// Sensitivity G of the raw residuals to the floor torques (dL, dR) of each period of the segment,
// by the model's linearisation along the simulated segment (columns 2k, 2k + 1: period k).
Eigen::MatrixXd DisturbanceSensitivity(const SegmentModel& model, const RobotParams<double>& p, const double* s0) {
  const ShootingSegment& seg = *model.seg;
  const ShootingRun& run = *model.run;
  const int P = seg.periods, m = model.NumResiduals(), nch = model.Channels();
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(m, 2 * P);
  if (seg.held) return G;  // at rest the wheels stick: the floor torque moves nothing
  using Jet = ceres::Jet<double, kStateSize + 2>;
  const RobotParams<Jet> pj = p.Cast<Jet>();
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(kStateSize, 2 * P);  // d x_i / d (d_0 .. d_{P-1})
  VehicleState<double> x;
  for (int i = 0; i < kStateSize; ++i) x[i] = s0[i];
  auto measured = [&](int i) {
    int c = 0;
    G.row(i * nch + c++) = S.row(kThetaLeft);
    G.row(i * nch + c++) = S.row(kThetaRight);
    if (run.swing) G.row(i * nch + c) = S.row(kSwing);
  };
  const int rows = model.MeasuredRows();
  for (int i = 0; i < P; ++i) {
    if (i < rows) measured(i);
    const auto k = static_cast<std::size_t>(seg.first_row + i);
    VehicleState<Jet> xj;
    for (int c = 0; c < kStateSize; ++c) xj[c] = Jet(x[c], c);
    const DriveInput<Jet> in{Jet(run.cur_l[k]), Jet(run.cur_r[k]), Jet(0.0, kStateSize), Jet(0.0, kStateSize + 1)};
    const VehicleState<Jet> y = IntegrateHeld(pj, xj, in, run.period_s, model.substeps, false);
    Eigen::Matrix<double, kStateSize, kStateSize> A;
    Eigen::Matrix<double, kStateSize, 2> B;
    for (int r = 0; r < kStateSize; ++r) {
      x[r] = y[r].a;
      A.row(r) = y[r].v.head<kStateSize>().transpose();
      B.row(r) = y[r].v.tail<2>().transpose();
    }
    S = A * S;
    S.middleCols(2 * i, 2) += B;
  }
  if (rows > P) measured(P);
  if (seg.has_next) {
    const int d = model.NumMeasured();
    const double r = p.geometry.wheel_radius_m, b = p.geometry.half_track_m;
    G.row(d + 0) = S.row(kThetaLeft);
    G.row(d + 1) = S.row(kThetaRight);
    G.row(d + 2) = S.row(kSwing);
    G.row(d + 3) = (S.row(kU1) - b * S.row(kU6)) / r;
    G.row(d + 4) = (S.row(kU1) + b * S.row(kU6)) / r;
    G.row(d + 5) = S.row(kU7);
  }
  return G;
}

// The parts of a segment's residual covariance C = D + sigma_d^2 G Q0 G': D diagonal (encoder
// quantization on the measured rows, the continuity floors on the defects), Q0 the unit-variance
// Gauss-Markov correlation of the per-period floor torques, phi^|k - l| within a wheel.
struct SegmentNoise {
  Eigen::VectorXd d;   // diagonal of D
  Eigen::MatrixXd gq;  // G Q0^(1/2) (m x 2P): the disturbance's share is sigma_d^2 gq gq'
};

SegmentNoise MakeSegmentNoise(const SegmentModel& model, const RobotParams<double>& p, const double* s0,
                              const OutputErrorConfig& config, double phi) {
  SegmentNoise out;
  const int m = model.NumResiduals(), nch = model.Channels(), meas = model.NumMeasured();
  out.d.resize(m);
  for (int i = 0; i < meas; ++i) {
    const bool swing = model.seg->held || i % nch == 2;
    out.d[i] = std::pow(swing ? model.run->sigma_swing_rad : model.run->sigma_wheel_rad, 2);
  }
  for (int i = meas; i < m; ++i)
    out.d[i] = std::pow(i - meas < 3 ? config.continuity_angle_std_rad : config.continuity_rate_std_radps, 2);
  const int P = model.seg->periods;
  if (!ProcessNoise(config) || model.seg->held) {
    out.gq = Eigen::MatrixXd::Zero(m, 0);
    return out;
  }
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(2 * P, 2 * P);
  for (int k = 0; k < P; ++k)
    for (int l = 0; l < P; ++l)
      for (int w = 0; w < 2; ++w) Q(2 * k + w, 2 * l + w) = std::pow(phi, std::abs(k - l));
  const Eigen::MatrixXd L = Q.llt().matrixL();
  out.gq = DisturbanceSensitivity(model, p, s0) * L;
  return out;
}

Eigen::MatrixXd Covariance(const SegmentNoise& n, double sigma_d) {
  Eigen::MatrixXd C = (sigma_d * sigma_d) * (n.gq * n.gq.transpose());
  C.diagonal() += n.d;
  return C;
}

Eigen::MatrixXd Whitening(const Eigen::MatrixXd& C) {
  const Eigen::LLT<Eigen::MatrixXd> llt(C);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(C.rows(), C.cols());
  return llt.matrixL().solve(I);
}

// sigma_d from the raw residuals at a solution: the value at which the weighted sum of squares of
// the segments the disturbance reaches (moving ones), sum_j r_j' C_j(sigma_d)^-1 r_j, equals their
// degrees of freedom, residuals minus free state components (a moment estimator that allows for
// the fitted states; the shared parameters are few against thousands of residuals). With
// D^-1/2 G Q0 G' D^-1/2 = V diag(lambda) V' and z = V' D^-1/2 r,
// r' C^-1 r = sum_k z_k^2 / (1 + sigma_d^2 lambda_k), decreasing in sigma_d.
double EstimateDisturbanceStd(const std::vector<SegmentNoise>& noise, const std::vector<Eigen::VectorXd>& raw,
                              const std::vector<int>& dof_per_segment) {
  std::vector<Eigen::VectorXd> z2(noise.size()), lambda(noise.size());
  double dof = 0;
  for (std::size_t j = 0; j < noise.size(); ++j) {
    if (noise[j].gq.cols() == 0) continue;
    dof += dof_per_segment[j];
    const Eigen::VectorXd inv_sqrt = noise[j].d.cwiseSqrt().cwiseInverse();
    const Eigen::MatrixXd A = inv_sqrt.asDiagonal() * noise[j].gq;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A * A.transpose());
    lambda[j] = es.eigenvalues().cwiseMax(0.0);
    z2[j] = (es.eigenvectors().transpose() * inv_sqrt.cwiseProduct(raw[j])).array().square();
  }
  auto chi2 = [&](double var) {
    double s = 0;
    for (std::size_t j = 0; j < noise.size(); ++j)
      if (lambda[j].size() > 0) s += (z2[j].array() / (1.0 + var * lambda[j].array())).sum();
    return s;
  };
  if (dof <= 0 || chi2(0.0) <= dof) return 0.0;
  double lo = -30, hi = 5;  // log10 of sigma_d^2 [N^2 m^2]
  if (chi2(std::pow(10.0, hi)) > dof) return std::pow(10.0, hi / 2);
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    (chi2(std::pow(10.0, mid)) > dof ? lo : hi) = mid;
  }
  return std::pow(10.0, 0.25 * (lo + hi));
}

// fn(j) for j in [0, count) on up to `threads` threads (each j touches only its own outputs).
template <typename Fn>
void ParallelFor(std::size_t count, int threads, const Fn& fn) {
  const std::size_t workers = std::min<std::size_t>(static_cast<std::size_t>(std::max(1, threads)), count);
  if (workers <= 1) {
    for (std::size_t j = 0; j < count; ++j) fn(j);
    return;
  }
  std::vector<std::thread> pool;
  for (std::size_t w = 0; w < workers; ++w)
    pool.emplace_back([&, w] {
      for (std::size_t j = w; j < count; j += workers) fn(j);
    });
  for (auto& t : pool) t.join();
}

}  // namespace

ShootingRun MakeShootingRun(const RunLog& log, const RobotConfig& ref, const IdentifyConfig& config,
                            double swing_offset_rad) {
  const RobotParams<double>& p = ref.physical;
  ShootingRun s;
  s.load = log.load_present;
  s.swing = log.load_present && log.has_swing();
  s.period_s = ref.control.period_s;
  const std::size_t n = log.size();
  s.cur_l.resize(n);
  s.cur_r.resize(n);
  s.wl.resize(n);
  s.wr.resize(n);
  s.zeta.assign(n, 0.0);
  if (config.current == CurrentSource::kDac) RequireDac(log, "the output error with current: dac (current: readback uses the logged currents)");
  const double qw = 1.0 / CountsPerRad(ref.sensors.wheel_encoder_lines, p.left.gear_ratio);
  const double qs = 1.0 / CountsPerRad(ref.sensors.swing_encoder_lines, ref.sensors.swing_gear_ratio);
  s.sigma_wheel_rad = qw / std::sqrt(12.0);
  s.sigma_swing_rad = qs / std::sqrt(12.0);
  for (std::size_t k = 0; k < n; ++k) {
    if (config.current == CurrentSource::kDac) {
      s.cur_l[k] = AmplifierCurrent(p.left, log.dac_left_V[k]);
      s.cur_r[k] = AmplifierCurrent(p.right, log.dac_right_V[k]);
    } else {
      s.cur_l[k] = log.current_left_A[k];
      s.cur_r[k] = log.current_right_A[k];
    }
    s.wl[k] = log.wheel_left_rad[k] + qw / 2;
    s.wr[k] = log.wheel_right_rad[k] + qw / 2;
    if (s.swing) s.zeta[k] = std::isfinite(swing_offset_rad) ? log.swing_rad[k] - swing_offset_rad : log.swing_rad[k] + qs / 2;
  }
  return s;
}

std::vector<ShootingSegment> MakeSegments(const std::vector<RunLog>& logs, const RobotConfig& ref,
                                          const IdentifyConfig& config) {
  std::vector<ShootingSegment> out;
  const double T = ref.control.period_s;
  const double r = ref.physical.geometry.wheel_radius_m;
  const double vmin = config.min_contact_speed_mps;
  const int K = std::max(kMinPeriods, config.output_error.segment_samples);
  for (std::size_t li = 0; li < logs.size(); ++li) {
    const RunLog& log = logs[li];
    const int n = static_cast<int>(log.size());
    const bool swing = log.load_present && log.has_swing();
    // Kind of each period k (rows k -> k + 1): 1 moving, 2 at rest (held, with a swing), 0 neither.
    // Both need their neighbours of the same kind (the plant sticks or breaks away at period
    // starts, and a period next to a stop may end in the stiff region near rest).
    const std::size_t np0 = static_cast<std::size_t>(std::max(n - 1, 0));
    std::vector<int> fast(np0, 0), rest(np0, 0), kind(np0, 0);
    for (std::size_t u = 0; u < np0; ++u) {
      const double dl = log.wheel_left_rad[u + 1] - log.wheel_left_rad[u];
      const double dr = log.wheel_right_rad[u + 1] - log.wheel_right_rad[u];
      fast[u] = std::abs(dl) * r / T >= vmin && std::abs(dr) * r / T >= vmin;
      rest[u] = swing && dl == 0 && dr == 0;
    }
    for (std::size_t u = 0; u < np0; ++u) {
      const bool first = u == 0, last = u + 1 == np0;
      if (!first && !last && fast[u - 1] && fast[u] && fast[u + 1]) kind[u] = 1;
      if (rest[u] && (first || rest[u - 1]) && (last || rest[u + 1])) kind[u] = 2;
    }
    int k = 0;
    const int np = static_cast<int>(kind.size());
    while (k < np) {
      const int c = kind[static_cast<std::size_t>(k)];
      if (c != 1 && c != 2) {
        ++k;
        continue;
      }
      int e = k;
      while (e < np && kind[static_cast<std::size_t>(e)] == c) ++e;
      // Stretch [k, e) of kind c: segments of K periods, a short tail joins the last one.
      std::vector<ShootingSegment> stretch;
      for (int a = k; a < e; a += K) {
        int len = std::min(K, e - a);
        if (len < kMinPeriods) {
          if (!stretch.empty()) stretch.back().periods += len;
          break;
        }
        stretch.push_back(ShootingSegment{static_cast<int>(li), a, len, c == 2, false});
      }
      for (std::size_t j = 0; j + 1 < stretch.size(); ++j) stretch[j].has_next = true;
      out.insert(out.end(), stretch.begin(), stretch.end());
      k = e;
    }
  }
  return out;
}

Eigen::Matrix<double, 6, 1> InitialSegmentState(const ShootingRun& run, const ShootingSegment& seg,
                                                const RobotParams<double>& p) {
  const int n = static_cast<int>(run.wl.size());
  const int a = seg.first_row;
  const int lo = std::max(a - 1, 0), hi = std::min(a + 1, n - 1);
  const double dt = (hi - lo) * run.period_s;
  const auto ua = static_cast<std::size_t>(a), ul = static_cast<std::size_t>(lo), uh = static_cast<std::size_t>(hi);
  Eigen::Matrix<double, 6, 1> s = Eigen::Matrix<double, 6, 1>::Zero();
  s[kThetaLeft] = run.wl[ua];
  s[kThetaRight] = run.wr[ua];
  if (run.swing) {
    s[kSwing] = run.zeta[ua];
    s[kU7] = (run.zeta[uh] - run.zeta[ul]) / dt;
  }
  if (!seg.held) BodyFromWheelRates(p, (run.wl[uh] - run.wl[ul]) / dt, (run.wr[uh] - run.wr[ul]) / dt, &s[kU1], &s[kU6]);
  return s;
}

Eigen::MatrixXd SegmentResidualCovariance(const ParamTable& table, const double* x, const ShootingRun& run,
                                          const ShootingSegment& seg, const double* s0, const OutputErrorConfig& config,
                                          double disturbance_std_Nm, double correlation_time_s) {
  const SegmentModel model = MakeModel(table, run, seg, config);
  const double phi = std::exp(-run.period_s / correlation_time_s);
  return Covariance(MakeSegmentNoise(model, table.Make<double>(x, run.load), s0, config, phi), disturbance_std_Nm);
}

ceres::CostFunction* MakeOutputErrorCost(const ParamTable* table, const ShootingRun* run, const ShootingSegment* seg,
                                         const OutputErrorConfig* config, const Eigen::MatrixXd* whitening) {
  const SegmentModel model = MakeModel(*table, *run, *seg, *config);
  if (whitening) return new SegmentCost(model, *whitening);
  // Measurement noise only: D of MakeSegmentNoise, without the disturbance.
  OutputErrorConfig plain = *config;
  plain.noise = "measurement";
  const std::vector<double> x = table->InitialValues();
  const Eigen::Matrix<double, 6, 1> s0 = Eigen::Matrix<double, 6, 1>::Zero();
  const SegmentNoise n = MakeSegmentNoise(model, table->Make<double>(x.data(), run->load), s0.data(), plain, 0.0);
  return new SegmentCost(model, Eigen::MatrixXd(n.d.cwiseSqrt().cwiseInverse().asDiagonal()));
}

FitResult EstimateOutputError(const std::vector<RunLog>& logs, const RobotConfig& reference,
                                   const IdentifyConfig& config, const FitResult* start) {
  const auto t0 = std::chrono::steady_clock::now();
  const OutputErrorConfig& oc = config.output_error;
  if (oc.noise != "process" && oc.noise != "measurement")
    throw std::invalid_argument("output_error.noise: '" + oc.noise + "' is not one of: measurement, process");
  if (!(oc.continuity_angle_std_rad > 0) || !(oc.continuity_rate_std_radps > 0) || !(oc.disturbance_std_Nm >= 0))
    throw std::invalid_argument("output_error: the continuity stds must be positive and disturbance_std_Nm not negative");
  const bool process = ProcessNoise(oc);
  if (process && !(reference.disturbance.correlation_time_s > 0))
    throw std::invalid_argument("disturbance.correlation_time_s of the parameters must be positive");
  (void)ConditionRuns(logs, reference, config);  // the same validation as the equation error
  ParamTable table(reference.physical, config.parameters, config.distribution);
  std::vector<std::string> dropped;
  if (start) {
    for (const auto& e : start->parameters) {
      const bool in_table = std::any_of(table.entries().begin(), table.entries().end(),
                                        [&e](const ParamTable::Entry& t) { return t.name == e.name; });
      if (!in_table) continue;
      if (!e.estimated) {
        table = table.WithFixed(e.name, e.value);
        const bool was_estimated = std::find(start->not_identifiable.begin(), start->not_identifiable.end(), e.name) !=
                                   start->not_identifiable.end();
        if (was_estimated) dropped.push_back(e.name);
      }
    }
  }
  if (table.num_estimated() == 0) throw std::invalid_argument("the config estimates no parameter");
  std::vector<double> x = table.InitialValues();
  if (start) {
    for (int j = 0; j < table.num_estimated(); ++j) {
      const auto& name = table.entries()[static_cast<std::size_t>(table.estimated()[static_cast<std::size_t>(j)])].name;
      for (const auto& e : start->parameters)
        if (e.name == name && e.estimated) x[static_cast<std::size_t>(j)] = e.value;
    }
  }

  std::vector<ShootingRun> runs;
  runs.reserve(logs.size());
  for (std::size_t r = 0; r < logs.size(); ++r)
    runs.push_back(MakeShootingRun(logs[r], reference, config,
                                   start && start->swing_offset_rad.size() == logs.size() ? start->swing_offset_rad[r] : NAN));
  const std::vector<ShootingSegment> segs = MakeSegments(logs, reference, config);
  if (segs.empty())
    throw NotIdentifiable("no shooting segment: the robot never moves faster than min_contact_speed_mps and no swing is logged");

  std::vector<std::array<double, kStateSize>> states(segs.size());
  {
    const RobotParams<double> p0 = table.Make<double>(x.data(), false);
    for (std::size_t j = 0; j < segs.size(); ++j) {
      const auto s = InitialSegmentState(runs[static_cast<std::size_t>(segs[j].run)], segs[j], p0);
      for (int i = 0; i < kStateSize; ++i) states[j][static_cast<std::size_t>(i)] = s[i];
    }
  }
  std::vector<SegmentModel> models;
  models.reserve(segs.size());
  for (const auto& s : segs) models.push_back(MakeModel(table, runs[static_cast<std::size_t>(s.run)], s, oc));
  const double phi = process ? std::exp(-reference.control.period_s / reference.disturbance.correlation_time_s) : 0.0;

  const int n = table.num_estimated();
  const ceres::Solver::Options options = detail::SolverOptions(config.solver, detail::ParseLinearSolver(oc.linear_solver));
  const int passes = process ? 1 + std::max(0, oc.disturbance_passes) : 1;
  double sigma_d = process ? oc.disturbance_std_Nm : 0.0;
  std::vector<double> sigma_history = {sigma_d};
  std::vector<SegmentNoise> noise(segs.size());
  using Clock = std::chrono::steady_clock;
  double linearise_s = 0;
  auto linearise = [&] {
    const auto tl = Clock::now();
    ParallelFor(segs.size(), config.solver.threads, [&](std::size_t j) {
      noise[j] = MakeSegmentNoise(models[j], table.Make<double>(x.data(), models[j].run->load), states[j].data(), oc, phi);
    });
    linearise_s += std::chrono::duration<double>(Clock::now() - tl).count();
  };
  linearise();

  std::unique_ptr<ceres::Problem> problem;
  ceres::Solver::Summary summary;
  int residuals = 0, iterations = 0;
  // Per run: evaluations of its segments that gave non-finite values (see SegmentCost).
  const std::unique_ptr<std::atomic<long>[]> non_finite(new std::atomic<long>[logs.size()]());
  auto non_finite_account = [&]() {
    std::ostringstream os;
    long total = 0;
    for (std::size_t i = 0; i < logs.size(); ++i) {
      const long c = non_finite[i].load();
      if (c == 0) continue;
      os << (total ? ", " : "") << logs[i].path << " (" << c << ")";
      total += c;
    }
    return total ? std::to_string(total) + " segment evaluations could not be simulated (non-finite), in " + os.str()
                 : std::string();
  };
  std::ostringstream pass_log;
  double solve_s = 0, linear_s = 0, jacobian_s = 0, residual_s = 0, initial_cost = 0;
  for (int pass = 0; pass < passes; ++pass) {
    ceres::Problem::Options po;
    po.manifold_ownership = ceres::TAKE_OWNERSHIP;
    problem = std::make_unique<ceres::Problem>(po);
    residuals = 0;
    std::vector<Eigen::MatrixXd> weights(segs.size());
    ParallelFor(segs.size(), config.solver.threads, [&](std::size_t j) { weights[j] = Whitening(Covariance(noise[j], sigma_d)); });
    for (std::size_t j = 0; j < segs.size(); ++j) {
      ceres::CostFunction* f =
          new SegmentCost(models[j], std::move(weights[j]), &non_finite[static_cast<std::size_t>(segs[j].run)]);
      residuals += f->num_residuals();
      std::vector<double*> blocks = {x.data(), states[j].data()};
      if (segs[j].has_next) blocks.push_back(states[j + 1].data());
      problem->AddResidualBlock(f, nullptr, blocks);
    }
    for (std::size_t j = 0; j < segs.size(); ++j) {
      const std::vector<int> c = ConstantComponents(runs[static_cast<std::size_t>(segs[j].run)], segs[j]);
      if (!c.empty()) problem->SetManifold(states[j].data(), new ceres::SubsetManifold(kStateSize, c));
    }
    detail::AddBoundsAndPriors(table, x.data(), problem.get());
    // Schur solvers: Ceres picks the eliminated group itself, an independent set of segment states
    // (consecutive segments share a continuity block, so not all of them can be eliminated at once).
    ceres::Solver::Options o = options;
    if (pass + 1 < passes) o.max_num_iterations = std::max(1, oc.disturbance_pass_iterations);
    ceres::Solve(o, problem.get(), &summary);
    if (!summary.IsSolutionUsable())
      throw NotIdentifiable("the output-error solve failed: " + summary.message +
                            (non_finite_account().empty() ? "" : "; " + non_finite_account()));
    if (pass == 0) initial_cost = summary.initial_cost;
    iterations += static_cast<int>(summary.iterations.size()) - 1;
    pass_log << (pass ? ", " : "") << summary.iterations.size() - 1 << " iterations " << summary.total_time_in_seconds << " s";
    solve_s += summary.total_time_in_seconds;
    linear_s += summary.linear_solver_time_in_seconds;
    jacobian_s += summary.jacobian_evaluation_time_in_seconds;
    residual_s += summary.residual_evaluation_time_in_seconds;
    if (pass + 1 == passes) break;
    // Re-linearise at the solution and re-estimate the disturbance level from its residuals.
    linearise();
    std::vector<Eigen::VectorXd> raw(segs.size());
    for (std::size_t j = 0; j < segs.size(); ++j) {
      raw[j].resize(models[j].NumResiduals());
      models[j].Raw<double>(x.data(), states[j].data(), segs[j].has_next ? states[j + 1].data() : nullptr, raw[j].data());
    }
    std::vector<int> dof(segs.size());
    for (std::size_t j = 0; j < segs.size(); ++j)
      dof[j] = models[j].NumResiduals() - kStateSize +
               static_cast<int>(ConstantComponents(runs[static_cast<std::size_t>(segs[j].run)], segs[j]).size());
    sigma_d = EstimateDisturbanceStd(noise, raw, dof);
    sigma_history.push_back(sigma_d);
  }

  // The load's physical bound, as in the equation error (measured: seed 1040 of the test runs'
  // spread went below it and left the schema, exit 3).
  std::string bound_note;
  for (int attempt = 0; attempt < 3; ++attempt) {
    if (!detail::PutLoadMassOnItsBound(table, &x, problem.get(), &bound_note)) break;
    ceres::Solve(options, problem.get(), &summary);
    if (!summary.IsSolutionUsable()) throw NotIdentifiable("the output-error solve failed: " + summary.message);
    iterations += static_cast<int>(summary.iterations.size()) - 1;
    solve_s += summary.total_time_in_seconds;
    linear_s += summary.linear_solver_time_in_seconds;
    jacobian_s += summary.jacobian_evaluation_time_in_seconds;
    residual_s += summary.residual_evaluation_time_in_seconds;
  }

  Eigen::MatrixXd cov;
  const auto tc = Clock::now();
  const bool full_rank = detail::ParameterCovariance(problem.get(), x.data(), n, config.solver.threads, &cov);
  const double covariance_s = std::chrono::duration<double>(Clock::now() - tc).count();
  if (!full_rank)
    throw NotIdentifiable("the output-error covariance is rank deficient at the solution");
  const int dof = summary.num_residuals - summary.num_effective_parameters;
  const double chi2 = dof > 0 ? 2 * summary.final_cost / dof : 1.0;
  if (chi2 > 1) cov *= chi2;

  FitResult res;
  // Per run and row: the angle residuals (simulated - measured) and the segments' innovations
  // (the whitened residuals of the measured rows), NaN where no segment measures the row.
  for (const ShootingRun& run : runs) {
    RawResiduals raw;
    raw.left.assign(run.wl.size(), NAN);
    raw.right = raw.swing = raw.left;
    res.residuals.push_back(raw);
    for (auto& w : res.whitened) w.push_back(raw.left);
  }
  // Where the cost sits: weighted residuals of moving and of held segments, continuity defects.
  double ss_move = 0, ss_held = 0, ss_cont = 0;
  int n_move = 0, n_held = 0, n_cont = 0;
  for (std::size_t j = 0; j < segs.size(); ++j) {
    const SegmentModel& f = models[j];
    Eigen::VectorXd raw(f.NumResiduals());
    f.Raw<double>(x.data(), states[j].data(), segs[j].has_next ? states[j + 1].data() : nullptr, raw.data());
    const Eigen::VectorXd e = Whitening(Covariance(noise[j], sigma_d)).triangularView<Eigen::Lower>() * raw;
    const int meas = f.NumMeasured(), nch = f.Channels();
    const auto ri = static_cast<std::size_t>(segs[j].run);
    RawResiduals& out = res.residuals[ri];
    for (int i = 0; i < f.MeasuredRows(); ++i) {
      const auto row = static_cast<std::size_t>(segs[j].first_row + i);
      int c = 0;
      if (!segs[j].held) {
        out.left[row] = raw[i * nch];
        out.right[row] = raw[i * nch + 1];
        res.whitened[kFitWheelLeft][ri][row] = e[i * nch];
        res.whitened[kFitWheelRight][ri][row] = e[i * nch + 1];
        c = 2;
      }
      if (f.run->swing) {
        out.swing[row] = raw[i * nch + c];
        res.whitened[kFitSwing][ri][row] = e[i * nch + c];
      }
    }
    for (int i = 0; i < f.NumResiduals(); ++i) {
      const double v = e[i] * e[i];
      if (i >= meas) {
        ss_cont += v;
        ++n_cont;
      } else if (segs[j].held) {
        ss_held += v;
        ++n_held;
      } else {
        ss_move += v;
        ++n_move;
      }
    }
  }
  auto rms = [](double ss, int count) { return count > 0 ? std::sqrt(ss / count) : 0.0; };

  res.method = Method::kOutputError;
  res.current = config.current;
  detail::FillSolverReport(summary, "output-error", &res);
  res.solver.residuals = residuals;
  res.solver.residual_blocks = static_cast<int>(segs.size());
  res.solver.iterations = iterations;
  res.solver.initial_cost = initial_cost;
  res.solver.time_s = solve_s;
  detail::AssembleEstimates(table, x, cov, reference, config, dropped, &res);
  if (!bound_note.empty()) res.warnings.push_back(bound_note);
  std::ostringstream os;
  os << "output-error: " << segs.size() << " shooting segments of up to " << std::max(kMinPeriods, oc.segment_samples)
     << " periods, ";
  if (process) {
    os << "floor disturbance as process noise (correlation time " << reference.disturbance.correlation_time_s
       << " s from the parameters), its std per wheel";
    for (std::size_t i = 0; i < sigma_history.size(); ++i)
      os << (i == 0 ? " " : " -> ") << sigma_history[i] << (i == 0 ? " N m (start)" : "");
    os << " N m (estimated from the residuals; solves: " << pass_log.str() << ")";
  } else {
    os << "measurement noise only (the floor disturbance is not modelled: biased in closed loop)";
  }
  os << "; reduced chi-square " << chi2 << (chi2 > 1 ? " (covariance scaled by it)" : "")
     << "; weighted rms: moving rows " << rms(ss_move, n_move) << ", held swing " << rms(ss_held, n_held)
     << ", continuity " << rms(ss_cont, n_cont) << "; solve " << solve_s << " s (linear solver " << linear_s
     << " s, Jacobians " << jacobian_s << " s, residuals " << residual_s << " s); linearisations " << linearise_s
     << " s, covariance " << covariance_s << " s; total "
     << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s";
  res.warnings.push_back(os.str());
  if (!non_finite_account().empty())
    res.warnings.push_back("non-finite evaluations: " + non_finite_account() +
                           "; Ceres rejected those steps and the solve went on");
  return res;
}

}  // namespace wmrid::id
