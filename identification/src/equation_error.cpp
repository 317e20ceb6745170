// Equation-error estimation (see identify.hpp for the method): the stages of
// EstimateEquationError over an explicit FitState (equation_error_internal.hpp).
#include <ceres/crs_matrix.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "equation_error_internal.hpp"
#include "wmrid/identification/identify.hpp"

namespace wmrid::id {
namespace ee {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void RestartOffsets(const std::vector<ConditionedRun>& runs, const IdentifyConfig& config, FitState* st) {
  for (std::size_t r = 0; r < runs.size(); ++r)
    if (HasOffset(runs[r], config)) st->offsets[r] = SwingOffsetStart(runs[r]);
}

Built BuildOrThrow(const std::vector<ConditionedRun>& runs, const IdentifyConfig& config, FitState* st) {
  Built b = BuildProblem(st->table, runs, st->noise, config, st->x.data(), &st->offsets);
  if (b.data_blocks.empty())
    throw NotIdentifiable("no sample is usable: the robot never moves faster than min_contact_speed_mps and no swing is logged");
  return b;
}

int SolverIterations(const ceres::Solver::Summary& s) {
  return s.iterations.empty() ? 0 : static_cast<int>(s.iterations.size()) - 1;
}

// The parameters the reference alone leaves undetermined (relative std above max_relative_std,
// from the information of the same problem on the reference's motion and the currents the model
// needs for it, same noise weights) while the logged motion determines them 3 times better: they
// are excited only by the controller's corrections. Appends the reasons to st->directions.
std::vector<std::string> ExcitedOnlyByCorrections(const std::vector<ConditionedRun>& by_reference,
                                                  const IdentifyConfig& config, FitState* st) {
  std::vector<std::string> fix;
  const ParamTable& table = st->table;
  Built br = BuildProblem(table, by_reference, st->noise, config, st->x.data(), &st->offsets);
  if (br.data_blocks.empty()) return fix;
  std::vector<double> r_ref;
  ceres::CRSMatrix Jr;
  detail::EvaluateOrdered(br.problem.get(), br.data_blocks, br.parameters, config.solver.threads, &r_ref, &Jr);
  const Eigen::MatrixXd Fr =
      detail::Marginal(detail::ComputeInformation(Jr, r_ref, br.layout, br.columns(table.num_estimated()), 0),
                       table.num_estimated())
          .fisher;
  const Eigen::VectorXd ref_rel = detail::MarginalRelativeStd(Fr, st->x.data(), table);
  const Eigen::VectorXd log_rel = detail::MarginalRelativeStd(st->info.fisher, st->x.data(), table);
  for (int j = 0; j < table.num_estimated(); ++j) {
    if (!(ref_rel[j] > config.max_relative_std && ref_rel[j] > 3 * log_rel[j])) continue;
    const auto& e = table.entries()[static_cast<std::size_t>(table.estimated()[static_cast<std::size_t>(j)])];
    std::ostringstream os;
    os.precision(2);
    os << e.name << ": not excited by the logs' references, only by the controller's corrections (relative std "
       << ref_rel[j] << " from the reference motion against " << log_rel[j] << " from the logged motion)";
    st->directions.push_back(os.str());
    fix.push_back(e.name);
  }
  return fix;
}

}  // namespace

ceres::Solver::Summary Solve(const Built& b, const IdentifyConfig& config, bool normal_equations) {
  if (normal_equations) return SolveNormalEquations(b, config);
  ceres::Solver::Options o = detail::SolverOptions(config.solver, config.solver.linear_solver);
  ceres::Solver::Summary s;
  ceres::Solve(o, b.problem.get(), &s);
  return s;
}

bool UsesInstruments(const std::vector<ConditionedRun>& runs, const IdentifyConfig& config) {
  const bool any_reference = std::any_of(runs.begin(), runs.end(), [](const ConditionedRun& r) { return r.has_reference(); });
  const bool any_swing = std::any_of(runs.begin(), runs.end(), [](const ConditionedRun& r) { return r.swing; });
  return config.instruments == Instruments::kReference && (any_reference || any_swing);
}

FitState StartFit(const std::vector<ConditionedRun>& runs, const RobotConfig& reference, const IdentifyConfig& config) {
  FitState st(ParamTable(reference.physical, config.parameters, config.distribution));
  if (st.table.num_estimated() == 0) throw std::invalid_argument("the config estimates no parameter");
  for (const auto& r : runs) st.noise.push_back(AnalyticNoise(r));
  st.x = st.table.InitialValues();
  // The runs' swing offsets (HasOffset), nuisance parameters estimated with x: columns after x's
  // in every Jacobian (Built::offset_column), marginalized out of what is reported of x
  // (detail::Marginal).
  st.offsets.assign(runs.size(), 0.0);
  RestartOffsets(runs, config, &st);
  st.estimator = "least squares";
  st.normal_equations = config.solver.normal_equations && config.robust_loss == RobustLoss::kNone &&
                        config.solver.linear_solver == ceres::DENSE_NORMAL_CHOLESKY && !UsesInstruments(runs, config);
  return st;
}

void FitNoiseModel(const std::vector<ConditionedRun>& runs, const IdentifyConfig& config, FitState* st) {
  Built b1 = BuildOrThrow(runs, config, st);
  // Only the residuals' correlation is taken from this pass: it stops at 1e-6 relative changes.
  IdentifyConfig loose = config;
  loose.solver.function_tolerance = std::max(config.solver.function_tolerance, 1e-6);
  loose.solver.parameter_tolerance = std::max(config.solver.parameter_tolerance, 1e-6);
  const ceres::Solver::Summary s1 = Solve(b1, loose, st->normal_equations);
  if (!s1.IsSolutionUsable()) throw NotIdentifiable("the first equation-error pass failed: " + s1.message);
  st->iterations += SolverIterations(s1);
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const RawResiduals raw = EvaluateRaw(st->table, st->x, runs[r], st->offsets[r]);
    st->noise[r].channel[0] = FitArNoise(raw.left, config.ar_order, runs[r].wheel_residual_std[0]);
    st->noise[r].channel[1] = FitArNoise(raw.right, config.ar_order, runs[r].wheel_residual_std[1]);
    st->noise[r].channel[2] = FitArNoise(raw.swing, config.ar_order, runs[r].swing_residual_std_Nm);
  }
}

