#include "wmrid/calibration/robust_fit.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>
#include <stdexcept>

namespace wmrid::calibration {
namespace {

// Efficiency constants at the normal distribution (95 %).
constexpr double kHuberK = 1.345;
constexpr double kCauchyK = 2.3849;

ceres::CostFunction* MakeCost(int n_coef, double x, double y, int first_power, double sqrt_w) {
  switch (n_coef) {
    case 1: return PolynomialResidual<1>::Create(x, y, first_power, sqrt_w);
    case 2: return PolynomialResidual<2>::Create(x, y, first_power, sqrt_w);
    default: return PolynomialResidual<3>::Create(x, y, first_power, sqrt_w);
  }
}

ceres::LossFunction* MakeLoss(Loss loss, double scale) {
  switch (loss) {
    case Loss::kHuber: return new ceres::HuberLoss(scale);
    case Loss::kCauchy: return new ceres::CauchyLoss(scale);
    case Loss::kNone: break;
  }
  return nullptr;
}

ceres::Solver::Options SolverOptions(const FitOptions& o) {
  ceres::Solver::Options s;
  s.linear_solver_type = ceres::DENSE_QR;
  s.max_num_iterations = o.max_num_iterations;
  s.function_tolerance = o.function_tolerance;
  s.gradient_tolerance = o.gradient_tolerance;
  s.parameter_tolerance = o.parameter_tolerance;
  s.num_threads = 1;  // tiny problems; callers parallelise over fits if they want
  s.logging_type = ceres::SILENT;
  s.minimizer_progress_to_stdout = false;
  return s;
}

// One solve from the current coefficients; loss may be null.
bool Solve(const std::vector<double>& x, const std::vector<double>& y, int n_coef, int first_power, Loss loss,
           double scale, const FitOptions& options, double* c, std::string* why) {
  ceres::Problem problem;
  for (std::size_t i = 0; i < x.size(); ++i) {
    problem.AddResidualBlock(MakeCost(n_coef, x[i], y[i], first_power, 1.0), MakeLoss(loss, scale), c);
  }
  ceres::Solver::Summary summary;
  ceres::Solve(SolverOptions(options), &problem, &summary);
  if (!summary.IsSolutionUsable()) {
    if (why) *why = "solver: " + summary.message;
    return false;
  }
  return true;
}

}  // namespace

Loss ParseLoss(const std::string& name) {
  if (name == "none") return Loss::kNone;
  if (name == "huber") return Loss::kHuber;
  if (name == "cauchy") return Loss::kCauchy;
  throw std::invalid_argument("unknown loss '" + name + "' (none, huber, cauchy)");
}

const char* LossName(Loss loss) {
  switch (loss) {
    case Loss::kHuber: return "huber";
    case Loss::kCauchy: return "cauchy";
    case Loss::kNone: break;
  }
  return "none";
}

double RobustScale(const std::vector<double>& residuals) {
  if (residuals.empty()) return 0.0;
  std::vector<double> a(residuals.size());
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = std::fabs(residuals[i]);
  const std::size_t m = a.size() / 2;
  std::nth_element(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(m), a.end());
  double med = a[m];
  if (a.size() % 2 == 0) {
    med = 0.5 * (med + *std::max_element(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(m)));
  }
  return 1.4826 * med;
}

double FitResult::Eval(double xv) const {
  double p = 0.0;
  for (int k = n_coef - 1; k >= 0; --k) p = p * xv + coef[static_cast<std::size_t>(k)];
  for (int k = 0; k < first_power; ++k) p *= xv;
  return p;
}

bool FitPolynomial(const std::vector<double>& x, const std::vector<double>& y, int n_coef, int first_power,
                   const FitOptions& options, FitResult* out, std::string* why) {
  if (n_coef < 1 || n_coef > 3) throw std::invalid_argument("FitPolynomial: n_coef must be 1, 2 or 3");
  if (first_power < 0 || first_power > 2) throw std::invalid_argument("FitPolynomial: first_power must be 0..2");
  if (x.size() != y.size()) throw std::invalid_argument("FitPolynomial: x and y differ in length");
  std::set<double> distinct;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) throw std::invalid_argument("FitPolynomial: non-finite value");
    distinct.insert(x[i]);
  }
  if (static_cast<int>(distinct.size()) < n_coef || static_cast<int>(x.size()) <= n_coef) {
    throw std::invalid_argument("FitPolynomial: " + std::to_string(x.size()) + " points at " +
                                std::to_string(distinct.size()) + " distinct abscissae cannot determine " +
                                std::to_string(n_coef) + " coefficients with a residual variance");
  }
  if (options.loss_scale < 0 || !std::isfinite(options.loss_scale)) {
    throw std::invalid_argument("FitPolynomial: loss_scale must be finite and >= 0");
  }

  FitResult r;
  r.n_coef = n_coef;
  r.first_power = first_power;
  r.loss = options.loss;
  r.n = x.size();
  r.dof = static_cast<int>(x.size()) - n_coef;
  double c[3] = {0.0, 0.0, 0.0};

  const auto residuals = [&] {
    r.coef.assign(c, c + n_coef);
    r.residuals.resize(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) r.residuals[i] = y[i] - r.Eval(x[i]);
  };

  if (!Solve(x, y, n_coef, first_power, Loss::kNone, 0.0, options, c, why)) return false;
  residuals();
  // Floor for the scale: exact data would give a zero scale and a degenerate loss.
  double y_span = 0.0;
  for (double v : y) y_span = std::max(y_span, std::fabs(v));
  const double scale_floor = 1e-12 * (1.0 + y_span);
  double loss_scale = 0.0;
  if (options.loss != Loss::kNone) {
    const double k = options.loss == Loss::kHuber ? kHuberK : kCauchyK;
    for (int pass = 0; pass < std::max(1, options.robust_passes); ++pass) {
      loss_scale = options.loss_scale > 0 ? options.loss_scale
                                          : k * std::max(RobustScale(r.residuals), scale_floor);
      if (!Solve(x, y, n_coef, first_power, options.loss, loss_scale, options, c, why)) return false;
      residuals();
      if (options.loss_scale > 0) break;
    }
  }
  r.loss_scale = loss_scale;
  r.robust_scale = RobustScale(r.residuals);

  // IRLS weights of the final loss.
  r.weights.assign(x.size(), 1.0);
  if (options.loss != Loss::kNone) {
    std::unique_ptr<ceres::LossFunction> loss(MakeLoss(options.loss, loss_scale));
    for (std::size_t i = 0; i < x.size(); ++i) {
      double rho[3];
      loss->Evaluate(r.residuals[i] * r.residuals[i], rho);
      r.weights[i] = rho[1];
    }
  }

  // Covariance of the weighted problem at the solution.
  double cc[3] = {c[0], c[1], c[2]};
  ceres::Problem problem;
  for (std::size_t i = 0; i < x.size(); ++i) {
    problem.AddResidualBlock(MakeCost(n_coef, x[i], y[i], first_power, std::sqrt(r.weights[i])), nullptr, cc);
  }
  ceres::Covariance::Options copt;
  copt.algorithm_type = ceres::DENSE_SVD;
  copt.null_space_rank = 0;
  copt.min_reciprocal_condition_number = 1e-14;
  ceres::Covariance covariance(copt);
  std::vector<std::pair<const double*, const double*>> blocks = {{cc, cc}};
  if (!covariance.Compute(blocks, &problem)) {
    if (why) *why = "covariance is rank deficient (the points do not determine every coefficient)";
    return false;
  }
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> cov(n_coef, n_coef);
  covariance.GetCovarianceBlock(cc, cc, cov.data());

  double sw = 0.0, swr2 = 0.0, ss_res = 0.0, mean = 0.0;
  for (double v : y) mean += v;
  mean /= static_cast<double>(y.size());
  double ss_tot = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sw += r.weights[i];
    swr2 += r.weights[i] * r.residuals[i] * r.residuals[i];
    ss_res += r.residuals[i] * r.residuals[i];
    ss_tot += (y[i] - mean) * (y[i] - mean);
    if (std::fabs(r.residuals[i]) > r.max_abs_residual) {
      r.max_abs_residual = std::fabs(r.residuals[i]);
      r.max_residual_index = i;
    }
  }
  const double eff_dof = sw - n_coef;
  if (!(eff_dof > 0)) {
    if (why) *why = "too few points keep weight under the robust loss to estimate a residual variance";
    return false;
  }
  const double s2 = swr2 / eff_dof;
  r.residual_std = std::sqrt(s2);
  r.covariance = cov * s2;
  r.std.resize(static_cast<std::size_t>(n_coef));
  for (int k = 0; k < n_coef; ++k) r.std[static_cast<std::size_t>(k)] = std::sqrt(r.covariance(k, k));
  r.r_squared = ss_tot > 0 ? 1.0 - ss_res / ss_tot : 1.0;
  double wmean = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) wmean += r.weights[i] * y[i];
  wmean /= sw;
  double wss_tot = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) wss_tot += r.weights[i] * (y[i] - wmean) * (y[i] - wmean);
  r.r_squared_weighted = wss_tot > 0 ? 1.0 - swr2 / wss_tot : 1.0;
  const double out_scale = std::max(r.robust_scale, scale_floor);
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (std::fabs(r.residuals[i]) > options.outlier_threshold * out_scale) r.outliers.push_back(i);
  }
  *out = std::move(r);
  return true;
}

}  // namespace wmrid::calibration
