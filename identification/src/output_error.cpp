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
  plain.noise = OutputNoise::kMeasurement;
  const std::vector<double> x = table->InitialValues();
  const Eigen::Matrix<double, 6, 1> s0 = Eigen::Matrix<double, 6, 1>::Zero();
  const SegmentNoise n = MakeSegmentNoise(model, table->Make<double>(x.data(), run->load), s0.data(), plain, 0.0);
  return new SegmentCost(model, Eigen::MatrixXd(n.d.cwiseSqrt().cwiseInverse().asDiagonal()));
}

namespace {

void CheckOutputErrorConfig(const OutputErrorConfig& oc, const RobotConfig& reference) {
  if (!(oc.continuity_angle_std_rad > 0) || !(oc.continuity_rate_std_radps > 0) || !(oc.disturbance_std_Nm >= 0))
    throw std::invalid_argument("output_error: the continuity stds must be positive and disturbance_std_Nm not negative");
  if (ProcessNoise(oc) && !(reference.disturbance.correlation_time_s > 0))
    throw std::invalid_argument("disturbance.correlation_time_s of the parameters must be positive");
}

// The parameters the equation error (start) held are held here too; those it found not
// identifiable are reported so (dropped).
void HoldWhatTheStartHeld(const FitResult& start, ParamTable* table, std::vector<std::string>* dropped) {
  for (const auto& e : start.parameters) {
    const bool in_table = std::any_of(table->entries().begin(), table->entries().end(),
                                      [&e](const ParamTable::Entry& t) { return t.name == e.name; });
    if (!in_table || e.estimated) continue;
    *table = table->WithFixed(e.name, e.value);
    const bool was_estimated = std::find(start.not_identifiable.begin(), start.not_identifiable.end(), e.name) !=
                               start.not_identifiable.end();
    if (was_estimated) dropped->push_back(e.name);
  }
}

// The output-error fit as it goes through its stages; the problem's parameter blocks point into
// x and states.
struct ShootingFit {
  explicit ShootingFit(ParamTable t) : table(std::move(t)) {}
  ParamTable table;
  std::vector<std::string> dropped;
  std::vector<double> x;
  std::vector<ShootingRun> runs;
  std::vector<ShootingSegment> segs;
  std::vector<std::array<double, kStateSize>> states;  // per segment: its initial state
  std::vector<SegmentModel> models;                    // per segment
  std::vector<SegmentNoise> noise;                     // per segment, at the last linearisation
  double phi = 0;                                      // the floor torque's correlation over a period
  double sigma_d = 0;                                  // floor-torque std per wheel [N m]
  std::vector<double> sigma_history;
  std::unique_ptr<ceres::Problem> problem;
  ceres::Solver::Summary summary;
  int residuals = 0, iterations = 0;
  double initial_cost = 0, solve_s = 0, linear_s = 0, jacobian_s = 0, residual_s = 0, linearise_s = 0;
  std::ostringstream pass_log;
  std::unique_ptr<std::atomic<long>[]> non_finite;  // per run: evaluations that gave non-finite values
  std::string bound_note;

  void AddTimes(const ceres::Solver::Summary& s) {
    solve_s += s.total_time_in_seconds;
    linear_s += s.linear_solver_time_in_seconds;
    jacobian_s += s.jacobian_evaluation_time_in_seconds;
    residual_s += s.residual_evaluation_time_in_seconds;
  }
};

std::string NonFiniteAccount(const std::vector<RunLog>& logs, const ShootingFit& f) {
  std::ostringstream os;
  long total = 0;
  for (std::size_t i = 0; i < logs.size(); ++i) {
    const long c = f.non_finite[i].load();
    if (c == 0) continue;
    os << (total ? ", " : "") << logs[i].path << " (" << c << ")";
    total += c;
  }
  return total ? std::to_string(total) + " segment evaluations could not be simulated (non-finite), in " + os.str()
               : std::string();
}

// The shooting runs, their segments, initial states and models.
void MakeShooting(const std::vector<RunLog>& logs, const RobotConfig& reference, const IdentifyConfig& config,
                  const FitResult* start, ShootingFit* f) {
  f->runs.reserve(logs.size());
  for (std::size_t r = 0; r < logs.size(); ++r)
    f->runs.push_back(MakeShootingRun(logs[r], reference, config,
                                      start && start->swing_offset_rad.size() == logs.size() ? start->swing_offset_rad[r] : NAN));
  f->segs = MakeSegments(logs, reference, config);
  if (f->segs.empty())
    throw NotIdentifiable("no shooting segment: the robot never moves faster than min_contact_speed_mps and no swing is logged");
  f->states.resize(f->segs.size());
  const RobotParams<double> p0 = f->table.Make<double>(f->x.data(), false);
  for (std::size_t j = 0; j < f->segs.size(); ++j) {
    const auto s = InitialSegmentState(f->runs[static_cast<std::size_t>(f->segs[j].run)], f->segs[j], p0);
    for (int i = 0; i < kStateSize; ++i) f->states[j][static_cast<std::size_t>(i)] = s[i];
  }
  f->models.reserve(f->segs.size());
  for (const auto& s : f->segs) f->models.push_back(MakeModel(f->table, f->runs[static_cast<std::size_t>(s.run)], s, config.output_error));
  f->noise.resize(f->segs.size());
  f->non_finite.reset(new std::atomic<long>[logs.size()]());
}

// Every segment's noise model along its simulation at the current x and states.
void Linearise(const IdentifyConfig& config, ShootingFit* f) {
  const auto tl = std::chrono::steady_clock::now();
  ParallelFor(f->segs.size(), config.solver.threads, [&](std::size_t j) {
    f->noise[j] = MakeSegmentNoise(f->models[j], f->table.Make<double>(f->x.data(), f->models[j].run->load),
                                   f->states[j].data(), config.output_error, f->phi);
  });
  f->linearise_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - tl).count();
}

