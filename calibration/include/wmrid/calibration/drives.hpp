// The drives bench data are for, and how a bench file says which one it is (DESIGN.md §4).
//
// A file names its drive in its metadata: `# drive: <name>`, a motor of the robot description
// (datasets/robots/*.yaml, `drives:`). CONCIC III's files name the thesis's amplifier and motor
// set instead (Appendix B): `# amplifier: AMP_A` / `# motor_set: Set_A` -> left, AMP_B / Set_B ->
// right; that mapping holds for any robot with drives named left and right. A `drive:` that names
// no motor of the robot is an error, and so is one that contradicts the file's AMP_x / Set_x.
#pragma once

#include <string>
#include <vector>

#include "wmrid/datasets/robot_description.hpp"

namespace wmrid::calibration {

struct BenchDrives {
  std::string robot = "concic3";                       // the calibration file's `robot`
  std::vector<std::string> names = {"left", "right"};  // the motors, in the description's order
  // Prefix of the dotted names of the calibration's keys, JSON fits and covariance rows:
  // "drive." CONCIC III's parameter set (params_io.hpp), "drives." a robot description's.
  std::string key_prefix = "drive.";

  bool Has(const std::string& name) const;
  std::string List() const;  // "left, right"
};

// CONCIC III's drives (the default above) and a description's motors (prefix "drives.").
BenchDrives Concic3Drives();
BenchDrives DescriptionDrives(const RobotFile& description);

// The drive a file's metadata name: `drive` (the `# drive:` value, empty when absent, at file line
// `drive_line`), else the CONCIC III name `legacy_name` (AMP_A / Set_A, ...) of metadata key
// `legacy_key` when `drives` has left and right. Returns "" when the metadata do not tell, with
// the reason in *why. Throws InputError naming `path`, the line and the key `drive` for a name
// `drives` lacks, or one that contradicts the CONCIC III name.
std::string TellDrive(const std::string& path, const std::string& drive, int drive_line, const std::string& legacy_key,
                      const std::string& legacy_name, const BenchDrives& drives, std::string* why);

}  // namespace wmrid::calibration
