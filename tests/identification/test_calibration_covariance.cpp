// The calibration's covariance in the identification's sigma (calibration_covariance.hpp): the
// calibration file carries it and reads back; the sensitivity S = d theta / d c against a
// finite difference of whole fits done here; a biased but stated calibration entry lands the
// estimate within 3 total sigma and outside 3 of the fit's alone; the pipeline's switch and its
// warning where the calibration has no covariance.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "runs.hpp"
#include "spread.hpp"
#include "wmrid/calibration/calibrate.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/identification/calibration_covariance.hpp"
#include "wmrid/identification/identify.hpp"
#include "wmrid/identification/pipeline.hpp"

namespace wmrid::id {
namespace {

namespace fs = std::filesystem;

std::string TempPath(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("wmrid_calcov_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return (dir / name).string();
}

const calibration::CalibrateResult& ShippedCalibration() {
  static const calibration::CalibrateResult r =
      calibration::Calibrate(calibration::ReadBenchFolder("datasets/concic3/calibration"));
  return r;
}

// Every fit's covariance is written by element name and reads back (YAML and JSON); the
// parameter readers pass over the section.
TEST(CalibrationCovariance, WrittenWithTheCalibrationAndReadBack) {
  const auto& cal = ShippedCalibration();
  for (const char* ext : {"yaml", "json"}) {
    const std::string path = TempPath(std::string("cal.") + ext);
    calibration::WriteCalibration(path, cal);
    const CalibrationCovariance c = ReadCalibrationCovariance(path);
    // Per drive: amplifier offset and gain, 3 + 3 no-load coefficients, the torque constant.
    ASSERT_EQ(c.names.size(), 18u) << ext;
    ASSERT_EQ(c.covariance.rows(), 18);
    std::size_t at = 0;
    for (const auto& block : cal.output.covariance) {
      for (std::size_t i = 0; i < block.names.size(); ++i) {
        EXPECT_EQ(c.names[at + i], block.names[i]);
        for (std::size_t j = 0; j < block.names.size(); ++j)
          EXPECT_EQ(c.covariance(static_cast<Eigen::Index>(at + i), static_cast<Eigen::Index>(at + j)),
                    block.covariance(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)));
      }
      at += block.names.size();
    }
    // The std section and the covariance's diagonal are the same fit's.
    const auto kt = std::find(c.names.begin(), c.names.end(), "drive.left.torque_constant_Nm_per_A") - c.names.begin();
    ASSERT_LT(kt, 18);
    EXPECT_DOUBLE_EQ(std::sqrt(c.covariance(kt, kt)), cal.output.std.std.at("drive.left.torque_constant_Nm_per_A")[0]);
    const auto off = std::find(c.names.begin(), c.names.end(), "drive.right.amplifier.offset_A") - c.names.begin();
    const auto gain = std::find(c.names.begin(), c.names.end(), "drive.right.amplifier.gain_A_per_V") - c.names.begin();
    EXPECT_NE(c.covariance(off, gain), 0.0) << "the amplifier line's offset and gain are correlated";
    RobotConfig p = ReadParams("datasets/concic3/nominal.yaml");
    ApplyParamOverlay(path, p);
    EXPECT_EQ(p.physical.left.torque_constant_Nm_per_A, cal.output.Drive("left")->torque_constant_Nm_per_A);
  }
}

TEST(CalibrationCovariance, FileWithoutItIsEmpty) {
  EXPECT_TRUE(ReadCalibrationCovariance("datasets/concic3/nominal.yaml").empty());
}

TEST(CalibrationCovariance, MalformedSectionNamesItsKey) {
  const std::string path = TempPath("bad_cov.yaml");
  auto expect = [&](const std::string& section, const std::string& key, const std::string& words) {
    std::ofstream(path) << "robot: \"concic3\"\ncovariance:\n" << section;
    try {
      ReadCalibrationCovariance(path);
      ADD_FAILURE() << "accepted: " << section;
    } catch (const InputError& e) {
      EXPECT_EQ(e.key, key) << e.what();
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  expect("  - names: [\"drive.left.mass_kg\"]\n    matrix: [1.0]\n", "covariance[0].names", "no calibrated drive");
  expect("  - names: [\"drive.left.torque_constant_Nm_per_A\"]\n    matrix: [1.0, 2.0]\n", "covariance[0].matrix",
         "expected 1 numbers");
  expect("  - names: [\"drive.left.torque_constant_Nm_per_A\"]\n    matrix: [-1.0]\n", "covariance[0].matrix",
         "negative");
  expect("  - names: [\"drive.left.amplifier.offset_A\", \"drive.left.amplifier.gain_A_per_V\"]\n"
         "    matrix: [1.0, 0.5, 0.4, 1.0]\n",
         "covariance[0].matrix", "not symmetric");
  expect("  - names: [\"drive.left.torque_constant_Nm_per_A\"]\n    matrix: [1.0]\n"
         "  - names: [\"drive.left.torque_constant_Nm_per_A\"]\n    matrix: [1.0]\n",
         "covariance[1].names", "two blocks");
}

// A moderately long open-loop log of the truth plant without load (2000 s at 10 Hz); the drives as
// the plant has them except both torque constants, which are 0.4 % high with a stated sigma of
// 0.3 % each: the calibration's error dominates the fit's.
struct Biased {
  RobotConfig plant, reference;
  std::vector<RunLog> logs;
  CalibrationCovariance cal;
  IdentifyConfig cfg = DefaultConfig();
  std::vector<ConditionedRun> runs;
};

const Biased& BiasedCase() {
  static const Biased b = [] {
    Biased out;
    out.plant = test::Truth();
    out.plant.physical.load.present = false;
    out.logs = {test::SinesLog(out.plant, 20000, 11)};
    out.reference = test::Nominal();
    out.reference.physical.left = out.plant.physical.left;
    out.reference.physical.right = out.plant.physical.right;
    out.cal.names = {"drive.left.torque_constant_Nm_per_A", "drive.right.torque_constant_Nm_per_A",
                     "drive.left.amplifier.gain_A_per_V"};
    out.cal.covariance = Eigen::MatrixXd::Zero(3, 3);
    for (int s = 0; s < 2; ++s) {
      double& kt = s == 0 ? out.reference.physical.left.torque_constant_Nm_per_A
                          : out.reference.physical.right.torque_constant_Nm_per_A;
      kt *= 1.004;
      out.cal.covariance(s, s) = std::pow(0.003 * kt, 2);
    }
    out.cal.covariance(2, 2) = std::pow(1e-4 * out.reference.physical.left.amplifier_gain_A_per_V, 2);
    out.runs = ConditionRuns(out.logs, out.reference, out.cfg);
    return out;
  }();
  return b;
}

const Estimate& Named(const FitResult& f, const std::string& name) {
  for (const auto* list : {&f.parameters, &f.base})
    for (const Estimate& e : *list)
      if (e.name == name && e.estimated) return e;
  throw std::runtime_error("not estimated: " + name);
}

TEST(CalibrationCovariance, BiasedButStatedCalibrationIsCoveredByTheTotalSigma) {
  const Biased& b = BiasedCase();
  const FitResult fit = EstimateEquationError(b.runs, b.reference, b.cfg, CalibrationInput{b.cal, &b.logs});
  ASSERT_EQ(fit.calibration_names, b.cal.names);
  const Estimate& mass = Named(fit, "base.effective_mass_kg");
  const double truth = test::TruthValue(b.plant, mass.name);
  const double error = mass.value - truth;
  EXPECT_NEAR(mass.std, std::hypot(mass.std_fit, mass.std_calibration), 1e-12 * mass.std);
  std::printf("effective mass: error %+.4g kg (%+.3f %%), sigma fit %.3g, calibration %.3g, total %.3g: z %+.2f, z fit %+.2f\n",
              error, 100 * error / truth, mass.std_fit, mass.std_calibration, mass.std, error / mass.std,
              error / mass.std_fit);
  EXPECT_GT(std::abs(error), 3 * mass.std_fit) << "the biased torque constants must show against the fit's sigma";
  EXPECT_LT(std::abs(error), 3 * mass.std) << "error " << error << " total sigma " << mass.std;
  // The torque scale enters the effective mass one for one: half of its relative sigma per drive.
  EXPECT_NEAR(mass.std_calibration / mass.value, 0.003 / std::sqrt(2.0), 0.2 * 0.003 / std::sqrt(2.0));
  for (const char* name : {"base.effective_yaw_inertia_kgm2", "tire.rolling_coefficient"}) {
    const Estimate& e = Named(fit, name);
    EXPECT_LT(std::abs(e.value - test::TruthValue(b.plant, name)), 3 * e.std) << name;
  }
  // Without the calibration's part the same fit reports the fit's sigma alone.
  const FitResult plain = EstimateEquationError(b.runs, b.reference, b.cfg);
  EXPECT_TRUE(plain.calibration_names.empty());
  EXPECT_NEAR(Named(plain, mass.name).std, mass.std_fit, 1e-9 * mass.std_fit);
  EXPECT_NEAR(Named(plain, mass.name).value, mass.value, 1e-12 * mass.value);
}

// S against whole fits (noise model, instruments and all refitted) at K_t +- 0.1 %, done here.
TEST(CalibrationCovariance, SensitivityMatchesAFiniteDifferenceOfWholeFits) {
  const Biased& b = BiasedCase();
  const FitResult fit = EstimateEquationError(b.runs, b.reference, b.cfg, CalibrationInput{b.cal, &b.logs});
  const double kt = b.reference.physical.left.torque_constant_Nm_per_A;
  const double h = 1e-3 * kt;
  std::vector<FitResult> moved;
  for (const double d : {h, -h}) {
    RobotConfig ref = b.reference;
    ref.physical.left.torque_constant_Nm_per_A += d;
    moved.push_back(EstimateEquationError(ConditionRuns(b.logs, ref, b.cfg), ref, b.cfg));
  }
  int checked = 0;
  for (std::size_t i = 0; i < fit.estimated_names.size(); ++i) {
    const std::string& name = fit.estimated_names[i];
    const double by_hand = (Named(moved[0], name).value - Named(moved[1], name).value) / (2 * h);
    const double s = fit.calibration_sensitivity(static_cast<Eigen::Index>(i), 0);
    // Within 2 % of the larger, or negligible against the estimate's own sigma per sigma of K_t.
    const double sigma_kt = std::sqrt(b.cal.covariance(0, 0));
    if (std::abs(by_hand) * sigma_kt < 0.05 * Named(fit, name).std_fit) continue;
    std::printf("d %s / d K_t,left: %.6g (S) against %.6g (whole fits)\n", name.c_str(), s, by_hand);
    EXPECT_NEAR(s, by_hand, 0.02 * std::abs(by_hand)) << name;
    ++checked;
  }
  EXPECT_GE(checked, 2) << "the effective mass and C_f at least move with K_t";
  // The effective mass scales with the mean torque constant: d M / d K_t,left = M / (2 K_t).
  const Estimate& mass = Named(fit, "base.effective_mass_kg");
  const auto im = std::find(fit.estimated_names.begin(), fit.estimated_names.end(), mass.name) - fit.estimated_names.begin();
  EXPECT_NEAR(fit.calibration_sensitivity(im, 0), mass.value / (2 * kt), 0.05 * mass.value / (2 * kt));
  // The amplifier gain acts through the re-conditioned currents: a larger gain, more current, more mass.
  EXPECT_GT(fit.calibration_sensitivity(im, 2), 0.0);
}

// The pipeline: included where the request has a covariance, a named warning where it has none,
// the fit's sigma alone with calibration_covariance: ignore.
TEST(CalibrationCovariance, PipelineIncludesWarnsOrIgnores) {
  const Biased& b = BiasedCase();
  IdentifyRequest rq;
  rq.reference = b.reference;
  rq.runs = {{"sines", b.logs[0]}};
  rq.config = b.cfg;
  rq.calibration = b.cal;
  const IdentifyResult with = Identify(rq);
  EXPECT_TRUE(with.calibration_included);
  EXPECT_FALSE(with.fit.calibration_names.empty());
  EXPECT_NE(with.sigma_includes.find("calibration's"), std::string::npos);
  auto has_warning = [](const IdentifyResult& r) {
    for (const auto& w : r.warnings)
      if (w.kind == kWarningCalibrationCovarianceMissing) return true;
    return false;
  };
  EXPECT_FALSE(has_warning(with));

  rq.calibration = {};
  const IdentifyResult missing = Identify(rq);
  EXPECT_FALSE(missing.calibration_included);
  EXPECT_TRUE(has_warning(missing));
  EXPECT_TRUE(std::isnan(Named(missing.fit, "base.effective_mass_kg").std_fit));

  rq.calibration = b.cal;
  rq.config.calibration_covariance = false;
  const IdentifyResult ignored = Identify(rq);
  EXPECT_FALSE(ignored.calibration_included);
  EXPECT_FALSE(has_warning(ignored));
  EXPECT_NE(ignored.sigma_includes.find("ignore"), std::string::npos);
  EXPECT_NEAR(Named(ignored.fit, "base.effective_mass_kg").std, Named(with.fit, "base.effective_mass_kg").std_fit,
              1e-9 * Named(ignored.fit, "base.effective_mass_kg").std);
}

TEST(CalibrationCovariance, ConfigSwitch) {
  const std::string path = TempPath("cfg.yaml");
  std::ofstream(path) << "calibration_covariance: ignore\n";
  EXPECT_FALSE(ReadIdentifyConfig(path).calibration_covariance);
  std::ofstream(path) << "calibration_covariance: include\n";
  EXPECT_TRUE(ReadIdentifyConfig(path).calibration_covariance);
  EXPECT_TRUE(DefaultConfig().calibration_covariance);
  std::ofstream(path) << "calibration_covariance: maybe\n";
  try {
    ReadIdentifyConfig(path);
    ADD_FAILURE() << "accepted 'maybe'";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key, "calibration_covariance");
  }
}

}  // namespace
}  // namespace wmrid::id
