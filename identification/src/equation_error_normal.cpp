// The equation error's residual blocks evaluated directly, chunk by chunk on the solver's threads
// (detail::EvaluateDirect, behind detail::EvaluateOrdered), and its least squares by the normal
// equations accumulated per chunk (ee::SolveNormalEquations): the problem has few columns and very
// many rows, so J'J and J'r of each residual block are formed where the block is evaluated and
// only those small sums are kept and added up, in the blocks' order (the result does not depend on
// the number of threads or their timing).
#include <ceres/cost_function.h>
#include <ceres/crs_matrix.h>
#include <ceres/problem.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <thread>

#include "equation_error_internal.hpp"

namespace wmrid::id {
namespace detail {
namespace {

// One residual block as evaluated directly: its cost function, its parameter blocks, the first
// Jacobian column of each, its first row.
struct DirectBlock {
  const ceres::CostFunction* cost = nullptr;
  std::vector<double*> params;
  std::vector<int> column;  // first column of each parameter block
  int row = 0, rows = 0, width = 0;
};

struct DirectProblem {
  std::vector<DirectBlock> blocks;
  int rows = 0, cols = 0;
};

// The residual blocks in the order EvaluateOrdered gives them (the data blocks, then every other
// block of the problem) with the columns of `parameters`; false where Ceres must evaluate: a loss
// function (its correction of residuals and Jacobian), a manifold or a constant block (columns in
// a tangent space or none), a block on a parameter block not in `parameters`.
bool Prepare(ceres::Problem* problem, const std::vector<ceres::ResidualBlockId>& blocks,
             const std::vector<double*>& parameters, DirectProblem* out) {
  std::vector<ceres::ResidualBlockId> all, order(blocks);
  problem->GetResidualBlocks(&all);
  const std::set<ceres::ResidualBlockId> data(blocks.begin(), blocks.end());
  for (ceres::ResidualBlockId b : all)
    if (data.count(b) == 0) order.push_back(b);
  std::vector<std::pair<const double*, int>> columns;  // parameter block, first column
  int cols = 0;
  for (double* p : parameters) {
    if (problem->HasManifold(p) || problem->IsParameterBlockConstant(p)) return false;
    columns.emplace_back(p, cols);
    cols += problem->ParameterBlockSize(p);
  }
  out->blocks.clear();
  out->blocks.reserve(order.size());
  int rows = 0;
  for (ceres::ResidualBlockId id : order) {
    if (problem->GetLossFunctionForResidualBlock(id) != nullptr) return false;
    DirectBlock b;
    b.cost = problem->GetCostFunctionForResidualBlock(id);
    problem->GetParameterBlocksForResidualBlock(id, &b.params);
    for (double* p : b.params) {
      const auto it = std::find_if(columns.begin(), columns.end(), [p](const auto& c) { return c.first == p; });
      if (it == columns.end()) return false;
      b.column.push_back(it->second);
      b.width += problem->ParameterBlockSize(p);
    }
    b.row = rows;
    b.rows = b.cost->num_residuals();
    rows += b.rows;
    out->blocks.push_back(std::move(b));
  }
  out->rows = rows;
  out->cols = cols;
  return true;
}

// Scratch of one worker: a block's residuals and its Jacobian, one row-major matrix per parameter
// block.
struct Scratch {
  std::vector<double> r;
  std::vector<std::vector<double>> jac;
  std::vector<double*> jac_ptr;
};

bool EvaluateBlock(const DirectBlock& b, bool with_jacobian, Scratch* s) {
  s->r.resize(static_cast<std::size_t>(b.rows));
  const std::vector<int32_t>& sizes = b.cost->parameter_block_sizes();
  s->jac.resize(sizes.size());
  s->jac_ptr.resize(sizes.size());
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    s->jac[k].resize(static_cast<std::size_t>(b.rows) * static_cast<std::size_t>(sizes[k]));
    s->jac_ptr[k] = s->jac[k].data();
  }
  if (!b.cost->Evaluate(b.params.data(), s->r.data(), with_jacobian ? s->jac_ptr.data() : nullptr)) return false;
  for (double v : s->r)
    if (!std::isfinite(v)) return false;
  return true;
}

// fn(block, scratch) for every block on up to `threads` threads; false if any returned false.
template <typename Fn>
bool ForEachBlock(const DirectProblem& dp, int threads, const Fn& fn) {
  const std::size_t count = dp.blocks.size();
  const std::size_t workers = std::min<std::size_t>(static_cast<std::size_t>(std::max(1, threads)), count);
  std::atomic<bool> ok{true};
  auto work = [&](std::size_t w, std::size_t step) {
    Scratch s;
    for (std::size_t j = w; j < count && ok.load(std::memory_order_relaxed); j += step)
      if (!fn(j, &s)) ok = false;
  };
  if (workers <= 1) {
    work(0, 1);
    return ok;
  }
  std::vector<std::thread> pool;
  for (std::size_t w = 1; w < workers; ++w) pool.emplace_back(work, w, workers);
  work(0, workers);
  for (auto& t : pool) t.join();
  return ok;
}

}  // namespace

bool EvaluateDirect(ceres::Problem* problem, const std::vector<ceres::ResidualBlockId>& blocks,
                    const std::vector<double*>& parameters, int threads, std::vector<double>* residuals,
                    ceres::CRSMatrix* jacobian) {
  DirectProblem dp;
  if (!Prepare(problem, blocks, parameters, &dp)) return false;
  std::vector<double> res(static_cast<std::size_t>(dp.rows));
  ceres::CRSMatrix J;
  if (jacobian) {
    J.num_rows = dp.rows;
    J.num_cols = dp.cols;
    J.rows.assign(static_cast<std::size_t>(dp.rows) + 1, 0);
    std::size_t nnz = 0;
    for (const DirectBlock& b : dp.blocks)
      for (int i = 0; i < b.rows; ++i) {
        J.rows[static_cast<std::size_t>(b.row + i)] = static_cast<int>(nnz);
        nnz += static_cast<std::size_t>(b.width);
      }
    J.rows[static_cast<std::size_t>(dp.rows)] = static_cast<int>(nnz);
    J.cols.resize(nnz);
    J.values.resize(nnz);
  }
  const bool ok = ForEachBlock(dp, threads, [&](std::size_t j, Scratch* s) {
    const DirectBlock& b = dp.blocks[j];
    if (!EvaluateBlock(b, jacobian != nullptr, s)) return false;
    std::copy(s->r.begin(), s->r.end(), res.begin() + b.row);
    if (!jacobian) return true;
    const std::vector<int32_t>& sizes = b.cost->parameter_block_sizes();
    for (int i = 0; i < b.rows; ++i) {
      auto q = static_cast<std::size_t>(J.rows[static_cast<std::size_t>(b.row + i)]);
      for (std::size_t k = 0; k < sizes.size(); ++k)
        for (int c = 0; c < sizes[k]; ++c, ++q) {
          J.cols[q] = b.column[k] + c;
          J.values[q] = s->jac[k][static_cast<std::size_t>(i * sizes[k] + c)];
        }
    }
    return true;
  });
  // A block that fails (or leaves the finite numbers) is left to Ceres, whose Evaluate reports it.
  if (!ok) return false;
  if (residuals) *residuals = std::move(res);
  if (jacobian) *jacobian = std::move(J);
  return true;
}

}  // namespace detail

