// No-load actuator friction of a motor-in-wheel set (thesis Appendix B.3), voltage mode, wheel off
// the ground, steady state.
//
// With no load the motor torque K_t I only balances the actuator friction, so the current is the
// no-load current I0(w) = c0 + c1 w + c2 w^2, one curve per direction over the signed wheel speed w
// [rad/s] (forward: w > 0). The friction power is P_f = V I - I^2 R_a (Eq. B.1), which equals the
// friction torque times the speed, tau_f w with tau_f = K_t I. The armature circuit at steady state
// gives V - I R_a = K_t w (wheel side, gear included; back-EMF constant = torque constant in SI),
// fitted through the origin over both directions of a set.
//
// Data (DESIGN.md §4): `voltage_V`, `current_A`, `wheel_speed_radps` (signed), optional
// `wheel_speed_err_radps` (the tachometer's stated error, reported only); metadata `drive` (a motor
// of the robot description), `motor_set` (for CONCIC III Set_A -> left drive, Set_B -> right:
// drives.hpp; required unless `drive` is given, then it defaults to the drive's name),
// `armature_resistance_ohm`, `gear_ratio`.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "wmrid/calibration/amplifier.hpp"
#include "wmrid/calibration/robust_fit.hpp"

namespace wmrid::calibration {

struct NoloadData {
  std::vector<std::string> paths;  // files merged into this set
  std::string motor_set;
  std::string drive;                   // `# drive:` of the first file, empty when absent
  int drive_line = 0;                  // its line
  double armature_resistance_ohm = 0, gear_ratio = 0;
  std::vector<double> voltage_V, current_A, wheel_speed_radps, wheel_speed_err_radps;  // err may be empty
  std::vector<int> line;               // file line of each point
  std::vector<std::size_t> file;       // index into paths of each point
};

// One file. Throws InputError naming file:line:column, or the metadata key (`motor_set` unless `drive`,
// `armature_resistance_ohm` unless given, `gear_ratio` unless given). r_a / gear <= 0: from metadata.
NoloadData ReadNoloadData(const std::string& path, double armature_resistance_ohm = 0, double gear_ratio = 0);
// Appends `more` (same motor set) to `into`; throws InputError naming the key if R_a or the gear
// ratio disagree.
void MergeNoloadData(NoloadData& into, const NoloadData& more);
// The drive from the metadata (drives.hpp's TellDrive); throws InputError naming the key (`drive`,
// or `motor_set` when neither tells it).
std::string NoloadDrive(const NoloadData& data, const BenchDrives& drives);

struct NoloadFitOptions {
  FitOptions fit;
  FitOptions torque_constant_fit;  // the back-EMF line
};

struct DirectionFit {
  int direction = +1;                // +1 forward (w > 0), -1 reverse
  FitResult fit;                     // I0 = c0 + c1 w + c2 w^2
  std::vector<std::size_t> index;    // data index of each point
  std::vector<double> friction_power_W;  // P_f = V I - I^2 R_a per point
  std::vector<double> friction_torque_Nm;  // P_f / w per point
  double max_friction_power_W = 0, speed_at_max_power_radps = 0;
  // tau_f(w) = K_t I0(w) coefficients [N m, N m s, N m s^2], first-order std from both fits.
  std::vector<double> torque_coef, torque_std;
};

struct NoloadFit {
  std::optional<DirectionFit> forward, reverse;
  FitResult torque_constant;         // V - I R_a = K_t w: coef[0] = K_t [N m / A, wheel side]
  std::vector<std::size_t> torque_constant_index;
  std::vector<double> back_emf_V;    // V - I R_a per fitted point
  double motor_torque_constant_Nm_per_A = 0, motor_torque_constant_std = 0;  // K_t / gear
  // Consistency of Eq. B.1 with the fitted K_t: median over points of P_f / (K_t I w) - 1.
  double power_balance_median = 0;
  std::vector<std::string> warnings;
};

// Throws InputError (the column wheel_speed_radps as the key) when a direction present in the data
// has fewer points than coefficients (or too few distinct speeds), or no direction can be fitted. Points at w = 0 exactly are left out
// with a warning (a stalled wheel is not on the no-load curve). Returns false with *why when the
// solver or covariance fails.
bool FitNoload(const NoloadData& data, const NoloadFitOptions& options, NoloadFit* out, std::string* why);

}  // namespace wmrid::calibration