// In closed loop, motion the reference does not ask for (a turn on a straight line) comes from the
// controller correcting the floor disturbance; it makes the current and the residual correlated,
// so a parameter excited only by it is biased however long the log.
std::vector<ConditionedRun> ReferenceRuns(const std::vector<ConditionedRun>& runs) {
  std::vector<ConditionedRun> by_reference;
  for (const ConditionedRun& r : runs) {
    by_reference.push_back(r);
    if (!r.has_reference()) continue;
    ConditionedRun& c = by_reference.back();
    c.wheel_rate_left_radps = r.reference_wheel_rate_left_radps;
    c.wheel_rate_right_radps = r.reference_wheel_rate_right_radps;
    c.wheel_accel_left_radps2 = r.reference_wheel_accel_left_radps2;
    c.wheel_accel_right_radps2 = r.reference_wheel_accel_right_radps2;
    c.current_left_A = r.reference_current_left_A;
    c.current_right_A = r.reference_current_right_A;
  }
  return by_reference;
}

void FixParameters(const std::vector<std::string>& names, const std::vector<ConditionedRun>& runs,
                   const IdentifyConfig& config, FitState* st) {
  std::vector<double> keep;
  ParamTable next = st->table;
  for (const auto& name : names) {
    for (const auto& e : st->table.entries())
      if (e.name == name) next = next.WithFixed(name, e.value);
    st->dropped.push_back(name);
  }
  for (int e : next.estimated()) {
    const auto& est = st->table.estimated();
    const auto it = std::find(est.begin(), est.end(), e);
    keep.push_back(st->x[static_cast<std::size_t>(it - est.begin())]);
  }
  st->table = next;
  st->x = keep;
  RestartOffsets(runs, config, st);
  if (st->table.num_estimated() == 0) {
    std::string list;
    for (const auto& d : st->directions) list += "\n  " + d;
    throw NotIdentifiable("no estimated parameter is determined by these data:" + list);
  }
}

