// The cluster-jackknife stage of detail::ComputeInformation (information_internal.hpp).
#include <Eigen/LU>

#include "information_internal.hpp"

namespace wmrid::id::detail {

// Clusters of the jackknife: consecutive residual blocks of one run spanning at least two kernel
// widths, so a row's leverage on the neighbours its kernel reaches stays mostly inside its
// cluster (much longer clusters fail: one whole swing release alone determines the load's swing).
// [first, last) of layout.
std::vector<std::pair<std::size_t, std::size_t>> Clusters(const std::vector<BlockLayout>& layout, int lags) {
  const int min_rows = 2 * (2 * lags + 1);
  std::vector<std::pair<std::size_t, std::size_t>> clusters;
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
  return clusters;
}

// Pass 2: the scores. The residuals at the estimate are shorter than the errors: r = (I - P) e,
// P = J G^-1 Z' (G = F and Z = J without instruments), the estimate having fitted part of the
// errors, most where few rows determine a parameter (the yaw inertia by the turns). Per cluster
// of rows, r_c = (I - P_cc)^-1 r_c undoes it (the cluster jackknife, CR3: MacKinnon and White
// 1985, Bell and McCaffrey 2002); P_cc = A B' with A = J_c G^-1, B = Z_c, inverted by Woodbury in
// n x n: r + A (I - B'A)^-1 B'r. Where one cluster alone determines a direction (B'A has an
// eigenvalue near 1: a single short turn for the yaw inertia), its residuals carry no evidence of
// the noise along it, and its plain scores would make the sandwich's sigma vanish (test:
// ComputeInformation.OneClusterAloneKeepsTheNoiseModel): a cluster with leverage above
// kMaxLeverage contributes the noise model's Z_c'Z_c (the whitened residuals' unit variance,
// `modelled`; its swing rows' share in `modelled_swing`) instead of scores.
constexpr double kMaxLeverage = 0.9;
ModelledClusters JackknifeScores(const ceres::CRSMatrix& J, const ceres::CRSMatrix* instruments,
                                 const std::vector<double>& res, const std::vector<BlockLayout>& layout,
                                 const Eigen::MatrixXd& fisher, int n, int lags, ScoreSeriesMap* series) {
  ModelledClusters modelled{Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, n)};
  const Eigen::FullPivLU<Eigen::MatrixXd> glu(fisher);
  const bool adjust = glu.isInvertible();
  const Eigen::MatrixXd Gi = adjust ? Eigen::MatrixXd(glu.inverse()) : Eigen::MatrixXd();
  Eigen::VectorXd jrow(n), zrow(n);
  int offset = 0;
  for (const auto& [first, last] : Clusters(layout, lags)) {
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
      if (!(LargestEigenvalueModulus(X) < kMaxLeverage)) {
        modelled.all.noalias() += Zb.transpose() * Zb;
        int q = 0;
        for (std::size_t t = first; t < last; ++t)
          for (int k = layout[t].a; k < layout[t].b; ++k)
            for (int ch = 0; ch < layout[t].channels; ++ch, ++q)
              if (ch == 2) modelled.swing.noalias() += Zb.row(q).transpose() * Zb.row(q);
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
          ScoreSeries& sr = (*series)[{bl.run, ch < 2 ? 0 : 1}];
          sr.g.col(k - sr.first) += Zb.row(q).transpose() * rb[q];
        }
      }
    }
    offset += m;
  }
  return modelled;
}

}  // namespace wmrid::id::detail