namespace ee {
namespace {

// Cost 1/2 r'r, J'J and J'r over all residual blocks at the current parameter values: each block's
// sums where it is evaluated, added in the blocks' order.
struct NormalSums {
  double cost = 0;
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
};

bool Accumulate(const detail::DirectProblem& dp, int threads, NormalSums* out) {
  struct Part {
    double cost = 0;
    Eigen::MatrixXd H;
    Eigen::VectorXd g;
  };
  std::vector<Part> parts(dp.blocks.size());
  const bool ok = detail::ForEachBlock(dp, threads, [&](std::size_t j, detail::Scratch* s) {
    const detail::DirectBlock& b = dp.blocks[j];
    if (!detail::EvaluateBlock(b, true, s)) return false;
    const std::vector<int32_t>& sizes = b.cost->parameter_block_sizes();
    Eigen::MatrixXd Jb(b.rows, b.width);
    for (int i = 0, c0 = 0; i < static_cast<int>(sizes.size()); c0 += sizes[static_cast<std::size_t>(i)], ++i)
      Jb.middleCols(c0, sizes[static_cast<std::size_t>(i)]) =
          Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
              s->jac[static_cast<std::size_t>(i)].data(), b.rows, sizes[static_cast<std::size_t>(i)]);
    const Eigen::Map<const Eigen::VectorXd> r(s->r.data(), b.rows);
    Part& p = parts[j];
    p.cost = 0.5 * r.squaredNorm();
    p.H = Jb.transpose() * Jb;
    p.g = Jb.transpose() * r;
    for (double v : p.g)
      if (!std::isfinite(v)) return false;
    return true;
  });
  if (!ok) return false;
  out->cost = 0;
  out->H = Eigen::MatrixXd::Zero(dp.cols, dp.cols);
  out->g = Eigen::VectorXd::Zero(dp.cols);
  std::vector<int> col;
  for (std::size_t j = 0; j < dp.blocks.size(); ++j) {
    const detail::DirectBlock& b = dp.blocks[j];
    const std::vector<int32_t>& sizes = b.cost->parameter_block_sizes();
    col.clear();
    for (std::size_t k = 0; k < sizes.size(); ++k)
      for (int c = 0; c < sizes[k]; ++c) col.push_back(b.column[k] + c);
    const Part& p = parts[j];
    out->cost += p.cost;
    for (int u = 0; u < b.width; ++u) {
      out->g[col[static_cast<std::size_t>(u)]] += p.g[u];
      for (int v = 0; v < b.width; ++v) out->H(col[static_cast<std::size_t>(u)], col[static_cast<std::size_t>(v)]) += p.H(u, v);
    }
  }
  return std::isfinite(out->cost);
}

}  // namespace

