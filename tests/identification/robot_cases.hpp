// One shipped robot's identification case for the tests and the Monte Carlo bench: its nominal and
// truth descriptions (robot_runs.hpp's paths), the config derived from the nominal one, the truth's
// base parameters, and the request over `runs` synthetic runs from consecutive seeds.
#pragma once

#include <cstdint>
#include <string>

#include "robot_runs.hpp"
#include "wmrid/identification/base_parameters.hpp"
#include "wmrid/identification/robot_identify.hpp"

namespace wmrid::test {

struct RobotCase {
  RobotFile nominal, truth;
  id::RobotIdentifyConfig config;
  id::BaseParameterResult truth_base;
  // The truth's value of the config's estimated entry i.
  double TruthOf(std::size_t i) const {
    return truth_base.base[static_cast<std::size_t>(config.estimated[i].base)].value;
  }
};

inline RobotCase LoadRobotCase(const std::string& robot) {
  RobotCase c;
  c.nominal = ReadRobotDescription(NominalPath(robot));
  c.truth = ReadRobotDescription(TruthPath(robot));
  c.config = id::DeriveIdentifyConfig(c.nominal, NominalPath(robot));
  id::BaseParameterRequest rq;
  rq.description = c.truth.model;
  rq.own_tire = c.truth.own_tire;
  c.truth_base = id::ComputeBaseParameters(rq);
  return c;
}

inline id::RobotIdentifyRequest SyntheticRequest(const RobotCase& c, std::uint64_t first_seed, int runs) {
  id::RobotIdentifyRequest rq;
  rq.robot = c.nominal;
  rq.robot_source = NominalPath(c.nominal.robot);
  rq.options.config = c.config;
  for (int i = 0; i < runs; ++i) {
    const std::uint64_t seed = first_seed + static_cast<std::uint64_t>(i);
    rq.runs.push_back({"seed" + std::to_string(seed), SyntheticRun(c.truth, TruthPath(c.truth.robot), seed)});
  }
  return rq;
}

}  // namespace wmrid::test
