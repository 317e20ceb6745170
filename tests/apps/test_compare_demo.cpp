// Before/after tracking on the shipped data: `wmrid demo` end to end, the before/after acceptance figures, the
// open-loop feed-forward replay, the thesis-pattern statement in the report, and compare's bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "cli_util.hpp"
#include "wmrid/control/compare.hpp"
#include "wmrid/datasets/params_io.hpp"

namespace wmrid {
namespace {

namespace fs = std::filesystem;
using test::RunWmrid;
using test::ScratchDir;
using test::Slurp;

// The demo runs once for the whole suite (it is the expensive part).
class Demo : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(ScratchDir("demo"));
    result_ = new test::CliResult(RunWmrid("demo --out " + dir_->string()));
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete result_;
  }
  static fs::path* dir_;
  static test::CliResult* result_;
};
fs::path* Demo::dir_ = nullptr;
test::CliResult* Demo::result_ = nullptr;

TEST_F(Demo, FinishesAndPrintsTheThreeTables) {
  ASSERT_EQ(result_->status, 0) << result_->err;
  EXPECT_NE(result_->out.find("Calibration: bench coefficients"), std::string::npos);
  EXPECT_NE(result_->out.find("Identification: parameters"), std::string::npos);
  EXPECT_NE(result_->out.find("Tracking: RMS path-length error"), std::string::npos);
  // Progress goes to stderr, not stdout.
  EXPECT_EQ(result_->out.find("$ wmrid"), std::string::npos);
  EXPECT_NE(result_->err.find("$ wmrid calibrate all"), std::string::npos);
}

TEST_F(Demo, ReportIsOneHtmlFileWithItsImagesBesideIt) {
  ASSERT_EQ(result_->status, 0) << result_->err;
  const std::string html = Slurp((*dir_ / "report.html").string());
  ASSERT_FALSE(html.empty());
  const std::regex img("<img src=\"([^\"]+)\"");
  int images = 0;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), img); it != std::sregex_iterator(); ++it) {
    const std::string rel = (*it)[1];
    EXPECT_FALSE(fs::path(rel).is_absolute()) << rel;
    EXPECT_TRUE(fs::exists(*dir_ / rel)) << rel;
    ++images;
  }
  EXPECT_GE(images, 10);
  EXPECT_NE(html.find("SYNTHETIC"), std::string::npos);
  // The thesis's explanation is tested and stated either way, not tuned to.
  EXPECT_NE(html.find("explanation, tested"), std::string::npos);
  EXPECT_TRUE(html.find("is ahead of the desired path") != std::string::npos ||
              html.find("is not ahead of the desired path") != std::string::npos);
}

// The acceptance figures, recomputed from the demo's identified file with the same seeds.
TEST_F(Demo, IdentifiedParametersBringFeedForwardAndComputedTorqueToTheOracle) {
  ASSERT_EQ(result_->status, 0) << result_->err;
  const RobotConfig truth = ReadParams("datasets/concic3/truth.yaml");
  const RobotConfig nominal = ReadParams("datasets/concic3/nominal.yaml");
  const RobotConfig identified = ReadParams((*dir_ / "identified.yaml").string());
  CompareOptions o;
  o.controllers = {"FF", "CT"};
  const CompareResult r = Compare(truth, nominal, identified, o);
  for (const auto& t : o.trajectories) {
    for (const auto& c : o.controllers) {
      const double before = r.Find(t, c, ParamSet::kBefore)->indices.path_length_m.rms;
      const double after = r.Find(t, c, ParamSet::kAfter)->indices.path_length_m.rms;
      const double oracle = r.Find(t, c, ParamSet::kOracle)->indices.path_length_m.rms;
      if (c == "FF") {
        EXPECT_LE(after, before / 3) << t << " " << c;
      }
      EXPECT_LE(after, std::max(1.15 * oracle, oracle + 0.002)) << t << " " << c << " oracle " << oracle;
    }
  }
}

