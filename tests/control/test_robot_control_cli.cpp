// `wmrid demo --json` parsed as the issue specifies it ({"robots": [{"robot", "identification":
// [{"parameter", "nominal", "truth", "value", "std"}], "tracking": [{"trajectory", "controller",
// "before", "after", "oracle"}]}]}), and `wmrid compare --robot`'s JSON and bad input.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "cli_util.hpp"

namespace wmrid::test {
namespace {

TEST(RobotDemoCli, JsonHasEveryRobotWithItsIdentificationAndTracking) {
  const auto d = ScratchDir("robot_demo_json");
  const CliResult r = RunWmrid("demo --json --out " + (d / "demo").string());
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);  // stdout holds the one object alone
  std::set<std::string> names;
  for (const auto& robot : j.at("robots")) {
    const std::string name = robot.at("robot");
    names.insert(name);
    SCOPED_TRACE(name);
    ASSERT_FALSE(robot.at("identification").empty());
    ASSERT_FALSE(robot.at("tracking").empty());
    for (const auto& p : robot.at("identification")) {
      ASSERT_TRUE(p.at("nominal").is_number());
      ASSERT_TRUE(p.at("truth").is_number());
      if (name == "skid_steer_4w") {
        EXPECT_TRUE(p.at("value").is_null());  // not identifiable yet: no value, never a made-up one
        EXPECT_TRUE(p.at("std").is_null());
      }
    }
    bool some_value = false;
    for (const auto& p : robot.at("identification")) some_value |= p.at("value").is_number();
    EXPECT_EQ(some_value, name != "skid_steer_4w");
    if (name == "skid_steer_4w") EXPECT_NE(robot.at("identification_note").get<std::string>().find("u2"), std::string::npos);
    for (const auto& t : robot.at("tracking")) {
      for (const char* k : {"trajectory", "controller", "before", "after", "oracle"}) ASSERT_TRUE(t.contains(k)) << k;
      EXPECT_GT(t.at("before").get<double>(), 0);
      EXPECT_LT(t.at("oracle").get<double>(), 0.1);  // metres: the RMS path errors are millimetres
      EXPECT_EQ(t.at("after").is_null(), name == "skid_steer_4w");
      if (t.at("controller") == "FF" && !t.at("after").is_null()) {
        EXPECT_LT(t.at("after").get<double>(), t.at("before").get<double>()) << t.at("trajectory");
      }
    }
  }
  EXPECT_EQ(names, (std::set<std::string>{"concic3", "tricycle", "omni", "skid_steer_4w"}));
}

TEST(RobotCompareCli, JsonAndBadInput) {
  const CliResult ok = RunWmrid(
      "compare --robot datasets/robots/omni.yaml --plant tests/data/robots/omni_truth.yaml --trajectories "
      "LC_1_lateral --controllers FF --json");
  ASSERT_EQ(ok.status, 0) << ok.err;
  const nlohmann::json j = nlohmann::json::parse(ok.out);
  EXPECT_EQ(j.at("robot"), "omni");
  ASSERT_EQ(j.at("results").size(), 2u);  // before and oracle: no --after
  EXPECT_TRUE(j.at("results")[0].at("indices").contains("path_length_m"));
  const CliResult other = RunWmrid(
      "compare --robot datasets/robots/tricycle.yaml --plant tests/data/robots/omni_truth.yaml --trajectories SL_1");
  EXPECT_EQ(other.status, 2) << other.err;
  EXPECT_NE(other.err.find("tricycle"), std::string::npos) << other.err;
  const CliResult unknown = RunWmrid(
      "compare --robot datasets/robots/tricycle.yaml --plant tests/data/robots/tricycle_truth.yaml --trajectories "
      "LC_1_lateral");
  EXPECT_EQ(unknown.status, 2) << unknown.err;
  EXPECT_NE(unknown.err.find("LC_1_lateral"), std::string::npos) << unknown.err;
  EXPECT_NE(unknown.err.find("SL_1"), std::string::npos) << unknown.err;  // the valid names listed
}

}  // namespace
}  // namespace wmrid::test
