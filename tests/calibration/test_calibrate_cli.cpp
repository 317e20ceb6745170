// `wmrid calibrate` end to end (WMRID_BIN): the shipped folder, the calibration file applied as an
// overlay, --json, the generator, and every bad input of the bench formats (exit 2, a message naming the
// place, no output left behind); any described robot's bench data (--robot), and the calibration
// it gives used by `identify --robot --calibration`.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "robot_runs.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/datasets/robot_description.hpp"
#include "wmrid/datasets/robot_log.hpp"

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int status = -1;
  std::string out, err;
};

std::string Bin() {
  const char* b = std::getenv("WMRID_BIN");
  return b ? b : "";
}

std::string Slurp(const std::string& path) {
  std::ifstream f(path);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

CliRun Wmrid(const std::string& args) {
  // One folder per process: ctest -j runs the tests of this file side by side.
  const fs::path dir = fs::path(::testing::TempDir()) / ("wmrid_cli_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string out = (dir / "stdout").string(), err = (dir / "stderr").string();
  const std::string cmd = Bin() + " " + args + " >" + out + " 2>" + err;
  const int rc = std::system(cmd.c_str());
  CliRun r;
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  r.out = Slurp(out);
  r.err = Slurp(err);
  return r;
}

class CalibrateCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (Bin().empty()) GTEST_SKIP() << "WMRID_BIN not set";
    dir_ = fs::path(::testing::TempDir()) /
           ("calibrate_cli_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  std::string Write(const std::string& name, const std::string& text) {
    const std::string p = (dir_ / name).string();
    std::ofstream(p) << text;
    return p;
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(CalibrateCli, AllOnShippedDataWritesAnOverlayThatApplies) {
  const std::string out = Path("cal.yaml"), plots = Path("plots");
  const CliRun r = Wmrid("calibrate all --dir datasets/concic3/calibration --out " + out + " --plot-dir " + plots + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_FALSE(r.out.empty());
  EXPECT_EQ(r.out.front(), '{');
  EXPECT_NE(r.out.find("\"fits\""), std::string::npos);
  EXPECT_NE(r.out.find("\"drive.left.amplifier.gain_A_per_V\""), std::string::npos);
  EXPECT_NE(r.out.find("\"drive.right.noload_current_A.reverse\""), std::string::npos);
  EXPECT_NE(r.out.find("\"drive.left.torque_constant_Nm_per_A\""), std::string::npos);
  EXPECT_NE(r.out.find("\"std_note\""), std::string::npos);
  for (const char* png : {"AMP_A.png", "AMP_B.png", "Set_A_forward.png", "Set_A_reverse.png", "Set_B_forward.png",
                          "Set_B_reverse.png", "Set_A_torque_constant.png", "Set_B_torque_constant.png"}) {
    EXPECT_TRUE(fs::exists(fs::path(plots) / png)) << png;
  }
  wmrid::RobotConfig c = wmrid::ReadParams("datasets/concic3/nominal.yaml");
  wmrid::ParamStd s;
  wmrid::ApplyParamOverlay(out, c, &s);
  EXPECT_NEAR(c.physical.left.amplifier_gain_A_per_V, 1.2675, 0.002 * 1.2675);
  EXPECT_NEAR(c.physical.right.amplifier_offset_A, -0.0584, 0.005);
  const double kt_truth = wmrid::ReadParams("datasets/concic3/truth.yaml").physical.left.torque_constant_Nm_per_A;
  EXPECT_NEAR(c.physical.left.torque_constant_Nm_per_A, kt_truth, 0.01 * kt_truth);
  EXPECT_NEAR(c.physical.right.noload_forward_A[0], 0.5476, 0.03);
  ASSERT_EQ(s.std.count("drive.left.amplifier.gain_A_per_V"), 1u);
  EXPECT_GT(s.std["drive.left.amplifier.gain_A_per_V"][0], 0.0);
  EXPECT_EQ(s.std["drive.right.noload_current_A.forward"].size(), 3u);
}

TEST_F(CalibrateCli, AmpAndNoloadSubcommands) {
  CliRun r = Wmrid("calibrate amp --data datasets/concic3/calibration/AMP_B.csv --out " + Path("amp.json"));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("AMP_B (right drive)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("hysteresis"), std::string::npos);
  EXPECT_TRUE(fs::exists(Path("amp.json")));
  r = Wmrid("calibrate noload --data datasets/concic3/calibration/Set_A_forward.csv --data "
            "datasets/concic3/calibration/Set_A_reverse.csv --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"drive.left.noload_current_A.forward\""), std::string::npos);
  EXPECT_NE(r.out.find("\"friction_power_W\""), std::string::npos);
}

TEST_F(CalibrateCli, GenerateIsReproducible) {
  fs::create_directories(Path("a"));
  const CliRun r = Wmrid("calibrate generate --truth datasets/concic3/truth.yaml --out-dir " + Path("a") + " --seed 1997");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"AMP_A.csv", "AMP_B.csv", "Set_A_forward.csv", "Set_A_reverse.csv", "Set_B_forward.csv",
                        "Set_B_reverse.csv"}) {
    EXPECT_EQ(Slurp(Path(std::string("a/") + f)), Slurp(std::string("datasets/concic3/calibration/") + f)) << f;
  }
}

const char* kAmpHead = "# amplifier: AMP_A\ndac_V,current_A,branch\n";

std::string GoodAmpRows() {
  std::string s;
  for (int v = 0; v <= 8; ++v) s += std::to_string(v) + "," + std::to_string(1.2675 * v - 0.0094) + ",up\n";
  for (int v = 7; v >= -8; --v) s += std::to_string(v) + "," + std::to_string(1.2675 * v - 0.0094 + 0.001) + ",down\n";
  return s;
}

// Exit 2, the message holds `where`, and --out was not created.
void ExpectBadInput(const CliRun& r, const std::string& where, const std::string& out) {
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(where), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out)) << out;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST_F(CalibrateCli, NonNumericCellNamesLineAndColumn) {
  const std::string f = Write("amp.csv", std::string(kAmpHead) + "0,0.0,up\n1,1.2x,up\n2,2.5,up\n3,3.8,up\n");
  ExpectBadInput(Wmrid("calibrate amp --data " + f + " --out " + Path("o.yaml")), f + ":4:3", Path("o.yaml"));
}

TEST_F(CalibrateCli, NanAndInfinityAreRejected) {
  const std::string f = Write("amp.csv", std::string(kAmpHead) + "0,0.0,up\n1,nan,up\n2,2.5,up\n3,3.8,up\n");
  ExpectBadInput(Wmrid("calibrate amp --data " + f + " --out " + Path("o.yaml")), f + ":4:", Path("o.yaml"));
  const std::string g = Write("nl.csv", "# motor_set: Set_A\n# armature_resistance_ohm: 0.602\n# gear_ratio: 9.9\n"
                                        "voltage_V,current_A,wheel_speed_radps\n1,0.7,inf\n");
  ExpectBadInput(Wmrid("calibrate noload --data " + g + " --out " + Path("o.yaml")), g + ":5:", Path("o.yaml"));
}

TEST_F(CalibrateCli, FewerPointsThanCoefficients) {
  const std::string f = Write("nl.csv", "# motor_set: Set_A\n# armature_resistance_ohm: 0.602\n# gear_ratio: 9.9\n"
                                        "voltage_V,current_A,wheel_speed_radps\n0.6,0.7,1\n1.0,0.8,2\n1.4,0.9,3\n");
  ExpectBadInput(Wmrid("calibrate noload --data " + f + " --out " + Path("o.yaml")), "at least 4 points",
                 Path("o.yaml"));
  const std::string g = Write("amp.csv", std::string(kAmpHead) + "1,1.26,up\n2,2.53,up\n");
  ExpectBadInput(Wmrid("calibrate amp --data " + g + " --out " + Path("o.yaml")), g, Path("o.yaml"));
}

TEST_F(CalibrateCli, SingleBranchIsAWarningNotAnError) {
  std::string rows;
  for (int v = -8; v <= 8; ++v) rows += std::to_string(v) + "," + std::to_string(1.2675 * v - 0.0094) + ",up\n";
  const std::string f = Write("amp.csv", std::string(kAmpHead) + rows);
  const CliRun r = Wmrid("calibrate amp --data " + f + " --out " + Path("o.yaml"));
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("hysteresis not tested"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(Path("o.yaml")));
}

TEST_F(CalibrateCli, AllPointsSaturated) {
  const std::string f = Write("amp.csv", std::string(kAmpHead) +
                                             "20,25.00,up\n21,25.00,up\n22,25.01,up\n-20,-25.00,down\n-21,-25.01,down\n"
                                             "-22,-25.00,down\n");
  ExpectBadInput(Wmrid("calibrate amp --data " + f + " --out " + Path("o.yaml")), "clamp", Path("o.yaml"));
}

TEST_F(CalibrateCli, MissingAndDuplicateColumns) {
  const std::string f = Write("amp.csv", "# amplifier: AMP_A\ndac_V,branch\n0,up\n1,up\n2,up\n");
  ExpectBadInput(Wmrid("calibrate amp --data " + f + " --out " + Path("o.yaml")), "current_A", Path("o.yaml"));
  const std::string g = Write("dup.csv", "# amplifier: AMP_A\ndac_V,current_A,dac_V\n0,0,0\n1,1.26,1\n2,2.5,2\n");
  ExpectBadInput(Wmrid("calibrate amp --data " + g + " --out " + Path("o.yaml")), "duplicate column", Path("o.yaml"));
}

TEST_F(CalibrateCli, MissingMetadataKeyIsNamed) {
  const std::string f = Write("nl.csv", "# motor_set: Set_A\n# gear_ratio: 9.9\nvoltage_V,current_A,wheel_speed_radps\n"
                                        "0.6,0.7,1\n1.0,0.8,2\n1.4,0.9,3\n1.8,1.0,4\n");
  ExpectBadInput(Wmrid("calibrate noload --data " + f + " --out " + Path("o.yaml")), "armature_resistance_ohm",
                 Path("o.yaml"));
  const std::string g = Write("amp.csv", "dac_V,current_A\n" + std::string("0,0\n1,1.26\n2,2.53\n"));
  ExpectBadInput(Wmrid("calibrate amp --data " + g + " --out " + Path("o.yaml")), "amplifier", Path("o.yaml"));
}

TEST_F(CalibrateCli, BadBranchWordAndBadOutputFolder) {
  const std::string f = Write("amp.csv", std::string(kAmpHead) + "0,0,up\n1,1.26,sideways\n2,2.53,up\n");
  ExpectBadInput(Wmrid("calibrate amp --data " + f + " --out " + Path("o.yaml")), f + ":4:3", Path("o.yaml"));
  const std::string g = Write("good.csv", std::string(kAmpHead) + GoodAmpRows());
  ExpectBadInput(Wmrid("calibrate amp --data " + g + " --out " + Path("nowhere/o.yaml")), "does not exist",
                 Path("nowhere/o.yaml"));
}

TEST_F(CalibrateCli, ExistingOutputIsLeftAsItWasOnBadInput) {
  const std::string out = Write("o.yaml", "robot: concic3\n");
  const std::string f = Write("amp.csv", std::string(kAmpHead) + "0,0.0,up\n1,x,up\n2,2.5,up\n");
  const CliRun r = Wmrid("calibrate amp --data " + f + " --out " + out);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(Slurp(out), "robot: concic3\n");
}

}  // namespace

