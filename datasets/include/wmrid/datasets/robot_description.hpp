// Robot description files (datasets/robots/README.md): YAML (.yaml, .yml) or JSON (.json) through
// the project's safe structured-file reader, into a models/robot RobotDescription plus the sensor,
// disturbance and control settings of params.hpp. Dotted names are stable:
//   robot, description, gravity_mps2,
//   body.{mass_kg, yaw_inertia_kgm2, centre_height_m, centre_of_mass_m},
//   tire.{rolling_coefficient, speed_coefficient_s_per_m}            (shared by every unit),
//   wheels.<unit>.{type, position_m, heading_rad, radius_m, offset_m, mass_kg, spin_inertia_kgm2,
//                  yaw_inertia_kgm2, drive, steer, tire.*, lateral_friction.{coulomb_coefficient,
//                  viscous_Ns_per_m, smoothing_speed_mps}},
//   load.{present, mass_kg, arm_length_m, pivot_height_m, pivot_offset_m, inertia_kgm2,
//         pivot_damping_Nms},
//   drives.<motor>.{torque_constant_Nm_per_A, noload_current_A.{forward, reverse},
//                   amplifier.{gain_A_per_V, offset_A, peak_current_A, continuous_current_A},
//                   gear_ratio, armature_resistance_ohm, stiction_torque_Nm},
//   sensors.*, disturbance.*, control.*                              (as DESIGN.md §3, optional),
//   std.<any numeric name above>                                     (standard deviations, optional).
// Units keep the file's order; so do the drives (the order of the model's motor vectors). The
// load's values may be given with `present: false` (kept, unused by the model).
// The writer emits the text itself, as params_io.hpp's does: shortest round-trip numbers, every
// number with a '.' or an 'e' (cv::FileStorage reads others as 32-bit ints), so a written file
// re-reads as the same doubles.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "wmrid/models/params.hpp"
#include "wmrid/models/robot/description.hpp"

namespace wmrid {

struct RobotFile {
  std::string robot;                             // `robot`
  std::string description;                       // `description` (free text)
  robot::RobotDescription<double> model;         // the physical description
  std::vector<bool> own_tire;                    // per unit: its own tire section (else the shared one)
  SensorParams sensors;
  DisturbanceParams disturbance;
  ControlParams control;
  std::map<std::string, std::vector<double>> std;  // `std`, by dotted name (one value per element)
};

// Reads and validates a description. Throws InputError naming the file and the dotted key (the
// unit's, for a unit's problem) for: an unknown or missing key, a value outside its domain, an
// unknown unit type, a unit without a radius, two units at one point, fewer than three contact
// points, units on one line, a drive or steer motor named but not described (or described and not
// used), and fixed wheels that leave the robot no motion (the message says why it cannot move).
// A parameter file of the old CONCIC III schema (geometry.*, wheel.*, drive.*) is rejected with the
// key and its name in this schema.
RobotFile ReadRobotDescription(const std::string& path);

// The file text (YAML for "yaml"/"yml", JSON for "json"; a leading '.' is allowed). A unit's own
// tire section is written where `own_tire` says so or its tire differs from the shared one (the
// first unit's without its own). `only_keys` writes a partial file: `robot` and just those dotted
// names (leaves, or a section such as "drives.left"), with their std entries. Throws
// std::invalid_argument for an unknown extension, a non-finite value, a std entry that names no
// numeric key or has the wrong size.
std::string FormatRobotDescription(const RobotFile& file, const std::string& ext,
                                   const std::vector<std::string>* only_keys = nullptr);
// FormatRobotDescription by the extension of `path`, then WriteFileAtomic.
void WriteRobotDescription(const std::string& path, const RobotFile& file,
                           const std::vector<std::string>* only_keys = nullptr);

// The message for a key of the old CONCIC III parameter schema (geometry.*, wheel.*, drive.*,
// site.*): its name in this schema and the conversion command, `wmrid convert-params`.
std::string OldSchemaMessage(const std::string& old_key);
// The description-schema names of an old-schema dotted name (CONCIC III layout of from_params.hpp:
// units left, right, front, rear; drives left, right), element -1 for the whole value, else the
// element of a sequence it is. Empty for a name the old schema does not have.
struct NewName {
  std::string key;
  int element = -1;
};
std::vector<NewName> NewNamesOfOldKey(const std::string& old_key);

}  // namespace wmrid
