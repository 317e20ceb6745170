// The equation error's sensitivity to the calibration entries (equation_error_internal.hpp:
// CalibrationSensitivity; the method in calibration_covariance.hpp).
#include <ceres/crs_matrix.h>

#include <cmath>
#include <stdexcept>

#include "equation_error_internal.hpp"

namespace wmrid::id::ee {
namespace {

// The chord of least squares: J and (J'J)^-1 over all columns.
Eigen::MatrixXd NormalInverse(const ceres::CRSMatrix& J, int N) {
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(N, N);
  Eigen::VectorXd row(N);
  for (int i = 0; i < J.num_rows; ++i) {
    detail::CrsRow(J, i, &row);
    G.noalias() += row * row.transpose();
  }
  Eigen::MatrixXd inverse;
  if (!detail::InverseFisher(G, &inverse)) throw NotIdentifiable("the calibration sensitivity: J'J is singular");
  return inverse;
}

// The estimated parameters after one Newton step dx = -G^-1 Z'r(x) (Z = J: least squares) on
// these runs and table from the estimate of `st`, its swing offsets moving with it. G is Z'J at
// the estimate, so from a moment equation Z'r = 0 that holds there this is the implicit-function
// theorem's linear response (its error is second order in the perturbation; a re-solve to
// convergence changed no sigma by 1e-6 of itself on the shipped runs).
std::vector<double> NewtonStep(const ParamTable& table, const std::vector<ConditionedRun>& runs, const FitState& st,
                               const IdentifyConfig& config, const ceres::CRSMatrix& Z, const Eigen::MatrixXd& Gi) {
  std::vector<double> x = st.x, off = st.offsets;
  const Built b = BuildProblem(table, runs, st.noise, config, x.data(), &off);
  const int n = table.num_estimated(), N = b.columns(n);
  if (N != Gi.rows() || b.offset_column != st.problem.offset_column)
    throw std::logic_error("the calibration sensitivity: the re-built problem differs in its columns");
  std::vector<double> res;
  detail::EvaluateOrdered(b.problem.get(), b.data_blocks, b.parameters, config.solver.threads, &res, nullptr);
  if (static_cast<int>(res.size()) != Z.num_rows)
    throw std::logic_error("the calibration sensitivity: the re-built problem differs in its rows");
  Eigen::VectorXd g = Eigen::VectorXd::Zero(N), zrow(N);
  for (int i = 0; i < Z.num_rows; ++i) {
    detail::CrsRow(Z, i, &zrow);
    g += zrow * res[static_cast<std::size_t>(i)];
  }
  const Eigen::VectorXd dx = -Gi * g;
  if (!dx.allFinite()) throw NotIdentifiable("the calibration sensitivity: a step left the finite numbers");
  for (int j = 0; j < n; ++j) x[static_cast<std::size_t>(j)] += dx[j];
  return x;
}

}  // namespace

Eigen::MatrixXd CalibrationSensitivity(const std::vector<ConditionedRun>& runs, const CalibrationInput& calibration,
                                       const RobotConfig& reference, const IdentifyConfig& config, const FitState& st) {
  const CalibrationCovariance& cal = calibration.covariance;
  const int n = st.table.num_estimated();
  const auto m = static_cast<Eigen::Index>(cal.names.size());
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(n, m);
  const bool instruments = st.chord_instruments.num_rows > 0;
  const ceres::CRSMatrix& Z = instruments ? st.chord_instruments : st.jacobian;
  const Eigen::MatrixXd Gi = instruments ? st.chord_gain_inverse : NormalInverse(st.jacobian, st.problem.columns(n));
  std::vector<ConditionedRun> runs_c;  // the runs with the currents of a moved amplifier line
  for (Eigen::Index j = 0; j < m; ++j) {
    const std::string& name = cal.names[static_cast<std::size_t>(j)];
    const double sigma = std::sqrt(std::max(cal.covariance(j, j), 0.0));
    if (!(sigma > 0)) continue;
    // An entry the table holds or estimates is not the calibration's: moving it moves nothing.
    bool in_table = false;
    for (const auto& e : st.table.entries()) in_table = in_table || e.name == name;
    const bool amplifier = name.find(".amplifier.") != std::string::npos;
    if (in_table || (amplifier && config.current != CurrentSource::kDac)) continue;
    if (amplifier && (!calibration.logs || calibration.logs->size() != runs.size()))
      throw std::invalid_argument("the calibration sensitivity needs the runs' logs for the amplifier line");
    std::vector<double> moved[2];
    for (int side = 0; side < 2; ++side) {
      RobotConfig ref = reference;
      double* field = CalibrationEntry(ref.physical, name);
      if (!field) throw std::invalid_argument("'" + name + "' is no calibrated drive constant");
      *field += side == 0 ? sigma : -sigma;
      // The amplifier line acts through the currents the runs hold (their masks, with the rows
      // the pipeline dropped, stay); the other constants through the held model.
      if (amplifier) {
        if (runs_c.empty()) runs_c = runs;
        for (std::size_t r = 0; r < runs.size(); ++r)
          ConditionedCurrents((*calibration.logs)[r], ref, config, &runs_c[r].current_left_A, &runs_c[r].current_right_A);
      }
      moved[side] = NewtonStep(st.table.WithReference(ref.physical), amplifier ? runs_c : runs, st, config, Z, Gi);
    }
    for (int i = 0; i < n; ++i)
      S(i, j) = (moved[0][static_cast<std::size_t>(i)] - moved[1][static_cast<std::size_t>(i)]) / (2 * sigma);
  }
  return S;
}

}  // namespace wmrid::id::ee
