#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <set>
#include <stdexcept>
#include <sstream>

#include <ceres/covariance.h>
#include <ceres/normal_prior.h>

#include "internal.hpp"

namespace wmrid::id::detail {

// Ceres's own parser (case-insensitive, its names): the config reader allows only the listed ones.
ceres::LinearSolverType ParseLinearSolver(const std::string& name) {
  ceres::LinearSolverType type;
  if (!ceres::StringToLinearSolverType(name, &type)) throw std::invalid_argument("unknown linear solver '" + name + "'");
  return type;
}

std::string LinearSolverName(ceres::LinearSolverType t) { return ceres::LinearSolverTypeToString(t); }

ceres::Solver::Options SolverOptions(const SolverConfig& c, ceres::LinearSolverType linear_solver) {
  ceres::Solver::Options o;
  o.linear_solver_type = linear_solver;
  o.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  o.max_num_iterations = c.max_iterations;
  o.num_threads = c.threads;
  o.function_tolerance = c.function_tolerance;
  o.gradient_tolerance = c.gradient_tolerance;
  o.parameter_tolerance = c.parameter_tolerance;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  // With bounds, the trust-region minimizer runs a projected line search along every step; with
  // cubic interpolation (the default) its first trial evaluates the gradient, i.e. a whole Jacobian
  // that the accepted step then evaluates again. Bisection needs only costs.
  o.line_search_interpolation_type = ceres::BISECTION;
  return o;
}

bool PutLoadMassOnItsBound(const ParamTable& table, std::vector<double>* x, ceres::Problem* problem, std::string* note) {
  int jm = -1;
  for (int j = 0; j < table.num_estimated(); ++j)
    if (table.entries()[static_cast<std::size_t>(table.estimated()[static_cast<std::size_t>(j)])].name == "load.mass_kg") jm = j;
  if (jm < 0) return false;
  const RobotParams<double> p = table.Make<double>(x->data(), true);
  const double F = LoadFirstMoment(p), J = LoadSwingInertia(p);
  const double m_min = F * F / J * (1 + 1e-6);
  if (!(p.load.mass_kg < m_min)) return false;
  std::ostringstream os;
  os << "load.mass_kg is at its physical bound F^2 / J = " << m_min << " kg (the held swing inertia J = " << J
     << " kg m^2 allows no lighter load of first moment F = " << F << " kg m); its std is that of the unconstrained fit";
  *note = os.str();
  (*x)[static_cast<std::size_t>(jm)] = m_min * (1 + 1e-6);
  problem->SetParameterLowerBound(x->data(), jm, m_min);
  return true;
}

void AddBoundsAndPriors(const ParamTable& table, double* x, ceres::Problem* problem) {
  const int n = table.num_estimated();
  std::vector<int> prior_rows;
  for (int j = 0; j < n; ++j) {
    const auto& e = table.entries()[static_cast<std::size_t>(table.estimated()[static_cast<std::size_t>(j)])];
    if (std::isfinite(e.domain.lower)) problem->SetParameterLowerBound(x, j, e.domain.lower);
    if (std::isfinite(e.domain.upper)) problem->SetParameterUpperBound(x, j, e.domain.upper);
    if (e.status == ParamStatus::kPrior) prior_rows.push_back(j);
  }
  if (prior_rows.empty()) return;
  ceres::Matrix A = ceres::Matrix::Zero(static_cast<int>(prior_rows.size()), n);
  ceres::Vector b = ceres::Vector::Zero(n);
  for (int j = 0; j < n; ++j) b[j] = x[j];
  for (std::size_t i = 0; i < prior_rows.size(); ++i) {
    const int j = prior_rows[i];
    const auto& e = table.entries()[static_cast<std::size_t>(table.estimated()[static_cast<std::size_t>(j)])];
    A(static_cast<int>(i), j) = 1.0 / e.prior_std;
    b[j] = e.prior_mean;
  }
  problem->AddResidualBlock(new ceres::NormalPrior(A, b), nullptr, x);
}

namespace {


std::string Direction(const Eigen::VectorXd& v, const std::vector<std::string>& names, double rel_std) {
  std::ostringstream os;
  os.precision(2);
  for (int j = 0; j < v.size(); ++j) {
    if (std::abs(v[j]) < 0.1) continue;
    os << (v[j] >= 0 ? " +" : " -") << std::fixed << std::abs(v[j]) << " " << names[static_cast<std::size_t>(j)];
  }
  std::ostringstream out;
  out << "relative std ";
  if (std::isfinite(rel_std) && rel_std < 1e6) out << std::scientific << std::setprecision(2) << rel_std;
  else out << "unbounded";
  out << " along" << os.str() << " (scaled by the parameter values)";
  return out.str();
}

}  // namespace

Eigen::VectorXd MarginalRelativeStd(const Eigen::MatrixXd& fisher, const double* x, const ParamTable& table) {
  const int n = table.num_estimated();
  Eigen::VectorXd scale(n);
  for (int j = 0; j < n; ++j) {
    const auto& e = table.entries()[static_cast<std::size_t>(table.estimated()[static_cast<std::size_t>(j)])];
    double s = std::max(std::abs(x[j]), std::abs(e.reference));
    scale[j] = s > 1e-9 ? s : 1.0;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(scale.asDiagonal() * fisher * scale.asDiagonal());
  const Eigen::VectorXd lam = es.eigenvalues();
  const double lmax = lam.maxCoeff();
  Eigen::VectorXd rel = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < n; ++k) {
    const Eigen::VectorXd v2 = es.eigenvectors().col(k).cwiseAbs2();
    if (lam[k] > lmax * 1e-13 && lam[k] > 0) {
      rel += v2 / lam[k];
    } else {
      for (int j = 0; j < n; ++j)
        if (v2[j] > 1e-6) rel[j] = INFINITY;
    }
  }
  return rel.cwiseSqrt();
}

std::vector<std::string> Unidentifiable(const Information& info, const double* x, const ParamTable& table,
                                        double max_relative_std, std::vector<std::string>* directions,
                                        Eigen::VectorXd* singular_values) {
  const int n = table.num_estimated();
  const Eigen::MatrixXd& F = info.fisher;
  Eigen::VectorXd scale(n);
  std::vector<std::string> names;
  for (int j = 0; j < n; ++j) {
    const auto& e = table.entries()[static_cast<std::size_t>(table.estimated()[static_cast<std::size_t>(j)])];
    double s = std::max(std::abs(x[j]), std::abs(e.reference));
    if (!(s > 1e-9)) s = 1.0;
    scale[j] = s;
    names.push_back(e.name);
  }
  const Eigen::MatrixXd Fs = scale.asDiagonal() * F * scale.asDiagonal();
  const Eigen::MatrixXd Ms = scale.asDiagonal() * info.meat * scale.asDiagonal();
  std::vector<int> alive(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) alive[static_cast<std::size_t>(j)] = j;
  std::vector<std::string> fix;
  bool first = true;
  while (!alive.empty()) {
    const int m = static_cast<int>(alive.size());
    Eigen::MatrixXd G(m, m);
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j) G(i, j) = Fs(alive[static_cast<std::size_t>(i)], alive[static_cast<std::size_t>(j)]);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(G);
    const Eigen::VectorXd lam = es.eigenvalues().cwiseMax(0.0);
    if (first) {
      *singular_values = lam.cwiseSqrt().reverse();
      first = false;
    }
    const double lmax = lam.maxCoeff();
    bool singular = false;
    for (int k = 0; k < m; ++k) singular = singular || !(lam[k] > lmax * 1e-13) || !(lam[k] > 0);
    // Marginal relative std: the sandwich G^-1 M G^-1 (M: the meat, the score covariance with the
    // residuals' autocorrelation); eigenvalues of G at round-off level count as zero.
    Eigen::VectorXd rel = Eigen::VectorXd::Constant(m, INFINITY);
    Eigen::MatrixXd Ginv = Eigen::MatrixXd::Zero(m, m);
    if (!singular) {
      Ginv = es.eigenvectors() * lam.cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
      Eigen::MatrixXd Ma(m, m);
      for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) Ma(i, j) = Ms(alive[static_cast<std::size_t>(i)], alive[static_cast<std::size_t>(j)]);
      rel = (Ginv * Ma * Ginv).diagonal().cwiseMax(0.0).cwiseSqrt();
    }
    const double worst = rel.maxCoeff();
    if (!singular && worst <= max_relative_std) break;
    // The weakest direction (of G when singular, else the largest of the sandwich) and the
    // parameter that dominates it.
    Eigen::VectorXd v = es.eigenvectors().col(0);
    double dir_std = INFINITY;
    if (!singular) {
      Eigen::MatrixXd Ma(m, m);
      for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) Ma(i, j) = Ms(alive[static_cast<std::size_t>(i)], alive[static_cast<std::size_t>(j)]);
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> cs(Ginv * Ma * Ginv);
      v = cs.eigenvectors().col(m - 1);
      dir_std = std::sqrt(std::max(cs.eigenvalues()[m - 1], 0.0));
    }
    int jmax = 0;
    v.cwiseAbs().maxCoeff(&jmax);
    std::vector<std::string> sub;
    for (int a : alive) sub.push_back(names[static_cast<std::size_t>(a)]);
    directions->push_back(Direction(v, sub, dir_std));
    fix.push_back(sub[static_cast<std::size_t>(jmax)]);
    alive.erase(alive.begin() + jmax);
  }
  return fix;
}

