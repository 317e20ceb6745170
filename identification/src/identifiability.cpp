// Identifiability of the estimated parameters and the inverse of the information (internal.hpp).
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "internal.hpp"

namespace wmrid::id::detail {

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

}  // namespace wmrid::id::detail
