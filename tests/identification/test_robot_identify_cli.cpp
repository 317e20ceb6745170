// `wmrid identify --robot D --log L ... --out FILE` end to end: the logs written by
// `wmrid simulate --robot <truth> --commands C` (the excitation of robot_runs.hpp as a command
// table), the identified description written and read back, --hold-out validated, the JSON's
// parameters; the skid steer's logs get exit 3 (its lateral speed is not in its encoders); an
// output that is an input is refused with exit 2.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>

#include "cli_util.hpp"
#include "robot_runs.hpp"

namespace wmrid {
namespace {

namespace fs = std::filesystem;

// The excitation of `seed` as a command table for `wmrid simulate --robot`, then the log.
std::string SimulatedLog(const std::string& robot, std::uint64_t seed, const fs::path& dir) {
  const RobotFile truth = ReadRobotDescription(test::TruthPath(robot));
  const control::SimulateRobotRequest q = test::ExcitationRequest(truth, test::TruthPath(robot), seed);
  const std::string commands = (dir / (robot + "_cmd" + std::to_string(seed) + ".csv")).string();
  std::ofstream f(commands);
  f << "t_s";
  for (const auto& m : truth.model.drive_names) f << ",dac_" << m << "_V";
  f << "\n";
  for (std::size_t k = 0; k < q.t_s.size(); ++k) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.1f", q.t_s[k]);
    f << buf;
    for (const auto& col : q.dac_V) {
      std::snprintf(buf, sizeof buf, ",%.17g", col[k]);
      f << buf;
    }
    f << "\n";
  }
  f.close();
  const std::string log = (dir / (robot + "_seed" + std::to_string(seed) + ".csv")).string();
  const auto r = test::RunWmrid("simulate --robot " + test::TruthPath(robot) + " --commands " + commands + " --log " + log);
  EXPECT_EQ(r.status, 0) << r.err;
  return log;
}

TEST(RobotIdentifyCli, TricycleFromSimulatedLogs) {
  const fs::path dir = test::ScratchDir("robot_identify_tricycle");
  const std::string a = SimulatedLog("tricycle", 1, dir), b = SimulatedLog("tricycle", 2, dir),
                    h = SimulatedLog("tricycle", 3, dir);
  const std::string out = (dir / "identified.yaml").string();
  const auto r = test::RunWmrid("identify --robot datasets/robots/tricycle.yaml --log " + a + " --log " + b +
                                " --hold-out " + h + " --out " + out + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const double mass = j["parameters"]["body.mass_kg"]["value"].get<double>();
  EXPECT_NEAR(mass / (100.0 / 1.2), 1, 0.01);
  EXPECT_GT(j["parameters"]["body.mass_kg"]["std"].get<double>(), 0);
  EXPECT_TRUE(j["fit"][fs::path(h).stem().string()]["validation_fit"].contains("steer_front_rad"));
  const RobotFile back = ReadRobotDescription(out);
  EXPECT_NEAR(back.model.body.mass_kg, mass, 1e-9 * mass);
  // The identified description's header carries the sigma.
  EXPECT_NE(test::Slurp(out).find("body.mass_kg = "), std::string::npos);
  // --out may not be an input.
  const auto same = test::RunWmrid("identify --robot datasets/robots/tricycle.yaml --log " + a + " --out " + a);
  EXPECT_EQ(same.status, 2) << same.err;
}

TEST(RobotIdentifyCli, SkidSteerExitThree) {
  const fs::path dir = test::ScratchDir("robot_identify_skid");
  const std::string a = SimulatedLog("skid_steer_4w", 1, dir);
  const auto r = test::RunWmrid("identify --robot datasets/robots/skid_steer_4w.yaml --log " + a + " --out " +
                                (dir / "identified.yaml").string());
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("u2_lateral_mps"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "identified.yaml"));
}

}  // namespace
}  // namespace wmrid
