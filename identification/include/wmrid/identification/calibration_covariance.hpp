// The calibration's own uncertainty in the identification's sigma.
//
// The identification holds the drive constants at their calibrated values c (amplifier line
// I = g V + o, torque constant K_t, no-load curves I0): the estimate is a function theta_hat(c),
// and an error of the calibration moves it. With the calibration's covariance Sigma_c (the
// `covariance` section of a `wmrid calibrate` file, calibration_output.hpp), the estimate's
// covariance is
//   Cov(theta_hat) = Cov_fit + S Sigma_c S',   S = d theta_hat / d c,
// Cov_fit the estimator's own (the sandwich of identify.hpp). S is taken by central differences
// at c +- sigma_c of each entry, each one Newton step of the final estimator's moment equations
// (least squares J'r = 0 or instrumental variables Z'r = 0, G = Z'J at the estimate, noise model
// and instruments held) from the estimate: the implicit-function theorem's S = -G^-1 Z' dr/dc
// with dr/dc by those central differences (EstimateEquationError). The amplifier line enters
// through the currents the runs are conditioned with, the other constants through the held model. The output error takes the sensitivity of its equation-error start (both estimate the
// same parameters from the same currents; its own would cost a shooting solve per entry).
//
// An entry the config estimates (a drive constant in its `parameters`) is not held, so it has no
// sensitivity: it is skipped. Entries are element names: "drive.left.torque_constant_Nm_per_A",
// "drive.right.noload_current_A.reverse[2]", "drive.left.amplifier.offset_A" (a description's
// calibration, `wmrid calibrate all --robot`, names them "drives.<motor>. ...").
//
// Any described robot (identify --robot --calibration): ApplyCalibration puts the calibrated
// drives on the description before the fit.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "wmrid/datasets/robot_description.hpp"
#include "wmrid/models/params.hpp"

namespace wmrid::id {

struct CalibrationCovariance {
  std::vector<std::string> names;   // element names, the rows and columns of `covariance`
  Eigen::MatrixXd covariance;       // symmetric positive semi-definite
  bool empty() const { return names.empty(); }
};

// The `covariance` section of a calibration file (YAML or JSON by extension), its blocks put on
// one block-diagonal matrix; empty when the file has none (a hand-written file, nominal values).
// Throws InputError naming the file and the key ("covariance[2].matrix") for a malformed section:
// an unknown or repeated element name, a matrix of the wrong size, not symmetric, with a negative
// or non-finite variance.
CalibrationCovariance ReadCalibrationCovariance(const std::string& path);
// The same with the element names of a description's motors ("drives.<motor>. ...", CalibrationEntry below).
CalibrationCovariance ReadCalibrationCovariance(const std::string& path, const robot::RobotDescription<double>& robot);

// The field of `p` an element name refers to (nullptr for a name that is no drive constant of
// the calibration: amplifier.gain_A_per_V, amplifier.offset_A, torque_constant_Nm_per_A,
// noload_current_A.forward[i] / .reverse[i] of drive.left / drive.right, or drives.left / drives.right).
double* CalibrationEntry(RobotParams<double>& p, const std::string& name);
// The same for a description's motors: "drives.<motor>.amplifier.offset_A", ...
double* CalibrationEntry(robot::RobotDescription<double>& d, const std::string& name);

// A calibration file (calibration_output.hpp: `robot`, `description`, `drives.<motor>.*` in the
// description schema, `std`, `covariance`) over `robot`: the values it gives replace the
// description's, everything else stays. Throws InputError naming the file and the dotted key for
// a file of another robot (`robot`), a motor the description lacks (`drives.<motor>`), a key that is
// no drive parameter, a value outside its domain (models/params.hpp's), a negative std, or a key
// other than those five at the top. Returns the file's covariance section
// (ReadCalibrationCovariance with the description's element names), for IdentifyRobot's sigma.
CalibrationCovariance ApplyCalibration(const std::string& path, RobotFile& robot);

}  // namespace wmrid::id
