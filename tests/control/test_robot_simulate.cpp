// Open-loop simulation of any described robot and its run log: `wmrid simulate --robot`,
// control::SimulateRobot, and datasets' ReadRobotLog / WriteRobotLog.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "cli_util.hpp"
#include "wmrid/datasets/shipped_robots.hpp"
#include "sine_excitation.hpp"
#include "wmrid/control/robot_jobs.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/robot_log.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/datasets/run_log.hpp"
#include "wmrid/models/plant.hpp"
#include "wmrid/models/robot/simulate.hpp"
#include "wmrid/models/sensors.hpp"

namespace wmrid {
namespace {

using test::RunWmrid;
using test::ScratchDir;
namespace fs = std::filesystem;

bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

// Forward on every drive motor with a left/right split, small sines on the steer motors.
control::SimulateRobotRequest Request(const std::string& path, int samples) {
  control::SimulateRobotRequest q;
  q.robot = ReadRobotDescription(path);
  q.robot_source = path;
  q.commands_source = "commands.csv";
  q.command_line = "test";
  const double T = q.robot.control.period_s;
  q.dac_V.assign(q.robot.model.drives.size(), {});
  for (int k = 0; k < samples; ++k) {
    const double t = k * T;
    q.t_s.push_back(t);
    for (std::size_t m = 0; m < q.dac_V.size(); ++m) {
      const std::string& name = q.robot.model.drive_names[m];
      const bool steer = name.find("steer") != std::string::npos;
      const bool left = name.find("left") != std::string::npos;
      q.dac_V[m].push_back(steer ? 0.3 * std::sin(0.5 * t) : 3.0 + (left ? 0.5 : -0.5) * std::sin(0.5 * t));
    }
  }
  return q;
}

TEST(SimulateRobot, EveryShippedDescriptionMovesAndItsLogReadsBackBitForBit) {
  for (const char* name : {"concic3", "differential_drive", "tricycle", "omni", "skid_steer_4w"}) {
    SCOPED_TRACE(name);
    const std::string path = ShippedRobotPath(name);
    const control::SimulateRobotResult r = control::SimulateRobot(Request(path, 50));
    ASSERT_EQ(r.log.size(), 50u);
    EXPECT_GT(std::hypot(r.x_m, r.y_m), 0.05) << "the robot did not move";
    for (const auto& [unit, v] : r.log.wheel_rad) EXPECT_NE(v.back(), 0.0) << unit;
    const fs::path d = ScratchDir(std::string("robot_sim_") + name);
    const std::string log_path = (d / "run.csv").string();
    WriteRobotLog(log_path, r.log);
    const RobotLog back = ReadRobotLog(log_path, ReadRobotDescription(path), path);
    EXPECT_TRUE(SameBits(back.t_s, r.log.t_s));
    ASSERT_EQ(back.wheel_rad.size(), r.log.wheel_rad.size());
    for (std::size_t j = 0; j < back.wheel_rad.size(); ++j) EXPECT_TRUE(SameBits(back.wheel_rad[j].second, r.log.wheel_rad[j].second));
    ASSERT_EQ(back.steer_rad.size(), r.log.steer_rad.size());
    for (std::size_t j = 0; j < back.steer_rad.size(); ++j) EXPECT_TRUE(SameBits(back.steer_rad[j].second, r.log.steer_rad[j].second));
    ASSERT_EQ(back.current_A.size(), r.log.current_A.size());
    for (std::size_t j = 0; j < back.current_A.size(); ++j) EXPECT_TRUE(SameBits(back.current_A[j].second, r.log.current_A[j].second));
    EXPECT_TRUE(SameBits(back.swing_rad, r.log.swing_rad));
  }
}

TEST(SimulateRobot, ATwoDriveRobotsLogIsAlsoATwoWheelRunLog) {
  const std::string path = "datasets/robots/differential_drive.yaml";
  const control::SimulateRobotResult r = control::SimulateRobot(Request(path, 20));
  const std::string log_path = (ScratchDir("robot_sim_dd") / "run.csv").string();
  WriteRobotLog(log_path, r.log);
  const RunLog classic = ReadRunLog(log_path);
  EXPECT_TRUE(SameBits(classic.wheel_left_rad, r.log.wheel_rad[0].second));
  EXPECT_TRUE(SameBits(classic.current_right_A, r.log.current_A[1].second));
}

TEST(SimulateRobot, AStillRobotStaysStill) {
  control::SimulateRobotRequest q = Request("datasets/robots/tricycle.yaml", 30);
  for (auto& c : q.dac_V) std::fill(c.begin(), c.end(), 0.0);
  const control::SimulateRobotResult r = control::SimulateRobot(q);
  EXPECT_LT(std::hypot(r.x_m, r.y_m), 1e-3);
}

// Seeded: the same seed gives the same log, bit for bit; another seed other noise and disturbance.
TEST(SimulateRobot, TheSameSeedGivesTheSameLog) {
  for (const std::string& name : ShippedRobots()) {
    SCOPED_TRACE(name);
    control::SimulateRobotRequest q = Request(ShippedRobotPath(name), 40);
    q.robot.disturbance.torque_std_Nm = 0.05;
    q.seed = 11;
    const control::SimulateRobotResult a = control::SimulateRobot(q), b = control::SimulateRobot(q);
    q.seed = 12;
    const control::SimulateRobotResult c = control::SimulateRobot(q);
    ASSERT_EQ(a.log.current_A.size(), c.log.current_A.size());
    for (std::size_t m = 0; m < a.log.current_A.size(); ++m) {
      EXPECT_TRUE(SameBits(a.log.current_A[m].second, b.log.current_A[m].second));
      EXPECT_FALSE(SameBits(a.log.current_A[m].second, c.log.current_A[m].second)) << "read-back noise not seeded";
    }
    for (std::size_t u = 0; u < a.log.wheel_rad.size(); ++u) {
      EXPECT_TRUE(SameBits(a.log.wheel_rad[u].second, b.log.wheel_rad[u].second));
    }
    EXPECT_EQ(a.x_m, b.x_m);
    EXPECT_NE(a.x_m, c.x_m) << "the floor disturbance does not act";
  }
}

// With stiction a robot under a command below its breakaway does not move at all (the smoothed
// friction alone lets it creep); above it, it moves.
TEST(SimulateRobot, StictionHoldsARobotBelowItsBreakaway) {
  for (const std::string& name : ShippedRobots()) {
    SCOPED_TRACE(name);
    control::SimulateRobotRequest q = Request(ShippedRobotPath(name), 30);
    q.robot.disturbance.torque_std_Nm = 0;
    for (std::size_t m = 0; m < q.dac_V.size(); ++m) {
      // 0.05 V: a few tens of mA, well below the no-load intercept plus the stiction torque.
      std::fill(q.dac_V[m].begin(), q.dac_V[m].end(), 0.05 - q.robot.model.drives[m].amplifier_offset_A /
                                                                 q.robot.model.drives[m].amplifier_gain_A_per_V);
    }
    const control::SimulateRobotResult r = control::SimulateRobot(q);
    EXPECT_EQ(r.x_m, 0.0);
    EXPECT_EQ(r.y_m, 0.0);
    EXPECT_EQ(r.psi_rad, 0.0);
  }
}

// The generic simulator on CONCIC III's truth plant is the CONCIC plant (models/plant.hpp): the
// same seed draws the same disturbance and read-back noise, stiction sticks and breaks away on the
// same samples, and with the plant's step restart the states agree to 1e-9 (the integrators'
// states differ: the generic one also carries the castors' wheel angles and the work, which
// steer the step-size control a little differently).
TEST(SimulateRobot, Concic3MatchesThePlant) {
  const RobotFile f = ReadRobotDescription(ShippedRobotPath("concic3_truth"));
  const RobotConfig cfg = ReadParams(ShippedRobotPath("concic3_truth"));
  robot::SimOptions o;
  o.stiction = o.disturbance = true;
  o.carry_step = false;
  o.seed = 7;
  robot::RobotSimulator sim(robot::Assemble(f.model), f.sensors, f.control, o, f.disturbance);
  Plant plant(cfg, 7);
  robot::SimState s0;
  s0.swing_rad = 0.1;
  sim.Reset(s0);
  PlantState p0;
  p0.swing_rad = 0.1;
  plant.Reset(p0);
  double worst = 0;
  int stuck_samples = 0, count_flips = 0;
  for (int k = 0; k < 400; ++k) {
    const double t = 0.1 * k;
    // At rest 2 s (stuck, the load swinging), then a turn, then 0 V until it stops and sticks.
    const double base = t < 2 ? 0.0 : t < 22 ? 4.0 * std::sin(0.15 * (t - 2)) : 0.0;
    const double dl = base + (t < 22 && t >= 2 ? 0.8 : 0.0), dr = base;
    const robot::SimStepInfo a = sim.Step({dl, dr});
    const PlantStepInfo b = plant.Step(dl, dr);
    ASSERT_EQ(a.current_A[0], b.current_left_A) << k;
    ASSERT_EQ(a.current_A[1], b.current_right_A) << k;
    ASSERT_EQ(a.readback_A[0], b.readback_left_A) << k;
    ASSERT_EQ(a.readback_A[1], b.readback_right_A) << k;
    ASSERT_EQ(a.disturbance_Nm[0], b.disturbance_left_Nm) << k;
    ASSERT_EQ(a.disturbance_Nm[1], b.disturbance_right_Nm) << k;
    const robot::SimState& x = sim.state();
    const PlantState& y = plant.state();
    ASSERT_EQ(x.stuck, y.stuck) << k;
    stuck_samples += x.stuck ? 1 : 0;
    for (double d : {x.x_m - y.x_m, x.y_m - y.y_m, x.psi_rad - y.psi_rad, x.wheel_rad[0] - y.theta_left_rad,
                     x.wheel_rad[1] - y.theta_right_rad, x.swing_rad - y.swing_rad, x.u[0] - y.u1_mps,
                     x.u[1] - y.u6_radps, x.u[2] - y.u7_radps}) {
      worst = std::max(worst, std::abs(d));
    }
    const robot::SimMeasurement m = sim.Measure();
    const PlantMeasurement n = plant.Measure();
    count_flips += (m.wheel_rad[0] != n.wheel_left_rad) + (m.wheel_rad[1] != n.wheel_right_rad) +
                   (m.swing_rad != n.swing_rad);
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(stuck_samples, 30);   // at rest at the start and again at the end
  EXPECT_LT(stuck_samples, 370);  // and moving in between
  EXPECT_EQ(count_flips, 0);      // the encoders read the same counts
  std::printf("[ measured ] generic vs plant: worst state difference %.3g, stuck samples %d\n", worst, stuck_samples);
}

// The accuracy of the default integration (SimOptions: RK45 at 1e-9) against a reference at 1e-13
// over 30 s of the bench's excitation (bench/bench_robot.cpp, BM_Simulate30s: drives 4 sin(0.2 t)
// with a +-0.5 sin(0.5 t) left/right split, steer motors 0.3 sin(0.5 t), through the DAC): the
// largest difference at the 300 samples of any wheel angle (in counts of that wheel's encoder),
// of the position of G and of the heading. The omni turns about 50 rad in this run and its
// differences grow along it to about half a count; the other robots stay below a thousandth.
TEST(SimulateRobot, DefaultIntegrationAgainstATightReference) {
  struct Bound {
    double wheel_counts, position_m, heading_rad;
  };
  const std::map<std::string, Bound> bounds = {
      {"concic3", {1e-3, 1e-7, 1e-7}},        {"concic3_truth", {1e-3, 1e-7, 1e-7}},
      {"differential_drive", {1e-3, 1e-7, 1e-7}}, {"tricycle", {1e-3, 1e-7, 1e-7}},
      {"omni", {1.0, 3e-5, 1e-5}},            {"skid_steer_4w", {1e-3, 1e-7, 1e-7}}};
  for (const std::string& name : ShippedRobots()) {
    SCOPED_TRACE(name);
    const RobotFile f = ReadRobotDescription(ShippedRobotPath(name));
    const robot::RobotModel<double> m = robot::Assemble(f.model);
    robot::SimOptions tight;
    tight.abs_tol = tight.rel_tol = 1e-13;
    robot::RobotSimulator fast(m, f.sensors, f.control), ref(m, f.sensors, f.control, tight);
    fast.Reset({});
    ref.Reset({});
    std::array<double, robot::kMaxUnits> counts_per_rad{};
    for (int c = 0; c < m.n_units; ++c) {
      const int d = f.model.units[c].drive;
      counts_per_rad[c] = CountsPerRad(f.sensors.wheel_encoder_lines, d >= 0 ? f.model.drives[d].gear_ratio : 1.0);
    }
    double wheel = 0, position = 0, heading = 0;
    std::vector<double> dac(m.n_motors);
    for (int k = 0; k < 300; ++k) {
      const double t = 0.1 * k;
      wmrid::testing::SineExcitationDac(f.model, t, &dac);
      fast.Step(dac);
      ref.Step(dac);
      const robot::SimState &a = fast.state(), &b = ref.state();
      for (int c = 0; c < m.n_units; ++c) {
        wheel = std::max(wheel, std::abs(a.wheel_rad[c] - b.wheel_rad[c]) * counts_per_rad[c]);
      }
      position = std::max(position, std::hypot(a.x_m - b.x_m, a.y_m - b.y_m));
      heading = std::max(heading, std::abs(a.psi_rad - b.psi_rad));
    }
    EXPECT_GT(std::hypot(ref.state().x_m, ref.state().y_m), 0.3) << "the excitation should move the robot";
    std::printf("[ measured ] %s: 30 s at the default tolerance vs 1e-13: wheel %.2g counts, position %.2g m, "
                "heading %.2g rad; %.1f right-hand sides per period (reference %.1f)\n",
                name.c_str(), wheel, position, heading, fast.derivative_evaluations() / 300.0,
                ref.derivative_evaluations() / 300.0);
    const Bound& bound = bounds.at(name);
    EXPECT_LT(wheel, bound.wheel_counts);
    EXPECT_LT(position, bound.position_m);
    EXPECT_LT(heading, bound.heading_rad);
  }
}

TEST(SimulateRobot, RefusesTimesOffThePeriodAndBadOptions) {
  control::SimulateRobotRequest q = Request("datasets/robots/omni.yaml", 10);
  q.t_s[4] += 0.5 * q.robot.control.period_s;
  q.row_line = {2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
  try {
    control::SimulateRobot(q);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file, "commands.csv");
    EXPECT_EQ(e.line, 6);
    EXPECT_EQ(e.key, "t_s");
  }
  q = Request("datasets/robots/omni.yaml", 10);
  q.initial_swing_rad = 0.2;  // the omni carries no load
  EXPECT_THROW(control::SimulateRobot(q), std::invalid_argument);
  q.initial_swing_rad = 0;
  q.settle_s = NAN;
  EXPECT_THROW(control::SimulateRobot(q), std::invalid_argument);
}

// A log checked against the description it claims to be of.
class RobotLogReader : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = "datasets/robots/tricycle.yaml";
    robot_ = ReadRobotDescription(path_);
    log_ = control::SimulateRobot(Request(path_, 10)).log;
    dir_ = ScratchDir("robot_log_reader");
  }
  std::string Write(const std::string& name, const std::string& text) {
    const std::string p = (dir_ / name).string();
    std::ofstream(p) << text;
    return p;
  }
  std::string Text() const { return FormatRobotLog(log_); }
  std::string path_;
  RobotFile robot_;
  RobotLog log_;
  fs::path dir_;
};

TEST_F(RobotLogReader, AMissingSteerColumnIsNamed) {
  log_.steer_rad.clear();
  const std::string p = Write("no_steer.csv", Text());
  try {
    ReadRobotLog(p, robot_, path_);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file, p);
    EXPECT_EQ(e.key, "steer_front_rad");
    EXPECT_NE(e.message.find("steered unit 'front'"), std::string::npos) << e.message;
  }
}

