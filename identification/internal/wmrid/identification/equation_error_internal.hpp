// Pieces of the equation-error estimator shared by its translation units (not installed API).
//
// The residual rows are a template on the scalar type, defined in equation_error_rows.hpp and
// instantiated in two translation units of their own: for double (equation_error_rows_double.cpp)
// and for the Jet of the residual blocks (equation_error_rows_jet.cpp). Everything else sees the
// declarations below only, so no other translation unit compiles the model's Jet arithmetic.
#pragma once

#include <ceres/jet.h>

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "internal.hpp"
#include "wmrid/identification/identify.hpp"

namespace wmrid::id::ee {

// Jet width of the residual blocks: the 8 estimated parameters of the default config in one pass,
// a run's swing offset in a second (bench EquationErrorShipped: faster than one 9-wide pass).
constexpr int kJetWidth = 8;
using Jet = ceres::Jet<double, kJetWidth>;
// With at most 4 estimated parameters (a load-free log once the load's columns are fixed) the
// blocks use 4-wide Jets: the same derivatives, half the arithmetic.
constexpr int kNarrowJetWidth = 4;
using NarrowJet = ceres::Jet<double, kNarrowJetWidth>;

// Raw residuals of the rows k in [lo, hi) of `run` (see identify.hpp) at the estimated
// parameters x: e[c][k - lo], c = left, right, swing; the swing angle is the logged one less the
// run's swing offset [rad]. Rows outside the masks are left at zero.
// Flattened (equation_error_rows.hpp says why): the attribute is on this first declaration too,
// since GCC takes a function template's attributes from the declaration the instantiation sees.
template <typename T>
[[gnu::flatten]] void RawRows(const ParamTable& table, const T* x, const T& swing_offset, const ConditionedRun& run,
                              int lo, int hi, std::vector<T> e[3]);
extern template void RawRows<double>(const ParamTable&, const double*, const double&, const ConditionedRun&, int, int,
                                     std::vector<double>[3]);
extern template void RawRows<Jet>(const ParamTable&, const Jet*, const Jet&, const ConditionedRun&, int, int,
                                  std::vector<Jet>[3]);
extern template void RawRows<NarrowJet>(const ParamTable&, const NarrowJet*, const NarrowJet&, const ConditionedRun&,
                                        int, int, std::vector<NarrowJet>[3]);

// Whitened innovation at row k from raw residuals e (indexed from lo) and the AR model; ok(j)
// tells whether row j is used. Near a gap the lower-order predictors take over.
template <typename T, typename Ok>
T Whiten(const std::vector<T>& e, int lo, int k, const ChannelNoise& nz, Ok ok) {
  int h = 0;
  while (h < nz.order() && k - h - 1 >= lo && ok(k - h - 1)) ++h;
  T w = e[static_cast<std::size_t>(k - lo)];
  for (int i = 1; i <= h; ++i) w -= T(nz.phi[static_cast<std::size_t>(h)][static_cast<std::size_t>(i - 1)]) *
                                    e[static_cast<std::size_t>(k - i - lo)];
  return w / T(nz.sigma[static_cast<std::size_t>(h)]);
}

// One residual block: the whitened residuals of rows [a, b) of one run, all channels, at the
// estimated parameters x and the run's swing offset [rad]: with_offset, the second parameter
// block; else 0. `history` rows before a feed the AR whitening.
struct ChunkResidual {
  const ParamTable* table;
  const ConditionedRun* run;
  const RunNoise* noise;
  int a, b, history;
  bool with_offset;

  template <typename T>
  bool operator()(T const* const* x, T* residuals) const;

