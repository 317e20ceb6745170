#include "wmrid/calibration/calibrate.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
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
    j.side = q.drive ? *q.drive : AmplifierSide(j.data);
    j.name = j.data.name.empty() ? std::filesystem::path(j.data.path).stem().string() : j.data.name;
    for (const auto& other : jobs) {
      if (other.side == j.side) {
        throw std::invalid_argument(j.data.path + " and " + other.data.path + " are both for the " +
                                    SideName(j.side) + " drive: give one amplifier file per drive");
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
    const Side side = q.drive ? *q.drive : MotorSetSide(d);
    auto it = std::find_if(jobs.begin(), jobs.end(), [&](const NoloadCalibration& j) { return j.side == side; });
    if (it == jobs.end()) jobs.push_back({d, side, {}});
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
std::vector<std::string> MissingCurves(const CalibrateResult& r) {
  std::vector<std::string> missing;
  for (Side side : {Side::kLeft, Side::kRight}) {
    const std::string p = std::string("drive.") + SideName(side) + ".";
    if (std::none_of(r.amplifiers.begin(), r.amplifiers.end(), [&](const auto& j) { return j.side == side; })) {
      missing.push_back(p + "amplifier (no AMP_*.csv for it)");
    }
    const auto set = std::find_if(r.noload.begin(), r.noload.end(), [&](const auto& j) { return j.side == side; });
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

void AmplifierJson(const AmplifierCalibration& j, Json* out) {
  const auto& f = j.fit.line.fit;
  const std::string p = std::string("drive.") + SideName(j.side) + ".amplifier.";
  (*out)["fits"][p + "gain_A_per_V"] = ValueStdJson(f.coef[1], f.std[1]);
  (*out)["fits"][p + "offset_A"] = ValueStdJson(f.coef[0], f.std[0]);
  Json a = FitJson(f, {"offset_A", "gain_A_per_V"});
  a["file"] = j.data.path;
  a["drive"] = SideName(j.side);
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

void NoloadJson(const NoloadCalibration& j, Json* out) {
  const auto& d = j.data;
  const std::string p = std::string("drive.") + SideName(j.side) + ".";
  Json s = Json{{"files", d.paths},
                {"drive", SideName(j.side)},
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
                j.name.c_str(), SideName(j.side), FormatValueStd(f.coef[1], f.std[1]).c_str(),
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

}  // namespace

CalibrateResult Calibrate(const CalibrateRequest& q) {
  CalibrateResult r;
  r.all = q.require_every_drive;
  r.not_used = q.not_used;
  r.amplifiers = FitAmplifiers(q);
  r.noload = FitNoloads(q);
  if (q.require_every_drive) {
    r.missing = MissingCurves(r);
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
    AddAmplifier(j.side, j.fit, &r.output);
    r.warnings.insert(r.warnings.end(), j.fit.warnings.begin(), j.fit.warnings.end());
  }
  for (const auto& j : r.noload) {
    AddNoload(j.side, j.fit, &r.output);
    r.warnings.insert(r.warnings.end(), j.fit.warnings.begin(), j.fit.warnings.end());
  }
  r.output.config.robot = "concic3";
  r.output.config.description = "bench calibration (wmrid calibrate) of the drives; " + std::string(kStdNote);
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
  for (const auto& a : r.amplifiers) AmplifierJson(a, &j);
  for (const auto& n : r.noload) NoloadJson(n, &j);
  j["std_note"] = kStdNote;
  j["outputs"] = outputs;
  j["warnings"] = r.warnings;
  if (r.all) {
    j["not_used"] = r.not_used;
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

void WriteCalibration(const std::string& path, const CalibrateResult& r) {
  const auto dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  // FormatParams rejects an unknown extension; the path's own check (WriteParams') names the file.
  if (ext != "yaml" && ext != "yml" && ext != "json") {
    std::vector<std::string> keys = r.output.keys;
    keys.push_back("description");
    WriteParams(path, r.output.config, &r.output.std, &keys);
    return;
  }
  WriteFileAtomic(path, FormatCalibration(r.output, ext));
}

}  // namespace wmrid::calibration
