// The default identification config of a robot description (`wmrid identify --print-config
// --robot FILE`): what an identification of that robot estimates and what it holds, derived from
// the description instead of written for CONCIC III.
//
//   estimated  every base parameter of base_parameters.hpp (the inertial combinations, the load's
//              where the description has a load, the tire friction shared or per unit as the
//              file's tire sections say, a slipping wheel's lateral friction); a base parameter of
//              one plain physical parameter goes by that parameter's name (tire.rolling_coefficient),
//              a combination by "base." and the name of the parameter that leads it;
//   held       every motor's torque constant, no-load current curves and amplifier line, from the
//              calibration (`wmrid calibrate all`): the currents cannot separate K_t from the
//              masses; a steer motor has its own. Parameters the model does not see at the
//              description's values (not identifiable at all) stay at the description's value, and
//              so do the geometry and the parameters absorbed into a combination.
// The layout is the config file's (datasets/concic3/identify.yaml) with the description's names;
// the settings not listed (solver, noise, instruments) keep identify.yaml's defaults.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "wmrid/datasets/robot_description.hpp"
#include "wmrid/identification/base_parameters.hpp"

namespace wmrid::id {

struct HeldParameter {
  std::string name;    // dotted name, e.g. drives.front_steer.torque_constant_Nm_per_A
  std::string source;  // "calibration" or "description"
  std::string why;     // e.g. "steer motor of unit 'front'"
};

struct EstimatedParameter {
  std::string name;        // config name
  int base = -1;           // index into base.base
};

struct RobotIdentifyConfig {
  std::string robot;                      // the description's `robot`
  std::string path;                       // the description file
  std::string tire_friction;              // "shared", "per_unit" or "mixed" (some units their own)
  BaseParameterResult base;
  std::vector<EstimatedParameter> estimated;
  std::vector<HeldParameter> held;
};

// Derives the config from a description read by ReadRobotDescription. Throws
// std::invalid_argument when the base parameters cannot be computed.
RobotIdentifyConfig DeriveIdentifyConfig(const RobotFile& file, const std::string& path);

// YAML in the config file's layout, each parameter with the combination it stands for.
std::string FormatIdentifyConfigYaml(const RobotIdentifyConfig& config);

// {"robot", "description_file", "tire_friction", "parameters": [{"name", "status", "combines",
//  "terms": [{"parameter", "coefficient"}], "value"}], "held": [{"name", "source", "why"}],
//  "not_identifiable": [...], "only_in_combination": [...]}
nlohmann::ordered_json IdentifyConfigJson(const RobotIdentifyConfig& config);

}  // namespace wmrid::id
