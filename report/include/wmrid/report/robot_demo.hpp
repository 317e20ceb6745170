// The demo's part for the other shipped robots (tricycle, omni, skid steer) and the one JSON object
// of `wmrid demo --json` for every robot, CONCIC III included.
//
// Per robot: synthetic runs from its truth (control/robot_excitation.hpp: `runs` runs of 30 s,
// seeds first_seed, first_seed + 1, ...), id::IdentifyRobot from the nominal description with the
// config derived from it, then control::CompareRobot on the truth plant: controllers from the
// nominal description (before), the identified one (after) and the truth (oracle). A robot the
// identification refuses (NoResult: the skid steer, whose lateral speed is not in its encoders)
// keeps its parameter rows without a value and the refusal as their note, and has no "after" runs.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "wmrid/control/robot_control.hpp"
#include "wmrid/datasets/json.hpp"
#include "wmrid/datasets/robot_description.hpp"
#include "wmrid/report/demo_report.hpp"

namespace wmrid::report {

struct RobotDemoInput {
  RobotFile nominal, truth;
  std::string nominal_path, truth_path;
};

struct RobotDemoOptions {
  int runs = 3;
  std::uint64_t first_seed = 1;
  control::RobotCompareOptions compare;
};

struct RobotDemoParameter {
  std::string parameter;
  double nominal = 0, truth = 0;
  std::optional<double> value, std;  // none: not identified (see note)
};

struct RobotDemoTracking {
  std::string trajectory, controller;
  double before = 0, oracle = 0;     // RMS path error [m]
  std::optional<double> after;
};

struct RobotDemoEntry {
  std::string robot;
  std::vector<RobotDemoParameter> identification;
  std::string identification_note;   // why there are no values, if there are none
  std::vector<RobotDemoTracking> tracking;
};

// Identification and comparison of one robot (see the header).
RobotDemoEntry RunRobotDemo(const RobotDemoInput& input, const RobotDemoOptions& options);
std::vector<RobotDemoEntry> RunRobotDemos(const std::vector<RobotDemoInput>& inputs, const RobotDemoOptions& options);

// The shipped robots with a truth (tricycle, omni, skid_steer_4w): datasets/robots/<robot>.yaml
// and tests/data/robots/<robot>_truth.yaml, relative to the project root (InputError naming a
// file that cannot be read).
std::vector<RobotDemoInput> ReadShippedRobots();

// CONCIC III's entry from the demo's steps: the base combinations and the identified parameters
// (nominal, truth, value, sigma) and the comparison's RMS path errors.
RobotDemoEntry Concic3DemoEntry(const DemoResult& result);

// {"robots": [{"robot", "identification": [{"parameter", "nominal", "truth", "value", "std"}],
//  "identification_note", "tracking": [{"trajectory", "controller", "before", "after", "oracle"}]}]}
// (RMS path error in m; value, std and after are null where there is none).
Json RobotDemoJson(const std::vector<RobotDemoEntry>& entries);
// RobotDemoJson of CONCIC III's entry (Concic3DemoEntry) followed by `others`.
Json DemoJson(const DemoResult& concic3, const std::vector<RobotDemoEntry>& others);

// The text tables of the other robots: identified parameters and RMS path errors [mm].
std::string FormatRobotDemo(const std::vector<RobotDemoEntry>& entries);

}  // namespace wmrid::report