// A new problem weighted by the current noise model: segments, held state components, bounds
// and priors.
void BuildShootingProblem(const IdentifyConfig& config, ShootingFit* f) {
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::TAKE_OWNERSHIP;
  f->problem = std::make_unique<ceres::Problem>(po);
  f->residuals = 0;
  std::vector<Eigen::MatrixXd> weights(f->segs.size());
  ParallelFor(f->segs.size(), config.solver.threads,
              [&](std::size_t j) { weights[j] = Whitening(Covariance(f->noise[j], f->sigma_d)); });
  for (std::size_t j = 0; j < f->segs.size(); ++j) {
    ceres::CostFunction* c =
        new SegmentCost(f->models[j], std::move(weights[j]), &f->non_finite[static_cast<std::size_t>(f->segs[j].run)]);
    f->residuals += c->num_residuals();
    std::vector<double*> blocks = {f->x.data(), f->states[j].data()};
    if (f->segs[j].has_next) blocks.push_back(f->states[j + 1].data());
    f->problem->AddResidualBlock(c, nullptr, blocks);
  }
  for (std::size_t j = 0; j < f->segs.size(); ++j) {
    const std::vector<int> c = ConstantComponents(f->runs[static_cast<std::size_t>(f->segs[j].run)], f->segs[j]);
    if (!c.empty()) f->problem->SetManifold(f->states[j].data(), new ceres::SubsetManifold(kStateSize, c));
  }
  detail::AddBoundsAndPriors(f->table, f->x.data(), f->problem.get());
}

// Re-linearise at the solution and re-estimate the disturbance level from its residuals.
void ReestimateDisturbance(const IdentifyConfig& config, ShootingFit* f) {
  Linearise(config, f);
  std::vector<Eigen::VectorXd> raw(f->segs.size());
  for (std::size_t j = 0; j < f->segs.size(); ++j) {
    raw[j].resize(f->models[j].NumResiduals());
    f->models[j].Raw<double>(f->x.data(), f->states[j].data(), f->segs[j].has_next ? f->states[j + 1].data() : nullptr,
                             raw[j].data());
  }
  std::vector<int> dof(f->segs.size());
  for (std::size_t j = 0; j < f->segs.size(); ++j)
    dof[j] = f->models[j].NumResiduals() - kStateSize +
             static_cast<int>(ConstantComponents(f->runs[static_cast<std::size_t>(f->segs[j].run)], f->segs[j]).size());
  f->sigma_d = EstimateDisturbanceStd(f->noise, raw, dof);
  f->sigma_history.push_back(f->sigma_d);
}

