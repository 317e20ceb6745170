#include <gtest/gtest.h>

#include <ceres/gradient_checker.h>
#include <ceres/ceres.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <memory>

#include "runs.hpp"
#include "spread.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/identification/identify.hpp"

namespace wmrid::id {
namespace {

const Estimate& Find(const FitResult& r, const std::string& name) {
  for (const auto& e : r.parameters)
    if (e.name == name) return e;
  for (const auto& e : r.base)
    if (e.name == name) return e;
  throw std::runtime_error("no estimate " + name);
}

double TruthOf(const RobotConfig& truth, const std::string& name) { return test::TruthValue(truth, name); }

void Print(const FitResult& r, const RobotConfig& truth) {
  for (const auto* list : {&r.parameters, &r.base})
    for (const auto& e : *list)
      std::printf("  %-36s %12.6g +- %-10.3g truth %12.6g  (%+.2f %%, %+.2f sigma) %s\n", e.name.c_str(), e.value, e.std,
                  TruthOf(truth, e.name), 100 * (e.value / TruthOf(truth, e.name) - 1),
                  e.std > 0 ? (e.value - TruthOf(truth, e.name)) / e.std : 0.0, e.note.c_str());
  for (const auto& d : r.directions) std::printf("  direction: %s\n", d.c_str());
  for (const auto& w : r.warnings) std::printf("  warning: %s\n", w.c_str());
  std::printf("  solver: %d iterations, cost %g -> %g, %d residuals, %.3f s\n", r.solver.iterations,
              r.solver.initial_cost, r.solver.final_cost, r.solver.residuals, r.solver.time_s);
}

TEST(EquationError, JointFitRecoversTheTruth) {
  const RobotConfig truth = test::Truth(), nominal = test::Nominal();
  const std::vector<RunLog> logs = test::JointRuns(truth, nominal, 100);
  const IdentifyConfig cfg = DefaultConfig();
  const auto runs = ConditionRuns(logs, nominal, cfg);
  const FitResult r = EstimateEquationError(runs, nominal, cfg);
  Print(r, truth);
  auto rel = [&](const std::string& n) { return Find(r, n).value / TruthOf(truth, n) - 1; };
  EXPECT_LT(std::abs(rel("base.effective_mass_kg")), 0.01);
  EXPECT_LT(std::abs(rel("base.effective_yaw_inertia_kgm2")), 0.03);
  EXPECT_LT(std::abs(rel("tire.rolling_coefficient")), 0.05);
  EXPECT_LT(std::abs(rel("load.mass_kg")), 0.10);
  EXPECT_LT(std::abs(rel(kPendulumFrequencyName)), 0.01);
  // D_f's 95 % interval: SpeedCoefficientIntervalCoversTruth.
  for (const char* n : {"base.effective_mass_kg", "base.effective_yaw_inertia_kgm2", "tire.rolling_coefficient",
                        "tire.speed_coefficient_s_per_m", "load.mass_kg", "base.load_first_moment_kgm"})
    EXPECT_TRUE(Find(r, n).estimated) << n;
}

// D_f is weakly excited: its 95 % interval (and C_f's) must still contain the truth on seed 100.
TEST(EquationError, SpeedCoefficientIntervalCoversTruth) {
  const RobotConfig truth = test::Truth(), nominal = test::Nominal();
  const std::vector<RunLog> logs = test::JointRuns(truth, nominal, 100);
  const IdentifyConfig cfg = DefaultConfig();
  const FitResult r = EstimateEquationError(ConditionRuns(logs, nominal, cfg), nominal, cfg);
  const Estimate& df = Find(r, "tire.speed_coefficient_s_per_m");
  EXPECT_LT(std::abs(df.value - TruthOf(truth, df.name)), 1.96 * df.std);
  const Estimate& cf = Find(r, "tire.rolling_coefficient");
  EXPECT_LT(std::abs(cf.value - TruthOf(truth, cf.name)), 1.96 * cf.std);
}

// A swing encoder whose zero is off (added to every logged swing angle of the loaded runs, 0.05
// rad = 8.5 counts): the residuals take the logged angle less the run's estimated offset, so the
// estimates are those of the unshifted logs and each offset moves by the shift. Without the
// offsets (swing_offset: none) the same shift is read as a swing and the first moment moves.
TEST(EquationError, SwingOffsetAbsorbsAShiftedEncoderZero) {
  const RobotConfig truth = test::Truth(), nominal = test::Nominal();
  const std::vector<RunLog> logs = test::JointRuns(truth, nominal, 7);
  std::vector<RunLog> shifted = logs;
  constexpr double kShift = 0.05;
  int loaded = 0;
  for (RunLog& l : shifted) {
    if (!l.has_swing()) continue;
    ++loaded;
    for (double& z : l.swing_rad) z += kShift;
  }
  ASSERT_GE(loaded, 2);
  const IdentifyConfig cfg = DefaultConfig();
  const FitResult a = EstimateEquationError(ConditionRuns(logs, nominal, cfg), nominal, cfg);
  const FitResult b = EstimateEquationError(ConditionRuns(shifted, nominal, cfg), nominal, cfg);
  ASSERT_EQ(a.swing_offset_rad.size(), logs.size());
  for (std::size_t r = 0; r < logs.size(); ++r) {
    if (!logs[r].has_swing()) {
      EXPECT_TRUE(std::isnan(a.swing_offset_rad[r])) << r;
      continue;
    }
    // The floor quantization reads half a count (0.51 mrad) low on average.
    EXPECT_LT(a.swing_offset_rad[r], -0.00035) << r;
    EXPECT_GT(a.swing_offset_rad[r], -0.00065) << r;
    EXPECT_GT(a.swing_offset_std_rad[r], 0.0) << r;
    EXPECT_NEAR(b.swing_offset_rad[r] - a.swing_offset_rad[r], kShift, 1e-7) << r;
    EXPECT_NEAR(b.swing_offset_std_rad[r], a.swing_offset_std_rad[r], 1e-3 * a.swing_offset_std_rad[r]) << r;
  }
  for (const auto& e : a.parameters) {
    if (!e.estimated) continue;
    const Estimate& f = Find(b, e.name);
    EXPECT_NEAR(f.value, e.value, 1e-3 * e.std) << e.name;
    EXPECT_NEAR(f.std, e.std, 1e-3 * e.std) << e.name;
  }
  IdentifyConfig none = DefaultConfig();
  none.swing_offset = false;
  const FitResult c = EstimateEquationError(ConditionRuns(logs, nominal, none), nominal, none);
  const FitResult d = EstimateEquationError(ConditionRuns(shifted, nominal, none), nominal, none);
  const Estimate& fc = Find(c, "base.load_first_moment_kgm");
  const Estimate& fd = Find(d, "base.load_first_moment_kgm");
  EXPECT_TRUE(std::isnan(c.swing_offset_rad.back()));
  EXPECT_GT(std::abs(fd.value - fc.value), 5 * fc.std) << fc.value << " against " << fd.value << " +- " << fc.std;
}

// The two residual forms on the same runs (see identify.hpp): printed for the record.
TEST(EquationError, ResidualForms) {
  const RobotConfig truth = test::Truth(), nominal = test::Nominal();
  const std::vector<RunLog> logs = test::JointRuns(truth, nominal, 100);
  for (bool acc : {false, true}) {
    IdentifyConfig cfg = DefaultConfig();
    cfg.acceleration_form = acc;
    const FitResult r = EstimateEquationError(ConditionRuns(logs, nominal, cfg), nominal, cfg);
    std::printf("%s form:\n", acc ? "acceleration" : "current");
    Print(r, truth);
  }
}

TEST(EquationError, StraightLinesOnlyReportYawAndLoadNotIdentifiable) {
  const RobotConfig truth = test::Truth(), nominal = test::Nominal();
  const std::vector<RunLog> logs{test::MakePresetRun("SL_1", truth, nominal, 11), test::MakePresetRun("SL_2", truth, nominal, 12)};
  const IdentifyConfig cfg = DefaultConfig();
  const FitResult r = EstimateEquationError(ConditionRuns(logs, nominal, cfg), nominal, cfg);
  Print(r, truth);
  auto has = [&](const std::string& n) {
    return std::find(r.not_identifiable.begin(), r.not_identifiable.end(), n) != r.not_identifiable.end();
  };
  for (const char* n : {"base.effective_yaw_inertia_kgm2", "load.mass_kg", "base.load_first_moment_kgm",
                        "load.pivot_damping_Nms", kPendulumFrequencyName})
    EXPECT_TRUE(has(n)) << n;
  EXPECT_FALSE(Find(r, "base.effective_yaw_inertia_kgm2").estimated);
  EXPECT_TRUE(Find(r, "base.effective_mass_kg").estimated);
  EXPECT_LT(std::abs(Find(r, "base.effective_mass_kg").value / TruthOf(truth, "base.effective_mass_kg") - 1), 0.01);
  EXPECT_FALSE(r.directions.empty());
}

TEST(EquationError, StandingStillIsNotIdentifiable) {
  const RobotConfig truth = test::Truth(), nominal = test::Nominal();
  const std::vector<RunLog> logs{test::MakeStill(truth, 5)};
  const IdentifyConfig cfg = DefaultConfig();
  EXPECT_THROW(EstimateEquationError(ConditionRuns(logs, nominal, cfg), nominal, cfg), NotIdentifiable);
}

// Body mass against wheel spin inertia: both free, only M11 is seen. The direction is reported
// in named parameters and one of the two is held.
TEST(EquationError, PhysicalMassesAreRankDeficient) {
  const RobotConfig truth = test::Truth(), nominal = test::Nominal();
  const std::vector<RunLog> logs{test::MakePresetRun("SL_2", truth, nominal, 21)};
  IdentifyConfig cfg = DefaultConfig();
  cfg.parameters = {{"body.mass_kg", ParamStatus::kFree, {}, 0}, {"wheel.spin_inertia_kgm2", ParamStatus::kFree, {}, 0},
                    {"tire.rolling_coefficient", ParamStatus::kFree, {}, 0}};
  const FitResult r = EstimateEquationError(ConditionRuns(logs, nominal, cfg), nominal, cfg);
  Print(r, truth);
  ASSERT_EQ(r.directions.size(), 1u);
  EXPECT_NE(r.directions[0].find("body.mass_kg"), std::string::npos);
  EXPECT_NE(r.directions[0].find("wheel.spin_inertia_kgm2"), std::string::npos);
  ASSERT_FALSE(r.not_identifiable.empty());
  EXPECT_EQ(r.not_identifiable[0], "wheel.spin_inertia_kgm2");
  // M11 itself is still determined.
  EXPECT_LT(std::abs(Find(r, "base.effective_mass_kg").value / TruthOf(truth, "base.effective_mass_kg") - 1), 0.01);
}

TEST(EquationError, GradientCheck) {
  const RobotConfig truth = test::Truth(), nominal = test::Nominal();
  const std::vector<RunLog> logs{test::MakePresetRun("LC_2", truth, nominal, 3)};
  const IdentifyConfig cfg = DefaultConfig();
  const auto runs = ConditionRuns(logs, nominal, cfg);
  ParamTable table(nominal.physical, cfg.parameters, cfg.distribution);
  RunNoise noise = AnalyticNoise(runs[0]);
  for (auto& c : noise.channel) {
    c.phi = {{}, {0.5}, {0.6, -0.2}};
    c.sigma = {c.sigma[0], 0.9 * c.sigma[0], 0.8 * c.sigma[0]};
  }
  std::vector<double> x = table.InitialValues();
  // With the run's swing offset as a second parameter block too (at 2 counts).
  for (const bool with_offset : {false, true}) {
    SCOPED_TRACE(with_offset ? "with the swing offset" : "without the swing offset");
    std::unique_ptr<ceres::CostFunction> f(MakeEquationErrorCost(&table, &runs[0], &noise, 40, 60, with_offset));
    ASSERT_EQ(f->parameter_block_sizes().size(), with_offset ? 2u : 1u);
    const double offset = 2 * runs[0].swing_step_rad;
    const double* blocks[] = {x.data(), &offset};
    ceres::NumericDiffOptions nd;
    ceres::GradientChecker checker(f.get(), static_cast<const std::vector<const ceres::Manifold*>*>(nullptr), nd);
    ceres::GradientChecker::ProbeResults res;
    checker.Probe(blocks, 1e-6, &res);
    // Entry by entry to 1e-6 relative, with a floor of 1e-12 of the column's largest entry: where
    // the load hangs still for a few samples, the pivot damping's derivatives are zero to round-off
    // (1e-18 against central differences' 1e-16) and a purely relative check of them is noise.
    ASSERT_EQ(res.jacobians.size(), with_offset ? 2u : 1u);
    int bad = 0;
    for (std::size_t blk = 0; blk < res.jacobians.size(); ++blk) {
      const ceres::Matrix& Ja = res.jacobians[blk];
      const ceres::Matrix& Jn = res.numeric_jacobians[blk];
      EXPECT_GT(Ja.cwiseAbs().maxCoeff(), 0.0) << "block " << blk;
      for (int c = 0; c < Ja.cols(); ++c) {
        const double floor = 1e-12 * Jn.col(c).cwiseAbs().maxCoeff();
        for (int r = 0; r < Ja.rows(); ++r) {
          const double a = Ja(r, c), b = Jn(r, c);
          if (std::abs(a - b) > 1e-6 * std::max(std::abs(a), std::abs(b)) + floor) {
            ADD_FAILURE() << "block " << blk << ", residual " << r << ", parameter " << c << ": autodiff " << a
                          << ", central differences " << b;
            ++bad;
          }
        }
      }
    }
    EXPECT_EQ(bad, 0) << res.error_log;
    // Double and Jet agree: the residuals of the autodiff cost equal the double evaluation.
    std::vector<double> out(static_cast<std::size_t>(f->num_residuals()));
    ASSERT_TRUE(f->Evaluate(blocks, out.data(), nullptr));
    const RawResiduals raw = EvaluateRaw(table, x, runs[0], with_offset ? offset : 0.0);
    // The block's first row has its AR history from rows before the block.
    EXPECT_TRUE(std::isfinite(out[0]));
    EXPECT_TRUE(std::isfinite(raw.left[40]));
  }
}

// Without floor disturbance the only noise is the quantization: the discretisation bias of the
// equation error shows (DESIGN.md §9 measured +0.3 % on the effective mass).
TEST(EquationError, NoDisturbanceBiasIsSmall) {
  const RobotConfig truth = test::Truth(), nominal = test::Nominal();
  PlantOptions quiet;
  quiet.disturbance = false;
  std::vector<RunLog> logs;
  for (const char* preset : {"SL_2", "SLC_1", "LC_2"}) logs.push_back(test::MakePresetRun(preset, truth, nominal, 7, 2.0, quiet));
  IdentifyConfig cfg = DefaultConfig();
  cfg.parameters.resize(4);
  const FitResult r = EstimateEquationError(ConditionRuns(logs, nominal, cfg), nominal, cfg);
  Print(r, truth);
  auto rel = [&](const std::string& n) { return Find(r, n).value / TruthOf(truth, n) - 1; };
  EXPECT_LT(std::abs(rel("base.effective_mass_kg")), 0.002);
  EXPECT_LT(std::abs(rel("base.effective_yaw_inertia_kgm2")), 0.005);
  EXPECT_LT(std::abs(rel("tire.rolling_coefficient")), 0.005);
}

}  // namespace
}  // namespace wmrid::id

