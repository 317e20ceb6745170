// Trajectory generation (thesis Ch. 5) against closed forms, finite differences, integration and
// the peak values the thesis quotes (DESIGN.md §5).
#include "wmrid/control/trajectory.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "wmrid/datasets/error.hpp"

namespace wmrid {
namespace {

// The thesis prints peaks to 3 significant figures (0.144, 0.0442, 0.0137, 0.512) or fewer
// (0.07, 0.16): the check is |measured - quoted| <= half a unit in the last quoted digit.
double HalfUlpOfQuoted(int decimals) { return 0.5 * std::pow(10.0, -decimals); }

// Largest signed value of a field on a 1 ms grid (error ~ f'' dt^2 / 8, far below the checks).
double SignedMax(const Trajectory& tr, double DesiredState::*field) {
  double best = -1e300;
  for (int i = 0; i <= static_cast<int>(tr.duration_s() * 1000); ++i)
    best = std::max(best, Evaluate(tr, i * 1e-3).*field);
  return best;
}

constexpr double kR = 0.15;  // CONCIC III wheel radius [m] (§7.2.1)
constexpr double kB = 0.25;  // half track [m] (App. C)
const std::string kData = "tests/data/control/";

// --- thesis checks ---------------------------------------------------------------------------

TEST(TrajectoryPresets, LC2PeaksMatchThesis) {
  const Trajectory lc2 = MakePreset("LC_2");
  const TrajectoryPeaks pk = FindPeaks(lc2);
  EXPECT_NEAR(pk.du1_mps2, 0.144, HalfUlpOfQuoted(3));     // §6.4, §8.3.4
  EXPECT_NEAR(pk.du1_mps2, 0.1444, HalfUlpOfQuoted(4));    // §6.4 table note
  EXPECT_NEAR(pk.u6_radps, 0.0442, HalfUlpOfQuoted(4));    // §6.4, §8.3.4
  // The thesis's 0.0137 rad/s^2 (§6.4, §8.3.4) is the largest *positive* angular acceleration,
  // on the lobes at t = 0.26 T and 0.74 T. The largest magnitude is at the midpoint, where
  // du6 = y''' xdot^2 / (1 + y'^2) = -30 (y_l / x_l^3) (1.875 x_l / T)^2 / (1 + 0.1875^2):
  // -0.0255 rad/s^2, the value §6.5 quotes (scaled by 4) for the 10 s lane change.
  EXPECT_NEAR(SignedMax(lc2, &DesiredState::du6_radps2), 0.0137, HalfUlpOfQuoted(4));
  const double mid = 30.0 * 1e-3 * 0.9375 * 0.9375 / (1.0 + 0.1875 * 0.1875);
  EXPECT_NEAR(pk.du6_radps2, mid, 1e-12);
  EXPECT_NEAR(Evaluate(lc2, 10.0).du6_radps2, -mid, 1e-15);
  // Top speed, closed form: xdot peaks at tau = 1/2 at 1.875 x_l / T, where the slope is also
  // largest (1.875 y_l / x_l). The thesis's "top speed of 1 m/s" is the drive limit, rounded.
  const double top = 1.875 * 10.0 / 20.0 * std::sqrt(1.0 + 0.1875 * 0.1875);
  EXPECT_NEAR(pk.u1_mps, top, 1e-9);
  EXPECT_NEAR(pk.u1_mps, 1.0, 0.05);
}

TEST(TrajectoryPresets, SL2PeakAccelerationMatchesThesis) {
  const TrajectoryPeaks pk = FindPeaks(MakePreset("SL_2"));
  EXPECT_NEAR(pk.du1_mps2, 0.16, HalfUlpOfQuoted(2));  // §6.3, §8.3.2
  // Rest-to-rest quintic: max chi'' = 10 / sqrt(3), max chi' = 15 / 8.
  EXPECT_NEAR(pk.du1_mps2, 10.0 / 361.0 * 10.0 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(pk.u1_mps, 10.0 / 19.0 * 1.875, 1e-12);
  EXPECT_NEAR(pk.u1_mps, 1.0, 0.05);  // "a maximum speed of 1 m/s"
  EXPECT_DOUBLE_EQ(pk.u6_radps, 0.0);
}

TEST(TrajectoryPresets, SL1PeaksMatchThesis) {
  const Trajectory sl1 = MakePreset("SL_1");
  EXPECT_DOUBLE_EQ(sl1.duration_s(), 40.0);
  EXPECT_NEAR(sl1.path_length_m(), 15.0, 1e-12);
  const TrajectoryPeaks pk = FindPeaks(sl1);
  EXPECT_NEAR(pk.u1_mps, 0.512, HalfUlpOfQuoted(3));
  EXPECT_NEAR(pk.du1_mps2, 0.07, HalfUlpOfQuoted(2));
  // Closed form of chi = 4 tau^3 - 4.5 tau^4 + 1.5 tau^5: chi'(0.8) = 1.536, and chi'' peaks at
  // tau = (108 - sqrt(3024)) / 180.
  EXPECT_NEAR(pk.u1_mps, 1.536 * 5.0 / 15.0, 1e-12);
  const double tau = (108.0 - std::sqrt(3024.0)) / 180.0;
  const double ddchi = 24.0 * tau - 54.0 * tau * tau + 30.0 * tau * tau * tau;
  EXPECT_NEAR(pk.du1_mps2, ddchi * 5.0 / 225.0, 1e-12);
  EXPECT_NEAR(pk.du1_mps2, 0.0700, HalfUlpOfQuoted(4));
  // The overshoot is at t = 12 s (and mirrored at 28 s); the joints are at 0.5 m/s.
  EXPECT_NEAR(Evaluate(sl1, 12.0).u1_mps, 0.512, 1e-12);
  EXPECT_NEAR(Evaluate(sl1, 28.0).u1_mps, 0.512, 1e-12);
  for (double t : {15.0, 20.0, 25.0}) EXPECT_NEAR(Evaluate(sl1, t).u1_mps, 0.5, 1e-12) << t;
}

// §8.3.3 (LC_1) and §6.5 (the 10 s lane change of HSLC) quote their peaks too.
TEST(TrajectoryPresets, LC1AndHSLCPeaksMatchThesis) {
  const TrajectoryPeaks lc1 = FindPeaks(MakePreset("LC_1"));
  EXPECT_NEAR(lc1.du1_mps2, 0.0963, HalfUlpOfQuoted(4));
  EXPECT_NEAR(lc1.u6_radps, 0.04, HalfUlpOfQuoted(2));
  // As for LC_2: the largest positive value (the ratio "1.7" of §8.3.4 is 0.0137 / 0.0081).
  EXPECT_NEAR(SignedMax(MakePreset("LC_1"), &DesiredState::du6_radps2), 0.0081,
              HalfUlpOfQuoted(4));
  const Trajectory hslc_tr = MakePreset("HSLC");
  const TrajectoryPeaks hslc = FindPeaks(hslc_tr);
  EXPECT_NEAR(hslc.u1_mps, 1.9, HalfUlpOfQuoted(1));
  EXPECT_NEAR(hslc.du1_mps2, 0.578, HalfUlpOfQuoted(3));
  EXPECT_NEAR(hslc.du6_radps2, 0.102, HalfUlpOfQuoted(3));  // "at the mid point"
  EXPECT_NEAR(Evaluate(hslc_tr, 5.0).du6_radps2, -hslc.du6_radps2, 1e-15);
  // The yaw rate scales exactly as 1/T between LC_2 and this 10 s change of the same geometry,
  // so the thesis's 0.0442 (LC_2) and 0.089 here disagree in the third digit (0.0884); we
  // match 0.0442 to 4 figures and 0.089 to 1 %.
  EXPECT_NEAR(hslc.u6_radps, 0.089, 0.01 * 0.089);
  EXPECT_NEAR(hslc.u6_radps, 2.0 * FindPeaks(MakePreset("LC_2")).u6_radps, 1e-12);
}

TEST(TrajectoryPresets, NamesAndLoads) {
  for (const std::string& name : PresetNames()) {
    const Trajectory t = MakePreset(name);
    EXPECT_EQ(t.name(), name);
    EXPECT_GT(t.duration_s(), 0.0);
  }
  EXPECT_FALSE(MakePreset("SL_1").load().present);
  EXPECT_FALSE(MakePreset("MLC_1").load().present);
  const LoadSpec l20 = MakePreset("LC_2").load();
  EXPECT_TRUE(l20.present);
  EXPECT_DOUBLE_EQ(l20.mass_kg, 20.0);
  EXPECT_DOUBLE_EQ(l20.arm_length_m, 0.4);
  EXPECT_DOUBLE_EQ(l20.pivot_height_m, 0.65);
  const LoadSpec l40 = MakePreset("HSLC").load();
  EXPECT_TRUE(l40.present);
  EXPECT_DOUBLE_EQ(l40.mass_kg, 40.0);
  EXPECT_DOUBLE_EQ(l40.arm_length_m, 0.5);
  EXPECT_DOUBLE_EQ(l40.pivot_height_m, 0.75);
  EXPECT_DOUBLE_EQ(MakePreset("HLC_1").duration_s(), 5.0);
}

TEST(TrajectoryPresets, UnknownNameListsValidOnes) {
  try {
    MakePreset("LC_3");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("LC_3"), std::string::npos) << msg;
    for (const std::string& name : PresetNames()) EXPECT_NE(msg.find(name), std::string::npos) << msg;
  }
}

// --- kinematics of the lane change -------------------------------------------------------------

TEST(LaneChange, EndsAtTheOffsetLaneAtRest) {
  const Trajectory lc = MakeLaneChange("lc", 15.0, 2.0, 30.0);
  for (double t : {30.0, 31.0, 1e6}) {
    const DesiredState d = Evaluate(lc, t);
    EXPECT_NEAR(d.x_m, 15.0, 1e-12);
    EXPECT_NEAR(d.y_m, 2.0, 1e-12);
    EXPECT_NEAR(d.psi_rad, 0.0, 1e-15);
    EXPECT_EQ(d.u1_mps, 0.0);
    EXPECT_EQ(d.u6_radps, 0.0);
    EXPECT_EQ(d.du1_mps2, 0.0);
    EXPECT_EQ(d.du6_radps2, 0.0);
    EXPECT_NEAR(d.s_m, lc.path_length_m(), 1e-12);
  }
  // Just before the end the state tends to the held one: no jump at T.
  const DesiredState before = Evaluate(lc, 30.0 - 1e-7);
  EXPECT_NEAR(before.u1_mps, 0.0, 1e-12);
  EXPECT_NEAR(before.du1_mps2, 0.0, 1e-6);
  EXPECT_NEAR(before.y_m, 2.0, 1e-12);
  const DesiredState start = Evaluate(lc, 0.0);
  EXPECT_EQ(start.x_m, 0.0);
  EXPECT_EQ(start.s_m, 0.0);
  EXPECT_EQ(start.u1_mps, 0.0);
  // Longer than the chord, shorter than the two legs.
  EXPECT_GT(lc.path_length_m(), std::hypot(15.0, 2.0));
  EXPECT_LT(lc.path_length_m(), 17.0);
}

// Simpson integration of the speeds over a fine grid must reproduce x, y, s and psi.
TEST(LaneChange, PositionIntegratesTheSpeeds) {
  for (const char* name : {"LC_2", "HLC_1", "SL_1"}) {
    const Trajectory tr = MakePreset(name);
    const int n = 20000;  // even
    const double h = tr.duration_s() / n;
    double x = 0, y = 0, s = 0, psi = 0;
    for (int i = 0; i <= n; ++i) {
      const DesiredState d = Evaluate(tr, i * h);
      const double wgt = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
      x += wgt * d.u1_mps * std::cos(d.psi_rad);
      y += wgt * d.u1_mps * std::sin(d.psi_rad);
      s += wgt * d.u1_mps;
      psi += wgt * d.u6_radps;
    }
    x *= h / 3, y *= h / 3, s *= h / 3, psi *= h / 3;
    const DesiredState end = Evaluate(tr, tr.duration_s());
    EXPECT_NEAR(x, end.x_m, 1e-9) << name;
    EXPECT_NEAR(y, end.y_m, 1e-9) << name;
    EXPECT_NEAR(s, end.s_m, 1e-9) << name;
    EXPECT_NEAR(psi, 0.0, 1e-12) << name;
    // And at an intermediate time: integrate to t = 0.3 T.
    const double tm = 0.3 * tr.duration_s();
    const double hm = tm / n;
    double xm = 0, ym = 0, sm = 0, psim = 0;
    for (int i = 0; i <= n; ++i) {
      const DesiredState d = Evaluate(tr, i * hm);
      const double wgt = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
      xm += wgt * d.u1_mps * std::cos(d.psi_rad);
      ym += wgt * d.u1_mps * std::sin(d.psi_rad);
      sm += wgt * d.u1_mps;
      psim += wgt * d.u6_radps;
    }
    const DesiredState mid = Evaluate(tr, tm);
    EXPECT_NEAR(xm * hm / 3, mid.x_m, 1e-9) << name;
    EXPECT_NEAR(ym * hm / 3, mid.y_m, 1e-9) << name;
    EXPECT_NEAR(sm * hm / 3, mid.s_m, 1e-9) << name;
    EXPECT_NEAR(psim * hm / 3, mid.psi_rad, 1e-11) << name;
  }
}

// Fourth-order central differences with h = 1 ms: truncation ~ h^4 f^(5) / 30 and rounding
// ~ 1e-16 / h, both below 1e-11 for these trajectories; the tolerance is 1e-10.
TEST(LaneChange, DerivativesMatchFiniteDifferences) {
  for (const char* name : {"LC_2", "HLC_1", "SL_1", "LC_1"}) {
    const Trajectory tr = MakePreset(name);
    const double h = 1e-3;
    const auto fd = [&](double t, double DesiredState::*f) {
      return (8.0 * (Evaluate(tr, t + h).*f - Evaluate(tr, t - h).*f) -
              (Evaluate(tr, t + 2 * h).*f - Evaluate(tr, t - 2 * h).*f)) /
             (12.0 * h);
    };
    for (int i = 1; i < 100; ++i) {
      const double t = tr.duration_s() * i / 100.0 + 1.234e-2;  // off the SL_1 joints
      const DesiredState c = Evaluate(tr, t);
      EXPECT_NEAR(fd(t, &DesiredState::s_m), c.u1_mps, 1e-10) << name << " t=" << t;
      EXPECT_NEAR(fd(t, &DesiredState::psi_rad), c.u6_radps, 1e-10) << name << " t=" << t;
      EXPECT_NEAR(fd(t, &DesiredState::u1_mps), c.du1_mps2, 1e-10) << name << " t=" << t;
      EXPECT_NEAR(fd(t, &DesiredState::u6_radps), c.du6_radps2, 1e-10) << name << " t=" << t;
    }
  }
}

// The thesis's Cartesian route (Eqs. 5.14-5.19) to the same quantities, computed here from the
// quintics directly: u1 = xd c + yd s, u6 = (-xdd s + ydd c) / u1, du1 = xdd c + ydd s,
// du6 = (-xddd s + yddd c) / u1 - 2 du1 u6 / u1.
TEST(LaneChange, AgreesWithThesisCartesianForm) {
  const double xl = 10.0, yl = 1.0, T = 20.0;
  const Trajectory tr = MakeLaneChange("lc", xl, yl, T);
  for (int i = 1; i < 50; ++i) {
    const double tau = i / 50.0;
    const double chi = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
    const double x1 = xl / T * 30 * tau * tau * (1 - tau) * (1 - tau);
    const double x2 = xl / (T * T) * 60 * tau * (1 - tau) * (1 - 2 * tau);
    const double x3 = xl / (T * T * T) * 60 * (1 - 6 * tau + 6 * tau * tau);
    const double y1p = yl / xl * 30 * chi * chi * (1 - chi) * (1 - chi);
    const double y2p = yl / (xl * xl) * 60 * chi * (1 - chi) * (1 - 2 * chi);
    const double y3p = yl / (xl * xl * xl) * 60 * (1 - 6 * chi + 6 * chi * chi);
    const double yd = y1p * x1;
    const double ydd = y2p * x1 * x1 + y1p * x2;
    const double yddd = y3p * x1 * x1 * x1 + 3 * y2p * x1 * x2 + y1p * x3;  // Eq. 5.19
    const double psi = std::atan2(yd, x1);
    const double c = std::cos(psi), s = std::sin(psi);
    const double u1 = x1 * c + yd * s;
    const double u6 = (-x2 * s + ydd * c) / u1;
    const double du1 = x2 * c + ydd * s;
    const double du6 = (-x3 * s + yddd * c) / u1 - 2 * du1 * u6 / u1;
    const DesiredState d = Evaluate(tr, tau * T);
    EXPECT_NEAR(d.psi_rad, psi, 1e-14);
    EXPECT_NEAR(d.u1_mps, u1, 1e-14);
    EXPECT_NEAR(d.u6_radps, u6, 1e-14);
    EXPECT_NEAR(d.du1_mps2, du1, 1e-14);
    EXPECT_NEAR(d.du6_radps2, du6, 1e-14);
    EXPECT_NEAR(d.x_m, xl * chi, 1e-13);
  }
}

TEST(LaneChange, RightIsTheMirrorOfLeft) {
  const Trajectory left = MakeLaneChange("l", 10.0, 1.0, 10.0);
  const Trajectory right = MakeLaneChange("r", 10.0, -1.0, 10.0);
  EXPECT_DOUBLE_EQ(left.path_length_m(), right.path_length_m());
  for (int i = 0; i <= 40; ++i) {
    const double t = 0.25 * i;
    const DesiredState l = Evaluate(left, t), r = Evaluate(right, t);
    EXPECT_DOUBLE_EQ(l.s_m, r.s_m);
    EXPECT_DOUBLE_EQ(l.x_m, r.x_m);
    EXPECT_DOUBLE_EQ(l.u1_mps, r.u1_mps);
    EXPECT_DOUBLE_EQ(l.du1_mps2, r.du1_mps2);
    EXPECT_DOUBLE_EQ(l.y_m, -r.y_m);
    EXPECT_DOUBLE_EQ(l.psi_rad, -r.psi_rad);
    EXPECT_DOUBLE_EQ(l.u6_radps, -r.u6_radps);
    EXPECT_DOUBLE_EQ(l.du6_radps2, -r.du6_radps2);
  }
  // A left change turns left first (positive yaw rate, §6.4), then back.
  EXPECT_GT(Evaluate(left, 2.5).u6_radps, 0.0);
  EXPECT_LT(Evaluate(left, 7.5).u6_radps, 0.0);
}

TEST(StraightLine, JointsAreContinuousInSpeedAndAcceleration) {
  const Trajectory sl1 = MakePreset("SL_1");
  for (double tj : {15.0, 25.0}) {
    const DesiredState a = Evaluate(sl1, tj - 1e-9), b = Evaluate(sl1, tj + 1e-9);
    EXPECT_NEAR(a.s_m, b.s_m, 1e-8);
    EXPECT_NEAR(a.u1_mps, b.u1_mps, 1e-9);
    EXPECT_NEAR(a.du1_mps2, b.du1_mps2, 1e-9);
    EXPECT_NEAR(b.du1_mps2, 0.0, 1e-9);
  }
  for (int i = 0; i <= 400; ++i) {
    const DesiredState d = Evaluate(sl1, 0.1 * i);
    EXPECT_EQ(d.y_m, 0.0);
    EXPECT_EQ(d.psi_rad, 0.0);
    EXPECT_EQ(d.u6_radps, 0.0);
    EXPECT_DOUBLE_EQ(d.s_m, d.x_m);
    EXPECT_GE(d.u1_mps, 0.0);
  }
}

TEST(StraightLine, RejectsInconsistentSegments) {
  EXPECT_THROW(Trajectory("j", {RestToSpeed(5, 15, 0.5), SpeedToRest(5, 15, 0.6)}),
               std::invalid_argument);                                       // speed jump
  EXPECT_THROW(Trajectory("e", {RestToSpeed(5, 15, 0.5)}), std::invalid_argument);  // not at rest
  EXPECT_THROW(Trajectory("r", {RestToSpeed(1, 15, 0.5), SpeedToRest(1, 15, 0.5)}),
               std::invalid_argument);                                       // reverses
  EXPECT_THROW(Trajectory("n", {RestToRest(10, -1)}), std::invalid_argument);
  EXPECT_THROW(Trajectory("n", {RestToRest(std::nan(""), 10)}), std::invalid_argument);
  EXPECT_THROW(Trajectory("z", {}), std::invalid_argument);
  EXPECT_THROW(Evaluate(MakePreset("SL_2"), std::nan("")), std::invalid_argument);
}

// --- the sampled table -----------------------------------------------------------------------

TEST(TrajectoryTable, RowsAndJointTable) {
  const Trajectory lc2 = MakePreset("LC_2");
  const TrajectoryTable tab = Sample(lc2, kR, kB);
  ASSERT_EQ(tab.size(), 201u);
  EXPECT_EQ(tab.t_s.back(), 20.0);
  EXPECT_NEAR(tab.t_s[37], 3.7, 1e-15);
  for (const auto* col : {&tab.s_m, &tab.psi_rad, &tab.u1_mps, &tab.u6_radps, &tab.du1_mps2,
                          &tab.du6_radps2, &tab.x_m, &tab.y_m, &tab.theta_left_rad,
                          &tab.theta_right_rad, &tab.dtheta_left_radps, &tab.dtheta_right_radps,
                          &tab.ddtheta_left_radps2, &tab.ddtheta_right_radps2}) {
    EXPECT_EQ(col->size(), tab.size());
  }
  // Trapezoid of the joint speeds with the Euler-Maclaurin end correction -h^2/12 (f'(t) - f'(0)),
  // f' the joint acceleration of the table: O(h^4), ~1e-7 rad here.
  double th_l = 0, th_r = 0;
  for (std::size_t k = 0; k < tab.size(); ++k) {
    // Eq. 3.30 inverted: u1 = r (wL + wR) / 2, u6 = r (wR - wL) / (2 b).
    EXPECT_NEAR(kR * (tab.dtheta_left_radps[k] + tab.dtheta_right_radps[k]) / 2, tab.u1_mps[k], 1e-15);
    EXPECT_NEAR(kR * (tab.dtheta_right_radps[k] - tab.dtheta_left_radps[k]) / (2 * kB),
                tab.u6_radps[k], 1e-15);
    EXPECT_NEAR(kR * (tab.ddtheta_right_radps2[k] - tab.ddtheta_left_radps2[k]) / (2 * kB),
                tab.du6_radps2[k], 1e-15);
    if (k > 0) {
      th_l += 0.05 * (tab.dtheta_left_radps[k] + tab.dtheta_left_radps[k - 1]);
      th_r += 0.05 * (tab.dtheta_right_radps[k] + tab.dtheta_right_radps[k - 1]);
    }
    const double c = 0.01 / 12.0;
    EXPECT_NEAR(th_l - c * (tab.ddtheta_left_radps2[k] - tab.ddtheta_left_radps2[0]),
                tab.theta_left_rad[k], 1e-6) << k;
    EXPECT_NEAR(th_r - c * (tab.ddtheta_right_radps2[k] - tab.ddtheta_right_radps2[0]),
                tab.theta_right_rad[k], 1e-6) << k;
  }
  EXPECT_NEAR(tab.theta_left_rad.back(), tab.s_m.back() / kR, 1e-12);  // heading back to 0
}

TEST(TrajectoryTable, HoldsTheEndWhenThePeriodDoesNotDivideTheDuration) {
  const TrajectoryTable tab = Sample(MakePreset("SL_2"), kR, kB, 0.3);  // 19 s / 0.3 s = 63.3
  ASSERT_EQ(tab.size(), 65u);
  EXPECT_NEAR(tab.t_s.back(), 19.2, 1e-12);
  EXPECT_EQ(tab.u1_mps.back(), 0.0);
  EXPECT_NEAR(tab.s_m.back(), 10.0, 1e-12);
  EXPECT_THROW(Sample(MakePreset("SL_2"), kR, kB, 0.0), std::invalid_argument);
  EXPECT_THROW(Sample(MakePreset("SL_2"), -kR, kB), std::invalid_argument);
}

// --- custom specs ----------------------------------------------------------------------------

TEST(TrajectorySpec, LaneChangeSpecEqualsPreset) {
  const Trajectory spec = ReadTrajectorySpec(kData + "lane_change_lc2.yaml");
  const Trajectory preset = MakePreset("LC_2");
  EXPECT_EQ(spec.name(), "LC_2_custom");
  EXPECT_TRUE(spec.load().present);
  EXPECT_DOUBLE_EQ(spec.load().mass_kg, 20.0);
  EXPECT_DOUBLE_EQ(spec.load().pivot_height_m, 0.65);
  for (double t : {0.0, 3.3, 10.0, 17.1, 20.0}) {
    EXPECT_EQ(Evaluate(spec, t).y_m, Evaluate(preset, t).y_m);
    EXPECT_EQ(Evaluate(spec, t).du6_radps2, Evaluate(preset, t).du6_radps2);
  }
}

TEST(TrajectorySpec, StraightSpecEqualsPreset) {
  const Trajectory spec = ReadTrajectorySpec(kData + "straight_sl1.yaml");
  const Trajectory preset = MakePreset("SL_1");
  EXPECT_EQ(spec.name(), "straight_sl1");
  EXPECT_FALSE(spec.load().present);
  ASSERT_EQ(spec.segments().size(), 3u);
  for (double t : {0.0, 7.0, 12.0, 15.0, 21.0, 33.3, 40.0})
    EXPECT_EQ(Evaluate(spec, t).u1_mps, Evaluate(preset, t).u1_mps);
}

// Like parameter files, a YAML spec may leave out the "%YAML:1.0" directive OpenCV needs.
TEST(TrajectorySpec, YamlWithoutDirectiveReads) {
  const Trajectory spec = ReadTrajectorySpec(kData + "no_directive.yaml");
  EXPECT_EQ(Evaluate(spec, 20.0).x_m, Evaluate(MakePreset("LC_2"), 20.0).x_m);
}

TEST(TrajectorySpec, JsonRightLaneChange) {
  const Trajectory spec = ReadTrajectorySpec(kData + "lane_change_right.json");
  EXPECT_NEAR(Evaluate(spec, 10.0).y_m, -1.0, 1e-12);
  EXPECT_EQ(Evaluate(spec, 4.0).u6_radps, -Evaluate(MakePreset("MLC_1"), 4.0).u6_radps);
}

void ExpectInputError(const std::string& file, const std::string& key, const std::string& words) {
  try {
    ReadTrajectorySpec(kData + file);
    ADD_FAILURE() << file << ": no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file, kData + file);
    EXPECT_EQ(e.key, key) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(TrajectorySpec, BadSpecsThrowInputError) {
  ExpectInputError("bad_missing_key.yaml", "offset_m", "missing");
  ExpectInputError("bad_negative_duration.yaml", "duration_s", "> 0");
  ExpectInputError("bad_unknown_type.yaml", "type", "spiral");
  ExpectInputError("bad_nan.yaml", "offset_m", "finite");
  ExpectInputError("bad_speed_jump.yaml", "segments", "ends at 0.5");
  ExpectInputError("bad_segment_key.yaml", "segments[0].duration", "unknown key");
  ExpectInputError("does_not_exist.yaml", "", "cannot read");
  try {
    ReadTrajectorySpec(kData + "bad_syntax.yaml");
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file, kData + "bad_syntax.yaml");
    EXPECT_GT(e.line, 0) << e.what();
  }
}

}  // namespace
}  // namespace wmrid
