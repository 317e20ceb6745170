// Robust polynomial regression with Ceres: y = sum_k c_k x^(k + first_power), k = 0..N-1.
//
// The calibrations of thesis Appendix B are all of this form: the amplifier line I = g V + o
// (N = 2, first_power 0), the no-load current I0(w) = c0 + c1 w + c2 w^2 (N = 3) and the back-EMF
// line V - I R_a = K_t w (N = 1, first_power 1). Units are the caller's.
//
// The fit runs in passes: plain least squares, then the robust loss at a scale taken from the
// previous pass's residuals (1.4826 MAD, times the loss's 95 %-efficiency constant), repeated so
// that a gross outlier cannot inflate the scale it is judged by. Standard errors come from
// ceres::Covariance of the final problem with the robust loss replaced by its IRLS weights
// w_i = rho'(r_i^2), i.e. (J^T W J)^-1, scaled by the weighted residual variance
// s^2 = sum(w r^2) / (sum(w) - N). With the loss off, w = 1 and this is the textbook s^2 (J^T J)^-1.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <ceres/ceres.h>

namespace wmrid::calibration {

// r = sqrt_w * (y - sum_k c_k x^(k + first_power)). Measurements are doubles cast to T; the
// polynomial is Horner's rule, smooth in the coefficients.
template <int N>
struct PolynomialResidual {
  PolynomialResidual(double x, double y, int first_power, double sqrt_weight)
      : x_(x), y_(y), first_power_(first_power), sqrt_w_(sqrt_weight) {}

  template <typename T>
  bool operator()(const T* const c, T* r) const {
    const T x(x_);
    T p = c[N - 1];
    for (int k = N - 2; k >= 0; --k) p = p * x + c[k];
    for (int k = 0; k < first_power_; ++k) p = p * x;
    r[0] = T(sqrt_w_) * (T(y_) - p);
    return true;
  }

  static ceres::CostFunction* Create(double x, double y, int first_power = 0, double sqrt_weight = 1.0) {
    return new ceres::AutoDiffCostFunction<PolynomialResidual, 1, N>(
        new PolynomialResidual(x, y, first_power, sqrt_weight));
  }

 private:
  double x_, y_;
  int first_power_;
  double sqrt_w_;
};

enum class Loss { kNone, kHuber, kCauchy };
// "none", "huber", "cauchy"; throws std::invalid_argument otherwise.
Loss ParseLoss(const std::string& name);
const char* LossName(Loss loss);

struct FitOptions {
  Loss loss = Loss::kCauchy;
  // Loss scale in the units of y; 0 = from the residuals (1.4826 MAD x 1.345 Huber, 2.385 Cauchy).
  double loss_scale = 0.0;
  int robust_passes = 3;          // robust solves, each re-estimating the scale
  double outlier_threshold = 5.0; // |r| > this x scale is reported as an outlier (it stays in the fit)
  int max_num_iterations = 100;
  double function_tolerance = 1e-14;
  double gradient_tolerance = 1e-16;
  double parameter_tolerance = 1e-14;
};

struct FitResult {
  int n_coef = 0;
  int first_power = 0;
  std::vector<double> coef, std;       // c_k and their standard errors
  Eigen::MatrixXd covariance;          // scaled, n_coef x n_coef
  std::vector<double> residuals;       // y - fit, every point
  std::vector<double> weights;         // IRLS weight of each point in [0, 1] (1 with the loss off)
  std::vector<std::size_t> outliers;   // indices with |r| > outlier_threshold x scale
  double residual_std = 0.0;           // s, the weighted residual standard deviation
  double robust_scale = 0.0;           // 1.4826 MAD of the residuals
  double loss_scale = 0.0;             // the scale the loss used (0 with the loss off)
  double r_squared = 0.0;              // 1 - SS_res / SS_tot over every point, unweighted
  double r_squared_weighted = 0.0;     // the same with the IRLS weights (outliers count for little)
  double max_abs_residual = 0.0;
  std::size_t max_residual_index = 0;
  Loss loss = Loss::kNone;
  int dof = 0;                         // n - n_coef
  std::size_t n = 0;

  double Eval(double x) const;
};

// Throws std::invalid_argument if x and y differ in length, hold non-finite values, have fewer
// distinct x than coefficients, or n_coef is not 1..3 / first_power not 0..2. Returns false (and
// leaves *out partly filled) if a solve is not usable or the covariance is rank deficient.
bool FitPolynomial(const std::vector<double>& x, const std::vector<double>& y, int n_coef, int first_power,
                   const FitOptions& options, FitResult* out, std::string* why = nullptr);

// 1.4826 x median(|v - median(v)|) about zero-centred residuals: 1.4826 x median(|v|).
double RobustScale(const std::vector<double>& residuals);

}  // namespace wmrid::calibration
