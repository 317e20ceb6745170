// Output-error estimation with multiple shooting (see output_error.hpp for the method).
#include "wmrid/identification/output_error.hpp"

#include <ceres/cost_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>
#include <thread>

#include "output_error_internal.hpp"

namespace wmrid::id {
namespace {

using oe::Covariance;
using oe::kHeldSubstepFactor;
using oe::kJetColumns;
using oe::kMinPeriods;
using oe::kStateSize;
using oe::MakeModel;
using oe::ParallelFor;
using oe::ProcessNoise;
using oe::SegmentModel;
using oe::SegmentNoise;
using oe::Whitening;
using oe::ConstantComponents;
using oe::MakeSegmentNoise;
using oe::EstimateDisturbanceStd;

// One segment's weighted residuals W * raw, W the lower-triangular inverse Cholesky factor of the
// segment's residual covariance. Jacobians by forward-mode Jets of kJetColumns columns per pass
// over (x, s0); the next state enters linearly.
class SegmentCost final : public ceres::CostFunction {
 public:
  // non_finite (may be null): counts the evaluations this segment could not simulate (returned
  // as failed, so Ceres rejects the step without a dump).
  SegmentCost(const SegmentModel& model, Eigen::MatrixXd whitening, std::atomic<long>* non_finite = nullptr)
      : model_(model), w_(std::move(whitening)), non_finite_(non_finite) {
    mutable_parameter_block_sizes()->push_back(model.table->num_estimated());
    mutable_parameter_block_sizes()->push_back(kStateSize);
    if (model.seg->has_next) mutable_parameter_block_sizes()->push_back(kStateSize);
    set_num_residuals(model.NumResiduals());
  }

  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const int n = model_.table->num_estimated();
    const int m = num_residuals();
    const bool next = model_.seg->has_next;
    const double* s1 = next ? params[2] : nullptr;
    const bool want = jacobians && (jacobians[0] || jacobians[1] || (next && jacobians[2]));
    Eigen::VectorXd raw(m);
    Eigen::MatrixXd J;
    if (!want) {
      model_.Raw<double>(params[0], params[1], s1, raw.data());
    } else {
      using Jet = ceres::Jet<double, kJetColumns>;
      const int cols = n + kStateSize;
      J.resize(m, cols);
      std::vector<Jet> xj(static_cast<std::size_t>(n)), sj(kStateSize), rj(static_cast<std::size_t>(m));
      for (int c0 = 0; c0 < cols; c0 += kJetColumns) {
        auto seed = [c0](double v, int col) {
          Jet j(v);
          if (col >= c0 && col < c0 + kJetColumns) j.v[col - c0] = 1;
          return j;
        };
        for (int i = 0; i < n; ++i) xj[static_cast<std::size_t>(i)] = seed(params[0][i], i);
        for (int i = 0; i < kStateSize; ++i) sj[static_cast<std::size_t>(i)] = seed(params[1][i], n + i);
        model_.Raw<Jet>(xj.data(), sj.data(), s1, rj.data());
        const int width = std::min(kJetColumns, cols - c0);
        for (int k = 0; k < m; ++k) {
          const Jet& e = rj[static_cast<std::size_t>(k)];
          raw[k] = e.a;
          for (int c = 0; c < width; ++c) J(k, c0 + c) = e.v[c];
        }
      }
    }
    if (!raw.allFinite() || (want && !J.allFinite())) {
      if (non_finite_) non_finite_->fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    const auto W = w_.triangularView<Eigen::Lower>();
    Eigen::Map<Eigen::VectorXd>(residuals, m) = W * raw;
    if (!want) return true;
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    if (jacobians[0]) Eigen::Map<RowMajor>(jacobians[0], m, n) = W * J.leftCols(n);
    if (jacobians[1]) Eigen::Map<RowMajor>(jacobians[1], m, kStateSize) = W * J.rightCols(kStateSize);
    if (next && jacobians[2]) Eigen::Map<RowMajor>(jacobians[2], m, kStateSize) = W * model_.NextStateJacobian(params[0]);
    return true;
  }

