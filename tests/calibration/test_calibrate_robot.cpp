// Bench calibration of any described robot (drives.hpp, calibrate.hpp's ReadBenchFolder with a
// description, bench_generator.hpp's GenerateBench of a description): the omni's eight motors
// from their generated bench files recover the truth within their sigma, the files are mapped by
// their `# drive:` metadata (an unknown motor fails naming the file and key, an extra file is
// listed as not used with why, a missing curve is refused), the written calibration overlays the
// description (id::ApplyCalibration) with its covariance, and an identification of the omni whose
// description has wrong torque constants recovers the truth once the calibration is put on it.
// CONCIC III's folder through its description gives the same fits as through its file names.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "robot_cases.hpp"
#include "wmrid/calibration/bench_generator.hpp"
#include "wmrid/calibration/calibrate.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/identification/calibration_covariance.hpp"
#include "wmrid/identification/robot_identify.hpp"

namespace wmrid {
namespace {

namespace fs = std::filesystem;
namespace cal = calibration;

constexpr std::uint64_t kSeed = 11;
const char* const kOmniTruth = "tests/data/robots/omni_truth.yaml";

fs::path Scratch(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("calibrate_robot_" + std::to_string(getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string Slurp(const fs::path& p) {
  std::ifstream f(p);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// The omni's truth with constants of its own per motor, so that a file mapped to another motor
// cannot pass for it.
RobotFile DistinctTruth() {
  RobotFile t = ReadRobotDescription(kOmniTruth);
  for (std::size_t m = 0; m < t.model.drives.size(); ++m) {
    DriveParams<double>& d = t.model.drives[m];
    const double k = static_cast<double>(m);
    d.amplifier_gain_A_per_V *= 1 + 0.01 * (k + 1);
    d.amplifier_offset_A += 0.01 * (k - 3.5);
    d.torque_constant_Nm_per_A *= 1 + 0.02 * (k + 1);
    d.noload_forward_A[0] *= 1 + 0.03 * (k + 1);
    d.noload_reverse_A[0] *= 1 + 0.03 * (k + 1);
  }
  return t;
}

// A folder of the truth's generated bench files.
fs::path BenchFolder(const RobotFile& truth, const std::string& name) {
  const fs::path dir = Scratch(name);
  cal::WriteBench(cal::GenerateBench(truth, kOmniTruth, kSeed), dir.string(), {});
  return dir;
}

void Replace(const fs::path& file, const std::string& from, const std::string& to) {
  std::string text = Slurp(file);
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << file << ": " << from;
  text.replace(at, from.size(), to);
  std::ofstream(file) << text;
}

TEST(CalibrateRobot, OmniEightMotorsRecoverTheTruthWithinSigma) {
  const RobotFile truth = DistinctTruth();
  const fs::path dir = BenchFolder(truth, "omni");
  const cal::CalibrateResult r = cal::Calibrate(cal::ReadBenchFolder(dir.string(), cal::DescriptionDrives(truth)));
  EXPECT_TRUE(r.missing.empty());
  EXPECT_TRUE(r.not_used.empty());
  ASSERT_EQ(r.amplifiers.size(), 8u);
  ASSERT_EQ(r.noload.size(), 8u);
  double worst = 0;
  for (std::size_t m = 0; m < truth.model.drives.size(); ++m) {
    const std::string& name = truth.model.drive_names[m];
    const DriveParams<double>& t = truth.model.drives[m];
    const DriveParams<double>* c = r.output.Drive(name);
    ASSERT_NE(c, nullptr) << name;
    const auto check = [&](const std::string& key, std::size_t element, double value, double truth_value) {
      const auto it = r.output.std.std.find("drives." + name + "." + key);
      ASSERT_NE(it, r.output.std.std.end()) << name << " " << key;
      const double sigma = it->second.at(element);
      ASSERT_GT(sigma, 0) << name << " " << key;
      const double z = (value - truth_value) / sigma;
      worst = std::max(worst, std::abs(z));
      EXPECT_LT(std::abs(z), 3.0) << name << " " << key << "[" << element << "]: " << value << " vs truth " << truth_value
                                  << " (sigma " << sigma << ")";
    };
    check("amplifier.gain_A_per_V", 0, c->amplifier_gain_A_per_V, t.amplifier_gain_A_per_V);
    check("amplifier.offset_A", 0, c->amplifier_offset_A, t.amplifier_offset_A);
    check("torque_constant_Nm_per_A", 0, c->torque_constant_Nm_per_A, t.torque_constant_Nm_per_A);
    for (std::size_t k = 0; k < 3; ++k) {
      check("noload_current_A.forward", k, c->noload_forward_A[k], t.noload_forward_A[k]);
      check("noload_current_A.reverse", k, c->noload_reverse_A[k], t.noload_reverse_A[k]);
    }
    // The sweep reaches past the clamp: the peak current is calibrated too.
    EXPECT_NEAR(c->peak_current_A, t.peak_current_A, 0.02) << name;
  }
  std::printf("omni, 8 motors, seed %d: largest |error| / sigma over gains, offsets, K_t, no-load coefficients %.2f\n",
              static_cast<int>(kSeed), worst);
}

TEST(CalibrateRobot, WrittenCalibrationOverlaysTheDescriptionWithItsCovariance) {
  const RobotFile truth = DistinctTruth();
  const cal::CalibrateResult r =
      cal::Calibrate(cal::ReadBenchFolder(BenchFolder(truth, "overlay").string(), cal::DescriptionDrives(truth)));
  const fs::path dir = Scratch("overlay_out");
  for (const char* ext : {"yaml", "json"}) {
    const std::string path = (dir / (std::string("cal.") + ext)).string();
    cal::WriteCalibration(path, r);
    const std::string text = Slurp(path);
    EXPECT_NE(text.find("\"drives.right_rear_steer.amplifier.offset_A\""), std::string::npos) << ext;
    EXPECT_EQ(text.find("\"drive."), std::string::npos) << ext << ": CONCIC III's names in a description's calibration";
    RobotFile nominal = ReadRobotDescription("datasets/robots/omni.yaml");
    const double gear = nominal.model.drives[3].gear_ratio;
    id::ApplyCalibration(path, nominal);
    for (std::size_t m = 0; m < nominal.model.drives.size(); ++m) {
      const auto& got = nominal.model.drives[m];
      const auto* want = r.output.Drive(nominal.model.drive_names[m]);
      EXPECT_EQ(got.amplifier_gain_A_per_V, want->amplifier_gain_A_per_V) << ext;
      EXPECT_EQ(got.torque_constant_Nm_per_A, want->torque_constant_Nm_per_A) << ext;
      EXPECT_EQ(got.noload_reverse_A[2], want->noload_reverse_A[2]) << ext;
    }
    EXPECT_EQ(nominal.model.drives[3].gear_ratio, gear) << "a key the calibration does not hold stays";
    const id::CalibrationCovariance c = id::ReadCalibrationCovariance(path, nominal.model);
    ASSERT_EQ(c.names.size(), 8u * 9u) << ext;  // amplifier offset and gain, 3 + 3 no-load, K_t per motor
    const auto at = std::find(c.names.begin(), c.names.end(), "drives.left_rear_steer.torque_constant_Nm_per_A");
    ASSERT_NE(at, c.names.end());
    const auto k = at - c.names.begin();
    EXPECT_DOUBLE_EQ(std::sqrt(c.covariance(k, k)),
                     r.output.std.std.at("drives.left_rear_steer.torque_constant_Nm_per_A")[0]);
    // CONCIC III's covariance reader does not know the omni's motors.
    EXPECT_THROW(id::ReadCalibrationCovariance(path), InputError);
  }
}

TEST(CalibrateRobot, ApplyCalibrationRefusesAnotherRobotOrMotor) {
  const fs::path dir = Scratch("apply_bad");
  RobotFile omni = ReadRobotDescription("datasets/robots/omni.yaml");
  const auto expect = [&](const std::string& text, const std::string& key) {
    const std::string path = (dir / "cal.yaml").string();
    std::ofstream(path) << text;
    try {
      id::ApplyCalibration(path, omni);
      ADD_FAILURE() << "accepted:\n" << text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file, path);
      EXPECT_EQ(e.key, key) << e.what();
    }
  };
  expect("robot: tricycle\ndrives:\n  front_drive:\n    torque_constant_Nm_per_A: 0.1\n", "robot");
  expect("robot: omni\ndrives:\n  middle_drive:\n    torque_constant_Nm_per_A: 0.1\n", "drives.middle_drive");
  expect("robot: omni\ndrives:\n  left_front_drive:\n    torque_constant_Nm_per_A: -0.1\n",
         "drives.left_front_drive.torque_constant_Nm_per_A");
  expect("robot: omni\ndrives:\n  left_front_drive:\n    amplifier:\n      gain_V: 1.0\n",
         "drives.left_front_drive.amplifier.gain_V");
  expect("robot: omni\nbody:\n  mass_kg: 100.0\n", "body");
  expect("robot: omni\nstd:\n  drives:\n    left_rear:\n      torque_constant_Nm_per_A: 0.1\n", "std.drives.left_rear");
}

TEST(CalibrateRobot, UnknownDriveNameFailsNamingFileAndKey) {
  const fs::path dir = BenchFolder(ReadRobotDescription(kOmniTruth), "unknown");
  const fs::path file = dir / "Set_left_rear_drive_reverse.csv";
  Replace(file, "# drive: left_rear_drive\n", "# drive: left_middle_drive\n");
  try {
    cal::ReadBenchFolder(dir.string(), cal::DescriptionDrives(ReadRobotDescription("datasets/robots/omni.yaml")));
    ADD_FAILURE() << "an unknown motor was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file, file.string());
    EXPECT_EQ(e.key, "drive");
    EXPECT_EQ(e.line, 1);
    EXPECT_NE(e.message.find("'left_middle_drive' is no motor of robot 'omni'"), std::string::npos) << e.message;
  }
}

TEST(CalibrateRobot, ExtraFilesAreListedAsNotUsedWithWhy) {
  const RobotFile truth = ReadRobotDescription(kOmniTruth);
  const fs::path dir = BenchFolder(truth, "extra");
  std::ofstream(dir / "notes.txt") << "bench notes\n";
  std::ofstream(dir / "table.csv") << "a,b\n1,2\n";
  // A CONCIC III amplifier file: AMP_A is the left drive, which the omni does not have.
  fs::copy_file("datasets/concic3/calibration/AMP_A.csv", dir / "AMP_A.csv");
  const cal::CalibrateRequest q = cal::ReadBenchFolder(dir.string(), cal::DescriptionDrives(truth));
  ASSERT_EQ(q.not_used.size(), 3u);
  ASSERT_EQ(q.not_used_why.size(), 3u);
  EXPECT_EQ(q.not_used[0], (dir / "AMP_A.csv").string());
  EXPECT_NE(q.not_used_why[0].find("amplifier 'AMP_A' names no drive of robot 'omni'"), std::string::npos)
      << q.not_used_why[0];
  EXPECT_EQ(q.not_used[1], (dir / "notes.txt").string());
  EXPECT_EQ(q.not_used_why[1], "not a .csv file");
  EXPECT_EQ(q.not_used[2], (dir / "table.csv").string());
  EXPECT_NE(q.not_used_why[2].find("no bench metadata"), std::string::npos);
  const cal::CalibrateResult r = cal::Calibrate(q);
  EXPECT_TRUE(r.missing.empty());
  const std::string text = cal::NotUsedText(r);
  EXPECT_NE(text.find((dir / "notes.txt").string() + ": not a .csv file"), std::string::npos) << text;
  const Json j = cal::ToJson(r);
  EXPECT_EQ(j["not_used_why"][(dir / "table.csv").string()], q.not_used_why[2]);
}

TEST(CalibrateRobot, MissingCurveIsRefusedUnlessAllowed) {
  const fs::path dir = BenchFolder(ReadRobotDescription(kOmniTruth), "missing");
  fs::remove(dir / "Set_right_rear_steer_reverse.csv");
  fs::remove(dir / "AMP_left_front_steer.csv");
  cal::CalibrateRequest q =
      cal::ReadBenchFolder(dir.string(), cal::DescriptionDrives(ReadRobotDescription("datasets/robots/omni.yaml")));
  try {
    cal::Calibrate(q);
    ADD_FAILURE() << "a missing curve was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("drives.left_front_steer.amplifier (no amplifier file for it)"), std::string::npos) << m;
    EXPECT_NE(m.find("drives.right_rear_steer.noload_current_A.reverse"), std::string::npos) << m;
  }
  q.allow_missing = true;
  const cal::CalibrateResult r = cal::Calibrate(q);
  EXPECT_EQ(r.missing.size(), 2u);
  const std::string path = (dir / "cal.yaml").string();
  cal::WriteCalibration(path, r);
  RobotFile omni = ReadRobotDescription("datasets/robots/omni.yaml");
  const double gain = omni.model.drives[1].amplifier_gain_A_per_V;
  id::ApplyCalibration(path, omni);
  EXPECT_EQ(omni.model.drives[1].amplifier_gain_A_per_V, gain) << "the missing amplifier keeps the description's line";
}

TEST(CalibrateRobot, GeneratedBenchIsBitForBitAndLabelled) {
  const RobotFile truth = ReadRobotDescription(kOmniTruth);
  const auto a = cal::GenerateBench(truth, kOmniTruth, kSeed), b = cal::GenerateBench(truth, kOmniTruth, kSeed);
  ASSERT_EQ(a.size(), 24u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].name, b[i].name);
    EXPECT_EQ(a[i].content, b[i].content) << a[i].name;
    EXPECT_NE(a[i].content.find("SYNTHETIC"), std::string::npos) << a[i].name;
    EXPECT_NE(a[i].content.find("'wmrid calibrate generate --robot " + std::string(kOmniTruth) + " --seed 11'"),
              std::string::npos)
        << a[i].name;
  }
  EXPECT_EQ(a[3].name, "AMP_left_front_steer.csv");
  EXPECT_EQ(a[3].content.rfind("# drive: left_front_steer\n", 0), 0u);
  EXPECT_NE(cal::GenerateBench(truth, kOmniTruth, kSeed + 1)[3].content, a[3].content);
}

// Through its description CONCIC III's shipped folder gives the fits of its file names' path, named
// in the description schema; the file-name path keeps the parameter set's names.
TEST(CalibrateRobot, Concic3ThroughItsDescriptionGivesTheSameFits) {
  const std::string folder = "datasets/concic3/calibration";
  const cal::CalibrateResult by_name = cal::Calibrate(cal::ReadBenchFolder(folder));
  const cal::CalibrateResult by_meta = cal::Calibrate(
      cal::ReadBenchFolder(folder, cal::DescriptionDrives(ReadRobotDescription("datasets/concic3/nominal.yaml"))));
  ASSERT_EQ(by_name.output.keys.size(), by_meta.output.keys.size());
  for (std::size_t k = 0; k < by_name.output.keys.size(); ++k) {
    EXPECT_EQ("drives." + by_name.output.keys[k].substr(std::string("drive.").size()), by_meta.output.keys[k]);
  }
  for (const char* d : {"left", "right"}) {
    EXPECT_EQ(by_name.output.Drive(d)->amplifier_offset_A, by_meta.output.Drive(d)->amplifier_offset_A);
    EXPECT_EQ(by_name.output.Drive(d)->noload_forward_A[1], by_meta.output.Drive(d)->noload_forward_A[1]);
    EXPECT_EQ(by_name.output.Drive(d)->torque_constant_Nm_per_A, by_meta.output.Drive(d)->torque_constant_Nm_per_A);
  }
  ASSERT_EQ(by_meta.not_used.size(), 1u);
  EXPECT_EQ(by_meta.not_used_why[0], "not a .csv file");  // README.md
  EXPECT_TRUE(by_name.not_used_why.empty());
}

// A `# drive:` that contradicts CONCIC III's amplifier name is refused, naming the key.
TEST(CalibrateRobot, DriveContradictingTheAmplifierNameIsRefused) {
  const fs::path dir = Scratch("contradiction");
  const std::string path = (dir / "AMP_A.csv").string();
  std::ofstream(path) << "# drive: right\n" << Slurp("datasets/concic3/calibration/AMP_A.csv");
  try {
    cal::AmplifierDrive(cal::ReadAmplifierData(path), cal::Concic3Drives());
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key, "drive");
    EXPECT_NE(e.message.find("contradicts amplifier AMP_A (the left drive)"), std::string::npos) << e.message;
  }
}

// The omni described with torque constants 10 % high: identified from its runs as it is, the mass
// comes out high; with the calibration from its bench data put on it (what `identify --robot
// --calibration` does), within the 1 % and 3 sigma of the truth.
TEST(CalibrateRobot, IdentificationUsesTheCalibratedDrives) {
  test::RobotCase c = test::LoadRobotCase("omni");
  for (auto& d : c.nominal.model.drives) d.torque_constant_Nm_per_A *= 1.1;
  id::RobotIdentifyRequest rq = test::SyntheticRequest(c, 1, 2);
  const id::RobotIdentifyResult wrong = id::IdentifyRobot(rq);
  const double mass = c.TruthOf(0);
  ASSERT_EQ(wrong.estimates[0].name, "body.mass_kg");
  const double bias = wrong.estimates[0].value / mass - 1;
  EXPECT_GT(std::abs(bias), 0.05) << "wrong torque constants should bias the mass";

  const cal::CalibrateResult bench =
      cal::Calibrate(cal::ReadBenchFolder(BenchFolder(c.truth, "identify").string(), cal::DescriptionDrives(c.truth)));
  const std::string path = (Scratch("identify_out") / "cal.yaml").string();
  cal::WriteCalibration(path, bench);
  rq.calibration = id::ApplyCalibration(path, rq.robot);
  ASSERT_EQ(rq.calibration.names.size(), 8u * 9u);
  const id::RobotIdentifyResult r = id::IdentifyRobot(rq);
  const id::RobotEstimate& e = r.estimates[0];
  std::printf("omni body.mass_kg: truth %.4f, with K_t x 1.1 %.4f (%+.2f %%), calibrated %.4f +- %.4f (fit %.4f, "
              "calibration %.4f; %+.3f %%), %.2f s\n",
              mass, wrong.estimates[0].value, 100 * bias, e.value, e.std, e.std_fit, e.std_calibration,
              100 * (e.value / mass - 1), r.time_s);
  EXPECT_LT(std::abs(e.value / mass - 1), 0.01);
  EXPECT_LT(std::abs(e.value - mass), 3 * e.std);
  // The calibration's covariance is in sigma: the torque constants are known to about 0.1 %, and
  // they scale the mass one for one.
  for (const id::RobotEstimate& x : r.estimates) {
    EXPECT_GT(x.std_calibration, 0) << x.name;
    EXPECT_NEAR(x.std * x.std, x.std_fit * x.std_fit + x.std_calibration * x.std_calibration, 1e-12 * x.std * x.std);
  }
  EXPECT_GT(e.std_calibration, 1e-4 * mass);
  EXPECT_LT(e.std_calibration, 3e-3 * mass);
}

}  // namespace
}  // namespace wmrid
