#include "wmrid/control/controllers.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "wmrid/models/actuator.hpp"

namespace wmrid {

std::vector<std::string> ControllerNames() { return {"PD", "CPD", "FF", "CT", "JCT"}; }

ControllerKind ParseControllerKind(const std::string& name) {
  if (name == "PD") return ControllerKind::kPD;
  if (name == "CPD") return ControllerKind::kCPD;
  if (name == "FF") return ControllerKind::kFF;
  if (name == "CT") return ControllerKind::kCT;
  if (name == "JCT") return ControllerKind::kJCT;
  throw std::invalid_argument("unknown controller '" + name + "'; valid: PD, CPD, FF, CT, JCT");
}

std::string ControllerName(ControllerKind kind) {
  switch (kind) {
    case ControllerKind::kPD: return "PD";
    case ControllerKind::kCPD: return "CPD";
    case ControllerKind::kFF: return "FF";
    case ControllerKind::kCT: return "CT";
    case ControllerKind::kJCT: return "JCT";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------

void SwingPrediction::At(double t_s, double* swing_rad_out, double* swing_radps_out) const {
  if (swing_rad.empty()) {
    *swing_rad_out = *swing_radps_out = 0;
    return;
  }
  const double x = std::max(0.0, t_s / step_s);
  const std::size_t i = std::min(swing_rad.size() - 1, static_cast<std::size_t>(x));
  if (i + 1 >= swing_rad.size()) {
    *swing_rad_out = swing_rad.back();
    *swing_radps_out = swing_radps.back();
    return;
  }
  const double f = x - static_cast<double>(i);
  *swing_rad_out = swing_rad[i] + f * (swing_rad[i + 1] - swing_rad[i]);
  *swing_radps_out = swing_radps[i] + f * (swing_radps[i + 1] - swing_radps[i]);
}

SwingPrediction PredictSwing(const RobotParams<double>& p, const Reference& ref, double end_s, double step_s) {
  if (!(step_s > 0) || !(end_s >= 0)) throw std::invalid_argument("PredictSwing: bad step or end time");
  SwingPrediction out;
  out.step_s = step_s;
  if (!p.load.present) return out;
  auto accel = [&](double t, double z, double zd) {
    const DesiredState d = ref.At(t);
    const Motion<double> m{z, Vec3<double>(d.u1_mps, d.u6_radps, zd)};
    return SwingAcceleration(p, m, d.du1_mps2, d.du6_radps2);
  };
  const int n = static_cast<int>(std::ceil(end_s / step_s)) + 1;
  out.swing_rad.reserve(n);
  out.swing_radps.reserve(n);
  double z = 0, zd = 0;
  for (int i = 0; i < n; ++i) {
    out.swing_rad.push_back(z);
    out.swing_radps.push_back(zd);
    const double t = i * step_s, h = step_s;
    const double k1z = zd, k1v = accel(t, z, zd);
    const double k2z = zd + 0.5 * h * k1v, k2v = accel(t + 0.5 * h, z + 0.5 * h * k1z, k2z);
    const double k3z = zd + 0.5 * h * k2v, k3v = accel(t + 0.5 * h, z + 0.5 * h * k2z, k3z);
    const double k4z = zd + h * k3v, k4v = accel(t + h, z + h * k3z, k4z);
    z += h / 6 * (k1z + 2 * k2z + 2 * k3z + k4z);
    zd += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------

TrackingController::TrackingController(const RobotConfig& estimated, Reference reference, Gains gains)
    : est_(estimated), p_(estimated.physical), ref_(std::move(reference)), gains_(gains),
      T_(estimated.control.period_s) {
  std::string why;
  if (!p_.IsValid(&why)) throw std::invalid_argument("controller parameters: invalid value of " + why);
  if (!(T_ > 0)) throw std::invalid_argument("controller parameters: control.period_s must be > 0");
  if (!std::isfinite(gains.kp) || !std::isfinite(gains.kd)) throw std::invalid_argument("gains must be finite");
}

TrackingController::Sensed TrackingController::Sense(const ControlSample& sample) {
  const double r = p_.geometry.wheel_radius_m, b = p_.geometry.half_track_m;
  Sensed x;
  x.theta_rad[0] = sample.measurement.wheel_left_rad;
  x.theta_rad[1] = sample.measurement.wheel_right_rad;
  x.swing_rad = p_.load.present ? sample.measurement.swing_rad : 0.0;
  for (int w = 0; w < 2; ++w) {
    x.dtheta_radps[w] = have_prev_ ? (x.theta_rad[w] - prev_theta_[w]) / T_ : 0.0;
  }
  x.swing_radps = have_prev_ ? (x.swing_rad - prev_swing_) / T_ : 0.0;
  prev_theta_[0] = x.theta_rad[0];
  prev_theta_[1] = x.theta_rad[1];
  prev_swing_ = x.swing_rad;
  have_prev_ = true;
  // Eq. 3.30 inverted, on the angles (dead reckoning) and on their first differences.
  BodyFromWheelRates(p_, x.theta_rad[0], x.theta_rad[1], &x.s_m, &x.psi_rad);
  BodyFromWheelRates(p_, x.dtheta_radps[0], x.dtheta_radps[1], &x.u1_mps, &x.u6_radps);

  const DesiredState d = ref_.At(sample.t_s);
  const DesiredState dp = ref_.At(sample.t_s - T_);
  x.s_d_m = d.s_m;
  x.psi_d_rad = d.psi_rad;
  x.u1_d_mps = (d.s_m - dp.s_m) / T_;
  x.u6_d_radps = (d.psi_rad - dp.psi_rad) / T_;
  x.theta_d_rad[0] = (d.s_m - b * d.psi_rad) / r;
  x.theta_d_rad[1] = (d.s_m + b * d.psi_rad) / r;
  x.dtheta_d_radps[0] = (x.u1_d_mps - b * x.u6_d_radps) / r;
  x.dtheta_d_radps[1] = (x.u1_d_mps + b * x.u6_d_radps) / r;
  return x;
}

void TrackingController::TorqueToCurrent(const Sensed& x, const double tau_Nm[2], double current_A[2]) const {
  const double r = p_.geometry.wheel_radius_m;
  current_A[0] = tau_Nm[0] / p_.left.torque_constant_Nm_per_A + detail::NoLoadCurrent(p_.left, x.dtheta_radps[0], r);
  current_A[1] = tau_Nm[1] / p_.right.torque_constant_Nm_per_A + detail::NoLoadCurrent(p_.right, x.dtheta_radps[1], r);
}

DacCommand TrackingController::CurrentToDac(double current_left_A, double current_right_A) {
  const double range = est_.sensors.dac_range_V;
  double v[2] = {AmplifierVoltage(p_.left, current_left_A), AmplifierVoltage(p_.right, current_right_A)};
  bool clamped = false;
  for (double& x : v) {
    if (!std::isfinite(x)) x = 0;
    if (std::abs(x) > range) {
      x = std::copysign(range, x);
      clamped = true;
    }
  }
  clamped_samples_ += clamped;
  return {v[0], v[1]};
}

void TrackingController::JointPdTorque(const Sensed& x, double tau_Nm[2]) const {
  for (int w = 0; w < 2; ++w) {
    tau_Nm[w] = gains_.kp * (x.theta_d_rad[w] - x.theta_rad[w]) + gains_.kd * (x.dtheta_d_radps[w] - x.dtheta_radps[w]);
  }
}

DacCommand PdController::Update(const ControlSample& sample) {
  const Sensed x = Sense(sample);
  double tau[2], cur[2];
  JointPdTorque(x, tau);
  TorqueToCurrent(x, tau, cur);
  return CurrentToDac(cur[0], cur[1]);
}

DacCommand CartesianPdController::Update(const ControlSample& sample) {
  const Sensed x = Sense(sample);
  const double r = p_.geometry.wheel_radius_m, b = p_.geometry.half_track_m;
  // Cartesian stiffness J^-T K J^-1 = K diag(2 / r^2, 2 b^2 / r^2): the joint gains, reflected.
  const double c1 = 2 / (r * r) * (gains_.kp * (x.s_d_m - x.s_m) + gains_.kd * (x.u1_d_mps - x.u1_mps));
  const double c6 = 2 * b * b / (r * r) *
                    (gains_.kp * (x.psi_d_rad - x.psi_rad) + gains_.kd * (x.u6_d_radps - x.u6_radps));
  // tau = J' c (Eq. 4.5), J = [r/2 r/2; -r/(2b) r/(2b)].
  const double tau[2] = {r / 2 * c1 - r / (2 * b) * c6, r / 2 * c1 + r / (2 * b) * c6};
  double cur[2];
  TorqueToCurrent(x, tau, cur);
  return CurrentToDac(cur[0], cur[1]);
}

// ---------------------------------------------------------------------------------------------

FeedForwardTable MakeFeedForwardTable(const RobotConfig& estimated, const Reference& ref, int samples) {
  if (samples < 1) throw std::invalid_argument("MakeFeedForwardTable: samples must be >= 1");
  const RobotParams<double>& p = estimated.physical;
  const double T = estimated.control.period_s;
  const SwingPrediction swing = PredictSwing(p, ref, samples * T + T);
  auto current = [&](double t, double* il, double* ir) {
    const DesiredState d = ref.At(t);
    double z, zd;
    swing.At(t, &z, &zd);
    const Motion<double> m{z, Vec3<double>(d.u1_mps, d.u6_radps, zd)};
    const double zdd = SwingAcceleration(p, m, d.du1_mps2, d.du6_radps2);
    const InverseResult<double> inv = InverseDynamics(p, m, Vec3<double>(d.du1_mps2, d.du6_radps2, zdd));
    *il = inv.current_left_A;
    *ir = inv.current_right_A;
  };
  FeedForwardTable tab;
  const double range = estimated.sensors.dac_range_V;
  for (int k = 0; k < samples; ++k) {
    const double t = k * T;
    // The mean over the hold (Simpson): what a zero-order hold should apply over the period.
    double l0, r0, lm, rm, l1, r1;
    current(t, &l0, &r0);
    current(t + T / 2, &lm, &rm);
    current(t + T, &l1, &r1);
    const double il = (l0 + 4 * lm + l1) / 6, ir = (r0 + 4 * rm + r1) / 6;
    double vl = AmplifierVoltage(p.left, il), vr = AmplifierVoltage(p.right, ir);
    const bool clamp = std::abs(vl) > range || std::abs(vr) > range;
    vl = std::clamp(vl, -range, range);
    vr = std::clamp(vr, -range, range);
    tab.clamped_rows += clamp;
    tab.t_s.push_back(t);
    tab.current_left_A.push_back(il);
    tab.current_right_A.push_back(ir);
    tab.dac_left_V.push_back(vl);
    tab.dac_right_V.push_back(vr);
  }
  return tab;
}

FeedForwardController::FeedForwardController(const RobotConfig& estimated, Reference reference, Gains gains,
                                             int samples)
    : TrackingController(estimated, std::move(reference), gains),
      table_(MakeFeedForwardTable(estimated, ref_, samples)) {}

DacCommand FeedForwardController::Update(const ControlSample& sample) {
  const Sensed x = Sense(sample);
  const std::size_t k = std::min(table_.t_s.size() - 1, static_cast<std::size_t>(std::max(0, sample.k)));
  double tau[2];
  JointPdTorque(x, tau);
  // Table volts plus the PD's current through the amplifier's gain (Eqs. 4.10, 4.11).
  const double il = AmplifierCurrent(p_.left, table_.dac_left_V[k]) + tau[0] / p_.left.torque_constant_Nm_per_A;
  const double ir = AmplifierCurrent(p_.right, table_.dac_right_V[k]) + tau[1] / p_.right.torque_constant_Nm_per_A;
  return CurrentToDac(il, ir);
}

// ---------------------------------------------------------------------------------------------

void ComputedTorqueController::HoldAcceleration(double t_s, double* du1_mps2, double* du6_radps2) const {
  const DesiredState a = ref_.At(t_s), b = ref_.At(t_s + T_);
  *du1_mps2 = (b.u1_mps - a.u1_mps) / T_;
  *du6_radps2 = (b.u6_radps - a.u6_radps) / T_;
}

DacCommand ComputedTorqueController::Command(const Sensed& x, double du1_mps2, double du6_radps2) {
  const Motion<double> m{x.swing_rad, Vec3<double>(x.u1_mps, x.u6_radps, x.swing_radps)};
  const double zdd = SwingAcceleration(p_, m, du1_mps2, du6_radps2);
  const InverseResult<double> inv = InverseDynamics(p_, m, Vec3<double>(du1_mps2, du6_radps2, zdd));
  return CurrentToDac(inv.current_left_A, inv.current_right_A);
}

DacCommand ComputedTorqueController::Update(const ControlSample& sample) {
  const Sensed x = Sense(sample);
  double a1, a6;
  HoldAcceleration(sample.t_s, &a1, &a6);
  const double du1 = a1 + gains_.kd * (x.u1_d_mps - x.u1_mps) + gains_.kp * (x.s_d_m - x.s_m);
  const double du6 = a6 + gains_.kd * (x.u6_d_radps - x.u6_radps) + gains_.kp * (x.psi_d_rad - x.psi_rad);
  return Command(x, du1, du6);
}

DacCommand JointComputedTorqueController::Update(const ControlSample& sample) {
  const Sensed x = Sense(sample);
  const double r = p_.geometry.wheel_radius_m, b = p_.geometry.half_track_m;
  double a1, a6;
  HoldAcceleration(sample.t_s, &a1, &a6);
  const double dd_d[2] = {(a1 - b * a6) / r, (a1 + b * a6) / r};
  double dd[2];
  for (int w = 0; w < 2; ++w) {
    dd[w] = dd_d[w] + gains_.kd * (x.dtheta_d_radps[w] - x.dtheta_radps[w]) +
            gains_.kp * (x.theta_d_rad[w] - x.theta_rad[w]);
  }
  return Command(x, r * (dd[0] + dd[1]) / 2, r * (dd[1] - dd[0]) / (2 * b));
}

DesiredColumns MakeDesiredColumns(const Reference& reference, double period_s, int samples) {
  DesiredColumns d;
  for (int k = 0; k < samples; ++k) {
    const DesiredState x = reference.At(k * period_s);
    d.s_m.push_back(x.s_m);
    d.psi_rad.push_back(x.psi_rad);
    d.u1_mps.push_back(x.u1_mps);
    d.u6_radps.push_back(x.u6_radps);
  }
  return d;
}

std::unique_ptr<TrackingController> MakeController(ControllerKind kind, const RobotConfig& estimated,
                                                   const Reference& reference, Gains gains, int samples) {
  switch (kind) {
    case ControllerKind::kPD: return std::make_unique<PdController>(estimated, reference, gains);
    case ControllerKind::kCPD: return std::make_unique<CartesianPdController>(estimated, reference, gains);
    case ControllerKind::kFF: return std::make_unique<FeedForwardController>(estimated, reference, gains, samples);
    case ControllerKind::kCT: return std::make_unique<ComputedTorqueController>(estimated, reference, gains);
    case ControllerKind::kJCT: return std::make_unique<JointComputedTorqueController>(estimated, reference, gains);
  }
  throw std::invalid_argument("MakeController: unknown kind");
}

}  // namespace wmrid
