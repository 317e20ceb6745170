// The trajectory-tracking controllers of Chapter 4 (DESIGN.md §6), each built from an
// *estimated* parameter set, separate from the plant's:
//
//   PD   independent-joint PD (Eq. 4.1):        tau_w = Kp e_theta + Kd e_thetadot   per wheel
//   CPD  Cartesian PD (Eqs. 4.3-4.7):           c = Kc (Kp e_s + Kd e_u), tau = J' c
//   FF   off-line feed-forward table from the inverse dynamics of the desired motion
//        (Eqs. 4.9, 4.12) plus the independent-joint PD (Eqs. 4.10, 4.11)
//   CT   Cartesian computed torque (Eqs. 4.13, 4.14): u_dot = u_dot_d + Kd e_u + Kp e_s, then
//        the on-line inverse dynamics with dynamic wheel loads and tire friction; with a load,
//        zeta from the swing encoder, zeta_dot by first difference, zeta_ddot from the load's
//        own equation (SwingAcceleration) for the resolved accelerations (§4.4.1, §7.3.4)
//   JCT  joint-level computed torque (Eqs. 4.15, 4.16): theta_ddot = theta_ddot_d + Kd e + Kp e
//        per wheel, mapped through the Jacobian into the same inverse dynamics
//
// Every controller reads the quantized encoder angles and forms speeds by first differences at
// the control rate (§7.3.2), as the thesis's software did; the desired speed it compares against
// is the same first difference of the desired positions, so a constant lag of T/2 in the estimate
// does not become a tracking error. The feed-forward terms are matched to the zero-order hold:
// FF's table holds the mean of the inverse-dynamics current over each period, and CT's desired
// acceleration over a period is the change of desired speed across it divided by T.
//
// Torque becomes current through K_t plus the no-load current I0 at the measured wheel speed
// (InverseDynamics for FF/CT, which includes I0), current becomes DAC volts through the inverse
// amplifier line (AmplifierVoltage), clamped at +-dac_range_V of the estimated set (10 V).
//
// For this robot the Jacobian J: thetadot -> (u1, u6) is constant, so CPD with Kc = J^-T J^-1
// (the joint gains reflected into Cartesian space) is the PD exactly, and JCT the CT exactly; the
// thesis saw no difference either (§8.1). They are kept as the separate structures of Ch. 4.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "wmrid/control/reference.hpp"
#include "wmrid/control/runner.hpp"
#include "wmrid/models/dynamics.hpp"

namespace wmrid {

// One set of numbers for every controller (§8.2.2), Kd / Kp = 0.5 as the thesis kept it:
//   PD, FF's PD:  Kp [N m per rad of wheel angle], Kd [N m s per rad] on each wheel's torque;
//   CPD:          the same reflected through the Jacobian (see above);
//   CT:           Kp [1/s^2], Kd [1/s] in the resolved generalised acceleration (Eq. 4.13);
//   JCT:          Kp [1/s^2], Kd [1/s] in the resolved joint acceleration (Eq. 4.15).
struct Gains {
  double kp = 0;
  double kd = 0;
};

// Chosen as §8.2.2 did: the PD tuned for minimum RMS path-length error on SL_1 on the nominal
// model, Kd / Kp = 0.5 held fixed, among gains that do not ring into the DAC clamp on the model
// or on the model with 20 % lighter inertias (tuning.hpp says why). Found by
//   wmrid tune-gains --params datasets/concic3/nominal.yaml --trajectory SL_1
// which reported Kp = 15.2423 N m/rad, Kd = 7.62114 N m s/rad, RMS path error 0.0013985 m
// (82 runs; without the admissibility check the minimum sits at Kp = 19, where the 10 Hz loop is
// linearly unstable and only friction holds the limit cycle).
inline constexpr Gains kThesisGains{15.2423, 7.62114};

enum class ControllerKind { kPD, kCPD, kFF, kCT, kJCT };

// "PD", "CPD", "FF", "CT", "JCT"; an unknown name throws std::invalid_argument listing them.
ControllerKind ParseControllerKind(const std::string& name);
std::string ControllerName(ControllerKind kind);
std::vector<std::string> ControllerNames();

// What every controller has: its estimated model, the reference, the gains, the measurement
// history for first differences, and the DAC clamp.
class TrackingController : public Controller {
 public:
  // Throws std::invalid_argument if `estimated` is invalid or the period is not positive.
  TrackingController(const RobotConfig& estimated, Reference reference, Gains gains);
  int clamped_samples() const { return clamped_samples_; }  // samples with a command at +-range
  const RobotConfig& estimated() const { return est_; }
  const Reference& reference() const { return ref_; }

