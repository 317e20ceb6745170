// The equation error's stages (identification/src/equation_error_internal.hpp), each alone: what
// a stage does to the fit's state, and that the stages composed are the entry point.
#include <gtest/gtest.h>

#include <ceres/dynamic_autodiff_cost_function.h>

#include <algorithm>
#include <memory>
#include <cmath>
#include <string>
#include <vector>

#include "wmrid/identification/equation_error_internal.hpp"
#include "runs.hpp"
#include "wmrid/identification/identify.hpp"

namespace wmrid::id {
namespace {

struct Fixture {
  RobotConfig truth = test::Truth(), nominal = test::Nominal();
  std::vector<RunLog> logs = test::JointRuns(truth, nominal, 100);
};

const Fixture& Shared() {
  static const Fixture f;
  return f;
}

// The residual blocks differentiate only the columns that can move them: on a run without the
// load, the load's columns are exactly zero and every other entry is the one Ceres's
// DynamicAutoDiffCostFunction (every column seeded, 8-wide) gives, bit for bit; on a run with the
// load and its swing offset, every column is.
TEST(EquationErrorStages, LiveColumnJacobianEqualsFullAutodiff) {
  const Fixture& f = Shared();
  const IdentifyConfig cfg = DefaultConfig();
  const std::vector<ConditionedRun> runs = ConditionRuns(f.logs, f.nominal, cfg);
  const ParamTable table(f.nominal.physical, cfg.parameters, cfg.distribution);
  const int n = table.num_estimated();
  ASSERT_GT(n, ee::kNarrowJetWidth);
  const std::vector<double> x = table.InitialValues();
  int load_free = 0, with_load = 0;
  for (const ConditionedRun& run : runs) {
    SCOPED_TRACE(run.name);
    const bool off = run.swing;
    (run.load ? with_load : load_free) += 1;
    const RunNoise noise = AnalyticNoise(run);
    const int a = run.first_row + 20, b = a + 30;
    std::unique_ptr<ceres::CostFunction> live(MakeEquationErrorCost(&table, &run, &noise, a, b, off));
    ee::ChunkResidual f0{&table, &run, &noise, a, b, 0, off};
    for (const auto& c : noise.channel) f0.history = std::max(f0.history, c.order());
    ceres::DynamicAutoDiffCostFunction<ee::ChunkResidual, ee::kJetWidth> full(new ee::ChunkResidual(f0));
    full.AddParameterBlock(n);
    if (off) full.AddParameterBlock(1);
    full.SetNumResiduals(live->num_residuals());
    const int m = live->num_residuals();
    const double offset = off ? ee::SwingOffsetStart(run) : 0.0;
    const double* blocks[] = {x.data(), &offset};
    std::vector<double> r1(static_cast<std::size_t>(m)), r2(r1), j1(static_cast<std::size_t>(m * n)), j2(j1), o1(static_cast<std::size_t>(m)), o2(o1);
    double* jac1[] = {j1.data(), o1.data()};
    double* jac2[] = {j2.data(), o2.data()};
    ASSERT_TRUE(live->Evaluate(blocks, r1.data(), jac1));
    ASSERT_TRUE(full.Evaluate(blocks, r2.data(), jac2));
    EXPECT_EQ(r1, r2);
    EXPECT_EQ(j1, j2);
    if (off) {
      EXPECT_EQ(o1, o2);
    }
    if (!run.load) {
      for (int j = 0; j < n; ++j) {
        const std::string& name = table.entries()[static_cast<std::size_t>(table.estimated()[static_cast<std::size_t>(j)])].name;
        if (name.find("load") == std::string::npos) continue;
        for (int r = 0; r < m; ++r) EXPECT_EQ(j1[static_cast<std::size_t>(r * n + j)], 0.0) << name;
      }
    }
  }
  EXPECT_GT(load_free, 0);
  EXPECT_GT(with_load, 0);
}

// Runs with reference columns take the reference's wheel signals; the swing and the runs without
// a reference stay as logged.
TEST(EquationErrorStages, ReferenceRunsTakeTheReferenceWheelMotion) {
  const Fixture& f = Shared();
  const IdentifyConfig cfg = DefaultConfig();
  std::vector<ConditionedRun> runs = ConditionRuns(f.logs, f.nominal, cfg);
  ASSERT_GE(runs.size(), 2u);
  ASSERT_TRUE(runs[0].has_reference());
  ConditionedRun plain = runs[1];  // a run without reference columns
  for (auto* v : {&plain.reference_wheel_rate_left_radps, &plain.reference_wheel_rate_right_radps, &plain.reference_wheel_accel_left_radps2, &plain.reference_wheel_accel_right_radps2, &plain.reference_current_left_A, &plain.reference_current_right_A})
    v->clear();
  runs.push_back(plain);
  const std::vector<ConditionedRun> by_reference = ee::ReferenceRuns(runs);
  ASSERT_EQ(by_reference.size(), runs.size());
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const ConditionedRun& c = by_reference[r];
    const ConditionedRun& logged = runs[r];
    if (logged.has_reference()) {
      EXPECT_EQ(c.wheel_rate_left_radps, logged.reference_wheel_rate_left_radps);
      EXPECT_EQ(c.wheel_accel_right_radps2, logged.reference_wheel_accel_right_radps2);
      EXPECT_EQ(c.current_left_A, logged.reference_current_left_A);
      EXPECT_NE(c.wheel_rate_left_radps, logged.wheel_rate_left_radps);
    } else {
      EXPECT_EQ(c.wheel_rate_left_radps, logged.wheel_rate_left_radps);
      EXPECT_EQ(c.current_right_A, logged.current_right_A);
    }
    EXPECT_EQ(c.swing_rad, logged.swing_rad);
    EXPECT_EQ(c.wheel_ok, logged.wheel_ok);
  }
}

// The noise stage replaces the analytic levels by AR(ar_order) models of every channel with data.
TEST(EquationErrorStages, NoiseModelHasTheConfiguredOrder) {
  const Fixture& f = Shared();
  IdentifyConfig cfg = DefaultConfig();
  cfg.ar_order = 2;
  const std::vector<ConditionedRun> runs = ConditionRuns(f.logs, f.nominal, cfg);
  ee::FitState st = ee::StartFit(runs, f.nominal, cfg);
  for (const RunNoise& n : st.noise)
    for (const ChannelNoise& c : n.channel) EXPECT_EQ(c.order(), 0);
  ee::FitNoiseModel(runs, cfg, &st);
  EXPECT_GT(st.iterations, 0);
  // FitArNoise keeps the analytic level of a channel with fewer than 20 residuals (a swing
  // release has no wheel rows).
  int fitted = 0;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    for (int c = 0; c < 3; ++c) {
      const int used = c < 2 ? runs[r].used_wheel : runs[r].used_swing;
      const ChannelNoise& nz = st.noise[r].channel[c];
      if (used < 20) {
        EXPECT_EQ(nz.order(), 0) << runs[r].name << " channel " << c;
        continue;
      }
      EXPECT_EQ(nz.order(), 2) << runs[r].name << " channel " << c;
      // Whitening by the fitted model leaves innovations no larger than the residuals' own spread.
      if (nz.order() == 2) {
        EXPECT_LE(nz.sigma[2], nz.sigma[0]) << runs[r].name << " channel " << c;
      }
      ++fitted;
    }
  }
  EXPECT_GT(fitted, 2);
}

