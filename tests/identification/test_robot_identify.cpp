// Identification of any described robot from its logs (robot_identify.hpp) on its own synthetic
// runs (robot_runs.hpp: three 30 s runs of the truth description under a seeded excitation),
// started from the shipped nominal description: the bands on two seed sets per robot
// (effective mass 1 %, yaw inertia 3 %, C_f 5 %) and every estimate within 3 of its sigma on these
// fixed seeds, the identified description written and read back. Whether the sigma is right is
// not claimed from two seed sets: bench/bench_robot_identify.cpp's Monte Carlo measures sigma /
// spread and the coverage. The skid steer's logs are refused: its lateral
// speed is not in its encoders. (The sigma's calibration over >= 50 seeds is bench/bench_robot_identify.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "robot_cases.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/robot_description_write.hpp"
#include "wmrid/identification/robot_identify.hpp"

namespace wmrid {
namespace {

using Fixture = test::RobotCase;
Fixture Load(const std::string& robot) { return test::LoadRobotCase(robot); }
id::RobotIdentifyRequest Request(const Fixture& f, std::uint64_t first_seed, int runs) {
  return test::SyntheticRequest(f, first_seed, runs);
}

void CheckBands(const std::string& robot) {
  const Fixture f = Load(robot);
  ASSERT_EQ(f.truth_base.base.size(), f.config.base.base.size());
  for (std::uint64_t first : {1u, 11u}) {
    SCOPED_TRACE("seeds from " + std::to_string(first));
    const id::RobotIdentifyResult r = id::IdentifyRobot(Request(f, first, 3));
    ASSERT_EQ(r.estimates.size(), f.truth_base.base.size());
    for (std::size_t i = 0; i < r.estimates.size(); ++i) {
      const id::RobotEstimate& e = r.estimates[i];
      const double truth = f.TruthOf(i);
      std::printf("%s seeds %d-%d %-36s truth %-11.6g nominal %-11.6g identified %-11.6g std %-10.3g error %+.3f %% (%+.2f sigma)\n",
                  robot.c_str(), static_cast<int>(first), static_cast<int>(first + 2), e.name.c_str(), truth, e.nominal,
                  e.value, e.std, truth != 0 ? 100 * (e.value / truth - 1) : NAN, e.std > 0 ? (e.value - truth) / e.std : NAN);
      if (!e.estimated) continue;
      ASSERT_TRUE(std::isfinite(e.std) && e.std > 0) << e.name;
      EXPECT_LT(std::abs(e.value - truth), 3 * e.std) << e.name;  // these fixed seeds: within 0.9 sigma
      const double band = i == 0 ? 0.01 : i == 1 ? 0.03 : e.name == "tire.rolling_coefficient" ? 0.05 : 1.0;
      EXPECT_LT(std::abs(e.value / truth - 1), band) << e.name;
    }
    EXPECT_EQ(r.estimates[0].name, "body.mass_kg");
    EXPECT_EQ(r.estimates[1].name.find("yaw_inertia_kgm2") != std::string::npos, true);
    for (const auto& run : r.runs) {
      for (const auto& w : run.whiteness) EXPECT_LT(w.whitened_rms, 2.0);
    }
  }
}

TEST(RobotIdentify, TricycleRecoversItsTruth) { CheckBands("tricycle"); }
TEST(RobotIdentify, OmniRecoversItsTruth) { CheckBands("omni"); }

TEST(RobotIdentify, SkidSteerLateralSpeedIsNotInTheEncoders) {
  const Fixture f = Load("skid_steer_4w");
  try {
    id::IdentifyRobot(Request(f, 1, 1));
    FAIL() << "expected NoResult";
  } catch (const id::NoResult& e) {
    EXPECT_NE(std::string(e.what()).find("u2_lateral_mps"), std::string::npos) << e.what();
  }
}

TEST(RobotIdentify, IdentifiedDescriptionReadsBack) {
  const Fixture f = Load("tricycle");
  const id::RobotIdentifyResult r = id::IdentifyRobot(Request(f, 1, 2));
  const std::string path = (std::filesystem::temp_directory_path() / "wmrid_identified_tricycle.yaml").string();
  WriteRobotDescription(path, r.identified, "identified");
  const RobotFile back = ReadRobotDescription(path);
  EXPECT_DOUBLE_EQ(back.model.body.mass_kg, r.identified.model.body.mass_kg);
  EXPECT_DOUBLE_EQ(back.model.body.yaw_inertia_kgm2, r.identified.model.body.yaw_inertia_kgm2);
  EXPECT_DOUBLE_EQ(back.model.units[0].tire.rolling_coefficient, r.identified.model.units[0].tire.rolling_coefficient);
  EXPECT_EQ(back.model.units.size(), f.nominal.model.units.size());
  EXPECT_EQ(back.control.period_s, f.nominal.control.period_s);
  EXPECT_NEAR(back.model.body.mass_kg, r.estimates[0].value, 1e-9);
  std::filesystem::remove(path);
}

TEST(RobotIdentify, HoldOutIsValidated) {
  const Fixture f = Load("tricycle");
  id::RobotIdentifyRequest rq = Request(f, 1, 2);
  rq.hold_out.push_back({"seed9", test::SyntheticRun(f.truth, test::TruthPath("tricycle"), 9)});
  const id::RobotIdentifyResult r = id::IdentifyRobot(rq);
  ASSERT_EQ(r.runs.size(), 3u);
  const id::RobotRunReport& h = r.runs[2];
  EXPECT_FALSE(h.used);
  ASSERT_EQ(h.channels.size(), 2u);  // wheel_front_rad, steer_front_rad
  for (std::size_t c = 0; c < h.channels.size(); ++c) {
    std::printf("hold-out %s fit identified %.3f %% reference %.3f %%\n", h.channels[c].c_str(), h.fit_identified_percent[c],
                h.fit_reference_percent[c]);
    EXPECT_GT(h.fit_identified_percent[c], h.fit_reference_percent[c]) << h.channels[c];
  }
}

TEST(RobotIdentify, LogOfAnotherRobotIsRefused) {
  const Fixture tri = Load("tricycle");
  const Fixture omni = Load("omni");
  id::RobotIdentifyRequest rq = Request(tri, 1, 1);
  rq.runs[0].log = test::SyntheticRun(omni.truth, test::TruthPath("omni"), 1);
  EXPECT_THROW(id::IdentifyRobot(rq), InputError);
}

}  // namespace
}  // namespace wmrid

