// Every identification ends in a verdict (pipeline.hpp): faults in generated logs (runs.hpp, on
// truth.yaml) give exit 2 naming the file and key, exit 3 with the reason, or a named warning in
// the JSON, never a silent estimate. Nothing is written on exit 2 or 3.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_util.hpp"
#include "runs.hpp"
#include "wmrid/datasets/run_log.hpp"

namespace wmrid {
namespace {

namespace fs = std::filesystem;
using test::RunWmrid;
using test::ScratchDir;

class Verdicts : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(ScratchDir("identify_verdicts"));
    const auto r = RunWmrid("calibrate all --dir datasets/concic3/calibration --out " + F("cal.yaml"));
    ASSERT_EQ(r.status, 0) << r.err;
    const RobotConfig truth = test::Truth(), nominal = test::Nominal();
    runs_ = new std::vector<RunLog>{test::MakePresetRun("SL_2", truth, nominal, 401),
                                    test::MakePresetRun("LC_2", truth, nominal, 402), test::MakeSwingRelease(truth, 403)};
    const char* names[3] = {"SL_2.csv", "LC_2.csv", "swing.csv"};
    for (int i = 0; i < 3; ++i) WriteRunLog(F(names[i]), (*runs_)[static_cast<std::size_t>(i)]);
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete runs_;
  }
  static std::string F(const std::string& name) { return (*dir_ / name).string(); }
  static std::string Base() {
    return "identify --params datasets/concic3/nominal.yaml --calibration " + F("cal.yaml") + " --json";
  }
  static std::string Runs() { return " --log " + F("SL_2.csv") + " --log " + F("LC_2.csv") + " --log " + F("swing.csv"); }
  // The three runs with `edit` applied to each, written as NAME_<i>.csv; returns their --log options.
  template <typename Edit>
  static std::string EditedRuns(const std::string& name, Edit edit) {
    std::string args;
    for (std::size_t i = 0; i < runs_->size(); ++i) {
      RunLog log = (*runs_)[i];
      edit(&log);
      const std::string path = F(name + "_" + std::to_string(i) + ".csv");
      WriteRunLog(path, log);
      args += " --log " + path;
    }
    return args;
  }
  static fs::path* dir_;
  static std::vector<RunLog>* runs_;
};
fs::path* Verdicts::dir_ = nullptr;
std::vector<RunLog>* Verdicts::runs_ = nullptr;

std::vector<std::string> WarningKinds(const std::string& json_text) {
  std::vector<std::string> kinds;
  const auto j = nlohmann::json::parse(json_text);
  for (const auto& w : j.at("warnings")) kinds.push_back(w.at("kind").get<std::string>());
  return kinds;
}

std::string WarningOf(const std::string& json_text, const std::string& kind) {
  const auto j = nlohmann::json::parse(json_text);
  for (const auto& w : j.at("warnings"))
    if (w.at("kind") == kind) return w.at("message").get<std::string>();
  return "";
}

TEST_F(Verdicts, CleanRunsGiveAResultWithoutInputOrGateWarnings) {
  const auto r = RunWmrid(Base() + Runs() + " --validate --out " + F("clean.yaml"));
  ASSERT_EQ(r.status, 0) << r.err;
  for (const auto& k : WarningKinds(r.out))
    for (const char* bad : {"readback_disagrees_with_dac", "dac_clamped", "at_bound", "residual_not_white",
                            "poor_validation_fit", "non_finite_evaluations"})
      EXPECT_NE(k, bad) << r.out;
}

TEST_F(Verdicts, TheSameLogTwiceIsBadInput) {
  const auto r = RunWmrid(Base() + Runs() + " --log " + F("LC_2.csv") + " --out " + F("twice.yaml"));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(F("LC_2.csv") + ": the same data as " + F("LC_2.csv")), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(F("twice.yaml")));
}

TEST_F(Verdicts, AHeldOutCopyOfAFittedRunIsBadInput) {
  fs::copy_file(F("LC_2.csv"), F("copy_of_LC_2.csv"), fs::copy_options::overwrite_existing);
  const auto r = RunWmrid(Base() + Runs() + " --hold-out " + F("copy_of_LC_2.csv") + " --out " + F("copy.yaml"));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(F("copy_of_LC_2.csv") + ": the same data as " + F("LC_2.csv")), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(F("copy.yaml")));
}

