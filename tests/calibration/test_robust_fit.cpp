// Residual functor checks (double vs Jet, gradient check) and the statistics of FitPolynomial:
// closed-form cases, degenerate input, and reported sigma against the spread over 200 seeds.
#include "wmrid/calibration/robust_fit.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <vector>

#include <ceres/gradient_checker.h>
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "wmrid/models/rng.hpp"

namespace wmrid::calibration {
namespace {

TEST(PolynomialResidual, DoubleAndJetAgree) {
  const PolynomialResidual<3> f(1.7, 0.9, 0, 0.5);
  const double c[3] = {0.6, 0.07, -0.002};
  double r = 0;
  ASSERT_TRUE(f(c, &r));
  using J = ceres::Jet<double, 3>;
  J cj[3];
  for (int k = 0; k < 3; ++k) cj[k] = J(c[k], k);
  J rj;
  ASSERT_TRUE(f(cj, &rj));
  EXPECT_DOUBLE_EQ(rj.a, r);
  EXPECT_NEAR(r, 0.5 * (0.9 - (0.6 + 0.07 * 1.7 - 0.002 * 1.7 * 1.7)), 1e-15);
  // d r / d c_k = -sqrt_w x^k
  EXPECT_DOUBLE_EQ(rj.v[0], -0.5);
  EXPECT_DOUBLE_EQ(rj.v[1], -0.5 * 1.7);
  EXPECT_NEAR(rj.v[2], -0.5 * 1.7 * 1.7, 1e-15);
}

template <int N>
void CheckGradient(double x, double y, int first_power) {
  std::unique_ptr<ceres::CostFunction> cost(PolynomialResidual<N>::Create(x, y, first_power, 0.7));
  const std::vector<const ceres::Manifold*>* manifolds = nullptr;
  ceres::NumericDiffOptions nd;
  ceres::GradientChecker checker(cost.get(), manifolds, nd);
  double c[N];
  for (int k = 0; k < N; ++k) c[k] = 0.3 - 0.2 * k;
  const double* params[] = {c};
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(params, 1e-9, &results)) << results.error_log;
}

TEST(PolynomialResidual, GradientCheck) {
  CheckGradient<1>(-3.2, 0.4, 1);
  CheckGradient<2>(12.5, 15.8, 0);
  CheckGradient<3>(-14.0, -1.1, 0);
  CheckGradient<3>(0.0, 0.2, 0);  // at x = 0 only c0 matters
}

TEST(FitPolynomial, ExactLineIsRecovered) {
  std::vector<double> x, y;
  for (int i = -5; i <= 5; ++i) {
    x.push_back(i);
    y.push_back(1.2675 * i - 0.0094);
  }
  for (Loss loss : {Loss::kNone, Loss::kHuber, Loss::kCauchy}) {
    FitOptions o;
    o.loss = loss;
    FitResult r;
    std::string why;
    ASSERT_TRUE(FitPolynomial(x, y, 2, 0, o, &r, &why)) << why;
    EXPECT_NEAR(r.coef[0], -0.0094, 1e-12);
    EXPECT_NEAR(r.coef[1], 1.2675, 1e-12);
    EXPECT_LT(r.std[1], 1e-9);
    EXPECT_NEAR(r.r_squared, 1.0, 1e-12);
  }
}

// Plain least squares against the normal equations in closed form, sigma included.
TEST(FitPolynomial, LeastSquaresMatchesClosedForm) {
  Rng rng(7);
  std::vector<double> x, y;
  for (int i = 0; i < 30; ++i) {
    x.push_back(0.5 * i);
    y.push_back(2.0 - 0.3 * x.back() + 0.05 * rng.Normal());
  }
  FitOptions o;
  o.loss = Loss::kNone;
  FitResult r;
  ASSERT_TRUE(FitPolynomial(x, y, 2, 0, o, &r));
  const double n = 30;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (int i = 0; i < 30; ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  const double det = n * sxx - sx * sx;
  const double b = (n * sxy - sx * sy) / det, a = (sy - b * sx) / n;
  double ss = 0;
  for (int i = 0; i < 30; ++i) ss += (y[i] - a - b * x[i]) * (y[i] - a - b * x[i]);
  const double s2 = ss / (n - 2);
  EXPECT_NEAR(r.coef[0], a, 1e-10);
  EXPECT_NEAR(r.coef[1], b, 1e-10);
  EXPECT_NEAR(r.std[1], std::sqrt(s2 * n / det), 1e-10);
  EXPECT_NEAR(r.std[0], std::sqrt(s2 * sxx / det), 1e-10);
}

TEST(FitPolynomial, ThroughOriginMatchesClosedForm) {
  const std::vector<double> x = {-3, -1, 2, 4, 5}, y = {-0.41, -0.13, 0.27, 0.55, 0.68};
  FitOptions o;
  o.loss = Loss::kNone;
  FitResult r;
  ASSERT_TRUE(FitPolynomial(x, y, 1, 1, o, &r));
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += x[i] * y[i];
    sxx += x[i] * x[i];
  }
  EXPECT_NEAR(r.coef[0], sxy / sxx, 1e-12);
}

TEST(FitPolynomial, DegenerateInputIsRejected) {
  FitOptions o;
  FitResult r;
  // Near-singular: three points but only two distinct abscissae for a quadratic.
  EXPECT_THROW(FitPolynomial({1, 1, 2, 2}, {1, 1.1, 2, 2.1}, 3, 0, o, &r), std::invalid_argument);
  // As many points as coefficients: no residual variance.
  EXPECT_THROW(FitPolynomial({1, 2}, {1, 2}, 2, 0, o, &r), std::invalid_argument);
  EXPECT_THROW(FitPolynomial({1, 2, std::nan("")}, {1, 2, 3}, 2, 0, o, &r), std::invalid_argument);
  EXPECT_THROW(FitPolynomial({1, 2, 3}, {1, 2}, 2, 0, o, &r), std::invalid_argument);
}

TEST(FitPolynomial, RobustLossIgnoresGrossOutlier) {
  Rng rng(11);
  std::vector<double> x, y;
  for (int i = 0; i < 40; ++i) {
    x.push_back(-10 + 0.5 * i);
    y.push_back(1.27 * x.back() - 0.05 + 0.01 * rng.Normal());
  }
  y[30] += 1.0;
  FitOptions robust;
  FitResult r;
  ASSERT_TRUE(FitPolynomial(x, y, 2, 0, robust, &r));
  EXPECT_LT(std::fabs(r.coef[1] - 1.27), 3 * r.std[1]);
  EXPECT_LT(std::fabs(r.coef[0] + 0.05), 3 * r.std[0]);
  ASSERT_EQ(r.outliers.size(), 1u);
  EXPECT_EQ(r.outliers[0], 30u);
  EXPECT_LT(r.weights[30], 0.01);
  FitOptions plain;
  plain.loss = Loss::kNone;
  FitResult p;
  ASSERT_TRUE(FitPolynomial(x, y, 2, 0, plain, &p));
  EXPECT_GT(std::fabs(p.coef[0] - r.coef[0]), 3 * r.std[0]);
}

// Reported sigma against the spread of the estimates over 200 seeds, within 20 % (the spread of a
// 200-sample standard deviation is about 5 %, so 20 % is a four-sigma band).
void CheckSigmaMatchesSpread(int n_coef, const std::vector<double>& truth, double noise, Loss loss) {
  SCOPED_TRACE("n_coef " + std::to_string(n_coef) + ", noise " + std::to_string(noise) + ", loss " + LossName(loss));
  constexpr int kSeeds = 200;
  std::vector<std::vector<double>> est(static_cast<std::size_t>(n_coef));
  std::vector<double> sigma2(static_cast<std::size_t>(n_coef), 0.0);
  FitOptions o;
  o.loss = loss;
  for (int seed = 0; seed < kSeeds; ++seed) {
    Rng rng(1000 + static_cast<std::uint64_t>(seed));
    std::vector<double> x, y;
    for (int i = 0; i < 25; ++i) {
      const double xi = 0.8 + 0.64 * i;  // 0.8 .. 16.16, like the no-load speeds
      double yi = 0;
      for (int k = n_coef - 1; k >= 0; --k) yi = yi * xi + truth[static_cast<std::size_t>(k)];
      x.push_back(xi);
      y.push_back(yi + noise * rng.Normal());
    }
    FitResult r;
    std::string why;
    ASSERT_TRUE(FitPolynomial(x, y, n_coef, 0, o, &r, &why)) << why;
    for (int k = 0; k < n_coef; ++k) {
      est[static_cast<std::size_t>(k)].push_back(r.coef[static_cast<std::size_t>(k)]);
      sigma2[static_cast<std::size_t>(k)] += r.std[static_cast<std::size_t>(k)] * r.std[static_cast<std::size_t>(k)];
    }
  }
  for (int k = 0; k < n_coef; ++k) {
    const auto& e = est[static_cast<std::size_t>(k)];
    double m = 0;
    for (double v : e) m += v;
    m /= kSeeds;
    double ss = 0;
    for (double v : e) ss += (v - m) * (v - m);
    const double spread = std::sqrt(ss / (kSeeds - 1));
    const double reported = std::sqrt(sigma2[static_cast<std::size_t>(k)] / kSeeds);
    std::printf("sigma/spread n_coef %d noise %g %s c%d: %.3f\n", n_coef, noise, LossName(loss), k, reported / spread);
    EXPECT_NEAR(reported / spread, 1.0, 0.2) << "coefficient " << k << ": reported " << reported << ", spread "
                                             << spread;
    // Unbiased too: the mean within 4 standard errors of the mean.
    EXPECT_NEAR(m, truth[static_cast<std::size_t>(k)], 4 * spread / std::sqrt(kSeeds)) << "coefficient " << k;
  }
}

TEST(FitPolynomial, SigmaMatchesSpreadOver200Seeds) {
  for (double noise : {0.002, 0.01, 0.05}) {
    for (Loss loss : {Loss::kNone, Loss::kHuber, Loss::kCauchy}) {
      CheckSigmaMatchesSpread(2, {-0.0094, 1.2675}, noise, loss);
      CheckSigmaMatchesSpread(3, {0.6232, 0.0737, -0.0021}, noise, loss);
    }
  }
}

}  // namespace
}  // namespace wmrid::calibration
