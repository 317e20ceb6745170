#include "wmrid/datasets/run_log.hpp"

#include <cmath>
#include <cstring>
#include <random>

#include "test_util.hpp"
#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/error.hpp"

namespace wmrid {
namespace {

using test::ExpectInputError;
using test::ScratchDir;

const std::string kFixture = "tests/data/datasets/run_log.csv";

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at == std::string::npos) {
    ADD_FAILURE() << "fixture lacks '" << from << "'";
    return text;
  }
  return text.replace(at, from.size(), to);
}

// A minimal valid log as text, with `rows` rows at 10 Hz.
std::string Minimal(int rows = 3, const std::string& extra_meta = "") {
  std::string s = "# format: wmrid-run-log 1\n# control_period_s: 0.1\n" + extra_meta +
                  "t_s,wheel_left_rad,wheel_right_rad,dac_left_V,dac_right_V,current_left_A,current_right_A\n";
  for (int i = 0; i < rows; ++i) s += FormatNumber(i * 0.1) + ",0,0,0,0,0,0\n";
  return s;
}

bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

TEST(RunLog, ReadsFixture) {
  const RunLog log = ReadRunLog(kFixture);
  EXPECT_EQ(log.path, kFixture);
  EXPECT_EQ(log.robot, "concic3");
  EXPECT_EQ(log.trajectory, "LC_2");
  EXPECT_EQ(log.controller, "pd_joint");
  EXPECT_EQ(log.synthetic_note, "hand-written fixture for the datasets tests");
  EXPECT_EQ(log.control_period_s, 0.1);
  EXPECT_EQ(log.seed, 18446744073709551615ull);
  EXPECT_TRUE(log.load_present);
  ASSERT_EQ(log.extra_metadata.size(), 1u);
  EXPECT_EQ(log.extra_metadata[0], (std::pair<std::string, std::string>{"plant", "truth.yaml"}));
  ASSERT_EQ(log.size(), 4u);
  EXPECT_EQ(log.t_s[3], 0.30000000000000004);
  EXPECT_EQ(log.current_right_A[3], 1.98);
  EXPECT_EQ(log.swing_rad[2], -0.0002);
  EXPECT_EQ(log.u6_d_radps[1], 0.001);
  EXPECT_TRUE(log.has_desired());
  EXPECT_TRUE(log.has_swing());
}

TEST(RunLog, OptionalColumnsAndMetadataMayBeAbsent) {
  ScratchDir dir;
  const RunLog log = ReadRunLog(dir.Write("m.csv", Minimal()));
  EXPECT_EQ(log.size(), 3u);
  EXPECT_FALSE(log.has_swing());
  EXPECT_FALSE(log.has_desired());
  EXPECT_TRUE(log.u1_d_mps.empty());
  EXPECT_EQ(log.seed, 0u);
  EXPECT_FALSE(log.load_present);
  EXPECT_EQ(log.robot, "");
}

