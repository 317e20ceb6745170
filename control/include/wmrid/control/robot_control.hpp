// PD, FF and CT for any described robot (datasets/robots/), the closed loop on the generic
// simulator (models/robot/simulate.hpp, with its stiction, floor disturbance and read-back noise)
// and the before / after / oracle comparison, scored with the indices of scores.hpp.
//
// Sensing (every controller, and the scoring): the quantized encoder angles of every driven wheel
// and every steer axis, differenced over the control period, are the rates y = A(q) u of the
// period's mean independent speeds u, A the partials of the wheel rates (h . v_m / r) and steer
// rates (-u6 + a . v_m / d) of models/robot/assembly.hpp at the period's mean steer angles; u is
// their least-squares, minimum-norm solution (a skid steer's lateral speed is not in its encoders
// and comes out 0). The quasi-coordinates sigma = integral of u (for CONCIC III's speeds, s and psi:
// its controllers' dead reckoning) are the positions the controllers compare; the desired ones are
// sigma_d = integral of u_d (Simpson over each period), and the desired speed is sigma_d's first
// difference, so that both sides carry the same half-period lag (controllers.hpp).
//
//   PD   generalised force M0 (Kp e_sigma + Kd e_u) on the motor-driven speeds, M0 a mass matrix
//        at rest (CompareRobot: the "before" description's for all three sets), turned into motor currents by the minimum-norm allocation of the
//        inverse dynamics (I = G'(G G')^-1 f, G = B K_t, B the motors' partial rates), plus each
//        motor's no-load current at its measured rate. (For CONCIC III's layout the joint gains
//        reflected through the Jacobian give a similar stiffness; this form also serves the omni,
//        whose lateral speed no single joint sees.)
//   FF   off-line table: per control period the mean over the hold (Simpson) of the inverse
//        dynamics' currents for the desired motion, at the desired steer angles phi_A
//        (robot_trajectory.hpp), as DAC volts; plus PD's current without the no-load part.
//   CT   u_dot = u_dot_d + Kd e_u + Kp e_sigma (u_dot_d the change of desired speed over the coming
//        hold, / T), through the generic inverse dynamics at the measured speeds and steer angles,
//        minimum-norm over the motors when over-actuated (the omni's eight).
// The same gain numbers as controllers.hpp (kThesisGains), here Kp [1/s^2] and Kd [1/s] for all
// three. Currents become DAC volts through each motor's inverse amplifier line, clamped to the
// estimated set's DAC range.
//
// Scores (ScoreRobotRun): path_length_m is the path length of the tracking point P along the
// desired course, s = integral of v_P . (cos beta_d, sin beta_d) (for a differential drive the
// dead reckoning of scores.hpp); forward_speed_mps its rate; heading_rad and yaw_rate_radps from
// sigma's yaw; errors desired - actual, rms and max over the run, ss at its last row. The true
// floor position error of G (the simulator's state) is reported beside them.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "wmrid/control/compare.hpp"
#include "wmrid/control/controllers.hpp"
#include "wmrid/control/robot_trajectory.hpp"
#include "wmrid/control/scores.hpp"
#include "wmrid/datasets/json.hpp"
#include "wmrid/datasets/robot_description.hpp"
#include "wmrid/models/robot/simulate.hpp"

namespace wmrid::control {

// Encoder dead reckoning of a described robot (see the header).
class RobotOdometry {
 public:
  RobotOdometry(const robot::RobotModel<double>& model, double period_s);
  // The measurement at the next sample; the first one sets the origin (u = 0).
  void Update(const robot::SimMeasurement& m);
  const robot::Vec4<double>& u() const { return u_; }          // mean over the last period
  const robot::Vec4<double>& sigma() const { return sigma_; }  // integral of u
  // Motor m's rate over the last period (its wheel's or its steer axis's first difference).
  double MotorRate(int m) const { return motor_rate_[static_cast<std::size_t>(m)]; }
  const robot::Configuration<double>& configuration() const { return q_; }  // measured steer angles

