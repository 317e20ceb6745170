// Writing a robot description (the layout ReadRobotDescription reads, datasets/robots/README.md), for
// an identified description: every key the reader takes, in the same sections, so that the file
// reads back to the same RobotFile. `notes` are comments written after the key they name (a dotted
// name: body.mass_kg, wheels.left.spin_inertia_kgm2), e.g. an estimate's sigma; the reader ignores
// comments.
#pragma once

#include <map>
#include <string>

#include "wmrid/datasets/robot_description.hpp"

namespace wmrid {

// YAML text (.yaml, .yml). Throws std::invalid_argument for a non-finite value.
std::string FormatRobotDescription(const RobotFile& file, const std::string& header_comment,
                                   const std::map<std::string, std::string>& notes = {});

// Writes FormatRobotDescription whole or not at all (atomic_file.hpp). InputError for an
// extension other than .yaml or .yml.
void WriteRobotDescription(const std::string& path, const RobotFile& file, const std::string& header_comment,
                           const std::map<std::string, std::string>& notes = {});

}  // namespace wmrid