namespace wmrid {
namespace {

// A --config in --print-config's layout: a parameter held at the description, the settings read.
TEST(RobotIdentify, ConfigHoldsAParameter) {
  const Fixture f = Load("tricycle");
  const std::string path = (std::filesystem::temp_directory_path() / "wmrid_robot_identify_config.yaml").string();
  {
    std::FILE* out = std::fopen(path.c_str(), "w");
    ASSERT_NE(out, nullptr);
    std::fputs("%YAML:1.0\n---\nparameters:\n  - { name: \"tire.speed_coefficient_s_per_m\", status: fixed }\n"
               "difference_span: 2\ndiscretisation_correction: none\n",
               out);
    std::fclose(out);
  }
  id::RobotIdentifyRequest rq = Request(f, 1, 2);
  rq.options = id::ReadRobotIdentifyConfig(path, f.config);
  std::filesystem::remove(path);
  EXPECT_EQ(rq.options.settings.difference_span, 2);
  EXPECT_FALSE(rq.options.settings.discretisation_correction);
  ASSERT_EQ(rq.options.fixed.size(), 1u);
  const id::RobotIdentifyResult r = id::IdentifyRobot(rq);
  for (const auto& e : r.estimates) {
    if (e.name != "tire.speed_coefficient_s_per_m") continue;
    EXPECT_FALSE(e.estimated);
    EXPECT_EQ(e.value, e.nominal);
    EXPECT_EQ(e.discretisation_bias, 0);
  }
  EXPECT_EQ(r.identified.model.units[0].tire.speed_coefficient_s_per_m, f.nominal.model.units[0].tire.speed_coefficient_s_per_m);
}

}  // namespace
}  // namespace wmrid