bool InverseFisher(const Eigen::MatrixXd& fisher, Eigen::MatrixXd* inverse) {
  const auto n = fisher.rows();
  if (n == 0 || fisher.cols() != n || !fisher.allFinite()) return false;
  const Eigen::VectorXd d = fisher.diagonal();
  if (!(d.minCoeff() > 0)) return false;
  const Eigen::VectorXd s = d.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd scaled = s.asDiagonal() * ((fisher + fisher.transpose()) / 2) * s.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(scaled);
  if (es.info() != Eigen::Success) return false;
  const Eigen::VectorXd lam = es.eigenvalues();
  // ceres::Covariance's default test: J is rank deficient below a reciprocal condition number
  // of 1e-14 of J'J.
  if (!(lam.minCoeff() > 1e-14 * lam.maxCoeff())) return false;
  const Eigen::MatrixXd& V = es.eigenvectors();
  *inverse = s.asDiagonal() * (V * lam.cwiseInverse().asDiagonal() * V.transpose()) * s.asDiagonal();
  return inverse->allFinite();
}

bool ParameterCovariance(ceres::Problem* problem, const double* x, int n, int threads, Eigen::MatrixXd* cov) {
  ceres::Covariance::Options o;
  o.algorithm_type = ceres::SPARSE_QR;
  o.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  o.num_threads = threads;
  ceres::Covariance c(o);
  std::vector<std::pair<const double*, const double*>> blocks = {{x, x}};
  if (!c.Compute(blocks, problem)) return false;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> m(n, n);
  if (!c.GetCovarianceBlock(x, x, m.data())) return false;
  *cov = m;
  return cov->allFinite();
}

