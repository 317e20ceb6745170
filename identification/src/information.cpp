// The information of the estimators' problems at a solution: Fisher information (or the
// instrumental G = Z'J), the heteroscedasticity-and-autocorrelation-consistent meat of the
// sandwich covariance, and the marginal information of the shared parameters (internal.hpp).
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>
#include <utility>

#include "information_internal.hpp"

namespace wmrid::id::detail {

void EvaluateOrdered(ceres::Problem* problem, const std::vector<ceres::ResidualBlockId>& blocks, double* x, int threads,
                     std::vector<double>* residuals, ceres::CRSMatrix* jacobian) {
  EvaluateOrdered(problem, blocks, std::vector<double*>{x}, threads, residuals, jacobian);
}

void EvaluateOrdered(ceres::Problem* problem, const std::vector<ceres::ResidualBlockId>& blocks,
                     const std::vector<double*>& parameters, int threads, std::vector<double>* residuals,
                     ceres::CRSMatrix* jacobian) {
  if (EvaluateDirect(problem, blocks, parameters, threads, residuals, jacobian)) return;
  std::vector<ceres::ResidualBlockId> all, order(blocks);
  problem->GetResidualBlocks(&all);
  const std::set<ceres::ResidualBlockId> data(blocks.begin(), blocks.end());
  for (ceres::ResidualBlockId b : all)
    if (data.count(b) == 0) order.push_back(b);
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = parameters;
  eo.residual_blocks = order;
  eo.apply_loss_function = true;
  eo.num_threads = std::max(1, threads);
  double cost = 0;
  problem->Evaluate(eo, &cost, residuals, nullptr, jacobian);
}

void CrsRow(const ceres::CRSMatrix& J, int i, Eigen::VectorXd* row) {
  row->setZero();
  for (int q = J.rows[static_cast<std::size_t>(i)]; q < J.rows[static_cast<std::size_t>(i) + 1]; ++q)
    (*row)[J.cols[static_cast<std::size_t>(q)]] = J.values[static_cast<std::size_t>(q)];
}

Information ComputeInformation(ceres::Problem* problem, const std::vector<ceres::ResidualBlockId>& blocks,
                               const std::vector<BlockLayout>& layout, double* x, int n, int lags,
                               const ceres::CRSMatrix* instruments, int threads) {
  return ComputeInformation(problem, blocks, layout, std::vector<double*>{x}, n, lags, instruments, threads);
}

Information ComputeInformation(ceres::Problem* problem, const std::vector<ceres::ResidualBlockId>& blocks,
                               const std::vector<BlockLayout>& layout, const std::vector<double*>& parameters, int n,
                               int lags, const ceres::CRSMatrix* instruments, int threads) {
  std::vector<double> res;
  ceres::CRSMatrix J;
  EvaluateOrdered(problem, blocks, parameters, threads, &res, &J);
  return ComputeInformation(J, res, layout, n, lags, instruments);
}

Information Marginal(const Information& full, int n) {
  const auto N = full.fisher.rows();
  if (n >= N) return full;
  std::vector<int> keep;  // nuisance columns with information
  const double dmax = full.fisher.diagonal().tail(N - n).cwiseAbs().maxCoeff();
  for (int j = n; j < N; ++j)
    if (std::abs(full.fisher(j, j)) > 1e-12 * dmax && dmax > 0) keep.push_back(j);
  const int m = static_cast<int>(keep.size());
  Eigen::MatrixXd Gxd(n, m), Gdx(m, n), Gdd(m, m);
  for (int a = 0; a < m; ++a) {
    Gxd.col(a) = full.fisher.block(0, keep[static_cast<std::size_t>(a)], n, 1);
    Gdx.row(a) = full.fisher.block(keep[static_cast<std::size_t>(a)], 0, 1, n);
    for (int b = 0; b < m; ++b)
      Gdd(a, b) = full.fisher(keep[static_cast<std::size_t>(a)], keep[static_cast<std::size_t>(b)]);
  }
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n, N);
  L.leftCols(n).setIdentity();
  Information out;
  out.fisher = full.fisher.topLeftCorner(n, n);
  if (m > 0) {
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(Gdd);
    const Eigen::MatrixXd K = Gxd * lu.inverse();  // Gxd Gdd^-1, n x m
    out.fisher -= K * Gdx;
    for (int a = 0; a < m; ++a) L.col(keep[static_cast<std::size_t>(a)]) = -K.col(a);
  }
  out.meat = L * full.meat * L.transpose();
  out.swing_scores = full.swing_scores.size() ? Eigen::MatrixXd(L * full.swing_scores * L.transpose())
                                              : Eigen::MatrixXd::Zero(n, n);
  return out;
}

