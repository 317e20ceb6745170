// FitAmplifier and FitNoload on small synthetic cases with a known answer: clamp detection,
// hysteresis, a single branch, everything clamped; the no-load quadratic, P_f and K_t.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "wmrid/calibration/amplifier.hpp"
#include "wmrid/calibration/noload.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/models/rng.hpp"

namespace wmrid::calibration {
namespace {

// Ramp 0 -> +max -> -max -> 0 with I = clamp(g V + o + offset_down on the down branch).
AmplifierData Sweep(double g, double o, double clamp, double max_V, double down_shift, std::uint64_t seed,
                    double noise = 0.005) {
  Rng rng(seed);
  AmplifierData d;
  d.path = "sweep.csv";
  auto add = [&](double v, int b) {
    const double i = std::clamp(g * v + o + (b < 0 ? down_shift : 0.0), -clamp, clamp) + noise * rng.Normal();
    d.dac_V.push_back(v);
    d.current_A.push_back(i);
    d.branch.push_back(b);
    d.line.push_back(static_cast<int>(d.line.size()) + 2);
  };
  const int n = static_cast<int>(max_V);
  for (int k = 0; k <= n; ++k) add(k, +1);
  for (int k = n - 1; k >= -n; --k) add(k, -1);
  for (int k = -n + 1; k <= 0; ++k) add(k, +1);
  return d;
}

TEST(FitAmplifier, DetectsTheClampAndRecoversTheLine) {
  const AmplifierData d = Sweep(1.2675, -0.0094, 25.0, 22, 0.0, 3);
  AmplifierFit f;
  std::string why;
  ASSERT_TRUE(FitAmplifier(d, {}, &f, &why)) << why;
  // |1.2675 V - 0.0094| > 25 for V >= 20 (and V <= -20): 3 voltages x 2 passes x 2 polarities.
  std::size_t expected = 0;
  for (std::size_t i = 0; i < d.dac_V.size(); ++i) expected += std::fabs(1.2675 * d.dac_V[i] - 0.0094) > 25.0;
  EXPECT_EQ(f.saturated.size(), expected);
  for (std::size_t i : f.saturated) EXPECT_GE(std::fabs(d.dac_V[i]), 20.0);
  EXPECT_NEAR(f.line.fit.coef[1], 1.2675, 3 * f.line.fit.std[1]);
  EXPECT_NEAR(f.line.fit.coef[0], -0.0094, 3 * f.line.fit.std[0]);
  ASSERT_TRUE(f.clamp_positive_A && f.clamp_negative_A);
  EXPECT_NEAR(*f.clamp_positive_A, 25.0, 0.01);
  EXPECT_NEAR(*f.clamp_negative_A, -25.0, 0.01);
  EXPECT_FALSE(f.hysteresis_significant);
  EXPECT_LT(f.hysteresis_ci_low_A, 0.0);
  EXPECT_GT(f.hysteresis_ci_high_A, 0.0);
}

TEST(FitAmplifier, NoClampNoExclusion) {
  const AmplifierData d = Sweep(1.2675, -0.0094, 25.0, 10, 0.0, 4);
  AmplifierFit f;
  ASSERT_TRUE(FitAmplifier(d, {}, &f, nullptr));
  EXPECT_TRUE(f.saturated.empty());
  EXPECT_FALSE(f.clamp_positive_A.has_value());
}

TEST(FitAmplifier, HysteresisIsFoundAndSized) {
  // The down branch reads 0.05 A higher: o_up - o_down = -0.05 A.
  const AmplifierData d = Sweep(1.2695, -0.0584, 25.0, 15, 0.05, 5);
  AmplifierFit f;
  ASSERT_TRUE(FitAmplifier(d, {}, &f, nullptr));
  EXPECT_TRUE(f.hysteresis_significant);
  EXPECT_NEAR(f.hysteresis_offset_A, -0.05, 3 * f.hysteresis_offset_std_A);
  EXPECT_LT(f.hysteresis_ci_high_A, 0.0);
}

TEST(FitAmplifier, SingleBranchIsAWarning) {
  AmplifierData d = Sweep(1.2675, -0.0094, 25.0, 10, 0.0, 6);
  for (int& b : d.branch) b = +1;
  AmplifierFit f;
  ASSERT_TRUE(FitAmplifier(d, {}, &f, nullptr));
  EXPECT_FALSE(f.up.has_value());
  ASSERT_EQ(f.warnings.size(), 1u);
  EXPECT_NE(f.warnings[0].find("hysteresis not tested"), std::string::npos);
}

TEST(FitAmplifier, AllPointsOnTheClampIsAnInputError) {
  AmplifierData d;
  d.path = "clamped.csv";
  for (double v : {20.0, 21.0, 22.0, -20.0, -21.0, -22.0}) {
    d.dac_V.push_back(v);
    d.current_A.push_back(v > 0 ? 25.0 : -25.0);
    d.line.push_back(static_cast<int>(d.line.size()) + 2);
  }
  AmplifierFit f;
  try {
    FitAmplifier(d, {}, &f, nullptr);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("clamp"), std::string::npos) << e.what();
  }
}

// One misread point next to the clamp (a reading 1 A above the clamp, or a point just below it
// read 1 A high) must neither hide the clamp nor take its place: the clamp is where the current
// stays put over several DAC voltages. The old rule (points near the largest reading) saw only
// the misread point, so the real clamp points went into the line and peak_current_A was lost.
TEST(FitAmplifier, MisreadPointNextToTheClampDoesNotHideIt) {
  for (double misread_at : {21.0, 19.0, -20.0}) {
    AmplifierData d = Sweep(1.2675, -0.0094, 25.0, 22, 0.0, 7);
    std::size_t bad = d.dac_V.size();
    for (std::size_t i = 0; i < d.dac_V.size() && bad == d.dac_V.size(); ++i) {
      if (d.dac_V[i] == misread_at) bad = i;
    }
    ASSERT_LT(bad, d.dac_V.size());
    d.current_A[bad] += misread_at > 0 ? 1.0 : -1.0;
    AmplifierFit f;
    std::string why;
    ASSERT_TRUE(FitAmplifier(d, {}, &f, &why)) << why;
    ASSERT_TRUE(f.clamp_positive_A && f.clamp_negative_A && f.clamp_std_A) << "misread at " << misread_at;
    EXPECT_NEAR(*f.clamp_positive_A, 25.0, 0.01) << "misread at " << misread_at;
    EXPECT_NEAR(*f.clamp_negative_A, -25.0, 0.01) << "misread at " << misread_at;
    for (std::size_t i : f.saturated) {
      EXPECT_NE(i, bad) << "the misread point was taken for the clamp";
      EXPECT_GE(std::fabs(d.dac_V[i]), 20.0);
    }
    std::size_t clamped = 0;
    for (std::size_t i = 0; i < d.dac_V.size(); ++i) clamped += i != bad && std::fabs(1.2675 * d.dac_V[i] - 0.0094) > 25.0;
    EXPECT_EQ(f.saturated.size(), clamped) << "misread at " << misread_at;
    EXPECT_NEAR(f.line.fit.coef[1], 1.2675, 3 * f.line.fit.std[1]) << "misread at " << misread_at;
  }
}

// A current that falls as the DAC voltage rises (sign flipped in the wiring or the export) is
// refused, naming the file and the column, instead of becoming a negative amplifier gain.
TEST(FitAmplifier, NegativeGainIsAnInputError) {
  AmplifierData d = Sweep(1.2675, -0.0094, 25.0, 22, 0.0, 8);
  for (double& i : d.current_A) i = -i;
  AmplifierFit f;
  try {
    FitAmplifier(d, {}, &f, nullptr);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file, "sweep.csv");
    EXPECT_EQ(e.key, "current_A");
    EXPECT_NE(e.message.find("gain is -1.2"), std::string::npos) << e.what();
  }
}

