#include "wmrid/datasets/params_io.hpp"

#include <cctype>
#include <cmath>
#include <opencv2/core.hpp>
#include <set>
#include <stdexcept>

#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/robot_description.hpp"
#include "wmrid/datasets/structured_file.hpp"
#include "wmrid/models/robot/assembly.hpp"
#include "wmrid/models/robot/from_params.hpp"

namespace wmrid {
namespace {

enum class Format { kYaml, kJson };

constexpr const char* kRobot = "robot";
constexpr const char* kDescription = "description";
constexpr const char* kLoadPresent = "load.present";
// Optional in every file (default standard gravity), written only when it is not the default.
constexpr const char* kSiteGravity = "site.gravity_mps2";
constexpr const char* kStd = "std";
// A calibration file's covariance of its fits (calibration_output.hpp), read by identification's
// ReadCalibrationCovariance; a parameter reader passes over it.
constexpr const char* kCovariance = "covariance";

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool FormatOfExt(std::string ext, Format* format) {
  ext = Lower(ext);
  if (!ext.empty() && ext.front() == '.') ext.erase(0, 1);
  if (ext == "yaml" || ext == "yml") {
    *format = Format::kYaml;
  } else if (ext == "json") {
    *format = Format::kJson;
  } else {
    return false;
  }
  return true;
}

Format FormatOfPath(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  const auto dot = base.find_last_of('.');
  const std::string ext = dot == std::string::npos ? "" : base.substr(dot + 1);
  Format f{};
  if (!FormatOfExt(ext, &f)) {
    throw InputError(path, 0, 0, "",
                     "unsupported parameter file extension '" + ext + "' (use .yaml, .yml or .json)");
  }
  return f;
}

// Every numeric field of a whole config, physical then config, in schema order.
template <typename C, typename F>
void ForEachNumeric(C& c, F&& f) {
  ForEachPhysical(c.physical, f);
  ForEachConfig(c, f);
}

struct Schema {
  std::map<std::string, ParamKey> numeric;
  std::set<std::string> leaves;           // numeric + robot, description, load.present
  std::set<std::string> prefixes;         // interior maps of `leaves`
  std::set<std::string> numeric_prefixes; // interior maps of the numeric names (for `std`)
};

void AddPrefixes(const std::string& name, std::set<std::string>* prefixes) {
  for (auto dot = name.find('.'); dot != std::string::npos; dot = name.find('.', dot + 1)) {
    prefixes->insert(name.substr(0, dot));
  }
}

const Schema& GetSchema() {
  static const Schema schema = [] {
    Schema s;
    for (const ParamKey& k : ParamSchema()) {
      s.numeric.emplace(k.name, k);
      s.leaves.insert(k.name);
      AddPrefixes(k.name, &s.prefixes);
      AddPrefixes(k.name, &s.numeric_prefixes);
    }
    for (const char* name : {kRobot, kDescription, kLoadPresent, kSiteGravity}) {
      s.leaves.insert(name);
      AddPrefixes(name, &s.prefixes);
    }
    return s;
  }();
  return schema;
}

std::string ShowNumber(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return FormatNumber(v);
}

std::string TypeName(const cv::FileNode& n) {
  if (n.isInt() || n.isReal()) return "a number";
  if (n.isString()) return "a string";
  if (n.isSeq()) return "a sequence";
  if (n.isMap()) return "a map";
  return "nothing";
}

// The file's tree, flattened to its leaves by dotted name. The FileStorage owns the nodes.
struct Parsed {
  cv::FileStorage fs;
  std::map<std::string, cv::FileNode> leaves;
  std::map<std::string, cv::FileNode> std_leaves;
};

void Walk(const std::string& path, const cv::FileNode& map, const std::string& prefix,
          const std::string& shown_prefix, const std::set<std::string>& leaves,
          const std::set<std::string>& prefixes, bool top, Parsed* out,
          std::map<std::string, cv::FileNode>* sink) {
  std::set<std::string> seen;
  for (auto it = map.begin(); it != map.end(); ++it) {
    const cv::FileNode child = *it;
    const std::string name = child.name();
    const std::string full = prefix.empty() ? name : prefix + "." + name;
    const std::string shown = shown_prefix + full;
    if (!seen.insert(name).second) throw InputError(path, 0, 0, shown, "duplicate key");
    if (top && name == kCovariance) continue;
    if (top && name == kStd) {
      if (!child.isMap()) throw InputError(path, 0, 0, shown, "expected a map, got " + TypeName(child));
      const Schema& s = GetSchema();
      std::set<std::string> numeric;
      for (const auto& kv : s.numeric) numeric.insert(kv.first);
      Walk(path, child, "", "std.", numeric, s.numeric_prefixes, false, out, &out->std_leaves);
    } else if (leaves.count(full)) {
      (*sink)[full] = child;
    } else if (prefixes.count(full)) {
      if (!child.isMap()) throw InputError(path, 0, 0, shown, "expected a map, got " + TypeName(child));
      Walk(path, child, full, shown_prefix, leaves, prefixes, false, out, sink);
    } else {
      throw InputError(path, 0, 0, shown, "unknown key");
    }
  }
}

// A file of the old parameter schema (DESIGN.md §3 before the robot descriptions), for the conversion.
void ParseOldSchema(const std::string& path, Parsed* p) {
  OpenStructuredFile(path, FormatOfPath(path) == Format::kJson, &p->fs);
  const cv::FileNode root = p->fs.root();
  if (root.isNone()) return;
  if (!root.isMap()) throw InputError(path, 0, 0, "", "the top level must be a map of keys");
  const Schema& s = GetSchema();
  Walk(path, root, "", "", s.leaves, s.prefixes, true, p, &p->leaves);
}

// Every description-schema name of the CONCIC III set, with the parameter-set names it holds.
using OldNameMap = std::map<std::string, std::vector<std::pair<std::string, int>>>;
const OldNameMap& OldNames() {
  static const OldNameMap map = [] {
    OldNameMap m;
    std::vector<std::string> old = {kRobot, kDescription, kLoadPresent, kSiteGravity};
    for (const ParamKey& k : ParamSchema()) old.push_back(k.name);
    for (const std::string& o : old) {
      for (const NewName& n : NewNamesOfOldKey(o)) m[n.key].emplace_back(o, n.element);
    }
    return m;
  }();
  return map;
}

// A partial file (an overlay) in the description schema, its leaves renamed to the parameter
// set's names. Only names that hold one parameter of the set by themselves may appear: a wheel's
// values and positions are shared by units in the CONCIC III model.
void CollectOverlay(const std::string& path, const cv::FileNode& map, const std::string& prefix, bool in_std,
                    Parsed* out) {
  std::set<std::string> seen;
  for (auto it = map.begin(); it != map.end(); ++it) {
    const cv::FileNode child = *it;
    const std::string name = child.name();
    const std::string full = prefix.empty() ? name : prefix + "." + name;
    const std::string shown = in_std ? "std." + full : full;
    if (!seen.insert(name).second) throw InputError(path, 0, 0, shown, "duplicate key");
    if (prefix.empty() && !in_std && name == kStd) {
      if (!child.isMap()) throw InputError(path, 0, 0, shown, "expected a map, got " + TypeName(child));
      CollectOverlay(path, child, "", true, out);
      continue;
    }
    if (prefix.empty() && !in_std && name == kCovariance) continue;
    if (prefix.empty() && (name == "geometry" || name == "wheel" || name == "drive" || name == "site")) {
      std::string leaf = full;
      for (cv::FileNode n = child; n.isMap() && n.size() > 0; n = *n.begin()) leaf += "." + (*n.begin()).name();
      throw InputError(path, 0, 0, in_std ? "std." + leaf : leaf, OldSchemaMessage(leaf));
    }
    const auto found = OldNames().find(full);
    if (found == OldNames().end()) {
      if (child.isMap()) {
        CollectOverlay(path, child, full, in_std, out);
        continue;
      }
      throw InputError(path, 0, 0, shown, "unknown key");
    }
    if (found->second.size() != 1 || found->second.front().second >= 0 ||
        NewNamesOfOldKey(found->second.front().first).size() != 1) {
      throw InputError(path, 0, 0, shown,
                       "not in a partial parameter file: the CONCIC III model shares it between units; give a "
                       "complete robot description instead");
    }
    const std::string& old = found->second.front().first;
    if (in_std && (old == kRobot || old == kDescription || old == kLoadPresent || old == kSiteGravity)) {
      throw InputError(path, 0, 0, shown, "unknown key");
    }
    (in_std ? out->std_leaves : out->leaves)[old] = child;
  }
}

void ParseOverlay(const std::string& path, Parsed* p) {
  OpenStructuredFile(path, FormatOfPath(path) == Format::kJson, &p->fs);
  const cv::FileNode root = p->fs.root();
  if (root.isNone()) return;
  if (!root.isMap()) throw InputError(path, 0, 0, "", "the top level must be a map of keys");
  CollectOverlay(path, root, "", false, p);
}

double ReadNumber(const std::string& path, const std::string& key, const cv::FileNode& n, const std::string& what) {
  if (n.isInt()) return static_cast<double>(static_cast<int>(n));
  if (n.isReal()) return static_cast<double>(n);
  throw InputError(path, 0, 0, key, "expected " + what + ", got " + TypeName(n));
}

std::vector<double> ReadValues(const std::string& path, const std::string& key, const cv::FileNode& n,
                               int count, const Domain& domain, bool is_std) {
  std::vector<double> v;
  if (count == 1) {
    v.push_back(ReadNumber(path, key, n, "a number"));
  } else {
    const std::string what = "a sequence of " + std::to_string(count) + " numbers";
    if (!n.isSeq()) throw InputError(path, 0, 0, key, "expected " + what + ", got " + TypeName(n));
    if (static_cast<int>(n.size()) != count) {
      throw InputError(path, 0, 0, key, "expected " + what + ", got " + std::to_string(n.size()) + " elements");
    }
    for (auto it = n.begin(); it != n.end(); ++it) v.push_back(ReadNumber(path, key, *it, what));
  }
  for (std::size_t j = 0; j < v.size(); ++j) {
    const std::string where = count > 1 ? "element " + std::to_string(j) + ": " : "";
    if (!std::isfinite(v[j])) throw InputError(path, 0, 0, key, where + "value " + ShowNumber(v[j]) + " is not finite");
    if (is_std && v[j] < 0) {
      throw InputError(path, 0, 0, key, where + "standard deviation " + ShowNumber(v[j]) + " is negative");
    }
    if (!is_std && !domain.Contains(v[j])) {
      throw InputError(path, 0, 0, key,
                       where + "value " + ShowNumber(v[j]) + " outside its domain [" + ShowNumber(domain.lower) +
                           ", " + ShowNumber(domain.upper) + "]");
    }
  }
  return v;
}

std::string ReadString(const std::string& path, const std::string& key, const cv::FileNode& n) {
  if (!n.isString()) throw InputError(path, 0, 0, key, "expected a string, got " + TypeName(n));
  const std::string s = static_cast<std::string>(n);
  // The writer escapes only \n and \t: other control characters would not be written back.
  for (char c : s) {
    if (static_cast<unsigned char>(c) < 0x20 && c != '\n' && c != '\t') {
      throw InputError(path, 0, 0, key, "control character in a string");
    }
  }
  return s;
}

bool ReadFlag(const std::string& path, const std::string& key, const cv::FileNode& n) {
  if (n.isInt()) {
    const int v = static_cast<int>(n);
    if (v == 0 || v == 1) return v == 1;
  } else if (n.isString()) {
    const std::string s = static_cast<std::string>(n);
    if (s == "true" || s == "false") return s == "true";
  }
  throw InputError(path, 0, 0, key, "expected 0, 1, true or false");
}

// Applies the parsed file to `c`; `complete` requires every key.
void Apply(const std::string& path, const Parsed& p, bool complete, RobotConfig& c, ParamStd* std_out) {
  const auto find = [&](const char* key) -> const cv::FileNode* {
    const auto it = p.leaves.find(key);
    if (it != p.leaves.end()) return &it->second;
    if (complete) throw InputError(path, 0, 0, key, "missing (every key is required in a complete parameter file)");
    return nullptr;
  };
  if (const cv::FileNode* n = find(kRobot)) {
    const std::string robot = ReadString(path, kRobot, *n);
    if (robot.empty()) throw InputError(path, 0, 0, kRobot, "must not be empty");
    // An overlay (calibration output) was measured on one robot: never relabel another's set.
    if (!complete && robot != c.robot) {
      throw InputError(path, 0, 0, kRobot, "is '" + robot + "' but the parameters it applies to are for '" + c.robot + "'");
    }
    c.robot = robot;
  }
  if (const auto it = p.leaves.find(kDescription); it != p.leaves.end()) {
    c.description = ReadString(path, kDescription, it->second);
  }
  if (const cv::FileNode* n = find(kLoadPresent)) c.physical.load.present = ReadFlag(path, kLoadPresent, *n);
  if (const auto it = p.leaves.find(kSiteGravity); it != p.leaves.end()) {
    const Domain& d = kSiteGravityDomain_mps2;
    const double g = ReadNumber(path, kSiteGravity, it->second, "a number");
    if (!std::isfinite(g)) throw InputError(path, 0, 0, kSiteGravity, "value " + ShowNumber(g) + " is not finite");
    if (!d.Contains(g)) {
      throw InputError(path, 0, 0, kSiteGravity,
                       "value " + ShowNumber(g) + " outside the range of local gravity on the Earth's surface [" +
                           ShowNumber(d.lower) + ", " + ShowNumber(d.upper) + "] m/s^2 (standard gravity " +
                           ShowNumber(kStandardGravity_mps2) + ")");
    }
    c.physical.site.gravity_mps2 = g;
  }
  ForEachNumeric(c, [&](const char* name, double* values, int count, Domain domain) {
    const cv::FileNode* n = find(name);
    if (!n) return;
    const std::vector<double> v = ReadValues(path, name, *n, count, domain, false);
    for (int j = 0; j < count; ++j) values[j] = v[j];
  });
  std::string why;
  if (!c.physical.IsValid(&why)) {
    const std::string key = why.substr(0, why.find('['));
    std::string message = "invalid value";
    if (key == "drive.left.amplifier.continuous_current_A" || key == "drive.right.amplifier.continuous_current_A") {
      const DriveParams<double>& d = key.rfind("drive.left", 0) == 0 ? c.physical.left : c.physical.right;
      message = "continuous current " + ShowNumber(d.continuous_current_A) + " exceeds the peak current " +
                ShowNumber(d.peak_current_A);
    }
    throw InputError(path, 0, 0, key, message);
  }
  if (std_out) {
    const Schema& s = GetSchema();
    for (const auto& [name, node] : p.std_leaves) {
      const ParamKey& k = s.numeric.at(name);
      std_out->std[name] = ReadValues(path, "std." + name, node, k.count, k.domain, true);
    }
  } else {
    // Still validate them: a malformed std entry is an error whether or not the caller wants it.
    const Schema& s = GetSchema();
    for (const auto& [name, node] : p.std_leaves) {
      const ParamKey& k = s.numeric.at(name);
      ReadValues(path, "std." + name, node, k.count, k.domain, true);
    }
  }
}

}  // namespace

std::vector<ParamKey> ParamSchema() {
  std::vector<ParamKey> keys;
  RobotConfig c;
  ForEachNumeric(c, [&](const char* name, double*, int count, Domain domain) { keys.push_back({name, count, domain}); });
  return keys;
}

RobotConfig ConfigFromDescription(const RobotFile& file, const std::string& path, ParamStd* std_out) {
  RobotConfig c;
  robot::DescriptionProblem prob;
  if (!robot::ParamsFromDescription(file.model, &c.physical, &prob)) {
    const std::string key =
        prob.unit >= 0 ? "wheels." + file.model.units[prob.unit].name + "." + prob.field : prob.field;
    throw InputError(path, 0, 0, key, "not the CONCIC III layout: " + prob.message);
  }
  std::string why;
  if (!c.physical.IsValid(&why)) {
    const std::string old = why.substr(0, why.find('['));
    const std::vector<NewName> names = NewNamesOfOldKey(old);
    throw InputError(path, 0, 0, names.empty() ? old : names.front().key,
                     "invalid value for the CONCIC III model (" + old + " of models/params.hpp)");
  }
  c.robot = file.robot;
  c.description = file.description;
  c.sensors = file.sensors;
  c.disturbance = file.disturbance;
  c.control = file.control;
  if (std_out) {
    std_out->std.clear();
    for (const auto& [key, values] : file.std) {
      const auto it = OldNames().find(key);
      if (it == OldNames().end()) continue;  // no parameter of the CONCIC III set (e.g. body.centre_of_mass_m)
      for (const auto& [old, element] : it->second) {
        std_out->std[old] = element < 0 ? values : std::vector<double>{values.at(element)};
      }
    }
  }
  return c;
}

RobotConfig ReadOldSchemaParams(const std::string& path, ParamStd* std_out) {
  {
    cv::FileStorage fs;
    OpenStructuredFile(path, FormatOfPath(path) == Format::kJson, &fs);
    for (const char* key : {"wheels", "drives"}) {
      if (fs.root().isMap() && !fs.root()[key].isNone()) {
        throw InputError(path, 0, 0, key, "already in the robot-description schema: nothing to convert");
      }
    }
  }
  Parsed p;
  ParseOldSchema(path, &p);
  RobotConfig c;
  ParamStd s;
  Apply(path, p, true, c, std_out ? &s : nullptr);
  if (std_out) *std_out = std::move(s);
  return c;
}

void ConvertOldSchemaParams(const std::string& in, const std::string& out) {
  CheckOutputsAreNotInputs({{"--in", in}}, {{"--out", out}});
  ParamStd std;
  const RobotConfig c = ReadOldSchemaParams(in, &std);
  // The old schema's domains let through a few robots the description's checks refuse (a castor
  // without trail, a wheel centre above G): say so, naming the new key, before writing anything.
  const RobotFile f = DescriptionFileOf(c, &std);
  robot::DescriptionProblem prob;
  if (robot::FindProblem(f.model, &prob)) {
    const std::string key = prob.unit >= 0 ? "wheels." + f.model.units[prob.unit].name + "." + prob.field : prob.field;
    throw InputError(in, 0, 0, key, "cannot be converted: " + prob.message);
  }
  WriteParams(out, c, &std);
}

RobotConfig ReadParams(const std::string& path, ParamStd* std_out) {
  return ConfigFromDescription(ReadRobotDescription(path), path, std_out);
}

void ApplyParamOverlay(const std::string& path, RobotConfig& config, ParamStd* std_out) {
  Parsed p;
  ParseOverlay(path, &p);
  RobotConfig c = config;
  ParamStd s;
  try {
    Apply(path, p, false, c, std_out ? &s : nullptr);
  } catch (const InputError& e) {
    // Apply names the parameter set's key: report the file's.
    const bool is_std = e.key.rfind("std.", 0) == 0;
    const std::string old = is_std ? e.key.substr(4) : e.key;
    const std::vector<NewName> names = NewNamesOfOldKey(old);
    if (names.empty() || names.front().key == old) throw;
    throw InputError(e.file, e.line, e.column, (is_std ? "std." : "") + names.front().key, e.message);
  }
  config = std::move(c);
  if (std_out) {
    for (auto& [k, v] : s.std) std_out->std[k] = std::move(v);
  }
}

RobotFile DescriptionFileOf(const RobotConfig& config, const ParamStd* std) {
  RobotFile f;
  f.robot = config.robot;
  f.description = config.description;
  f.model = robot::DescriptionFromParams(config.physical, config.robot);
  f.own_tire.assign(f.model.units.size(), false);
  f.sensors = config.sensors;
  f.disturbance = config.disturbance;
  f.control = config.control;
  if (std) {
    const Schema& schema = GetSchema();
    for (const auto& [name, values] : std->std) {
      const auto it = schema.numeric.find(name);
      if (it == schema.numeric.end()) throw std::invalid_argument("FormatParams: unknown std key '" + name + "'");
      if (static_cast<int>(values.size()) != it->second.count) {
        throw std::invalid_argument("FormatParams: std of '" + name + "' has the wrong size");
      }
      for (const NewName& n : NewNamesOfOldKey(name)) {
        if (n.element < 0) {
          f.std[n.key] = values;
        } else {
          auto& v = f.std[n.key];
          v.resize(2, 0.0);
          v[n.element] = values[0];
        }
      }
    }
  }
  return f;
}

std::string FormatParams(const RobotConfig& config, const std::string& ext, const ParamStd* std,
                         const std::vector<std::string>* only_keys) {
  Format format{};
  if (!FormatOfExt(ext, &format)) throw std::invalid_argument("FormatParams: unsupported extension '" + ext + "'");
  std::vector<std::string> keys;
  if (only_keys) {
    const Schema& schema = GetSchema();
    for (const std::string& k : *only_keys) {
      if (!schema.leaves.count(k)) throw std::invalid_argument("FormatParams: unknown key '" + k + "'");
      for (const NewName& n : NewNamesOfOldKey(k)) {
        if (k == kSiteGravity && config.physical.site.gravity_mps2 == kStandardGravity_mps2) continue;
        keys.push_back(n.key);
      }
    }
  }
  return FormatRobotDescription(DescriptionFileOf(config, std), format == Format::kYaml ? "yaml" : "json",
                                only_keys ? &keys : nullptr);
}

void WriteParams(const std::string& path, const RobotConfig& config, const ParamStd* std,
                 const std::vector<std::string>* only_keys) {
  const Format format = FormatOfPath(path);
  WriteFileAtomic(path, FormatParams(config, format == Format::kYaml ? "yaml" : "json", std, only_keys));
}

}  // namespace wmrid
