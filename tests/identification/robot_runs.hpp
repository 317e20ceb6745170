// Synthetic runs of a described robot for the identification tests and the bench Monte Carlo: the
// library's seeded excitation (control/robot_excitation.hpp), under the names these tests use.
#pragma once

#include <string>

#include "wmrid/control/robot_excitation.hpp"

namespace wmrid::test {

using control::ExcitationOf;
using control::ExcitationRequest;
using control::RobotExcitation;

inline std::string TruthPath(const std::string& robot) { return control::RobotTruthPath(robot); }
inline std::string NominalPath(const std::string& robot) { return control::RobotNominalPath(robot); }

// One synthetic run log of `robot` (its truth) for `seed`; log.path names it for messages.
inline RobotLog SyntheticRun(const RobotFile& truth, const std::string& truth_path, std::uint64_t seed) {
  return control::SyntheticRobotRun(truth, truth_path, seed);
}

}  // namespace wmrid::test