 private:
  SegmentModel model_;
  Eigen::MatrixXd w_;
  std::atomic<long>* non_finite_ = nullptr;
};

}  // namespace

ceres::CostFunction* MakeOutputErrorCost(const ParamTable* table, const ShootingRun* run, const ShootingSegment* seg,
                                         const OutputErrorConfig* config, const Eigen::MatrixXd* whitening) {
  const SegmentModel model = MakeModel(*table, *run, *seg, *config);
  if (whitening) return new SegmentCost(model, *whitening);
  // Measurement noise only: D of MakeSegmentNoise, without the disturbance.
  OutputErrorConfig plain = *config;
  plain.noise = "measurement";
  const std::vector<double> x = table->InitialValues();
  const Eigen::Matrix<double, 6, 1> s0 = Eigen::Matrix<double, 6, 1>::Zero();
  const SegmentNoise n = MakeSegmentNoise(model, table->Make<double>(x.data(), run->load), s0.data(), plain, 0.0);
  return new SegmentCost(model, Eigen::MatrixXd(n.d.cwiseSqrt().cwiseInverse().asDiagonal()));
}

FitResult EstimateOutputError(const std::vector<RunLog>& logs, const RobotConfig& reference,
                                   const IdentifyConfig& config, const FitResult* start) {
  const auto t0 = std::chrono::steady_clock::now();
  const OutputErrorConfig& oc = config.output_error;
  if (oc.noise != "process" && oc.noise != "measurement")
    throw std::invalid_argument("output_error.noise: '" + oc.noise + "' is not one of: measurement, process");
  if (!(oc.continuity_angle_std_rad > 0) || !(oc.continuity_rate_std_radps > 0) || !(oc.disturbance_std_Nm >= 0))
    throw std::invalid_argument("output_error: the continuity stds must be positive and disturbance_std_Nm not negative");
  const bool process = ProcessNoise(oc);
  if (process && !(reference.disturbance.correlation_time_s > 0))
    throw std::invalid_argument("disturbance.correlation_time_s of the parameters must be positive");
  (void)ConditionRuns(logs, reference, config);  // the same validation as the equation error
  ParamTable table(reference.physical, config.parameters, config.distribution);
  std::vector<std::string> dropped;
  if (start) {
    for (const auto& e : start->parameters) {
      const bool in_table = std::any_of(table.entries().begin(), table.entries().end(),
                                        [&e](const ParamTable::Entry& t) { return t.name == e.name; });
      if (!in_table) continue;
      if (!e.estimated) {
        table = table.WithFixed(e.name, e.value);
        const bool was_estimated = std::find(start->not_identifiable.begin(), start->not_identifiable.end(), e.name) !=
                                   start->not_identifiable.end();
        if (was_estimated) dropped.push_back(e.name);
      }
    }
  }
  if (table.num_estimated() == 0) throw std::invalid_argument("the config estimates no parameter");
  std::vector<double> x = table.InitialValues();
  if (start) {
    for (int j = 0; j < table.num_estimated(); ++j) {
      const auto& name = table.entries()[static_cast<std::size_t>(table.estimated()[static_cast<std::size_t>(j)])].name;
      for (const auto& e : start->parameters)
        if (e.name == name && e.estimated) x[static_cast<std::size_t>(j)] = e.value;
    }
  }

  std::vector<ShootingRun> runs;
  runs.reserve(logs.size());
  for (std::size_t r = 0; r < logs.size(); ++r)
    runs.push_back(MakeShootingRun(logs[r], reference, config,
                                   start && start->swing_offset_rad.size() == logs.size() ? start->swing_offset_rad[r] : NAN));
  const std::vector<ShootingSegment> segs = MakeSegments(logs, reference, config);
  if (segs.empty())
    throw NotIdentifiable("no shooting segment: the robot never moves faster than min_contact_speed_mps and no swing is logged");

  std::vector<std::array<double, kStateSize>> states(segs.size());
  {
    const RobotParams<double> p0 = table.Make<double>(x.data(), false);
    for (std::size_t j = 0; j < segs.size(); ++j) {
      const auto s = InitialSegmentState(runs[static_cast<std::size_t>(segs[j].run)], segs[j], p0);
      for (int i = 0; i < kStateSize; ++i) states[j][static_cast<std::size_t>(i)] = s[i];
    }
  }
  std::vector<SegmentModel> models;
  models.reserve(segs.size());
  for (const auto& s : segs) models.push_back(MakeModel(table, runs[static_cast<std::size_t>(s.run)], s, oc));
  const double phi = process ? std::exp(-reference.control.period_s / reference.disturbance.correlation_time_s) : 0.0;

  const int n = table.num_estimated();
  const ceres::Solver::Options options = detail::SolverOptions(config.solver, detail::ParseLinearSolver(oc.linear_solver));
  const int passes = process ? 1 + std::max(0, oc.disturbance_passes) : 1;
  double sigma_d = process ? oc.disturbance_std_Nm : 0.0;
  std::vector<double> sigma_history = {sigma_d};
  std::vector<SegmentNoise> noise(segs.size());
  using Clock = std::chrono::steady_clock;
  double linearise_s = 0;
  auto linearise = [&] {
    const auto tl = Clock::now();
    ParallelFor(segs.size(), config.solver.threads, [&](std::size_t j) {
      noise[j] = MakeSegmentNoise(models[j], table.Make<double>(x.data(), models[j].run->load), states[j].data(), oc, phi);
    });
    linearise_s += std::chrono::duration<double>(Clock::now() - tl).count();
  };
  linearise();

  std::unique_ptr<ceres::Problem> problem;
  ceres::Solver::Summary summary;
  int residuals = 0, iterations = 0;
  // Per run: evaluations of its segments that gave non-finite values (see SegmentCost).
  const std::unique_ptr<std::atomic<long>[]> non_finite(new std::atomic<long>[logs.size()]());
  auto non_finite_account = [&]() {
    std::ostringstream os;
    long total = 0;
    for (std::size_t i = 0; i < logs.size(); ++i) {
      const long c = non_finite[i].load();
      if (c == 0) continue;
      os << (total ? ", " : "") << logs[i].path << " (" << c << ")";
      total += c;
    }
    return total ? std::to_string(total) + " segment evaluations could not be simulated (non-finite), in " + os.str()
                 : std::string();
  };
  std::ostringstream pass_log;
  double solve_s = 0, linear_s = 0, jacobian_s = 0, residual_s = 0, initial_cost = 0;
  for (int pass = 0; pass < passes; ++pass) {
    ceres::Problem::Options po;
    po.manifold_ownership = ceres::TAKE_OWNERSHIP;
    problem = std::make_unique<ceres::Problem>(po);
    residuals = 0;
    std::vector<Eigen::MatrixXd> weights(segs.size());
    ParallelFor(segs.size(), config.solver.threads, [&](std::size_t j) { weights[j] = Whitening(Covariance(noise[j], sigma_d)); });
    for (std::size_t j = 0; j < segs.size(); ++j) {
      ceres::CostFunction* f =
          new SegmentCost(models[j], std::move(weights[j]), &non_finite[static_cast<std::size_t>(segs[j].run)]);
      residuals += f->num_residuals();
      std::vector<double*> blocks = {x.data(), states[j].data()};
      if (segs[j].has_next) blocks.push_back(states[j + 1].data());
      problem->AddResidualBlock(f, nullptr, blocks);
    }
    for (std::size_t j = 0; j < segs.size(); ++j) {
      const std::vector<int> c = ConstantComponents(runs[static_cast<std::size_t>(segs[j].run)], segs[j]);
      if (!c.empty()) problem->SetManifold(states[j].data(), new ceres::SubsetManifold(kStateSize, c));
    }
    detail::AddBoundsAndPriors(table, x.data(), problem.get());
    // Schur solvers: Ceres picks the eliminated group itself, an independent set of segment states
    // (consecutive segments share a continuity block, so not all of them can be eliminated at once).
    ceres::Solver::Options o = options;
    if (pass + 1 < passes) o.max_num_iterations = std::max(1, oc.disturbance_pass_iterations);
    ceres::Solve(o, problem.get(), &summary);
    if (!summary.IsSolutionUsable())
      throw NotIdentifiable("the output-error solve failed: " + summary.message +
                            (non_finite_account().empty() ? "" : "; " + non_finite_account()));
    if (pass == 0) initial_cost = summary.initial_cost;
    iterations += static_cast<int>(summary.iterations.size()) - 1;
    pass_log << (pass ? ", " : "") << summary.iterations.size() - 1 << " iterations " << summary.total_time_in_seconds << " s";
    solve_s += summary.total_time_in_seconds;
    linear_s += summary.linear_solver_time_in_seconds;
    jacobian_s += summary.jacobian_evaluation_time_in_seconds;
    residual_s += summary.residual_evaluation_time_in_seconds;
    if (pass + 1 == passes) break;
    // Re-linearise at the solution and re-estimate the disturbance level from its residuals.
    linearise();
    std::vector<Eigen::VectorXd> raw(segs.size());
    for (std::size_t j = 0; j < segs.size(); ++j) {
      raw[j].resize(models[j].NumResiduals());
      models[j].Raw<double>(x.data(), states[j].data(), segs[j].has_next ? states[j + 1].data() : nullptr, raw[j].data());
    }
    std::vector<int> dof(segs.size());
    for (std::size_t j = 0; j < segs.size(); ++j)
      dof[j] = models[j].NumResiduals() - kStateSize +
               static_cast<int>(ConstantComponents(runs[static_cast<std::size_t>(segs[j].run)], segs[j]).size());
    sigma_d = EstimateDisturbanceStd(noise, raw, dof);
    sigma_history.push_back(sigma_d);
  }

  // The load's physical bound, as in the equation error (measured: seed 1040 of the test runs'
  // spread went below it and left the schema, exit 3).
  std::string bound_note;
  for (int attempt = 0; attempt < 3; ++attempt) {
    if (!detail::PutLoadMassOnItsBound(table, &x, problem.get(), &bound_note)) break;
    ceres::Solve(options, problem.get(), &summary);
    if (!summary.IsSolutionUsable()) throw NotIdentifiable("the output-error solve failed: " + summary.message);
    iterations += static_cast<int>(summary.iterations.size()) - 1;
    solve_s += summary.total_time_in_seconds;
    linear_s += summary.linear_solver_time_in_seconds;
    jacobian_s += summary.jacobian_evaluation_time_in_seconds;
    residual_s += summary.residual_evaluation_time_in_seconds;
  }

  Eigen::MatrixXd cov;
  const auto tc = Clock::now();
  const bool full_rank = detail::ParameterCovariance(problem.get(), x.data(), n, config.solver.threads, &cov);
  const double covariance_s = std::chrono::duration<double>(Clock::now() - tc).count();
  if (!full_rank)
    throw NotIdentifiable("the output-error covariance is rank deficient at the solution");
  const int dof = summary.num_residuals - summary.num_effective_parameters;
  const double chi2 = dof > 0 ? 2 * summary.final_cost / dof : 1.0;
  if (chi2 > 1) cov *= chi2;

  FitResult res;
  // Per run and row: the angle residuals (simulated - measured) and the segments' innovations
  // (the whitened residuals of the measured rows), NaN where no segment measures the row.
  for (const ShootingRun& run : runs) {
    RawResiduals raw;
    raw.left.assign(run.wl.size(), NAN);
    raw.right = raw.swing = raw.left;
    res.residuals.push_back(raw);
    for (auto& w : res.whitened) w.push_back(raw.left);
  }
  // Where the cost sits: weighted residuals of moving and of held segments, continuity defects.
  double ss_move = 0, ss_held = 0, ss_cont = 0;
  int n_move = 0, n_held = 0, n_cont = 0;
  for (std::size_t j = 0; j < segs.size(); ++j) {
    const SegmentModel& f = models[j];
    Eigen::VectorXd raw(f.NumResiduals());
    f.Raw<double>(x.data(), states[j].data(), segs[j].has_next ? states[j + 1].data() : nullptr, raw.data());
    const Eigen::VectorXd e = Whitening(Covariance(noise[j], sigma_d)).triangularView<Eigen::Lower>() * raw;
    const int meas = f.NumMeasured(), nch = f.Channels();
    const auto ri = static_cast<std::size_t>(segs[j].run);
    RawResiduals& out = res.residuals[ri];
    for (int i = 0; i < f.MeasuredRows(); ++i) {
      const auto row = static_cast<std::size_t>(segs[j].first_row + i);
      int c = 0;
      if (!segs[j].held) {
        out.left[row] = raw[i * nch];
        out.right[row] = raw[i * nch + 1];
        res.whitened[kFitWheelLeft][ri][row] = e[i * nch];
        res.whitened[kFitWheelRight][ri][row] = e[i * nch + 1];
        c = 2;
      }
      if (f.run->swing) {
        out.swing[row] = raw[i * nch + c];
        res.whitened[kFitSwing][ri][row] = e[i * nch + c];
      }
    }
    for (int i = 0; i < f.NumResiduals(); ++i) {
      const double v = e[i] * e[i];
      if (i >= meas) {
        ss_cont += v;
        ++n_cont;
      } else if (segs[j].held) {
        ss_held += v;
        ++n_held;
      } else {
        ss_move += v;
        ++n_move;
      }
    }
  }
  auto rms = [](double ss, int count) { return count > 0 ? std::sqrt(ss / count) : 0.0; };

  res.method = Method::kOutputError;
  res.current = config.current;
  detail::FillSolverReport(summary, "output-error", &res);
  res.solver.residuals = residuals;
  res.solver.residual_blocks = static_cast<int>(segs.size());
  res.solver.iterations = iterations;
  res.solver.initial_cost = initial_cost;
  res.solver.time_s = solve_s;
  detail::AssembleEstimates(table, x, cov, reference, config, dropped, &res);
  if (!bound_note.empty()) res.warnings.push_back(bound_note);
  std::ostringstream os;
  os << "output-error: " << segs.size() << " shooting segments of up to " << std::max(kMinPeriods, oc.segment_samples)
     << " periods, ";
  if (process) {
    os << "floor disturbance as process noise (correlation time " << reference.disturbance.correlation_time_s
       << " s from the parameters), its std per wheel";
    for (std::size_t i = 0; i < sigma_history.size(); ++i)
      os << (i == 0 ? " " : " -> ") << sigma_history[i] << (i == 0 ? " N m (start)" : "");
    os << " N m (estimated from the residuals; solves: " << pass_log.str() << ")";
  } else {
    os << "measurement noise only (the floor disturbance is not modelled: biased in closed loop)";
  }
  os << "; reduced chi-square " << chi2 << (chi2 > 1 ? " (covariance scaled by it)" : "")
     << "; weighted rms: moving rows " << rms(ss_move, n_move) << ", held swing " << rms(ss_held, n_held)
     << ", continuity " << rms(ss_cont, n_cont) << "; solve " << solve_s << " s (linear solver " << linear_s
     << " s, Jacobians " << jacobian_s << " s, residuals " << residual_s << " s); linearisations " << linearise_s
     << " s, covariance " << covariance_s << " s; total "
     << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s";
  res.warnings.push_back(os.str());
  if (!non_finite_account().empty())
    res.warnings.push_back("non-finite evaluations: " + non_finite_account() +
                           "; Ceres rejected those steps and the solve went on");
  return res;
}

}  // namespace wmrid::id
