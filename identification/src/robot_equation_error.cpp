// Equation error over the generic model, acceleration form (robot_equation_error.hpp).
#include "wmrid/identification/robot_equation_error.hpp"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

namespace wmrid::id {
namespace {

constexpr int kStride = 8;
using NoiseTable = std::vector<std::array<ChannelNoise, 4>>;

// N (n x n, identity padded) and g (zero padded) of one interval: N u_dot = g is the forward dynamics.
template <typename T>
void IntervalTerms(const robot::RobotModel<T>& model, const RobotInterval& iv, robot::Mat4<T>* N, robot::Vec4<T>* g) {
  robot::Configuration<T> q;
  q.swing_rad = T(iv.q.swing_rad);
  for (int c = 0; c < robot::kMaxUnits; ++c) q.steer_rad[static_cast<std::size_t>(c)] = T(iv.q.steer_rad[static_cast<std::size_t>(c)]);
  const robot::Vec4<T> u = iv.u.cast<T>();
  robot::detail::Eval<T> e;
  robot::detail::Evaluate(model, q, u, e);
  robot::detail::VerticalSolve<T> vs;
  robot::detail::SolveVertical(model, e, &vs);
  Eigen::Matrix<T, 4, robot::kMaxMotors> Bm;
  robot::detail::MotorPartials(model, e, &Bm);
  robot::MotorVec<T> rate, i0;
  robot::detail::MotorRates(model, e, &rate, &i0);
  robot::MotorInput<T> in;
  in.current_A = iv.current_A.cast<T>();
  const robot::MotorVec<T> tau = robot::detail::MotorTorques(model, i0, in);
  robot::Mat4<T> A_full = e.M;
  robot::Vec4<T> b_full = e.D + e.G + Bm * tau + e.f_indep;
  for (int c = 0; c < model.n_units; ++c) {
    A_full.noalias() -= e.Phi.col(c) * vs.JQ.row(c);
    b_full += e.Phi.col(c) * vs.Q0[c];
  }
  *N = robot::detail::Project(model, A_full);
  *g = model.C.transpose() * b_full;
  for (int j = model.n; j < 4; ++j) (*g)[j] = T(0);
}

// Rows [first, end) of the problem with `context` rows before them (for the AR predictors).
class RowBlock {
 public:
  RowBlock(const BaseParameterResult* base, const robot::RobotDescription<double>* ref, const RobotRowProblem* pb,
           const NoiseTable* noise, const std::vector<int>* lags, int context, int first, int end, int n)
      : base_(base), ref_(ref), noise_(noise), lags_(lags), ctx_(context), first_(first), end_(end), n_(n) {
    lo_ = static_cast<int>(pb->intervals.size());
    int hi = -1;
    for (int k = first - context; k < end; ++k)
      for (const auto& [m, w] : pb->rows[static_cast<std::size_t>(k)].intervals) lo_ = std::min(lo_, m), hi = std::max(hi, m);
    intervals_.assign(pb->intervals.begin() + lo_, pb->intervals.begin() + hi + 1);
    rows_.assign(pb->rows.begin() + (first - context), pb->rows.begin() + end);
  }

  static ceres::CostFunction* Create(RowBlock* block) {
    auto* cost = new ceres::DynamicAutoDiffCostFunction<RowBlock, kStride>(block);
    cost->AddParameterBlock(static_cast<int>(block->base_->base.size()));
    cost->SetNumResiduals((block->end_ - block->first_) * block->n_);
    return cost;
  }

  template <typename T>
  bool operator()(T const* const* params, T* residuals) const {
    const robot::RobotDescription<T> d = DescriptionFromBase(*base_, *ref_, params[0]);
    if (robot::FindProblem(d, static_cast<robot::DescriptionProblem*>(nullptr))) return false;  // e.g. a mass < 0
    const robot::RobotModel<T> model = robot::Assemble(d);
    return Residuals(model, residuals, true);
  }