TEST_F(RobotLogReader, AWheelTheRobotDoesNotHaveIsNamed) {
  log_.extra_columns.emplace_back("wheel_rear_left_rad", log_.t_s);
  const std::string p = Write("extra_wheel.csv", Text());
  try {
    ReadRobotLog(p, robot_, path_);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key, "wheel_rear_left_rad");
    EXPECT_NE(e.message.find(path_), std::string::npos) << e.message;
  }
}

TEST_F(RobotLogReader, ALogOfAnotherRobotIsRefused) {
  log_.robot = "omni";
  const std::string p = Write("other_robot.csv", Text());
  try {
    ReadRobotLog(p, robot_, path_);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key, "robot");
    EXPECT_NE(e.message.find("'omni'"), std::string::npos) << e.message;
  }
}

TEST_F(RobotLogReader, DacColumnsOfSomeMotorsOnlyAreRefusedAndNoneIsCurrentOnly) {
  RobotLog none = log_;
  none.dac_V.clear();
  const RobotLog back = ReadRobotLog(Write("current_only.csv", FormatRobotLog(none)), robot_, path_);
  EXPECT_FALSE(back.has_dac());
  log_.dac_V.pop_back();
  try {
    ReadRobotLog(Write("some_dac.csv", Text()), robot_, path_);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key.rfind("dac_", 0), 0u) << e.key;
  }
}