TEST(RunLog, RoundTripIsBitExact) {
  ScratchDir dir;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0, 3);
  for (int variant = 0; variant < 3; ++variant) {
    RunLog log;
    log.robot = "concic3";
    log.trajectory = "SL_2";
    log.controller = "ct_cartesian";
    log.synthetic_note = "simulated: wmrid run --seed 42";
    log.control_period_s = 0.1;
    log.seed = 42 + static_cast<std::uint64_t>(variant);
    log.load_present = variant == 1;
    log.extra_metadata = {{"plant", "datasets/concic3/truth.yaml"}, {"empty", ""}};
    for (int i = 0; i < 200; ++i) {
      log.t_s.push_back(i * 0.1);
      for (auto* c : {&log.wheel_left_rad, &log.wheel_right_rad, &log.dac_left_V, &log.dac_right_V,
                      &log.current_left_A, &log.current_right_A}) {
        c->push_back(n(rng));
      }
      if (variant >= 1) log.swing_rad.push_back(n(rng) * 1e-3);
      if (variant == 2) {
        for (auto* c : {&log.s_d_m, &log.psi_d_rad, &log.u1_d_mps, &log.u6_d_radps}) c->push_back(n(rng));
      }
    }
    log.dac_left_V[5] = -0.0;
    log.current_left_A[7] = 5e-324;
    const std::string p = dir.File("log.csv");
    WriteRunLog(p, log);
    const RunLog back = ReadRunLog(p);
    EXPECT_EQ(back.robot, log.robot);
    EXPECT_EQ(back.trajectory, log.trajectory);
    EXPECT_EQ(back.controller, log.controller);
    EXPECT_EQ(back.synthetic_note, log.synthetic_note);
    EXPECT_EQ(back.seed, log.seed);
    EXPECT_EQ(back.load_present, log.load_present);
    EXPECT_EQ(back.control_period_s, log.control_period_s);
    EXPECT_EQ(back.extra_metadata, log.extra_metadata);
    EXPECT_TRUE(SameBits(back.t_s, log.t_s));
    EXPECT_TRUE(SameBits(back.wheel_left_rad, log.wheel_left_rad));
    EXPECT_TRUE(SameBits(back.wheel_right_rad, log.wheel_right_rad));
    EXPECT_TRUE(SameBits(back.dac_left_V, log.dac_left_V));
    EXPECT_TRUE(SameBits(back.dac_right_V, log.dac_right_V));
    EXPECT_TRUE(SameBits(back.current_left_A, log.current_left_A));
    EXPECT_TRUE(SameBits(back.current_right_A, log.current_right_A));
    EXPECT_TRUE(SameBits(back.swing_rad, log.swing_rad));
    EXPECT_TRUE(SameBits(back.s_d_m, log.s_d_m));
    EXPECT_TRUE(SameBits(back.psi_d_rad, log.psi_d_rad));
    EXPECT_TRUE(SameBits(back.u1_d_mps, log.u1_d_mps));
    EXPECT_TRUE(SameBits(back.u6_d_radps, log.u6_d_radps));
    EXPECT_EQ(FormatRunLog(back), test::ReadAll(p));
  }
}

TEST(RunLog, Format) {
  ScratchDir dir;
  const std::string text = Minimal();
  const std::string a = dir.Write("a.csv", Replace(text, "# format: wmrid-run-log 1\n", ""));
  ExpectInputError([&] { ReadRunLog(a); }, {a, 0, 0, "", "missing metadata '# format: wmrid-run-log 1'"});
  const std::string b = dir.Write("b.csv", Replace(text, "wmrid-run-log 1", "wmrid-run-log 2"));
  ExpectInputError([&] { ReadRunLog(b); }, {b, 1, 0, "", "unsupported format 'wmrid-run-log 2'"});
}

TEST(RunLog, ControlPeriod) {
  ScratchDir dir;
  const std::string text = Minimal();
  const std::string a = dir.Write("a.csv", Replace(text, "# control_period_s: 0.1\n", ""));
  ExpectInputError([&] { ReadRunLog(a); }, {a, 0, 0, "", "missing metadata 'control_period_s'"});
  for (const std::string bad : {"0", "-0.1", "fast", "nan", ""}) {
    const std::string b = dir.Write("b.csv", Replace(text, "control_period_s: 0.1", "control_period_s: " + bad));
    ExpectInputError([&] { ReadRunLog(b); }, {b, 2, 0, "", "control_period_s must be a positive number"});
  }
}

TEST(RunLog, OtherMetadata) {
  ScratchDir dir;
  const std::string a = dir.Write("a.csv", Minimal(3, "# seed: -1\n"));
  ExpectInputError([&] { ReadRunLog(a); }, {a, 3, 0, "", "seed must be an unsigned integer"});
  const std::string b = dir.Write("b.csv", Minimal(3, "# seed: 1e3\n"));
  ExpectInputError([&] { ReadRunLog(b); }, {b, 3, 0, "", "seed must be an unsigned integer"});
  const std::string c = dir.Write("c.csv", Minimal(3, "# seed: 18446744073709551616\n"));
  ExpectInputError([&] { ReadRunLog(c); }, {c, 3, 0, "", "seed must be an unsigned integer"});
  const std::string d = dir.Write("d.csv", Minimal(3, "# load_present: maybe\n"));
  ExpectInputError([&] { ReadRunLog(d); }, {d, 3, 0, "", "load_present must be 0, 1, true or false"});
  EXPECT_TRUE(ReadRunLog(dir.Write("e.csv", Minimal(3, "# load_present: 1\n"))).load_present);
}

TEST(RunLog, TimeMustIncreaseStrictly) {
  ScratchDir dir;
  const std::string text = Minimal(4);
  const std::string a = dir.Write("a.csv", Replace(text, "0.2,0", "0.1,0"));
  ExpectInputError([&] { ReadRunLog(a); }, {a, 6, 0, "", "t_s not strictly increasing: t_s 0.1 after 0.1"});
  const std::string b = dir.Write("b.csv", Replace(text, "0.2,0", "0.05,0"));
  ExpectInputError([&] { ReadRunLog(b); }, {b, 6, 0, "", "t_s not strictly increasing"});
}