 protected:
  // Measured and desired kinematics at a sample, from the encoders (first differences).
  struct Sensed {
    double theta_rad[2];          // left, right wheel angle
    double dtheta_radps[2];       // first difference
    double s_m, psi_rad;          // dead reckoning: s = r (thL + thR) / 2, psi = r (thR - thL) / (2 b)
    double u1_mps, u6_radps;      // first differences of s, psi
    double swing_rad, swing_radps;
    // desired at this sample, with speeds as the same first difference of desired positions
    double theta_d_rad[2], dtheta_d_radps[2];
    double s_d_m, psi_d_rad, u1_d_mps, u6_d_radps;
  };
  Sensed Sense(const ControlSample& sample);
  // Wheel torques [N m] to currents: tau / K_t + I0(measured wheel speed).
  void TorqueToCurrent(const Sensed& x, const double tau_Nm[2], double current_A[2]) const;
  // Currents to clamped DAC volts through the inverse amplifier line.
  DacCommand CurrentToDac(double current_left_A, double current_right_A);
  // Independent-joint PD torques (Eq. 4.1) [N m].
  void JointPdTorque(const Sensed& x, double tau_Nm[2]) const;

  RobotConfig est_;
  RobotParams<double> p_;
  Reference ref_;
  Gains gains_;
  double T_;

 private:
  bool have_prev_ = false;
  double prev_theta_[2] = {0, 0}, prev_swing_ = 0;
  int clamped_samples_ = 0;
};

class PdController : public TrackingController {
 public:
  using TrackingController::TrackingController;
  std::string Name() const override { return "PD"; }
  DacCommand Update(const ControlSample& sample) override;
};

class CartesianPdController : public TrackingController {
 public:
  using TrackingController::TrackingController;
  std::string Name() const override { return "CPD"; }
  DacCommand Update(const ControlSample& sample) override;
};

// The off-line part of FF: per control period, the mean over the hold of the inverse-dynamics
// currents for the desired motion (with the swing predicted from the load's own equation), and
// the DAC volts that ask for them (clamped to the DAC range).
struct FeedForwardTable {
  std::vector<double> t_s, current_left_A, current_right_A, dac_left_V, dac_right_V;
  int clamped_rows = 0;
};
FeedForwardTable MakeFeedForwardTable(const RobotConfig& estimated, const Reference& reference,
                                      int samples);

class FeedForwardController : public TrackingController {
 public:
  // The table covers `samples` periods; after it the last row is held.
  FeedForwardController(const RobotConfig& estimated, Reference reference, Gains gains, int samples);
  std::string Name() const override { return "FF"; }
  DacCommand Update(const ControlSample& sample) override;
  const FeedForwardTable& table() const { return table_; }

 private:
  FeedForwardTable table_;
};

class ComputedTorqueController : public TrackingController {
 public:
  using TrackingController::TrackingController;
  std::string Name() const override { return "CT"; }
  DacCommand Update(const ControlSample& sample) override;

 protected:
  // Inverse dynamics at the sensed state for resolved accelerations (u1_dot, u6_dot).
  DacCommand Command(const Sensed& x, double du1_mps2, double du6_radps2);
  // Mean desired acceleration over the coming hold: (u_d((k+1) T) - u_d(k T)) / T.
  void HoldAcceleration(double t_s, double* du1_mps2, double* du6_radps2) const;
};

class JointComputedTorqueController : public ComputedTorqueController {
 public:
  using ComputedTorqueController::ComputedTorqueController;
  std::string Name() const override { return "JCT"; }
  DacCommand Update(const ControlSample& sample) override;
};

// The controller of `kind`; `samples` sizes FF's table.
std::unique_ptr<TrackingController> MakeController(ControllerKind kind, const RobotConfig& estimated,
                                                   const Reference& reference, Gains gains,
                                                   int samples);

// The desired columns of a run log (DESIGN.md §4): the reference at k T for k < samples.
DesiredColumns MakeDesiredColumns(const Reference& reference, double period_s, int samples);

// Predicted swing of the load under the desired motion (the load's own equation, RK4 at
// step_s, from rest at zeta = 0): zeta and zeta_dot at t = 0, step, 2 step, ... up to end_s.
struct SwingPrediction {
  double step_s = 0;
  std::vector<double> swing_rad, swing_radps;
  // Linear interpolation (the step is small against the swing period).
  void At(double t_s, double* swing_rad_out, double* swing_radps_out) const;
};
SwingPrediction PredictSwing(const RobotParams<double>& p, const Reference& reference, double end_s,
                             double step_s = 0.005);

}  // namespace wmrid