  // Raw (whiten false) or whitened residuals of the block's output rows.
  template <typename T>
  bool Residuals(const robot::RobotModel<T>& model, T* residuals, bool whiten) const {
    const std::size_t ni = intervals_.size();
    std::vector<robot::Mat4<T>> N(ni);
    std::vector<robot::Vec4<T>> g(ni);
    for (std::size_t m = 0; m < ni; ++m) IntervalTerms(model, intervals_[m], &N[m], &g[m]);
    std::vector<robot::Vec4<T>> r(rows_.size());
    for (std::size_t k = 0; k < rows_.size(); ++k) {
      const RobotRow& row = rows_[k];
      robot::Mat4<T> Nb = robot::Mat4<T>::Zero();
      robot::Vec4<T> gb = robot::Vec4<T>::Zero();
      for (const auto& [m, w] : row.intervals) {
        Nb += T(w) * N[static_cast<std::size_t>(m - lo_)];
        gb += T(w) * g[static_cast<std::size_t>(m - lo_)];
      }
      for (int j = n_; j < 4; ++j) Nb(j, j) = T(1);
      const robot::Vec4<T> ud = Nb.partialPivLu().solve(gb);
      for (int j = 0; j < n_; ++j) r[k][j] = T(row.accel[j]) - ud[j];
      for (int j = n_; j < 4; ++j) r[k][j] = T(0);
    }
    for (int k = ctx_; k < static_cast<int>(rows_.size()); ++k) {
      const RobotRow& row = rows_[static_cast<std::size_t>(k)];
      const int out = (k - ctx_) * n_;
      for (int j = 0; j < n_; ++j) {
        if (!whiten) {
          residuals[out + j] = r[static_cast<std::size_t>(k)][j];
          continue;
        }
        const ChannelNoise& nz = (*noise_)[static_cast<std::size_t>(row.run)][static_cast<std::size_t>(j)];
        const int h = std::min({nz.order(), (*lags_)[static_cast<std::size_t>(first_ - ctx_ + k)], k});
        T e = r[static_cast<std::size_t>(k)][j];
        for (int i = 1; i <= h; ++i)
          e -= nz.phi[static_cast<std::size_t>(h)][static_cast<std::size_t>(i - 1)] * r[static_cast<std::size_t>(k - i)][j];
        residuals[out + j] = e / nz.sigma[static_cast<std::size_t>(h)];
      }
    }
    return true;
  }

  int first() const { return first_; }
  int end() const { return end_; }