TEST(RunLog, GapsAndMismatchedPeriod) {
  ScratchDir dir;
  const std::string text = Minimal(4);
  const std::string a = dir.Write("a.csv", Replace(text, "0.30000000000000004,0", "0.4,0"));
  ExpectInputError([&] { ReadRunLog(a); }, {a, 7, 0, "", "gap in t_s"});
  const std::string b = dir.Write("b.csv", Replace(text, "control_period_s: 0.1", "control_period_s: 0.05"));
  ExpectInputError([&] { ReadRunLog(b); }, {b, 5, 0, "", "gap in t_s"});
  const std::string c = dir.Write("c.csv", Replace(text, "control_period_s: 0.1", "control_period_s: 0.11"));
  ExpectInputError([&] { ReadRunLog(c); }, {c, 5, 0, "", "mismatched control period"});
  const std::string d = dir.Write("d.csv", Replace(text, "0.2,0", "0.2000002,0"));
  ExpectInputError([&] { ReadRunLog(d); }, {d, 6, 0, "", "mismatched control period"});
  // Within 1e-6 relative: accepted.
  EXPECT_EQ(ReadRunLog(dir.Write("e.csv", Replace(text, "0.2,0", "0.20000005,0"))).size(), 4u);
}

TEST(RunLog, RequiredColumns) {
  ScratchDir dir;
  const std::string text = Minimal();
  const std::string a = dir.Write("a.csv", Replace(text, "current_right_A", "current_rigth_A"));
  ExpectInputError([&] { ReadRunLog(a); }, {a, 3, 0, "", "missing required column 'current_right_A'"});
}

TEST(RunLog, DesiredColumnsAllFourOrNone) {
  ScratchDir dir;
  const std::string text = test::ReadAll(kFixture);
  const std::string a = dir.Write("a.csv", Replace(text, "psi_d_rad,", "psi_rad,"));
  ExpectInputError([&] { ReadRunLog(a); }, {a, 10, 0, "", "all four or none: missing 'psi_d_rad'"});
}

TEST(RunLog, AtLeastThreeRows) {
  ScratchDir dir;
  const std::string a = dir.Write("a.csv", Minimal(2));
  ExpectInputError([&] { ReadRunLog(a); }, {a, 3, 0, "", "at least 3 rows, this one has 2"});
  const std::string b = dir.Write("b.csv", Minimal(0));
  ExpectInputError([&] { ReadRunLog(b); }, {b, 3, 0, "", "no data rows"});
}

TEST(RunLog, CsvErrorsPassThrough) {
  ScratchDir dir;
  const std::string a = dir.Write("a.csv", Replace(Minimal(), "0.1,0,0,0,0,0,0", "0.1,0,0,0,0,x,0"));
  ExpectInputError([&] { ReadRunLog(a); }, {a, 5, 13, "", "not a number: 'x' in column 'current_left_A'"});
}

TEST(RunLog, FormatRejectsInconsistentLogs) {
  RunLog log;
  log.t_s = {0, 0.1, 0.2};
  log.wheel_left_rad = log.wheel_right_rad = log.dac_left_V = log.dac_right_V = log.current_left_A =
      log.current_right_A = {0, 0, 0};
  EXPECT_NO_THROW(FormatRunLog(log));
  RunLog a = log;
  a.dac_right_V.pop_back();
  EXPECT_THROW(FormatRunLog(a), std::invalid_argument);
  RunLog b = log;
  b.s_d_m = {0, 0, 0};
  EXPECT_THROW(FormatRunLog(b), std::invalid_argument);
  RunLog c = log;
  c.extra_metadata = {{"seed", "1"}};
  EXPECT_THROW(FormatRunLog(c), std::invalid_argument);
  RunLog d = log;
  d.current_left_A[1] = INFINITY;
  EXPECT_THROW(FormatRunLog(d), std::invalid_argument);
}