TEST_F(Verdicts, AMovingSwingWithoutTheLoadFlagIsBadInputNamingTheKey) {
  RunLog log = (*runs_)[2];
  log.load_present = false;
  WriteRunLog(F("swing_no_flag.csv"), log);
  const auto r = RunWmrid(Base() + " --log " + F("SL_2.csv") + " --log " + F("LC_2.csv") + " --log " +
                          F("swing_no_flag.csv") + " --out " + F("noflag.yaml"));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(F("swing_no_flag.csv") + ": key 'load_present'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(F("noflag.yaml")));
}

// Angles logged in degrees: the swing's first moment goes to its bound and the pendulum frequency
// loses its information; either is no usable result.
TEST_F(Verdicts, AnglesInDegreesAreNoResult) {
  const std::string logs = EditedRuns("degrees", [](RunLog* log) {
    for (auto* v : {&log->wheel_left_rad, &log->wheel_right_rad, &log->swing_rad})
      for (double& x : *v) x *= 180 / M_PI;
  });
  const auto r = RunWmrid(Base() + logs + " --out " + F("degrees.yaml"));
  EXPECT_EQ(r.status, 3) << r.err;
  // The first moment is named among the reasons (with the calibration's covariance in sigma the
  // load's mass, whose sigma then exceeds it too, comes first).
  EXPECT_NE(r.err.find("no usable result: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("base.load_first_moment_kgm = "), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(F("degrees.yaml")));
}

TEST_F(Verdicts, AReadbackOffsetIsWarnedWithItsSize) {
  const std::string logs = EditedRuns("offset", [](RunLog* log) {
    for (double& i : log->current_left_A) i += 1.5;
  });
  const auto r = RunWmrid(Base() + logs + " --out " + F("offset.yaml"));
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string w = WarningOf(r.out, "readback_disagrees_with_dac");
  EXPECT_NE(w.find("left drive: the read-back current differs from the calibrated DAC line by 1.5"), std::string::npos)
      << r.out;
  EXPECT_EQ(WarningOf(r.out, "readback_disagrees_with_dac").find("right drive"), std::string::npos);
}

TEST_F(Verdicts, ClampedDacSamplesAreCountedAndTheirRowsDropped) {
  const RobotConfig truth = test::Truth(), nominal = test::Nominal();
  const RunLog mlc = test::MakePresetRun("MLC_1", truth, nominal, 404);
  WriteRunLog(F("MLC_1.csv"), mlc);
  const double range = nominal.sensors.dac_range_V;
  const double lsb = 2 * range / std::ldexp(1.0, static_cast<int>(nominal.sensors.dac_bits));
  int clamped = 0;
  for (std::size_t k = 0; k < mlc.size(); ++k)
    clamped += std::abs(mlc.dac_left_V[k]) >= range - 1.5 * lsb || std::abs(mlc.dac_right_V[k]) >= range - 1.5 * lsb;
  ASSERT_GT(clamped, 0) << "MLC_1 no longer reaches the DAC's clamp under the test controller";
  const auto r = RunWmrid(Base() + Runs() + " --log " + F("MLC_1.csv") + " --out " + F("mlc.yaml"));
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string w = WarningOf(r.out, "dac_clamped");
  const std::string said = "MLC_1: " + std::to_string(clamped) + " of " + std::to_string(mlc.size()) + " samples";
  EXPECT_EQ(w.rfind(said, 0), 0u) << w;
  // The read-back current is measured at the clamp too: the same rows, none dropped.
  const auto rb = RunWmrid(Base() + Runs() + " --log " + F("MLC_1.csv") + " --current readback --out " + F("mlc_rb.yaml"));
  ASSERT_EQ(rb.status, 0) << rb.err;
  EXPECT_EQ(WarningOf(rb.out, "dac_clamped"), "");
  const int rows_dac = nlohmann::json::parse(r.out)["fit"]["MLC_1"]["wheel_rows"].get<int>();
  const int rows_rb = nlohmann::json::parse(rb.out)["fit"]["MLC_1"]["wheel_rows"].get<int>();
  const std::string dropped = "dropped " + std::to_string(rows_rb - rows_dac) + " wheel rows";
  EXPECT_GT(rows_rb, rows_dac);
  EXPECT_NE(w.find(dropped), std::string::npos) << w;
}

TEST_F(Verdicts, AnEstimateWithoutInformationIsNoResult) {
  // The identifiability test switched off: a straight line alone does not determine the yaw inertia.
  std::ofstream(F("loose.yaml")) << "%YAML:1.0\n---\nidentifiability: { max_relative_std: 1.0e6, weak_relative_std: 1.0e6 }\n"
                                    "parameters:\n"
                                    "  - { name: base.effective_mass_kg, status: free }\n"
                                    "  - { name: base.effective_yaw_inertia_kgm2, status: free }\n"
                                    "  - { name: tire.rolling_coefficient, status: free }\n"
                                    "  - { name: tire.speed_coefficient_s_per_m, status: free }\n";
  const auto r = RunWmrid(Base() + " --log " + F("SL_2.csv") + " --config " + F("loose.yaml") + " --out " + F("loose_out.yaml"));
  EXPECT_EQ(r.status, 3) << r.err << r.out;
  EXPECT_NE(r.err.find("base.effective_yaw_inertia_kgm2"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(F("loose_out.yaml")));
}

// The gate's mechanics on clean runs with thresholds they cannot meet: exit 3 naming the gate, or
// with on_failure: warn a result with the named warnings.
TEST_F(Verdicts, TheAdequacyGateRefusesOrWarns) {
  std::ofstream(F("tight.yaml")) << "%YAML:1.0\n---\nadequacy: { max_whitened_rms: 0.5 }\n";
  const auto refused = RunWmrid(Base() + Runs() + " --config " + F("tight.yaml") + " --out " + F("tight_out.yaml"));
  EXPECT_EQ(refused.status, 3) << refused.err;
  EXPECT_NE(refused.err.find("the model does not fit these data (adequacy gate"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("above adequacy.max_whitened_rms 0.5"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(F("tight_out.yaml")));
  std::ofstream(F("tight_warn.yaml"))
      << "%YAML:1.0\n---\nadequacy: { max_whitened_rms: 0.5, min_validation_fit_percent: 99.99, on_failure: warn }\n";
  const auto warned =
      RunWmrid(Base() + Runs() + " --validate --config " + F("tight_warn.yaml") + " --out " + F("warn_out.yaml"));
  ASSERT_EQ(warned.status, 0) << warned.err;
  const auto kinds = WarningKinds(warned.out);
  EXPECT_NE(std::find(kinds.begin(), kinds.end(), "residual_not_white"), kinds.end()) << warned.out;
  EXPECT_NE(std::find(kinds.begin(), kinds.end(), "poor_validation_fit"), kinds.end()) << warned.out;
  EXPECT_NE(warned.err.find("warning (residual_not_white): "), std::string::npos) << warned.err;
}

}  // namespace
}  // namespace wmrid