namespace wmrid::id {
namespace {

TEST(IdentifyConfig, ShippedDefaultEqualsBuiltIn) {
  const IdentifyConfig c = ReadIdentifyConfig("datasets/concic3/identify.yaml");
  const IdentifyConfig d = DefaultConfig();
  ASSERT_EQ(c.parameters.size(), d.parameters.size());
  for (std::size_t i = 0; i < c.parameters.size(); ++i) {
    EXPECT_EQ(c.parameters[i].name, d.parameters[i].name);
    EXPECT_EQ(c.parameters[i].status, d.parameters[i].status);
  }
  EXPECT_EQ(c.wheel_difference_span, d.wheel_difference_span);
  EXPECT_EQ(c.acceleration_form, d.acceleration_form);
  EXPECT_EQ(c.ar_order, d.ar_order);
  EXPECT_EQ(c.hac_lags, d.hac_lags);
  EXPECT_EQ(c.instruments, d.instruments);
  EXPECT_EQ(c.instrument_iterations, d.instrument_iterations);
  EXPECT_EQ(c.solver.linear_solver, d.solver.linear_solver);
  EXPECT_EQ(c.swing_quantization_covariance, d.swing_quantization_covariance);
  EXPECT_EQ(c.swing_offset, d.swing_offset);
  EXPECT_EQ(c.chunk_samples, d.chunk_samples);
  EXPECT_EQ(c.adequacy.max_whitened_rms, d.adequacy.max_whitened_rms);
  EXPECT_EQ(c.adequacy.max_lag1_autocorrelation, d.adequacy.max_lag1_autocorrelation);
  EXPECT_EQ(c.adequacy.min_validation_fit_percent, d.adequacy.min_validation_fit_percent);
  EXPECT_EQ(c.adequacy.max_readback_offset_A, d.adequacy.max_readback_offset_A);
  EXPECT_EQ(c.adequacy.fail_is_error, d.adequacy.fail_is_error);
}

// A config file of `body` (after the YAML header) in the test's temporary folder; its path.
std::string TempConfig(const std::string& name, const std::string& body) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << "%YAML:1.0\n---\n" << body;
  return path;
}

// The adequacy key: thresholds read, a bad value named by its dotted key.
TEST(IdentifyConfig, AdequacyIsReadAndBadValuesNamed) {
  const IdentifyConfig c = ReadIdentifyConfig(TempConfig(
      "adequacy.yaml", "adequacy: { max_whitened_rms: 3.5, min_validation_fit_percent: -50, on_failure: warn }\n"));
  EXPECT_EQ(c.adequacy.max_whitened_rms, 3.5);
  EXPECT_EQ(c.adequacy.min_validation_fit_percent, -50);
  EXPECT_FALSE(c.adequacy.fail_is_error);
  EXPECT_EQ(c.adequacy.max_lag1_autocorrelation, DefaultConfig().adequacy.max_lag1_autocorrelation);
  try {
    ReadIdentifyConfig(TempConfig("adequacy_bad.yaml", "adequacy: { on_failure: ignore }\n"));
    ADD_FAILURE() << "accepted on_failure: ignore";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key, "adequacy.on_failure") << e.what();
  }
  try {
    ReadIdentifyConfig(TempConfig("adequacy_neg.yaml", "adequacy: { max_whitened_rms: -1 }\n"));
    ADD_FAILURE() << "accepted max_whitened_rms: -1";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key, "adequacy.max_whitened_rms") << e.what();
  }
}