void EvaluateOrdered(ceres::Problem* problem, const std::vector<ceres::ResidualBlockId>& blocks, double* x, int threads,
                     std::vector<double>* residuals, ceres::CRSMatrix* jacobian) {
  EvaluateOrdered(problem, blocks, std::vector<double*>{x}, threads, residuals, jacobian);
}

void EvaluateOrdered(ceres::Problem* problem, const std::vector<ceres::ResidualBlockId>& blocks,
                     const std::vector<double*>& parameters, int threads, std::vector<double>* residuals,
                     ceres::CRSMatrix* jacobian) {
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

Information ComputeInformation(const ceres::CRSMatrix& J, const std::vector<double>& res,
                               const std::vector<BlockLayout>& layout, int n, int lags,
                               const ceres::CRSMatrix* instruments) {
  if (instruments && instruments->num_rows != J.num_rows)
    throw std::logic_error("ComputeInformation: the instruments do not have the rows of the problem");
  Information info;
  info.fisher = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd white = Eigen::MatrixXd::Zero(n, n), prior = Eigen::MatrixXd::Zero(n, n);
  // Score terms g_k = z_k r_k of one run by row k (z: the instrument row, J's own without
  // instruments), in two series: the wheels, the sum over both wheel channels of the row (the
  // channels of one row share the floor disturbance through the coupled mass matrix, so their
  // cross-covariances count as much as the autocovariances), and the swing. Each series is a dense
  // n x (rows of the run) matrix, a row without residual a zero column, so each lag's sum of
  // products is one matrix product.
  struct Series {
    int first = 0;
    Eigen::MatrixXd g;
  };
  std::map<std::pair<int, int>, Series> series;
  {
    std::map<std::pair<int, int>, std::pair<int, int>> span;  // rows [first, last] per series
    for (const BlockLayout& bl : layout) {
      for (int group = 0; group < (bl.channels > 2 ? 2 : 1); ++group) {
        auto [it, fresh] = span.try_emplace({bl.run, group}, bl.a, bl.b - 1);
        it->second.first = std::min(it->second.first, bl.a);
        it->second.second = std::max(it->second.second, bl.b - 1);
      }
    }
    for (const auto& [key, rows] : span)
      series[key] = Series{rows.first, Eigen::MatrixXd::Zero(n, rows.second - rows.first + 1)};
  }
  // Pass 1: F (or G = Z'J) over the data rows, Z'Z, and the priors' J'J.
  Eigen::VectorXd jrow(n), zrow(n);
  int offset = 0;
  for (const BlockLayout& bl : layout) {
    for (int i = offset; i < offset + (bl.b - bl.a) * bl.channels; ++i) {
      CrsRow(J, i, &jrow);
      if (instruments) CrsRow(*instruments, i, &zrow); else zrow = jrow;
      info.fisher.noalias() += zrow * jrow.transpose();
      white.noalias() += zrow * zrow.transpose();
    }
    offset += (bl.b - bl.a) * bl.channels;
  }
  // The remaining rows are the priors': their own instruments, no autocorrelation.
  for (int i = offset; i < J.num_rows; ++i) {
    CrsRow(J, i, &jrow);
    prior.noalias() += jrow * jrow.transpose();
  }
  info.fisher += prior;
  if (!instruments) info.fisher = (info.fisher + info.fisher.transpose()) / 2;  // J'J, symmetric to round-off
  info.swing_scores = Eigen::MatrixXd::Zero(n, n);
  if (lags <= 0) {
    info.meat = white + prior;
    return info;
  }
  // Pass 2: the scores. The residuals at the estimate are shorter than the errors: r = (I - P) e,
  // P = J G^-1 Z' (G = F and Z = J without instruments), the estimate having fitted part of the
  // errors, most where few rows determine a parameter (the yaw inertia by the turns). Per cluster
  // of rows, r_c = (I - P_cc)^-1 r_c undoes it (the cluster jackknife, CR3: MacKinnon and White
  // 1985, Bell and McCaffrey 2002); P_cc = A B' with A = J_c G^-1, B = Z_c, inverted by Woodbury in
  // n x n: r + A (I - B'A)^-1 B'r. Measured over 50 seeds (bench --seeds 50), sigma / spread of the
  // wheel-driven parameters 0.79-0.85 without it (coverage 84-92 %), 0.86-0.94 with it (88-96 %).
  // A cluster is consecutive residual blocks of one run spanning at least two kernel widths, so a
  // row's leverage on the neighbours its kernel reaches stays mostly inside its cluster (much
  // longer clusters fail: one whole swing release alone determines the load's swing). Where one
  // cluster alone determines a direction (B'A has an eigenvalue near 1: a single short turn for the
  // yaw inertia), its residuals carry no evidence of the noise along it, and its plain scores would
  // make the sandwich's sigma vanish (test: ComputeInformation.OneClusterAloneKeepsTheNoiseModel):
  // a cluster with leverage above kMaxLeverage contributes the noise model's Z_c'Z_c (the whitened
  // residuals' unit variance) instead of scores.
  constexpr double kMaxLeverage = 0.9;
  Eigen::MatrixXd modelled = Eigen::MatrixXd::Zero(n, n), modelled_swing = Eigen::MatrixXd::Zero(n, n);
  const int min_rows = 2 * (2 * lags + 1);
  std::vector<std::pair<std::size_t, std::size_t>> clusters;  // [first, last) of layout
  for (std::size_t q = 0; q < layout.size();) {
    std::size_t e = q;
    int rows = 0;
    while (e < layout.size() && layout[e].run == layout[q].run && (e == q || rows < min_rows)) {
      rows += layout[e].b - layout[e].a;
      ++e;
    }
    clusters.emplace_back(q, e);
    q = e;
  }
  const Eigen::FullPivLU<Eigen::MatrixXd> glu(info.fisher);
  const bool adjust = glu.isInvertible();
  const Eigen::MatrixXd Gi = adjust ? Eigen::MatrixXd(glu.inverse()) : Eigen::MatrixXd();
  offset = 0;
  for (const auto& [first, last] : clusters) {
    int m = 0;
    for (std::size_t q = first; q < last; ++q) m += (layout[q].b - layout[q].a) * layout[q].channels;
    Eigen::MatrixXd Jb(m, n), Zb(m, n);
    Eigen::VectorXd rb(m);
    for (int q = 0; q < m; ++q) {
      CrsRow(J, offset + q, &jrow);
      if (instruments) CrsRow(*instruments, offset + q, &zrow); else zrow = jrow;
      Jb.row(q) = jrow.transpose();
      Zb.row(q) = zrow.transpose();
      rb[q] = res[static_cast<std::size_t>(offset + q)];
    }
    if (adjust) {
      const Eigen::MatrixXd A = Jb * Gi;
      const Eigen::MatrixXd X = Zb.transpose() * A;  // B'A: the cluster's leverage, n x n
      const Eigen::VectorXcd lev = X.eigenvalues();
      if (!(lev.cwiseAbs().maxCoeff() < kMaxLeverage)) {
        modelled.noalias() += Zb.transpose() * Zb;
        int q = 0;
        for (std::size_t t = first; t < last; ++t)
          for (int k = layout[t].a; k < layout[t].b; ++k)
            for (int ch = 0; ch < layout[t].channels; ++ch, ++q)
              if (ch == 2) modelled_swing.noalias() += Zb.row(q).transpose() * Zb.row(q);
        offset += m;
        continue;
      }
      rb += A * (Eigen::MatrixXd::Identity(n, n) - X).partialPivLu().solve(Zb.transpose() * rb);
    }
    int q = 0;
    for (std::size_t t = first; t < last; ++t) {
      const BlockLayout& bl = layout[t];
      for (int k = bl.a; k < bl.b; ++k) {
        for (int ch = 0; ch < bl.channels; ++ch, ++q) {
          if (res[static_cast<std::size_t>(offset + q)] == 0) continue;
          Series& sr = series[{bl.run, ch < 2 ? 0 : 1}];
          sr.g.col(k - sr.first) += Zb.row(q).transpose() * rb[q];
        }
      }
    }
    offset += m;
  }
  // Kernels. Wheels: flat top (trapezoid), which keeps the autocovariances of the stencils' moving
  // average (2 s + 1 rows) whole; Bartlett weights shrink them (measured over 50 seeds: sigma /
  // spread 0.70-0.79 with Bartlett, 0.77-0.99 flat top). A flat top is not positive semi-definite
  // by construction: its eigenvalues are clipped. Swing: Bartlett. Its residual is the second
  // difference of the quantization, whose long-run variance is zero, and a flat top then estimates
  // the score's variance at round-off (measured: sigma 1/300 of the error); Bartlett errs the other
  // way (sigma / spread 3-7 for the load's first moment and pendulum frequency), the safe side. The
  // equation error's default replaces this swing part (swing_scores) by its model of the
  // quantization (swing_covariance: quantization).
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(n, n), Sw = Eigen::MatrixXd::Zero(n, n);
  for (const auto& [key, sr] : series) {
    const bool wheels = key.second == 0;
    Eigen::MatrixXd& T = wheels ? Sw : S;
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
  info.swing_scores = S + modelled_swing;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Sw);
  S += es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).asDiagonal() * es.eigenvectors().transpose();
  info.meat = S + modelled + prior;
  return info;
}

