// Jobs on any described robot (datasets/robots/): the open-loop simulation of `wmrid simulate
// --robot`, through the generic model's simulator (models/robot/simulate.hpp) with the plant's
// realism: stiction, the description's floor disturbance and the current read-back noise, seeded.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "wmrid/datasets/json.hpp"
#include "wmrid/datasets/robot_description.hpp"
#include "wmrid/datasets/robot_log.hpp"

namespace wmrid::control {

struct SimulateRobotRequest {
  RobotFile robot;                     // the plant
  std::string robot_source;            // its file, for messages and the log's metadata
  std::vector<double> t_s;             // 0, T, 2T, ... at the description's control.period_s
  std::vector<std::vector<double>> dac_V;  // one column per motor, in the description's order
  std::vector<int> row_line;           // file line of each row, for messages (may be empty)
  std::string commands_source;
  double settle_s = 0;                 // 0 V on every motor after the table
  double initial_swing_rad = 0;        // the load is released from this angle
  std::uint64_t seed = 1;              // disturbance and read-back noise: one seed, the same bits
  std::string command_line;            // recorded in the log's `synthetic` metadata
};

struct SimulateRobotResult {
  RobotLog log;                        // row k: encoders at t_k, the DAC written at t_k, the
                                       // read-back of the amplifier current held over [t_k, t_k + T)
  std::string robot_source;
  double x_m = 0, y_m = 0, psi_rad = 0;  // final floor pose of G
  std::vector<double> peak_current_A;    // per motor, |I| max
  std::size_t peak_clamped_samples = 0, over_continuous_samples = 0;
  std::vector<std::string> warnings;     // commands beyond the DAC's range
};

// std::invalid_argument naming the option for a bad settle time or swing; InputError naming the
// commands file, its line and t_s for times off the control period; a run longer than
// kMaxRunSamples is refused with its size.
SimulateRobotResult SimulateRobot(const SimulateRobotRequest& request);

Json ToJson(const SimulateRobotResult& result, const std::string& log_path);
std::string FormatText(const SimulateRobotResult& result, const std::string& log_path);

}  // namespace wmrid::control
