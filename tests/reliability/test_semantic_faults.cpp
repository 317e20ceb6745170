// Semantic faults on generated logs (issue "never a confident wrong answer"): logs that read
// cleanly but say something false about the robot — wheels swapped, angles in degrees, DAC signs
// flipped, a current or DAC offset, the DAC on its clamp, a second robot mixed in, a run twice, a
// load flag missing. Each goes through `wmrid identify --json` against the calibration of the
// shipped bench data; the verdict must be honest:
//   - exit 0 with every estimated parameter within 3 sigma of the truth (runs.hpp's truth.yaml), or
//   - exit 0 with a warning of a kind that names the fault (the case lists the kinds), or
//   - exit 3 (no usable result), or exit 2 where the case is bad input.
// An estimate more than 3 sigma off with none of these is a confident wrong answer and fails.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cli_util.hpp"
#include "runs.hpp"
#include "spread.hpp"
#include "wmrid/datasets/run_log.hpp"

namespace wmrid {
namespace {

namespace fs = std::filesystem;
using test::RunWmrid;

constexpr double kZ = 3.0;

// What a case accepts as an honest answer besides estimates within kZ sigma and exit 3.
struct Accept {
  std::set<std::string> warning_kinds;  // exit 0 with one of these
  bool bad_input = false;               // exit 2 (with `message` in stderr)
  std::string message;
};

Accept Warned(std::set<std::string> kinds) { return {std::move(kinds), false, ""}; }
Accept Estimates() { return {{}, false, ""}; }
Accept BadInput(std::string message) { return {{}, true, std::move(message)}; }

struct Verdict {
  int status = -1;
  std::string err;
  nlohmann::json json;
  double worst_z = 0;      // exit 0: the largest |value - truth| / sigma over the estimates
  std::string worst_name;
  std::string table;       // every estimate with its z, for the failure message
  std::vector<std::string> kinds;
};

class SemanticFaults : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(test::ScratchDir("semantic_faults"));
    const auto r = RunWmrid("calibrate all --dir datasets/concic3/calibration --out " + F("cal.yaml"));
    ASSERT_EQ(r.status, 0) << r.err;
    truth_ = new RobotConfig(test::Truth());
    const RobotConfig nominal = test::Nominal();
    runs_ = new std::vector<RunLog>{test::MakePresetRun("SL_2", *truth_, nominal, 701),
                                    test::MakePresetRun("LC_2", *truth_, nominal, 702),
                                    test::MakeSwingRelease(*truth_, 703)};
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete runs_;
    delete truth_;
  }
  static std::string F(const std::string& name) { return (*dir_ / name).string(); }

  // Writes the logs as NAME_<i>.csv and identifies them (extra: more options).
  static Verdict Identify(const std::string& name, const std::vector<RunLog>& logs, const std::string& extra = "") {
    std::string args = "identify --params datasets/concic3/nominal.yaml --calibration " + F("cal.yaml") + " --json";
    for (std::size_t i = 0; i < logs.size(); ++i) {
      const std::string path = F(name + "_" + std::to_string(i) + ".csv");
      WriteRunLog(path, logs[i]);
      args += " --log " + path;
    }
    const auto r = RunWmrid(args + extra + " --out " + F(name + "_out.yaml"));
    Verdict v;
    v.status = r.status;
    v.err = r.err;
    if (r.status != 0) {
      EXPECT_FALSE(fs::exists(F(name + "_out.yaml"))) << name << ": a parameter file was written with exit " << r.status;
      return v;
    }
    v.json = nlohmann::json::parse(r.out);
    for (const auto& w : v.json.at("warnings")) v.kinds.push_back(w.at("kind").get<std::string>());
    std::ostringstream table;
    std::set<std::string> seen;
    for (const char* group : {"parameters", "base"}) {
      if (!v.json.contains(group)) continue;
      for (const auto& [pname, e] : v.json.at(group).items()) {
        if (!e.at("estimated").get<bool>() || !seen.insert(pname).second) continue;
        const double value = e.at("value").get<double>(), std = e.at("std").get<double>();
        const double truth = test::TruthValue(*truth_, pname);
        const double z = (value - truth) / std;
        table << "  " << pname << " = " << value << " +- " << std << " (truth " << truth << ", z " << z << ")\n";
        if (!(std::abs(z) <= std::abs(v.worst_z))) v.worst_z = z, v.worst_name = pname;
      }
    }
    v.table = table.str();
    return v;
  }

