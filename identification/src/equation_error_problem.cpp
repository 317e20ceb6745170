// The equation-error problem: residual blocks (ChunkResidual, autodiff), bounds, priors and the
// runs' swing offsets.
#include <ceres/cost_function.h>
#include <ceres/jet.h>
#include <ceres/loss_function.h>
#include <ceres/problem.h>

#include <algorithm>
#include <utility>
#include <vector>

#include "equation_error_internal.hpp"

namespace wmrid::id {
namespace ee {

namespace {

// Whether estimated entry `e` can move this run's residuals: the load's parameters (its physical
// fields, first moment and swing inertia) write only p.load, which the model reads only when the
// load is present (models/dynamics.hpp) and the swing rows only when a swing is logged.
bool Live(const ParamTable::Entry& e, const ConditionedRun& run) {
  if (run.load || run.swing) return true;
  const bool load_entry = e.base == kBaseLoadFirstMoment || e.base == kBaseLoadSwingInertia ||
                          e.name.rfind("load.", 0) == 0;
  return !load_entry;
}

// Forward-mode autodiff of a ChunkResidual over its live columns only, N of them per pass; the
// other columns are zero. Each derivative is the same arithmetic as with every column seeded
// (Jet components are independent), so the Jacobian is that of DynamicAutoDiffCostFunction.
template <int N>
class LiveColumnsCost final : public ceres::CostFunction {
 public:
  LiveColumnsCost(const ChunkResidual& f, std::vector<std::pair<int, int>> live) : f_(f), live_(std::move(live)) {
    mutable_parameter_block_sizes()->push_back(f.table->num_estimated());
    if (f.with_offset) mutable_parameter_block_sizes()->push_back(1);
    set_num_residuals((f.b - f.a) * (f.run->swing ? 3 : 2));
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    if (jacobians == nullptr || live_.empty()) {
      if (!f_(parameters, residuals)) return false;
      if (jacobians != nullptr) ZeroJacobians(jacobians);
      return true;
    }
    using J = ceres::Jet<double, N>;
    const std::vector<int>& sizes = parameter_block_sizes();
    std::vector<J> xj[2];
    const J* blocks[2] = {nullptr, nullptr};
    for (std::size_t k = 0; k < sizes.size(); ++k) {
      for (int i = 0; i < sizes[k]; ++i) xj[k].emplace_back(parameters[k][i]);
      blocks[k] = xj[k].data();
    }
    const int m = num_residuals();
    std::vector<J> rj(static_cast<std::size_t>(m));
    ZeroJacobians(jacobians);
    for (std::size_t start = 0; start < live_.size(); start += N) {
      const std::size_t end = std::min(live_.size(), start + N);
      for (std::size_t c = start; c < end; ++c)
        xj[live_[c].first][static_cast<std::size_t>(live_[c].second)].v[static_cast<int>(c - start)] = 1.0;
      if (!f_(blocks, rj.data())) return false;
      for (std::size_t c = start; c < end; ++c) {
        const int k = live_[c].first, i = live_[c].second;
        xj[k][static_cast<std::size_t>(i)].v[static_cast<int>(c - start)] = 0.0;
        if (jacobians[k] == nullptr) continue;
        for (int r = 0; r < m; ++r)
          jacobians[k][r * sizes[static_cast<std::size_t>(k)] + i] = rj[static_cast<std::size_t>(r)].v[static_cast<int>(c - start)];
      }
      if (start == 0)
        for (int r = 0; r < m; ++r) residuals[r] = rj[static_cast<std::size_t>(r)].a;
    }
    return true;
  }

 private:
  void ZeroJacobians(double** jacobians) const {
    const std::vector<int>& sizes = parameter_block_sizes();
    for (std::size_t k = 0; k < sizes.size(); ++k)
      if (jacobians[k] != nullptr) std::fill(jacobians[k], jacobians[k] + num_residuals() * sizes[k], 0.0);
  }

