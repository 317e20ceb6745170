// The equation error's least-squares covariance is F^-1 of the information it forms for the
// sandwich (detail::InverseFisher) instead of ceres::Covariance's sparse QR of the whole Jacobian:
// for one dense parameter block the two are the same matrix, and both refuse a rank-deficient one.
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <random>
#include <vector>

#include "wmrid/identification/internal.hpp"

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

// The sandwich's scores use cluster-jackknife residuals (ComputeInformation): residuals at the
// estimate are shorter than the errors where few rows determine a parameter, and the plain sandwich
// is then too small by about the leverage of those rows. A linear problem with white unit errors,
// whose exact covariance is (A'A)^-1, clusters of 50 rows: two parameters excited everywhere and a
// rare one excited by 4 rows in each of `rare_clusters` clusters. Returns the mean sandwich variance
// over 400 draws against the exact one, per parameter.
namespace {

// A dense matrix as Ceres' compressed rows (its nonzero entries).
ceres::CRSMatrix Crs(const Eigen::MatrixXd& A) {
  ceres::CRSMatrix J;
  J.num_rows = static_cast<int>(A.rows());
  J.num_cols = static_cast<int>(A.cols());
  J.rows.push_back(0);
  for (int i = 0; i < A.rows(); ++i) {
    for (int j = 0; j < A.cols(); ++j) {
      if (A(i, j) == 0) continue;
      J.cols.push_back(j);
      J.values.push_back(A(i, j));
    }
    J.rows.push_back(static_cast<int>(J.cols.size()));
  }
  return J;
}

Eigen::VectorXd SandwichOverExact(int rare_clusters) {
  constexpr int kRows = 600, kP = 3, kLags = 4, kDraws = 400;
  std::mt19937 rng(5);
  std::normal_distribution<double> n01;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * kRows, kP);
  for (int k = 0; k < kRows; ++k) {
    for (int c = 0; c < 2; ++c) {
      A(2 * k + c, 0) = 1.0 + 0.5 * n01(rng);
      A(2 * k + c, 1) = n01(rng);
      if (k % 100 >= 20 && k % 100 < 24 && k / 100 < rare_clusters) A(2 * k + c, 2) = 3.0 * (1 + 0.2 * n01(rng));
    }
  }
  const ceres::CRSMatrix J = Crs(A);
  std::vector<wmrid::id::detail::BlockLayout> layout;
  for (int a = 0; a < kRows; a += 50) layout.push_back({0, a, a + 50, 2});
  const Eigen::MatrixXd exact = (A.transpose() * A).inverse();
  const Eigen::LDLT<Eigen::MatrixXd> normal(A.transpose() * A);
  Eigen::VectorXd mean_var = Eigen::VectorXd::Zero(kP);
  for (int d = 0; d < kDraws; ++d) {
    Eigen::VectorXd e(A.rows());
    for (int i = 0; i < A.rows(); ++i) e[i] = n01(rng);
    const Eigen::VectorXd dx = normal.solve(A.transpose() * e);  // estimate minus truth
    const Eigen::VectorXd r = A * dx - e;                        // residuals at the estimate
    const std::vector<double> res(r.data(), r.data() + r.size());
    const auto info = wmrid::id::detail::ComputeInformation(J, res, layout, kP, kLags);
    Eigen::MatrixXd Fi;
    if (!wmrid::id::detail::InverseFisher(info.fisher, &Fi)) return Eigen::VectorXd::Zero(kP);
    mean_var += (Fi * info.meat * Fi).diagonal() / kDraws;
  }
  return mean_var.cwiseQuotient(exact.diagonal());
}

// Five clusters share the rare parameter (leverage about 0.2 each): the plain sandwich gives it about
// 0.8 of the exact variance, the jackknife 1 / 0.8 (it errs on the safe side); the common ones 1.
TEST(ComputeInformation, JackknifeScoresKeepTheSandwichWhereFewRowsDetermineAParameter) {
  const Eigen::VectorXd ratio = SandwichOverExact(5);
  for (int j = 0; j < 3; ++j) {
    EXPECT_GT(ratio[j], 0.9) << "parameter " << j;
    EXPECT_LT(ratio[j], j == 2 ? 1.35 : 1.1) << "parameter " << j;
  }
}

// One cluster alone determines the rare parameter: its scores sum to zero along it, so the plain
// sandwich's variance vanishes (a confident number from one short turn); the noise model's
// variance stands in for that cluster.
TEST(ComputeInformation, OneClusterAloneKeepsTheNoiseModel) {
  const Eigen::VectorXd ratio = SandwichOverExact(1);
  for (int j = 0; j < 3; ++j) {
    EXPECT_GT(ratio[j], 0.9) << "parameter " << j;
    EXPECT_LT(ratio[j], 1.1) << "parameter " << j;
  }
}

}  // namespace

