// Parameter files of the CONCIC III model (models/params.hpp, DESIGN.md §3) in the robot-description
// schema (robot_description.hpp, datasets/robots/README.md): the layout of models/robot/
// from_params.hpp (drive wheels left/right, castors front/rear, drives left/right). RobotConfig and
// ParamStd keep the parameter set's dotted names (ForEachPhysical, the identification's vocabulary);
// the files carry the description's (`drives.left.*`, `wheels.left.radius_m`, ...), mapped in one
// place, NewNamesOfOldKey. A file of the old schema (geometry.*, wheel.*, drive.*, site.*) is an
// InputError naming its first old key and the new name, and `wmrid convert-params` converts it.
// Files are written whole and read back as the same doubles (robot_description.hpp's writer).
// An optional top-level `covariance` section (a calibration file's, calibration_output.hpp) is
// passed over by these readers.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "wmrid/datasets/robot_description.hpp"
#include "wmrid/models/params.hpp"

namespace wmrid {

// Optional standard deviations, by dotted name (one value per element of the parameter).
struct ParamStd {
  std::map<std::string, std::vector<double>> std;
};

// A complete description of the CONCIC III layout. Throws InputError naming the file and the key
// (or the line, for a malformed file), also for a robot of another layout.
RobotConfig ReadParams(const std::string& path, ParamStd* std_out = nullptr);

// A partial file (e.g. calibration output) over `config`: keys present overwrite, unknown keys are
// errors, and the result is re-validated. Only names that hold one parameter by themselves may
// appear (drives.*, body.*, load.*, tire.*, sensors.*, ...; not a unit's values, which the CONCIC
// III model shares between units). `config` is left unchanged when it throws. Standard
// deviations in the file are merged into *std_out.
void ApplyParamOverlay(const std::string& path, RobotConfig& config, ParamStd* std_out = nullptr);

// `ext` is "yaml", "yml" or "json" (a leading '.' is allowed). `only_keys` writes a partial file
// with `robot` and just those dotted names (parameter-set names, or "description" / "load.present").
// Throws std::invalid_argument for an unknown extension or key, a std entry of the wrong size,
// or values that would not read back (non-finite numbers).
std::string FormatParams(const RobotConfig& config, const std::string& ext, const ParamStd* std = nullptr,
                         const std::vector<std::string>* only_keys = nullptr);
// FormatParams by the extension of `path`, then WriteFileAtomic.
void WriteParams(const std::string& path, const RobotConfig& config, const ParamStd* std = nullptr,
                 const std::vector<std::string>* only_keys = nullptr);

// Every numeric dotted name of the schema (physical, then config), in schema order, with its
// element count and domain.
struct ParamKey {
  std::string name;
  int count;
  Domain domain;
};
std::vector<ParamKey> ParamSchema();

// The conversions behind the readers and writers above: a description of the CONCIC III layout as
// the parameter set (its std entries renamed), and back.
RobotConfig ConfigFromDescription(const RobotFile& file, const std::string& path, ParamStd* std_out = nullptr);
RobotFile DescriptionFileOf(const RobotConfig& config, const ParamStd* std = nullptr);

// A complete file of the old parameter schema (geometry.*, wheel.*, drive.*, site.*: every key
// required), for `wmrid convert-params` only. Throws InputError naming the file and the key.
RobotConfig ReadOldSchemaParams(const std::string& path, ParamStd* std_out = nullptr);
// `wmrid convert-params`: ReadOldSchemaParams(in) (with its std) written by WriteParams(out), never
// over `in` (InputError naming --out, as CheckOutputsAreNotInputs).
void ConvertOldSchemaParams(const std::string& in, const std::string& out);

}  // namespace wmrid