  ChunkResidual f_;
  std::vector<std::pair<int, int>> live_;  // (parameter block, index) of each live column
};

}  // namespace

ceres::CostFunction* ChunkResidual::Create(const ParamTable* table, const ConditionedRun* run, const RunNoise* noise,
                                           int a, int b, bool with_offset) {
  int history = 0;
  for (const auto& c : noise->channel) history = std::max(history, c.order());
  const ChunkResidual f{table, run, noise, a, b, history, with_offset};
  std::vector<std::pair<int, int>> live;
  for (int j = 0; j < table->num_estimated(); ++j)
    if (Live(table->entries()[static_cast<std::size_t>(table->estimated()[static_cast<std::size_t>(j)])], *run))
      live.emplace_back(0, j);
  if (with_offset) live.emplace_back(1, 0);
  // The 8 estimated parameters of the default config in one pass, a run's swing offset in a second
  // (bench EquationErrorShipped: faster than one 9-wide pass); 4-wide Jets where at most 4 live.
  if (live.size() <= static_cast<std::size_t>(kNarrowJetWidth)) return new LiveColumnsCost<kNarrowJetWidth>(f, std::move(live));
  return new LiveColumnsCost<kJetWidth>(f, std::move(live));
}

// offsets: one per run (held at 0 for runs without HasOffset).
Built BuildProblem(const ParamTable& table, const std::vector<ConditionedRun>& runs,
                   const std::vector<RunNoise>& noise, const IdentifyConfig& config, double* x,
                   std::vector<double>* offsets) {
  Built out;
  out.problem = std::make_unique<ceres::Problem>();
  out.parameters = {x};
  out.offset_column.assign(runs.size(), -1);
  ceres::LossFunction* loss = nullptr;
  if (config.robust_loss == RobustLoss::kHuber) loss = new ceres::HuberLoss(config.robust_scale);
  if (config.robust_loss == RobustLoss::kCauchy) loss = new ceres::CauchyLoss(config.robust_scale);
  const int chunk = std::max(1, config.chunk_samples);
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const ConditionedRun& run = runs[r];
    for (int a = run.first_row; a < run.end_row; a += chunk) {
      const int b = std::min(a + chunk, run.end_row);
      bool any = false;
      for (int k = a; k < b && !any; ++k)
        any = run.wheel_ok[static_cast<std::size_t>(k)] || run.swing_ok[static_cast<std::size_t>(k)];
      if (!any) continue;
      const bool off = HasOffset(run, config);
      ceres::CostFunction* f = ChunkResidual::Create(&table, &run, &noise[r], a, b, off);
      out.residuals += f->num_residuals();
      std::vector<double*> blocks = {x};
      if (off) {
        blocks.push_back(&(*offsets)[r]);
        if (out.offset_column[r] < 0) {
          out.offset_column[r] = table.num_estimated() + static_cast<int>(out.parameters.size()) - 1;
          out.parameters.push_back(&(*offsets)[r]);
        }
      }
      out.data_blocks.push_back(out.problem->AddResidualBlock(f, loss, blocks));
      out.layout.push_back(detail::BlockLayout{static_cast<int>(r), a, b, run.swing ? 3 : 2});
    }
  }
  if (out.data_blocks.empty()) {
    delete loss;
    return out;
  }
  detail::AddBoundsAndPriors(table, x, out.problem.get());
  for (std::size_t r = 0; r < runs.size(); ++r) {
    if (out.offset_column[r] < 0) continue;
    const double c = SwingOffsetStart(runs[r]);
    out.problem->SetParameterLowerBound(&(*offsets)[r], 0, c - kSwingOffsetRange);
    out.problem->SetParameterUpperBound(&(*offsets)[r], 0, c + kSwingOffsetRange);
  }
  return out;
}

}  // namespace ee

ceres::CostFunction* MakeEquationErrorCost(const ParamTable* table, const ConditionedRun* run, const RunNoise* noise,
                                           int a, int b, bool with_swing_offset) {
  return ee::ChunkResidual::Create(table, run, noise, a, b, with_swing_offset && run->swing);
}

}  // namespace wmrid::id
