// Output-error estimation with multiple shooting (see output_error.hpp for the method).
#include "wmrid/identification/output_error.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>

#include "internal.hpp"
#include "wmrid/models/actuator.hpp"
#include "wmrid/models/integrators.hpp"
#include "wmrid/models/kinematics.hpp"
#include "wmrid/models/sensors.hpp"

namespace wmrid::id {
namespace {

constexpr int kMinPeriods = 3;
constexpr int kStateSize = 6;

// One segment's residuals (see output_error.hpp).
struct SegmentResidual {
  const ParamTable* table;
  const ShootingRun* run;
  const ShootingSegment* seg;
  const OutputErrorConfig* config;

  int MeasuredRows() const { return seg->has_next ? seg->periods : seg->periods + 1; }
  int Channels() const { return seg->held ? 1 : (run->swing ? 3 : 2); }
  int NumResiduals() const { return MeasuredRows() * Channels() + (seg->has_next ? kStateSize : 0); }

  template <typename T>
  void Measure(const VehicleState<T>& s, int row, T* out) const {
    const auto k = static_cast<std::size_t>(row);
    int c = 0;
    if (!seg->held) {
      out[c++] = (s[kThetaLeft] - T(run->wl[k])) / T(run->sigma_wheel_rad);
      out[c++] = (s[kThetaRight] - T(run->wr[k])) / T(run->sigma_wheel_rad);
    }
    if (run->swing) out[c] = (s[kSwing] - T(run->zeta[k])) / T(run->sigma_swing_rad);
  }

  template <typename T>
  bool operator()(T const* const* blocks, T* residuals) const {
    const RobotParams<T> p = table->Make<T>(blocks[0], run->load);
    VehicleState<T> s;
    for (int i = 0; i < kStateSize; ++i) s[i] = blocks[1][i];
    const int nch = Channels();
    const int rows = MeasuredRows();
    const int substeps = std::max(1, config->substeps);
    for (int i = 0; i <= seg->periods; ++i) {
      const int row = seg->first_row + i;
      if (i < rows) Measure(s, row, residuals + i * nch);
      if (i == seg->periods) break;
      const auto k = static_cast<std::size_t>(row);
      const DriveInput<T> in{T(run->cur_l[k]), T(run->cur_r[k])};
      s = IntegrateHeld(p, s, in, run->period_s, substeps, seg->held);
    }
    if (!seg->has_next) return true;
    T* c = residuals + rows * nch;
    const T* n = blocks[2];
    const T& r = p.geometry.wheel_radius_m;
    const T& b = p.geometry.half_track_m;
    const T sa(config->continuity_angle_std_rad), sr(config->continuity_rate_std_radps);
    c[0] = (s[kThetaLeft] - n[kThetaLeft]) / sa;
    c[1] = (s[kThetaRight] - n[kThetaRight]) / sa;
    c[2] = (s[kSwing] - n[kSwing]) / sa;
    const T du1 = s[kU1] - n[kU1], du6 = s[kU6] - n[kU6];
    c[3] = (du1 - b * du6) / (r * sr);
    c[4] = (du1 + b * du6) / (r * sr);
    c[5] = (s[kU7] - n[kU7]) / sr;
    return true;
  }