void ModelSwingMeat(const std::vector<ConditionedRun>& runs, const IdentifyConfig& config, const FitState& st,
                    const ceres::CRSMatrix& rows, const std::vector<double>& at, detail::Information* info) {
  if (config.hac_lags <= 0 || !config.swing_quantization_covariance) return;
  info->meat +=
      SwingQuantizationMeat(st.table, at, st.offsets, runs, st.noise, st.problem.layout, rows) - info->swing_scores;
}

namespace {

// The information of st->problem from st->jacobian and its residuals r_ls at st->x.
void InformationAtJacobian(const std::vector<ConditionedRun>& runs, const IdentifyConfig& config,
                           const std::vector<double>& r_ls, FitState* st) {
  st->x_at_jacobian = st->x;
  st->offsets_at_jacobian = st->offsets;
  st->info_full = detail::ComputeInformation(st->jacobian, r_ls, st->problem.layout,
                                             st->problem.columns(st->table.num_estimated()), config.hac_lags);
  ModelSwingMeat(runs, config, *st, st->jacobian, st->x, &st->info_full);
  st->info = detail::Marginal(st->info_full, st->table.num_estimated());
}

// Whether the columns of these estimated parameters are zero in every row of st->jacobian (the
// load's on load-free runs: they move no residual) and no swing offset is estimated beside them.
bool DeadColumns(const std::vector<std::string>& names, const FitState& st) {
  if (st.problem.parameters.size() != 1) return false;
  std::vector<char> dead(static_cast<std::size_t>(st.jacobian.num_cols), 0);
  for (int j = 0; j < st.table.num_estimated(); ++j) {
    const auto& e = st.table.entries()[static_cast<std::size_t>(st.table.estimated()[static_cast<std::size_t>(j)])];
    dead[static_cast<std::size_t>(j)] = std::find(names.begin(), names.end(), e.name) != names.end();
  }
  for (std::size_t q = 0; q < st.jacobian.values.size(); ++q)
    if (dead[static_cast<std::size_t>(st.jacobian.cols[q])] && st.jacobian.values[q] != 0) return false;
  return true;
}

// st->jacobian without the columns of the parameters FixParameters dropped (`kept`: the old
// column of each new one).
void DropColumns(const std::vector<int>& kept, FitState* st) {
  ceres::CRSMatrix& J = st->jacobian;
  std::vector<int> to(static_cast<std::size_t>(J.num_cols), -1);
  for (std::size_t c = 0; c < kept.size(); ++c) to[static_cast<std::size_t>(kept[c])] = static_cast<int>(c);
  std::size_t out = 0;
  int row_start = 0;
  for (int i = 0; i < J.num_rows; ++i) {
    const int a = J.rows[static_cast<std::size_t>(i)], b = J.rows[static_cast<std::size_t>(i) + 1];
    J.rows[static_cast<std::size_t>(i)] = row_start;
    for (int q = a; q < b; ++q) {
      const int c = to[static_cast<std::size_t>(J.cols[static_cast<std::size_t>(q)])];
      if (c < 0) continue;
      J.cols[out] = c;
      J.values[out] = J.values[static_cast<std::size_t>(q)];
      ++out;
    }
    row_start = static_cast<int>(out);
  }
  J.rows[static_cast<std::size_t>(J.num_rows)] = row_start;
  J.cols.resize(out);
  J.values.resize(out);
  J.num_cols = static_cast<int>(kept.size());
}

}  // namespace

