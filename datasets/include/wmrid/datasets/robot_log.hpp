// Run logs of any described robot (datasets/robots/): the run-log format of DESIGN.md §4
// ('# format: wmrid-run-log 1', the same metadata, t_s at the control period) with the columns
// named after the description's units and motors:
//   wheel_<unit>_rad     encoder angle of every unit with a drive motor
//   steer_<unit>_rad     steer angle of every unit with a steer motor
//   swing_rad            the load's swing angle (a description with a load, load_present: true)
//   dac_<motor>_V        commanded voltage of every motor (all or none: current-only logs)
//   current_<motor>_A    amplifier current of every motor
// For a robot whose two drive motors are named left and right (CONCIC III, the differential
// drive) these are exactly the columns of the two-wheel run log, so either reader takes it.
// Any other column is kept by name; a wheel_, steer_, dac_ or current_ column that names no unit
// or motor of the description is an error (a log of another robot).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "wmrid/datasets/robot_description.hpp"

namespace wmrid {

struct RobotLog {
  std::string path;  // where it was read from ("" if built in memory)
  std::string robot, trajectory, controller, synthetic_note;
  double control_period_s = 0.1;
  std::uint64_t seed = 0;
  bool load_present = false;
  std::vector<double> t_s;
  // By name, in the description's order; each column as long as t_s.
  std::vector<std::pair<std::string, std::vector<double>>> wheel_rad;   // units with a drive motor
  std::vector<std::pair<std::string, std::vector<double>>> steer_rad;   // units with a steer motor
  std::vector<double> swing_rad;                                         // empty without a load
  std::vector<std::pair<std::string, std::vector<double>>> dac_V;       // every motor, or empty
  std::vector<std::pair<std::string, std::vector<double>>> current_A;   // every motor
  std::vector<std::pair<std::string, std::vector<double>>> extra_columns;

  std::size_t size() const { return t_s.size(); }
  bool has_dac() const { return !dac_V.empty(); }
};

// The column names a log of `robot` has, in file order (DAC columns included).
std::vector<std::string> RobotLogColumns(const RobotFile& robot);

// An empty log of `robot`: its names in place, no samples.
RobotLog EmptyRobotLog(const RobotFile& robot);

// Reads a log of the described robot. InputError naming the file, the line and the column for:
// what ReadRunLog refuses in the format, metadata and times; a missing column of the robot
// (e.g. a steered unit's steer angle); DAC columns of only some motors; a wheel_/steer_/dac_/
// current_ column that names no unit or motor of the description (`robot_source` is named in
// the message); a swing column with load_present false, or load_present true without a load.
RobotLog ReadRobotLog(const std::string& path, const RobotFile& robot, const std::string& robot_source);

// Throws std::invalid_argument for columns of unequal length, non-finite values or names the CSV
// reader would not read back.
std::string FormatRobotLog(const RobotLog& log);
void WriteRobotLog(const std::string& path, const RobotLog& log);

}  // namespace wmrid