namespace {

// The swing rows' part of the meat (Information::swing_scores, which the equation error's
// swing_covariance: quantization replaces) includes their Z'Z where a cluster takes the leverage
// fallback: a parameter seen only by the swing rows of one cluster has all of its meat there.
TEST(ComputeInformation, SwingPartIncludesTheFallbackClusters) {
  constexpr int kRows = 200, kP = 2;
  std::mt19937 rng(3);
  std::normal_distribution<double> n01;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3 * kRows, kP);
  for (int k = 0; k < kRows; ++k) {
    for (int c = 0; c < 3; ++c) A(3 * k + c, 0) = 1.0 + 0.5 * n01(rng);
    if (k >= 60 && k < 64) A(3 * k + 2, 1) = 2.0 + n01(rng);  // swing rows of one cluster only
  }
  const ceres::CRSMatrix J = Crs(A);
  std::vector<wmrid::id::detail::BlockLayout> layout;
  for (int a = 0; a < kRows; a += 50) layout.push_back({0, a, a + 50, 3});
  std::vector<double> res(static_cast<std::size_t>(A.rows()));
  for (double& r : res) r = n01(rng);
  const auto info = wmrid::id::detail::ComputeInformation(J, res, layout, kP, 4);
  double zz = 0;
  for (int k = 60; k < 64; ++k) zz += A(3 * k + 2, 1) * A(3 * k + 2, 1);
  EXPECT_NEAR(info.meat(1, 1), zz, 1e-9 * zz);
  EXPECT_NEAR(info.swing_scores(1, 1), zz, 1e-9 * zz);
}

}  // namespace

namespace {

// detail::Marginal: the information of the first n columns with the rest (the equation error's
// per-run swing offsets) estimated beside them. Its sandwich S^-1 (L M L') S^-T is the top left
// block of the full one G^-1 M G^-T, for a symmetric G (least squares) and a non-symmetric one
// (instruments); a nuisance column without information is left out.
TEST(Marginal, IsTheTopLeftBlockOfTheFullSandwich) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n01;
  constexpr int n = 4, m = 3, N = n + m;
  Eigen::MatrixXd J(60, N), Z(60, N);
  for (int i = 0; i < J.rows(); ++i)
    for (int j = 0; j < N; ++j) {
      J(i, j) = n01(rng) * std::pow(10.0, j - 3);
      Z(i, j) = J(i, j) + 0.3 * n01(rng) * std::pow(10.0, j - 3);
    }
  Eigen::MatrixXd B(N, N);
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) B(i, j) = n01(rng);
  const Eigen::MatrixXd M = B * B.transpose();
  for (const bool instruments : {false, true}) {
    wmrid::id::detail::Information full;
    full.fisher = instruments ? Eigen::MatrixXd(Z.transpose() * J) : Eigen::MatrixXd(J.transpose() * J);
    full.meat = M;
    full.swing_scores = 0.5 * M;
    const Eigen::MatrixXd Gi = full.fisher.inverse();
    const Eigen::MatrixXd want = (Gi * M * Gi.transpose()).topLeftCorner(n, n);
    const auto mg = wmrid::id::detail::Marginal(full, n);
    ASSERT_EQ(mg.fisher.rows(), n);
    const Eigen::MatrixXd Si = mg.fisher.inverse();
    const Eigen::MatrixXd got = Si * mg.meat * Si.transpose();
    EXPECT_LT((got - want).norm(), 1e-9 * want.norm()) << (instruments ? "instruments" : "least squares");
    const Eigen::MatrixXd got_swing = Si * mg.swing_scores * Si.transpose();
    EXPECT_LT((got_swing - 0.5 * want).norm(), 1e-9 * want.norm());
    // The inverse's top left block: the Schur complement.
    EXPECT_LT((Si - Gi.topLeftCorner(n, n)).norm(), 1e-9 * Si.norm());
  }
  // A nuisance column without information: as if it were not there.
  wmrid::id::detail::Information full;
  Eigen::MatrixXd Jz = J;
  Jz.col(N - 1).setZero();
  full.fisher = Jz.transpose() * Jz;
  full.meat = full.fisher;
  full.swing_scores = Eigen::MatrixXd::Zero(N, N);
  const auto mg = wmrid::id::detail::Marginal(full, n);
  const Eigen::MatrixXd F6 = (J.leftCols(N - 1).transpose() * J.leftCols(N - 1));
  const Eigen::MatrixXd want = F6.inverse().topLeftCorner(n, n);
  EXPECT_LT((mg.fisher.inverse() - want).norm(), 1e-9 * want.norm());
  EXPECT_TRUE(mg.fisher.allFinite());
}

}  // namespace
