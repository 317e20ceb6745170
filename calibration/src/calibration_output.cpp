#include "wmrid/calibration/calibration_output.hpp"

#include <algorithm>
#include <stdexcept>

#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/robot_description.hpp"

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

// Element names of a key with `count` coefficients: the key itself, or key[0] .. key[count-1].
std::vector<std::string> ElementNames(const std::string& key, std::size_t count) {
  if (count == 1) return {key};
  std::vector<std::string> names;
  for (std::size_t k = 0; k < count; ++k) names.push_back(key + "[" + std::to_string(k) + "]");
  return names;
}

void PutCovariance(CalibrationOutput* out, std::vector<std::string> names, const Eigen::MatrixXd& covariance) {
  if (covariance.rows() != static_cast<Eigen::Index>(names.size()) || covariance.cols() != covariance.rows())
    throw std::invalid_argument("the covariance of '" + names.front() + "' does not match its coefficients");
  out->covariance.push_back({std::move(names), covariance});
}

std::string Quoted(const std::string& s) { return "\"" + s + "\""; }

DriveParams<double>& Drive(const std::string& drive, CalibrationOutput* out) {
  for (std::size_t m = 0; m < out->drive_names.size(); ++m)
    if (out->drive_names[m] == drive) return out->drives[m];
  throw std::invalid_argument("'" + drive + "' is no drive of robot '" + out->robot + "'");
}

// A key of the output as the description schema names it: drives.<d>.<field>.
std::string FileKey(const CalibrationOutput& out, const std::string& key) {
  return key.rfind(out.key_prefix, 0) == 0 ? "drives." + key.substr(out.key_prefix.size()) : key;
}

}  // namespace

CalibrationOutput CalibrationOutput::For(const BenchDrives& drives) {
  CalibrationOutput o;
  o.robot = drives.robot;
  o.key_prefix = drives.key_prefix;
  o.drive_names = drives.names;
  o.drives.assign(drives.names.size(), DriveParams<double>{});
  return o;
}

const DriveParams<double>* CalibrationOutput::Drive(const std::string& name) const {
  for (std::size_t m = 0; m < drive_names.size(); ++m)
    if (drive_names[m] == name) return &drives[m];
  return nullptr;
}

void AddAmplifier(const std::string& drive, const AmplifierFit& fit, CalibrationOutput* out) {
  const std::string p = out->key_prefix + drive + ".amplifier.";
  DriveParams<double>& d = Drive(drive, out);
  const FitResult& f = fit.line.fit;
  Put(out, p + "gain_A_per_V", &d.amplifier_gain_A_per_V, {f.coef[1]}, {f.std[1]});
  Put(out, p + "offset_A", &d.amplifier_offset_A, {f.coef[0]}, {f.std[0]});
  PutCovariance(out, {p + "offset_A", p + "gain_A_per_V"}, f.covariance);
  if (fit.clamp_positive_A && fit.clamp_negative_A && fit.clamp_std_A) {
    const double peak = 0.5 * (*fit.clamp_positive_A - *fit.clamp_negative_A);
    Put(out, p + "peak_current_A", &d.peak_current_A, {peak}, {*fit.clamp_std_A});
  }
}

void AddNoload(const std::string& drive, const NoloadFit& fit, CalibrationOutput* out) {
  const std::string p = out->key_prefix + drive + ".";
  DriveParams<double>& d = Drive(drive, out);
  for (const auto* dir : {&fit.forward, &fit.reverse}) {
    if (!*dir) continue;
    const bool forward = dir == &fit.forward;
    const std::string key = p + "noload_current_A." + (forward ? "forward" : "reverse");
    const FitResult& f = (*dir)->fit;
    Put(out, key, forward ? d.noload_forward_A.data() : d.noload_reverse_A.data(), f.coef, f.std);
    PutCovariance(out, ElementNames(key, f.coef.size()), f.covariance);
  }
  const FitResult& kt = fit.torque_constant;
  Put(out, p + "torque_constant_Nm_per_A", &d.torque_constant_Nm_per_A, {kt.coef[0]}, {kt.std[0]});
  PutCovariance(out, {p + "torque_constant_Nm_per_A"}, kt.covariance);
}

std::string FormatCalibration(const CalibrationOutput& output, const std::string& ext) {
  // The drives as a description holds them; only `keys` (and the description) are written.
  RobotFile file;
  file.robot = output.robot;
  file.description = output.description;
  file.model.name = output.robot;
  file.model.drive_names = output.drive_names;
  file.model.drives = output.drives;
  std::vector<std::string> keys;
  for (const std::string& k : output.keys) keys.push_back(FileKey(output, k));
  keys.push_back("description");
  for (const auto& [k, v] : output.std.std) file.std[FileKey(output, k)] = v;
  std::string text = FormatRobotDescription(file, ext, &keys);
  if (output.covariance.empty()) return text;
  const bool json = ext == "json" || ext == ".json" || ext == "JSON" || ext == ".JSON";
  std::string blocks;
  for (std::size_t b = 0; b < output.covariance.size(); ++b) {
    const CovarianceBlock& c = output.covariance[b];
    std::string names, matrix;
    for (std::size_t i = 0; i < c.names.size(); ++i) names += (i ? ", " : "") + Quoted(c.names[i]);
    for (Eigen::Index i = 0; i < c.covariance.rows(); ++i)
      for (Eigen::Index j = 0; j < c.covariance.cols(); ++j)
        matrix += (i || j ? ", " : "") + FormatNumber(c.covariance(i, j));
    if (json) {
      blocks += std::string(b ? ",\n" : "") + "    {\"names\": [" + names + "], \"matrix\": [" + matrix + "]}";
    } else {
      blocks += "  - names: [" + names + "]\n    matrix: [" + matrix + "]\n";
    }
  }
  if (!json) return text + "covariance:\n" + blocks;
  // The JSON object's closing brace is its last non-blank character.
  const auto close = text.find_last_of('}');
  if (close == std::string::npos) throw std::logic_error("FormatCalibration: no JSON object");
  std::size_t end = close;
  while (end > 0 && (text[end - 1] == '\n' || text[end - 1] == ' ')) --end;
  return text.substr(0, end) + ",\n  \"covariance\": [\n" + blocks + "\n  ]\n}\n";
}

}  // namespace wmrid::calibration
