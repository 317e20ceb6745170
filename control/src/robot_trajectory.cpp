#include "wmrid/control/robot_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "wmrid/models/actuator.hpp"

namespace wmrid::control {
namespace {

using robot::Vec4;
constexpr double kQuarterTurn_rad = 1.5707963267948966;

// Index of independent speed `full` (robot::kFullU*), or -1 when the model keeps it dependent.
int IndependentIndex(const robot::RobotModel<double>& m, int full) {
  for (int j = 0; j < m.n; ++j)
    if (m.full_index[j] == full) return j;
  return -1;
}

// Whether the body's lateral speed is an independent speed a motor acts on (the omni).
bool DrivesLateral(const robot::RobotModel<double>& m) {
  const int j = IndependentIndex(m, robot::kFullU2);
  return j >= 0 && m.actuated[j];
}

bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() > tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

}  // namespace

std::vector<std::string> RobotTrajectoryNames(const robot::RobotModel<double>& model) {
  std::vector<std::string> out = PresetNames();
  if (DrivesLateral(model)) {
    for (const auto& p : PresetNames()) out.push_back(p + "_lateral");
    for (const auto& p : PresetNames()) out.push_back(p + "_spin");
  }
  return out;
}

std::vector<std::string> DefaultRobotTrajectories(const robot::RobotModel<double>& model) {
  std::vector<std::string> out = {"SL_1", "LC_1"};
  if (DrivesLateral(model)) {
    out.push_back("LC_1_lateral");
    out.push_back("SL_1_spin");
  }
  return out;
}

RobotTrajectorySpec ParseRobotTrajectory(const std::string& name, const robot::RobotModel<double>& model) {
  const std::vector<std::string> valid = RobotTrajectoryNames(model);
  if (std::find(valid.begin(), valid.end(), name) == valid.end()) {
    std::string list;
    for (const auto& v : valid) list += (list.empty() ? "" : ", ") + v;
    throw std::invalid_argument("unknown trajectory '" + name + "' for robot '" + model.desc.name + "'; valid: " + list);
  }
  RobotTrajectorySpec s;
  s.name = name;
  s.path = name;
  if (EndsWith(name, "_lateral")) {
    s.path = name.substr(0, name.size() - 8);
    s.heading = HeadingLaw::kConstant;
  } else if (EndsWith(name, "_spin")) {
    s.path = name.substr(0, name.size() - 5);
    s.heading = HeadingLaw::kSpin;
    s.spin_rad = kQuarterTurn_rad;
  }
  return s;
}

RobotReference::RobotReference(const robot::RobotModel<double>& model, RobotTrajectorySpec spec)
    : model_(model), spec_(std::move(spec)), path_(MakePreset(spec_.path)) {
  if (model_.desc.load.present) {
    throw std::invalid_argument("robot '" + model_.desc.name +
                                "' carries a load: control on a description does not predict the swing yet");
  }
  const int j1 = IndependentIndex(model_, robot::kFullU1), j6 = IndependentIndex(model_, robot::kFullU6);
  if (IndependentIndex(model_, robot::kFullU2) < 0) {
    // u2 = C(u2, u1) u1 + C(u2, u6) u6: the point x_P = -C(u2, u6) has no lateral speed if C(u2, u1) = 0.
    if (j1 < 0 || std::abs(model_.C(robot::kFullU2, j1)) > 1e-12) {
      throw std::invalid_argument("robot '" + model_.desc.name +
                                  "': no point of its n1 axis moves without lateral speed, so it cannot follow a path");
    }
    x_p_ = j6 >= 0 ? -model_.C(robot::kFullU2, j6) : 0.0;
  }
  if (spec_.heading != HeadingLaw::kTangent && !DrivesLateral(model_)) {
    throw std::invalid_argument("trajectory '" + spec_.name + "': robot '" + model_.desc.name +
                                "' has no driven lateral speed, so it cannot move with a heading other than the path's");
  }
  if (spec_.heading == HeadingLaw::kSpin) spin_per_m_ = spec_.spin_rad / path_.path_length_m();
}

double SteadySteer(const robot::RobotModel<double>& model, int c, const Vec4<double>& U, double fallback) {
  const auto& w = model.desc.units[static_cast<std::size_t>(c)];
  const double vx = U[robot::kFullU1] - w.y_m * U[robot::kFullU6];
  const double vy = U[robot::kFullU2] + w.x_m * U[robot::kFullU6];
  const double speed = std::hypot(vx, vy);
  if (!(speed > 1e-12)) return fallback;
  const double ratio = std::clamp(w.offset_m * U[robot::kFullU6] / speed, -1.0, 1.0);
  return std::atan2(vy, vx) - std::asin(ratio);
}

robot::Configuration<double> DesiredConfiguration(const RobotDesired& d) {
  robot::Configuration<double> q;
  q.steer_rad = d.steer_rad;
  return q;
}

RobotDesired RobotReference::At(double t_s) const {
  const DesiredState p = Evaluate(path_, t_s);
  RobotDesired d;
  d.t_s = t_s;
  // Heading of the body and its derivatives; its rate per unit path length (for the direction).
  double psi = 0, dpsi = 0, ddpsi = 0, dpsi_ds = 0;
  const double kappa = p.u1_mps > 1e-9 ? p.u6_radps / p.u1_mps : 0.0;
  switch (spec_.heading) {
    case HeadingLaw::kTangent:
      psi = p.psi_rad, dpsi = p.u6_radps, ddpsi = p.du6_radps2, dpsi_ds = kappa;
      break;
    case HeadingLaw::kConstant: break;
    case HeadingLaw::kSpin:
      psi = spin_per_m_ * p.s_m, dpsi = spin_per_m_ * p.u1_mps, ddpsi = spin_per_m_ * p.du1_mps2, dpsi_ds = spin_per_m_;
      break;
  }
  const double cp = std::cos(p.psi_rad), sp = std::sin(p.psi_rad);
  const double cb = std::cos(psi), sb = std::sin(psi);
  const double vx = p.u1_mps * cp, vy = p.u1_mps * sp;                          // v_P, floor
  const double ax = p.du1_mps2 * cp - p.u1_mps * p.u6_radps * sp;                 // a_P, floor
  const double ay = p.du1_mps2 * sp + p.u1_mps * p.u6_radps * cp;
  const double bvx = cb * vx + sb * vy, bvy = -sb * vx + cb * vy;                 // R^T v_P
  const double bax = cb * ax + sb * ay, bay = -sb * ax + cb * ay;                 // R^T a_P
  d.U[robot::kFullU1] = bvx;
  d.U[robot::kFullU2] = bvy - x_p_ * dpsi;
  d.U[robot::kFullU6] = dpsi;
  d.dU[robot::kFullU1] = bax + dpsi * bvy;
  d.dU[robot::kFullU2] = bay - dpsi * bvx - x_p_ * ddpsi;
  d.dU[robot::kFullU6] = ddpsi;
  for (int j = 0; j < model_.n; ++j) {
    d.u[j] = d.U[model_.full_index[j]];
    d.du[j] = d.dU[model_.full_index[j]];
  }
  d.psi_rad = psi;
  // The path is P's from (x_P, 0), so that G starts at the origin.
  d.x_m = p.x_m + x_p_ - cb * x_p_;
  d.y_m = p.y_m - sb * x_p_;
  d.s_m = p.s_m;
  d.ds_mps = p.u1_mps;
  d.course_rad = p.psi_rad - psi;
  // The direction of U per unit path speed, defined at rest too.
  Vec4<double> dir = Vec4<double>::Zero();
  dir[robot::kFullU1] = std::cos(d.course_rad);
  dir[robot::kFullU2] = std::sin(d.course_rad) - x_p_ * dpsi_ds;
  dir[robot::kFullU6] = dpsi_ds;
  for (int c = 0; c < model_.n_units; ++c) {
    if (robot::IsSteered(model_.desc.units[static_cast<std::size_t>(c)].type)) d.steer_rad[c] = SteadySteer(model_, c, dir);
  }
  return d;
}

RobotFeasibility CheckRobotFeasibility(const robot::RobotModel<double>& model, const RobotReference& ref,
                                       const RobotFeasibilityOptions& o) {
  if (!(o.step_s > 0) || !(o.friction_coefficient > 0) || !(o.steer_rate_limit_radps > 0)) {
    throw std::invalid_argument("CheckRobotFeasibility: step, friction coefficient and steer rate limit must be > 0");
  }
  RobotFeasibility f;
  const auto& desc = model.desc;
  f.motors = desc.drive_names;
  for (const auto& u : desc.units) f.units.push_back(u.name);
  f.peak_current_A.assign(desc.drives.size(), 0.0);
  f.peak_dac_V.assign(desc.drives.size(), 0.0);
  f.peak_slip_ratio.assign(desc.units.size(), 0.0);
  f.peak_steer_rate_radps.assign(desc.units.size(), 0.0);
  std::vector<double> sum_sq(desc.drives.size(), 0.0);
  bool lifts = false;
  const int n = static_cast<int>(std::ceil(ref.duration_s() / o.step_s)) + 1;
  for (int k = 0; k < n; ++k) {
    const double t = k * o.step_s;
    const RobotDesired d = ref.At(t);
    const robot::InverseResult<double> inv = robot::InverseDynamics(model, DesiredConfiguration(d), d.u, d.du);
    for (std::size_t m = 0; m < desc.drives.size(); ++m) {
      const double i = std::abs(inv.current_A[static_cast<int>(m)]);
      f.peak_current_A[m] = std::max(f.peak_current_A[m], i);
      const double v = std::abs(AmplifierVoltage(desc.drives[m], inv.current_A[static_cast<int>(m)]));
      f.peak_dac_V[m] = std::max(f.peak_dac_V[m], v);
      sum_sq[m] += i * i;
    }
    const RobotDesired later = ref.At(t + 0.5 * o.step_s), earlier = ref.At(t - 0.5 * o.step_s);
    for (int c = 0; c < model.n_units; ++c) {
      const auto& L = inv.loads.unit[c];
      if (!(L.vertical_N > 0)) {
        lifts = true;
        continue;
      }
      const double ratio = std::hypot(L.longitudinal_N, L.lateral_N) / (o.friction_coefficient * L.vertical_N);
      f.peak_slip_ratio[static_cast<std::size_t>(c)] = std::max(f.peak_slip_ratio[static_cast<std::size_t>(c)], ratio);
      if (robot::IsSteered(desc.units[static_cast<std::size_t>(c)].type)) {
        const double rate = std::abs(later.steer_rad[c] - earlier.steer_rad[c]) / o.step_s;
        f.peak_steer_rate_radps[static_cast<std::size_t>(c)] = std::max(f.peak_steer_rate_radps[static_cast<std::size_t>(c)], rate);
      }
    }
  }
  auto say = [&f](const std::string& s) { f.problems.push_back(s); };
  std::ostringstream os;
  for (std::size_t m = 0; m < desc.drives.size(); ++m) {
    const auto& dr = desc.drives[m];
    const double rms = std::sqrt(sum_sq[m] / n);
    if (f.peak_current_A[m] > dr.peak_current_A) {
      os.str("");
      os << "motor " << desc.drive_names[m] << ": peak current " << f.peak_current_A[m] << " A over the amplifier's peak "
         << dr.peak_current_A << " A";
      say(os.str());
    }
    if (f.peak_dac_V[m] > o.dac_range_V) {
      os.str("");
      os << "motor " << desc.drive_names[m] << ": the current asks for " << f.peak_dac_V[m] << " V, beyond the DAC's "
         << o.dac_range_V << " V";
      say(os.str());
    }
    if (rms > dr.continuous_current_A) {
      os.str("");
      os << "motor " << desc.drive_names[m] << ": rms current " << rms << " A over the continuous limit "
         << dr.continuous_current_A << " A";
      say(os.str());
    }
  }
  for (std::size_t c = 0; c < desc.units.size(); ++c) {
    if (f.peak_slip_ratio[c] > 1) {
      os.str("");
      os << "unit " << desc.units[c].name << ": floor force " << f.peak_slip_ratio[c] << " x mu Q3 (the wheel slips)";
      say(os.str());
    }
    if (f.peak_steer_rate_radps[c] > o.steer_rate_limit_radps) {
      os.str("");
      os << "unit " << desc.units[c].name << ": steer rate " << f.peak_steer_rate_radps[c] << " rad/s over the limit "
         << o.steer_rate_limit_radps << " rad/s";
      say(os.str());
    }
  }
  if (lifts) say("a wheel's vertical load falls to zero (it lifts off)");
  return f;
}

}  // namespace wmrid::control