// Least squares, then its covariance: the stage's covariance is the sandwich F^-1 M F^-1 of the
// information it holds, and the stages composed give the entry point's result bit for bit.
TEST(EquationErrorStages, LeastSquaresStagesComposeToTheEntryPoint) {
  const Fixture& f = Shared();
  IdentifyConfig cfg = DefaultConfig();
  cfg.instruments = Instruments::kNone;
  const std::vector<ConditionedRun> runs = ConditionRuns(f.logs, f.nominal, cfg);
  ee::FitState st = ee::StartFit(runs, f.nominal, cfg);
  ee::FitNoiseModel(runs, cfg, &st);
  const std::vector<ConditionedRun> by_reference = ee::ReferenceRuns(runs);
  ee::SolveLeastSquares(runs, by_reference, cfg, &st);
  ASSERT_TRUE(st.summary.IsSolutionUsable());
  ee::RespectLoadMassBound(runs, cfg, &st);
  ee::LeastSquaresCovariance(cfg, &st);
  Eigen::MatrixXd Finv;
  ASSERT_TRUE(detail::InverseFisher(st.info_full.fisher, &Finv));
  const Eigen::MatrixXd sandwich = Finv * st.info_full.meat * Finv;
  const int n = st.table.num_estimated();
  EXPECT_LT((st.cov - sandwich.topLeftCorner(n, n)).norm(), 1e-12 * sandwich.norm());
  const FitResult staged = ee::AssembleFit(runs, f.nominal, cfg, st);
  const FitResult whole = EstimateEquationError(runs, f.nominal, cfg);
  ASSERT_EQ(staged.parameters.size(), whole.parameters.size());
  for (std::size_t i = 0; i < whole.parameters.size(); ++i) {
    EXPECT_EQ(staged.parameters[i].value, whole.parameters[i].value) << whole.parameters[i].name;
    EXPECT_EQ(staged.parameters[i].std, whole.parameters[i].std) << whole.parameters[i].name;
  }
  EXPECT_EQ(staged.not_identifiable, whole.not_identifiable);
  EXPECT_EQ(whole.solver.estimator, "least squares");
}

