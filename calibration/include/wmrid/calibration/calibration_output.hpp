// The calibration file: a partial parameter file in the schema of DESIGN.md §3 with a `std`
// section, written with WriteParams(path, config, &std, &keys) and applied by run / identify /
// compare with ApplyParamOverlay on top of a full parameter file.
//   AMP_A / Set_A -> drive.left.*, AMP_B / Set_B -> drive.right.*
//   amplifier.gain_A_per_V, amplifier.offset_A (and amplifier.peak_current_A when the clamp was
//   seen in both polarities), noload_current_A.forward / .reverse, torque_constant_Nm_per_A.
// Beside `std`, a top-level `covariance` section holds each fit's whole covariance, one block per
// fit, its rows named by element ("drive.left.amplifier.offset_A",
// "drive.left.noload_current_A.forward[1]"): identification propagates it into its sigma
// (identification/calibration_covariance.hpp reads it). Blocks of different fits are independent
// (the amplifier lines and the no-load curves come from different data; the no-load curve and the
// torque constant of one set share their samples, a correlation the separate fits do not give).
// The clamp (peak_current_A) has no block: identification drops the rows where it acts.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "wmrid/calibration/amplifier.hpp"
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
  RobotConfig config{};           // only the fields named in `keys` are meaningful
  ParamStd std;
  std::vector<std::string> keys;  // dotted names written, in the order they were added
  std::vector<CovarianceBlock> covariance;  // one per fit, in the order they were added
};

// The calibration file's text (YAML or JSON by `ext`, as FormatParams): the partial parameter file
// of `keys` with its `std` section, then the `covariance` section:
//   covariance:
//     - names: ["drive.left.amplifier.offset_A", "drive.left.amplifier.gain_A_per_V"]
//       matrix: [v00, v01, v10, v11]        (row-major)
std::string FormatCalibration(const CalibrationOutput& output, const std::string& ext);

// Throw std::invalid_argument when the same key is added twice (two files for one drive).
void AddAmplifier(Side side, const AmplifierFit& fit, CalibrationOutput* out);
void AddNoload(Side side, const NoloadFit& fit, CalibrationOutput* out);

}  // namespace wmrid::calibration
