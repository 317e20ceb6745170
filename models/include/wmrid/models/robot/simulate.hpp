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
// The plant's realism (plant.hpp), for any description, switched on by SimOptions (off by default:
// the energy and closed-form checks integrate the model alone):
// - floor disturbance: a torque on each drive motor's wheel, first-order Gauss-Markov with
//   DisturbanceParams' std and correlation time, held over each period, drawn motor by motor in
//   the order of desc.drives from Rng(seed ^ 0x5eed0fa11), as the plant draws left then right;
// - current read-back: every motor's amplifier current as the mean of sensors.current_average_samples
//   noisy samples, from Rng(seed ^ 0xc0ffee5eed) (always computed; it does not act on the motion);
// - stiction: a robot at rest stays at rest while, on every drive motor, the motor and floor torque
//   beyond what holding still needs (the inverse dynamics at rest, the swing's acceleration with the
//   body held) is within the kinetic actuator friction at zero speed, the tire rolling friction
//   r C_f Q3 and the stiction torque; while stuck only the load swings. It comes to rest when, at
//   the end of a period, |u1|, |u2| and |u6| times the farthest driven wheel's distance from G are
//   below 10 kSmoothSpeed_mps and it would stay stuck. Steer motors take no part (a steered unit's
//   angle follows the body's motion). For CONCIC III these are the plant's rules, term for term.
// With SimOptions::carry_step false each period restarts the step size at a quarter period, as the
// plant does (the default carries it over: the stiff robots are cheaper that way).
//
// To simulate a description file: RobotSimulator sim(Assemble(ReadRobotDescription(path).model),
// file.sensors, file.control); sim.Reset(state); then sim.Step(dac_volts) once per control period
// (volts per motor, in the order of desc.drives) and sim.Measure() at each sample.
#pragma once

#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <cstdint>
#include <vector>

#include "wmrid/models/actuator.hpp"
#include "wmrid/models/rng.hpp"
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
  bool stuck = true;                       // held by stiction (with SimOptions::stiction)
};

struct SimOptions {
  double abs_tol = 1e-9;
  double rel_tol = 1e-9;
  bool stiction = false;
  bool disturbance = false;                // the floor disturbance of the DisturbanceParams given
  bool carry_step = true;                  // false: restart each period at a quarter period
  std::uint64_t seed = 1;                  // disturbance and read-back noise
};

struct SimMeasurement {
  std::array<double, kMaxUnits> wheel_rad{};  // quantized encoder angle of each unit's wheel
  std::array<double, kMaxUnits> steer_rad{};  // quantized steer angle (steered units, else 0)
  double swing_rad = 0;                       // quantized swing angle (0 without a load)
};

struct SimStepInfo {
  std::array<double, kMaxMotors> dac_V{};     // quantized voltages actually written
  std::array<double, kMaxMotors> current_A{}; // amplifier output after the peak clamp
  std::array<double, kMaxMotors> readback_A{};   // read-back of each amplifier current (noisy mean)
  std::array<double, kMaxMotors> disturbance_Nm{};  // floor disturbance held over the period
  bool peak_clamped = false;
  bool over_continuous = false;
};

class RobotSimulator {
 public:
  RobotSimulator(RobotModel<double> model, SensorParams sensors = {}, ControlParams control = {},
                 SimOptions options = {}, DisturbanceParams disturbance = {})
      : model_(std::move(model)), sensors_(sensors), control_(control), opt_(options), dist_(disturbance),
        rng_(options.seed ^ 0x5eed0fa11ULL), noise_rng_(options.seed ^ 0xc0ffee5eedULL) {
    for (int c = 0; c < model_.n_units; ++c) {
      const WheelUnit<double>& w = model_.desc.units[c];
      const double wg = w.drive >= 0 ? model_.desc.drives[w.drive].gear_ratio : 1.0;
      const double sg = w.steer >= 0 ? model_.desc.drives[w.steer].gear_ratio : 1.0;
      wheel_cpr_[c] = CountsPerRad(sensors_.wheel_encoder_lines, wg);
      steer_cpr_[c] = CountsPerRad(sensors_.wheel_encoder_lines, sg);
    }
    swing_cpr_ = CountsPerRad(sensors_.swing_encoder_lines, sensors_.swing_gear_ratio);
    for (int m = 0; m < model_.n_motors; ++m) drive_unit_[m] = -1;
    for (int c = 0; c < model_.n_units; ++c) {
      const WheelUnit<double>& w = model_.desc.units[c];
      if (w.drive < 0) continue;
      drive_unit_[w.drive] = c;
      reach_m_ = std::max(reach_m_, std::hypot(w.x_m, w.y_m));
    }
    for (int j = 0; j < model_.n; ++j) {
      if (model_.full_index[j] == kFullU7) swing_ = j;
    }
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
    const double T = control_.period_s;
    if (opt_.disturbance && dist_.torque_std_Nm > 0) {
      const double phi = std::exp(-T / dist_.correlation_time_s);
      const double q = dist_.torque_std_Nm * std::sqrt(1 - phi * phi);
      for (int m = 0; m < model_.n_motors; ++m) {
        if (drive_unit_[m] >= 0) disturbance_[m] = phi * disturbance_[m] + q * rng_.Normal();
      }
    }
    for (int m = 0; m < model_.n_motors; ++m) {
      info.disturbance_Nm[m] = disturbance_[m];
      in.disturbance_Nm[m] = disturbance_[m];
    }
    for (int m = 0; m < model_.n_motors; ++m) info.readback_A[m] = ReadBackCurrent(info.current_A[m], sensors_, noise_rng_);
    Advance(in, T);
    return info;
  }

