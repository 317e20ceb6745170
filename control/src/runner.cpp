#include "wmrid/control/runner.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace wmrid {

RunResult RunClosedLoop(const RobotConfig& plant_cfg, Controller& controller, const RunOptions& o) {
  if (o.samples < 3) throw std::invalid_argument("RunClosedLoop: at least 3 samples are needed");
  Plant plant(plant_cfg, o.seed, o.plant);
  plant.Reset(o.initial);
  RunResult res;
  RunLog& log = res.log;
  log.robot = plant_cfg.robot;
  log.trajectory = o.trajectory;
  log.controller = controller.Name();
  log.synthetic_note = o.synthetic_note;
  log.control_period_s = plant_cfg.control.period_s;
  log.seed = o.seed;
  log.load_present = plant_cfg.physical.load.present;
  const double T = plant_cfg.control.period_s;
  for (int k = 0; k < o.samples; ++k) {
    const double t = k * T;
    ControlSample s{k, t, plant.Measure()};
    res.states.push_back(plant.state());
    const DacCommand cmd = controller.Update(s);
    const PlantStepInfo info = plant.Step(cmd.left_V, cmd.right_V);
    log.t_s.push_back(t);
    log.wheel_left_rad.push_back(s.measurement.wheel_left_rad);
    log.wheel_right_rad.push_back(s.measurement.wheel_right_rad);
    log.dac_left_V.push_back(info.dac_left_V);
    log.dac_right_V.push_back(info.dac_right_V);
    log.current_left_A.push_back(info.readback_left_A);
    log.current_right_A.push_back(info.readback_right_A);
    if (log.load_present) log.swing_rad.push_back(s.measurement.swing_rad);
    res.peak_clamped_samples += info.peak_clamped;
    res.over_continuous_samples += info.over_continuous;
    // QuantizeDac saturates at the end codes: within one LSB of the range is "at the clamp".
    const double lsb = 2 * plant_cfg.sensors.dac_range_V / std::ldexp(1.0, static_cast<int>(plant_cfg.sensors.dac_bits));
    res.dac_clamped_samples += std::abs(info.dac_left_V) >= plant_cfg.sensors.dac_range_V - 1.5 * lsb ||
                               std::abs(info.dac_right_V) >= plant_cfg.sensors.dac_range_V - 1.5 * lsb;
    res.peak_dac_V[0] = std::max(res.peak_dac_V[0], std::abs(info.dac_left_V));
    res.peak_dac_V[1] = std::max(res.peak_dac_V[1], std::abs(info.dac_right_V));
    res.peak_current_A[0] = std::max(res.peak_current_A[0], std::abs(info.current_left_A));
    res.peak_current_A[1] = std::max(res.peak_current_A[1], std::abs(info.current_right_A));
  }
  if (o.desired && !o.desired->s_m.empty()) {
    const DesiredColumns& d = *o.desired;
    auto pad = [&](const std::vector<double>& v, std::vector<double>* out) {
      out->resize(static_cast<std::size_t>(o.samples));
      for (std::size_t i = 0; i < out->size(); ++i) (*out)[i] = v[std::min(i, v.size() - 1)];
    };
    pad(d.s_m, &log.s_d_m);
    pad(d.psi_rad, &log.psi_d_rad);
    pad(d.u1_mps, &log.u1_d_mps);
    pad(d.u6_radps, &log.u6_d_radps);
  }
  return res;
}

}  // namespace wmrid