void LeastSquaresInformation(const std::vector<ConditionedRun>& runs, const IdentifyConfig& config, FitState* st) {
  detail::EvaluateOrdered(st->problem.problem.get(), st->problem.data_blocks, st->problem.parameters,
                          config.solver.threads, &st->residuals_at_jacobian, &st->jacobian);
  InformationAtJacobian(runs, config, st->residuals_at_jacobian, st);
}

void SolveLeastSquares(const std::vector<ConditionedRun>& runs, const std::vector<ConditionedRun>& by_reference,
                       const IdentifyConfig& config, FitState* st) {
  const bool any_reference = std::any_of(runs.begin(), runs.end(), [](const ConditionedRun& r) { return r.has_reference(); });
  std::vector<int> kept;  // after a round that fixed only parameters with zero columns: the columns left
  for (int round = 0;; ++round) {
    st->problem = BuildOrThrow(runs, config, st);
    if (kept.empty()) {
      st->summary = Solve(st->problem, config, st->normal_equations);
      st->iterations += SolverIterations(st->summary);
      if (!st->summary.IsSolutionUsable()) throw NotIdentifiable("the equation-error solve failed: " + st->summary.message);
      LeastSquaresInformation(runs, config, st);
    } else {
      // The fixed columns moved no residual: the solution of the others is the one at hand, and so
      // are their Jacobian columns and the residuals.
      DropColumns(kept, st);
      InformationAtJacobian(runs, config, st->residuals_at_jacobian, st);
      kept.clear();
    }
    Eigen::VectorXd sv;
    std::vector<std::string> fix =
        detail::Unidentifiable(st->info, st->x.data(), st->table, config.max_relative_std, &st->directions, &sv);
    st->singular_values = sv;
    if (fix.empty() && any_reference) fix = ExcitedOnlyByCorrections(by_reference, config, st);
    if (fix.empty()) return;
    const bool dead = st->normal_equations && DeadColumns(fix, *st);
    const ParamTable before = st->table;
    FixParameters(fix, runs, config, st);
    if (dead)
      for (int e : st->table.estimated())
        kept.push_back(static_cast<int>(std::find(before.estimated().begin(), before.estimated().end(), e) -
                                        before.estimated().begin()));
    if (round > 20) throw NotIdentifiable("identifiability analysis did not settle");
  }
}

// A rigid load's central inertia J - F^2 / m_E is positive: with the swing inertia J held and
// m_E, F free, an estimate below m_E = F^2 / J is impossible. Put the load's mass on that bound
// (F moves little: it is far better determined) and solve again.
void RespectLoadMassBound(const std::vector<ConditionedRun>& runs, const IdentifyConfig& config, FitState* st) {
  for (int attempt = 0; attempt < 3; ++attempt) {
    if (!detail::PutLoadMassOnItsBound(st->table, &st->x, st->problem.problem.get(), &st->bound_note)) break;
    st->summary = Solve(st->problem, config, st->normal_equations);
    if (!st->summary.IsSolutionUsable()) throw NotIdentifiable("the equation-error solve failed: " + st->summary.message);
    LeastSquaresInformation(runs, config, st);
  }
}

// F = J'J is formed with the meat; its inverse is what ceres::Covariance (SuiteSparse QR) gives for
// this one dense parameter block, without a QR of the whole Jacobian.
void LeastSquaresCovariance(const IdentifyConfig& config, FitState* st) {
  if (!detail::InverseFisher(st->info_full.fisher, &st->cov_full))
    throw NotIdentifiable("the covariance is rank deficient at the solution");
  if (config.hac_lags > 0) st->cov_full = st->cov_full * st->info_full.meat * st->cov_full;
  const int n = st->table.num_estimated();
  st->cov = st->cov_full.topLeftCorner(n, n);
}

