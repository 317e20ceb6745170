#include "wmrid/calibration/calibrate.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>

#include "wmrid/calibration/format.hpp"
#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/error.hpp"

namespace wmrid::calibration {

const char* const kStdNote =
    "std: standard errors from ceres::Covariance, (J^T W J)^-1 with the robust loss's IRLS weights W, "
    "scaled by the weighted residual variance s^2 = sum(w r^2) / (sum(w) - n_coef)";

namespace {

std::string Where(const std::string& path, int line) { return path + ":" + std::to_string(line); }

std::vector<AmplifierCalibration> FitAmplifiers(const CalibrateRequest& q) {
  std::vector<AmplifierCalibration> jobs;
  for (const AmplifierData& data : q.amplifiers) {
    AmplifierCalibration j;
    j.data = data;
    j.drive = q.drive ? *q.drive : AmplifierDrive(j.data, q.drives);
    j.name = j.data.name.empty() ? std::filesystem::path(j.data.path).stem().string() : j.data.name;
    for (const auto& other : jobs) {
      if (other.drive == j.drive) {
        throw std::invalid_argument(j.data.path + " and " + other.data.path + " are both for the " + j.drive +
                                    " drive: give one amplifier file per drive");
      }
    }
    std::string why;
    if (!FitAmplifier(j.data, q.amplifier, &j.fit, &why)) throw NoUsableResult(j.data.path + ": " + why);
    jobs.push_back(std::move(j));
  }
  return jobs;
}

std::vector<NoloadCalibration> FitNoloads(const CalibrateRequest& q) {
  NoloadFitOptions opt;
  opt.fit = q.amplifier.fit;
  opt.torque_constant_fit = opt.fit;
  std::vector<NoloadCalibration> jobs;
  for (const NoloadData& d : q.noload) {
    const std::string drive = q.drive ? *q.drive : NoloadDrive(d, q.drives);
    auto it = std::find_if(jobs.begin(), jobs.end(), [&](const NoloadCalibration& j) { return j.drive == drive; });
    if (it == jobs.end()) jobs.push_back({d, drive, {}});
    else MergeNoloadData(it->data, d);
  }
  for (auto& j : jobs) {
    std::string why;
    if (!FitNoload(j.data, opt, &j.fit, &why)) throw NoUsableResult(j.data.paths.front() + ": " + why);
  }
  return jobs;
}

// Every drive needs its amplifier line and both no-load curves; a missing one would silently keep
// the parameters' nominal curve.
std::vector<std::string> MissingCurves(const CalibrateResult& r, const BenchDrives& drives) {
  std::vector<std::string> missing;
  const bool concic3 = drives.key_prefix == Concic3Drives().key_prefix;
  for (const std::string& drive : drives.names) {
    const std::string p = drives.key_prefix + drive + ".";
    if (std::none_of(r.amplifiers.begin(), r.amplifiers.end(), [&](const auto& j) { return j.drive == drive; })) {
      missing.push_back(p + (concic3 ? "amplifier (no AMP_*.csv for it)" : "amplifier (no amplifier file for it)"));
    }
    const auto set = std::find_if(r.noload.begin(), r.noload.end(), [&](const auto& j) { return j.drive == drive; });
    if (set == r.noload.end() || !set->fit.forward) missing.push_back(p + "noload_current_A.forward");
    if (set == r.noload.end() || !set->fit.reverse) missing.push_back(p + "noload_current_A.reverse");
  }
  return missing;
}

Json FitJson(const FitResult& f, const std::vector<std::string>& names) {
  Json j = Json::object();
  for (std::size_t k = 0; k < names.size(); ++k) j[names[k]] = ValueStdJson(f.coef[k], f.std[k]);
  Json cov = Json::array();
  for (int a = 0; a < f.n_coef; ++a) {
    Json row = Json::array();
    for (int b = 0; b < f.n_coef; ++b) row.push_back(f.covariance(a, b));
    cov.push_back(row);
  }
  j["covariance"] = cov;
  j["n"] = f.n;
  j["dof"] = f.dof;
  j["residual_std"] = f.residual_std;
  j["robust_scale"] = f.robust_scale;
  j["r_squared"] = f.r_squared;
  j["r_squared_weighted"] = f.r_squared_weighted;
  j["max_abs_residual"] = f.max_abs_residual;
  j["loss"] = LossName(f.loss);
  j["loss_scale"] = f.loss_scale;
  return j;
}

void AmplifierJson(const AmplifierCalibration& j, const std::string& key_prefix, Json* out) {
  const auto& f = j.fit.line.fit;
  const std::string p = key_prefix + j.drive + ".amplifier.";
  (*out)["fits"][p + "gain_A_per_V"] = ValueStdJson(f.coef[1], f.std[1]);
  (*out)["fits"][p + "offset_A"] = ValueStdJson(f.coef[0], f.std[0]);
  Json a = FitJson(f, {"offset_A", "gain_A_per_V"});
  a["file"] = j.data.path;
  a["drive"] = j.drive;
  a["serial"] = j.data.serial;
  const std::size_t mi = j.fit.line.index[f.max_residual_index];
  a["largest_residual"] = Json{{"A", f.residuals[f.max_residual_index]},
                               {"dac_V", j.data.dac_V[mi]},
                               {"at", Where(j.data.path, j.data.line[mi])}};
  Json outliers = Json::array();
  for (std::size_t k : f.outliers) outliers.push_back(Where(j.data.path, j.data.line[j.fit.line.index[k]]));
  a["outliers"] = outliers;
  Json at = Json::array();
  for (std::size_t i : j.fit.saturated) at.push_back(Where(j.data.path, j.data.line[i]));
  Json sat = Json{{"excluded", j.fit.saturated.size()}, {"at", at}};
  if (j.fit.clamp_positive_A) sat["clamp_positive_A"] = *j.fit.clamp_positive_A;
  if (j.fit.clamp_negative_A) sat["clamp_negative_A"] = *j.fit.clamp_negative_A;
  a["saturation"] = sat;
  if (j.fit.clamp_positive_A && j.fit.clamp_negative_A && j.fit.clamp_std_A) {
    (*out)["fits"][p + "peak_current_A"] =
        ValueStdJson(0.5 * (*j.fit.clamp_positive_A - *j.fit.clamp_negative_A), *j.fit.clamp_std_A);
  }
  if (j.fit.up && j.fit.down) {
    a["hysteresis"] = Json{
        {"tested", true},
        {"offset_up_minus_down_A", ValueStdJson(j.fit.hysteresis_offset_A, j.fit.hysteresis_offset_std_A)},
        {"ci_A", std::vector<double>{j.fit.hysteresis_ci_low_A, j.fit.hysteresis_ci_high_A}},
        {"gain_up_minus_down_A_per_V", ValueStdJson(j.fit.hysteresis_gain_A_per_V, j.fit.hysteresis_gain_std_A_per_V)},
        {"significant", j.fit.hysteresis_significant},
        {"up", FitJson(j.fit.up->fit, {"offset_A", "gain_A_per_V"})},
        {"down", FitJson(j.fit.down->fit, {"offset_A", "gain_A_per_V"})}};
  } else {
    a["hysteresis"] = Json{{"tested", false}};
  }
  if (j.fit.pin9) a["pin9"] = FitJson(j.fit.pin9->fit, {"offset_V", "gain_V_per_V"});
  if (j.fit.pin8) a["pin8"] = FitJson(j.fit.pin8->fit, {"offset_A", "gain_A_per_V"});
  (*out)["amplifiers"][j.name] = a;
}

void NoloadJson(const NoloadCalibration& j, const std::string& key_prefix, Json* out) {
  const auto& d = j.data;
  const std::string p = key_prefix + j.drive + ".";
  Json s = Json{{"files", d.paths},
                {"drive", j.drive},
                {"armature_resistance_ohm", d.armature_resistance_ohm},
                {"gear_ratio", d.gear_ratio}};
  for (const auto* df : {&j.fit.forward, &j.fit.reverse}) {
    if (!*df) continue;
    const auto& x = **df;
    const char* dir = x.direction > 0 ? "forward" : "reverse";
    (*out)["fits"][p + "noload_current_A." + dir] = ValueStdJson(x.fit.coef, x.fit.std);
    Json o = FitJson(x.fit, {"c0_A", "c1_A_s", "c2_A_s2"});
    const std::size_t mi = x.index[x.fit.max_residual_index];
    o["largest_residual"] = Json{{"A", x.fit.residuals[x.fit.max_residual_index]}, {"at", Where(d.paths[d.file[mi]], d.line[mi])}};
    Json outliers = Json::array();
    for (std::size_t k : x.fit.outliers) outliers.push_back(Where(d.paths[d.file[x.index[k]]], d.line[x.index[k]]));
    o["outliers"] = outliers;
    o["friction_power_W"] = x.friction_power_W;
    o["friction_torque_Nm"] = x.friction_torque_Nm;
    o["max_friction_power_W"] = x.max_friction_power_W;
    o["speed_at_max_power_radps"] = x.speed_at_max_power_radps;
    o["friction_torque_curve_Nm"] = ValueStdJson(x.torque_coef, x.torque_std);
    s[dir] = o;
  }
  const auto& kt = j.fit.torque_constant;
  (*out)["fits"][p + "torque_constant_Nm_per_A"] = ValueStdJson(kt.coef[0], kt.std[0]);
  Json k = FitJson(kt, {"torque_constant_Nm_per_A"});
  k["motor_side_Nm_per_A"] = ValueStdJson(j.fit.motor_torque_constant_Nm_per_A, j.fit.motor_torque_constant_std);
  k["power_balance_median"] = j.fit.power_balance_median;
  s["torque_constant"] = k;
  (*out)["noload"][d.motor_set] = s;
}

std::string AmplifierText(const AmplifierCalibration& j) {
  const auto& f = j.fit.line.fit;
  const std::size_t mi = j.fit.line.index[f.max_residual_index];
  std::string text;
  char b[512];
  std::snprintf(b, sizeof b, "%s (%s drive): I = g V + o, g = %s A/V, o = %s A\n"
                "  R^2 %.6f (weighted %.7f), largest residual %.3g A at %s, %zu clamped points excluded, "
                "%zu outliers\n",
                j.name.c_str(), j.drive.c_str(), FormatValueStd(f.coef[1], f.std[1]).c_str(),
                FormatValueStd(f.coef[0], f.std[0]).c_str(), f.r_squared, f.r_squared_weighted,
                f.residuals[f.max_residual_index], Where(j.data.path, j.data.line[mi]).c_str(),
                j.fit.saturated.size(), f.outliers.size());
  text += b;
  if (j.fit.up && j.fit.down) {
    std::snprintf(b, sizeof b, "  hysteresis o_up - o_down = %s A, %.0f%% CI [%.4g, %.4g]: %s\n",
                  FormatValueStd(j.fit.hysteresis_offset_A, j.fit.hysteresis_offset_std_A).c_str(), 100 * 0.95,
                  j.fit.hysteresis_ci_low_A, j.fit.hysteresis_ci_high_A,
                  j.fit.hysteresis_significant ? "significant" : "not significant");
    text += b;
  }
  if (j.fit.pin9) {
    std::snprintf(b, sizeof b, "  pin 9 read-back: pin9_V = k9 dac_V + o9, k9 = %s, o9 = %s V\n",
                  FormatValueStd(j.fit.pin9->fit.coef[1], j.fit.pin9->fit.std[1]).c_str(),
                  FormatValueStd(j.fit.pin9->fit.coef[0], j.fit.pin9->fit.std[0]).c_str());
    text += b;
  }
  if (j.fit.pin8) {
    std::snprintf(b, sizeof b, "  pin 8 current monitor: I = k8 pin8_V + o8, k8 = %s A/V, o8 = %s A\n",
                  FormatValueStd(j.fit.pin8->fit.coef[1], j.fit.pin8->fit.std[1]).c_str(),
                  FormatValueStd(j.fit.pin8->fit.coef[0], j.fit.pin8->fit.std[0]).c_str());
    text += b;
  }
  return text;
}

std::string NoloadText(const NoloadCalibration& j) {
  const auto& d = j.data;
  std::string text;
  char b[512];
  for (const auto* df : {&j.fit.forward, &j.fit.reverse}) {
    if (!*df) continue;
    const auto& x = **df;
    const char* dir = x.direction > 0 ? "forward" : "reverse";
    std::snprintf(b, sizeof b, "%s %s: I0 = c0 + c1 w + c2 w^2, c0 = %s A, c1 = %s A s, c2 = %s A s^2\n"
                  "  R^2 %.5f (weighted %.6f), %zu outliers, P_f = VI - I^2 R_a up to %.3g W at %.3g rad/s\n",
                  d.motor_set.c_str(), dir, FormatValueStd(x.fit.coef[0], x.fit.std[0]).c_str(),
                  FormatValueStd(x.fit.coef[1], x.fit.std[1]).c_str(), FormatValueStd(x.fit.coef[2], x.fit.std[2]).c_str(),
                  x.fit.r_squared, x.fit.r_squared_weighted, x.fit.outliers.size(), x.max_friction_power_W,
                  x.speed_at_max_power_radps);
    text += b;
    std::snprintf(b, sizeof b, "  friction torque K_t I0: [%s, %s, %s] (N m, N m s, N m s^2)\n",
                  FormatValueStd(x.torque_coef[0], x.torque_std[0]).c_str(),
                  FormatValueStd(x.torque_coef[1], x.torque_std[1]).c_str(),
                  FormatValueStd(x.torque_coef[2], x.torque_std[2]).c_str());
    text += b;
  }
  const auto& kt = j.fit.torque_constant;
  std::snprintf(b, sizeof b, "%s: K_t = %s N m/A wheel side (%s motor side), from V - I R_a = K_t w\n",
                d.motor_set.c_str(), FormatValueStd(kt.coef[0], kt.std[0]).c_str(),
                FormatValueStd(j.fit.motor_torque_constant_Nm_per_A, j.fit.motor_torque_constant_std).c_str());
  text += b;
  return text;
}

// A CSV file's leading `# key: value` metadata (with their lines) and its header's column names,
// read without the table: enough to tell what a file of the folder is.
struct CsvHead {
  std::map<std::string, std::pair<std::string, int>> meta;  // value, line
  std::vector<std::string> header;
};

std::string Trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

CsvHead ReadCsvHead(const std::string& path) {
  CsvHead h;
  std::ifstream f(path, std::ios::binary);
  std::string line;
  for (int n = 1; std::getline(f, line); ++n) {
    if (n == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    if (Trim(line).empty()) continue;
    if (line[0] != '#') {
      for (std::size_t at = 0;;) {
        const auto comma = line.find(',', at);
        h.header.push_back(Trim(line.substr(at, comma == std::string::npos ? std::string::npos : comma - at)));
        if (comma == std::string::npos) break;
        at = comma + 1;
      }
      break;
    }
    const auto colon = line.find(':');
    if (colon != std::string::npos) h.meta.emplace(Trim(line.substr(1, colon - 1)), std::make_pair(Trim(line.substr(colon + 1)), n));
  }
  return h;
}

enum class BenchKind { kNone, kAmplifier, kNoload };

// What a folder entry is, from its metadata (never its name); *why says why it is not used.
BenchKind KindOf(const std::filesystem::directory_entry& e, const BenchDrives& drives, std::string* why) {
  if (!e.is_regular_file() || e.path().extension() != ".csv") {
    *why = "not a .csv file";
    return BenchKind::kNone;
  }
  const std::string path = e.path().string();
  const CsvHead h = ReadCsvHead(path);
  const auto meta = [&](const char* key) { return h.meta.count(key) ? h.meta.at(key) : std::make_pair(std::string(), 0); };
  const auto column = [&](const char* c) { return std::find(h.header.begin(), h.header.end(), c) != h.header.end(); };
  const bool amp = h.meta.count("amplifier") > 0, set = h.meta.count("motor_set") > 0, named = h.meta.count("drive") > 0;
  BenchKind kind = BenchKind::kNone;
  if (amp && set) {
    *why = "both '# amplifier:' and '# motor_set:' metadata: an amplifier file or a no-load run?";
  } else if (amp || (!set && named && column("dac_V"))) {
    kind = BenchKind::kAmplifier;
  } else if (set || (named && column("voltage_V"))) {
    kind = BenchKind::kNoload;
  } else {
    *why = named ? "a '# drive:' but neither a dac_V (amplifier) nor a voltage_V (no-load) column"
                 : "no bench metadata ('# drive:', '# amplifier:' or '# motor_set:')";
  }
  if (kind == BenchKind::kNone) return kind;
  const std::string legacy_key = kind == BenchKind::kAmplifier ? "amplifier" : "motor_set";
  const std::string drive = TellDrive(path, meta("drive").first, meta("drive").second, legacy_key,
                                      meta(legacy_key.c_str()).first, drives, why);
  return drive.empty() ? BenchKind::kNone : kind;
}

}  // namespace

CalibrateRequest ReadBenchFolder(const std::string& folder, const BenchDrives& drives) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw InputError(folder, 0, 0, "", "not a folder");
  std::vector<fs::directory_entry> entries{fs::directory_iterator(folder), fs::directory_iterator()};
  std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.path() < b.path(); });
  CalibrateRequest q;
  q.drives = drives;
  for (const auto& e : entries) {
    std::string why;
    const BenchKind kind = KindOf(e, drives, &why);
    if (kind == BenchKind::kAmplifier) q.amplifiers.push_back(ReadAmplifierData(e.path().string()));
    if (kind == BenchKind::kNoload) q.noload.push_back(ReadNoloadData(e.path().string(), 0, 0));
    if (kind != BenchKind::kNone) continue;
    q.not_used.push_back(e.path().string());
    q.not_used_why.push_back(why);
  }
  if (q.amplifiers.empty() && q.noload.empty()) {
    throw InputError(folder, 0, 0, "", "no bench files (CSV with '# drive:', '# amplifier:' or '# motor_set:' metadata)");
  }
  q.require_every_drive = true;
  return q;
}

