// Simulator for any assembled robot (assembly.hpp): the generic model driven through each motor's
// DAC and amplifier (actuator.hpp: 12-bit DAC held for one control period, current-mode amplifier
// clamped at its peak) and read through incremental encoders (sensors.hpp), one control period at a
// time. Between samples the amplifier currents are constant and the model is integrated with
// Boost.Odeint's adaptive Dormand-Prince RK45, as plant.hpp does for CONCIC III.
//
// States: the floor pose (x, y, psi) of G, the load's swing angle, every steered unit's steer angle,
// every unit's wheel angle, the independent speeds u, and the work done on the robot by the motors,
// the friction and the pivot damping (so d/dt (kinetic + potential energy) = d/dt work can be
// checked). x_dot = u1 c_psi - u2 s_psi, y_dot = u1 s_psi + u2 c_psi, psi_dot = u6, steer and wheel
// rates from the non-holonomic equations (ConfigurationRates), u_dot = ForwardDynamics.
//
// Not in this simulator (plant.hpp has them for CONCIC III): stiction at rest, the floor
// disturbance and the current read-back noise. At rest the smoothed friction holds the robot
// (kSmoothSpeed_mps), so a robot left alone creeps at most at that speed scale.
//
// To simulate a description file: RobotSimulator sim(Assemble(ReadRobotDescription(path).model),
// file.sensors, file.control); sim.Reset(state); then sim.Step(dac_volts) once per control period
// (volts per motor, in the order of desc.drives) and sim.Measure() at each sample.
#pragma once

#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <vector>

#include "wmrid/models/actuator.hpp"
#include "wmrid/models/robot/assembly.hpp"
#include "wmrid/models/sensors.hpp"

namespace wmrid::robot {

struct SimState {
  double x_m = 0, y_m = 0, psi_rad = 0;   // floor pose of G
  double swing_rad = 0;
  std::array<double, kMaxUnits> steer_rad{};
  std::array<double, kMaxUnits> wheel_rad{};
  Vec4<double> u = Vec4<double>::Zero();   // independent speeds (model.speed_names)
  double work_J = 0;                       // integral of NonConservativePower
};

struct SimOptions {
  double abs_tol = 1e-9;
  double rel_tol = 1e-9;
};

struct SimMeasurement {
  std::array<double, kMaxUnits> wheel_rad{};  // quantized encoder angle of each unit's wheel
  std::array<double, kMaxUnits> steer_rad{};  // quantized steer angle (steered units, else 0)
  double swing_rad = 0;                       // quantized swing angle (0 without a load)
};

struct SimStepInfo {
  std::array<double, kMaxMotors> dac_V{};     // quantized voltages actually written
  std::array<double, kMaxMotors> current_A{}; // amplifier output after the peak clamp
  bool peak_clamped = false;
  bool over_continuous = false;
};

class RobotSimulator {
 public:
  RobotSimulator(RobotModel<double> model, SensorParams sensors = {}, ControlParams control = {},
                 SimOptions options = {})
      : model_(std::move(model)), sensors_(sensors), control_(control), opt_(options) {
    for (int c = 0; c < model_.n_units; ++c) {
      const WheelUnit<double>& w = model_.desc.units[c];
      const double wg = w.drive >= 0 ? model_.desc.drives[w.drive].gear_ratio : 1.0;
      const double sg = w.steer >= 0 ? model_.desc.drives[w.steer].gear_ratio : 1.0;
      wheel_cpr_[c] = CountsPerRad(sensors_.wheel_encoder_lines, wg);
      steer_cpr_[c] = CountsPerRad(sensors_.wheel_encoder_lines, sg);
    }
    swing_cpr_ = CountsPerRad(sensors_.swing_encoder_lines, sensors_.swing_gear_ratio);
  }

  void Reset(const SimState& s) {
    s_ = s;
    t_ = 0;
    step_ = 0;
  }
  const SimState& state() const { return s_; }
  double time() const { return t_; }
  const RobotModel<double>& model() const { return model_; }

  SimMeasurement Measure() const {
    SimMeasurement m;
    for (int c = 0; c < model_.n_units; ++c) {
      m.wheel_rad[c] = QuantizeAngle(s_.wheel_rad[c], wheel_cpr_[c]);
      if (IsSteered(model_.desc.units[c].type)) m.steer_rad[c] = QuantizeAngle(s_.steer_rad[c], steer_cpr_[c]);
    }
    if (model_.desc.load.present) m.swing_rad = QuantizeAngle(s_.swing_rad, swing_cpr_);
    return m;
  }

