// Desired motions of any described robot (models/robot/assembly.hpp), built on the Chapter 5 paths
// of trajectory.hpp, and their feasibility per unit.
//
// A path (a preset of trajectory.hpp: lane changes and straight lines) is followed by a tracking
// point P on the vehicle's n1 axis, at (x_P, 0): where the fixed wheels leave no lateral speed, so
// that P can move along the path's tangent (differential drive: G; tricycle: the midpoint of the
// fixed rear axle, x_P = -c, from u2 = c u6 of Step 1). For robots whose lateral speed u2 is an
// independent speed (omni, skid steer) P is G. The heading law gives the body's heading psi_b as a
// function of the path length s (so every speed is the path speed times a function of s):
//   tangent   psi_b = psi_path(s)       (the Chapter 5 motion: every robot)
//   constant  psi_b = 0                 (lateral lane change with constant heading: needs u2)
//   spin      psi_b = spin_rad s / L    (straight line while turning on the spot: needs u2)
// P's path starts at (x_P, 0), so that G starts at the lane frame's origin.
// With v_P the path speed along the tangent psi_p (floor frame), the body frame R(psi_b)^T:
//   U6 = dpsi_b/dt,  (U1, U2 + x_P U6) = R^T v_P,
//   d/dt (R^T v_P) = R^T a_P + U6 (v_y, -v_x)   (components of v_P in the body frame),
// so U_dot follows in closed form from the path's speed, acceleration, heading and curvature. The
// independent speeds u are the components of U the model keeps (RobotModel::full_index).
//
// Steer angles (thesis Eq. 3.18 with x_w = -d): a steered unit's angle is a state whose rate is
// phi_dot = -u6 + a . v_m / d (v_m its mount point's velocity, a its axle direction): it settles
// where phi_dot = 0, i.e. sin(alpha - phi) |v_m| = d U6, alpha the direction of v_m,
//   phi_A = alpha - asin(d U6 / |v_m|)                                  (SteadySteer)
// which for the tricycle is the Ackermann angle of the path's curvature kappa: alpha =
// atan((l + c) kappa), less the trail's share asin(d kappa / sqrt(1 + (l + c)^2 kappa^2)). It
// depends only on the direction of U, so it is defined at rest (the direction per unit path speed).
// The feed-forward and feasibility use phi_A as the desired steer angle (a trail of 0.05 m at
// 0.5 m/s relaxes in 0.1 s), and a run starts with every steered unit at phi_A of t = 0.
//
// A trajectory's load (LC_1, LC_2, HSLC) is not applied: the robot carries the load its
// description has. Descriptions with a load are refused for now (the swing is not predicted).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "wmrid/control/trajectory.hpp"
#include "wmrid/models/robot/assembly.hpp"

namespace wmrid::control {

enum class HeadingLaw { kTangent, kConstant, kSpin };

struct RobotTrajectorySpec {
  std::string name;                  // e.g. "LC_2", "LC_2_lateral", "SL_2_spin"
  std::string path;                  // preset of trajectory.hpp
  HeadingLaw heading = HeadingLaw::kTangent;
  double spin_rad = 0;               // kSpin: heading change over the whole path
};

// The trajectory names a model can follow: every preset of trajectory.hpp with the tangent law,
// and, where u2 is an independent speed that some motor drives (omni), "<preset>_lateral" (constant
// heading) and "<preset>_spin" (a quarter turn over the path) for every preset.
std::vector<std::string> RobotTrajectoryNames(const robot::RobotModel<double>& model);
// The default set of wmrid compare --robot: SL_1 and LC_1 (the gentlest of Chapter 5: a tricycle
// on one CONCIC III drive cannot give SL_2's or LC_2's acceleration within the DAC's 10 V), plus
// LC_1_lateral and SL_1_spin where the model can make them.
std::vector<std::string> DefaultRobotTrajectories(const robot::RobotModel<double>& model);
// The spec of a name; std::invalid_argument listing the valid names for an unknown one.
RobotTrajectorySpec ParseRobotTrajectory(const std::string& name, const robot::RobotModel<double>& model);

// The desired motion at an instant.
struct RobotDesired {
  double t_s = 0;
  double x_m = 0, y_m = 0, psi_rad = 0;            // floor pose of G (lane frame)
  robot::Vec4<double> U = robot::Vec4<double>::Zero(), dU = robot::Vec4<double>::Zero();  // full speeds
  robot::Vec4<double> u = robot::Vec4<double>::Zero(), du = robot::Vec4<double>::Zero();  // independent
  double s_m = 0, ds_mps = 0;                      // path length of P and its rate
  double course_rad = 0;                           // direction of P's velocity from n1
  std::array<double, robot::kMaxUnits> steer_rad{};  // phi_A of every steered unit (0 for others)
};

// A spec bound to a model. Throws std::invalid_argument for a heading law the model cannot make,
// a model with a load, or a model whose fixed wheels leave no point of the n1 axis without lateral
// speed.
class RobotReference {
 public:
  RobotReference(const robot::RobotModel<double>& model, RobotTrajectorySpec spec);
  RobotDesired At(double t_s) const;
  const std::string& name() const { return spec_.name; }
  const RobotTrajectorySpec& spec() const { return spec_; }
  double duration_s() const { return path_.duration_s(); }
  double tracking_point_x_m() const { return x_p_; }
  const Trajectory& path() const { return path_; }

 private:
  robot::RobotModel<double> model_;
  RobotTrajectorySpec spec_;
  Trajectory path_;
  double x_p_ = 0;
  double spin_per_m_ = 0;  // kSpin: dpsi_b / ds
};

// phi_A of steered unit c for full speeds U (see the header); `fallback` where the mount point
// does not move.
double SteadySteer(const robot::RobotModel<double>& model, int c, const robot::Vec4<double>& U, double fallback = 0);

// The configuration of the desired motion: phi_A for the steered units.
robot::Configuration<double> DesiredConfiguration(const RobotDesired& d);

// Feasibility per unit along the desired motion (inverse dynamics of `model`, grid step_s):
// every motor's peak |current| against its amplifier's peak and continuous (rms) limits and the DAC
// range (the volts the amplifier line needs for it), every contact's
// horizontal force against mu Q3 (slip), every steered unit's peak |phi_A rate| against the limit.
struct RobotFeasibilityOptions {
  double friction_coefficient = 0.6;  // mu, tire on floor (as feasibility.hpp)
  double steer_rate_limit_radps = 3.0;  // a steer motor's rate limit (the descriptions have none)
  double step_s = 0.01;
  double dac_range_V = 10.0;            // the controllers' clamp
};
struct RobotFeasibility {
  std::vector<std::string> motors, units;
  std::vector<double> peak_current_A;        // per motor
  std::vector<double> peak_dac_V;            // per motor: |volts| that current asks of the amplifier
  std::vector<double> peak_slip_ratio;       // per unit: |horizontal force| / (mu Q3)
  std::vector<double> peak_steer_rate_radps; // per unit (0 for units without steer)
  std::vector<std::string> problems;         // one sentence each
  bool feasible() const { return problems.empty(); }
};
RobotFeasibility CheckRobotFeasibility(const robot::RobotModel<double>& model, const RobotReference& reference,
                                       const RobotFeasibilityOptions& options = {});

}  // namespace wmrid::control
