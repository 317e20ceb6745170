// Ceres set-up shared by the estimators: solver options, bounds and priors, the load's physical
// bound, the covariance of a parameter block (internal.hpp).
#include <ceres/covariance.h>
#include <ceres/normal_prior.h>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "internal.hpp"
#include "wmrid/models/dynamics.hpp"

namespace wmrid::id::detail {


// Ceres's own parser (case-insensitive, its names): the config reader allows only the listed ones.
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

}  // namespace wmrid::id::detail