TEST(TwoSidedNormalQuantile, KnownValues) {
  EXPECT_NEAR(TwoSidedNormalQuantile(0.95), 1.959964, 1e-6);
  EXPECT_NEAR(TwoSidedNormalQuantile(0.6826894921), 1.0, 1e-6);
}

NoloadData Noload(double Kt, double Ra, std::uint64_t seed, double noise) {
  Rng rng(seed);
  NoloadData d;
  d.paths = {"noload.csv"};
  d.motor_set = "Set_A";
  d.armature_resistance_ohm = Ra;
  d.gear_ratio = 9.9;
  const double f[3] = {0.6232, 0.0737, -0.0021}, b[3] = {-0.5951, 0.0599, 0.0015};
  for (int dir : {+1, -1}) {
    for (int k = 0; k < 20; ++k) {
      const double w = dir * (0.8 + 0.8 * k);
      const double* c = dir > 0 ? f : b;
      const double i = c[0] + c[1] * w + c[2] * w * w;
      d.wheel_speed_radps.push_back(w);
      d.current_A.push_back(i + noise * rng.Normal());
      d.voltage_V.push_back(i * Ra + Kt * w + 0.5 * noise * rng.Normal());
      d.line.push_back(static_cast<int>(d.line.size()) + 2);
      d.file.push_back(0);
    }
  }
  return d;
}