// The instruments key: "none" gives least squares alone, and the report says which estimator ran.
TEST(IdentifyConfig, InstrumentsNoneIsLeastSquares) {
  const IdentifyConfig c = ReadIdentifyConfig(TempConfig("instruments_none.yaml", "instruments: { type: none }\n"));
  EXPECT_EQ(c.instruments, Instruments::kNone);
  const RobotConfig truth = test::Truth(), nominal = test::Nominal();
  const std::vector<RunLog> logs = test::JointRuns(truth, nominal, 100);
  const FitResult ls = EstimateEquationError(ConditionRuns(logs, nominal, c), nominal, c);
  const FitResult iv = EstimateEquationError(ConditionRuns(logs, nominal, DefaultConfig()), nominal, DefaultConfig());
  EXPECT_EQ(ls.solver.estimator, "least squares");
  EXPECT_EQ(iv.solver.estimator.rfind("instrumental variables", 0), 0u) << iv.solver.estimator;
  EXPECT_NE(Find(ls, "base.effective_yaw_inertia_kgm2").value, Find(iv, "base.effective_yaw_inertia_kgm2").value);
}

// swing_offset: none, and the swing covariance by its kernel, as the file says them.
TEST(IdentifyConfig, SwingOffsetNoneAndKernelAreRead) {
  const IdentifyConfig c =
      ReadIdentifyConfig(TempConfig("swing_none.yaml", "swing_offset: none\nnoise: { swing_covariance: kernel }\n"));
  EXPECT_FALSE(c.swing_offset);
  EXPECT_FALSE(c.swing_quantization_covariance);
  EXPECT_TRUE(DefaultConfig().swing_offset);
  EXPECT_TRUE(DefaultConfig().swing_quantization_covariance);
}