namespace {

double NamedValue(const ParamTable& t, const std::vector<double>& x, bool load, const std::string& name) {
  const RobotParams<double> p = t.Make<double>(x.data(), true);
  (void)load;
  if (name == kPendulumFrequencyName) return LoadPendulumFrequency(p);
  double v = 0;
  ValueOf(p, name, &v);
  return v;
}

// d value / d x (central differences: a derived quantity, not a model derivative).
Eigen::VectorXd Gradient(const ParamTable& t, const std::vector<double>& x, const std::string& name) {
  Eigen::VectorXd g(static_cast<int>(x.size()));
  for (std::size_t j = 0; j < x.size(); ++j) {
    const double h = 1e-6 * std::max(std::abs(x[j]), 1e-3);
    std::vector<double> a = x, b = x;
    a[j] += h;
    b[j] -= h;
    g[static_cast<int>(j)] = (NamedValue(t, a, true, name) - NamedValue(t, b, true, name)) / (2 * h);
  }
  return g;
}

}  // namespace

void AssembleEstimates(const ParamTable& table, const std::vector<double>& x, const Eigen::MatrixXd& cov,
                       const RobotConfig& reference, const IdentifyConfig& config,
                       const std::vector<std::string>& dropped, FitResult* r) {
  auto is_dropped = [&dropped](const std::string& n) { return std::find(dropped.begin(), dropped.end(), n) != dropped.end(); };
  r->parameters.clear();
  r->estimated_names.clear();
  r->not_identifiable.clear();
  r->identified_std.std.clear();  // r->warnings are kept: the estimator's own come first
  r->covariance = cov;
  const int n = table.num_estimated();
  std::vector<int> pos(table.entries().size(), -1);
  for (int j = 0; j < n; ++j) pos[static_cast<std::size_t>(table.estimated()[static_cast<std::size_t>(j)])] = j;
  for (std::size_t e = 0; e < table.entries().size(); ++e) {
    const auto& en = table.entries()[e];
    Estimate est;
    est.name = en.name;
    est.nominal = en.reference;
    if (pos[e] >= 0) {
      const int j = pos[e];
      est.value = x[static_cast<std::size_t>(j)];
      est.std = std::sqrt(std::max(cov(j, j), 0.0));
      est.estimated = true;
      r->estimated_names.push_back(en.name);
      const double rel = est.std / std::max(std::abs(est.value), 1e-12);
      if (rel > config.weak_relative_std) {
        std::ostringstream os;
        os << en.name << " is weakly excited by these runs: relative std " << std::setprecision(2) << 100 * rel
           << " % (95 % interval " << std::setprecision(4) << est.value - 1.96 * est.std << " .. "
           << est.value + 1.96 * est.std << ")";
        r->warnings.push_back(os.str());
        est.note = "weakly excited";
      }
      if (en.status == ParamStatus::kPrior) est.note += (est.note.empty() ? "" : "; ") + std::string("with a prior");
      if (en.slot >= 0) r->identified_std.std[en.name] = {est.std};
    } else {
      est.value = en.value;
      est.identifiable = !is_dropped(en.name);
      est.note = est.identifiable ? "fixed by the config" : "not identifiable from these runs: held at its --params value";
      if (!est.identifiable) r->not_identifiable.push_back(en.name);
    }
    r->parameters.push_back(est);
  }
  // Base combinations and the pendulum frequency, by the delta method.
  r->base.clear();
  std::vector<std::string> bases(kBaseNames, kBaseNames + kBaseCount);
  bases.push_back(kPendulumFrequencyName);
  for (const auto& name : bases) {
    Estimate est;
    est.name = name;
    est.value = NamedValue(table, x, true, name);
    RobotParams<double> nom = reference.physical;
    nom.load.present = true;
    if (name == kPendulumFrequencyName) {
      est.nominal = LoadPendulumFrequency(nom);
    } else {
      ValueOf(nom, name, &est.nominal);
    }
    const Eigen::VectorXd g = Gradient(table, x, name);
    // Relative sensitivity to the estimated values: round-off in the central differences of a
    // quantity that follows from held parameters only must not count as "estimated".
    double sens = 0;
    for (int j = 0; j < g.size(); ++j) sens += std::abs(g[j] * x[static_cast<std::size_t>(j)]);
    est.estimated = sens > 1e-7 * std::max(std::abs(est.value), 1e-12);
    est.std = est.estimated ? std::sqrt(std::max(g.dot(cov * g), 0.0)) : 0.0;
    // Not estimated: not identifiable if it depends on a dropped parameter.
    bool depends_on_dropped = false;
    for (const auto& d : dropped) {
      for (const auto& en : table.entries()) {
        if (en.name != d) continue;
        const double h = 1e-6 * std::max(std::abs(en.value), 1e-3);
        const double up = NamedValue(table.WithFixed(d, en.value + h), x, true, name);
        if (std::abs(up - est.value) > 1e-12 * std::max(1.0, std::abs(est.value))) depends_on_dropped = true;
      }
    }
    if (depends_on_dropped && !est.estimated) {
      est.identifiable = false;
      est.note = "not identifiable from these runs";
      r->not_identifiable.push_back(name);
    } else if (!est.estimated) {
      est.note = "not estimated (follows from fixed parameters)";
    }
    r->base.push_back(est);
  }
  // The parameter file: the reference with the identified values mapped onto the schema.
  r->identified = reference;
  r->identified.physical = table.Make<double>(x.data(), reference.physical.load.present);
  r->identified.description = "identified by wmrid identify (" +
                              std::string(r->method == Method::kEquationError ? "equation error" : "output error") +
                              "); base values distributed by '" +
                              (config.distribution == Distribution::kScale ? "scale" : "body") + "'";
  std::string why;
  if (!r->identified.physical.IsValid(&why))
    throw NotIdentifiable("the identified parameters leave the schema domain at '" + why + "'");
  r->correlation = cov;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double d = std::sqrt(cov(i, i) * cov(j, j));
      r->correlation(i, j) = d > 0 ? cov(i, j) / d : 0.0;
    }
}

void FillSolverReport(const ceres::Solver::Summary& s, const std::string& method, FitResult* r) {
  r->solver.method = method;
  r->solver.linear_solver = ceres::LinearSolverTypeToString(s.linear_solver_type_used);
  r->solver.termination = ceres::TerminationTypeToString(s.termination_type);
  r->solver.iterations = static_cast<int>(s.iterations.size()) - 1;
  r->solver.initial_cost = s.initial_cost;
  r->solver.final_cost = s.final_cost;
  r->solver.usable = s.IsSolutionUsable();
  r->solver.parameters = s.num_effective_parameters;
}

}  // namespace wmrid::id::detail
