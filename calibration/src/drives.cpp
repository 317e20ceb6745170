#include "wmrid/calibration/drives.hpp"

#include <algorithm>

#include "wmrid/datasets/error.hpp"

namespace wmrid::calibration {
namespace {

// CONCIC III's names of its amplifiers and motor sets (thesis Appendix B).
std::string Concic3Drive(const std::string& legacy_name) {
  if (legacy_name == "AMP_A" || legacy_name == "Set_A") return "left";
  if (legacy_name == "AMP_B" || legacy_name == "Set_B") return "right";
  return "";
}

}  // namespace

bool BenchDrives::Has(const std::string& name) const {
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::string BenchDrives::List() const {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

BenchDrives Concic3Drives() { return BenchDrives{}; }

BenchDrives DescriptionDrives(const RobotFile& description) {
  BenchDrives d;
  d.robot = description.robot;
  d.names = description.model.drive_names;
  d.key_prefix = "drives.";
  return d;
}

std::string TellDrive(const std::string& path, const std::string& drive, int drive_line, const std::string& legacy_key,
                      const std::string& legacy_name, const BenchDrives& drives, std::string* why) {
  const bool legacy = drives.Has("left") && drives.Has("right");
  const std::string by_name = legacy ? Concic3Drive(legacy_name) : "";
  if (!drive.empty()) {
    if (!drives.Has(drive)) {
      throw InputError(path, drive_line, 0, "drive",
                       "'" + drive + "' is no motor of robot '" + drives.robot + "' (" + drives.List() + ")");
    }
    if (!by_name.empty() && by_name != drive) {
      throw InputError(path, drive_line, 0, "drive",
                       "'" + drive + "' contradicts " + legacy_key + " " + legacy_name + " (the " + by_name + " drive)");
    }
    return drive;
  }
  if (!by_name.empty()) return by_name;
  if (why) {
    *why = legacy_name.empty() ? "no '# drive:' metadata naming a motor of robot '" + drives.robot + "'"
                               : "no '# drive:' metadata, and " + legacy_key + " '" + legacy_name +
                                     "' names no drive of robot '" + drives.robot + "'";
    if (legacy) *why += " (AMP_A / Set_A is the left drive, AMP_B / Set_B the right)";
  }
  return "";
}

}  // namespace wmrid::calibration
