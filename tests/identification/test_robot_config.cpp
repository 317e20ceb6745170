// The default identification config derived from a robot description (robot_config.hpp) and
// `wmrid identify --print-config --robot FILE`: for every shipped description, no load -> no load
// parameters, a steer motor -> its own torque constant, no-load curve and amplifier line from the
// calibration, tire friction shared or per unit as the file says; the YAML reads back as a config
// file, the JSON names the same parameters.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "cli_util.hpp"
#include "wmrid/datasets/robot_description.hpp"
#include "wmrid/datasets/shipped_robots.hpp"
#include "wmrid/identification/robot_config.hpp"

namespace wmrid {
namespace {

using test::RunWmrid;

std::string Path(const std::string& robot) { return ShippedRobotPath(robot); }

id::RobotIdentifyConfig Derive(const std::string& robot) {
  return id::DeriveIdentifyConfig(ReadRobotDescription(Path(robot)), Path(robot));
}

std::vector<std::string> EstimatedNames(const id::RobotIdentifyConfig& c) {
  std::vector<std::string> names;
  for (const auto& e : c.estimated) names.push_back(e.name);
  return names;
}

bool Has(const std::vector<std::string>& v, const std::string& s) { return std::find(v.begin(), v.end(), s) != v.end(); }

bool Held(const id::RobotIdentifyConfig& c, const std::string& name, const std::string& why_part) {
  for (const auto& h : c.held)
    if (h.name == name && h.source == "calibration" && h.why.find(why_part) != std::string::npos) return true;
  return false;
}

class ShippedRobot : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedRobot, LoadParametersOnlyWithALoad) {
  const RobotFile f = ReadRobotDescription(Path(GetParam()));
  const auto c = id::DeriveIdentifyConfig(f, Path(GetParam()));
  bool any_load = false;
  for (const auto& n : EstimatedNames(c)) any_load = any_load || n.find("load.") != std::string::npos;
  EXPECT_EQ(any_load, f.model.load.present);
  // Every motor's chain is held at the calibration, named by the unit it serves.
  ASSERT_EQ(c.held.size(), 3 * f.model.drives.size() + c.base.not_identifiable.size());
  for (const auto& name : f.model.drive_names) {
    for (const char* key : {"torque_constant_Nm_per_A", "noload_current_A", "amplifier"})
      EXPECT_TRUE(Held(c, "drives." + name + "." + key, "motor of unit")) << name << " " << key;
  }
  // The inertial parameters are estimated only through the base parameters.
  EXPECT_EQ(c.estimated.size(), c.base.base.size());
}

TEST_P(ShippedRobot, PrintConfigYamlReadsBackAndJsonAgrees) {
  const auto c = Derive(GetParam());
  const auto y = RunWmrid("identify --print-config --robot " + Path(GetParam()));
  ASSERT_EQ(y.status, 0) << y.err;
  EXPECT_EQ(y.out, id::FormatIdentifyConfigYaml(c));
  // The YAML parses as a config file: a parameters list of {name, status}.
  const auto file = test::ScratchDir("print_config_" + GetParam()) / "config.yaml";
  std::ofstream(file) << y.out;
  cv::FileStorage fs(file.string(), cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  std::vector<std::string> names;
  for (const auto& item : fs["parameters"]) {
    names.push_back(item["name"].string());
    EXPECT_TRUE(item["status"].string() == "free" || item["status"].string() == "fixed");
  }
  for (const auto& n : EstimatedNames(c)) EXPECT_TRUE(Has(names, n)) << n;
  const auto j = RunWmrid("identify --print-config --json --robot " + Path(GetParam()));
  ASSERT_EQ(j.status, 0) << j.err;
  const auto doc = nlohmann::json::parse(j.out);
  EXPECT_EQ(doc["robot"], c.robot);
  ASSERT_EQ(doc["parameters"].size(), c.estimated.size());
  for (std::size_t i = 0; i < c.estimated.size(); ++i) EXPECT_EQ(doc["parameters"][i]["name"], c.estimated[i].name);
}

INSTANTIATE_TEST_SUITE_P(Robots, ShippedRobot,
                         ::testing::Values("concic3", "concic3_truth", "differential_drive", "tricycle", "omni",
                                           "skid_steer_4w"));

TEST(RobotConfig, ConcicThreeEstimatesItsBaseSetAndFriction) {
  const auto c = Derive("concic3");
  EXPECT_EQ(EstimatedNames(c),
            (std::vector<std::string>{"base.body.mass_kg", "base.body.yaw_inertia_kgm2", "base.load.mass_kg*load.arm_length_m",
                                      "base.load.inertia_kgm2[0]", "base.load.inertia_kgm2[1]", "load.pivot_damping_Nms",
                                      "tire.rolling_coefficient", "tire.speed_coefficient_s_per_m"}));
  EXPECT_EQ(c.tire_friction, "shared");
}

TEST(RobotConfig, TricycleSteerMotorHasItsOwnChain) {
  const auto c = Derive("tricycle");
  for (const char* key : {"torque_constant_Nm_per_A", "noload_current_A", "amplifier"}) {
    EXPECT_TRUE(Held(c, std::string("drives.front_steer.") + key, "steer motor of unit 'front'")) << key;
    EXPECT_TRUE(Held(c, std::string("drives.front_drive.") + key, "drive motor of unit 'front'")) << key;
  }
  const auto y = RunWmrid("identify --print-config --robot " + Path("tricycle"));
  EXPECT_NE(y.out.find("drives.front_steer.torque_constant_Nm_per_A   (steer motor of unit 'front')"), std::string::npos);
}

TEST(RobotConfig, SkidSteerEstimatesItsLateralFriction) {
  const auto names = EstimatedNames(Derive("skid_steer_4w"));
  const std::string g = "wheels.{left_front,right_front,left_rear,right_rear}.lateral_friction.";
  EXPECT_TRUE(Has(names, "base." + g + "coulomb_coefficient"));
  EXPECT_TRUE(Has(names, "base." + g + "viscous_Ns_per_m"));
}

// A unit with its own tire section: its own C_f, D_f; the others keep the shared one.
TEST(RobotConfig, PerUnitTireFrictionAsTheFileSays) {
  const auto dir = test::ScratchDir("per_unit_tire");
  std::ifstream in(Path("tricycle"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string at = "      steer: front_steer\n";
  ASSERT_NE(text.find(at), std::string::npos);
  text.replace(text.find(at), at.size(),
               at + "      tire:\n         rolling_coefficient: 0.003\n         speed_coefficient_s_per_m: 0.1\n");
  const auto file = (dir / "tricycle_front_tire.yaml").string();
  std::ofstream(file) << text;
  const auto c = id::DeriveIdentifyConfig(ReadRobotDescription(file), file);
  EXPECT_EQ(c.tire_friction, "mixed");
  const auto names = EstimatedNames(c);
  EXPECT_TRUE(Has(names, "wheels.front.tire.rolling_coefficient"));
  EXPECT_TRUE(Has(names, "wheels.front.tire.speed_coefficient_s_per_m"));
  EXPECT_TRUE(Has(names, "tire.rolling_coefficient"));
}

TEST(RobotConfig, BadInputExitsTwo) {
  const auto none = RunWmrid("identify --print-config");
  EXPECT_EQ(none.status, 2);
  EXPECT_NE(none.err.find("--robot"), std::string::npos) << none.err;
  const auto missing = RunWmrid("identify --print-config --robot tests/no_such_robot.yaml");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("no_such_robot.yaml"), std::string::npos) << missing.err;
  EXPECT_TRUE(missing.out.empty());
  // Without --print-config the identification's own options are still required.
  EXPECT_EQ(RunWmrid("identify --robot " + Path("tricycle")).status, 2);
}

}  // namespace
}  // namespace wmrid