  static ceres::CostFunction* Create(const ParamTable* table, const ShootingRun* run, const ShootingSegment* seg,
                                     const OutputErrorConfig* config) {
    auto* functor = new SegmentResidual{table, run, seg, config};
    auto* f = new ceres::DynamicAutoDiffCostFunction<SegmentResidual, 8>(functor);
    f->AddParameterBlock(table->num_estimated());
    f->AddParameterBlock(kStateSize);
    if (seg->has_next) f->AddParameterBlock(kStateSize);
    f->SetNumResiduals(functor->NumResiduals());
    return f;
  }
};

std::vector<int> ConstantComponents(const ShootingRun& run, const ShootingSegment& seg) {
  if (seg.held) return {kThetaLeft, kThetaRight, kU1, kU6};
  if (!run.load) return {kSwing, kU7};
  return {};
}

}  // namespace

ShootingRun MakeShootingRun(const RunLog& log, const RobotConfig& ref, const IdentifyConfig& config) {
  const RobotParams<double>& p = ref.physical;
  ShootingRun s;
  s.load = log.load_present;
  s.swing = log.load_present && log.has_swing();
  s.period_s = ref.control.period_s;
  const std::size_t n = log.size();
  s.cur_l.resize(n);
  s.cur_r.resize(n);
  s.wl.resize(n);
  s.wr.resize(n);
  s.zeta.assign(n, 0.0);
  const double qw = 1.0 / CountsPerRad(ref.sensors.wheel_encoder_lines, p.left.gear_ratio);
  const double qs = 1.0 / CountsPerRad(ref.sensors.swing_encoder_lines, ref.sensors.swing_gear_ratio);
  s.sigma_wheel_rad = qw / std::sqrt(12.0);
  s.sigma_swing_rad = qs / std::sqrt(12.0);
  for (std::size_t k = 0; k < n; ++k) {
    if (config.current == CurrentSource::kDac) {
      s.cur_l[k] = AmplifierCurrent(p.left, log.dac_left_V[k]);
      s.cur_r[k] = AmplifierCurrent(p.right, log.dac_right_V[k]);
    } else {
      s.cur_l[k] = log.current_left_A[k];
      s.cur_r[k] = log.current_right_A[k];
    }
    s.wl[k] = log.wheel_left_rad[k] + qw / 2;
    s.wr[k] = log.wheel_right_rad[k] + qw / 2;
    if (s.swing) s.zeta[k] = log.swing_rad[k] + qs / 2;
  }
  return s;
}

std::vector<ShootingSegment> MakeSegments(const std::vector<RunLog>& logs, const RobotConfig& ref,
                                          const IdentifyConfig& config) {
  std::vector<ShootingSegment> out;
  const double T = ref.control.period_s;
  const double r = ref.physical.geometry.wheel_radius_m;
  const double vmin = config.min_contact_speed_mps;
  const int K = std::max(kMinPeriods, config.output_error.segment_samples);
  for (std::size_t li = 0; li < logs.size(); ++li) {
    const RunLog& log = logs[li];
    const int n = static_cast<int>(log.size());
    const bool swing = log.load_present && log.has_swing();
    // Kind of each period k (rows k -> k + 1): 1 moving, 2 at rest (held, with a swing), 0 neither.
    // Both need their neighbours of the same kind (the plant sticks or breaks away at period
    // starts, and a period next to a stop may end in the stiff region near rest).
    const std::size_t np0 = static_cast<std::size_t>(std::max(n - 1, 0));
    std::vector<int> fast(np0, 0), rest(np0, 0), kind(np0, 0);
    for (std::size_t u = 0; u < np0; ++u) {
      const double dl = log.wheel_left_rad[u + 1] - log.wheel_left_rad[u];
      const double dr = log.wheel_right_rad[u + 1] - log.wheel_right_rad[u];
      fast[u] = std::abs(dl) * r / T >= vmin && std::abs(dr) * r / T >= vmin;
      rest[u] = swing && dl == 0 && dr == 0;
    }
    for (std::size_t u = 0; u < np0; ++u) {
      const bool first = u == 0, last = u + 1 == np0;
      if (!first && !last && fast[u - 1] && fast[u] && fast[u + 1]) kind[u] = 1;
      if (rest[u] && (first || rest[u - 1]) && (last || rest[u + 1])) kind[u] = 2;
    }
    int k = 0;
    const int np = static_cast<int>(kind.size());
    while (k < np) {
      const int c = kind[static_cast<std::size_t>(k)];
      if (c != 1 && c != 2) {
        ++k;
        continue;
      }
      int e = k;
      while (e < np && kind[static_cast<std::size_t>(e)] == c) ++e;
      // Stretch [k, e) of kind c: segments of K periods, a short tail joins the last one.
      std::vector<ShootingSegment> stretch;
      for (int a = k; a < e; a += K) {
        int len = std::min(K, e - a);
        if (len < kMinPeriods) {
          if (!stretch.empty()) stretch.back().periods += len;
          break;
        }
        stretch.push_back(ShootingSegment{static_cast<int>(li), a, len, c == 2, false});
      }
      for (std::size_t j = 0; j + 1 < stretch.size(); ++j) stretch[j].has_next = true;
      out.insert(out.end(), stretch.begin(), stretch.end());
      k = e;
    }
  }
  return out;
}

Eigen::Matrix<double, 6, 1> InitialSegmentState(const ShootingRun& run, const ShootingSegment& seg,
                                                const RobotParams<double>& p) {
  const int n = static_cast<int>(run.wl.size());
  const int a = seg.first_row;
  const int lo = std::max(a - 1, 0), hi = std::min(a + 1, n - 1);
  const double dt = (hi - lo) * run.period_s;
  const auto ua = static_cast<std::size_t>(a), ul = static_cast<std::size_t>(lo), uh = static_cast<std::size_t>(hi);
  Eigen::Matrix<double, 6, 1> s = Eigen::Matrix<double, 6, 1>::Zero();
  s[kThetaLeft] = run.wl[ua];
  s[kThetaRight] = run.wr[ua];
  if (run.swing) {
    s[kSwing] = run.zeta[ua];
    s[kU7] = (run.zeta[uh] - run.zeta[ul]) / dt;
  }
  if (!seg.held) BodyFromWheelRates(p, (run.wl[uh] - run.wl[ul]) / dt, (run.wr[uh] - run.wr[ul]) / dt, &s[kU1], &s[kU6]);
  return s;
}

ceres::CostFunction* MakeOutputErrorCost(const ParamTable* table, const ShootingRun* run, const ShootingSegment* seg,
                                         const OutputErrorConfig* config) {
  return SegmentResidual::Create(table, run, seg, config);
}

IdentifyResult EstimateOutputError(const std::vector<RunLog>& logs, const RobotConfig& reference,
                                   const IdentifyConfig& config, const IdentifyResult* start) {
  const auto t0 = std::chrono::steady_clock::now();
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
  for (const RunLog& log : logs) runs.push_back(MakeShootingRun(log, reference, config));
  const std::vector<ShootingSegment> segs = MakeSegments(logs, reference, config);
  if (segs.empty())
    throw NotIdentifiable("no shooting segment: the robot never moves faster than min_contact_speed_mps and no swing is logged");

  ceres::Problem::Options po;
  po.manifold_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  std::vector<std::array<double, kStateSize>> states(segs.size());
  const RobotParams<double> p0 = table.Make<double>(x.data(), false);
  int residuals = 0;
  for (std::size_t j = 0; j < segs.size(); ++j) {
    const auto s = InitialSegmentState(runs[static_cast<std::size_t>(segs[j].run)], segs[j], p0);
    for (int i = 0; i < kStateSize; ++i) states[j][static_cast<std::size_t>(i)] = s[i];
  }
  for (std::size_t j = 0; j < segs.size(); ++j) {
    const ShootingRun& run = runs[static_cast<std::size_t>(segs[j].run)];
    ceres::CostFunction* f = MakeOutputErrorCost(&table, &run, &segs[j], &config.output_error);
    residuals += f->num_residuals();
    std::vector<double*> blocks = {x.data(), states[j].data()};
    if (segs[j].has_next) blocks.push_back(states[j + 1].data());
    problem.AddResidualBlock(f, nullptr, blocks);
  }
  for (std::size_t j = 0; j < segs.size(); ++j) {
    const std::vector<int> c = ConstantComponents(runs[static_cast<std::size_t>(segs[j].run)], segs[j]);
    if (!c.empty()) problem.SetManifold(states[j].data(), new ceres::SubsetManifold(kStateSize, c));
  }
  detail::AddBoundsAndPriors(table, x.data(), &problem);

  ceres::Solver::Options o =
      detail::SolverOptions(config.solver, detail::ParseLinearSolver(config.output_error.linear_solver));
  // Schur solvers: Ceres picks the eliminated group itself, an independent set of segment states
  // (consecutive segments share a continuity block, so not all of them can be eliminated at once).
  ceres::Solver::Summary summary;
  ceres::Solve(o, &problem, &summary);
  if (!summary.IsSolutionUsable()) throw NotIdentifiable("the output-error solve failed: " + summary.message);

  const int n = table.num_estimated();
  Eigen::MatrixXd cov;
  if (!detail::ParameterCovariance(&problem, x.data(), n, config.solver.threads, &cov))
    throw NotIdentifiable("the output-error covariance is rank deficient at the solution");
  const int dof = summary.num_residuals - summary.num_effective_parameters;
  const double chi2 = dof > 0 ? 2 * summary.final_cost / dof : 1.0;
  if (chi2 > 1) cov *= chi2;

  // Where the cost sits: angle residuals of moving and of held segments, continuity defects.
  double ss_move = 0, ss_held = 0, ss_cont = 0;
  int n_move = 0, n_held = 0, n_cont = 0;
  for (std::size_t j = 0; j < segs.size(); ++j) {
    const ShootingRun& run = runs[static_cast<std::size_t>(segs[j].run)];
    const SegmentResidual f{&table, &run, &segs[j], &config.output_error};
    std::vector<double> e(static_cast<std::size_t>(f.NumResiduals()));
    const double* blocks[3] = {x.data(), states[j].data(), segs[j].has_next ? states[j + 1].data() : nullptr};
    f(blocks, e.data());
    const int meas = f.MeasuredRows() * f.Channels();
    for (int i = 0; i < f.NumResiduals(); ++i) {
      const double v = e[static_cast<std::size_t>(i)] * e[static_cast<std::size_t>(i)];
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

  IdentifyResult res;
  res.method = Method::kOutputError;
  res.current = config.current;
  detail::FillSolverReport(summary, "output-error", &res);
  res.solver.residuals = residuals;
  res.solver.residual_blocks = static_cast<int>(segs.size());
  res.solver.time_s = summary.total_time_in_seconds;
  detail::AssembleEstimates(table, x, cov, reference, config, dropped, &res);
  std::ostringstream os;
  os << "output-error: " << segs.size() << " shooting segments, reduced chi-square " << chi2
     << (chi2 > 1 ? " (covariance scaled by it: unmodelled floor disturbance)" : "")
     << "; whitened rms: moving angles " << rms(ss_move, n_move) << ", held swing " << rms(ss_held, n_held)
     << ", continuity " << rms(ss_cont, n_cont) << "; solve " << summary.total_time_in_seconds << " s (linear solver "
     << summary.linear_solver_time_in_seconds << " s, Jacobians " << summary.jacobian_evaluation_time_in_seconds
     << " s, residuals " << summary.residual_evaluation_time_in_seconds << " s); total with covariance "
     << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s";
  res.warnings.push_back(os.str());
  return res;
}

}  // namespace wmrid::id
