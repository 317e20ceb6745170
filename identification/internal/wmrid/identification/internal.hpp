// Pieces shared by the equation-error and output-error estimators (not installed API).
#pragma once

#include <ceres/crs_matrix.h>
#include <ceres/problem.h>
#include <ceres/solver.h>
#include <ceres/types.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "wmrid/identification/identify.hpp"

namespace wmrid::id::detail {

// Ceres options from the config (STYLE.md: never hard-coded).
ceres::Solver::Options SolverOptions(const SolverConfig& c, ceres::LinearSolverType linear_solver);
std::string LinearSolverName(ceres::LinearSolverType t);

// Bounds from the parameter domains and the priors as one NormalPrior block.
void AddBoundsAndPriors(const ParamTable& table, double* x, ceres::Problem* problem);

// Covariance of the parameter block x (ceres::Covariance, SPARSE_QR with SuiteSparse). False if
// the covariance is rank deficient.
bool ParameterCovariance(ceres::Problem* problem, const double* x, int n, int threads, Eigen::MatrixXd* cov);

// F^-1 of a symmetric information matrix (J'J), by the eigen decomposition of its unit-diagonal
// scaling; false if F is not positive definite or its reciprocal condition number (scaled) is
// below ceres::Covariance's default 1e-14. For a problem whose Jacobian is one dense parameter
// block (the equation error), the covariance ceres::Covariance computes by a sparse QR of the
// whole Jacobian, from the J'J the sandwich forms anyway (test: InverseFisher.MatchesCeresCovariance).
bool InverseFisher(const Eigen::MatrixXd& fisher, Eigen::MatrixXd* inverse);

// A rigid load's central inertia J - F^2 / m_E is positive: with the swing inertia J held and m_E,
// F free, an estimate below m_E = F^2 / J is impossible. If x (parameter block of `problem`) is
// below it, puts load.mass_kg on that bound (a lower bound of the problem, x moved onto it), says
// so in *note and returns true: solve again (F moves little, it is far better determined).
bool PutLoadMassOnItsBound(const ParamTable& table, std::vector<double>* x, ceres::Problem* problem, std::string* note);

// Fills parameters, base, identified, identified_std, correlation of `r` and appends to its warnings.
void AssembleEstimates(const ParamTable& table, const std::vector<double>& x, const Eigen::MatrixXd& cov,
                       const RobotConfig& reference, const IdentifyConfig& config,
                       const std::vector<std::string>& dropped, FitResult* r);

// Where the residuals of one data block come from: rows [a, b) of run `run`, `channels` residuals
// per row (row-major), the layout of ChunkResidual.
struct BlockLayout {
  int run, a, b, channels;
};

// Residuals (and, when asked, the Jacobian of parameter block x) over the data blocks, in that
// order, then every other residual block of the problem (the priors), on `threads` threads.
void EvaluateOrdered(ceres::Problem* problem, const std::vector<ceres::ResidualBlockId>& blocks, double* x, int threads,
                     std::vector<double>* residuals, ceres::CRSMatrix* jacobian);
// The same with the Jacobian's columns over several parameter blocks, in that order (the equation
// error's parameters, then its per-run nuisance parameters).
void EvaluateOrdered(ceres::Problem* problem, const std::vector<ceres::ResidualBlockId>& blocks,
                     const std::vector<double*>& parameters, int threads, std::vector<double>* residuals,
                     ceres::CRSMatrix* jacobian);
// What EvaluateOrdered gives, evaluated by the residual blocks' cost functions directly on
// `threads` threads, the same values (equation_error_normal.cpp); false (outputs untouched) where
// Ceres must evaluate: a loss function, a manifold, a constant parameter block, a block that fails.
bool EvaluateDirect(ceres::Problem* problem, const std::vector<ceres::ResidualBlockId>& blocks,
                    const std::vector<double*>& parameters, int threads, std::vector<double>* residuals,
                    ceres::CRSMatrix* jacobian);

// What the Jacobian at the solution says about the parameter block x: the Fisher information
// F = J'J of every residual block (data and priors, with the loss applied), and the "meat" of the
// sandwich covariance F^-1 M F^-1, M = S + P: P = J'J of the priors, and S the
// heteroscedasticity-and-autocorrelation-consistent covariance of the score: per run, the score
// terms g_k = sum over the channels of J_kc' r_kc of row k, and their products over `lags` rows
// with flat-top (trapezoid) weights, clipped to positive semi-definite. lags = 0: M = F.
// With instruments Z (rows as EvaluateOrdered's, of the same problem built on instrument data):
// "fisher" is G = Z'J over the data rows plus P (not symmetric), the scores are z_k r_k, and the
// instrumental-variables covariance is G^-1 M G^-T (lags = 0: M = Z'Z + P).
// swing_scores: the part of meat from the swing rows (their scores, and their Z'Z in a cluster on
// the leverage fallback; zero with lags = 0), for an estimator that models that part instead (the
// equation error's swing quantization).
struct Information {
  Eigen::MatrixXd fisher, meat, swing_scores;
};
Information ComputeInformation(ceres::Problem* problem, const std::vector<ceres::ResidualBlockId>& blocks,
                               const std::vector<BlockLayout>& layout, double* x, int n, int lags,
                               const ceres::CRSMatrix* instruments = nullptr, int threads = 1);
Information ComputeInformation(ceres::Problem* problem, const std::vector<ceres::ResidualBlockId>& blocks,
                               const std::vector<BlockLayout>& layout, const std::vector<double*>& parameters, int n,
                               int lags, const ceres::CRSMatrix* instruments = nullptr, int threads = 1);
// Row i of a CRS matrix as a dense vector of its columns.
void CrsRow(const ceres::CRSMatrix& J, int i, Eigen::VectorXd* row);

// The same from a Jacobian and residuals already evaluated (EvaluateOrdered).
Information ComputeInformation(const ceres::CRSMatrix& J, const std::vector<double>& res,
                               const std::vector<BlockLayout>& layout, int n, int lags,
                               const ceres::CRSMatrix* instruments = nullptr);

// The information of the first n of its columns with the rest (nuisance parameters) estimated
// alongside: with G = [Gxx Gxd; Gdx Gdd] (fisher) and L = [I, -Gxd Gdd^-1], fisher the Schur
// complement S = Gxx - Gxd Gdd^-1 Gdx and meat L M L' (swing_scores likewise), so that
// S^-1 (L M L') S^-T is the top left n x n block of G^-1 M G^-T, the sandwich of all columns.
// Nuisance columns without information (a zero diagonal of Gdd) are left out. Identity for n =
// fisher.rows().
Information Marginal(const Information& full, int n);

// Marginal relative std sqrt(diag(F^-1)) / |x| of the estimated parameters (infinite along
// directions F does not determine).
Eigen::VectorXd MarginalRelativeStd(const Eigen::MatrixXd& fisher, const double* x, const ParamTable& table);

// Identifiability of the estimated parameters from the information at x: relative
// (column-scaled) singular values of J, and, while the information is singular or some
// parameter's relative std (of the sandwich) exceeds max_relative_std, the weakest direction in
// named parameters and the parameter that dominates it (to be fixed). Returns the names to fix;
// fills directions, singular_values.
std::vector<std::string> Unidentifiable(const Information& info, const double* x, const ParamTable& table,
                                        double max_relative_std, std::vector<std::string>* directions,
                                        Eigen::VectorXd* singular_values);

void FillSolverReport(const ceres::Solver::Summary& s, const std::string& method, FitResult* r);

}  // namespace wmrid::id::detail