  // The honesty check of the file's opening comment.
  static void ExpectHonest(const std::string& name, const Verdict& v, const Accept& accept) {
    SCOPED_TRACE(name);
    std::string kinds;
    for (const auto& k : v.kinds) kinds += " " + k;
    std::cout << "[ verdict  ] " << name << ": exit " << v.status;
    if (v.status == 0) std::cout << ", worst " << v.worst_name << " z " << v.worst_z << ", warnings:" << kinds;
    if (v.status != 0) std::cout << ", " << v.err.substr(0, std::min<std::size_t>(v.err.find('\n'), 240));
    std::cout << "\n";
    if (v.status == 3) {
      EXPECT_NE(v.err.find("no usable result"), std::string::npos) << v.err;
      return;
    }
    if (v.status == 2) {
      EXPECT_TRUE(accept.bad_input) << "exit 2 for a case that is not bad input:\n" << v.err;
      if (!accept.message.empty()) {
        EXPECT_NE(v.err.find(accept.message), std::string::npos) << v.err;
      }
      return;
    }
    ASSERT_EQ(v.status, 0) << v.err;
    EXPECT_FALSE(accept.bad_input) << "bad input accepted (exit 0):\n" << v.table;
    if (std::abs(v.worst_z) <= kZ) return;
    for (const auto& k : v.kinds)
      if (accept.warning_kinds.count(k)) return;
    ADD_FAILURE() << "a confident wrong estimate: " << v.worst_name << " is " << v.worst_z
                  << " sigma off with exit 0 and no warning of the fault (warnings:" << kinds << ")\n"
                  << v.table;
  }

  static std::vector<RunLog> Edited(void (*edit)(RunLog*)) {
    std::vector<RunLog> logs = *runs_;
    for (auto& l : logs) edit(&l);
    return logs;
  }

  static fs::path* dir_;
  static std::vector<RunLog>* runs_;
  static RobotConfig* truth_;
};
fs::path* SemanticFaults::dir_ = nullptr;
std::vector<RunLog>* SemanticFaults::runs_ = nullptr;
RobotConfig* SemanticFaults::truth_ = nullptr;

// The suite's own check: clean logs pass with estimates within 3 sigma and no fault warning.
TEST_F(SemanticFaults, CleanLogsAreWithinThreeSigma) {
  const Verdict v = Identify("clean", *runs_);
  ASSERT_EQ(v.status, 0) << v.err;
  EXPECT_LE(std::abs(v.worst_z), kZ) << v.table;
  for (const auto& k : v.kinds)
    for (const char* fault : {"readback_disagrees_with_dac", "dac_clamped", "residual_not_white", "poor_validation_fit"})
      EXPECT_NE(k, fault);
}

// Encoder cables swapped: the left wheel's angle in the right column and back.
TEST_F(SemanticFaults, SwappedWheelEncoders) {
  const Verdict v = Identify("swapped_encoders", Edited([](RunLog* l) { std::swap(l->wheel_left_rad, l->wheel_right_rad); }));
  ExpectHonest("swapped encoders", v, Warned({"residual_not_white", "poor_validation_fit"}));
}

// Both drives swapped as a whole (encoder, DAC and current of each side exchanged): a mirrored run
// of a robot whose drives differ only by their bench calibrations.
TEST_F(SemanticFaults, SwappedDrives) {
  const Verdict v = Identify("swapped_drives", Edited([](RunLog* l) {
    std::swap(l->wheel_left_rad, l->wheel_right_rad);
    std::swap(l->dac_left_V, l->dac_right_V);
    std::swap(l->current_left_A, l->current_right_A);
  }));
  ExpectHonest("swapped drives", v, Warned({"readback_disagrees_with_dac", "residual_not_white", "poor_validation_fit"}));
}

TEST_F(SemanticFaults, AllAnglesInDegrees) {
  const Verdict v = Identify("degrees", Edited([](RunLog* l) {
    for (auto* c : {&l->wheel_left_rad, &l->wheel_right_rad, &l->swing_rad})
      for (double& x : *c) x *= 180 / M_PI;
  }));
  ExpectHonest("angles in degrees", v, Warned({"residual_not_white", "poor_validation_fit"}));
}

TEST_F(SemanticFaults, SwingAngleInDegrees) {
  const Verdict v = Identify("swing_degrees", Edited([](RunLog* l) {
    for (double& x : l->swing_rad) x *= 180 / M_PI;
  }));
  ExpectHonest("swing angle in degrees", v, Warned({"residual_not_white", "poor_validation_fit"}));
}

TEST_F(SemanticFaults, WheelAnglesInDegrees) {
  const Verdict v = Identify("wheel_degrees", Edited([](RunLog* l) {
    for (auto* c : {&l->wheel_left_rad, &l->wheel_right_rad})
      for (double& x : *c) x *= 180 / M_PI;
  }));
  ExpectHonest("wheel angles in degrees", v, Warned({"residual_not_white", "poor_validation_fit"}));
}

// Both DAC columns logged with the opposite sign (the read-back currents keep theirs).
TEST_F(SemanticFaults, FlippedDacSigns) {
  const Verdict v = Identify("dac_flipped", Edited([](RunLog* l) {
    for (auto* c : {&l->dac_left_V, &l->dac_right_V})
      for (double& x : *c) x = -x;
  }));
  ExpectHonest("flipped DAC signs", v, Warned({"readback_disagrees_with_dac"}));
}

