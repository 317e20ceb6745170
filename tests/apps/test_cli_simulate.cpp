// `wmrid simulate` end to end: a command table in, a run log out; bad input gives exit 2, a message
// naming the file and the key or line, and no output file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cli_util.hpp"
#include "wmrid/datasets/run_log.hpp"

namespace wmrid {
namespace {

namespace fs = std::filesystem;
using test::RunWmrid;
using test::ScratchDir;

void WriteText(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }

std::string Commands(int n, double volts) {
  std::string s = "t_s,dac_left_V,dac_right_V\n";
  for (int k = 0; k < n; ++k) s += std::to_string(0.1 * k) + "," + std::to_string(volts) + "," + std::to_string(volts) + "\n";
  return s;
}

TEST(CliSimulate, WritesARunLogThatReadsBack) {
  const fs::path d = ScratchDir("sim_ok");
  WriteText(d / "cmd.csv", Commands(30, 3.0));
  const auto r = RunWmrid("simulate --params datasets/concic3/truth.yaml --commands " + (d / "cmd.csv").string() +
                          " --log " + (d / "run.csv").string() + " --seed 3 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const RunLog log = ReadRunLog((d / "run.csv").string());
  EXPECT_EQ(log.size(), 30u);
  EXPECT_EQ(log.seed, 3u);
  EXPECT_GT(log.wheel_left_rad.back(), 0.1) << "3 V (about 3.8 A) must move the robot";
  EXPECT_NE(r.out.find("\"samples\": 30"), std::string::npos) << r.out;
}

TEST(CliSimulate, SameSeedSameBits) {
  const fs::path d = ScratchDir("sim_seed");
  WriteText(d / "cmd.csv", Commands(40, 4.0));
  const std::string base = "simulate --params datasets/concic3/truth.yaml --commands " + (d / "cmd.csv").string();
  ASSERT_EQ(RunWmrid(base + " --log " + (d / "a.csv").string() + " --seed 11").status, 0);
  ASSERT_EQ(RunWmrid(base + " --log " + (d / "b.csv").string() + " --seed 11").status, 0);
  ASSERT_EQ(RunWmrid(base + " --log " + (d / "c.csv").string() + " --seed 12").status, 0);
  const std::string a = test::Slurp((d / "a.csv").string()), b = test::Slurp((d / "b.csv").string()),
                    c = test::Slurp((d / "c.csv").string());
  // The seed is in the metadata; compare the data rows.
  auto rows = [](const std::string& s) { return s.substr(s.find("t_s,")); };
  EXPECT_EQ(rows(a), rows(b));
  EXPECT_NE(rows(a), rows(c));
}

struct BadCase {
  const char* name;
  const char* params;    // file content, or "" to use the truth file
  const char* commands;  // file content
  const char* expect;    // substring of the message
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class CliSimulateBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(CliSimulateBadInput, ExitsTwoNamesTheProblemAndWritesNothing) {
  const BadCase& c = GetParam();
  const fs::path d = ScratchDir(std::string("bad_") + c.name);
  std::string params = "datasets/concic3/truth.yaml";
  if (*c.params) {
    params = (d / "p.yaml").string();
    WriteText(params, c.params);
  }
  WriteText(d / "cmd.csv", c.commands);
  const auto r = RunWmrid("simulate --params " + params + " --commands " + (d / "cmd.csv").string() + " --log " +
                          (d / "run.csv").string());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "run.csv"));
}

INSTANTIATE_TEST_SUITE_P(
    Cases, CliSimulateBadInput,
    ::testing::Values(
        BadCase{"nan_cell", "", "t_s,dac_left_V,dac_right_V\n0,1,1\n0.1,nan,1\n0.2,1,1\n", "cmd.csv:3:"},
        BadCase{"text_cell", "", "t_s,dac_left_V,dac_right_V\n0,1,1\n0.1,one,1\n0.2,1,1\n", "dac_left_V"},
        BadCase{"missing_column", "", "t_s,dac_left_V\n0,1\n0.1,1\n", "dac_right_V"},
        BadCase{"wrong_period", "", "t_s,dac_left_V,dac_right_V\n0,1,1\n0.2,1,1\n0.4,1,1\n", "control period"},
        BadCase{"empty", "", "", "cmd.csv"},
        BadCase{"params_missing_key", "robot: concic3\ngeometry:\n  wheel_radius_m: 0.075\n",
                "t_s,dac_left_V,dac_right_V\n0,1,1\n", "p.yaml: key '"}),
    [](const ::testing::TestParamInfo<BadCase>& i) { return std::string(i.param.name); });

}  // namespace
}  // namespace wmrid