 private:
  const BaseParameterResult* base_;
  const robot::RobotDescription<double>* ref_;
  const NoiseTable* noise_;
  const std::vector<int>* lags_;
  int ctx_, first_, end_, n_;
  int lo_ = 0;
  std::vector<RobotInterval> intervals_;
  std::vector<RobotRow> rows_;
};

// Flat-top kernel weight of lag l out of L.
double FlatTop(int l, int L) {
  if (L <= 0) return l == 0 ? 1.0 : 0.0;
  const double x = std::abs(static_cast<double>(l)) / L;
  return x <= 0.5 ? 1.0 : x <= 1 ? 2 * (1 - x) : 0.0;
}

}  // namespace

RobotRowResult EstimateRobotRows(const BaseParameterResult& base, const robot::RobotDescription<double>& ref,
                                 const RobotRowProblem& pb, const RobotRowOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  if (pb.rows.empty()) throw std::invalid_argument("equation error: no rows");
  if (opt.rows_per_block < 1) throw std::invalid_argument("equation error: rows_per_block must be >= 1");
  const robot::RobotModel<double> ref_model = robot::Assemble(ref);
  const int n = ref_model.n;
  const std::size_t nb = base.base.size();
  const int nrows = static_cast<int>(pb.rows.size());
  RobotRowResult out;
  out.value.resize(nb);
  for (std::size_t i = 0; i < nb; ++i) out.value[i] = base.base[i].value;

  // Held: a combination of wheel parameters that are all zero in the description (massless wheels:
  // the model leaves a massless wheel out, so the currents carry no gradient for it), and options.fixed.
  out.held.assign(nb, false);
  std::vector<int> constant;
  for (std::size_t i = 0; i < nb; ++i) {
    bool massless_wheels = true;
    for (const BaseTerm& t : base.base[i].terms) {
      const PhysicalParameter& p = base.parameters[static_cast<std::size_t>(t.parameter)];
      const bool wheel = p.kind == PhysicalParameter::Kind::kUnitMass || p.kind == PhysicalParameter::Kind::kUnitSpinInertia ||
                         p.kind == PhysicalParameter::Kind::kUnitYawInertia;
      massless_wheels = massless_wheels && wheel && p.value == 0;
    }
    const bool fixed = i < opt.fixed.size() && opt.fixed[i];
    if (massless_wheels || fixed) {
      out.held[i] = true;
      constant.push_back(static_cast<int>(i));
    }
  }
  if (constant.size() == nb) throw std::invalid_argument("equation error: nothing to estimate");
  std::vector<int> free;
  for (std::size_t i = 0; i < nb; ++i)
    if (!out.held[i]) free.push_back(static_cast<int>(i));
  const int nf = static_cast<int>(free.size());

  // Connected predecessors of every row (within a run, consecutive positions), capped at ar_order.
  const int order = std::max(opt.ar_order, 0);
  std::vector<int> lags(static_cast<std::size_t>(nrows), 0);
  for (int k = 1; k < nrows; ++k) {
    const RobotRow &a = pb.rows[static_cast<std::size_t>(k - 1)], &b = pb.rows[static_cast<std::size_t>(k)];
    if (a.run == b.run && b.position == a.position + 1) lags[static_cast<std::size_t>(k)] = std::min(order, lags[static_cast<std::size_t>(k - 1)] + 1);
  }
  const int runs = std::max(pb.runs, 1);
  NoiseTable noise(static_cast<std::size_t>(runs));
  for (auto& per_run : noise)
    for (auto& c : per_run) c.phi = {{}}, c.sigma = {1.0};

  // Blocks within runs.
  std::vector<std::unique_ptr<RowBlock>> probes;  // double evaluation of raw residuals
  std::vector<std::pair<int, int>> spans;
  for (int k = 0; k < nrows;) {
    int e = k;
    while (e < nrows && e - k < opt.rows_per_block && pb.rows[static_cast<std::size_t>(e)].run == pb.rows[static_cast<std::size_t>(k)].run) ++e;
    spans.push_back({k, e});
    k = e;
  }
  auto raw_residuals = [&](const std::vector<double>& beta) {
    const robot::RobotModel<double> model = robot::Assemble(DescriptionFromBase(base, ref, beta.data()));
    std::vector<double> r(static_cast<std::size_t>(nrows * n));
    for (const auto& [a, b] : spans) {
      RowBlock blk(&base, &ref, &pb, &noise, &lags, 0, a, b, n);
      blk.Residuals(model, r.data() + a * n, false);
    }
    return r;
  };
  // Per run and channel series in row order (NaN across a gap, so that the AR fit skips it).
  auto split = [&](const std::vector<double>& r) {
    std::vector<std::array<std::vector<double>, 4>> s(static_cast<std::size_t>(runs));
    for (int k = 0; k < nrows; ++k) {
      const RobotRow& row = pb.rows[static_cast<std::size_t>(k)];
      for (int j = 0; j < n; ++j) {
        auto& v = s[static_cast<std::size_t>(row.run)][static_cast<std::size_t>(j)];
        if (k > 0 && lags[static_cast<std::size_t>(k)] == 0 && !v.empty() && order > 0) v.push_back(NAN);
        v.push_back(r[static_cast<std::size_t>(k * n + j)]);
      }
    }
    return s;
  };

  ceres::Solver::Summary summary;
  std::vector<double> beta = out.value;
  std::unique_ptr<ceres::Problem> problem;
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      // Noise of the first pass's residuals: per run and channel, AR(order) (or the rms alone).
      const auto s = split(raw_residuals(beta));
      for (int r = 0; r < runs; ++r)
        for (int j = 0; j < n; ++j) {
          const auto& v = s[static_cast<std::size_t>(r)][static_cast<std::size_t>(j)];
          double ss = 0;
          int cnt = 0;
          for (double x : v)
            if (std::isfinite(x)) ss += x * x, ++cnt;
          const double rms = cnt ? std::sqrt(ss / cnt) : 1.0;
          noise[static_cast<std::size_t>(r)][static_cast<std::size_t>(j)] = FitArNoise(v, order, rms > 0 ? rms : 1.0);
        }
    }
    ceres::Problem::Options po;
    problem = std::make_unique<ceres::Problem>(po);
    for (const auto& [a, b] : spans) {
      int ctx = 0;
      while (ctx < order && a - ctx > 0 && lags[static_cast<std::size_t>(a - ctx)] > 0) ++ctx;
      problem->AddResidualBlock(RowBlock::Create(new RowBlock(&base, &ref, &pb, &noise, &lags, ctx, a, b, n)), nullptr,
                                beta.data());
    }
    if (!constant.empty()) problem->SetManifold(beta.data(), new ceres::SubsetManifold(static_cast<int>(nb), constant));
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_QR;
    options.max_num_iterations = opt.max_iterations;
    options.num_threads = opt.threads;
    options.function_tolerance = 1e-12;
    options.parameter_tolerance = 1e-12;
    ceres::Solve(options, problem.get(), &summary);
    out.iterations += static_cast<int>(summary.iterations.size());
    if (!summary.IsSolutionUsable()) break;
  }
  out.usable = summary.IsSolutionUsable();
  out.value = beta;

  // Residuals at the solution.
  const std::vector<double> raw = raw_residuals(beta);
  out.raw = split(raw);
  out.noise = noise;
  out.rms_residual.assign(static_cast<std::size_t>(n), 0.0);
  for (int j = 0; j < n; ++j) {
    double ss = 0;
    for (int k = 0; k < nrows; ++k) ss += raw[static_cast<std::size_t>(k * n + j)] * raw[static_cast<std::size_t>(k * n + j)];
    out.rms_residual[static_cast<std::size_t>(j)] = std::sqrt(ss / nrows);
  }
  out.std.assign(nb, NAN);
  out.covariance = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(nb), static_cast<Eigen::Index>(nb));
  for (std::size_t i = 0; i < nb; ++i)
    if (out.held[i]) out.std[i] = 0;
  if (!out.usable) {
    out.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  }
  double cost = 0;
  std::vector<double> e;
  ceres::CRSMatrix crs;
  problem->Evaluate(ceres::Problem::EvaluateOptions(), &cost, &e, nullptr, &crs);
  out.whitened = split(e);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, nf);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int p = crs.rows[static_cast<std::size_t>(r)]; p < crs.rows[static_cast<std::size_t>(r + 1)]; ++p) {
      const int c = crs.cols[static_cast<std::size_t>(p)];
      // The Jacobian is in the tangent space when a subset is held (its columns are the free ones).
      const int fc = crs.num_cols == nf ? c : static_cast<int>(std::find(free.begin(), free.end(), c) - free.begin());
      if (fc < nf) J(r, fc) = crs.values[static_cast<std::size_t>(p)];
    }
  const Eigen::MatrixXd F = J.transpose() * J;
  // Scores per row and their lagged products within a run.
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(nrows, nf);
  for (int k = 0; k < nrows; ++k)
    for (int j = 0; j < n; ++j) S.row(k) += J.row(k * n + j) * e[static_cast<std::size_t>(k * n + j)];
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(nf, nf);
  for (int k = 0; k < nrows; ++k) {
    M += S.row(k).transpose() * S.row(k);
    for (int l = 1; l <= opt.hac_lags && k + l < nrows; ++l) {
      if (pb.rows[static_cast<std::size_t>(k + l)].run != pb.rows[static_cast<std::size_t>(k)].run) break;
      const double w = FlatTop(l, opt.hac_lags);
      if (w == 0) continue;
      const Eigen::MatrixXd c = S.row(k).transpose() * S.row(k + l);
      M += w * (c + c.transpose());
    }
  }
  const Eigen::VectorXd scale = F.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd Fs = scale.asDiagonal() * F * scale.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Fs);
  const double lmax = es.eigenvalues().maxCoeff(), lmin = es.eigenvalues().minCoeff();
  out.condition = lmin > 0 ? lmax / lmin : INFINITY;
  if (!(lmin > 1e-12 * lmax)) {
    out.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;  // singular information: std stays NaN
  }
  const Eigen::MatrixXd Fi = scale.asDiagonal() * es.eigenvectors() * es.eigenvalues().cwiseInverse().asDiagonal() *
                             es.eigenvectors().transpose() * scale.asDiagonal();
  const Eigen::MatrixXd C = Fi * M * Fi;
  for (int a = 0; a < nf; ++a) {
    for (int b = 0; b < nf; ++b) out.covariance(free[static_cast<std::size_t>(a)], free[static_cast<std::size_t>(b)]) = C(a, b);
    out.std[static_cast<std::size_t>(free[static_cast<std::size_t>(a)])] = C(a, a) > 0 ? std::sqrt(C(a, a)) : NAN;
  }
  out.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

