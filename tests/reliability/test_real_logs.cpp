// The first real-log trial, re-run (../shared/real/README.md): the BorealTC Husky A200 logs
// imported with datasets/borealtc/mapping.yaml and identified with the CONCIC-style model (a
// parameter file of the CONCIC III schema with the Husky's documented constants), with the
// shipped config and with the identifiability test loosened (max_relative_std: 1.0, the setting
// that once returned 100000 +- 11600 kg, the domain's bound, with exit 0). The verdict must be
// exit 3, or exit 0 with no estimate on a bound of its domain and none whose sigma exceeds it.
// Skips when ../shared/real is absent: the logs are not part of the project.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/identification/identify.hpp"

namespace wmrid {
namespace {

namespace fs = std::filesystem;
using test::RunWmrid;

constexpr const char* kReal = "../shared/real/borealtc";

// The Husky's constants as ../shared/real/README.md gives them, on the CONCIC III schema: the
// skid-steer's four wheels as two drive wheels at the track, the castors' friction negligible
// (the schema needs them: a short base, zero trail), the side's two wheels as one drive whose
// wheel-side torque constant is 0.044 N m/A x 78.71 x 0.7.
RobotConfig HuskyConcicStyle() {
  RobotConfig c = ReadParams("datasets/concic3/nominal.yaml");
  c.robot = "husky_a200";
  c.description = "test: the Husky A200's documented constants on the CONCIC III schema";
  auto& p = c.physical;
  p.geometry.wheel_radius_m = 0.13;
  p.geometry.half_track_m = 0.275;
  p.geometry.centre_height_m = 0.2;
  p.geometry.castor_base_m = 0.3;
  p.geometry.castor_trail_m = 0.02;  // the description schema needs a trail > 0 (the Husky has no castors)
  p.body.mass_kg = 60;
  p.body.yaw_inertia_kgm2 = 4;
  p.wheel.mass_kg = 2.5;
  p.load.present = false;
  for (DriveParams<double>* d : {&p.left, &p.right}) {
    d->torque_constant_Nm_per_A = 0.044 * 78.71 * 0.7;
    d->gear_ratio = 78.71;
    d->armature_resistance_ohm = 0.46;
    d->noload_forward_A = {1.35, 0, 0};
    d->noload_reverse_A = {-1.35, 0, 0};
  }
  c.control.period_s = 1 / 6.5;
  return c;
}

class RealLogTrial : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::is_directory(kReal)) GTEST_SKIP() << kReal << " is absent: the BorealTC logs are not part of the project";
    dir_ = test::ScratchDir("real_log_trial");
    for (const char* terrain : {"ASPHALT", "FLOORING"}) {
      const auto r = RunWmrid(std::string("import --mapping datasets/borealtc/mapping.yaml --in ") + kReal + "/" + terrain +
                              " --out " + (dir_ / "logs").string());
      ASSERT_EQ(r.status, 0) << r.err;
    }
    WriteParams((dir_ / "husky.yaml").string(), HuskyConcicStyle());
    // No bench calibration exists for the Husky: the overlay restates the documented torque
    // constants (identify needs one).
    const std::vector<std::string> keys = {"robot", "drive.left.torque_constant_Nm_per_A", "drive.right.torque_constant_Nm_per_A"};
    WriteParams((dir_ / "cal.yaml").string(), HuskyConcicStyle(), nullptr, &keys);
  }
  std::string Identify(const std::string& extra) const {
    std::string logs;
    for (const auto& e : fs::directory_iterator(dir_ / "logs"))
      if (e.path().extension() == ".csv") logs += " --log " + e.path().string();
    return "identify --params " + (dir_ / "husky.yaml").string() + " --calibration " + (dir_ / "cal.yaml").string() +
           " --current readback --json" + logs + extra;
  }
  fs::path dir_;
};

void ExpectNoEstimateAtABound(const std::string& what, const test::CliResult& r) {
  SCOPED_TRACE(what);
  std::cout << "[ verdict  ] " << what << ": exit " << r.status << ", "
            << r.err.substr(0, std::min<std::size_t>(r.err.find('\n'), 300)) << "\n";
  if (r.status == 3) {
    EXPECT_NE(r.err.find("no usable result"), std::string::npos) << r.err;
    return;
  }
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const id::IdentifyConfig cfg = id::DefaultConfig();
  const id::ParamTable table(HuskyConcicStyle().physical, cfg.parameters, cfg.distribution);
  for (const char* group : {"parameters", "base"})
    for (const auto& [name, e] : j.at(group).items()) {
      if (!e.at("estimated").get<bool>()) continue;
      const double v = e.at("value").get<double>(), s = e.at("std").get<double>();
      EXPECT_LE(s, std::abs(v)) << name << " = " << v << " +- " << s << " with exit 0";
      for (const auto& en : table.entries()) {
        if (en.name != name) continue;
        for (const double bound : {en.domain.lower, en.domain.upper})
          EXPECT_FALSE(std::isfinite(bound) && std::abs(v - bound) <= 1e-6 * std::max(1.0, std::abs(bound)))
              << name << " = " << v << " is on the bound " << bound << " of its domain with exit 0";
      }
    }
}

TEST_F(RealLogTrial, TheShippedConfigGivesNoEstimateAtABound) {
  ASSERT_FALSE(fs::is_empty(dir_ / "logs"));
  const auto r = RunWmrid(Identify(" --out " + (dir_ / "id.yaml").string()));
  ExpectNoEstimateAtABound("shipped config", r);
  if (r.status != 0) {
    EXPECT_FALSE(fs::exists(dir_ / "id.yaml"));
  }
}

TEST_F(RealLogTrial, TheLoosenedIdentifiabilityTestGivesNoEstimateAtABound) {
  std::ofstream(dir_ / "loose.yaml") << "%YAML:1.0\n---\nidentifiability: { max_relative_std: 1.0, weak_relative_std: 0.03 }\n";
  const auto r = RunWmrid(Identify(" --config " + (dir_ / "loose.yaml").string() + " --out " + (dir_ / "loose_id.yaml").string()));
  ExpectNoEstimateAtABound("max_relative_std 1.0", r);
  if (r.status != 0) {
    EXPECT_FALSE(fs::exists(dir_ / "loose_id.yaml"));
  }
  // Nor with the adequacy gate turned into warnings: the bound check is not the gate's.
  std::ofstream(dir_ / "loose_warn.yaml")
      << "%YAML:1.0\n---\nidentifiability: { max_relative_std: 1.0, weak_relative_std: 0.03 }\nadequacy: { on_failure: warn }\n";
  const auto w = RunWmrid(Identify(" --config " + (dir_ / "loose_warn.yaml").string() + " --out " + (dir_ / "warn_id.yaml").string()));
  ExpectNoEstimateAtABound("max_relative_std 1.0, adequacy warn", w);
}

}  // namespace
}  // namespace wmrid