 private:
  const robot::RobotModel<double>* model_;
  double T_;
  bool have_prev_ = false;
  robot::SimMeasurement prev_;
  robot::Configuration<double> q_;
  robot::Vec4<double> u_ = robot::Vec4<double>::Zero(), sigma_ = robot::Vec4<double>::Zero();
  std::vector<double> motor_rate_;
};

// The mass matrix at rest (steer angles 0) of a description: the PD's scale.
robot::Mat4<double> PdScale(const RobotFile& description);

// Motor m's partial rates: column m of B (d rate_m / d u_j), at configuration q.
Eigen::MatrixXd MotorPartialRates(const robot::RobotModel<double>& model, const robot::Configuration<double>& q);

class RobotController {
 public:
  // kind: PD, FF or CT (std::invalid_argument for the others). `samples` sizes the tables.
  // `pd_scale`: the mass matrix M0 that scales the PD (default: the estimated description's at
  // rest); a comparison passes one for all its parameter sets, so that the PD is the same numbers
  // in each (its gains fixed once, as controllers.hpp's are).
  RobotController(ControllerKind kind, const RobotFile& estimated, const RobotTrajectorySpec& trajectory, Gains gains,
                  int samples, const robot::Mat4<double>* pd_scale = nullptr);
  RobotController(const RobotController&) = delete;  // the odometry points into the model
  RobotController& operator=(const RobotController&) = delete;
  std::string Name() const { return ControllerName(kind_); }
  // DAC volts per motor (the description's order) for the measurement at sample k.
  std::vector<double> Update(int k, const robot::SimMeasurement& m);
  const RobotReference& reference() const { return ref_; }
  int clamped_samples() const { return clamped_samples_; }
  const std::vector<std::vector<double>>& ff_dac_V() const { return ff_dac_V_; }  // FF: [sample][motor]

 private:
  Eigen::VectorXd Allocate(const robot::Vec4<double>& force) const;  // minimum-norm currents

  ControllerKind kind_;
  robot::RobotModel<double> model_;
  double dac_range_V_;
  RobotReference ref_;
  Gains gains_;
  double T_;
  RobotOdometry odo_;
  robot::Mat4<double> M0_;
  std::vector<robot::Vec4<double>> sigma_d_;  // at k T, k = 0 .. samples
  std::vector<std::vector<double>> ff_dac_V_;
  int clamped_samples_ = 0;
};

struct RobotRunResult {
  std::vector<double> t_s;
  std::vector<robot::SimMeasurement> measurements;  // at t_k
  std::vector<robot::SimState> states;              // true state at t_k
  std::vector<double> peak_current_A;               // per motor
  int peak_clamped_samples = 0;
};

// `samples` control periods on `plant` (stiction, and the floor disturbance when `disturbance`),
// from rest at the origin with every steered unit at the reference's phi_A of t = 0.
RobotRunResult RunRobotClosedLoop(const RobotFile& plant, RobotController& controller, int samples,
                                  std::uint64_t seed, bool disturbance = true);

struct RobotScore {
  TrackingIndices indices;
  ErrorIndex position_m;   // |desired - true floor position of G| (simulation only)
};
RobotScore ScoreRobotRun(const robot::RobotModel<double>& plant, const RobotReference& reference,
                         const RobotRunResult& run, double period_s);

struct RobotCompareOptions {
  std::vector<std::string> trajectories;            // empty: DefaultRobotTrajectories
  std::vector<std::string> controllers{"PD", "FF", "CT"};
  std::uint64_t seed = 1;                           // run k (trajectory x controller) uses seed + k
  bool disturbance = true;
  Gains gains = kThesisGains;
  double settle_s = 10;                             // the loop runs on after the trajectory (§7.3.1)
  int threads = 2;                                  // runs in parallel
};

struct RobotCompareRun {
  std::string trajectory, controller;
  ParamSet params = ParamSet::kBefore;
  RobotScore score;
  std::vector<double> peak_current_A;
  int dac_clamped_samples = 0;
};

struct RobotCompareResult {
  std::string robot;
  std::vector<std::string> motors, trajectories, controllers;
  bool has_after = false;
  std::vector<RobotCompareRun> runs;
  const RobotCompareRun* Find(const std::string& trajectory, const std::string& controller, ParamSet p) const;
};

// Every controller on every trajectory on `plant`, from `before`, from `after` (none: no "after"
// runs, e.g. a robot not identifiable yet) and from the plant itself (oracle), same seeds.
// std::invalid_argument for an unknown trajectory or controller, or descriptions of another robot
// or another layout (units, motors) than the plant's.
RobotCompareResult CompareRobot(const RobotFile& plant, const RobotFile& before, const RobotFile* after,
                                const RobotCompareOptions& options);

// {"robot", "results": [{"trajectory", "controller", "params", "indices", "position_error_m",
//  "peak_current_A": {"<motor>": ...}, "dac_clamped_samples"}]}
Json ToJson(const RobotCompareResult& result);
// RMS path error [mm] per trajectory and controller: before / after / oracle.
std::string FormatText(const RobotCompareResult& result);

// The names of a comma-separated list (a command line's --trajectories, --controllers);
// std::invalid_argument naming `option` for a list without a name.
std::vector<std::string> SplitNameList(const std::string& list, const std::string& option);

}  // namespace wmrid::control