namespace {

ScoreSeriesMap MakeScoreSeries(const std::vector<BlockLayout>& layout, int n) {
  ScoreSeriesMap series;
  std::map<std::pair<int, int>, std::pair<int, int>> span;  // rows [first, last] per series
  for (const BlockLayout& bl : layout) {
    for (int group = 0; group < (bl.channels > 2 ? 2 : 1); ++group) {
      auto [it, fresh] = span.try_emplace({bl.run, group}, bl.a, bl.b - 1);
      it->second.first = std::min(it->second.first, bl.a);
      it->second.second = std::max(it->second.second, bl.b - 1);
    }
  }
  for (const auto& [key, rows] : span) series[key] = ScoreSeries{rows.first, Eigen::MatrixXd::Zero(n, rows.second - rows.first + 1)};
  return series;
}

// Pass 1: F (or G = Z'J) over the data rows, Z'Z over them, and the priors' J'J (the rows after
// the data blocks: their own instruments, no autocorrelation).
struct RowSums {
  Eigen::MatrixXd fisher, white, prior;
};
RowSums SumRows(const ceres::CRSMatrix& J, const ceres::CRSMatrix* instruments, const std::vector<BlockLayout>& layout,
                int n) {
  RowSums s{Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, n)};
  Eigen::VectorXd jrow(n), zrow(n);
  int offset = 0;
  for (const BlockLayout& bl : layout) {
    for (int i = offset; i < offset + (bl.b - bl.a) * bl.channels; ++i) {
      CrsRow(J, i, &jrow);
      if (instruments) CrsRow(*instruments, i, &zrow); else zrow = jrow;
      s.fisher.noalias() += zrow * jrow.transpose();
      s.white.noalias() += zrow * zrow.transpose();
    }
    offset += (bl.b - bl.a) * bl.channels;
  }
  for (int i = offset; i < J.num_rows; ++i) {
    CrsRow(J, i, &jrow);
    s.prior.noalias() += jrow * jrow.transpose();
  }
  return s;
}

// The kernel estimates of the scores' long-run covariance, per group. Wheels: flat top
// (trapezoid), which keeps the autocovariances of the stencils' moving average (2 s + 1 rows)
// whole, where Bartlett weights shrink them; a flat top is not positive semi-definite by
// construction, so the caller clips its eigenvalues. Swing: Bartlett. Its residual is the second
// difference of the quantization, whose long-run variance is zero, and a flat top then estimates
// the score's variance at round-off; Bartlett errs on the safe side (too large a sigma). The
// equation error's default replaces this swing part (swing_scores) by its model of the
// quantization (swing_covariance: quantization).
struct KernelSums {
  Eigen::MatrixXd swing, wheels;
};
KernelSums KernelCovariance(const ScoreSeriesMap& series, int lags, int n) {
  KernelSums out{Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, n)};
  for (const auto& [key, sr] : series) {
    const bool wheels = key.second == 0;
    Eigen::MatrixXd& T = wheels ? out.wheels : out.swing;
    const Eigen::MatrixXd& g = sr.g;
    const auto cols = g.cols();
    T.noalias() += g * g.transpose();
    for (int l = 1; l <= lags && l < cols; ++l) {
      const double frac = static_cast<double>(l) / (lags + 1);
      const double w = wheels ? std::min(1.0, 2.0 * (1.0 - frac)) : 1.0 - frac;
      const Eigen::MatrixXd C = g.rightCols(cols - l) * g.leftCols(cols - l).transpose();  // sum_k g_k g_{k-l}'
      T.noalias() += w * (C + C.transpose());
    }
  }
  return out;
}

}  // namespace

Information ComputeInformation(const ceres::CRSMatrix& J, const std::vector<double>& res,
                               const std::vector<BlockLayout>& layout, int n, int lags,
                               const ceres::CRSMatrix* instruments) {
  if (instruments && instruments->num_rows != J.num_rows)
    throw std::logic_error("ComputeInformation: the instruments do not have the rows of the problem");
  ScoreSeriesMap series = MakeScoreSeries(layout, n);
  const RowSums sums = SumRows(J, instruments, layout, n);
  Information info;
  info.fisher = sums.fisher;
  info.fisher += sums.prior;
  if (!instruments) info.fisher = (info.fisher + info.fisher.transpose()) / 2;  // J'J, symmetric to round-off
  info.swing_scores = Eigen::MatrixXd::Zero(n, n);
  if (lags <= 0) {
    info.meat = sums.white + sums.prior;
    return info;
  }
  const ModelledClusters modelled = JackknifeScores(J, instruments, res, layout, info.fisher, n, lags, &series);
  KernelSums kernel = KernelCovariance(series, lags, n);
  info.swing_scores = kernel.swing + modelled.swing;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(kernel.wheels);
  kernel.swing += es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).asDiagonal() * es.eigenvectors().transpose();
  info.meat = kernel.swing + modelled.all + sums.prior;
  return info;
}

}  // namespace wmrid::id::detail
