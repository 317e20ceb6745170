// The equation error's least squares by the normal equations accumulated per residual block
// (identification/src/equation_error_normal.cpp) against Ceres's solver on the same problem: the
// shipped runs and a synthetic long 100 Hz log; the direct evaluation of the residual blocks
// against Ceres's Problem::Evaluate; the result independent of the number of threads.
#include <gtest/gtest.h>

#include <ceres/crs_matrix.h>
#include <ceres/problem.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "wmrid/control/jobs.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/datasets/run_log.hpp"
#include "wmrid/identification/equation_error_internal.hpp"
#include "wmrid/identification/identify.hpp"

namespace wmrid::id {
namespace {

std::vector<RunLog> ShippedRuns() {
  std::vector<RunLog> logs;
  for (const char* name : {"SL_1_FF", "SL_2_PD", "LC_1_CT", "LC_2_FF", "swing_release"})
    logs.push_back(ReadRunLog(std::string("datasets/concic3/runs/") + name + ".csv"));
  return logs;
}

// bench/peer-ratio.sh's long log, shorter: open loop at 100 Hz under two sums of sines on the
// DAC, truth plant, no load, seed 7.
RunLog LongLog(double minutes, RobotConfig* nominal100) {
  RobotConfig truth = ReadParams("datasets/concic3/truth.yaml");
  truth.control.period_s = 0.01;
  *nominal100 = ReadParams("datasets/concic3/nominal.yaml");
  nominal100->control.period_s = 0.01;
  control::SimulateRequest q;
  q.params = truth;
  const int n = static_cast<int>(minutes * 6000);
  for (int k = 0; k < n; ++k) {
    const double t = 0.01 * k;
    const double fw = 4.0 * std::sin(2 * M_PI * t / 23.0) + 1.5 * std::sin(2 * M_PI * t / 5.3);
    const double tu = 2.5 * std::sin(2 * M_PI * t / 7.7) + 1.0 * std::sin(2 * M_PI * t / 2.9);
    q.t_s.push_back(t);
    q.dac_left_V.push_back(fw - tu);
    q.dac_right_V.push_back(fw + tu);
    q.row_line.push_back(k + 2);
  }
  q.seed = 7;
  q.no_load = true;
  q.params_source = "truth.yaml";
  q.commands_source = "commands";
  q.log_path = "long.csv";
  return control::Simulate(q).run.log;
}

IdentifyConfig LeastSquares() {
  IdentifyConfig c = DefaultConfig();
  c.instruments = Instruments::kNone;
  return c;
}

// Both solvers on the same runs and config: the estimates to 1e-6 relative, their sigma to 1e-5
// (the sandwich's jackknife moves with the estimate: a shift of 2e-7 of the estimate, within both
// solvers' function tolerance, moved the first moment's sigma by 6e-6 on the shipped runs), and
// without the whitening pass (the same objective for both) the final cost to 1e-9.
void ExpectSameFit(const std::vector<ConditionedRun>& runs, const RobotConfig& reference, IdentifyConfig config) {
  config.solver.normal_equations = false;
  const FitResult ceres = EstimateEquationError(runs, reference, config);
  config.solver.normal_equations = true;
  const FitResult normal = EstimateEquationError(runs, reference, config);
  EXPECT_EQ(ceres.estimated_names, normal.estimated_names);
  ASSERT_EQ(ceres.parameters.size(), normal.parameters.size());
  int estimated = 0;
  for (std::size_t j = 0; j < ceres.parameters.size(); ++j) {
    const Estimate &c = ceres.parameters[j], &g = normal.parameters[j];
    SCOPED_TRACE(c.name);
    EXPECT_EQ(c.estimated, g.estimated);
    if (!c.estimated) continue;
    ++estimated;
    EXPECT_NEAR(g.value, c.value, 1e-6 * std::abs(c.value));
    EXPECT_NEAR(g.std, c.std, 1e-5 * c.std);
  }
  EXPECT_GE(estimated, 3);
  EXPECT_EQ(normal.solver.termination, "CONVERGENCE");
  if (config.ar_order == 0) {
    EXPECT_NEAR(normal.solver.final_cost, ceres.solver.final_cost, 1e-9 * ceres.solver.final_cost);
  }
}

// Without the AR whitening pass: one solve to the config's tolerances. (With it, the noise model
// comes from the residuals where a first pass stops at 1e-6 relative cost changes; the two solvers
// stop at different points there, and on these short runs the final estimates then differ by up
// to 3e-5 relative, 1e-3 of their sigma.)
TEST(NormalEquations, MatchesCeresOnTheShippedRuns) {
  const RobotConfig nominal = ReadParams("datasets/concic3/nominal.yaml");
  IdentifyConfig config = LeastSquares();
  config.ar_order = 0;
  ExpectSameFit(ConditionRuns(ShippedRuns(), nominal, config), nominal, config);
}

// The whitening pass included (on a long log the first pass's stopping point moves the noise model
// far less).
TEST(NormalEquations, MatchesCeresOnALongLog) {
  RobotConfig nominal;
  const RunLog log = LongLog(4, &nominal);
  IdentifyConfig config = LeastSquares();
  config.wheel_difference_span = 30;
  config.chunk_samples = 500;
  const std::vector<ConditionedRun> runs = ConditionRuns({log}, nominal, config);
  ASSERT_EQ(runs.size(), 1u);
  ASSERT_GT(runs[0].used_wheel, 20000);
  ExpectSameFit(runs, nominal, config);
}

// The per-block sums are added in the blocks' order: 1 and 2 threads give the same bits.
TEST(NormalEquations, ThreadCountDoesNotChangeTheResult) {
  const RobotConfig nominal = ReadParams("datasets/concic3/nominal.yaml");
  IdentifyConfig config = LeastSquares();
  const std::vector<ConditionedRun> runs = ConditionRuns(ShippedRuns(), nominal, config);
  config.solver.threads = 1;
  const FitResult one = EstimateEquationError(runs, nominal, config);
  config.solver.threads = 2;
  const FitResult two = EstimateEquationError(runs, nominal, config);
  ASSERT_EQ(one.parameters.size(), two.parameters.size());
  for (std::size_t j = 0; j < one.parameters.size(); ++j) {
    EXPECT_EQ(one.parameters[j].value, two.parameters[j].value) << one.parameters[j].name;
    EXPECT_EQ(one.parameters[j].std, two.parameters[j].std) << one.parameters[j].name;
  }
  EXPECT_EQ(one.solver.iterations, two.solver.iterations);
}

// EvaluateOrdered's direct evaluation gives Ceres's residuals and Jacobian bit for bit (priors
// included), and declines a problem with a loss function.
TEST(NormalEquations, DirectEvaluationEqualsCeres) {
  const RobotConfig nominal = ReadParams("datasets/concic3/nominal.yaml");
  IdentifyConfig config = DefaultConfig();
  config.parameters.push_back(ParamSpec{"body.mass_kg", ParamStatus::kPrior, 123.8, 1.0});
  const std::vector<ConditionedRun> runs = ConditionRuns(ShippedRuns(), nominal, config);
  ee::FitState st = ee::StartFit(runs, nominal, config);
  const ee::Built b = ee::BuildProblem(st.table, runs, st.noise, config, st.x.data(), &st.offsets);
  ASSERT_GT(b.parameters.size(), 1u);  // the swing offsets' columns too
  std::vector<double> r1, r2;
  ceres::CRSMatrix J1, J2;
  ASSERT_TRUE(detail::EvaluateDirect(b.problem.get(), b.data_blocks, b.parameters, 2, &r1, &J1));
  std::vector<ceres::ResidualBlockId> all, order(b.data_blocks);
  b.problem->GetResidualBlocks(&all);
  ASSERT_GT(all.size(), b.data_blocks.size());  // the prior's block
  for (ceres::ResidualBlockId id : all)
    if (std::find(b.data_blocks.begin(), b.data_blocks.end(), id) == b.data_blocks.end()) order.push_back(id);
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = b.parameters;
  eo.residual_blocks = order;
  double cost = 0;
  ASSERT_TRUE(b.problem->Evaluate(eo, &cost, &r2, nullptr, &J2));
  EXPECT_EQ(r1, r2);
  ASSERT_EQ(J1.num_rows, J2.num_rows);
  ASSERT_EQ(J1.num_cols, J2.num_cols);
  Eigen::VectorXd row1(J1.num_cols), row2(J2.num_cols);
  int differing = 0;
  for (int i = 0; i < J1.num_rows; ++i) {
    detail::CrsRow(J1, i, &row1);
    detail::CrsRow(J2, i, &row2);
    differing += row1 == row2 ? 0 : 1;
  }
  EXPECT_EQ(differing, 0);

  config.robust_loss = RobustLoss::kHuber;
  const ee::Built robust = ee::BuildProblem(st.table, runs, st.noise, config, st.x.data(), &st.offsets);
  EXPECT_FALSE(detail::EvaluateDirect(robust.problem.get(), robust.data_blocks, robust.parameters, 2, &r1, &J1));
  EXPECT_FALSE(ee::NormalEquationsApply(robust));
  EXPECT_TRUE(ee::NormalEquationsApply(b));
}

}  // namespace
}  // namespace wmrid::id