// The solves: with process noise, disturbance_passes short solves each followed by a
// re-estimation of the disturbance level, then the full solve.
void SolveShooting(const std::vector<RunLog>& logs, const IdentifyConfig& config,
                   const ceres::Solver::Options& options, ShootingFit* f) {
  const OutputErrorConfig& oc = config.output_error;
  const int passes = ProcessNoise(oc) ? 1 + std::max(0, oc.disturbance_passes) : 1;
  for (int pass = 0; pass < passes; ++pass) {
    BuildShootingProblem(config, f);
    // Schur solvers: Ceres picks the eliminated group itself, an independent set of segment states
    // (consecutive segments share a continuity block, so not all of them can be eliminated at once).
    ceres::Solver::Options o = options;
    if (pass + 1 < passes) o.max_num_iterations = std::max(1, oc.disturbance_pass_iterations);
    ceres::Solve(o, f->problem.get(), &f->summary);
    if (!f->summary.IsSolutionUsable())
      throw NotIdentifiable("the output-error solve failed: " + f->summary.message +
                            (NonFiniteAccount(logs, *f).empty() ? "" : "; " + NonFiniteAccount(logs, *f)));
    if (pass == 0) f->initial_cost = f->summary.initial_cost;
    f->iterations += static_cast<int>(f->summary.iterations.size()) - 1;
    f->pass_log << (pass ? ", " : "") << f->summary.iterations.size() - 1 << " iterations "
                << f->summary.total_time_in_seconds << " s";
    f->AddTimes(f->summary);
    if (pass + 1 == passes) break;
    ReestimateDisturbance(config, f);
  }
}

// The load's physical bound, as in the equation error.
void RespectLoadMassBound(const ceres::Solver::Options& options, ShootingFit* f) {
  for (int attempt = 0; attempt < 3; ++attempt) {
    if (!detail::PutLoadMassOnItsBound(f->table, &f->x, f->problem.get(), &f->bound_note)) break;
    ceres::Solve(options, f->problem.get(), &f->summary);
    if (!f->summary.IsSolutionUsable()) throw NotIdentifiable("the output-error solve failed: " + f->summary.message);
    f->iterations += static_cast<int>(f->summary.iterations.size()) - 1;
    f->AddTimes(f->summary);
  }
}

// Weighted residual sums of squares by kind: moving and held segments' measured rows, continuity
// defects.
struct CostShares {
  double ss_move = 0, ss_held = 0, ss_cont = 0;
  int n_move = 0, n_held = 0, n_cont = 0;
};

// Per run and row: the angle residuals (simulated - measured) and the segments' innovations (the
// whitened residuals of the measured rows), NaN where no segment measures the row.
CostShares SegmentResiduals(const ShootingFit& f, FitResult* res) {
  for (const ShootingRun& run : f.runs) {
    RawResiduals raw;
    raw.left.assign(run.wheel_left_rad.size(), NAN);
    raw.right = raw.swing = raw.left;
    res->residuals.push_back(raw);
    for (auto& w : res->whitened) w.push_back(raw.left);
  }
  CostShares cs;
  for (std::size_t j = 0; j < f.segs.size(); ++j) {
    const SegmentModel& m = f.models[j];
    Eigen::VectorXd raw(m.NumResiduals());
    m.Raw<double>(f.x.data(), f.states[j].data(), f.segs[j].has_next ? f.states[j + 1].data() : nullptr, raw.data());
    const Eigen::VectorXd e = Whitening(Covariance(f.noise[j], f.sigma_d)).triangularView<Eigen::Lower>() * raw;
    const int meas = m.NumMeasured(), nch = m.Channels();
    const auto ri = static_cast<std::size_t>(f.segs[j].run);
    RawResiduals& out = res->residuals[ri];
    for (int i = 0; i < m.MeasuredRows(); ++i) {
      const auto row = static_cast<std::size_t>(f.segs[j].first_row + i);
      int c = 0;
      if (!f.segs[j].held) {
        out.left[row] = raw[i * nch];
        out.right[row] = raw[i * nch + 1];
        res->whitened[kFitWheelLeft][ri][row] = e[i * nch];
        res->whitened[kFitWheelRight][ri][row] = e[i * nch + 1];
        c = 2;
      }
      if (m.run->swing) {
        out.swing[row] = raw[i * nch + c];
        res->whitened[kFitSwing][ri][row] = e[i * nch + c];
      }
    }
    for (int i = 0; i < m.NumResiduals(); ++i) {
      const double v = e[i] * e[i];
      if (i >= meas) {
        cs.ss_cont += v;
        ++cs.n_cont;
      } else if (f.segs[j].held) {
        cs.ss_held += v;
        ++cs.n_held;
      } else {
        cs.ss_move += v;
        ++cs.n_move;
      }
    }
  }
  return cs;
}

