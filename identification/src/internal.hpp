// Pieces shared by the equation-error and output-error estimators (not installed API).
#pragma once

#include <ceres/ceres.h>

#include <string>
#include <vector>

#include "wmrid/identification/identify.hpp"

namespace wmrid::id::detail {

// Ceres options from the config (STYLE.md: never hard-coded).
ceres::Solver::Options SolverOptions(const SolverConfig& c, ceres::LinearSolverType linear_solver);
ceres::LinearSolverType ParseLinearSolver(const std::string& name);
std::string LinearSolverName(ceres::LinearSolverType t);

// Bounds from the parameter domains and the priors as one NormalPrior block.
void AddBoundsAndPriors(const ParamTable& table, double* x, ceres::Problem* problem);

// Identifiability of the estimated parameters from the Jacobian of `blocks` at x (columns of the
// parameter block only): relative (column-scaled) singular values, and, while some parameter's
// relative std exceeds max_relative_std, the weakest direction in named parameters and the
// parameter that dominates it (to be fixed). Returns the names to fix; fills directions, sv.
std::vector<std::string> Unidentifiable(ceres::Problem* problem, const std::vector<ceres::ResidualBlockId>& blocks,
                                        double* x, const ParamTable& table, double max_relative_std,
                                        std::vector<std::string>* directions, Eigen::VectorXd* singular_values);

// Covariance of the parameter block x (ceres::Covariance, SPARSE_QR with SuiteSparse). False if
// the covariance is rank deficient.
bool ParameterCovariance(ceres::Problem* problem, const double* x, int n, int threads, Eigen::MatrixXd* cov);

// Fills parameters, base, identified, identified_std, correlation, warnings of `r`.
void AssembleEstimates(const ParamTable& table, const std::vector<double>& x, const Eigen::MatrixXd& cov,
                       const RobotConfig& reference, const IdentifyConfig& config,
                       const std::vector<std::string>& dropped, IdentifyResult* r);

// Where the residuals of one data block come from: rows [a, b) of run `run`, `channels` residuals
// per row (row-major), the layout of ChunkResidual.
struct BlockLayout {
  int run, a, b, channels;
};
// Heteroscedasticity-and-autocorrelation-consistent (Newey-West, Bartlett weights over `lags`
// rows) covariance of the parameter block x: H^-1 (S + P) H^-1, with H = cov^-1 the information
// of the whole problem, A = J'J of the data blocks, P = H - A the priors' share, and
// S = sum over runs and channels of the lag-weighted products of the score terms J_k' r_k.
Eigen::MatrixXd SandwichCovariance(ceres::Problem* problem, const std::vector<ceres::ResidualBlockId>& blocks,
                                   const std::vector<BlockLayout>& layout, double* x, const Eigen::MatrixXd& cov,
                                   int lags);

void FillSolverReport(const ceres::Solver::Summary& s, const std::string& method, IdentifyResult* r);

}  // namespace wmrid::id::detail