namespace {

// `calibrate all` lists every file of the folder it did not use, and refuses to write a
// calibration in which a drive lacks its amplifier line or a no-load curve unless asked to.
TEST_F(CalibrateCli, AllListsUnusedFilesAndRefusesAMissingCurve) {
  const fs::path data = dir_ / "bench";
  fs::create_directories(data);
  for (const char* f : {"AMP_A.csv", "AMP_B.csv", "Set_A_forward.csv", "Set_A_reverse.csv", "Set_B_forward.csv"}) {
    fs::copy_file(fs::path("datasets/concic3/calibration") / f, data / f);
  }
  // Set_B's reverse run saved under a name calibrate all does not recognise.
  fs::copy_file("datasets/concic3/calibration/Set_B_reverse.csv", data / "setB_reverse.csv");
  std::ofstream(data / "notes.txt") << "bench notes\n";
  const std::string out = Path("cal.yaml");
  CliRun r = Wmrid("calibrate all --dir " + data.string() + " --out " + out);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("no calibration data for:\n  drive.right.noload_current_A.reverse\n"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("drive.left."), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--allow-missing"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));

  r = Wmrid("calibrate all --dir " + data.string() + " --out " + out + " --allow-missing --json");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(out));
  EXPECT_NE(r.err.find("not used (it reads AMP_*.csv and Set_*.csv only):"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find((data / "notes.txt").string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find((data / "setB_reverse.csv").string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("wmrid: warning: no calibration data for (--allow-missing):\n  drive.right.noload_current_A.reverse"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.out.find("\"not_used\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"missing\": [\n    \"drive.right.noload_current_A.reverse\""), std::string::npos) << r.out;

  // A reverse run labelled forward is refused by its `# direction:` before it is merged.
  fs::remove(data / "setB_reverse.csv");
  std::string text = Slurp("datasets/concic3/calibration/Set_B_reverse.csv");
  text.replace(text.find("# direction: reverse"), 20, "# direction: forward");
  std::ofstream(data / "Set_B_reverse.csv") << text;
  r = Wmrid("calibrate all --dir " + data.string() + " --out " + Path("cal2.yaml"));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find((data / "Set_B_reverse.csv").string() + ":2: key 'direction': forward, but 20 of 20 wheel speeds are negative"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(Path("cal2.yaml")));
}

}  // namespace

namespace {

// `calibrate generate --robot` and `calibrate all --robot --folder` on the omni's eight motors: the
// files regenerated bit for bit, mapped by their metadata, the calibration a partial description
// with std and covariance; an extra file listed with why, an unknown motor exit 2 naming the file,
// its line and the key, nothing written.
TEST_F(CalibrateCli, AnyRobotGenerateAndCalibrateAll) {
  const std::string truth = "tests/data/robots/omni_truth.yaml";
  for (const char* d : {"bench", "again"}) {
    fs::create_directories(Path(d));
    const CliRun g = Wmrid("calibrate generate --robot " + truth + " --seed 5 --out-dir " + Path(d));
    ASSERT_EQ(g.status, 0) << g.err;
  }
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(Path("bench"))) {
    ++files;
    EXPECT_EQ(Slurp(e.path().string()), Slurp((fs::path(Path("again")) / e.path().filename()).string())) << e.path();
  }
  EXPECT_EQ(files, 24u);
  std::ofstream(Path("bench/notes.txt")) << "bench notes\n";
  const std::string out = Path("cal.yaml");
  CliRun r = Wmrid("calibrate all --robot datasets/robots/omni.yaml --folder " + Path("bench") + " --out " + out + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"drives.right_rear_steer.torque_constant_Nm_per_A\""), std::string::npos);
  EXPECT_NE(r.out.find("\"drives.left_front_drive.amplifier.gain_A_per_V\""), std::string::npos);
  EXPECT_NE(r.err.find("calibrate all: not used:\n  " + Path("bench/notes.txt") + ": not a .csv file"), std::string::npos)
      << r.err;
  const std::string text = Slurp(out);
  EXPECT_EQ(text.rfind("%YAML:1.0\n---\nrobot: \"omni\"\n", 0), 0u) << text.substr(0, 80);
  EXPECT_NE(text.find("\nstd:\n  drives:\n    left_front_drive:\n"), std::string::npos);
  EXPECT_NE(text.find("  - names: [\"drives.right_rear_steer.amplifier.offset_A\", "
                      "\"drives.right_rear_steer.amplifier.gain_A_per_V\"]"),
            std::string::npos);

  // A motor the description does not have.
  std::string set = Slurp(Path("bench/Set_right_front_steer_forward.csv"));
  set.replace(set.find("# drive: right_front_steer"), 26, "# drive: right_middle_steer");
  std::ofstream(Path("bench/Set_right_front_steer_forward.csv")) << set;
  r = Wmrid("calibrate all --robot datasets/robots/omni.yaml --folder " + Path("bench") + " --out " + Path("cal2.yaml"));
  ExpectBadInput(r, Path("bench/Set_right_front_steer_forward.csv") + ":1: key 'drive': 'right_middle_steer' is no motor of robot 'omni'",
                 Path("cal2.yaml"));
}

TEST_F(CalibrateCli, DriveOptionNamesADriveOfTheRobot) {
  const std::string amp = "datasets/concic3/calibration/AMP_A.csv";
  CliRun r = Wmrid("calibrate amp --data " + amp + " --drive middle --out " + Path("o.yaml"));
  ExpectBadInput(r, "drive 'middle' is no drive of robot 'concic3' (left, right)", Path("o.yaml"));
  r = Wmrid("calibrate amp --robot datasets/robots/omni.yaml --data " + amp + " --drive left_rear_steer --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"drives.left_rear_steer.amplifier.gain_A_per_V\""), std::string::npos);
  // Without --drive, CONCIC III's AMP_A names no motor of the omni.
  r = Wmrid("calibrate amp --robot datasets/robots/omni.yaml --data " + amp + " --out " + Path("o.yaml"));
  ExpectBadInput(r, amp + ": key 'drive': no '# drive:' metadata", Path("o.yaml"));
}

}  // namespace

namespace {

// The omni described with torque constants 10 % high, identified from two synthetic runs of its
// truth (robot_runs.hpp) without and with the calibration of its generated bench data: the
// effective mass is off by about 10 % without, within 1 % with. A calibration of another robot,
// or naming a motor the robot lacks, is exit 2 naming the key.
TEST_F(CalibrateCli, IdentifyRobotWithItsCalibration) {
  const std::string truth_path = "tests/data/robots/omni_truth.yaml";
  const wmrid::RobotFile truth = wmrid::ReadRobotDescription(truth_path);
  wmrid::RobotFile wrong = wmrid::ReadRobotDescription("datasets/robots/omni.yaml");
  for (auto& d : wrong.model.drives) d.torque_constant_Nm_per_A *= 1.1;
  const std::string robot = Path("omni_wrong_kt.yaml");
  wmrid::WriteRobotDescription(robot, wrong);
  std::string logs;
  for (std::uint64_t seed : {1u, 2u}) {
    const std::string log = Path("omni_seed" + std::to_string(seed) + ".csv");
    wmrid::WriteRobotLog(log, wmrid::test::SyntheticRun(truth, truth_path, seed));
    logs += " --log " + log;
  }
  fs::create_directories(Path("bench"));
  ASSERT_EQ(Wmrid("calibrate generate --robot " + truth_path + " --seed 5 --out-dir " + Path("bench")).status, 0);
  const std::string cal = Path("cal.yaml");
  CliRun r = Wmrid("calibrate all --robot " + robot + " --folder " + Path("bench") + " --out " + cal);
  ASSERT_EQ(r.status, 0) << r.err;
  double std_calibration = -1;
  const auto mass = [&](const std::string& extra) {
    const CliRun id = Wmrid("identify --robot " + robot + logs + extra + " --out " + Path("identified.yaml") + " --json");
    EXPECT_EQ(id.status, 0) << id.err;
    const auto j = nlohmann::json::parse(id.out);
    std_calibration = j["parameters"]["body.mass_kg"]["std_calibration"].get<double>();
    return j["parameters"]["body.mass_kg"]["value"].get<double>();
  };
  const double truth_mass = truth.model.body.mass_kg;  // massless units: the effective mass is the body's
  const double without = mass(""), with = mass(" --calibration " + cal);
  std::printf("identify --robot omni (K_t x 1.1) body.mass_kg: %.4f without, %.4f with --calibration (truth %.4f)\n",
              without, with, truth_mass);
  EXPECT_GT(std::abs(without / truth_mass - 1), 0.05);
  EXPECT_LT(std::abs(with / truth_mass - 1), 0.01);
  EXPECT_GT(std_calibration, 0) << "the calibration's covariance is in sigma";

  std::ofstream(Path("other.yaml")) << "robot: tricycle\ndrives:\n  front_drive:\n    torque_constant_Nm_per_A: 0.1\n";
  r = Wmrid("identify --robot " + robot + logs + " --calibration " + Path("other.yaml") + " --out " + Path("o.yaml"));
  ExpectBadInput(r, Path("other.yaml") + ": key 'robot': is 'tricycle' but the description is of 'omni'", Path("o.yaml"));
  std::ofstream(Path("other.yaml")) << "robot: omni\ndrives:\n  front_drive:\n    torque_constant_Nm_per_A: 0.1\n";
  r = Wmrid("identify --robot " + robot + logs + " --calibration " + Path("other.yaml") + " --out " + Path("o.yaml"));
  ExpectBadInput(r, "key 'drives.front_drive': no motor of robot 'omni'", Path("o.yaml"));
}

}  // namespace
