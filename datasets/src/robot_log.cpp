#include "wmrid/datasets/robot_log.hpp"

#include <cmath>
#include <stdexcept>

#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/run_log.hpp"

namespace wmrid {
namespace {

using Named = std::vector<std::pair<std::string, std::vector<double>>>;

std::string WheelColumn(const std::string& unit) { return "wheel_" + unit + "_rad"; }
std::string SteerColumn(const std::string& unit) { return "steer_" + unit + "_rad"; }
std::string DacColumn(const std::string& motor) { return "dac_" + motor + "_V"; }
std::string CurrentColumn(const std::string& motor) { return "current_" + motor + "_A"; }

bool StartsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }
bool EndsWith(const std::string& s, const char* suffix) {
  const std::string x(suffix);
  return s.size() >= x.size() && s.compare(s.size() - x.size(), x.size(), x) == 0;
}

// The robot's own columns in file order, each with the vector of `log` that holds it (Log is
// RobotLog or const RobotLog).
template <typename Log>
auto Slots(Log& log) {
  std::vector<std::pair<std::string, decltype(&log.t_s)>> s;
  s.emplace_back("t_s", &log.t_s);
  for (auto& [unit, v] : log.wheel_rad) s.emplace_back(WheelColumn(unit), &v);
  for (auto& [unit, v] : log.steer_rad) s.emplace_back(SteerColumn(unit), &v);
  if (log.load_present) s.emplace_back("swing_rad", &log.swing_rad);
  for (auto& [motor, v] : log.dac_V) s.emplace_back(DacColumn(motor), &v);
  for (auto& [motor, v] : log.current_A) s.emplace_back(CurrentColumn(motor), &v);
  return s;
}

}  // namespace

RobotLog EmptyRobotLog(const RobotFile& robot) {
  const auto& d = robot.model;
  RobotLog log;
  log.robot = robot.robot;
  log.control_period_s = robot.control.period_s;
  log.load_present = d.load.present;
  for (const auto& u : d.units) {
    if (u.drive >= 0) log.wheel_rad.emplace_back(u.name, std::vector<double>{});
  }
  for (const auto& u : d.units) {
    if (u.steer >= 0) log.steer_rad.emplace_back(u.name, std::vector<double>{});
  }
  for (const auto& m : d.drive_names) {
    log.dac_V.emplace_back(m, std::vector<double>{});
    log.current_A.emplace_back(m, std::vector<double>{});
  }
  return log;
}

std::vector<std::string> RobotLogColumns(const RobotFile& robot) {
  RobotLog log = EmptyRobotLog(robot);
  std::vector<std::string> names;
  for (const auto& [name, v] : Slots(log)) names.push_back(name);
  return names;
}

RobotLog ReadRobotLog(const std::string& path, const RobotFile& robot, const std::string& robot_source) {
  CsvReadOptions options;
  options.required = {"t_s"};
  options.min_rows = kRunLogMinRows;
  CsvTable t = ReadCsv(path, options);
  RunLogHeader h = ReadRunLogHeader(t);

  RobotLog log = EmptyRobotLog(robot);
  log.path = path;
  log.trajectory = std::move(h.trajectory);
  log.controller = std::move(h.controller);
  log.synthetic_note = std::move(h.synthetic_note);
  log.control_period_s = h.control_period_s;
  log.seed = h.seed;
  const bool has_swing = t.Has("swing_rad");
  if (has_swing && !h.load_present) {
    throw InputError(path, t.MetaLine("load_present"), 0, "load_present",
                     "the log has a swing_rad column but load_present is not true (declare '# load_present: true')");
  }
  if (h.load_present && !robot.model.load.present) {
    throw InputError(path, t.MetaLine("load_present"), 0, "load_present",
                     "load_present is true but " + robot_source + " describes no load");
  }
  log.load_present = h.load_present;
  if (!h.robot.empty() && !robot.robot.empty() && h.robot != robot.robot) {
    throw InputError(path, t.MetaLine("robot"), 0, "robot",
                     "the log is of robot '" + h.robot + "', " + robot_source + " describes '" + robot.robot + "'");
  }
  log.robot = h.robot.empty() ? robot.robot : h.robot;

  // DAC columns: all motors or none (a current-only log).
  std::size_t dac_present = 0;
  for (const auto& [motor, v] : log.dac_V) dac_present += t.Has(DacColumn(motor)) ? 1 : 0;
  if (dac_present == 0) log.dac_V.clear();

  std::vector<std::string> own;
  for (auto& [name, target] : Slots(log)) {
    if (!t.Has(name)) {
      std::string why = "missing column '" + name + "' (" + robot_source + " has ";
      if (StartsWith(name, "wheel_")) why += "a driven unit '" + name.substr(6, name.size() - 10) + "')";
      else if (StartsWith(name, "steer_")) why += "a steered unit '" + name.substr(6, name.size() - 10) + "')";
      else if (StartsWith(name, "dac_")) why += "this motor; the DAC columns are all present or all absent)";
      else if (StartsWith(name, "current_")) why += "this motor)";
      else why += "a load, and load_present is true)";
      throw InputError(path, t.header_line, 0, name, why);
    }
    *target = std::move(const_cast<std::vector<double>&>(t.Column(name)));
    own.push_back(name);
  }
  for (const auto& name : t.header) {
    bool mine = false;
    for (const auto& o : own) mine = mine || o == name;
    if (mine) continue;
    const bool robot_like = (StartsWith(name, "wheel_") && EndsWith(name, "_rad")) ||
                            (StartsWith(name, "steer_") && EndsWith(name, "_rad")) ||
                            (StartsWith(name, "dac_") && EndsWith(name, "_V")) ||
                            (StartsWith(name, "current_") && EndsWith(name, "_A"));
    if (robot_like) {
      throw InputError(path, t.header_line, 0, name,
                       "column '" + name + "' names no driven or steered unit or motor of " + robot_source +
                           " (a log of another robot?)");
    }
    log.extra_columns.emplace_back(name, std::move(const_cast<std::vector<double>&>(t.Column(name))));
  }
  CheckRunLogTimes(path, log.t_s, t.row_line, log.control_period_s);
  return log;
}

std::string FormatRobotLog(const RobotLog& log) {
  const auto meta = RunLogMetadata(
      {log.robot, log.trajectory, log.controller, log.synthetic_note, log.control_period_s, log.seed, log.load_present, {}});
  std::vector<std::string> header;
  std::vector<std::vector<double>> columns;
  for (const auto& [name, values] : Slots(log)) {
    if (values->size() != log.t_s.size()) {
      throw std::invalid_argument("FormatRobotLog: column '" + name + "' has another length");
    }
    header.push_back(name);
    columns.push_back(*values);
  }
  for (const auto& [name, values] : log.extra_columns) {
    if (values.size() != log.t_s.size()) {
      throw std::invalid_argument("FormatRobotLog: column '" + name + "' has another length");
    }
    header.push_back(name);
    columns.push_back(values);
  }
  return FormatCsv(meta, header, columns);
}

void WriteRobotLog(const std::string& path, const RobotLog& log) { WriteFileAtomic(path, FormatRobotLog(log)); }

}  // namespace wmrid
