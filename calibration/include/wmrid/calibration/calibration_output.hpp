// The calibration file: a partial parameter file in the schema of DESIGN.md §3 with a `std`
// section, written with WriteParams(path, config, &std, &keys) and applied by run / identify /
// compare with ApplyParamOverlay on top of a full parameter file.
//   AMP_A / Set_A -> drive.left.*, AMP_B / Set_B -> drive.right.*
//   amplifier.gain_A_per_V, amplifier.offset_A (and amplifier.peak_current_A when the clamp was
//   seen in both polarities), noload_current_A.forward / .reverse, torque_constant_Nm_per_A.
#pragma once

#include <string>
#include <vector>

#include "wmrid/calibration/amplifier.hpp"
#include "wmrid/calibration/noload.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/models/params.hpp"

namespace wmrid::calibration {

struct CalibrationOutput {
  RobotConfig config{};           // only the fields named in `keys` are meaningful
  ParamStd std;
  std::vector<std::string> keys;  // dotted names written, in the order they were added
};

// Throw std::invalid_argument when the same key is added twice (two files for one drive).
void AddAmplifier(Side side, const AmplifierFit& fit, CalibrationOutput* out);
void AddNoload(Side side, const NoloadFit& fit, CalibrationOutput* out);

}  // namespace wmrid::calibration