TEST(CliSimulateRobot, WritesTheLogAndRefusesWhatDoesNotApply) {
  const fs::path d = ScratchDir("cli_simulate_robot");
  const std::string commands = (d / "commands.csv").string();
  {
    std::ofstream out(commands);
    out << "t_s,dac_front_drive_V,dac_front_steer_V\n";
    for (int k = 0; k < 30; ++k) out << 0.1 * k << ",3," << 0.2 * std::sin(0.3 * k) << "\n";
  }
  const std::string log = (d / "run.csv").string();
  const auto r = RunWmrid("simulate --robot datasets/robots/tricycle.yaml --commands " + commands + " --log " + log + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"front_drive\""), std::string::npos) << r.out;
  EXPECT_NO_THROW(ReadRobotLog(log, ReadRobotDescription("datasets/robots/tricycle.yaml"), "tricycle.yaml"));

  // --seed: the same seed, the same file (the command line it records names the log, so both
  // runs write to one path in turn).
  std::string first;
  for (int run = 0; run < 2; ++run) {
    const auto seed = RunWmrid("simulate --robot datasets/robots/tricycle.yaml --commands " + commands + " --log " +
                               (d / "x.csv").string() + " --seed 3");
    ASSERT_EQ(seed.status, 0) << seed.err;
    std::ifstream in(d / "x.csv");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("# seed: 3"), std::string::npos);
    if (run == 0) first = text;
    else EXPECT_EQ(text, first);
  }
  const auto wrong = RunWmrid("simulate --robot datasets/robots/omni.yaml --commands " + commands + " --log " +
                              (d / "y.csv").string());
  EXPECT_EQ(wrong.status, 2) << wrong.err;
  EXPECT_NE(wrong.err.find("dac_left_front_drive_V"), std::string::npos) << wrong.err;
  EXPECT_FALSE(fs::exists(d / "y.csv"));
  const auto neither = RunWmrid("simulate --commands " + commands + " --log " + (d / "z.csv").string());
  EXPECT_EQ(neither.status, 2) << neither.err;
}

}  // namespace
}  // namespace wmrid
