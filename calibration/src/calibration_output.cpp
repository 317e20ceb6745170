#include "wmrid/calibration/calibration_output.hpp"

#include <algorithm>
#include <stdexcept>

namespace wmrid::calibration {
namespace {

void Put(CalibrationOutput* out, const std::string& key, double* field, const std::vector<double>& value,
         const std::vector<double>& std) {
  if (std::find(out->keys.begin(), out->keys.end(), key) != out->keys.end()) {
    throw std::invalid_argument("'" + key + "' is calibrated twice (two data sets for one drive)");
  }
  for (std::size_t k = 0; k < value.size(); ++k) field[k] = value[k];
  out->keys.push_back(key);
  out->std.std[key] = std;
}

DriveParams<double>& Drive(Side side, CalibrationOutput* out) {
  return side == Side::kLeft ? out->config.physical.left : out->config.physical.right;
}

}  // namespace

void AddAmplifier(Side side, const AmplifierFit& fit, CalibrationOutput* out) {
  const std::string p = std::string("drive.") + SideName(side) + ".amplifier.";
  DriveParams<double>& d = Drive(side, out);
  const FitResult& f = fit.line.fit;
  Put(out, p + "gain_A_per_V", &d.amplifier_gain_A_per_V, {f.coef[1]}, {f.std[1]});
  Put(out, p + "offset_A", &d.amplifier_offset_A, {f.coef[0]}, {f.std[0]});
  if (fit.clamp_positive_A && fit.clamp_negative_A && fit.clamp_std_A) {
    const double peak = 0.5 * (*fit.clamp_positive_A - *fit.clamp_negative_A);
    Put(out, p + "peak_current_A", &d.peak_current_A, {peak}, {*fit.clamp_std_A});
  }
}

void AddNoload(Side side, const NoloadFit& fit, CalibrationOutput* out) {
  const std::string p = std::string("drive.") + SideName(side) + ".";
  DriveParams<double>& d = Drive(side, out);
  if (fit.forward) Put(out, p + "noload_current_A.forward", d.noload_forward_A.data(), fit.forward->fit.coef, fit.forward->fit.std);
  if (fit.reverse) Put(out, p + "noload_current_A.reverse", d.noload_reverse_A.data(), fit.reverse->fit.coef, fit.reverse->fit.std);
  Put(out, p + "torque_constant_Nm_per_A", &d.torque_constant_Nm_per_A, {fit.torque_constant.coef[0]},
      {fit.torque_constant.std[0]});
}

}  // namespace wmrid::calibration