TEST_F(Demo, IdentifiedFeedForwardTableReplayedOpenLoopTracksSL2) {
  ASSERT_EQ(result_->status, 0) << result_->err;
  const RobotConfig truth = ReadParams("datasets/concic3/truth.yaml");
  const RobotConfig nominal = ReadParams("datasets/concic3/nominal.yaml");
  const RobotConfig identified = ReadParams((*dir_ / "identified.yaml").string());
  CompareOptions o;
  o.trajectories = {"SL_2"};
  o.controllers = {"FFOL"};
  const CompareResult r = Compare(truth, nominal, identified, o);
  const double before = r.Find("SL_2", "FFOL", ParamSet::kBefore)->indices.path_length_m.rms;
  const double after = r.Find("SL_2", "FFOL", ParamSet::kAfter)->indices.path_length_m.rms;
  EXPECT_LE(after, before / 3) << "open-loop FF table: nominal " << before << " m, identified " << after << " m";
}

TEST(CompareCli, ParametersOfAnotherRobotAreRefused) {
  const fs::path d = ScratchDir("cmp_robot");
  std::string text = Slurp("datasets/concic3/nominal.yaml");
  text.replace(text.find("robot: concic3"), 14, "robot: other_wmr");
  std::ofstream(d / "other.yaml") << text;
  const auto r = RunWmrid("compare --plant datasets/concic3/truth.yaml --before " + (d / "other.yaml").string() +
                          " --after datasets/concic3/nominal.yaml --trajectories SL_2 --out " + (d / "out").string());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("other_wmr"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "out" / "compare.json"));
}

TEST(CompareCli, UnknownTrajectoryListsTheValidOnes) {
  const auto r = RunWmrid("compare --plant datasets/concic3/truth.yaml --before datasets/concic3/nominal.yaml "
                          "--after datasets/concic3/nominal.yaml --trajectories SL_9");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("SL_9"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("LC_2"), std::string::npos) << r.err;
}

TEST(CompareCli, UnwritableOutputFolderIsRefusedBeforeRunning) {
  const fs::path d = ScratchDir("cmp_unwritable");
  std::ofstream(d / "a_file") << "x";  // a folder cannot be made inside a file
  const auto r = RunWmrid("compare --plant datasets/concic3/truth.yaml --before datasets/concic3/nominal.yaml "
                          "--after datasets/concic3/nominal.yaml --trajectories SL_2 --out " +
                          (d / "a_file" / "out").string());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("a_file"), std::string::npos) << r.err;
}

TEST(CompareCli, JsonHasOneResultPerRunInTheSharedVocabulary) {
  const auto r = RunWmrid("compare --plant datasets/concic3/truth.yaml --before datasets/concic3/nominal.yaml "
                          "--after datasets/concic3/truth.yaml --trajectories SL_2,LC_2 --controllers PD,FF --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::regex entry("\"params\": \"(before|after|oracle)\"");
  EXPECT_EQ(std::distance(std::sregex_iterator(r.out.begin(), r.out.end(), entry), std::sregex_iterator()), 12);
  EXPECT_NE(r.out.find("\"path_length_m\""), std::string::npos);
  EXPECT_NE(r.out.find("\"yaw_rate_radps\""), std::string::npos);
  // after = the plant itself: after and oracle coincide exactly (same seeds, same controllers).
  const RobotConfig truth = ReadParams("datasets/concic3/truth.yaml");
  CompareOptions o;
  o.trajectories = {"SL_2"};
  o.controllers = {"FF"};
  const CompareResult c = Compare(truth, ReadParams("datasets/concic3/nominal.yaml"), truth, o);
  EXPECT_EQ(c.Find("SL_2", "FF", ParamSet::kAfter)->indices.path_length_m.rms,
            c.Find("SL_2", "FF", ParamSet::kOracle)->indices.path_length_m.rms);
}

}  // namespace
}  // namespace wmrid