RobotEquationErrorResult IdentifyRobotEquationError(const RobotEquationErrorRequest& rq) {
  if (rq.samples.empty()) throw std::invalid_argument("equation error: no samples");
  if (rq.samples_per_block < 1) throw std::invalid_argument("equation error: samples_per_block must be >= 1");
  RobotEquationErrorResult out;
  out.base = ComputeBaseParameters(rq.base);
  RobotRowProblem pb;
  for (std::size_t k = 0; k < rq.samples.size(); ++k) {
    const RobotSample& s = rq.samples[k];
    RobotInterval iv;
    iv.q = s.q;
    iv.u = s.u;
    iv.current_A = s.current_A;
    pb.intervals.push_back(iv);
    RobotRow row;
    row.accel = s.u_dot;
    row.intervals = {{static_cast<int>(k), 1.0}};
    row.position = static_cast<int>(k);
    pb.rows.push_back(row);
  }
  RobotRowOptions opt;
  opt.rows_per_block = rq.samples_per_block;
  opt.max_iterations = rq.max_iterations;
  opt.ar_order = rq.ar_order;
  opt.hac_lags = rq.hac_lags;
  const RobotRowResult r = EstimateRobotRows(out.base, rq.base.description, pb, opt);
  out.value = r.value;
  out.std = r.std;
  out.held = r.held;
  out.usable = r.usable;
  out.iterations = r.iterations;
  double ss = 0;
  for (double v : r.rms_residual) ss += v * v;
  out.rms_residual = std::sqrt(ss / static_cast<double>(std::max<std::size_t>(r.rms_residual.size(), 1)));
  return out;
}

}  // namespace wmrid::id