// The fit's account for the warnings: segments, noise model, chi-square, where the cost sits and
// where the time went.
std::string FitAccount(const RobotConfig& reference, const IdentifyConfig& config, const ShootingFit& f,
                       const CostShares& cs, double chi2, double covariance_s, double total_s) {
  const OutputErrorConfig& oc = config.output_error;
  auto rms = [](double ss, int count) { return count > 0 ? std::sqrt(ss / count) : 0.0; };
  std::ostringstream os;
  os << "output-error: " << f.segs.size() << " shooting segments of up to " << std::max(kMinPeriods, oc.segment_samples)
     << " periods, ";
  if (ProcessNoise(oc)) {
    os << "floor disturbance as process noise (correlation time " << reference.disturbance.correlation_time_s
       << " s from the parameters), its std per wheel";
    for (std::size_t i = 0; i < f.sigma_history.size(); ++i)
      os << (i == 0 ? " " : " -> ") << f.sigma_history[i] << (i == 0 ? " N m (start)" : "");
    os << " N m (estimated from the residuals; solves: " << f.pass_log.str() << ")";
  } else {
    os << "measurement noise only (the floor disturbance is not modelled: biased in closed loop)";
  }
  os << "; reduced chi-square " << chi2 << (chi2 > 1 ? " (covariance scaled by it)" : "")
     << "; weighted rms: moving rows " << rms(cs.ss_move, cs.n_move) << ", held swing " << rms(cs.ss_held, cs.n_held)
     << ", continuity " << rms(cs.ss_cont, cs.n_cont) << "; solve " << f.solve_s << " s (linear solver " << f.linear_s
     << " s, Jacobians " << f.jacobian_s << " s, residuals " << f.residual_s << " s); linearisations " << f.linearise_s
     << " s, covariance " << covariance_s << " s; total " << total_s << " s";
  return os.str();
}

}  // namespace

FitResult EstimateOutputError(const std::vector<RunLog>& logs, const RobotConfig& reference,
                              const IdentifyConfig& config, const FitResult* start) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const OutputErrorConfig& oc = config.output_error;
  CheckOutputErrorConfig(oc, reference);
  (void)ConditionRuns(logs, reference, config);  // the same validation as the equation error
  ShootingFit f(ParamTable(reference.physical, config.parameters, config.distribution));
  if (start) HoldWhatTheStartHeld(*start, &f.table, &f.dropped);
  if (f.table.num_estimated() == 0) throw std::invalid_argument("the config estimates no parameter");
  f.x = f.table.InitialValues();
  if (start) {
    for (int j = 0; j < f.table.num_estimated(); ++j) {
      const auto& name = f.table.entries()[static_cast<std::size_t>(f.table.estimated()[static_cast<std::size_t>(j)])].name;
      for (const auto& e : start->parameters)
        if (e.name == name && e.estimated) f.x[static_cast<std::size_t>(j)] = e.value;
    }
  }
  MakeShooting(logs, reference, config, start, &f);
  const bool process = ProcessNoise(oc);
  f.phi = process ? std::exp(-reference.control.period_s / reference.disturbance.correlation_time_s) : 0.0;
  f.sigma_d = process ? oc.disturbance_std_Nm : 0.0;
  f.sigma_history = {f.sigma_d};
  Linearise(config, &f);

  const ceres::Solver::Options options = detail::SolverOptions(config.solver, oc.linear_solver);
  SolveShooting(logs, config, options, &f);
  RespectLoadMassBound(options, &f);

  const int n = f.table.num_estimated();
  Eigen::MatrixXd cov;
  const auto tc = Clock::now();
  const bool full_rank = detail::ParameterCovariance(f.problem.get(), f.x.data(), n, config.solver.threads, &cov);
  const double covariance_s = std::chrono::duration<double>(Clock::now() - tc).count();
  if (!full_rank) throw NotIdentifiable("the output-error covariance is rank deficient at the solution");
  const int dof = f.summary.num_residuals - f.summary.num_effective_parameters;
  const double chi2 = dof > 0 ? 2 * f.summary.final_cost / dof : 1.0;
  if (chi2 > 1) cov *= chi2;

  FitResult res;
  const CostShares cs = SegmentResiduals(f, &res);
  res.method = Method::kOutputError;
  res.current = config.current;
  detail::FillSolverReport(f.summary, "output-error", &res);
  res.solver.residuals = f.residuals;
  res.solver.residual_blocks = static_cast<int>(f.segs.size());
  res.solver.iterations = f.iterations;
  res.solver.initial_cost = f.initial_cost;
  res.solver.time_s = f.solve_s;
  detail::AssembleEstimates(f.table, f.x, cov, reference, config, f.dropped, &res);
  if (!f.bound_note.empty()) res.warnings.push_back(f.bound_note);
  res.warnings.push_back(FitAccount(reference, config, f, cs, chi2, covariance_s,
                                    std::chrono::duration<double>(Clock::now() - t0).count()));
  const std::string non_finite = NonFiniteAccount(logs, f);
  if (!non_finite.empty())
    res.warnings.push_back("non-finite evaluations: " + non_finite + "; Ceres rejected those steps and the solve went on");
  return res;
}

}  // namespace wmrid::id