TEST(RunLog, CurrentOnlyAndHandDriven) {
  ScratchDir dir;
  // A real robot's log: no DAC columns, no desired trajectory, IMU columns by name.
  const std::string text =
      "# format: wmrid-run-log 1\n# control_period_s: 0.5\n"
      "t_s,wheel_left_rad,wheel_right_rad,current_left_A,current_right_A,imu_yaw_rate_radps,imu_accel_forward_mps2\n"
      "0,0,0,0.59,0.6,0.01,-0.2\n0.5,0.1,0.2,1.5,1.4,0.02,0.3\n1,0.3,0.4,2,1.9,-0.03,0.125\n";
  const std::string p = dir.Write("real.csv", text);
  const RunLog log = ReadRunLog(p);
  EXPECT_FALSE(log.has_dac());
  EXPECT_TRUE(log.dac_left_V.empty());
  EXPECT_TRUE(log.dac_right_V.empty());
  EXPECT_FALSE(log.has_desired());
  ASSERT_EQ(log.extra_columns.size(), 2u);
  EXPECT_EQ(log.extra_columns[0].first, "imu_yaw_rate_radps");
  ASSERT_NE(log.Extra("imu_accel_forward_mps2"), nullptr);
  EXPECT_EQ((*log.Extra("imu_accel_forward_mps2"))[2], 0.125);
  EXPECT_EQ(log.Extra("imu_yaw_rate_radps")->at(2), -0.03);
  EXPECT_EQ(log.Extra("wheel_left_rad"), nullptr);  // standard columns are fields, not extras
  EXPECT_EQ(log.Extra("imu_pitch_rate_radps"), nullptr);
  // Written back in the same column order, byte for byte.
  EXPECT_EQ(FormatRunLog(log), "# format: wmrid-run-log 1\n# robot:\n# trajectory:\n# controller:\n"
                               "# control_period_s: 0.5\n# seed: 0\n# load_present: false\n" +
                                   text.substr(text.find("t_s")));
  ExpectInputError([&] { RequireDac(log, "replaying the commands"); },
                   {p, 0, 0, "dac_left_V", "current-only (no dac_left_V, dac_right_V columns), but replaying the commands"});
  EXPECT_NO_THROW(RequireDac(ReadRunLog(kFixture), "replaying the commands"));
}

TEST(RunLog, DacColumnsBothOrNone) {
  ScratchDir dir;
  const std::string a = dir.Write("a.csv", Replace(Minimal(), "dac_right_V", "dac_rigth_V"));
  ExpectInputError([&] { ReadRunLog(a); },
                   {a, 3, 0, "", "missing required column 'dac_right_V' (the DAC columns are both present or both absent)"});
  RunLog log = ReadRunLog(dir.Write("b.csv", Minimal()));
  EXPECT_TRUE(log.has_dac());
  log.dac_right_V.clear();
  EXPECT_THROW(FormatRunLog(log), std::invalid_argument);
  log.dac_left_V.clear();
  EXPECT_NO_THROW(FormatRunLog(log));
}

TEST(RunLog, ExtraColumnsKeptAndRoundTripped) {
  ScratchDir dir;
  const RunLog fixture = ReadRunLog(kFixture);
  ASSERT_EQ(fixture.extra_columns.size(), 1u);
  EXPECT_EQ(fixture.extra_columns[0].first, "extra_note");
  EXPECT_EQ(fixture.extra_columns[0].second, (std::vector<double>{1, 2, 3, 4}));
  RunLog log = fixture;
  log.extra_columns.emplace_back("imu_yaw_rate_radps", std::vector<double>{0.1, -0.2, 5e-324, -0.0});
  const std::string p = dir.File("x.csv");
  WriteRunLog(p, log);
  const RunLog back = ReadRunLog(p);
  ASSERT_EQ(back.extra_columns.size(), 2u);
  EXPECT_EQ(back.extra_columns[1].first, "imu_yaw_rate_radps");
  EXPECT_TRUE(SameBits(back.extra_columns[1].second, log.extra_columns[1].second));
  EXPECT_EQ(FormatRunLog(back), test::ReadAll(p));
  RunLog clash = log;
  clash.extra_columns.emplace_back("swing_rad", std::vector<double>{0, 0, 0, 0});
  EXPECT_THROW(FormatRunLog(clash), std::invalid_argument);
  RunLog twice = log;
  twice.extra_columns.push_back(twice.extra_columns[0]);
  EXPECT_THROW(FormatRunLog(twice), std::invalid_argument);
  RunLog short_column = log;
  short_column.extra_columns[0].second.pop_back();
  EXPECT_THROW(FormatRunLog(short_column), std::invalid_argument);
}

}  // namespace
}  // namespace wmrid
