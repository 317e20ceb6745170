// The score series of detail::ComputeInformation and its cluster-jackknife stage, shared by
// information.cpp and information_jackknife.cpp (not installed API).
#pragma once

#include <Eigen/Core>
#include <map>
#include <utility>
#include <vector>

#include "internal.hpp"

namespace wmrid::id::detail {

// Score terms g_k = z_k r_k of one run by row k (z: the instrument row, J's own without
// instruments), in two series: the wheels (group 0), the sum over both wheel channels of the row
// (the channels of one row share the floor disturbance through the coupled mass matrix, so their
// cross-covariances count as much as the autocovariances), and the swing (group 1). Each series
// is a dense n x (rows of the run) matrix, a row without residual a zero column, so each lag's sum
// of products is one matrix product.
struct ScoreSeries {
  int first = 0;
  Eigen::MatrixXd g;
};
using ScoreSeriesMap = std::map<std::pair<int, int>, ScoreSeries>;  // by (run, group)

// The jackknife's stage (information_jackknife.cpp, see there): adds the clusters' scores to
// `series`, returns what the clusters with too much leverage contribute instead.
// Clusters of the jackknife: consecutive residual blocks of one run spanning at least two kernel
// widths, so a row's leverage on the neighbours its kernel reaches stays mostly inside its
// cluster (much longer clusters fail: one whole swing release alone determines the load's swing).
// [first, last) of layout.
std::vector<std::pair<std::size_t, std::size_t>> Clusters(const std::vector<BlockLayout>& layout, int lags);

struct ModelledClusters {
  Eigen::MatrixXd all, swing;
};
// max |lambda| over the eigenvalues of a general square matrix (information_leverage.cpp: the
// general eigensolver is compiled there alone).
double LargestEigenvalueModulus(const Eigen::MatrixXd& X);

ModelledClusters JackknifeScores(const ceres::CRSMatrix& J, const ceres::CRSMatrix* instruments,
                                 const std::vector<double>& res, const std::vector<BlockLayout>& layout,
                                 const Eigen::MatrixXd& fisher, int n, int lags, ScoreSeriesMap* series);

}  // namespace wmrid::id::detail