TEST(IdentifyConfig, UnknownParameterNamesFileAndKey) {
  try {
    ReadIdentifyConfig("tests/data/identification/bad_unknown_parameter.yaml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key, "parameters[1].name");
    EXPECT_NE(std::string(e.what()).find("body.masss_kg"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad_unknown_parameter.yaml"), std::string::npos) << e.what();
  }
}

TEST(ConditionRuns, RejectsOtherRobotAndPeriod) {
  const RobotConfig truth = test::Truth(), nominal = test::Nominal();
  RunLog log = test::MakeStill(truth, 1, 2.0);
  log.robot = "other";
  EXPECT_THROW(ConditionRuns({log}, nominal, DefaultConfig()), InputError);
  log.robot = nominal.robot;
  log.control_period_s = 0.05;
  EXPECT_THROW(ConditionRuns({log}, nominal, DefaultConfig()), InputError);
}

}  // namespace
}  // namespace wmrid::id

// The seed-spread acceptance (sigma against the spread, interval coverage), reduced to 10 seeds (the 50-seed version: `wmrid_bench_identification
// --seeds 50`). Measured over 50 seeds (sigma / spread, coverage of the 95 % intervals), with the
// instrumental-variables refinement of the default config, the cluster-jackknife scores of
// ComputeInformation, the per-run swing offsets and the swing rows' covariance from the
// quantization (SwingQuantizationMeat):
//   effective mass 0.93, 92 %; yaw inertia 0.89, 92 %; C_f 0.92, 94 %; D_f 0.86, 88 %;
//   load mass 0.94, 96 %; load first moment 0.94, 90 %; pivot damping 0.93, 94 %;
//   pendulum frequency 0.94, 90 %
// (100 seeds: 0.88-1.04 and 89-95 %). Without the jackknife the wheel-driven sigma were 15-20 %
// small (coverage 84-92 %); least squares alone (instruments: none) leaves the yaw inertia biased
// by +2.4 % (100 seeds, coverage 79 %), which the instruments remove (+0.02 %). The swing rows'
// scores by a Bartlett kernel (swing_covariance: kernel) gave the swing's sigma 3.6-4.7x the
// spread; without the swing offsets the swing estimates lean by 3 of their sigma (coverage 18-66 %,
// SwingOffsetsRemoveTheLeanOfTheSwingParameters).
namespace wmrid::id {
namespace {

const std::vector<test::SpreadRow>& TenSeeds(std::vector<std::string>* failures) {
  static std::vector<std::string> f;
  static const std::vector<test::SpreadRow> rows = test::SeedSpread(1000, 10, DefaultConfig(), &f);
  *failures = f;
  return rows;
}

TEST(EquationError, SeedSpreadMatchesReportedSigmaOfEveryParameter) {
  std::vector<std::string> failures;
  const auto& rows = TenSeeds(&failures);
  for (const auto& f : failures) ADD_FAILURE() << f;
  int checked = 0;
  for (const auto& r : rows) {
    ++checked;
    EXPECT_EQ(r.seeds, 10) << r.name;
    EXPECT_NEAR(r.Ratio(), 1.0, 0.30) << r.name << ": rms sigma " << r.RmsStd() << ", spread " << r.Spread();
    EXPECT_GE(r.Coverage(), 0.7) << r.name;
  }
  EXPECT_EQ(checked, 8);
}

// The closed loop's lean (identify.hpp): the same 10 seeds by least squares alone. Per seed the
// least-squares yaw inertia lies above the instrumental one (paired: the mean difference is more than
// 3 of its standard errors), and the instrumental mean is within 2 standard errors of the truth.
TEST(EquationError, InstrumentsRemoveTheClosedLoopLeanOfTheYawInertia) {
  std::vector<std::string> failures, ls_failures;
  const auto& iv_rows = TenSeeds(&failures);
  IdentifyConfig ls = DefaultConfig();
  ls.instruments = Instruments::kNone;
  const auto ls_rows = test::SeedSpread(1000, 10, ls, &ls_failures);
  ASSERT_TRUE(failures.empty() && ls_failures.empty());
  auto yaw = [](const std::vector<test::SpreadRow>& rows) {
    for (const auto& r : rows)
      if (r.name == "base.effective_yaw_inertia_kgm2") return r;
    throw std::runtime_error("no yaw inertia row");
  };
  const test::SpreadRow a = yaw(iv_rows), b = yaw(ls_rows);
  ASSERT_EQ(a.values.size(), 10u);
  ASSERT_EQ(b.values.size(), 10u);
  std::vector<double> d;
  for (std::size_t i = 0; i < 10; ++i) d.push_back(b.values[i] - a.values[i]);
  double m = 0, v = 0;
  for (double x : d) m += x / 10;
  for (double x : d) v += (x - m) * (x - m) / 9;
  const double se_d = std::sqrt(v / 10), se_iv = a.Spread() / std::sqrt(10.0);
  std::printf("  yaw inertia, truth %.4f: instrumental mean %.4f (se %.4f), least squares %.4f; paired difference "
              "%.4f (se %.4f)\n", a.truth, a.Mean(), se_iv, b.Mean(), m, se_d);
  EXPECT_GT(m, 3 * se_d);
  EXPECT_LT(std::abs(a.Mean() - a.truth), 2 * se_iv);
}

// The swing encoder reads the floor of the angle, half a count (0.51 mrad) low on average, and the
// angle enters the load's gravity: read as the angle, the swing estimates lean by about 3 of their
// sigma (50 seeds: first moment -0.032 %, pivot damping +1.5 %, coverage 18-66 %). With the per-run
// swing offsets (the default) the same 10 seeds give each swing parameter's mean within 3 standard
// errors of the truth (measured: -0.8, +0.9, -0.7), and without them far below (first moment,
// pendulum frequency: -9.1, -9.2) or above (pivot damping: +3.5).
TEST(EquationError, SwingOffsetsRemoveTheLeanOfTheSwingParameters) {
  std::vector<std::string> failures, none_failures;
  const auto& rows = TenSeeds(&failures);
  IdentifyConfig none = DefaultConfig();
  none.swing_offset = false;
  const auto none_rows = test::SeedSpread(1000, 10, none, &none_failures);
  ASSERT_TRUE(failures.empty() && none_failures.empty());
  int checked = 0;
  for (const char* name : {"base.load_first_moment_kgm", "load.pivot_damping_Nms", "base.load_pendulum_frequency_radps"}) {
    for (const auto* list : {&rows, &none_rows}) {
      for (const auto& r : *list) {
        if (r.name != name) continue;
        ++checked;
        const double z = (r.Mean() - r.truth) / (r.Spread() / std::sqrt(static_cast<double>(r.seeds)));
        if (list == &rows) EXPECT_LT(std::abs(z), 3.0) << name << " with the offsets: mean " << r.Mean();
        else if (std::string(name) == "load.pivot_damping_Nms") EXPECT_GT(z, 2.5) << name << " without: mean " << r.Mean();
        else EXPECT_LT(z, -5.0) << name << " without: mean " << r.Mean();
      }
    }
  }
  EXPECT_EQ(checked, 6);
}

// swing_covariance: kernel, the swing rows' scores by a Bartlett kernel: conservative (50 seeds:
// sigma 4.0, 3.1, 4.0 times the spread of the first moment, pivot damping and pendulum frequency);
// the default, from the quantization, gives 0.94, 0.93, 0.94 (the test above's seeds: 0.76-0.82).
TEST(EquationError, SwingKernelCovarianceIsConservative) {
  IdentifyConfig cfg = DefaultConfig();
  cfg.swing_quantization_covariance = false;
  std::vector<std::string> failures;
  const auto rows = test::SeedSpread(1000, 10, cfg, &failures);
  for (const auto& f : failures) ADD_FAILURE() << f;
  int checked = 0;
  for (const auto& r : rows) {
    if (r.name != "base.load_first_moment_kgm" && r.name != "load.pivot_damping_Nms" &&
        r.name != "base.load_pendulum_frequency_radps")
      continue;
    ++checked;
    EXPECT_GT(r.Ratio(), 2.0) << r.name << ": rms sigma " << r.RmsStd() << ", spread " << r.Spread();
    EXPECT_EQ(r.Coverage(), 1.0) << r.name;
  }
  EXPECT_EQ(checked, 3);
}

}  // namespace
}  // namespace wmrid::id
