// The calibration file: a partial robot description (datasets/robot_description.hpp, the drives
// only) with a `std` section, applied on top of a full description or parameter file by run /
// identify / compare (ApplyParamOverlay for CONCIC III's, id::ApplyCalibration for any robot's).
// Per calibrated drive <d> (a motor of the robot, drives.hpp), under drives.<d>.*:
//   amplifier.gain_A_per_V, amplifier.offset_A (and amplifier.peak_current_A when the clamp was
//   seen in both polarities), noload_current_A.forward / .reverse, torque_constant_Nm_per_A.
// Beside `std`, a top-level `covariance` section holds each fit's whole covariance, one block per
// fit, its rows named by element: key_prefix + "<d>.amplifier.offset_A",
// key_prefix + "<d>.noload_current_A.forward[1]", with key_prefix "drive." for CONCIC III's
// parameter set (the names identification/calibration_covariance.hpp has always read) and
// "drives." for a description's motors. Identification propagates it into its sigma. Blocks of
// different fits are independent (the amplifier lines and the no-load curves come from different
// data; the no-load curve and the torque constant of one set share their samples, a correlation
// the separate fits do not give). The clamp (peak_current_A) has no block: identification drops
// the rows where it acts.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "wmrid/calibration/amplifier.hpp"
#include "wmrid/calibration/drives.hpp"
#include "wmrid/calibration/noload.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/models/params.hpp"

namespace wmrid::calibration {

// The covariance of one fit's coefficients, by element name.
struct CovarianceBlock {
  std::vector<std::string> names;
  Eigen::MatrixXd covariance;     // names.size() square
};

struct CalibrationOutput {
  std::string robot = "concic3", description;
  std::string key_prefix = "drive.";        // of `keys`, `std` and the covariance rows (drives.hpp)
  std::vector<std::string> drive_names;     // every drive of the robot, in its order
  std::vector<DriveParams<double>> drives;  // only the fields named in `keys` are meaningful
  ParamStd std;                             // by key
  std::vector<std::string> keys;  // dotted names written (key_prefix + drive + "." + field), in the order they were added
  std::vector<CovarianceBlock> covariance;  // one per fit, in the order they were added

  // An output for `drives`, every drive's values zero until a fit is added.
  static CalibrationOutput For(const BenchDrives& drives);
  // The drive's values, nullptr for a name it does not have.
  const DriveParams<double>* Drive(const std::string& name) const;
};

// The calibration file's text (YAML or JSON by `ext`, as FormatRobotDescription): the partial
// description of `keys` with its `std` section, then the `covariance` section:
//   covariance:
//     - names: ["drive.left.amplifier.offset_A", "drive.left.amplifier.gain_A_per_V"]
//       matrix: [v00, v01, v10, v11]        (row-major)
std::string FormatCalibration(const CalibrationOutput& output, const std::string& ext);

// Throw std::invalid_argument when the same key is added twice (two files for one drive) or the
// drive is not one of the output's.
void AddAmplifier(const std::string& drive, const AmplifierFit& fit, CalibrationOutput* out);
void AddNoload(const std::string& drive, const NoloadFit& fit, CalibrationOutput* out);

}  // namespace wmrid::calibration