  // Writes one DAC voltage per motor, holds them for a control period and integrates.
  SimStepInfo Step(const std::vector<double>& dac_V) {
    if (static_cast<int>(dac_V.size()) != model_.n_motors) {
      throw std::invalid_argument("RobotSimulator::Step: one DAC voltage per motor expected");
    }
    SimStepInfo info;
    MotorInput<double> in;
    for (int m = 0; m < model_.n_motors; ++m) {
      const DriveParams<double>& d = model_.desc.drives[m];
      info.dac_V[m] = QuantizeDac(dac_V[m], sensors_.dac_bits, sensors_.dac_range_V);
      const double raw = d.amplifier_gain_A_per_V * info.dac_V[m] + d.amplifier_offset_A;
      info.current_A[m] = AmplifierCurrent(d, info.dac_V[m]);
      info.peak_clamped |= raw != info.current_A[m];
      info.over_continuous |= std::abs(info.current_A[m]) > d.continuous_current_A;
      in.current_A[m] = info.current_A[m];
    }
    Advance(in, control_.period_s);
    return info;
  }

  // Integrates over `duration_s` with constant motor input.
  void Advance(const MotorInput<double>& in, double duration_s) {
    std::vector<double> x = Pack(s_);
    auto rhs = [&](const std::vector<double>& y, std::vector<double>& dy, double) { Derivative(y, in, dy); };
    namespace ode = boost::numeric::odeint;
    auto stepper = ode::make_controlled<ode::runge_kutta_dopri5<std::vector<double>>>(opt_.abs_tol, opt_.rel_tol);
    // The step size carries over from the last period (a restart at a quarter period is rejected
    // and shrunk again every period on the stiffer robots).
    const double t_end = t_ + duration_s;
    double t = t_;
    double dt = step_ > 0 ? step_ : duration_s / 4;
    for (int guard = 0; t < t_end && guard < 10000000; ++guard) {
      const bool last = t + dt >= t_end;
      double h = last ? t_end - t : dt;
      const double t_before = t;
      if (stepper.try_step(rhs, x, t, h) == ode::success) {
        if (!last) dt = h;  // the proposal for the next step
        if (last) t = t_end;
      } else {
        dt = h;
        t = t_before;
      }
    }
    step_ = dt;
    t_ = t_end;
    Unpack(x, &s_);
  }

  // Time derivative of the packed state (layout of Pack) for a constant input.
  void Derivative(const std::vector<double>& y, const MotorInput<double>& in, std::vector<double>& dy) const {
    const int nu = model_.n_units;
    Configuration<double> q;
    q.swing_rad = y[3];
    for (int c = 0; c < nu; ++c) q.steer_rad[c] = y[4 + c];
    Vec4<double> u = Vec4<double>::Zero();
    for (int j = 0; j < model_.n; ++j) u[j] = y[4 + 2 * nu + j];
    detail::Eval<double> e;
    detail::Evaluate(model_, q, u, e);
    dy.assign(y.size(), 0.0);
    const double c = std::cos(y[2]), s = std::sin(y[2]);
    dy[0] = e.U[0] * c - e.U[1] * s;
    dy[1] = e.U[0] * s + e.U[1] * c;
    dy[2] = e.U[2];
    dy[3] = e.U[3];
    for (int k = 0; k < nu; ++k) {
      dy[4 + k] = IsSteered(model_.desc.units[k].type) ? e.steer_rate[k] : 0.0;
      dy[4 + nu + k] = e.rate[k];
    }
    double power = 0;
    const Vec4<double> ud = detail::ForwardFromEval(model_, e, in, static_cast<Loads<double>*>(nullptr), &power);
    for (int j = 0; j < model_.n; ++j) dy[4 + 2 * nu + j] = ud[j];
    dy[4 + 2 * nu + model_.n] = power;
  }

  std::vector<double> Pack(const SimState& s) const {
    const int nu = model_.n_units;
    std::vector<double> x(5 + 2 * nu + model_.n);
    x[0] = s.x_m, x[1] = s.y_m, x[2] = s.psi_rad, x[3] = s.swing_rad;
    for (int c = 0; c < nu; ++c) x[4 + c] = s.steer_rad[c], x[4 + nu + c] = s.wheel_rad[c];
    for (int j = 0; j < model_.n; ++j) x[4 + 2 * nu + j] = s.u[j];
    x[4 + 2 * nu + model_.n] = s.work_J;
    return x;
  }
  void Unpack(const std::vector<double>& x, SimState* s) const {
    const int nu = model_.n_units;
    s->x_m = x[0], s->y_m = x[1], s->psi_rad = x[2], s->swing_rad = x[3];
    for (int c = 0; c < nu; ++c) s->steer_rad[c] = x[4 + c], s->wheel_rad[c] = x[4 + nu + c];
    s->u.setZero();
    for (int j = 0; j < model_.n; ++j) s->u[j] = x[4 + 2 * nu + j];
    s->work_J = x[4 + 2 * nu + model_.n];
  }

 private:
  RobotModel<double> model_;
  SensorParams sensors_;
  ControlParams control_;
  SimOptions opt_;
  SimState s_;
  double t_ = 0;
  double step_ = 0;  // last proposed step [s], 0 before the first
  std::array<double, kMaxUnits> wheel_cpr_{}, steer_cpr_{};
  double swing_cpr_ = 0;
};

}  // namespace wmrid::robot
