#include "wmrid/datasets/params_io.hpp"

#include <cctype>
#include <cmath>
#include <opencv2/core.hpp>
#include <set>
#include <stdexcept>

#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/structured_file.hpp"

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

void Parse(const std::string& path, Parsed* p) {
  OpenStructuredFile(path, FormatOfPath(path) == Format::kJson, &p->fs);
  const cv::FileNode root = p->fs.root();
  if (root.isNone()) return;
  if (!root.isMap()) throw InputError(path, 0, 0, "", "the top level must be a map of keys");
  const Schema& s = GetSchema();
  Walk(path, root, "", "", s.leaves, s.prefixes, true, p, &p->leaves);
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

// ---- writing ----

std::string RealText(double v) {
  std::string s = FormatNumber(v);
  // FileStorage reads a number without '.' or 'e' as a 32-bit int: keep it a double.
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::string QuotedText(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          throw std::invalid_argument("FormatParams: control character in a string");
        }
        out += c;
    }
  }
  return out + "\"";
}

std::string ValuesText(const double* v, int count, const std::string& key) {
  for (int j = 0; j < count; ++j) {
    if (!std::isfinite(v[j])) throw std::invalid_argument("FormatParams: '" + key + "' is not finite");
  }
  if (count == 1) return RealText(v[0]);
  std::string s = "[";
  for (int j = 0; j < count; ++j) s += (j ? ", " : "") + RealText(v[j]);
  return s + "]";
}

struct Node {
  std::string name;
  std::string value;  // leaves only
  std::vector<Node> children;
};

void Insert(Node& root, const std::string& dotted, const std::string& value) {
  Node* at = &root;
  std::size_t start = 0;
  while (true) {
    const auto dot = dotted.find('.', start);
    const std::string part = dotted.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    Node* next = nullptr;
    for (Node& ch : at->children) {
      if (ch.name == part) next = &ch;
    }
    if (!next) {
      at->children.push_back({part, "", {}});
      next = &at->children.back();
    }
    at = next;
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  at->value = value;
}

void EmitYaml(const Node& n, int depth, std::string* out) {
  for (const Node& ch : n.children) {
    out->append(2 * depth, ' ');
    if (ch.children.empty()) {
      *out += ch.name + ": " + ch.value + "\n";
    } else {
      *out += ch.name + ":\n";
      EmitYaml(ch, depth + 1, out);
    }
  }
}

void EmitJson(const Node& n, int depth, std::string* out) {
  *out += "{\n";
  for (std::size_t i = 0; i < n.children.size(); ++i) {
    const Node& ch = n.children[i];
    out->append(2 * (depth + 1), ' ');
    *out += "\"" + ch.name + "\": ";
    if (ch.children.empty()) {
      *out += ch.value;
    } else {
      EmitJson(ch, depth + 1, out);
    }
    *out += i + 1 < n.children.size() ? ",\n" : "\n";
  }
  out->append(2 * depth, ' ');
  *out += "}";
}

}  // namespace

std::vector<ParamKey> ParamSchema() {
  std::vector<ParamKey> keys;
  RobotConfig c;
  ForEachNumeric(c, [&](const char* name, double*, int count, Domain domain) { keys.push_back({name, count, domain}); });
  return keys;
}

RobotConfig ReadParams(const std::string& path, ParamStd* std_out) {
  Parsed p;
  Parse(path, &p);
  RobotConfig c;
  ParamStd s;
  Apply(path, p, true, c, std_out ? &s : nullptr);
  if (std_out) *std_out = std::move(s);
  return c;
}

void ApplyParamOverlay(const std::string& path, RobotConfig& config, ParamStd* std_out) {
  Parsed p;
  Parse(path, &p);
  RobotConfig c = config;
  ParamStd s;
  Apply(path, p, false, c, std_out ? &s : nullptr);
  config = std::move(c);
  if (std_out) {
    for (auto& [k, v] : s.std) std_out->std[k] = std::move(v);
  }
}

std::string FormatParams(const RobotConfig& config, const std::string& ext, const ParamStd* std,
                         const std::vector<std::string>* only_keys) {
  Format format{};
  if (!FormatOfExt(ext, &format)) throw std::invalid_argument("FormatParams: unsupported extension '" + ext + "'");
  const Schema& schema = GetSchema();
  if (only_keys) {
    for (const auto& k : *only_keys) {
      if (!schema.leaves.count(k)) throw std::invalid_argument("FormatParams: unknown key '" + k + "'");
    }
  }
  const auto wanted = [&](const std::string& key) {
    if (!only_keys) return true;
    for (const auto& k : *only_keys) {
      if (k == key) return true;
    }
    return false;
  };
  Node root;
  Insert(root, kRobot, QuotedText(config.robot));
  if (only_keys ? wanted(kDescription) : !config.description.empty()) {
    Insert(root, kDescription, QuotedText(config.description));
  }
  if (only_keys ? wanted(kSiteGravity) : config.physical.site.gravity_mps2 != kStandardGravity_mps2) {
    Insert(root, kSiteGravity, ValuesText(&config.physical.site.gravity_mps2, 1, kSiteGravity));
  }
  bool present_done = false;
  const auto present = [&] {
    if (!present_done && wanted(kLoadPresent)) Insert(root, kLoadPresent, config.physical.load.present ? "true" : "false");
    present_done = true;
  };
  ForEachNumeric(config, [&](const char* name, const double* values, int count, Domain) {
    if (std::string(name).rfind("load.", 0) == 0) present();
    if (wanted(name)) Insert(root, name, ValuesText(values, count, name));
  });
  present();
  if (std) {
    for (const auto& [name, values] : std->std) {
      const auto it = schema.numeric.find(name);
      if (it == schema.numeric.end()) throw std::invalid_argument("FormatParams: unknown std key '" + name + "'");
      if (static_cast<int>(values.size()) != it->second.count) {
        throw std::invalid_argument("FormatParams: std of '" + name + "' has the wrong size");
      }
      for (double v : values) {
        if (!(v >= 0) || !std::isfinite(v)) throw std::invalid_argument("FormatParams: std of '" + name + "' is invalid");
      }
    }
    for (const ParamKey& k : ParamSchema()) {
      const auto it = std->std.find(k.name);
      if (it != std->std.end() && wanted(k.name)) {
        Insert(root, std::string(kStd) + "." + k.name, ValuesText(it->second.data(), k.count, k.name));
      }
    }
  }
  std::string out;
  if (format == Format::kYaml) {
    out = "%YAML:1.0\n---\n";
    EmitYaml(root, 0, &out);
  } else {
    EmitJson(root, 0, &out);
    out += "\n";
  }
  return out;
}

void WriteParams(const std::string& path, const RobotConfig& config, const ParamStd* std,
                 const std::vector<std::string>* only_keys) {
  const Format format = FormatOfPath(path);
  WriteFileAtomic(path, FormatParams(config, format == Format::kYaml ? "yaml" : "json", std, only_keys));
}

}  // namespace wmrid
