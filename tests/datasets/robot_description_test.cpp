// Robot description files (datasets/robots/): every shipped description reads and assembles, the
// CONCIC III ones equal today's parameter files converted, and bad descriptions are rejected with
// the file, the unit and the key (the degenerate ones saying why the robot cannot move).
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <regex>

#include "test_util.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/datasets/robot_description.hpp"
#include "wmrid/datasets/shipped_robots.hpp"
#include "wmrid/models/robot/assembly.hpp"
#include "wmrid/models/robot/from_params.hpp"

namespace wmrid {
namespace {

const char* kShipped[] = {"concic3", "concic3_truth", "differential_drive", "tricycle", "omni", "skid_steer_4w"};

TEST(RobotDescription, EveryShippedDescriptionReadsAndAssembles) {
  for (const char* name : kShipped) {
    SCOPED_TRACE(name);
    const RobotFile f = ReadRobotDescription(ShippedRobotPath(name));
    const auto model = robot::Assemble(f.model);
    EXPECT_GE(model.n, 2);
    EXPECT_FALSE(f.description.empty());
  }
  EXPECT_EQ(robot::Assemble(ReadRobotDescription("datasets/robots/tricycle.yaml").model).speed_names,
            (std::vector<std::string>{"u1_forward_mps", "u6_yaw_radps"}));
  EXPECT_EQ(robot::Assemble(ReadRobotDescription("datasets/robots/omni.yaml").model).speed_names,
            (std::vector<std::string>{"u1_forward_mps", "u2_lateral_mps", "u6_yaw_radps"}));
  EXPECT_EQ(robot::Assemble(ReadRobotDescription("datasets/robots/skid_steer_4w.yaml").model).speed_names,
            (std::vector<std::string>{"u1_forward_mps", "u2_lateral_mps", "u6_yaw_radps"}));
  EXPECT_EQ(robot::Assemble(ReadRobotDescription(ShippedRobotPath("concic3")).model).speed_names,
            (std::vector<std::string>{"u1_forward_mps", "u6_yaw_radps", "u7_swing_radps"}));
}

TEST(RobotDescription, SkidSteerHasTheIssuesDimensions) {
  const RobotFile f = ReadRobotDescription("datasets/robots/skid_steer_4w.yaml");
  double mass = f.model.body.mass_kg, xmax = 0, ymax = 0;
  for (const auto& u : f.model.units) {
    mass += u.mass_kg;
    EXPECT_EQ(u.radius_m, 0.13);
    EXPECT_EQ(u.type, robot::UnitType::kSlipping);
    xmax = std::max(xmax, std::abs(u.x_m));
    ymax = std::max(ymax, std::abs(u.y_m));
  }
  EXPECT_DOUBLE_EQ(mass, 70.0);
  EXPECT_DOUBLE_EQ(2 * ymax, 0.55);  // track
  EXPECT_DOUBLE_EQ(2 * xmax, 0.6);   // wheelbase
}

// The CONCIC III files are descriptions that ReadParams takes as the parameter set: back through
// DescriptionFromParams they are the same description, field for field.
TEST(RobotDescription, Concic3FilesAreTheParameterSets) {
  for (const char* desc : {"concic3", "concic3_truth"}) {
    SCOPED_TRACE(desc);
    const RobotFile f = ReadRobotDescription(ShippedRobotPath(desc));
    const RobotConfig c = ReadParams(ShippedRobotPath(desc));
    const robot::RobotDescription<double> e = robot::DescriptionFromParams(c.physical);
    const auto& a = f.model;
    EXPECT_EQ(a.body.mass_kg, e.body.mass_kg);
    EXPECT_EQ(a.body.yaw_inertia_kgm2, e.body.yaw_inertia_kgm2);
    EXPECT_EQ(a.body.centre_height_m, e.body.centre_height_m);
    ASSERT_EQ(a.units.size(), e.units.size());
    for (std::size_t k = 0; k < a.units.size(); ++k) {
      const auto &x = a.units[k], &y = e.units[k];
      EXPECT_EQ(x.name, y.name);
      EXPECT_EQ(x.type, y.type);
      EXPECT_EQ(x.x_m, y.x_m);
      EXPECT_EQ(x.y_m, y.y_m);
      EXPECT_EQ(x.radius_m, y.radius_m);
      EXPECT_EQ(x.offset_m, y.offset_m);
      EXPECT_EQ(x.mass_kg, y.mass_kg);
      EXPECT_EQ(x.spin_inertia_kgm2, y.spin_inertia_kgm2);
      EXPECT_EQ(x.yaw_inertia_kgm2, y.yaw_inertia_kgm2);
      EXPECT_EQ(x.tire.rolling_coefficient, y.tire.rolling_coefficient);
      EXPECT_EQ(x.tire.speed_coefficient_s_per_m, y.tire.speed_coefficient_s_per_m);
      EXPECT_EQ(x.drive, y.drive);
    }
    EXPECT_EQ(a.load.present, e.load.present);
    EXPECT_EQ(a.load.mass_kg, e.load.mass_kg);
    EXPECT_EQ(a.load.arm_length_m, e.load.arm_length_m);
    EXPECT_EQ(a.load.pivot_height_m, e.load.pivot_height_m);
    EXPECT_EQ(a.load.pivot_offset_m, e.load.pivot_offset_m);
    EXPECT_EQ(a.load.inertia_kgm2, e.load.inertia_kgm2);
    EXPECT_EQ(a.load.pivot_damping_Nms, e.load.pivot_damping_Nms);
    ASSERT_EQ(a.drives.size(), 2u);
    for (int m = 0; m < 2; ++m) {
      const auto &x = a.drives[m], &y = e.drives[m];
      EXPECT_EQ(x.torque_constant_Nm_per_A, y.torque_constant_Nm_per_A);
      EXPECT_EQ(x.noload_forward_A, y.noload_forward_A);
      EXPECT_EQ(x.noload_reverse_A, y.noload_reverse_A);
      EXPECT_EQ(x.amplifier_gain_A_per_V, y.amplifier_gain_A_per_V);
      EXPECT_EQ(x.amplifier_offset_A, y.amplifier_offset_A);
      EXPECT_EQ(x.peak_current_A, y.peak_current_A);
      EXPECT_EQ(x.continuous_current_A, y.continuous_current_A);
      EXPECT_EQ(x.gear_ratio, y.gear_ratio);
      EXPECT_EQ(x.armature_resistance_ohm, y.armature_resistance_ohm);
      EXPECT_EQ(x.stiction_torque_Nm, y.stiction_torque_Nm);
    }
    EXPECT_EQ(f.disturbance.torque_std_Nm, c.disturbance.torque_std_Nm);
    EXPECT_EQ(f.disturbance.correlation_time_s, c.disturbance.correlation_time_s);
    EXPECT_EQ(f.sensors.wheel_encoder_lines, c.sensors.wheel_encoder_lines);
    EXPECT_EQ(f.control.period_s, c.control.period_s);
  }
}

TEST(RobotDescription, JsonReadsTheSame) {
  test::ScratchDir dir;
  const std::string p = dir.Write("tri.json", R"({
    "robot": "tricycle", "description": "json copy",
    "body": {"mass_kg": 100, "yaw_inertia_kgm2": 10, "centre_height_m": 0.3},
    "tire": {"rolling_coefficient": 0.002, "speed_coefficient_s_per_m": 0.2},
    "wheels": {
      "front": {"type": "steer_drive", "position_m": [0.5, 0], "radius_m": 0.1, "offset_m": 0.05,
                "drive": "front_drive", "steer": "front_steer"},
      "right": {"type": "fixed", "position_m": [-0.3, -0.3], "radius_m": 0.1},
      "left": {"type": "fixed", "position_m": [-0.3, 0.3], "radius_m": 0.1}},
    "drives": {
      "front_drive": {"torque_constant_Nm_per_A": 0.129,
        "noload_current_A": {"forward": [0.6232, 0.0737, -0.0021], "reverse": [-0.5951, 0.0599, 0.0015]},
        "amplifier": {"gain_A_per_V": 1.2675, "offset_A": -0.0094, "peak_current_A": 25, "continuous_current_A": 12.5},
        "gear_ratio": 9.9, "armature_resistance_ohm": 0.602, "stiction_torque_Nm": 0.05},
      "front_steer": {"torque_constant_Nm_per_A": 0.05,
        "noload_current_A": {"forward": [0.3, 0.05, 0], "reverse": [-0.3, 0.05, 0]},
        "amplifier": {"gain_A_per_V": 1, "offset_A": 0, "peak_current_A": 25, "continuous_current_A": 12.5},
        "gear_ratio": 9.9, "armature_resistance_ohm": 0.602, "stiction_torque_Nm": 0.05}}})");
  const RobotFile j = ReadRobotDescription(p);
  const RobotFile y = ReadRobotDescription("datasets/robots/tricycle.yaml");
  ASSERT_EQ(j.model.units.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(j.model.units[k].name, y.model.units[k].name);
    EXPECT_EQ(j.model.units[k].x_m, y.model.units[k].x_m);
    EXPECT_EQ(j.model.units[k].y_m, y.model.units[k].y_m);
    EXPECT_EQ(j.model.units[k].drive, y.model.units[k].drive);
    EXPECT_EQ(j.model.units[k].steer, y.model.units[k].steer);
  }
  EXPECT_EQ(j.model.drive_names, y.model.drive_names);
}

// Bad descriptions: the shipped tricycle (or CONCIC III) with one edit each.
struct BadCase {
  const char* name;
  const char* base;      // shipped file
  const char* from;      // regex replaced in it
  const char* to;
  const char* key;       // expected InputError key
  const char* message;   // expected part of the message
};

const BadCase kBad[] = {
    {"unknown_unit_type", "tricycle", "type: fixed\n      position_m: \\[ -0.3, -0.3 \\]",
     "type: omniwheel\n      position_m: [ -0.3, -0.3 ]", "wheels.right.type", "unknown unit type 'omniwheel'"},
    {"unit_without_radius", "tricycle", "      position_m: \\[ -0.3, 0.3 \\]\n      radius_m: 0.1\n",
     "      position_m: [ -0.3, 0.3 ]\n", "wheels.left.radius_m", "needs a radius"},
    {"zero_radius", "tricycle", "      position_m: \\[ -0.3, 0.3 \\]\n      radius_m: 0.1\n",
     "      position_m: [ -0.3, 0.3 ]\n      radius_m: 0.0\n", "wheels.left.radius_m", "outside its domain"},
    {"two_units_at_one_point", "tricycle", "position_m: \\[ -0.3, 0.3 \\]", "position_m: [ -0.3, -0.3 ]",
     "wheels.left.position_m", "at the same point as unit 'right'"},
    {"fewer_than_three_contacts", "tricycle", "   left:\n      type: fixed\n      position_m: \\[ -0.3, 0.3 \\]\n      radius_m: 0.1\n",
     "", "wheels", "needs at least three"},
    {"units_on_one_line", "tricycle", "position_m: \\[ 0.5, 0.0 \\]", "position_m: [ -0.3, 0.0 ]", "wheels",
     "on one line"},
    {"drive_named_not_described", "tricycle", "drive: front_drive", "drive: front_motor", "wheels.front.drive",
     "drive 'front_motor' is named but not described under drives"},
    // CONCIC III's castors made fixed wheels heading 0.5 rad: their axles meet the drive axle at
    // two different points, so no instantaneous centre of rotation is left.
    {"over_constrained", "concic3",
     "   front:\n      type: castor\n      position_m: \\[ 0.45, 0.0 \\]\n      radius_m: 0.075\n      offset_m: 0.03\n"
     "   rear:\n      type: castor\n      position_m: \\[ -0.45, 0.0 \\]\n      radius_m: 0.075\n      offset_m: 0.03\n",
     "   front:\n      type: fixed\n      position_m: [ 0.45, 0.0 ]\n      heading_rad: 0.5\n      radius_m: 0.075\n"
     "   rear:\n      type: fixed\n      position_m: [ -0.45, 0.0 ]\n      heading_rad: 0.5\n      radius_m: 0.075\n",
     "wheels", "cannot move"},
    {"castor_without_trail", "concic3", "      offset_m: 0.03\n   rear:", "   rear:", "wheels.front.offset_m",
     "needs its trail"},
    {"steered_unit_with_mass", "tricycle", "      offset_m: 0.05\n", "      offset_m: 0.05\n      mass_kg: 3.0\n",
     "wheels.front.mass_kg", "unknown key"},
    {"drive_on_a_fixed_wheel", "tricycle", "position_m: \\[ -0.3, 0.3 \\]\n      radius_m: 0.1\n",
     "position_m: [ -0.3, 0.3 ]\n      radius_m: 0.1\n      drive: front_drive\n", "wheels.left.drive",
     "has no drive motor"},
    {"unused_drive", "tricycle", "      drive: front_drive\n", "", "drives.front_drive", "no unit uses it"},
    {"unknown_key", "tricycle", "   mass_kg: 100.0\n", "   mass_kg: 100.0\n   colour: 3\n", "body.colour", "unknown key"},
    {"continuous_above_peak", "tricycle", "continuous_current_A: 12.5", "continuous_current_A: 30.0",
     "drives.front_drive.amplifier.continuous_current_A", "exceeds the peak"},
};

TEST(RobotDescription, BadDescriptionsNameTheFileUnitAndKey) {
  test::ScratchDir dir;
  for (const BadCase& c : kBad) {
    SCOPED_TRACE(c.name);
    const std::string base = test::ReadAll(ShippedRobotPath(c.base));
    const std::string edited = std::regex_replace(base, std::regex(c.from), c.to, std::regex_constants::format_first_only);
    ASSERT_NE(edited, base) << "the edit did not apply";
    const std::string p = dir.Write(std::string(c.name) + ".yaml", edited);
    test::ExpectInputError([&] { ReadRobotDescription(p); }, {p, 0, 0, c.key, c.message});
  }
}

TEST(RobotDescription, OldParameterSchemaNamesTheNewKeys) {
  const std::string old = "tests/data/datasets/params_old_schema.yaml";
  test::ExpectInputError([&] { ReadRobotDescription(old); },
                         {old, 0, 0, "geometry.wheel_radius_m", "is now 'wheels.left.radius_m', 'wheels.right.radius_m'"});
  test::ExpectInputError([&] { ReadParams(old); }, {old, 0, 0, "geometry.wheel_radius_m", "wmrid convert-params"});
}

// The writer's output reads back as the same description, for every shipped robot.
TEST(RobotDescription, WriterRoundTripsEveryShippedRobot) {
  test::ScratchDir dir;
  for (const std::string& name : ShippedRobots()) {
    for (const char* ext : {"yaml", "json"}) {
      SCOPED_TRACE(name + "." + ext);
      RobotFile f = ReadRobotDescription(ShippedRobotPath(name));
      f.std["body.mass_kg"] = {0.5};
      const std::string p = dir.File(name + "." + ext);
      WriteRobotDescription(p, f);
      const RobotFile g = ReadRobotDescription(p);
      EXPECT_EQ(FormatRobotDescription(g, ext), test::ReadAll(p));
      EXPECT_EQ(g.std, f.std);
      ASSERT_EQ(g.model.units.size(), f.model.units.size());
      for (std::size_t k = 0; k < f.model.units.size(); ++k) {
        EXPECT_EQ(g.model.units[k].name, f.model.units[k].name);
        EXPECT_EQ(g.model.units[k].type, f.model.units[k].type);
        EXPECT_EQ(g.model.units[k].x_m, f.model.units[k].x_m);
        EXPECT_EQ(g.model.units[k].heading_rad, f.model.units[k].heading_rad);
        EXPECT_EQ(g.model.units[k].tire.rolling_coefficient, f.model.units[k].tire.rolling_coefficient);
        EXPECT_EQ(g.model.units[k].lateral.coulomb_coefficient, f.model.units[k].lateral.coulomb_coefficient);
        EXPECT_EQ(g.model.units[k].drive, f.model.units[k].drive);
        EXPECT_EQ(g.model.units[k].steer, f.model.units[k].steer);
      }
      EXPECT_EQ(g.model.drive_names, f.model.drive_names);
      EXPECT_EQ(g.model.load.present, f.model.load.present);
      EXPECT_EQ(g.control.period_s, f.control.period_s);
    }
  }
}

TEST(RobotDescription, ModelErrorsSayWhyTheRobotCannotMove) {
  // The same over-constrained robot built in code, through the model's own check and Assemble.
  robot::RobotDescription<double> d = ReadRobotDescription(ShippedRobotPath("concic3")).model;
  for (int k : {2, 3}) {
    d.units[k].type = robot::UnitType::kFixed;
    d.units[k].heading_rad = 0.5;
    d.units[k].offset_m = 0;
  }
  robot::DescriptionProblem p;
  ASSERT_TRUE(robot::FindProblem(d, &p));
  EXPECT_EQ(p.field, "wheels");
  EXPECT_NE(p.message.find("cannot move"), std::string::npos) << p.message;
  EXPECT_THROW(robot::Assemble(d), std::invalid_argument);
  // Heading the rear one -0.5 instead: both axles meet the drive axle at one point, 1 DOF left.
  d.units[3].heading_rad = -0.5;
  EXPECT_FALSE(robot::FindProblem(d, &p)) << p.message;
  EXPECT_EQ(robot::Assemble(d).n, 2);  // one body speed (rotation about that point) and the swing
}

}  // namespace
}  // namespace wmrid
