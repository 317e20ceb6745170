// The open-loop excitation of the simulator's bench and of its accuracy test (both run 30 s of it
// at T = 0.1 s): every drive motor 4 sin(0.2 t) V plus ±0.5 sin(0.5 t) V (left +, others −), every
// steer motor 0.3 sin(0.5 t) V, in the order of the description's drives.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "wmrid/models/robot/description.hpp"

namespace wmrid::testing {

inline void SineExcitationDac(const robot::RobotDescription<double>& robot, double t, std::vector<double>* dac) {
  dac->resize(robot.drive_names.size());
  for (std::size_t mo = 0; mo < robot.drive_names.size(); ++mo) {
    const bool steer = robot.drive_names[mo].find("steer") != std::string::npos;
    const bool left = robot.drive_names[mo].find("left") != std::string::npos;
    (*dac)[mo] = steer ? 0.3 * std::sin(0.5 * t) : 4.0 * std::sin(0.2 * t) + (left ? 0.5 : -0.5) * std::sin(0.5 * t);
  }
}

}  // namespace wmrid::testing