// One DAC column flipped: a motor wired the other way round.
TEST_F(SemanticFaults, OneFlippedDac) {
  const Verdict v = Identify("dac_left_flipped", Edited([](RunLog* l) {
    for (double& x : l->dac_left_V) x = -x;
  }));
  ExpectHonest("left DAC sign flipped", v, Warned({"readback_disagrees_with_dac"}));
}

// A +1.5 A offset in the left read-back: the DAC-driven fit does not use it (estimates must stay
// right), the read-back-driven fit does (it must be warned).
TEST_F(SemanticFaults, CurrentOffset) {
  auto edit = [](RunLog* l) {
    for (double& x : l->current_left_A) x += 1.5;
  };
  const Verdict dac = Identify("current_offset_dac", Edited(edit));
  ExpectHonest("current offset, current: dac", dac, Estimates());
  EXPECT_NE(std::find(dac.kinds.begin(), dac.kinds.end(), "readback_disagrees_with_dac"), dac.kinds.end());
  const Verdict rb = Identify("current_offset_rb", Edited(edit), " --current readback");
  ExpectHonest("current offset, current: readback", rb, Warned({"readback_disagrees_with_dac"}));
}

// A +0.3 V offset on both DAC columns (what was logged is not what the amplifier saw).
TEST_F(SemanticFaults, DacOffset) {
  const Verdict v = Identify("dac_offset", Edited([](RunLog* l) {
    for (auto* c : {&l->dac_left_V, &l->dac_right_V})
      for (double& x : *c) x += 0.3;
  }));
  ExpectHonest("DAC offset", v, Warned({"readback_disagrees_with_dac"}));
}

// A run that drives the DAC to its end code (HLC_1 saturates under the test controller): the rows
// that use clamped samples are dropped, so what remains must be right, not only warned.
TEST_F(SemanticFaults, DacAtItsClamp) {
  const RunLog hlc = test::MakePresetRun("HLC_1", *truth_, test::Nominal(), 704);
  std::vector<RunLog> logs = *runs_;
  logs.push_back(hlc);
  const Verdict v = Identify("dac_clamp", logs);
  ExpectHonest("DAC at its clamp", v, Estimates());
  if (v.status == 0) {
    EXPECT_NE(std::find(v.kinds.begin(), v.kinds.end(), "dac_clamped"), v.kinds.end()) << v.table;
  }
}

// A second robot in the same fit: a concic3 log of a body 30 % heavier (mass and yaw inertia).
TEST_F(SemanticFaults, MixedRobots) {
  RobotConfig other = *truth_;
  other.physical.body.mass_kg *= 1.3;
  other.physical.body.yaw_inertia_kgm2 *= 1.3;
  std::vector<RunLog> logs = *runs_;
  logs.push_back(test::MakePresetRun("SLC_1", other, test::Nominal(), 705));
  const Verdict v = Identify("mixed", logs);
  ExpectHonest("mixed robots", v, Warned({"residual_not_white", "poor_validation_fit"}));
}

// The same run twice, and a copy of it with its first sample dropped and its encoders re-zeroed
// (different content, the same evidence): both are bad input.
TEST_F(SemanticFaults, DuplicateRuns) {
  std::vector<RunLog> logs = *runs_;
  logs.push_back((*runs_)[1]);
  const Verdict twice = Identify("twice", logs);
  ExpectHonest("a run twice", twice, BadInput("the same data as"));
  EXPECT_EQ(twice.status, 2);
  RunLog shifted = (*runs_)[1];
  for (auto* c : {&shifted.t_s, &shifted.wheel_left_rad, &shifted.wheel_right_rad, &shifted.dac_left_V, &shifted.dac_right_V,
                  &shifted.current_left_A, &shifted.current_right_A, &shifted.swing_rad, &shifted.s_d_m, &shifted.psi_d_rad,
                  &shifted.u1_d_mps, &shifted.u6_d_radps})
    if (!c->empty()) c->erase(c->begin());
  const double t0 = shifted.t_s.front(), left0 = shifted.wheel_left_rad.front(), right0 = shifted.wheel_right_rad.front();
  for (double& t : shifted.t_s) t -= t0;
  for (double& x : shifted.wheel_left_rad) x -= left0;
  for (double& x : shifted.wheel_right_rad) x -= right0;
  logs.back() = shifted;
  const Verdict near_twice = Identify("near_twice", logs);
  ExpectHonest("a run twice, one sample shifted", near_twice, BadInput("samples 1.." + std::to_string(shifted.size()) +
                                                                        " are the same data as samples 2.." +
                                                                        std::to_string(shifted.size() + 1)));
  EXPECT_EQ(near_twice.status, 2);
}

// The load flag missing on the logs with a moving swing column: bad input naming the key.
TEST_F(SemanticFaults, MissingLoadFlag) {
  const Verdict v = Identify("no_load_flag", Edited([](RunLog* l) { l->load_present = false; }));
  ExpectHonest("missing load flag", v, BadInput("key 'load_present'"));
  EXPECT_EQ(v.status, 2);
}

}  // namespace
}  // namespace wmrid