bool NormalEquationsApply(const Built& b) {
  detail::DirectProblem dp;
  return detail::Prepare(b.problem.get(), b.data_blocks, b.parameters, &dp);
}

// Levenberg-Marquardt on the accumulated normal equations, with Ceres's trust-region rules
// (diagonal D = diag(J'J) clipped to [1e-6, 1e32], (J'J + D / radius) dx = -J'r, radius from 1e4,
// steps accepted above a ratio of 1e-3 of the model's decrease) and its stopping tests (function,
// gradient and parameter tolerances of the config); bounds of the problem by projection.
ceres::Solver::Summary SolveNormalEquations(const Built& built, const IdentifyConfig& config) {
  ceres::Solver::Summary s;
  s.linear_solver_type_given = s.linear_solver_type_used = ceres::DENSE_NORMAL_CHOLESKY;
  s.minimizer_type = ceres::TRUST_REGION;
  s.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  s.termination_type = ceres::FAILURE;
  detail::DirectProblem dp;
  if (!detail::Prepare(built.problem.get(), built.data_blocks, built.parameters, &dp)) {
    s.message = "the normal equations need residual blocks without loss functions";
    return s;
  }
  ceres::Problem* problem = built.problem.get();
  const int N = dp.cols;
  s.num_residuals = dp.rows;
  s.num_residual_blocks = static_cast<int>(dp.blocks.size());
  s.num_parameters = s.num_effective_parameters = N;
  s.num_parameter_blocks = static_cast<int>(built.parameters.size());
  std::vector<double*> value(static_cast<std::size_t>(N));
  Eigen::VectorXd lo(N), hi(N), x(N);
  for (int k = 0, c = 0; k < static_cast<int>(built.parameters.size()); ++k) {
    double* p = built.parameters[static_cast<std::size_t>(k)];
    for (int i = 0; i < problem->ParameterBlockSize(p); ++i, ++c) {
      value[static_cast<std::size_t>(c)] = p + i;
      lo[c] = problem->GetParameterLowerBound(p, i);
      hi[c] = problem->GetParameterUpperBound(p, i);
      x[c] = p[i];
    }
  }
  auto store = [&](const Eigen::VectorXd& v) {
    for (int c = 0; c < N; ++c) *value[static_cast<std::size_t>(c)] = v[c];
  };
  auto project = [&](const Eigen::VectorXd& v) { return Eigen::VectorXd(v.cwiseMax(lo).cwiseMin(hi)); };
  const int threads = config.solver.threads;
  NormalSums at;
  if (!Accumulate(dp, threads, &at)) {
    s.message = "the residuals or their Jacobian are not finite at the start";
    return s;
  }
  s.initial_cost = s.final_cost = at.cost;
  s.iterations.emplace_back();
  double radius = 1e4, decrease = 2;
  s.termination_type = ceres::NO_CONVERGENCE;
  s.message = "maximum number of iterations reached";
  for (int it = 0; it < config.solver.max_iterations; ++it) {
    if ((x - project(x - at.g)).lpNorm<Eigen::Infinity>() <= config.solver.gradient_tolerance) {
      s.termination_type = ceres::CONVERGENCE;
      s.message = "gradient tolerance reached";
      break;
    }
    const Eigen::VectorXd D = at.H.diagonal().cwiseMax(1e-6).cwiseMin(1e32);
    Eigen::MatrixXd A = at.H;
    A.diagonal() += D / radius;
    const Eigen::VectorXd dx = A.ldlt().solve(-at.g);
    const Eigen::VectorXd xn = project(dx.allFinite() ? Eigen::VectorXd(x + dx) : x);
    const Eigen::VectorXd step = xn - x;
    s.iterations.emplace_back();
    if (step.norm() <= config.solver.parameter_tolerance * (x.norm() + config.solver.parameter_tolerance)) {
      s.termination_type = ceres::CONVERGENCE;
      s.message = "parameter tolerance reached";
      break;
    }
    const double model_decrease = -(at.g.dot(step) + 0.5 * step.dot(at.H * step));
    store(xn);
    NormalSums next;
    const bool finite = Accumulate(dp, threads, &next);
    const double rho = finite && model_decrease > 0 ? (at.cost - next.cost) / model_decrease : -1;
    if (rho > 1e-3) {
      const bool small = at.cost - next.cost <= config.solver.function_tolerance * at.cost;
      x = xn;
      at = std::move(next);
      radius /= std::max(1.0 / 3.0, 1.0 - std::pow(2 * rho - 1, 3));
      decrease = 2;
      s.iterations.back().step_is_successful = true;
      if (small) {
        s.termination_type = ceres::CONVERGENCE;
        s.message = "function tolerance reached";
        break;
      }
      continue;
    }
    store(x);
    if (finite && std::abs(at.cost - next.cost) <= config.solver.function_tolerance * at.cost) {
      s.termination_type = ceres::CONVERGENCE;
      s.message = "function tolerance reached";
      break;
    }
    radius /= decrease;
    decrease *= 2;
    if (radius < 1e-32) {
      s.termination_type = ceres::CONVERGENCE;
      s.message = "minimum trust region radius reached";
      break;
    }
  }
  store(x);
  s.final_cost = at.cost;
  s.fixed_cost = 0;
  return s;
}

}  // namespace ee
}  // namespace wmrid::id
