// Acceptance on the shipped bench data (datasets/concic3/calibration): the fits against
// thesis Appendix B and truth.yaml, the effect of the robust loss, and the generator reproducing
// the shipped bytes.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "wmrid/calibration/amplifier.hpp"
#include "wmrid/calibration/bench_generator.hpp"
#include "wmrid/calibration/noload.hpp"
#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/params_io.hpp"

namespace wmrid::calibration {
namespace {

const std::string kDir = "datasets/concic3/calibration/";
constexpr std::uint64_t kSeed = 1997;  // README.md of that folder
// |estimate - truth| <= kZ sigma for every coefficient: a 1-sigma bound holds for only 68 % of
// coefficients by construction, and 16 coefficients are checked.
constexpr double kZ = 3.0;

struct Amp {
  const char* file;
  double gain, offset;  // Appendix B.2
};
const Amp kAmps[] = {{"AMP_A.csv", 1.2675, -0.0094}, {"AMP_B.csv", 1.2695, -0.0584}};

struct Curve {
  const char* file;
  int dir;
  double c[3];  // Appendix B.3
};
const Curve kCurves[] = {{"Set_A_forward.csv", +1, {0.6232, 0.0737, -0.0021}},
                         {"Set_A_reverse.csv", -1, {-0.5951, 0.0599, 0.0015}},
                         {"Set_B_forward.csv", +1, {0.5476, 0.0561, -0.0014}},
                         {"Set_B_reverse.csv", -1, {-0.4798, 0.0547, 0.0013}}};

AmplifierFit FitAmp(const AmplifierData& d, Loss loss) {
  AmplifierFitOptions o;
  o.fit.loss = loss;
  AmplifierFit f;
  std::string why;
  EXPECT_TRUE(FitAmplifier(d, o, &f, &why)) << why;
  return f;
}

DirectionFit FitCurve(const NoloadData& d, int dir, Loss loss, NoloadFit* all = nullptr) {
  NoloadFitOptions o;
  o.fit.loss = loss;
  o.torque_constant_fit.loss = loss;
  NoloadFit f;
  std::string why;
  EXPECT_TRUE(FitNoload(d, o, &f, &why)) << why;
  if (all) *all = f;
  return dir > 0 ? *f.forward : *f.reverse;
}

TEST(ShippedData, AmplifierLinesMatchAppendixB) {
  for (const Amp& a : kAmps) {
    SCOPED_TRACE(a.file);
    const AmplifierData d = ReadAmplifierData(kDir + a.file);
    const AmplifierFit f = FitAmp(d, Loss::kCauchy);
    const FitResult& r = f.line.fit;
    std::printf("%s: g = %.6f +/- %.6f (z %.2f), o = %.5f +/- %.5f (z %.2f), %zu clamped\n", a.file, r.coef[1],
                r.std[1], (r.coef[1] - a.gain) / r.std[1], r.coef[0], r.std[0], (r.coef[0] - a.offset) / r.std[0],
                f.saturated.size());
    EXPECT_NEAR(r.coef[1], a.gain, kZ * r.std[1]);
    EXPECT_NEAR(r.coef[0], a.offset, kZ * r.std[0]);
    EXPECT_NEAR(r.coef[1], a.gain, 0.002 * a.gain);
    EXPECT_FALSE(f.saturated.empty());  // the data reach the 25 A clamp
    EXPECT_FALSE(f.hysteresis_significant);
    ASSERT_TRUE(f.pin9 && f.pin8);
    EXPECT_NEAR(f.pin9->fit.coef[1], 1.0, 3 * f.pin9->fit.std[1] + 1e-6);
    EXPECT_NEAR(f.pin8->fit.coef[1], 6.0, 3 * f.pin8->fit.std[1]);
    EXPECT_GE(f.line.fit.outliers.size(), 1u);
  }
}

TEST(ShippedData, NoloadCurvesMatchAppendixB) {
  for (const Curve& c : kCurves) {
    SCOPED_TRACE(c.file);
    const DirectionFit f = FitCurve(ReadNoloadData(kDir + c.file), c.dir, Loss::kCauchy);
    for (int k = 0; k < 3; ++k) {
      std::printf("%s c%d = %.5f +/- %.5f (App. B %.4f, z %.2f)\n", c.file, k, f.fit.coef[k], f.fit.std[k], c.c[k],
                  (f.fit.coef[k] - c.c[k]) / f.fit.std[k]);
      EXPECT_NEAR(f.fit.coef[k], c.c[k], kZ * f.fit.std[k]) << "c" << k;
    }
  }
}

TEST(ShippedData, TorqueConstantMatchesTruthWithinOnePercent) {
  const RobotConfig truth = ReadParams("datasets/concic3/truth.yaml");
  for (const char* set : {"Set_A", "Set_B"}) {
    SCOPED_TRACE(set);
    NoloadData d = ReadNoloadData(kDir + set + "_forward.csv");
    MergeNoloadData(d, ReadNoloadData(kDir + set + "_reverse.csv"));
    const double kt = (std::string(set) == "Set_A" ? truth.physical.left : truth.physical.right).torque_constant_Nm_per_A;
    NoloadFit f;
    FitCurve(d, +1, Loss::kCauchy, &f);
    const FitResult& r = f.torque_constant;
    std::printf("%s K_t = %.5f +/- %.5f N m/A (truth %.4f, %+.2f %%, z %.2f)\n", set, r.coef[0], r.std[0], kt,
                100 * (r.coef[0] / kt - 1), (r.coef[0] - kt) / r.std[0]);
    EXPECT_NEAR(r.coef[0], kt, 0.01 * kt);
    EXPECT_NEAR(r.coef[0], kt, kZ * r.std[0]);
    EXPECT_NEAR(f.power_balance_median, 0.0, 0.02);
  }
}

// Without the robust loss the misread points pull at least one coefficient of every data set past
// 3 sigma (the robust fit's sigma); with it, the outliers move nothing past 1 sigma compared with
// the same readings without them (the generator can leave them out without changing the rest).
TEST(ShippedData, RobustLossIsNeeded) {
  const RobotConfig truth = ReadParams("datasets/concic3/truth.yaml");
  BenchSpec clean_spec;
  clean_spec.outliers = false;
  const auto clean = GenerateBench(truth, kSeed, clean_spec);
  auto clean_file = [&](const std::string& name) {
    for (const auto& f : clean) {
      if (f.name == name) return f.content;
    }
    ADD_FAILURE() << name;
    return std::string();
  };
  const std::string tmp = ::testing::TempDir();
  for (const Amp& a : kAmps) {
    SCOPED_TRACE(a.file);
    const AmplifierData d = ReadAmplifierData(kDir + a.file);
    const FitResult robust = FitAmp(d, Loss::kCauchy).line.fit;
    const FitResult plain = FitAmp(d, Loss::kNone).line.fit;
    WriteFileAtomic(tmp + a.file, clean_file(a.file));
    const FitResult ref = FitAmp(ReadAmplifierData(tmp + a.file), Loss::kCauchy).line.fit;
    double worst = 0;
    for (int k = 0; k < 2; ++k) {
      worst = std::max(worst, std::fabs(plain.coef[k] - robust.coef[k]) / robust.std[k]);
      EXPECT_LT(std::fabs(robust.coef[k] - ref.coef[k]), robust.std[k]) << "c" << k;
    }
    std::printf("%s: robust off moves a coefficient by %.1f sigma\n", a.file, worst);
    EXPECT_GT(worst, 3.0);
  }
  for (const Curve& c : kCurves) {
    SCOPED_TRACE(c.file);
    const NoloadData d = ReadNoloadData(kDir + c.file);
    const DirectionFit robust = FitCurve(d, c.dir, Loss::kCauchy);
    const DirectionFit plain = FitCurve(d, c.dir, Loss::kNone);
    WriteFileAtomic(tmp + c.file, clean_file(c.file));
    const DirectionFit ref = FitCurve(ReadNoloadData(tmp + c.file), c.dir, Loss::kCauchy);
    double worst = 0;
    for (int k = 0; k < 3; ++k) {
      worst = std::max(worst, std::fabs(plain.fit.coef[k] - robust.fit.coef[k]) / robust.fit.std[k]);
      EXPECT_LT(std::fabs(robust.fit.coef[k] - ref.fit.coef[k]), robust.fit.std[k]) << "c" << k;
    }
    std::printf("%s: robust off moves a coefficient by %.1f sigma\n", c.file, worst);
    EXPECT_GT(worst, 3.0);
  }
}

TEST(ShippedData, GeneratorReproducesTheShippedBytes) {
  const RobotConfig truth = ReadParams("datasets/concic3/truth.yaml");
  const auto files = GenerateBench(truth, kSeed);
  ASSERT_EQ(files.size(), 6u);
  for (const auto& f : files) EXPECT_EQ(f.content, ReadFileBytes(kDir + f.name)) << f.name;
  // Another seed gives other readings.
  EXPECT_NE(GenerateBench(truth, kSeed + 1)[0].content, files[0].content);
}

}  // namespace
}  // namespace wmrid::calibration
