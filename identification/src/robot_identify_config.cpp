// The config file of an identification on a robot description (robot_identify.hpp:
// ReadRobotIdentifyConfig), in the layout `wmrid identify --print-config --robot` prints.
#include <algorithm>

#include "wmrid/datasets/structured_file.hpp"
#include "wmrid/identification/robot_identify.hpp"

namespace wmrid::id {
namespace {

void ReadParameterList(const StructuredReader& rd, const cv::FileNode& ps, const RobotIdentifyConfig& derived,
                       std::vector<std::string>* fixed) {
  if (!ps.isSeq()) rd.Fail("parameters", "expected a list of {name, status}");
  std::vector<std::string> seen;
  int i = 0;
  for (const auto& item : ps) {
    const std::string where = "parameters[" + std::to_string(i++) + "]";
    rd.Keys(item, where, {"name", "status"});
    const std::string name = rd.Str(item["name"], where + ".name");
    const std::string status = item["status"].isNone() ? "free" : rd.OneOf(item["status"], where + ".status", {"free", "fixed"});
    if (std::find(seen.begin(), seen.end(), name) != seen.end()) rd.Fail(where + ".name", "parameter '" + name + "' is listed twice");
    seen.push_back(name);
    const bool estimated = std::any_of(derived.estimated.begin(), derived.estimated.end(),
                                       [&](const EstimatedParameter& e) { return e.name == name; });
    const bool held = std::any_of(derived.held.begin(), derived.held.end(),
                                  [&](const HeldParameter& h) { return h.name == name && h.source == "description"; });
    if (!estimated && !held) {
      std::string names;
      for (const EstimatedParameter& e : derived.estimated) names += (names.empty() ? "" : ", ") + e.name;
      rd.Fail(where + ".name", "'" + name + "' is not a parameter of robot '" + derived.robot + "' (" + derived.path +
                                   "; its parameters: " + names + ")");
    }
    if (held && status == "free")
      rd.Fail(where + ".status", "'" + name + "' is not identifiable from the currents at the description's values: only fixed");
    if (estimated && status == "fixed") fixed->push_back(name);
  }
}

}  // namespace

RobotIdentifyOptions ReadRobotIdentifyConfig(const std::string& path, const RobotIdentifyConfig& derived) {
  RobotIdentifyOptions o;
  o.config = derived;
  o.source = path;
  const StructuredReader rd{path};
  const bool json = path.size() > 5 && path.compare(path.size() - 5, 5, ".json") == 0;
  cv::FileStorage fs;
  OpenStructuredFile(path, json, &fs);
  const cv::FileNode root = fs.root();
  if (root.isNone() || root.empty()) return o;
  rd.Keys(root, "", {"description", "parameters", "difference_span", "min_contact_speed_mps", "ar_order", "hac_lags",
                     "identifiability", "adequacy", "discretisation_correction"});
  RobotIdentifySettings& s = o.settings;
  if (!root["parameters"].isNone()) ReadParameterList(rd, root["parameters"], derived, &o.fixed);
  if (!root["difference_span"].isNone()) s.difference_span = rd.Int(root["difference_span"], "difference_span", 1, 20);
  if (!root["min_contact_speed_mps"].isNone()) s.min_contact_speed_mps = rd.Num(root["min_contact_speed_mps"], "min_contact_speed_mps");
  if (s.min_contact_speed_mps < 0) rd.Fail("min_contact_speed_mps", "must be >= 0");
  if (!root["discretisation_correction"].isNone())
    s.discretisation_correction = rd.OneOf(root["discretisation_correction"], "discretisation_correction", {"simulation", "none"}) == "simulation";
  if (!root["ar_order"].isNone()) s.ar_order = rd.Int(root["ar_order"], "ar_order", 0, 20);
  if (!root["hac_lags"].isNone()) s.hac_lags = rd.Int(root["hac_lags"], "hac_lags", 0, 1000);
  if (!root["identifiability"].isNone()) {
    const cv::FileNode n = root["identifiability"];
    rd.Keys(n, "identifiability", {"max_relative_std", "weak_relative_std"});
    if (!n["max_relative_std"].isNone()) s.max_relative_std = rd.Pos(n["max_relative_std"], "identifiability.max_relative_std");
    if (!n["weak_relative_std"].isNone()) s.weak_relative_std = rd.Pos(n["weak_relative_std"], "identifiability.weak_relative_std");
  }
  if (!root["adequacy"].isNone()) {
    const cv::FileNode n = root["adequacy"];
    AdequacyConfig& a = s.adequacy;
    rd.Keys(n, "adequacy", {"max_whitened_rms", "max_lag1_autocorrelation", "min_validation_fit_percent", "on_failure"});
    if (!n["max_whitened_rms"].isNone()) a.max_whitened_rms = rd.Pos(n["max_whitened_rms"], "adequacy.max_whitened_rms");
    if (!n["max_lag1_autocorrelation"].isNone())
      a.max_lag1_autocorrelation = rd.Pos(n["max_lag1_autocorrelation"], "adequacy.max_lag1_autocorrelation");
    if (!n["min_validation_fit_percent"].isNone())
      a.min_validation_fit_percent = rd.Num(n["min_validation_fit_percent"], "adequacy.min_validation_fit_percent");
    if (!n["on_failure"].isNone()) a.fail_is_error = rd.OneOf(n["on_failure"], "adequacy.on_failure", {"error", "warn"}) == "error";
  }
  return o;
}

}  // namespace wmrid::id