TEST(FitNoload, ExactDataGiveTheCurvesAndTheTorqueConstant) {
  const NoloadData d = Noload(0.136, 0.602, 1, 0.0);
  NoloadFit f;
  std::string why;
  ASSERT_TRUE(FitNoload(d, {}, &f, &why)) << why;
  ASSERT_TRUE(f.forward && f.reverse);
  EXPECT_NEAR(f.forward->fit.coef[0], 0.6232, 1e-9);
  EXPECT_NEAR(f.forward->fit.coef[2], -0.0021, 1e-11);
  EXPECT_NEAR(f.reverse->fit.coef[1], 0.0599, 1e-10);
  EXPECT_NEAR(f.torque_constant.coef[0], 0.136, 1e-10);
  EXPECT_NEAR(f.motor_torque_constant_Nm_per_A, 0.136 / 9.9, 1e-10);
  // Eq. B.1: P_f = V I - I^2 R_a = K_t I w exactly on noise-free data.
  EXPECT_NEAR(f.power_balance_median, 0.0, 1e-9);
  const double w = d.wheel_speed_radps[5], i = d.current_A[5];
  EXPECT_NEAR(f.forward->friction_power_W[5], 0.136 * i * w, 1e-9);
  EXPECT_NEAR(f.forward->friction_torque_Nm[5], 0.136 * i, 1e-9);
  EXPECT_NEAR(f.forward->torque_coef[1], 0.136 * 0.0737, 1e-10);
}

TEST(FitNoload, NoisyDataWithinSigma) {
  const NoloadData d = Noload(0.136, 0.602, 2, 0.01);
  NoloadFit f;
  ASSERT_TRUE(FitNoload(d, {}, &f, nullptr));
  EXPECT_NEAR(f.torque_constant.coef[0], 0.136, 3 * f.torque_constant.std[0]);
  EXPECT_NEAR(f.forward->fit.coef[0], 0.6232, 3 * f.forward->fit.std[0]);
  EXPECT_NEAR(f.reverse->fit.coef[2], 0.0015, 3 * f.reverse->fit.std[2]);
}

TEST(FitNoload, StalledPointIsLeftOutAndTooFewPointsIsAnInputError) {
  NoloadData d = Noload(0.136, 0.602, 3, 0.01);
  d.wheel_speed_radps[0] = 0.0;
  NoloadFit f;
  ASSERT_TRUE(FitNoload(d, {}, &f, nullptr));
  EXPECT_EQ(f.forward->index.size(), 19u);
  EXPECT_EQ(f.warnings.size(), 1u);
  // Three reverse points: fewer than a quadratic with a residual variance needs.
  NoloadData few = d;
  for (std::size_t i = 20; i < 37; ++i) few.wheel_speed_radps[i] = 1.0 + 0.1 * static_cast<double>(i);
  EXPECT_THROW(FitNoload(few, {}, &f, nullptr), InputError);
}

}  // namespace
}  // namespace wmrid::calibration
