// End-to-end: wmrid trajectory / run / score, good and bad input (DESIGN.md §7 exit statuses).
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>

#include "cli_util.hpp"
#include "wmrid/datasets/run_log.hpp"

namespace wmrid {
namespace {

using test::RunWmrid;
using test::ScratchDir;
namespace fs = std::filesystem;
const std::string kNominal = "datasets/concic3/nominal.yaml";

TEST(CliControl, TrajectoryReportsPeaksFeasibilityAndWritesItsTable) {
  const fs::path d = ScratchDir("traj");
  const std::string out = (d / "lc2.csv").string();
  const auto r = RunWmrid("trajectory LC_2 --params " + kNominal + " --out " + out + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* key : {"\"peak\"", "\"du1_mps2\"", "\"feasibility\"", "\"peak_current_A\"", "\"peak_side_force_N\"",
                          "\"peak_vertical_load_ratio\"", "\"problems\": []"}) {
    EXPECT_NE(r.out.find(key), std::string::npos) << key << "\n" << r.out;
  }
  // The table runs again as a trajectory.
  const auto again = RunWmrid("trajectory " + out + " --params " + kNominal + " --json");
  EXPECT_EQ(again.status, 0) << again.err;
  EXPECT_NE(again.out.find("\"feasibility\""), std::string::npos);
}

TEST(CliControl, StretchAndInfeasibleTrajectory) {
  const auto s = RunWmrid("trajectory SL_2 --params " + kNominal + " --stretch --json");
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_NE(s.out.find("\"stretch\""), std::string::npos);
  const auto bad = RunWmrid("trajectory HSLC --params " + kNominal + " --json");
  EXPECT_EQ(bad.status, 3) << bad.err;
  EXPECT_NE(bad.out.find("dac_range"), std::string::npos);  // the JSON still says why
}

TEST(CliControl, UnknownPresetListsTheValidOnes) {
  const auto r = RunWmrid("trajectory SL_9");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("SL_1, SL_2, LC_1"), std::string::npos) << r.err;
  const auto c = RunWmrid("run --plant " + kNominal + " --controller LQR --controller-params " + kNominal +
                          " --trajectory SL_1 --log /tmp/never.csv");
  EXPECT_EQ(c.status, 2);
  EXPECT_NE(c.err.find("PD, CPD, FF, CT, JCT"), std::string::npos) << c.err;
}

TEST(CliControl, RunWritesLogAndFeedForwardTableThenScores) {
  const fs::path d = ScratchDir("run");
  const std::string log = (d / "ff_lc2.csv").string();
  const auto r = RunWmrid("run --plant " + kNominal + " --controller FF --controller-params " + kNominal +
                          " --trajectory LC_2 --log " + log + " --seed 3 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_TRUE(fs::exists(log));
  ASSERT_TRUE(fs::exists(d / "ff_lc2_ff_table.csv"));
  const RunLog l = ReadRunLog(log);
  EXPECT_TRUE(l.has_desired());
  EXPECT_TRUE(l.has_swing());
  EXPECT_EQ(l.size(), 301u);  // 20 s + 10 s settling
  const auto s = RunWmrid("score --log " + log + " --json");
  ASSERT_EQ(s.status, 0) << s.err;
  for (const char* key : {"\"indices\"", "\"path_length_m\"", "\"forward_speed_mps\"", "\"heading_rad\"",
                          "\"yaw_rate_radps\"", "\"rms\"", "\"max\"", "\"ss\""}) {
    EXPECT_NE(s.out.find(key), std::string::npos) << key;
  }
  const auto human = RunWmrid("score --log " + log);
  EXPECT_EQ(human.status, 0);
  EXPECT_NE(human.out.find("path length [m]"), std::string::npos);
}

TEST(CliControl, InfeasibleRunIsRefusedAndWritesNothing) {
  const fs::path d = ScratchDir("infeasible");
  const std::string log = (d / "hslc.csv").string();
  const auto r = RunWmrid("run --plant " + kNominal + " --controller CT --controller-params " + kNominal +
                          " --trajectory HSLC --log " + log);
  EXPECT_EQ(r.status, 3);
  EXPECT_NE(r.err.find("infeasible"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(log));
  EXPECT_TRUE(fs::is_empty(d));
}

// A log without desired columns (driven by hand) has no tracking indices: score says so, prints
// the dead-reckoned motion instead (exit 0), and scores it against a preset when one is named.
TEST(CliControl, ScoringALogWithoutDesiredColumnsGivesItsMotionNotIndices) {
  const fs::path d = ScratchDir("nodesired");
  const std::string log = (d / "pd.csv").string();
  ASSERT_EQ(RunWmrid("run --plant " + kNominal + " --controller PD --controller-params " + kNominal +
                     " --trajectory SL_2 --log " + log).status, 0);
  RunLog l = ReadRunLog(log);
  l.s_d_m.clear();
  l.psi_d_rad.clear();
  l.u1_d_mps.clear();
  l.u6_d_radps.clear();
  const std::string bare = (d / "bare.csv").string();
  WriteRunLog(bare, l);
  const auto no = RunWmrid("score --log " + bare);
  ASSERT_EQ(no.status, 0) << no.err;
  EXPECT_NE(no.out.find("tracking indices are not defined (pass --trajectory NAME"), std::string::npos) << no.out;
  EXPECT_EQ(no.out.find("path length [m]"), std::string::npos) << no.out;
  const auto no_json = RunWmrid("score --log " + bare + " --json");
  ASSERT_EQ(no_json.status, 0) << no_json.err;
  EXPECT_NE(no_json.out.find("\"indices\": null"), std::string::npos) << no_json.out;
  // SL_2 is a 10 m straight line: the robot travels it forward once.
  const std::smatch m = [&] {
    std::smatch mm;
    static const std::regex re("\"distance_m\": ([0-9.eE+-]+)");
    std::regex_search(no_json.out, mm, re);
    return mm;
  }();
  ASSERT_EQ(m.size(), 2u) << no_json.out;
  EXPECT_NEAR(std::stod(m[1]), 10.0, 0.05) << no_json.out;
  const auto a = RunWmrid("score --log " + bare + " --trajectory SL_2 --json");
  const auto b = RunWmrid("score --log " + log + " --json");
  ASSERT_EQ(a.status, 0) << a.err;
  const auto cut = [](const std::string& s) { return s.substr(s.find("\"indices\"")); };
  EXPECT_EQ(cut(a.out), cut(b.out));
}

TEST(CliControl, MalformedInputsAreBadInput) {
  const fs::path d = ScratchDir("malformed");
  EXPECT_EQ(RunWmrid("score --log " + (d / "missing.csv").string()).status, 2);
  EXPECT_EQ(RunWmrid("run --plant tests/data/datasets/run_log.csv --controller PD --controller-params " + kNominal +
                     " --trajectory SL_1 --log " + (d / "x.csv").string()).status, 2);
  EXPECT_EQ(RunWmrid("trajectory tests/data/control/bad_syntax.yaml").status, 2);
  EXPECT_TRUE(fs::is_empty(d));
}

}  // namespace
}  // namespace wmrid
