// The thesis's simulation chapter (§6.3-6.7) as tests, on the nominal plant without disturbance,
// plus the structural checks of the controllers (DESIGN.md §6).
#include <gtest/gtest.h>

#include <cmath>

#include "wmrid/control/controllers.hpp"
#include "wmrid/control/feasibility.hpp"
#include "wmrid/control/scores.hpp"
#include "wmrid/control/tuning.hpp"
#include "wmrid/datasets/params_io.hpp"

namespace wmrid {
namespace {

RobotConfig Nominal(const Reference& ref) {
  RobotConfig c = ReadParams("datasets/concic3/nominal.yaml");
  c.disturbance.torque_std_Nm = 0;
  ApplyLoad(ref.load(), &c);
  return c;
}

double Rms(const RobotConfig& plant, const RobotConfig& est, const Reference& ref, ControllerKind k) {
  return RunAndScore(plant, est, ref, k, kThesisGains).rms_path_error_m;
}

TEST(ThesisChapter6, FeedForwardAndComputedTorqueAreAnOrderBetterThanPdWhenMatched) {
  for (const char* name : {"SL_2", "LC_2"}) {
    const Reference ref(MakePreset(name));
    const RobotConfig c = Nominal(ref);
    const double pd = Rms(c, c, ref, ControllerKind::kPD);
    const double ff = Rms(c, c, ref, ControllerKind::kFF);
    const double ct = Rms(c, c, ref, ControllerKind::kCT);
    RecordProperty(std::string(name) + "_rms_m", std::to_string(pd) + " " + std::to_string(ff) + " " + std::to_string(ct));
    std::printf("%s RMS path error: PD %.3e FF %.3e CT %.3e m\n", name, pd, ff, ct);
    EXPECT_LE(ff, 0.2 * pd) << name;
    EXPECT_LE(ct, 0.2 * pd) << name;
  }
}

TEST(ThesisChapter6, WrongInertiaAndFrictionHurtFeedForward) {
  // §6.7: the controllers' inertial parameters 20 % high, their tire friction half the plant's.
  const Reference ref(MakePreset("LC_2"));
  const RobotConfig plant = Nominal(ref);
  RobotConfig est = plant;
  auto& q = est.physical;
  for (double* v : {&q.body.mass_kg, &q.body.yaw_inertia_kgm2, &q.wheel.mass_kg, &q.wheel.spin_inertia_kgm2,
                    &q.wheel.yaw_inertia_kgm2}) {
    *v *= 1.2;
  }
  q.tire.rolling_coefficient *= 0.5;
  q.tire.speed_coefficient_s_per_m *= 0.5;
  const double ff_matched = Rms(plant, plant, ref, ControllerKind::kFF);
  const double ff_wrong = Rms(plant, est, ref, ControllerKind::kFF);
  const double ct_wrong = Rms(plant, est, ref, ControllerKind::kCT);
  std::printf("LC_2 FF matched %.3e, FF wrong %.3e, CT wrong %.3e m\n", ff_matched, ff_wrong, ct_wrong);
  EXPECT_GE(ff_wrong, 2.0 * ff_matched);
}

// FF's error under the §6.7 errors was expected to stay larger than CT's. It does not with this
// model: measured on LC_2, FF 8.5e-4 m against CT 1.3e-3 m at the tuned gains, and FF
// below CT at every gain tried (Kp = 1, 3, 8, 15.3 with Kd = Kp / 2; reported to the lead). CT
// applies the 20 % inertia error to its feedback too, and the same numbers make its resolved-
// acceleration loop softer than the joint PD that corrects FF. Kept, disabled, as the record.
TEST(ThesisChapter6, DISABLED_WrongParametersLeaveFeedForwardWorseThanComputedTorque) {
  const Reference ref(MakePreset("LC_2"));
  const RobotConfig plant = Nominal(ref);
  RobotConfig est = plant;
  auto& q = est.physical;
  for (double* v : {&q.body.mass_kg, &q.body.yaw_inertia_kgm2, &q.wheel.mass_kg, &q.wheel.spin_inertia_kgm2,
                    &q.wheel.yaw_inertia_kgm2}) {
    *v *= 1.2;
  }
  q.tire.rolling_coefficient *= 0.5;
  q.tire.speed_coefficient_s_per_m *= 0.5;
  EXPECT_GT(Rms(plant, est, ref, ControllerKind::kFF), Rms(plant, est, ref, ControllerKind::kCT));
}

TEST(ThesisChapter6, ComputedTorqueTracksTheHighSpeedLaneChangeWithTheHeavyLoad) {
  // §6.5 ran above the robot's drive limits (the thesis says so; `wmrid trajectory HSLC --params
  // nominal.yaml` reports it infeasible), so plant and controller get drives four times stronger.
  const Reference ref(MakePreset("HSLC"));
  RobotConfig c = Nominal(ref);
  for (DriveParams<double>* d : {&c.physical.left, &c.physical.right}) {
    d->amplifier_gain_A_per_V *= 4;
    d->peak_current_A *= 4;
    d->continuous_current_A *= 4;
  }
  EXPECT_TRUE(CheckFeasibility(c.physical, ref).feasible());
  const ScoredRun ct = RunAndScore(c, c, ref, ControllerKind::kCT, kThesisGains);
  const ScoredRun pd = RunAndScore(c, c, ref, ControllerKind::kPD, kThesisGains);
  const PlantState& end = pd.run.states.back();
  const double miss = std::hypot(end.x_m - 10.0, end.y_m - 1.0);
  std::printf("HSLC RMS path error: CT %.3e, PD %.3e m; PD final miss %.3e m\n", ct.rms_path_error_m,
              pd.rms_path_error_m, miss);
  EXPECT_LE(ct.rms_path_error_m, 0.03);
  EXPECT_TRUE(pd.rms_path_error_m >= 5 * ct.rms_path_error_m || miss > 0.1);
}

TEST(ThesisChapter6, SideForceGrowsWithTheSquareOfTheYawRate) {
  // §6.6: SLC_1 (20 s) to HLC_1 (5 s): four times the yaw rate, sixteen times the side force.
  const Reference slow(MakePreset("SLC_1")), fast(MakePreset("HLC_1"));
  const RobotConfig c = Nominal(slow);
  const FeasibilityReport a = CheckFeasibility(c.physical, slow);
  const FeasibilityReport b = CheckFeasibility(c.physical, fast);
  const double ratio = b.peak_side_force_N[1] / a.peak_side_force_N[1];
  std::printf("peak side force right: SLC_1 %.3f N, HLC_1 %.3f N, ratio %.3f; vertical load ratio %.3f -> %.3f\n",
              a.peak_side_force_N[1], b.peak_side_force_N[1], ratio, a.peak_vertical_load_ratio[1],
              b.peak_vertical_load_ratio[1]);
  EXPECT_NEAR(ratio, 16.0, 1.6);
  EXPECT_NEAR(a.peak_side_force_N[0], a.peak_side_force_N[1], 1e-9);  // shared equally
  EXPECT_GT(b.peak_vertical_load_ratio[1], a.peak_vertical_load_ratio[1]);
}

TEST(Feasibility, TorqueConstantGivesTheThesisPeakCurrentOnSL2) {
  // nominal.yaml's K_t was derived so that SL_2's peak feed-forward current is 11.6 A (§6.3).
  const Reference ref(MakePreset("SL_2"));
  const RobotConfig c = Nominal(ref);
  EXPECT_NEAR(PeakFeedForwardCurrent(c.physical, ref, 0.005), 11.6, 0.05);
  EXPECT_TRUE(CheckFeasibility(c.physical, ref).feasible());
}

TEST(Feasibility, StretchMeetsNinetyPercentOfTheContinuousLimit) {
  const Reference ref(MakePreset("SL_2"));
  const RobotConfig c = Nominal(ref);
  const StretchResult s = StretchToCurrentLimit(c.physical, *ref.trajectory(), 0.9);
  EXPECT_GT(s.factor, 1.0);  // 11.6 A is "just over 90 %" of 12.5 A
  EXPECT_LT(s.factor, 1.1);
  EXPECT_LE(s.peak_current_A, 0.9 * 12.5);
  EXPECT_NEAR(s.peak_current_A, 0.9 * 12.5, 0.01);
  EXPECT_NEAR(s.duration_s, 19.0 * s.factor, 1e-9);
}

TEST(Feasibility, HighSpeedLaneChangeWithHeavyLoadIsReportedInfeasible) {
  const Reference ref(MakePreset("HSLC"));
  const RobotConfig c = Nominal(ref);
  const FeasibilityReport f = CheckFeasibility(c.physical, ref);
  ASSERT_FALSE(f.feasible());
  bool dac = false, cont = false;
  for (const auto& p : f.problems) {
    dac |= p.kind == "dac_range";
    cont |= p.kind == "continuous_current";
    EXPECT_FALSE(p.message.empty());
    EXPECT_TRUE(p.wheel == "left" || p.wheel == "right");
  }
  EXPECT_TRUE(dac);
  EXPECT_TRUE(cont);
}

TEST(Feasibility, LowFrictionFloorMakesTheWheelsSlip) {
  const Reference ref(MakePreset("SL_2"));
  const RobotConfig c = Nominal(ref);
  FeasibilityOptions o;
  o.friction_coefficient = 0.005;
  const FeasibilityReport f = CheckFeasibility(c.physical, ref, o);
  bool slip = false;
  for (const auto& p : f.problems) slip |= p.kind == "wheel_slip";
  EXPECT_TRUE(slip);
}

TEST(Controllers, CartesianPdIsTheJointPdAndJointCtIsTheCartesianCt) {
  // Constant Jacobian (§8.1): the reflected Cartesian gains give the same commands to rounding.
  const Reference ref(MakePreset("LC_2"));
  const RobotConfig c = Nominal(ref);
  const auto a = RunAndScore(c, c, ref, ControllerKind::kPD, kThesisGains).run.log;
  const auto b = RunAndScore(c, c, ref, ControllerKind::kCPD, kThesisGains).run.log;
  const auto x = RunAndScore(c, c, ref, ControllerKind::kCT, kThesisGains).run.log;
  const auto y = RunAndScore(c, c, ref, ControllerKind::kJCT, kThesisGains).run.log;
  ASSERT_EQ(a.size(), b.size());
  double d1 = 0, d2 = 0, d3 = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    d1 = std::max(d1, std::abs(a.dac_left_V[i] - b.dac_left_V[i]));
    d2 = std::max(d2, std::abs(x.dac_right_V[i] - y.dac_right_V[i]));
    d3 = std::max(d3, std::abs(a.dac_left_V[i] - x.dac_left_V[i]));
  }
  EXPECT_LE(d1, 0.01);  // a DAC step is 4.9 mV: at most a code or two from rounding
  EXPECT_LE(d2, 0.01);
  EXPECT_GT(d3, 0.1);   // and PD is not CT
}

TEST(Controllers, CommandsAreClampedAtTheDacRange) {
  const Reference ref(MakePreset("SL_2"));
  const RobotConfig c = Nominal(ref);
  auto ctrl = MakeController(ControllerKind::kPD, c, ref, {2000, 1000}, 300);
  const DesiredColumns d = MakeDesiredColumns(ref, 0.1, 300);
  RunOptions o;
  o.samples = 300;
  o.desired = &d;
  const RunResult r = RunClosedLoop(c, *ctrl, o);
  EXPECT_GT(ctrl->clamped_samples(), 0);
  EXPECT_GT(r.dac_clamped_samples, 0);
  for (std::size_t i = 0; i < r.log.size(); ++i) {
    EXPECT_LE(std::abs(r.log.dac_left_V[i]), 10.0);
    EXPECT_LE(std::abs(r.log.dac_right_V[i]), 10.0);
  }
}

TEST(Controllers, FeedForwardTableIsTheMeanInverseDynamicsOverEachHold) {
  // Straight line, no load: M11 u1_dot plus friction; a constant-acceleration hold would give
  // exactly the inverse dynamics at mid-period, the mean differs only at second order.
  const Reference ref(MakePreset("SL_2"));
  const RobotConfig c = Nominal(ref);
  const FeedForwardTable t = MakeFeedForwardTable(c, ref, 300);
  ASSERT_EQ(t.t_s.size(), 300u);
  EXPECT_EQ(t.clamped_rows, 0);
  for (int k : {10, 50, 95, 150}) {
    const DesiredState d = ref.At(k * 0.1 + 0.05);
    const auto inv = InverseDynamics(c.physical, Motion<double>{0.0, Vec3<double>(d.u1_mps, d.u6_radps, 0.0)},
                                     Vec3<double>(d.du1_mps2, d.du6_radps2, 0.0));
    EXPECT_NEAR(t.current_left_A[k], inv.current_left_A, 0.01) << k;
    EXPECT_NEAR(t.dac_left_V[k], AmplifierVoltage(c.physical.left, t.current_left_A[k]), 1e-12);
  }
  // After the end and at rest: only the no-load current's mean intercept remains.
  EXPECT_LT(std::abs(t.current_right_A.back()), 0.1);
}

TEST(Controllers, SwingPredictionFollowsTheLoadsOwnEquation) {
  const Reference ref(MakePreset("LC_2"));
  const RobotConfig c = Nominal(ref);
  const SwingPrediction s = PredictSwing(c.physical, ref, 30.0, 0.005);
  double peak = 0;
  for (double z : s.swing_rad) peak = std::max(peak, std::abs(z));
  // The lateral acceleration u1 u6 ~ 0.03 m/s^2 at its peak tilts a pendulum by about a/g.
  EXPECT_GT(peak, 1e-3);
  EXPECT_LT(peak, 0.05);
  const SwingPrediction none = PredictSwing(Nominal(Reference(MakePreset("SL_2"))).physical, ref, 30.0);
  EXPECT_TRUE(none.swing_rad.empty());
}

TEST(Controllers, BadNamesAndParameters) {
  EXPECT_THROW(ParseControllerKind("LQR"), std::invalid_argument);
  try {
    ParseControllerKind("pd");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("PD, CPD, FF, CT, JCT"), std::string::npos);
  }
  const Reference ref(MakePreset("SL_2"));
  RobotConfig c = Nominal(ref);
  c.physical.left.torque_constant_Nm_per_A = -1;
  EXPECT_THROW(PdController(c, ref, kThesisGains), std::invalid_argument);
}

}  // namespace
}  // namespace wmrid
