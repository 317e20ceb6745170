// The default identification config of a robot description (robot_config.hpp).
#include "wmrid/identification/robot_config.hpp"

#include <cstdio>

namespace wmrid::id {
namespace {

// A plain dotted name (no product, no group): usable as a config name of its own.
bool IsPlainName(const std::string& s) { return s.find_first_of("*{[") == std::string::npos; }

std::string Number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

}  // namespace

RobotIdentifyConfig DeriveIdentifyConfig(const RobotFile& file, const std::string& path) {
  RobotIdentifyConfig c;
  c.robot = file.robot;
  c.path = path;
  BaseParameterRequest rq;
  rq.description = file.model;
  rq.own_tire = file.own_tire;
  c.base = ComputeBaseParameters(rq);
  int own = 0;
  for (bool b : file.own_tire) own += b ? 1 : 0;
  const int nu = static_cast<int>(file.model.units.size());
  c.tire_friction = own == 0 ? "shared" : own == nu ? "per_unit" : "mixed";
  for (std::size_t i = 0; i < c.base.base.size(); ++i) {
    const BaseParameter& b = c.base.base[i];
    const std::string& lead = c.base.parameters[static_cast<std::size_t>(b.terms[0].parameter)].name;
    EstimatedParameter e;
    e.name = b.terms.size() == 1 && IsPlainName(lead) ? lead : b.name;
    e.base = static_cast<int>(i);
    c.estimated.push_back(e);
  }
  // Every motor's chain from the calibration, named by the unit it drives or steers.
  const auto& d = file.model;
  for (std::size_t m = 0; m < d.drives.size(); ++m) {
    std::string role = "motor";
    for (const auto& w : d.units) {
      if (w.drive == static_cast<int>(m)) role = "drive motor of unit '" + w.name + "'";
      if (w.steer == static_cast<int>(m)) role = "steer motor of unit '" + w.name + "'";
    }
    const std::string base = "drives." + d.drive_names[m] + ".";
    for (const char* key : {"torque_constant_Nm_per_A", "noload_current_A", "amplifier"})
      c.held.push_back({base + key, "calibration", role});
  }
  for (int k : c.base.not_identifiable) {
    c.held.push_back({c.base.parameters[static_cast<std::size_t>(k)].name, "description",
                      "not identifiable: the model does not see it at the description's values"});
  }
  return c;
}

std::string FormatIdentifyConfigYaml(const RobotIdentifyConfig& c) {
  std::string s = "%YAML:1.0\n---\n";
  s += "# Identification config derived from the robot description " + c.path +
       " (wmrid identify --print-config).\n";
  s += "# Base parameters computed from the generic model's regressor; settings not listed keep the\n";
  s += "# defaults of datasets/concic3/identify.yaml.\n";
  s += "description: \"default identification config of robot '" + c.robot + "', derived from its description\"\n";
  s += "parameters:\n";
  for (const EstimatedParameter& e : c.estimated) {
    const BaseParameter& b = c.base.base[static_cast<std::size_t>(e.base)];
    s += "  # = " + b.expression + " (description: " + Number(b.value) + ")\n";
    s += "  - { name: \"" + e.name + "\", status: free }\n";
  }
  for (const HeldParameter& h : c.held) {
    if (h.source != "description") continue;
    s += "  # " + h.why + "\n";
    s += "  - { name: \"" + h.name + "\", status: fixed }\n";
  }
  s += "# Tire friction: " + c.tire_friction + " (" +
       (c.tire_friction == "shared" ? std::string("one tire section for every unit") : "units with their own tire section have their own") +
       ").\n";
  s += "# Held at the calibration (wmrid calibrate all): the currents cannot separate K_t from the masses.\n";
  for (const HeldParameter& h : c.held)
    if (h.source == "calibration") s += "#   " + h.name + "   (" + h.why + ")\n";
  if (!c.base.only_in_combination.empty()) {
    s += "# Identifiable only in the combinations above (held at the description, the combination free):\n";
    for (int k : c.base.only_in_combination) s += "#   " + c.base.parameters[static_cast<std::size_t>(k)].name + "\n";
  }
  return s;
}

nlohmann::ordered_json IdentifyConfigJson(const RobotIdentifyConfig& c) {
  nlohmann::ordered_json j;
  j["robot"] = c.robot;
  j["description_file"] = c.path;
  j["tire_friction"] = c.tire_friction;
  nlohmann::ordered_json params = nlohmann::ordered_json::array();
  for (const EstimatedParameter& e : c.estimated) {
    const BaseParameter& b = c.base.base[static_cast<std::size_t>(e.base)];
    nlohmann::ordered_json p;
    p["name"] = e.name;
    p["status"] = "free";
    p["combines"] = b.expression;
    nlohmann::ordered_json terms = nlohmann::ordered_json::array();
    for (const BaseTerm& t : b.terms)
      terms.push_back({{"parameter", c.base.parameters[static_cast<std::size_t>(t.parameter)].name},
                       {"coefficient", t.coefficient}});
    p["terms"] = terms;
    p["value"] = b.value;
    params.push_back(p);
  }
  j["parameters"] = params;
  nlohmann::ordered_json held = nlohmann::ordered_json::array();
  for (const HeldParameter& h : c.held) held.push_back({{"name", h.name}, {"source", h.source}, {"why", h.why}});
  j["held"] = held;
  nlohmann::ordered_json ni = nlohmann::ordered_json::array(), oc = nlohmann::ordered_json::array();
  for (int k : c.base.not_identifiable) ni.push_back(c.base.parameters[static_cast<std::size_t>(k)].name);
  for (int k : c.base.only_in_combination) oc.push_back(c.base.parameters[static_cast<std::size_t>(k)].name);
  j["not_identifiable"] = ni;
  j["only_in_combination"] = oc;
  return j;
}

}  // namespace wmrid::id
