// Reading a calibration file's covariance section (calibration_covariance.hpp).
#include "wmrid/identification/calibration_covariance.hpp"

#include <cmath>
#include <map>
#include <opencv2/core.hpp>

#include "wmrid/datasets/structured_file.hpp"

namespace wmrid::id {

double* CalibrationEntry(RobotParams<double>& p, const std::string& name) {
  for (const char* side : {"left", "right"}) {
    DriveParams<double>& d = std::string(side) == "left" ? p.left : p.right;
    const std::string prefix = std::string("drive.") + side + ".";
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string rest = name.substr(prefix.size());
    if (rest == "amplifier.gain_A_per_V") return &d.amplifier_gain_A_per_V;
    if (rest == "amplifier.offset_A") return &d.amplifier_offset_A;
    if (rest == "torque_constant_Nm_per_A") return &d.torque_constant_Nm_per_A;
    for (int k = 0; k < 3; ++k) {
      const std::string element = "[" + std::to_string(k) + "]";
      if (rest == "noload_current_A.forward" + element) return &d.noload_forward_A[static_cast<std::size_t>(k)];
      if (rest == "noload_current_A.reverse" + element) return &d.noload_reverse_A[static_cast<std::size_t>(k)];
    }
  }
  return nullptr;
}

CalibrationCovariance ReadCalibrationCovariance(const std::string& path) {
  const StructuredReader rd{path};
  const bool json = path.size() > 5 && (path.compare(path.size() - 5, 5, ".json") == 0 ||
                                        path.compare(path.size() - 5, 5, ".JSON") == 0);
  cv::FileStorage fs;
  OpenStructuredFile(path, json, &fs);
  CalibrationCovariance out;
  const cv::FileNode root = fs.root();
  if (root.isNone() || !root.isMap() || root["covariance"].isNone()) return out;
  const cv::FileNode blocks = rd.Seq(root["covariance"], "covariance");
  struct Block {
    std::vector<std::string> names;
    std::vector<double> matrix;
  };
  std::vector<Block> read;
  std::map<std::string, int> index;
  RobotParams<double> probe;
  int i = 0;
  for (const auto& item : blocks) {
    const std::string where = "covariance[" + std::to_string(i++) + "]";
    rd.Keys(item, where, {"names", "matrix"});
    Block b;
    b.names = rd.Words(item["names"], where + ".names");
    for (const auto& n : b.names) {
      if (!CalibrationEntry(probe, n))
        rd.Fail(where + ".names", "'" + n + "' is no calibrated drive constant (amplifier gain or offset, torque "
                                  "constant, no-load coefficient)");
      if (!index.emplace(n, static_cast<int>(index.size())).second)
        rd.Fail(where + ".names", "'" + n + "' appears in two blocks");
    }
    const cv::FileNode m = rd.Seq(item["matrix"], where + ".matrix");
    const std::size_t k = b.names.size();
    if (m.size() != k * k)
      rd.Fail(where + ".matrix", "expected " + std::to_string(k * k) + " numbers (row-major, " + std::to_string(k) +
                                     " x " + std::to_string(k) + "), got " + std::to_string(m.size()));
    int j = 0;
    for (const auto& v : m) b.matrix.push_back(rd.Num(v, where + ".matrix[" + std::to_string(j++) + "]"));
    for (std::size_t r = 0; r < k; ++r) {
      const double vr = b.matrix[r * k + r];
      if (!(vr >= 0)) rd.Fail(where + ".matrix", "the variance of '" + b.names[r] + "' is negative");
      for (std::size_t c = 0; c < r; ++c) {
        const double a = b.matrix[r * k + c], t = b.matrix[c * k + r], vc = b.matrix[c * k + c];
        const double scale = std::sqrt(vr * vc);
        if (std::abs(a - t) > 1e-9 * scale)
          rd.Fail(where + ".matrix", "not symmetric at '" + b.names[r] + "', '" + b.names[c] + "'");
        if (std::abs(a) > (1 + 1e-9) * scale)
          rd.Fail(where + ".matrix", "the covariance of '" + b.names[r] + "' and '" + b.names[c] +
                                         "' exceeds the product of their standard deviations");
      }
    }
    read.push_back(std::move(b));
  }
  const auto n = static_cast<Eigen::Index>(index.size());
  out.covariance = Eigen::MatrixXd::Zero(n, n);
  Eigen::Index at = 0;
  for (const Block& b : read) {
    const auto k = static_cast<Eigen::Index>(b.names.size());
    for (Eigen::Index r = 0; r < k; ++r)
      for (Eigen::Index c = 0; c < k; ++c)
        out.covariance(at + r, at + c) = b.matrix[static_cast<std::size_t>(r * k + c)];
    out.names.insert(out.names.end(), b.names.begin(), b.names.end());
    at += k;
  }
  return out;
}

}  // namespace wmrid::id
