#include "wmrid/control/robot_jobs.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "wmrid/control/jobs.hpp"
#include "wmrid/control/reference.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/models/robot/simulate.hpp"

namespace wmrid::control {
SimulateRobotResult SimulateRobot(const SimulateRobotRequest& q) {
  const RobotFile& f = q.robot;
  const auto& d = f.model;
  const double T = f.control.period_s;
  const std::size_t motors = d.drives.size();
  if (q.dac_V.size() != motors) {
    throw std::invalid_argument("SimulateRobot: one DAC column per motor of " + q.robot_source + " expected");
  }
  for (const auto& column : q.dac_V) {
    if (column.size() != q.t_s.size()) throw std::invalid_argument("SimulateRobot: the command columns differ in length");
  }
  CheckCommandTimes(q.t_s, q.row_line, T, q.commands_source, q.robot_source);
  const double samples = OpenLoopSamples(q.t_s.size(), q.settle_s, T);
  if (!std::isfinite(q.initial_swing_rad) || std::abs(q.initial_swing_rad) > 1.5) {
    std::ostringstream os;
    os << "--initial-swing " << q.initial_swing_rad << ": must be within +-1.5 rad";
    throw std::invalid_argument(os.str());
  }
  if (q.initial_swing_rad != 0 && !d.load.present) {
    throw std::invalid_argument("--initial-swing needs a load (" + q.robot_source + " describes none)");
  }
  SimulateRobotResult out;
  out.robot_source = q.robot_source;
  for (std::size_t m = 0; m < motors; ++m) {
    const std::string w = DacRangeWarning(q.dac_V[m], "dac_" + d.drive_names[m] + "_V", f.sensors.dac_range_V,
                                          q.row_line, q.commands_source);
    if (!w.empty()) out.warnings.push_back(w);
  }

  robot::SimOptions options;
  options.stiction = true;
  options.disturbance = true;
  options.seed = q.seed;
  robot::RobotSimulator sim(robot::Assemble(d), f.sensors, f.control, options, f.disturbance);
  robot::SimState start;
  start.swing_rad = q.initial_swing_rad;
  sim.Reset(start);
  RobotLog& log = out.log;
  log = EmptyRobotLog(f);
  log.trajectory = "open-loop:" + q.commands_source;
  log.controller = "open-loop";
  log.synthetic_note = "simulated: " + q.command_line;
  log.seed = q.seed;
  const auto n = static_cast<std::size_t>(samples);
  out.peak_current_A.assign(motors, 0.0);
  std::vector<double> dac(motors, 0.0);
  std::vector<int> wheel_unit, steer_unit;
  for (int c = 0; c < static_cast<int>(d.units.size()); ++c) {
    if (d.units[c].drive >= 0) wheel_unit.push_back(c);
    if (d.units[c].steer >= 0) steer_unit.push_back(c);
  }
  for (std::size_t k = 0; k < n; ++k) {
    const robot::SimMeasurement m = sim.Measure();
    log.t_s.push_back(static_cast<double>(k) * T);
    for (std::size_t j = 0; j < wheel_unit.size(); ++j) log.wheel_rad[j].second.push_back(m.wheel_rad[wheel_unit[j]]);
    for (std::size_t j = 0; j < steer_unit.size(); ++j) log.steer_rad[j].second.push_back(m.steer_rad[steer_unit[j]]);
    if (d.load.present) log.swing_rad.push_back(m.swing_rad);
    for (std::size_t mo = 0; mo < motors; ++mo) dac[mo] = k < q.t_s.size() ? q.dac_V[mo][k] : 0.0;
    const robot::SimStepInfo info = sim.Step(dac);
    for (std::size_t mo = 0; mo < motors; ++mo) {
      log.dac_V[mo].second.push_back(info.dac_V[mo]);
      log.current_A[mo].second.push_back(info.readback_A[mo]);
      out.peak_current_A[mo] = std::max(out.peak_current_A[mo], std::abs(info.current_A[mo]));
    }
    out.peak_clamped_samples += info.peak_clamped ? 1 : 0;
    out.over_continuous_samples += info.over_continuous ? 1 : 0;
  }
  out.x_m = sim.state().x_m;
  out.y_m = sim.state().y_m;
  out.psi_rad = sim.state().psi_rad;
  return out;
}

Json ToJson(const SimulateRobotResult& r, const std::string& log_path) {
  Json peak = Json::object();
  for (std::size_t m = 0; m < r.peak_current_A.size(); ++m) peak[r.log.current_A[m].first] = r.peak_current_A[m];
  Json warnings = Json::array();
  for (const auto& w : r.warnings) warnings.push_back(w);
  return Json{{"log", log_path},
              {"robot", r.log.robot},
              {"samples", r.log.size()},
              {"final", Json{{"x_m", r.x_m}, {"y_m", r.y_m}, {"psi_rad", r.psi_rad}}},
              {"peak_current_A", peak},
              {"peak_clamped_samples", r.peak_clamped_samples},
              {"over_continuous_samples", r.over_continuous_samples},
              {"warnings", warnings}};
}

std::string FormatText(const SimulateRobotResult& r, const std::string& log_path) {
  std::ostringstream os;
  os << "simulated " << r.log.size() << " samples (" << static_cast<double>(r.log.size()) * r.log.control_period_s
     << " s) of " << r.robot_source << " (" << r.log.robot << ")\n  final pose: x " << r.x_m << " m, y " << r.y_m
     << " m, heading " << r.psi_rad << " rad\n  peak current:";
  for (std::size_t m = 0; m < r.peak_current_A.size(); ++m) {
    os << (m ? ", " : " ") << r.log.current_A[m].first << " " << r.peak_current_A[m] << " A";
  }
  os << "; samples over the continuous limit: " << r.over_continuous_samples
     << ", clamped at the peak: " << r.peak_clamped_samples << "\n  log: " << log_path << "\n";
  return os.str();
}

}  // namespace wmrid::control