std::vector<std::string> InputPaths(const CalibrateRequest& q) {
  std::vector<std::string> paths;
  for (const auto& a : q.amplifiers) paths.push_back(a.path);
  for (const auto& n : q.noload) paths.insert(paths.end(), n.paths.begin(), n.paths.end());
  return paths;
}

CalibrateResult Calibrate(const CalibrateRequest& q) {
  CalibrateResult r;
  r.all = q.require_every_drive;
  r.not_used = q.not_used;
  r.not_used_why = q.not_used_why;
  if (q.drive && !q.drives.Has(*q.drive)) {
    throw std::invalid_argument("drive '" + *q.drive + "' is no drive of robot '" + q.drives.robot + "' (" +
                                q.drives.List() + ")");
  }
  r.output = CalibrationOutput::For(q.drives);
  r.amplifiers = FitAmplifiers(q);
  r.noload = FitNoloads(q);
  if (q.require_every_drive) {
    r.missing = MissingCurves(r, q.drives);
    if (!r.missing.empty()) {
      std::string list;
      for (const auto& m : r.missing) list += "\n  " + m;
      if (!q.allow_missing) {
        throw std::invalid_argument("no calibration data for:" + list +
                                    "\n(pass --allow-missing to write the calibration without them)");
      }
      r.warnings.push_back("no calibration data for (--allow-missing):" + list);
    }
  }
  for (const auto& j : r.amplifiers) {
    AddAmplifier(j.drive, j.fit, &r.output);
    r.warnings.insert(r.warnings.end(), j.fit.warnings.begin(), j.fit.warnings.end());
  }
  for (const auto& j : r.noload) {
    AddNoload(j.drive, j.fit, &r.output);
    r.warnings.insert(r.warnings.end(), j.fit.warnings.begin(), j.fit.warnings.end());
  }
  r.output.description = "bench calibration (wmrid calibrate) of the drives; " + std::string(kStdNote);
  return r;
}