// The instrumental-variables stage starts from the least-squares estimate and moves it by less
// than a few of its sigma (the closed loop's lean is a fraction of a sigma on these runs), with
// an instrumental covariance of its own.
TEST(EquationErrorStages, InstrumentsRefineTheLeastSquaresEstimate) {
  const Fixture& f = Shared();
  const IdentifyConfig cfg = DefaultConfig();
  ASSERT_EQ(cfg.instruments, Instruments::kReference);
  const std::vector<ConditionedRun> runs = ConditionRuns(f.logs, f.nominal, cfg);
  ee::FitState st = ee::StartFit(runs, f.nominal, cfg);
  ee::FitNoiseModel(runs, cfg, &st);
  const std::vector<ConditionedRun> by_reference = ee::ReferenceRuns(runs);
  ee::SolveLeastSquares(runs, by_reference, cfg, &st);
  ee::RespectLoadMassBound(runs, cfg, &st);
  ee::LeastSquaresCovariance(cfg, &st);
  const std::vector<double> x_ls = st.x;
  const Eigen::MatrixXd cov_ls = st.cov;
  const std::vector<std::string> weak = ee::RefineWithInstruments(runs, by_reference, f.nominal, cfg, &st);
  EXPECT_TRUE(weak.empty());
  EXPECT_EQ(st.estimator.rfind("instrumental variables (", 0), 0u) << st.estimator;
  EXPECT_TRUE(st.warnings.empty());
  bool moved = false;
  for (std::size_t j = 0; j < x_ls.size(); ++j) {
    const double sigma = std::sqrt(cov_ls(static_cast<int>(j), static_cast<int>(j)));
    EXPECT_LT(std::abs(st.x[j] - x_ls[j]), 5 * sigma) << j;
    moved = moved || st.x[j] != x_ls[j];
    EXPECT_GT(st.cov(static_cast<int>(j), static_cast<int>(j)), 0.0);
  }
  EXPECT_TRUE(moved);
  EXPECT_NE(st.cov, cov_ls);
}

}  // namespace
}  // namespace wmrid::id
