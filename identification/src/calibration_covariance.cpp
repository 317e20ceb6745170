// Reading a calibration file's covariance section, and its drives onto a description
// (calibration_covariance.hpp).
#include "wmrid/identification/calibration_covariance.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <opencv2/core.hpp>

#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/structured_file.hpp"

namespace wmrid::id {
namespace {

bool IsJsonPath(const std::string& path) {
  return path.size() > 5 && (path.compare(path.size() - 5, 5, ".json") == 0 || path.compare(path.size() - 5, 5, ".JSON") == 0);
}

// The field of one drive an element name's rest ("amplifier.offset_A", "noload_current_A.forward[1]") is.
double* DriveEntry(DriveParams<double>& d, const std::string& rest) {
  if (rest == "amplifier.gain_A_per_V") return &d.amplifier_gain_A_per_V;
  if (rest == "amplifier.offset_A") return &d.amplifier_offset_A;
  if (rest == "torque_constant_Nm_per_A") return &d.torque_constant_Nm_per_A;
  for (int k = 0; k < 3; ++k) {
    const std::string element = "[" + std::to_string(k) + "]";
    if (rest == "noload_current_A.forward" + element) return &d.noload_forward_A[static_cast<std::size_t>(k)];
    if (rest == "noload_current_A.reverse" + element) return &d.noload_reverse_A[static_cast<std::size_t>(k)];
  }
  return nullptr;
}

CalibrationCovariance ReadBlocks(const std::string& path, const std::function<bool(const std::string&)>& known) {
  const StructuredReader rd{path};
  cv::FileStorage fs;
  OpenStructuredFile(path, IsJsonPath(path), &fs);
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
  int i = 0;
  for (const auto& item : blocks) {
    const std::string where = "covariance[" + std::to_string(i++) + "]";
    rd.Keys(item, where, {"names", "matrix"});
    Block b;
    b.names = rd.Words(item["names"], where + ".names");
    for (const auto& n : b.names) {
      if (!known(n))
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

// The leaves below `n` by their dotted names relative to it ("amplifier.gain_A_per_V").
void Leaves(const cv::FileNode& n, const std::string& prefix, std::map<std::string, cv::FileNode>* out) {
  for (auto it = n.begin(); it != n.end(); ++it) {
    const cv::FileNode c = *it;
    const std::string name = prefix.empty() ? c.name() : prefix + "." + c.name();
    if (c.isMap()) Leaves(c, name, out);
    else (*out)[name] = c;
  }
}

// One drive's section `where` (drives.<m> or std.drives.<m>) onto *d (nullptr: std, only checked),
// by the parameter set's drive table (its names and domains, models/params.hpp).
void ApplyDrive(const StructuredReader& rd, const cv::FileNode& n, const std::string& where, DriveParams<double>* d) {
  if (!n.isMap()) rd.Fail(where, "expected a map of the drive's parameters");
  std::map<std::string, cv::FileNode> leaves;
  Leaves(n, "", &leaves);
  RobotParams<double> probe{};
  if (d) probe.left = *d;
  const std::string table = "drive.left.";
  ForEachPhysical(probe, [&](const char* name, double* v, int count, Domain domain) {
    const std::string full(name);
    if (full.rfind(table, 0) != 0) return;
    const auto it = leaves.find(full.substr(table.size()));
    if (it == leaves.end()) return;
    const std::string key = where + "." + it->first;
    std::vector<double> x;
    if (count == 1) {
      x.push_back(rd.Num(it->second, key));
    } else {
      const cv::FileNode seq = rd.Seq(it->second, key);
      if (static_cast<int>(seq.size()) != count) rd.Fail(key, "expected a sequence of " + std::to_string(count) + " numbers");
      int j = 0;
      for (const auto& e : seq) x.push_back(rd.Num(e, key + "[" + std::to_string(j++) + "]"));
    }
    for (double e : x) {
      if (!d && e < 0) rd.Fail(key, "a standard deviation must not be negative");
      if (d && !domain.Contains(e)) rd.Fail(key, "value " + FormatNumber(e) + " outside its domain [" + FormatNumber(domain.lower) + ", " + FormatNumber(domain.upper) + "]");
    }
    for (int j = 0; j < count; ++j) v[j] = x[static_cast<std::size_t>(j)];
    leaves.erase(it);
  });
  if (!leaves.empty()) rd.Fail(where + "." + leaves.begin()->first, "no drive parameter of the description schema");
  if (!d) return;
  if (probe.left.continuous_current_A > probe.left.peak_current_A)
    rd.Fail(where + ".amplifier.peak_current_A", "below the drive's continuous current " + FormatNumber(probe.left.continuous_current_A) + " A");
  *d = probe.left;
}

}  // namespace

double* CalibrationEntry(RobotParams<double>& p, const std::string& name) {
  for (const char* side : {"left", "right"}) {
    DriveParams<double>& d = std::string(side) == "left" ? p.left : p.right;
    for (const std::string& prefix : {std::string("drive.") + side + ".", std::string("drives.") + side + "."})
      if (name.rfind(prefix, 0) == 0) return DriveEntry(d, name.substr(prefix.size()));
  }
  return nullptr;
}

double* CalibrationEntry(robot::RobotDescription<double>& d, const std::string& name) {
  for (std::size_t m = 0; m < d.drive_names.size(); ++m) {
    const std::string prefix = "drives." + d.drive_names[m] + ".";
    if (name.rfind(prefix, 0) == 0) return DriveEntry(d.drives[m], name.substr(prefix.size()));
  }
  return nullptr;
}

CalibrationCovariance ReadCalibrationCovariance(const std::string& path) {
  RobotParams<double> probe;
  return ReadBlocks(path, [&](const std::string& n) { return CalibrationEntry(probe, n) != nullptr; });
}

CalibrationCovariance ReadCalibrationCovariance(const std::string& path, const robot::RobotDescription<double>& robot) {
  robot::RobotDescription<double> probe = robot;
  return ReadBlocks(path, [&](const std::string& n) { return CalibrationEntry(probe, n) != nullptr; });
}

CalibrationCovariance ApplyCalibration(const std::string& path, RobotFile& robot) {
  const StructuredReader rd{path};
  cv::FileStorage fs;
  OpenStructuredFile(path, IsJsonPath(path), &fs);
  const cv::FileNode root = fs.root();
  if (!root.isMap()) rd.Fail("", "the top level must be a map of keys");
  rd.Keys(root, "", {"robot", "description", "drives", "std", "covariance"});
  if (root["robot"].isNone()) rd.Fail("robot", "missing (the robot whose drives were calibrated)");
  const std::string name = rd.Str(root["robot"], "robot");
  if (name != robot.robot) rd.Fail("robot", "is '" + name + "' but the description is of '" + robot.robot + "'");
  if (!root["description"].isNone()) rd.Str(root["description"], "description");
  RobotFile out = robot;
  const auto motor = [&](const std::string& m, const std::string& key) {
    const auto& names = out.model.drive_names;
    const auto it = std::find(names.begin(), names.end(), m);
    if (it == names.end()) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      rd.Fail(key, "no motor of robot '" + robot.robot + "' (" + list + ")");
    }
    return static_cast<std::size_t>(it - names.begin());
  };
  const cv::FileNode drives = root["drives"];
  if (!drives.isNone()) {
    if (!drives.isMap()) rd.Fail("drives", "expected a map of motors");
    for (const auto& m : drives) ApplyDrive(rd, m, "drives." + m.name(), &out.model.drives[motor(m.name(), "drives." + m.name())]);
  }
  const cv::FileNode std_section = root["std"];
  if (!std_section.isNone()) {
    rd.Keys(std_section, "std", {"drives"});
    for (const auto& m : std_section["drives"]) {
      motor(m.name(), "std.drives." + m.name());
      ApplyDrive(rd, m, "std.drives." + m.name(), nullptr);
    }
  }
  CalibrationCovariance covariance = ReadCalibrationCovariance(path, out.model);
  robot = std::move(out);
  return covariance;
}

}  // namespace wmrid::id