CalibrateRequest ReadBenchFolder(const std::string& folder) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw InputError(folder, 0, 0, "", "not a folder");
  CalibrateRequest q;
  std::vector<std::string> amps, sets;
  for (const auto& e : fs::directory_iterator(folder)) {
    const std::string n = e.path().filename().string();
    const bool csv = e.is_regular_file() && e.path().extension() == ".csv";
    if (csv && n.rfind("AMP_", 0) == 0) amps.push_back(e.path().string());
    else if (csv && n.rfind("Set_", 0) == 0) sets.push_back(e.path().string());
    else q.not_used.push_back(e.path().string());
  }
  std::sort(amps.begin(), amps.end());
  std::sort(sets.begin(), sets.end());
  std::sort(q.not_used.begin(), q.not_used.end());
  if (amps.empty() && sets.empty()) throw InputError(folder, 0, 0, "", "no AMP_*.csv or Set_*.csv files");
  for (const auto& f : amps) q.amplifiers.push_back(ReadAmplifierData(f));
  for (const auto& f : sets) q.noload.push_back(ReadNoloadData(f, 0, 0));
  q.require_every_drive = true;
  return q;
}

Json ToJson(const CalibrateResult& r, const Json& outputs) {
  Json j = Json::object();
  for (const auto& a : r.amplifiers) AmplifierJson(a, r.output.key_prefix, &j);
  for (const auto& n : r.noload) NoloadJson(n, r.output.key_prefix, &j);
  j["std_note"] = kStdNote;
  j["outputs"] = outputs;
  j["warnings"] = r.warnings;
  if (r.all) {
    j["not_used"] = r.not_used;
    if (!r.not_used_why.empty()) {
      Json why = Json::object();
      for (std::size_t k = 0; k < r.not_used.size() && k < r.not_used_why.size(); ++k) why[r.not_used[k]] = r.not_used_why[k];
      j["not_used_why"] = why;
    }
    j["missing"] = r.missing;
  }
  return j;
}

std::string FormatText(const CalibrateResult& r) {
  std::string text;
  for (const auto& a : r.amplifiers) text += AmplifierText(a);
  for (const auto& n : r.noload) text += NoloadText(n);
  return text + kStdNote + "\n";
}

std::string NotUsedText(const CalibrateResult& r) {
  if (r.not_used.empty()) return "";
  std::string text = r.not_used_why.empty() ? "calibrate all: not used (it reads AMP_*.csv and Set_*.csv only):"
                                            : "calibrate all: not used:";
  for (std::size_t k = 0; k < r.not_used.size(); ++k)
    text += "\n  " + r.not_used[k] + (k < r.not_used_why.size() ? ": " + r.not_used_why[k] : "");
  return text;
}

void WriteCalibration(const std::string& path, const CalibrateResult& r) {
  const auto dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != "yaml" && ext != "yml" && ext != "json") {
    throw InputError(path, 0, 0, "", "unsupported parameter file extension '" + ext + "' (use .yaml, .yml or .json)");
  }
  WriteFileAtomic(path, FormatCalibration(r.output, ext));
}

}  // namespace wmrid::calibration