  // Integrates over `duration_s` with constant motor input.
  void Advance(const MotorInput<double>& in, double duration_s) {
    if (opt_.stiction && s_.stuck && !StaysStuck(in)) s_.stuck = false;
    const bool stuck = opt_.stiction && s_.stuck;
    std::vector<double> x = Pack(s_);
    auto rhs = [&](const std::vector<double>& y, std::vector<double>& dy, double) {
      ++evaluations_;
      if (stuck) {
        StuckDerivative(y, dy);
      } else {
        Derivative(y, in, dy);
      }
    };
    namespace ode = boost::numeric::odeint;
    auto stepper = ode::make_controlled<ode::runge_kutta_dopri5<std::vector<double>>>(opt_.abs_tol, opt_.rel_tol);
    const double t_end = t_ + duration_s;
    if (!opt_.carry_step) {
      ode::integrate_adaptive(stepper, rhs, x, t_, t_end, duration_s / 4);
    } else {
      // The step size carries over from the last period (a restart at a quarter period is rejected
      // and shrunk again every period on the stiffer robots).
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
    }
    t_ = t_end;
    const bool was_stuck = s_.stuck;
    Unpack(x, &s_);
    s_.stuck = was_stuck;
    if (opt_.stiction && !s_.stuck) {
      // Came to rest within the period and cannot break away again: stick.
      const double v_eps = 10 * kSmoothSpeed_mps;
      const Vec4<double> U = model_.C * s_.u;
      if (std::abs(U[kFullU1]) < v_eps && std::abs(U[kFullU2]) < v_eps && std::abs(U[kFullU6] * reach_m_) < v_eps &&
          StaysStuck(in)) {
        s_.stuck = true;
        for (int j = 0; j < model_.n; ++j) {
          if (j != swing_) s_.u[j] = 0;
        }
      }
    }
  }

  // Right-hand-side evaluations of the integrator since construction.
  std::uint64_t derivative_evaluations() const { return evaluations_; }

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

  // The packed state's derivative while stiction holds the body: only the load swings.
  void StuckDerivative(const std::vector<double>& y, std::vector<double>& dy) const {
    dy.assign(y.size(), 0.0);
    if (swing_ < 0) return;
    const int nu = model_.n_units;
    Configuration<double> q = ConfigurationOf(y);
    const double u7 = y[4 + 2 * nu + swing_];
    dy[3] = u7;
    dy[4 + 2 * nu + swing_] = HeldSwingAcceleration(q, u7);
    dy[4 + 2 * nu + model_.n] = -model_.desc.load.pivot_damping_Nms * u7 * u7;
  }

  // The swing's acceleration with the body held still: its equation's residual is affine in it.
  double HeldSwingAcceleration(const Configuration<double>& q, double u7) const {
    Vec4<double> u = Vec4<double>::Zero(), ud = Vec4<double>::Zero();
    u[swing_] = u7;
    const double r0 = InverseDynamics(model_, q, u, ud).residual[swing_];
    ud[swing_] = 1;
    const double r1 = InverseDynamics(model_, q, u, ud).residual[swing_];
    return -r0 / (r1 - r0);
  }

  // Whether a robot at rest stays at rest under this input (see the header comment).
  bool StaysStuck(const MotorInput<double>& in) const {
    Configuration<double> q;
    q.swing_rad = s_.swing_rad;
    for (int c = 0; c < model_.n_units; ++c) q.steer_rad[c] = s_.steer_rad[c];
    Vec4<double> u = Vec4<double>::Zero(), ud = Vec4<double>::Zero();
    if (swing_ >= 0) {
      u[swing_] = s_.u[swing_];
      ud[swing_] = HeldSwingAcceleration(q, u[swing_]);
    }
    const InverseResult<double> hold = InverseDynamics(model_, q, u, ud);
    for (int m = 0; m < model_.n_motors; ++m) {
      const int c = drive_unit_[m];
      if (c < 0) continue;
      const DriveParams<double>& d = model_.desc.drives[m];
      const WheelUnit<double>& w = model_.desc.units[c];
      // hold.torque_Nm is K_t (I_hold - I0(0)); at rest the smoothed I0(0) is the mean of the two
      // curves' intercepts, so compare against K_t I_hold directly.
      const double push = d.torque_constant_Nm_per_A * in.current_A[m] + in.disturbance_Nm[m] -
                          d.torque_constant_Nm_per_A * hold.current_A[m];
      const double coulomb = d.torque_constant_Nm_per_A * std::abs(push >= 0 ? d.noload_forward_A[0] : d.noload_reverse_A[0]);
      const double rolling = w.radius_m * w.tire.rolling_coefficient * hold.loads.unit[c].vertical_N;
      if (std::abs(push) > coulomb + rolling + d.stiction_torque_Nm) return false;
    }
    return true;
  }

  Configuration<double> ConfigurationOf(const std::vector<double>& y) const {
    Configuration<double> q;
    q.swing_rad = y[3];
    for (int c = 0; c < model_.n_units; ++c) q.steer_rad[c] = y[4 + c];
    return q;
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
  DisturbanceParams dist_;
  Rng rng_, noise_rng_;
  SimState s_;
  double t_ = 0;
  double step_ = 0;  // last proposed step [s], 0 before the first
  std::array<double, kMaxMotors> disturbance_{};
  std::array<int, kMaxMotors> drive_unit_{};  // the unit each motor drives, -1 for steer motors
  double reach_m_ = 0;                        // farthest driven wheel from G
  int swing_ = -1;                            // independent speed of the swing, -1 without a load
  std::uint64_t evaluations_ = 0;
  std::array<double, kMaxUnits> wheel_cpr_{}, steer_cpr_{};
  double swing_cpr_ = 0;
};

}  // namespace wmrid::robot
