// The plant simulator: the continuous CONCIC III model driven through its actuator chain and read
// through its sensors, one control period at a time (DESIGN.md §2, thesis §6.2, §7.3).
//
// Between control samples the DAC voltage is held (zero-order hold), so the amplifier current is
// constant and the model is integrated with Boost.Odeint's adaptive Dormand-Prince RK45, as the
// thesis integrated its plant. A floor-disturbance torque per wheel (first-order Gauss-Markov,
// held over each period) is drawn from a seeded Rng, so a seed gives the same bits every time.
//
// Stiction (§6.2, 0.05 N m breakaway): a vehicle at rest stays at rest while, on each wheel, the
// motor and floor torque beyond what holding still needs is within the static friction: the
// kinetic actuator friction at zero speed, the tire rolling friction and the stiction torque.
// While stuck, only the load swings. Models that are differentiated never see this switch.
#pragma once

#include <array>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <cstdint>

#include "wmrid/models/actuator.hpp"
#include "wmrid/models/dynamics.hpp"
#include "wmrid/models/rng.hpp"
#include "wmrid/models/sensors.hpp"

namespace wmrid {

struct PlantState {
  double x_m = 0, y_m = 0, psi_rad = 0;      // floor pose of G
  double s_m = 0;                            // path length, integral of u1
  double theta_left_rad = 0, theta_right_rad = 0;
  double swing_rad = 0;
  double u1_mps = 0, u6_radps = 0, u7_radps = 0;
  bool stuck = true;                         // held by stiction
};

struct PlantOptions {
  double abs_tol = 1e-9;
  double rel_tol = 1e-9;
  bool stiction = true;
  bool disturbance = true;                   // use config.disturbance (it may still be 0)
};

// What the controller can read at a sample time.
struct PlantMeasurement {
  double wheel_left_rad, wheel_right_rad;    // quantized encoder angles
  double swing_rad;                          // quantized swing angle (0 without a load)
};

// What one control period did.
struct PlantStepInfo {
  double dac_left_V, dac_right_V;            // the quantized voltages actually written
  double current_left_A, current_right_A;    // amplifier output (after the peak clamp)
  double readback_left_A, readback_right_A;  // what the read-back pins report (16-sample mean)
  bool peak_clamped = false;                 // a command asked for more than the peak current
  bool over_continuous = false;              // |I| above the continuous limit
  double disturbance_left_Nm = 0, disturbance_right_Nm = 0;
};

class Plant {
 public:
  using OdeState = std::array<double, 10>;

  Plant(const RobotConfig& config, std::uint64_t seed, PlantOptions options = {})
      : cfg_(config), p_(config.physical), opt_(options), rng_(seed ^ 0x5eed0fa11ULL),
        noise_rng_(seed ^ 0xc0ffee5eedULL) {
    wheel_cpr_ = CountsPerRad(cfg_.sensors.wheel_encoder_lines, Value(p_.left.gear_ratio));
    swing_cpr_ = CountsPerRad(cfg_.sensors.swing_encoder_lines, cfg_.sensors.swing_gear_ratio);
  }

  void Reset(const PlantState& s) {
    s_ = s;
    t_ = 0;
  }
  const PlantState& state() const { return s_; }
  double time() const { return t_; }
  const RobotConfig& config() const { return cfg_; }
  // Right-hand-side evaluations of the adaptive integrator since construction: the work the
  // step-size control did (tests bound it instead of timing the plant).
  std::uint64_t derivative_evaluations() const { return evaluations_; }

  PlantMeasurement Measure() const {
    PlantMeasurement m;
    m.wheel_left_rad = QuantizeAngle(s_.theta_left_rad, wheel_cpr_);
    m.wheel_right_rad = QuantizeAngle(s_.theta_right_rad, wheel_cpr_);
    m.swing_rad = p_.load.present ? QuantizeAngle(s_.swing_rad, swing_cpr_) : 0.0;
    return m;
  }

  // Writes the two DAC voltages, holds them for one control period and integrates the plant.
  PlantStepInfo Step(double dac_left_V, double dac_right_V) {
    const double T = cfg_.control.period_s;
    PlantStepInfo info;
    info.dac_left_V = QuantizeDac(dac_left_V, cfg_.sensors.dac_bits, cfg_.sensors.dac_range_V);
    info.dac_right_V = QuantizeDac(dac_right_V, cfg_.sensors.dac_bits, cfg_.sensors.dac_range_V);
    const double raw_l = p_.left.amplifier_gain_A_per_V * info.dac_left_V + p_.left.amplifier_offset_A;
    const double raw_r = p_.right.amplifier_gain_A_per_V * info.dac_right_V + p_.right.amplifier_offset_A;
    info.current_left_A = AmplifierCurrent(p_.left, info.dac_left_V);
    info.current_right_A = AmplifierCurrent(p_.right, info.dac_right_V);
    info.peak_clamped = raw_l != info.current_left_A || raw_r != info.current_right_A;
    info.over_continuous = std::abs(info.current_left_A) > p_.left.continuous_current_A ||
                           std::abs(info.current_right_A) > p_.right.continuous_current_A;
    if (opt_.disturbance && cfg_.disturbance.torque_std_Nm > 0) {
      const double phi = std::exp(-T / cfg_.disturbance.correlation_time_s);
      const double q = cfg_.disturbance.torque_std_Nm * std::sqrt(1 - phi * phi);
      dist_l_ = phi * dist_l_ + q * rng_.Normal();
      dist_r_ = phi * dist_r_ + q * rng_.Normal();
    }
    info.disturbance_left_Nm = dist_l_;
    info.disturbance_right_Nm = dist_r_;
    info.readback_left_A = ReadBackCurrent(info.current_left_A, cfg_.sensors, noise_rng_);
    info.readback_right_A = ReadBackCurrent(info.current_right_A, cfg_.sensors, noise_rng_);

    DriveInput<double> in{info.current_left_A, info.current_right_A, dist_l_, dist_r_};
    Advance(in, T);
    return info;
  }

