// The equation error's least-squares covariance is F^-1 of the information it forms for the
// sandwich (detail::InverseFisher) instead of ceres::Covariance's sparse QR of the whole Jacobian:
// for one dense parameter block the two are the same matrix, and both refuse a rank-deficient one.
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <random>
#include <vector>

#include "../../identification/src/internal.hpp"

namespace {

constexpr int kN = 8;

// Residuals A x - y of rows [a, b), two channels per row, A's columns scaled 1e-3 .. 1e4 as the
// parameters (C_f against the effective mass) scale the equation error's.
struct LinearRows {
  Eigen::MatrixXd A;
  Eigen::VectorXd y;
  template <typename T>
  bool operator()(const T* x, T* r) const {
    for (int i = 0; i < A.rows(); ++i) {
      r[i] = T(-y[i]);
      for (int j = 0; j < kN; ++j) r[i] += T(A(i, j)) * x[j];
    }
    return true;
  }
};

struct Fixture {
  ceres::Problem problem;
  std::vector<ceres::ResidualBlockId> blocks;
  std::vector<wmrid::id::detail::BlockLayout> layout;
  std::vector<double> x = std::vector<double>(kN, 1.0);
};

void Build(Fixture* f, bool deficient) {
  std::mt19937 rng(11);
  std::normal_distribution<double> n01;
  for (int a = 0; a < 400; a += 50) {
    LinearRows rows{Eigen::MatrixXd(100, kN), Eigen::VectorXd(100)};
    for (int i = 0; i < 100; ++i) {
      for (int j = 0; j < kN; ++j) rows.A(i, j) = n01(rng) * std::pow(10.0, j - 3);
      if (deficient) rows.A(i, 7) = rows.A(i, 6) * 10.0;  // column 7 a multiple of column 6
      rows.y[i] = n01(rng);
    }
    auto* cost = new ceres::AutoDiffCostFunction<LinearRows, 100, kN>(new LinearRows(rows));
    f->blocks.push_back(f->problem.AddResidualBlock(cost, nullptr, f->x.data()));
    f->layout.push_back({0, a, a + 50, 2});
  }
}

TEST(InverseFisher, MatchesCeresCovariance) {
  Fixture f;
  Build(&f, false);
  Eigen::MatrixXd by_ceres, by_eigen;
  ASSERT_TRUE(wmrid::id::detail::ParameterCovariance(&f.problem, f.x.data(), kN, 1, &by_ceres));
  const auto info = wmrid::id::detail::ComputeInformation(&f.problem, f.blocks, f.layout, f.x.data(), kN, 0);
  ASSERT_TRUE(wmrid::id::detail::InverseFisher(info.fisher, &by_eigen));
  for (int i = 0; i < kN; ++i) {
    for (int j = 0; j < kN; ++j) {
      const double scale = std::sqrt(by_ceres(i, i) * by_ceres(j, j));
      EXPECT_NEAR(by_eigen(i, j), by_ceres(i, j), 1e-9 * scale) << i << ", " << j;
    }
  }
}

TEST(InverseFisher, RefusesRankDeficientInformationAsCeresDoes) {
  Fixture f;
  Build(&f, true);
  Eigen::MatrixXd by_ceres, by_eigen;
  const auto info = wmrid::id::detail::ComputeInformation(&f.problem, f.blocks, f.layout, f.x.data(), kN, 0);
  EXPECT_FALSE(wmrid::id::detail::ParameterCovariance(&f.problem, f.x.data(), kN, 1, &by_ceres));
  EXPECT_FALSE(wmrid::id::detail::InverseFisher(info.fisher, &by_eigen));
}

TEST(InverseFisher, RefusesWhatIsNotPositiveDefinite) {
  Eigen::MatrixXd inv;
  EXPECT_FALSE(wmrid::id::detail::InverseFisher(Eigen::MatrixXd::Zero(0, 0), &inv));
  EXPECT_FALSE(wmrid::id::detail::InverseFisher(-Eigen::MatrixXd::Identity(3, 3), &inv));
  Eigen::MatrixXd nan = Eigen::MatrixXd::Identity(3, 3);
  nan(1, 2) = std::nan("");
  EXPECT_FALSE(wmrid::id::detail::InverseFisher(nan, &inv));
  Eigen::MatrixXd indefinite(2, 2);
  indefinite << 1, 2, 2, 1;
  EXPECT_FALSE(wmrid::id::detail::InverseFisher(indefinite, &inv));
}

}  // namespace
