// The equation-error problem: residual blocks (ChunkResidual, autodiff), bounds, priors and the
// runs' swing offsets.
#include <ceres/dynamic_autodiff_cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/problem.h>

#include <algorithm>

#include "equation_error_internal.hpp"

namespace wmrid::id {
namespace ee {

ceres::CostFunction* ChunkResidual::Create(const ParamTable* table, const ConditionedRun* run, const RunNoise* noise,
                                           int a, int b, bool with_offset) {
  int history = 0;
  for (const auto& c : noise->channel) history = std::max(history, c.order());
  const ChunkResidual f{table, run, noise, a, b, history, with_offset};
  auto* d = new ceres::DynamicAutoDiffCostFunction<ChunkResidual, kJetWidth>(new ChunkResidual(f));
  d->AddParameterBlock(table->num_estimated());
  if (with_offset) d->AddParameterBlock(1);
  d->SetNumResiduals((b - a) * (run->swing ? 3 : 2));
  return d;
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