  // Integrates the plant over `duration_s` with constant drive input (no sensor, no DAC).
  void Advance(const DriveInput<double>& in, double duration_s) {
    if (opt_.stiction && s_.stuck && !StaysStuck(in)) s_.stuck = false;
    OdeState x = Pack(s_);
    const bool stuck = opt_.stiction && s_.stuck;
    auto rhs = [&](const OdeState& y, OdeState& dy, double) {
      ++evaluations_;
      Derivative(y, in, stuck, dy);
    };
    namespace ode = boost::numeric::odeint;
    auto stepper = ode::make_controlled<ode::runge_kutta_dopri5<OdeState>>(opt_.abs_tol, opt_.rel_tol);
    ode::integrate_adaptive(stepper, rhs, x, t_, t_ + duration_s, duration_s / 4);
    t_ += duration_s;
    const bool was_stuck = s_.stuck;
    Unpack(x, &s_);
    s_.stuck = was_stuck;
    if (opt_.stiction && !s_.stuck) {
      // Came to rest within the period and cannot break away again: stick.
      const double v_eps = 10 * kSmoothSpeed_mps;
      if (std::abs(s_.u1_mps) < v_eps &&
          std::abs(s_.u6_radps * Value(p_.geometry.half_track_m)) < v_eps && StaysStuck(in)) {
        s_.stuck = true;
        s_.u1_mps = s_.u6_radps = 0;
      }
    }
  }

  // Time derivative of the packed state for a constant input.
  void Derivative(const OdeState& y, const DriveInput<double>& in, bool stuck, OdeState& dy) const {
    const double u1 = y[7], u6 = y[8], u7 = y[9];
    const WheelRates<double> w = WheelRatesFromBody(p_, u1, u6);
    dy[0] = u1 * std::cos(y[2]);
    dy[1] = u1 * std::sin(y[2]);
    dy[2] = u6;
    dy[3] = u1;
    dy[4] = w.left_radps;
    dy[5] = w.right_radps;
    dy[6] = u7;
    Motion<double> m{y[6], Vec3<double>(u1, u6, u7)};
    if (stuck) {
      dy[7] = dy[8] = 0;
      dy[9] = SwingAcceleration(p_, m, 0.0, 0.0);
      return;
    }
    const Vec3<double> ud = ForwardDynamics(p_, m, in);
    dy[7] = ud[0];
    dy[8] = ud[1];
    dy[9] = ud[2];
  }

 private:
  static OdeState Pack(const PlantState& s) {
    return {s.x_m, s.y_m, s.psi_rad, s.s_m, s.theta_left_rad, s.theta_right_rad, s.swing_rad,
            s.u1_mps, s.u6_radps, s.u7_radps};
  }
  static void Unpack(const OdeState& x, PlantState* s) {
    s->x_m = x[0];
    s->y_m = x[1];
    s->psi_rad = x[2];
    s->s_m = x[3];
    s->theta_left_rad = x[4];
    s->theta_right_rad = x[5];
    s->swing_rad = x[6];
    s->u1_mps = x[7];
    s->u6_radps = x[8];
    s->u7_radps = x[9];
  }

  // Whether a vehicle at rest stays at rest under this input (see the header comment).
  bool StaysStuck(const DriveInput<double>& in) const {
    Motion<double> m{s_.swing_rad, Vec3<double>(0, 0, s_.u7_radps)};
    const double ud7 = SwingAcceleration(p_, m, 0.0, 0.0);
    const InverseResult<double> hold = InverseDynamics(p_, m, Vec3<double>(0, 0, ud7));
    const double r = Value(p_.geometry.wheel_radius_m);
    auto ok = [&](const DriveParams<double>& d, double current, double dist, double hold_torque, double q3) {
      const double push = d.torque_constant_Nm_per_A * current + dist - hold_torque;
      const double coulomb = d.torque_constant_Nm_per_A *
                             std::abs(push >= 0 ? d.noload_forward_A[0] : d.noload_reverse_A[0]);
      const double rolling = r * p_.tire.rolling_coefficient * q3;
      return std::abs(push) <= coulomb + rolling + d.stiction_torque_Nm;
    };
    // hold.torque_* is K_t (I_hold - I0(0)); at rest the smoothed I0(0) is the mean of the two
    // curves' intercepts, so compare against K_t I_hold directly.
    const double hold_l = p_.left.torque_constant_Nm_per_A * hold.current_left_A;
    const double hold_r = p_.right.torque_constant_Nm_per_A * hold.current_right_A;
    return ok(p_.left, in.current_left_A, in.disturbance_left_Nm, hold_l, hold.loads.vertical_left_N) &&
           ok(p_.right, in.current_right_A, in.disturbance_right_Nm, hold_r, hold.loads.vertical_right_N);
  }

  RobotConfig cfg_;
  RobotParams<double> p_;
  PlantOptions opt_;
  Rng rng_, noise_rng_;
  PlantState s_;
  double t_ = 0;
  double dist_l_ = 0, dist_r_ = 0;
  double wheel_cpr_ = 0, swing_cpr_ = 0;
  std::uint64_t evaluations_ = 0;
};

}  // namespace wmrid