  static ceres::CostFunction* Create(const ParamTable* table, const ConditionedRun* run, const RunNoise* noise,
                                     int a, int b, bool with_offset);
};
extern template bool ChunkResidual::operator()<double>(double const* const*, double*) const;
extern template bool ChunkResidual::operator()<Jet>(Jet const* const*, Jet*) const;
extern template bool ChunkResidual::operator()<NarrowJet>(NarrowJet const* const*, NarrowJet*) const;

// The equation-error problem over all runs: one residual block per chunk of rows, bounds and
// priors.
struct Built {
  std::unique_ptr<ceres::Problem> problem;
  std::vector<ceres::ResidualBlockId> data_blocks;
  std::vector<detail::BlockLayout> layout;  // one per data block
  int residuals = 0;
  // The parameter blocks in the order of the Jacobian's columns: x, then the swing offsets of the
  // runs that have one (offset_column: its column, or -1).
  std::vector<double*> parameters;
  std::vector<int> offset_column;
  // Columns of the Jacobian: the estimated parameters and the swing offsets.
  int columns(int num_estimated) const { return num_estimated + static_cast<int>(parameters.size()) - 1; }
};
// offsets: one per run (held at 0 for runs without HasOffset). x and offsets must outlive it.
Built BuildProblem(const ParamTable& table, const std::vector<ConditionedRun>& runs,
                   const std::vector<RunNoise>& noise, const IdentifyConfig& config, double* x,
                   std::vector<double>* offsets);

// The runs whose swing offset is estimated (config.swing_offset): those with a logged swing.
inline bool HasOffset(const ConditionedRun& run, const IdentifyConfig& config) { return config.swing_offset && run.swing; }

// A swing offset starts at the mean logged angle (the pendulum swings about its rest) and stays
// within kSwingOffsetRange of it: where the data cannot tell the offset (a first moment near zero
// takes the angle out of the equation) it would wander off to a pendulum upside down.
constexpr double kSwingOffsetRange = 0.2;  // rad
double SwingOffsetStart(const ConditionedRun& run);

// Swing rate and acceleration at row j of the angles z sampled every T seconds (see
// condition_runs.cpp); SwingDifferences for every row.
void SwingDifferenceAt(const std::vector<double>& z, double T, std::size_t j, double* u7, double* a7);
void SwingDifferences(const std::vector<double>& z, double T, std::vector<double>* u7, std::vector<double>* a7);

// The swing the model predicts for a run, free of the swing encoder's quantization (the swing
// rows' instruments; swing_instruments.cpp), as logged: offset added back.
std::vector<double> SimulatedSwing(const ConditionedRun& run, const RobotParams<double>& p, double offset);

// The swing rows' part of the sandwich's meat from the swing encoder's quantization, over Z's
// columns, at parameters x and the runs' offsets (swing_instruments.cpp).
Eigen::MatrixXd SwingQuantizationMeat(const ParamTable& table, const std::vector<double>& x,
                                      const std::vector<double>& offsets, const std::vector<ConditionedRun>& runs,
                                      const std::vector<RunNoise>& noise,
                                      const std::vector<detail::BlockLayout>& layout, const ceres::CRSMatrix& Z);

// The conditioned currents of a log alone (ConditionedRun::current_left_A, current_right_A, the
// same values): what a change of the amplifier lines moves (condition_runs.cpp).
void ConditionedCurrents(const RunLog& log, const RobotConfig& ref, const IdentifyConfig& config,
                         std::vector<double>* left, std::vector<double>* right);

// The whole series of raw residuals (NaN where unused) whitened by its AR model.
std::vector<double> WhitenAll(const std::vector<double>& raw, const ChannelNoise& nz);

// The equation-error estimate as it goes through the stages of EstimateEquationError
// (equation_error.cpp, instrumental_variables.cpp). The problem's parameter blocks point into x
// and offsets: a FitState is not moved while it holds a problem.
struct FitState {
  explicit FitState(ParamTable t) : table(std::move(t)) {}
  ParamTable table;                     // what is estimated (parameters found unidentifiable are fixed)
  std::vector<double> x;                // the estimated parameters, in table order
  std::vector<double> offsets;          // per run: its swing offset [rad] (0 where none is estimated)
  std::vector<RunNoise> noise;          // per run: the residuals' noise model
  std::vector<std::string> dropped;     // fixed as not identifiable, in that order
  std::vector<std::string> directions;  // why, one line each
  std::vector<std::string> warnings;
  Eigen::VectorXd singular_values;      // of the column-scaled Jacobian, last least-squares solve
  int iterations = 0;                   // solver iterations over all solves
  ceres::Solver::Summary summary;       // the last least-squares solve
  Built problem;                        // over the logged runs
  detail::Information info_full, info;  // at the least-squares estimate: all columns; x alone
  ceres::CRSMatrix jacobian;            // of `problem` at x_at_jacobian and offsets_at_jacobian
  std::vector<double> x_at_jacobian, offsets_at_jacobian;
  std::vector<double> residuals_at_jacobian;  // of `problem` there
  Eigen::MatrixXd cov_full, cov;        // covariance of all columns; of x
  std::string estimator, bound_note;
  // Least squares by SolveNormalEquations: without a robust loss, with the normal-equations solver
  // asked for (solver.normal_equations, DENSE_NORMAL_CHOLESKY) and no instrumental refinement,
  // whose chord steps start from Ceres's least-squares estimate (the goldens hold its iterations).
  bool normal_equations = false;
  // The instrumental-variables refinement's instruments Z (rows as `jacobian`'s) and G^-1, G = Z'J
  // at the refined estimate, where it gave the estimate (CalibrationSensitivity's Newton step on
  // Z'r = 0). Unset (no rows) where least squares gave it.
  ceres::CRSMatrix chord_instruments;
  Eigen::MatrixXd chord_gain_inverse;
};

// Stages of EstimateEquationError, in order (equation_error.cpp unless noted).
// The parameter table, the analytic noise and the starting values.
FitState StartFit(const std::vector<ConditionedRun>& runs, const RobotConfig& reference, const IdentifyConfig& config);
// A first, loosely converged solve under the analytic noise, then per run and channel the AR noise
// of its residuals (config.ar_order > 0).
void FitNoiseModel(const std::vector<ConditionedRun>& runs, const IdentifyConfig& config, FitState* st);
// The runs as if the robot had followed its reference (where the log has one): what the
// reference excites.
std::vector<ConditionedRun> ReferenceRuns(const std::vector<ConditionedRun>& runs);
// Least squares with its identifiability loop: solve, fix what the data cannot determine (by the
// sandwich's relative std) or what only the controller's corrections excite, solve again.
void SolveLeastSquares(const std::vector<ConditionedRun>& runs, const std::vector<ConditionedRun>& by_reference,
                       const IdentifyConfig& config, FitState* st);
// The load's mass onto its physical bound where the estimate is below it, and solve again.
void RespectLoadMassBound(const std::vector<ConditionedRun>& runs, const IdentifyConfig& config, FitState* st);
// The least-squares sandwich covariance F^-1 M F^-1 (cov_full, cov).
void LeastSquaresCovariance(const IdentifyConfig& config, FitState* st);
// Instrumental-variables refinement of the least-squares estimate (instrumental_variables.cpp).
// Returns the parameters the instruments leave undetermined (at most one: fix it and fit again).
std::vector<std::string> RefineWithInstruments(const std::vector<ConditionedRun>& runs,
                                               const std::vector<ConditionedRun>& by_reference,
                                               const RobotConfig& reference, const IdentifyConfig& config,
                                               FitState* st);
// The sensitivity S = d x / d c of the final estimate to each calibration entry (a row per
// estimated parameter, a column per calibration.covariance.names), by central differences at
// c +- sigma_c: for each, the runs re-conditioned (amplifier entries, DAC current) or the held
// model moved (the other entries), and the final estimator's moment equations (Z'r = 0 with the
// instruments, J'r = 0 by least squares) solved again by one Newton step from the estimate, with the
// noise model, the instruments and G held (calibration_sensitivity.cpp).
Eigen::MatrixXd CalibrationSensitivity(const std::vector<ConditionedRun>& runs, const CalibrationInput& calibration,
                                       const RobotConfig& reference, const IdentifyConfig& config, const FitState& st);
// Fixes the named parameters at their starting values and restarts x and the offsets.
void FixParameters(const std::vector<std::string>& names, const std::vector<ConditionedRun>& runs,
                   const IdentifyConfig& config, FitState* st);
// The result in named parameters, the per-run swing offsets and residuals.
FitResult AssembleFit(const std::vector<ConditionedRun>& runs, const RobotConfig& reference,
                      const IdentifyConfig& config, const FitState& st);

// Helpers of the stages.
// The least-squares solve of a built problem: by the normal equations accumulated per residual
// block (SolveNormalEquations) where `normal_equations`, else by Ceres.
ceres::Solver::Summary Solve(const Built& b, const IdentifyConfig& config, bool normal_equations);
// Levenberg-Marquardt on J'J and J'r accumulated per residual block on config.solver.threads
// threads, in the blocks' order (equation_error_normal.cpp). A failed summary where a block has a
// loss function (NormalEquationsApply: whether none has).
ceres::Solver::Summary SolveNormalEquations(const Built& b, const IdentifyConfig& config);
bool NormalEquationsApply(const Built& b);
// Whether the fit refines its least squares by instrumental variables (config.instruments, and
// runs with references or a swing to instrument).
bool UsesInstruments(const std::vector<ConditionedRun>& runs, const IdentifyConfig& config);
// The swing rows' part of info's meat from the swing encoder's quantization (SwingQuantizationMeat)
// in place of their scores' kernel estimate; `rows` are J's or the instruments', `at` the
// parameters. No change with hac_lags 0 or swing_covariance: kernel.
void ModelSwingMeat(const std::vector<ConditionedRun>& runs, const IdentifyConfig& config, const FitState& st,
                    const ceres::CRSMatrix& rows, const std::vector<double>& at, detail::Information* info);
// The least-squares information at x and the offsets (info_full, info, jacobian).
void LeastSquaresInformation(const std::vector<ConditionedRun>& runs, const IdentifyConfig& config, FitState* st);

}  // namespace wmrid::id::ee
