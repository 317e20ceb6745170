// Command sanity: option values that are not finite, not positive, out of range or would take
// hours or all the memory are exit 2 with a message naming the option (and nothing written);
// commands outside the DAC range are simulated with a named warning.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "cli_util.hpp"

namespace wmrid {
namespace {

namespace fs = std::filesystem;
using test::RunWmrid;
using test::ScratchDir;

constexpr const char* kTruth = "datasets/concic3/truth.yaml";
constexpr const char* kCommands = "tests/data/bad/ok/commands.csv";

struct OptionCase {
  std::string args;    // wmrid arguments; {out} is a file in a scratch folder that must stay empty
  std::string expect;  // substring of the message (names the option)
};

void PrintTo(const OptionCase& c, std::ostream* os) { *os << c.args; }

class OptionRefused : public ::testing::TestWithParam<OptionCase> {};

TEST_P(OptionRefused, ExitTwoNamingTheOption) {
  const OptionCase& c = GetParam();
  const fs::path dir = ScratchDir("option_" + std::to_string(std::hash<std::string>()(c.args)));
  std::string args = c.args;
  const auto at = args.find("{out}");
  if (at != std::string::npos) args.replace(at, 5, (dir / "out.csv").string());
  const auto r = RunWmrid(args);
  EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
  EXPECT_NE(r.err.find(c.expect), std::string::npos) << "'" << c.expect << "' not in: " << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(dir)) << "output left behind by " << args;
}

const std::string kSim = std::string("simulate --params ") + kTruth + " --commands " + kCommands + " --log {out}";
const std::string kRun = std::string("run --plant ") + kTruth + " --controller PD --controller-params " + kTruth +
                         " --trajectory SL_2 --log {out}";
const std::string kTune = std::string("tune-gains --params ") + kTruth + " --trajectory SL_2";

INSTANTIATE_TEST_SUITE_P(
    Commands, OptionRefused,
    ::testing::Values(
        OptionCase{kSim + " --settle nan", "--settle nan: must be a finite number of seconds >= 0"},
        OptionCase{kSim + " --settle -1", "--settle -1: must be a finite number of seconds >= 0"},
        OptionCase{kSim + " --settle 1e9", "--settle 1e+09: the run would have"},
        OptionCase{kSim + " --seed -1", "--seed: '-1' is not a seed"},
        OptionCase{kSim + " --seed 18446744073709551616", "--seed: '18446744073709551616' is not a seed"},
        OptionCase{kSim + " --seed 1.5", "--seed: '1.5' is not a seed"},
        OptionCase{kRun + " --kp -10", "--kp -10: must be a finite gain > 0"},
        OptionCase{kRun + " --kp nan", "--kp nan: must be a finite gain > 0"},
        OptionCase{kRun + " --kd -1", "--kd -1: must be a finite gain >= 0"},
        OptionCase{kRun + " --settle nan", "--settle nan: must be a finite number of seconds >= 0"},
        OptionCase{kRun + " --settle 1e9", "--trajectory SL_2 with --settle 1e+09: a run of 19 s (trajectory) + 1e+09 s"},
        OptionCase{kRun + " --mu 0", "--mu 0: must be a finite coefficient > 0"},
        OptionCase{kRun + " --seed -1", "--seed: '-1' is not a seed"},
        OptionCase{"trajectory SL_2 --period 0 --out {out}", "--period 0: must be a finite number of seconds > 0"},
        OptionCase{"trajectory SL_2 --period nan --out {out}", "--period nan: must be a finite number of seconds > 0"},
        OptionCase{"trajectory SL_2 --period -0.1", "--period -0.1: must be a finite number of seconds > 0"},
        OptionCase{"trajectory SL_2 --period 1e-7 --out {out}", "would be 1.9e+08 rows"},
        OptionCase{kTune + " --points 0", "--points 0: must be between 3 and 1000"},
        OptionCase{kTune + " --points 100000000", "--points 100000000: must be between 3 and 1000"},
        OptionCase{kTune + " --kp-min 10 --kp-max 1", "--kp-max 1: must be larger than --kp-min 10"},
        OptionCase{kTune + " --ratio -1", "--ratio -1: Kd / Kp must be a positive number"},
        OptionCase{std::string("compare --plant ") + kTruth + " --before " + kTruth + " --after " + kTruth +
                       " --trajectories ''",
                   "--trajectories '': an empty list"},
        OptionCase{std::string("compare --plant ") + kTruth + " --before " + kTruth + " --after " + kTruth +
                       " --controllers ,",
                   "--controllers ',': an empty list"},
        OptionCase{std::string("calibrate generate --truth ") + kTruth + " --out-dir /tmp --seed -5",
                   "--seed: '-5' is not a seed"}));

// 50 V and 1e308 V are written as the DAC's end code: simulated, with a warning that names the
// file, the column, the count and the largest value.
TEST(OptionChecks, CommandsOutsideTheDacRangeAreAWarning) {
  const fs::path d = ScratchDir("option_dac_range");
  const std::string cmd = (d / "commands.csv").string();
  {
    std::ofstream f(cmd);
    f << "t_s,dac_left_V,dac_right_V\n0,50,1\n0.1,1e308,1\n0.2,1,-1\n0.3,0,0\n";
  }
  const std::string log = (d / "log.csv").string();
  const auto r = RunWmrid(std::string("simulate --params ") + kTruth + " --commands " + cmd + " --log " + log);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("wmrid: warning: " + cmd + ": 2 of 4 values of dac_left_V are outside the DAC range of +-10 V "
                       "(the largest, 1e+308 V, at line 3)"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("dac_right_V are outside"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(log));
}


// score against a --trajectory that is not the one the log records, or longer than the log:
// scored, with warnings naming both.
TEST(OptionChecks, ScoreAgainstAnotherTrajectoryWarns) {
  const std::string log = "datasets/concic3/runs/SL_2_FF.csv";
  auto r = RunWmrid("score --log " + log + " --trajectory LC_1");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("wmrid: warning: --trajectory LC_1 is 'LC_1' but " + log + " was run on 'SL_2'"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("--trajectory LC_1 lasts 30 s but " + log + " ends at"), std::string::npos) << r.err;
  r = RunWmrid("score --log " + log + " --trajectory SL_2");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace wmrid
