// Tracking scores from a log alone: closed-form cases of the dead reckoning and the indices.
#include <gtest/gtest.h>

#include <cmath>

#include "wmrid/control/reference.hpp"
#include "wmrid/control/scores.hpp"

namespace wmrid {
namespace {

constexpr double kR = 0.075, kB = 0.25;

// A log whose encoders follow `ref` exactly, plus a path offset `ds` and a heading offset `dpsi`.
RunLog LogFollowing(const Reference& ref, int n, double ds, double dpsi) {
  RunLog log;
  log.control_period_s = 0.1;
  for (int k = 0; k < n; ++k) {
    const DesiredState d = ref.At(k * 0.1);
    const double s = d.s_m - ds, psi = d.psi_rad - dpsi;
    log.t_s.push_back(k * 0.1);
    log.wheel_left_rad.push_back((s - kB * psi) / kR);
    log.wheel_right_rad.push_back((s + kB * psi) / kR);
    for (auto* c : {&log.dac_left_V, &log.dac_right_V, &log.current_left_A, &log.current_right_A}) c->push_back(0);
    log.s_d_m.push_back(d.s_m);
    log.psi_d_rad.push_back(d.psi_rad);
    log.u1_d_mps.push_back(d.u1_mps);
    log.u6_d_radps.push_back(d.u6_radps);
  }
  return log;
}

TEST(Scores, PerfectTrackingScoresZero) {
  const Reference ref(MakePreset("LC_2"));
  const TrackingIndices x = ScoreRun(LogFollowing(ref, 301, 0, 0), kR, kB);
  EXPECT_LT(x.path_length_m.max, 1e-12);
  EXPECT_LT(x.heading_rad.max, 1e-12);
  // The speeds are both first differences over the same period: no lag shows as error.
  EXPECT_LT(x.forward_speed_mps.max, 1e-10);
  EXPECT_LT(x.yaw_rate_radps.max, 1e-10);
}

TEST(Scores, ConstantOffsetsGiveTheirOwnSize) {
  const Reference ref(MakePreset("SL_2"));
  const TrackingIndices x = ScoreRun(LogFollowing(ref, 291, 0.01, -0.002), kR, kB);
  EXPECT_NEAR(x.path_length_m.rms, 0.01, 1e-12);
  EXPECT_NEAR(x.path_length_m.max, 0.01, 1e-12);
  EXPECT_NEAR(x.path_length_m.ss, 0.01, 1e-12);
  EXPECT_NEAR(x.heading_rad.rms, 0.002, 1e-12);
  EXPECT_LT(x.forward_speed_mps.max, 1e-10);  // a constant offset has no speed error
}

TEST(Scores, RmsOfAKnownSignal) {
  // Error e_k = 0.001 k on 11 rows: rms = 0.001 sqrt(sum k^2 / 11) = 0.001 sqrt(35), max 0.01.
  const Reference ref(MakePreset("SL_2"));
  RunLog log = LogFollowing(ref, 11, 0, 0);
  for (int k = 0; k < 11; ++k) {
    log.wheel_left_rad[k] -= 0.001 * k / kR;
    log.wheel_right_rad[k] -= 0.001 * k / kR;
  }
  const TrackingIndices x = ScoreRun(log, kR, kB);
  EXPECT_NEAR(x.path_length_m.rms, 0.001 * std::sqrt(35.0), 1e-12);
  EXPECT_NEAR(x.path_length_m.max, 0.01, 1e-12);
  EXPECT_NEAR(x.path_length_m.ss, 0.01, 1e-12);
  EXPECT_NEAR(x.forward_speed_mps.rms, 0.01, 1e-10);  // 1 mm per 0.1 s on every row after the first
}

TEST(Scores, ALogWithoutDesiredColumnsIsScoredAgainstTheNamedPreset) {
  const Reference ref(MakePreset("LC_2"));
  RunLog log = LogFollowing(ref, 301, 0.003, 0.001);
  const TrackingIndices with = ScoreRun(log, kR, kB);
  log.s_d_m.clear();
  log.psi_d_rad.clear();
  log.u1_d_mps.clear();
  log.u6_d_radps.clear();
  EXPECT_THROW(ScoreRun(log, kR, kB), std::invalid_argument);
  const TrackingIndices named = ScoreRun(log, kR, kB, &ref);
  EXPECT_DOUBLE_EQ(with.path_length_m.rms, named.path_length_m.rms);
  EXPECT_DOUBLE_EQ(with.yaw_rate_radps.max, named.yaw_rate_radps.max);
}

TEST(Scores, GeometryFromTheLogMetadata) {
  RunLog log;
  double r = 0, b = 0;
  EXPECT_FALSE(LogGeometry(log, &r, &b));
  log.extra_metadata = {{"wheel_radius_m", "0.075"}, {"half_track_m", "0.25"}};
  ASSERT_TRUE(LogGeometry(log, &r, &b));
  EXPECT_EQ(r, 0.075);
  EXPECT_EQ(b, 0.25);
  log.extra_metadata[1].second = "-1";
  EXPECT_FALSE(LogGeometry(log, &r, &b));
}

TEST(Reference, TableInterpolationMatchesTheTrajectory) {
  const Trajectory tr = MakePreset("LC_2");
  std::vector<DesiredState> rows;
  for (int k = 0; k <= 200; ++k) rows.push_back(Evaluate(tr, k * 0.1));
  const Reference table("LC_2", rows), exact(tr);
  for (double t : {0.05, 3.33, 10.0, 17.77}) {
    EXPECT_NEAR(table.At(t).s_m, exact.At(t).s_m, 1e-6) << t;
    EXPECT_NEAR(table.At(t).psi_rad, exact.At(t).psi_rad, 1e-7) << t;
    EXPECT_NEAR(table.At(t).u1_mps, exact.At(t).u1_mps, 1e-5) << t;
  }
  EXPECT_EQ(table.At(25.0).u1_mps, 0.0);
  EXPECT_EQ(table.At(25.0).s_m, rows.back().s_m);
  EXPECT_THROW(Reference("x", {rows[0]}), std::invalid_argument);
}

TEST(Reference, PresetLoadOverridesTheFile) {
  RobotConfig c;
  c.physical.load.present = true;
  c.physical.load.mass_kg = 20;
  c.physical.load.inertia_kgm2 = {0.2, 0.2, 0.1};
  ApplyLoad(MakePreset("SL_1").load(), &c);
  EXPECT_FALSE(c.physical.load.present);
  c.physical.load.present = true;
  ApplyLoad(MakePreset("HSLC").load(), &c);
  EXPECT_TRUE(c.physical.load.present);
  EXPECT_EQ(c.physical.load.mass_kg, 40);
  EXPECT_EQ(c.physical.load.arm_length_m, 0.5);
  EXPECT_EQ(c.physical.load.pivot_height_m, 0.75);
  EXPECT_NEAR(c.physical.load.inertia_kgm2[0], 0.4, 1e-12);
  EXPECT_EQ(RunSamples(30.0, 0.1), 401);  // 30 s + 10 s settling, both ends
}

}  // namespace
}  // namespace wmrid
