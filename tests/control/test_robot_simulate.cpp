// Open-loop simulation of any described robot and its run log: `wmrid simulate --robot`,
// control::SimulateRobot, and datasets' ReadRobotLog / WriteRobotLog.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "cli_util.hpp"
#include "wmrid/datasets/shipped_robots.hpp"
#include "wmrid/control/robot_jobs.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/robot_log.hpp"
#include "wmrid/datasets/run_log.hpp"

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

  const auto seed = RunWmrid("simulate --robot datasets/robots/tricycle.yaml --commands " + commands + " --log " +
                             (d / "x.csv").string() + " --seed 3");
  EXPECT_EQ(seed.status, 2) << seed.err;
  EXPECT_FALSE(fs::exists(d / "x.csv"));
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