FitResult AssembleFit(const std::vector<ConditionedRun>& runs, const RobotConfig& reference,
                      const IdentifyConfig& config, const FitState& st) {
  FitResult res;
  res.singular_values = st.singular_values;
  res.warnings = st.warnings;
  res.method = Method::kEquationError;
  res.current = config.current;
  res.directions = st.directions;
  res.noise = st.noise;
  detail::FillSolverReport(st.summary, "equation-error", &res);
  res.solver.iterations = st.iterations;
  res.solver.residuals = st.problem.residuals;
  res.solver.residual_blocks = static_cast<int>(st.problem.data_blocks.size());
  res.solver.estimator = st.estimator;
  detail::AssembleEstimates(st.table, st.x, st.cov, reference, config, st.dropped, &res);
  if (!st.bound_note.empty()) res.warnings.push_back(st.bound_note);
  res.swing_offset_rad.assign(runs.size(), kNaN);
  res.swing_offset_std_rad.assign(runs.size(), kNaN);
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const int j = st.problem.offset_column[r];
    if (j < 0 || j >= st.cov_full.rows()) continue;
    res.swing_offset_rad[r] = st.offsets[r];
    res.swing_offset_std_rad[r] = std::sqrt(std::max(st.cov_full(j, j), 0.0));
  }
  for (std::size_t r = 0; r < runs.size(); ++r) {
    RawResiduals raw = EvaluateRaw(st.table, st.x, runs[r], st.offsets[r]);
    res.whitened[0].push_back(WhitenAll(raw.left, st.noise[r].channel[0]));
    res.whitened[1].push_back(WhitenAll(raw.right, st.noise[r].channel[1]));
    res.whitened[2].push_back(WhitenAll(raw.swing, st.noise[r].channel[2]));
    res.residuals.push_back(std::move(raw));
  }
  return res;
}

}  // namespace ee

// Passes: least squares with its identifiability loop, then the instrumental variables; a
// parameter the instruments leave undetermined is fixed and the whole fit repeated.
namespace {

FitResult EstimateWith(const std::vector<ConditionedRun>& runs, const RobotConfig& reference, const IdentifyConfig& config,
                   const CalibrationInput* calibration) {
  const auto t0 = std::chrono::steady_clock::now();
  ee::FitState st = ee::StartFit(runs, reference, config);
  if (config.ar_order > 0) ee::FitNoiseModel(runs, config, &st);
  const std::vector<ConditionedRun> by_reference = ee::ReferenceRuns(runs);
  const bool use_instruments = ee::UsesInstruments(runs, config);
  for (int pass = 0;; ++pass) {
    st.bound_note.clear();
    st.chord_instruments = ceres::CRSMatrix();
    st.chord_gain_inverse.resize(0, 0);
    ee::SolveLeastSquares(runs, by_reference, config, &st);
    ee::RespectLoadMassBound(runs, config, &st);
    ee::LeastSquaresCovariance(config, &st);
    st.estimator = "least squares";
    const std::vector<std::string> weak =
        use_instruments ? ee::RefineWithInstruments(runs, by_reference, reference, config, &st) : std::vector<std::string>{};
    if (weak.empty()) break;
    ee::FixParameters(weak, runs, config, &st);
    if (pass > 10) throw NotIdentifiable("identifiability analysis did not settle");
  }
  FitResult res = ee::AssembleFit(runs, reference, config, st);
  if (calibration && !calibration->covariance.empty()) {
    const Eigen::MatrixXd S = ee::CalibrationSensitivity(runs, *calibration, reference, config, st);
    AddCalibrationCovariance(S, calibration->covariance, reference, config, &res);
  }
  res.solver.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace

FitResult EstimateEquationError(const std::vector<ConditionedRun>& runs, const RobotConfig& reference,
                                const IdentifyConfig& config) {
  return EstimateWith(runs, reference, config, nullptr);
}

FitResult EstimateEquationError(const std::vector<ConditionedRun>& runs, const RobotConfig& reference,
                                const IdentifyConfig& config, const CalibrationInput& calibration) {
  return EstimateWith(runs, reference, config, &calibration);
}

}  // namespace wmrid::id
