// wmrid calibrate amp | noload | all | generate: the bench calibrations of thesis Appendix B
// (DESIGN.md §4, §7). Everything is read and fitted before anything is written, so bad input
// leaves no output behind; each output file is written whole, then renamed.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common.hpp"
#include "option_checks.hpp"
#include "wmrid/calibration/amplifier.hpp"
#include "wmrid/calibration/bench_generator.hpp"
#include "wmrid/calibration/calibration_output.hpp"
#include "wmrid/calibration/noload.hpp"
#include "wmrid/calibration/plots.hpp"
#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/report/plot.hpp"

namespace wmrid::app {
namespace {

namespace fs = std::filesystem;
namespace cal = wmrid::calibration;

constexpr const char* kStdNote =
    "std: standard errors from ceres::Covariance, (J^T W J)^-1 with the robust loss's IRLS weights W, "
    "scaled by the weighted residual variance s^2 = sum(w r^2) / (sum(w) - n_coef)";

struct CommonOptions {
  std::vector<std::string> data;
  std::string out, plot_dir, loss = "cauchy", drive;
  double loss_scale = 0;
  bool json = false;
};

struct AmpOptions {
  bool no_hysteresis = false;
  double saturation_tolerance_A = 0.05;
  double confidence = 0.95;
};

struct NoloadOptions {
  double armature_resistance_ohm = 0, gear_ratio = 0;
};

void AddCommon(CLI::App* c, CommonOptions* o, bool with_data) {
  if (with_data) c->add_option("--data", o->data, "calibration CSV (repeatable)")->required()->check(CLI::ExistingFile);
  c->add_option("--out", o->out, "calibration parameter file to write (.yaml, .yml or .json)");
  c->add_option("--plot-dir", o->plot_dir, "folder for the PNG figures (created if missing)");
  c->add_option("--loss", o->loss, "robust loss: cauchy (default), huber or none")
      ->check(CLI::IsMember({"cauchy", "huber", "none"}));
  c->add_option("--loss-scale", o->loss_scale, "loss scale in the units of the fitted quantity (0: from the residuals)")
      ->check(CLI::NonNegativeNumber);
  if (with_data) {
    c->add_option("--drive", o->drive, "drive the data belong to (default: from the file's metadata)")
        ->check(CLI::IsMember({"left", "right"}));
  }
  c->add_flag("--json", o->json, "print one JSON object on stdout");
}

cal::FitOptions MakeFitOptions(const CommonOptions& o) {
  cal::FitOptions f;
  f.loss = cal::ParseLoss(o.loss);
  f.loss_scale = o.loss_scale;
  return f;
}

std::vector<NamedPath> DataInputs(const std::vector<std::string>& files, const char* option) {
  std::vector<NamedPath> in;
  for (const auto& f : files) in.push_back({option, f});
  return in;
}

// Checks the destinations before any work, so a bad path is exit 2 with nothing written.
void CheckOutputs(const CommonOptions& o, const std::vector<NamedPath>& inputs) {
  if (!o.out.empty()) CheckOutputsAreNotInputs(inputs, {{"--out", o.out}});
  if (!o.out.empty()) {
    const fs::path p(o.out);
    const std::string ext = p.extension().string();
    if (ext != ".yaml" && ext != ".yml" && ext != ".json") {
      throw BadArgument("--out " + o.out + ": the extension must be .yaml, .yml or .json");
    }
    const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
    if (!fs::is_directory(dir)) throw BadArgument("--out " + o.out + ": folder " + dir.string() + " does not exist");
  }
  if (!o.plot_dir.empty() && fs::exists(o.plot_dir) && !fs::is_directory(o.plot_dir)) {
    throw BadArgument("--plot-dir " + o.plot_dir + ": exists and is not a folder");
  }
}

Json ValueStd(double v, double s) {
  Json j = Json::Object();
  j["value"] = v;
  j["std"] = s;
  return j;
}
Json ValueStd(const std::vector<double>& v, const std::vector<double>& s) {
  Json j = Json::Object();
  j["value"] = Json::Array(v);
  j["std"] = Json::Array(s);
  return j;
}

Json FitJson(const cal::FitResult& f, const std::vector<std::string>& names) {
  Json j = Json::Object();
  for (std::size_t k = 0; k < names.size(); ++k) j[names[k]] = ValueStd(f.coef[k], f.std[k]);
  Json cov = Json::Array();
  for (int a = 0; a < f.n_coef; ++a) {
    Json row = Json::Array();
    for (int b = 0; b < f.n_coef; ++b) row.Push(f.covariance(a, b));
    cov.Push(row);
  }
  j["covariance"] = cov;
  j["n"] = f.n;
  j["dof"] = f.dof;
  j["residual_std"] = f.residual_std;
  j["robust_scale"] = f.robust_scale;
  j["r_squared"] = f.r_squared;
  j["r_squared_weighted"] = f.r_squared_weighted;
  j["max_abs_residual"] = f.max_abs_residual;
  j["loss"] = cal::LossName(f.loss);
  j["loss_scale"] = f.loss_scale;
  return j;
}

// File:line of a data point, for "largest residual" and outlier reports.
std::string Where(const std::string& path, int line) { return path + ":" + std::to_string(line); }

struct AmpJob {
  cal::AmplifierData data;
  cal::Side side;
  cal::AmplifierFit fit;
};
struct NoloadJob {
  cal::NoloadData data;
  cal::Side side;
  cal::NoloadFit fit;
};

cal::Side SideFromFlag(const std::string& drive) { return drive == "left" ? cal::Side::kLeft : cal::Side::kRight; }

std::vector<AmpJob> RunAmp(const std::vector<std::string>& files, const CommonOptions& o, const AmpOptions& a) {
  cal::AmplifierFitOptions opt;
  opt.fit = MakeFitOptions(o);
  opt.hysteresis = !a.no_hysteresis;
  opt.saturation_tolerance_A = a.saturation_tolerance_A;
  opt.confidence = a.confidence;
  std::vector<AmpJob> jobs;
  for (const auto& f : files) {
    AmpJob j;
    j.data = cal::ReadAmplifierData(f);
    j.side = o.drive.empty() ? cal::AmplifierSide(j.data) : SideFromFlag(o.drive);
    for (const auto& other : jobs) {
      if (other.side == j.side) {
        throw BadArgument(f + " and " + other.data.path + " are both for the " + cal::SideName(j.side) +
                          " drive: give one amplifier file per drive");
      }
    }
    std::string why;
    if (!cal::FitAmplifier(j.data, opt, &j.fit, &why)) throw NoResult(f + ": " + why);
    jobs.push_back(std::move(j));
  }
  return jobs;
}

std::vector<NoloadJob> RunNoload(const std::vector<std::string>& files, const CommonOptions& o,
                                 const NoloadOptions& n) {
  cal::NoloadFitOptions opt;
  opt.fit = MakeFitOptions(o);
  opt.torque_constant_fit = opt.fit;
  std::vector<NoloadJob> jobs;
  for (const auto& f : files) {
    cal::NoloadData d = cal::ReadNoloadData(f, n.armature_resistance_ohm, n.gear_ratio);
    const cal::Side side = o.drive.empty() ? cal::MotorSetSide(d) : SideFromFlag(o.drive);
    auto it = std::find_if(jobs.begin(), jobs.end(), [&](const NoloadJob& j) { return j.side == side; });
    if (it == jobs.end()) jobs.push_back({std::move(d), side, {}});
    else cal::MergeNoloadData(it->data, d);
  }
  for (auto& j : jobs) {
    std::string why;
    if (!cal::FitNoload(j.data, opt, &j.fit, &why)) throw NoResult(j.data.paths.front() + ": " + why);
  }
  return jobs;
}

std::string PlotName(const std::string& base) {
  std::string s;
  for (char c : base) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-') ? c : '_';
  return s;
}

struct Report {
  Json json = Json::Object();
  std::string text;
  std::vector<std::pair<std::string, plot::Figure>> plots;  // file name, figure
  cal::CalibrationOutput output;
  std::vector<std::string> warnings;
};

void ReportAmp(const std::vector<AmpJob>& jobs, Report* r) {
  for (const auto& j : jobs) {
    const auto& f = j.fit.line.fit;
    const std::string name = j.data.name.empty() ? fs::path(j.data.path).stem().string() : j.data.name;
    cal::AddAmplifier(j.side, j.fit, &r->output);
    const std::string p = std::string("drive.") + cal::SideName(j.side) + ".amplifier.";
    r->json["fits"][p + "gain_A_per_V"] = ValueStd(f.coef[1], f.std[1]);
    r->json["fits"][p + "offset_A"] = ValueStd(f.coef[0], f.std[0]);
    Json a = FitJson(f, {"offset_A", "gain_A_per_V"});
    a["file"] = j.data.path;
    a["drive"] = cal::SideName(j.side);
    a["serial"] = j.data.serial;
    const std::size_t mi = j.fit.line.index[f.max_residual_index];
    a["largest_residual"] = Json::Object();
    a["largest_residual"]["A"] = f.residuals[f.max_residual_index];
    a["largest_residual"]["dac_V"] = j.data.dac_V[mi];
    a["largest_residual"]["at"] = Where(j.data.path, j.data.line[mi]);
    Json outl = Json::Array();
    for (std::size_t k : f.outliers) outl.Push(Where(j.data.path, j.data.line[j.fit.line.index[k]]));
    a["outliers"] = outl;
    Json sat = Json::Object();
    sat["excluded"] = j.fit.saturated.size();
    Json at = Json::Array();
    for (std::size_t i : j.fit.saturated) at.Push(Where(j.data.path, j.data.line[i]));
    sat["at"] = at;
    if (j.fit.clamp_positive_A) sat["clamp_positive_A"] = *j.fit.clamp_positive_A;
    if (j.fit.clamp_negative_A) sat["clamp_negative_A"] = *j.fit.clamp_negative_A;
    a["saturation"] = sat;
    if (j.fit.clamp_positive_A && j.fit.clamp_negative_A && j.fit.clamp_std_A) {
      r->json["fits"][p + "peak_current_A"] =
          ValueStd(0.5 * (*j.fit.clamp_positive_A - *j.fit.clamp_negative_A), *j.fit.clamp_std_A);
    }
    if (j.fit.up && j.fit.down) {
      Json h = Json::Object();
      h["tested"] = true;
      h["offset_up_minus_down_A"] = ValueStd(j.fit.hysteresis_offset_A, j.fit.hysteresis_offset_std_A);
      h["ci_A"] = Json::Array(std::vector<double>{j.fit.hysteresis_ci_low_A, j.fit.hysteresis_ci_high_A});
      h["gain_up_minus_down_A_per_V"] = ValueStd(j.fit.hysteresis_gain_A_per_V, j.fit.hysteresis_gain_std_A_per_V);
      h["significant"] = j.fit.hysteresis_significant;
      h["up"] = FitJson(j.fit.up->fit, {"offset_A", "gain_A_per_V"});
      h["down"] = FitJson(j.fit.down->fit, {"offset_A", "gain_A_per_V"});
      a["hysteresis"] = h;
    } else {
      a["hysteresis"]["tested"] = false;
    }
    if (j.fit.pin9) a["pin9"] = FitJson(j.fit.pin9->fit, {"offset_V", "gain_V_per_V"});
    if (j.fit.pin8) a["pin8"] = FitJson(j.fit.pin8->fit, {"offset_A", "gain_A_per_V"});
    r->json["amplifiers"][name] = a;
    for (const auto& w : j.fit.warnings) r->warnings.push_back(w);

    char b[512];
    std::snprintf(b, sizeof b, "%s (%s drive): I = g V + o, g = %s A/V, o = %s A\n"
                  "  R^2 %.6f (weighted %.7f), largest residual %.3g A at %s, %zu clamped points excluded, "
                  "%zu outliers\n",
                  name.c_str(), cal::SideName(j.side), cal::FormatValueStd(f.coef[1], f.std[1]).c_str(),
                  cal::FormatValueStd(f.coef[0], f.std[0]).c_str(), f.r_squared, f.r_squared_weighted,
                  f.residuals[f.max_residual_index], Where(j.data.path, j.data.line[mi]).c_str(),
                  j.fit.saturated.size(), f.outliers.size());
    r->text += b;
    if (j.fit.up && j.fit.down) {
      std::snprintf(b, sizeof b, "  hysteresis o_up - o_down = %s A, %.0f%% CI [%.4g, %.4g]: %s\n",
                    cal::FormatValueStd(j.fit.hysteresis_offset_A, j.fit.hysteresis_offset_std_A).c_str(),
                    100 * 0.95, j.fit.hysteresis_ci_low_A, j.fit.hysteresis_ci_high_A,
                    j.fit.hysteresis_significant ? "significant" : "not significant");
      r->text += b;
    }
    if (j.fit.pin9) {
      std::snprintf(b, sizeof b, "  pin 9 read-back: pin9_V = k9 dac_V + o9, k9 = %s, o9 = %s V\n",
                    cal::FormatValueStd(j.fit.pin9->fit.coef[1], j.fit.pin9->fit.std[1]).c_str(),
                    cal::FormatValueStd(j.fit.pin9->fit.coef[0], j.fit.pin9->fit.std[0]).c_str());
      r->text += b;
    }
    if (j.fit.pin8) {
      std::snprintf(b, sizeof b, "  pin 8 current monitor: I = k8 pin8_V + o8, k8 = %s A/V, o8 = %s A\n",
                    cal::FormatValueStd(j.fit.pin8->fit.coef[1], j.fit.pin8->fit.std[1]).c_str(),
                    cal::FormatValueStd(j.fit.pin8->fit.coef[0], j.fit.pin8->fit.std[0]).c_str());
      r->text += b;
    }
    r->plots.emplace_back(PlotName(name) + ".png", cal::AmplifierFigure(j.data, j.fit));
  }
}

void ReportNoload(const std::vector<NoloadJob>& jobs, Report* r) {
  for (const auto& j : jobs) {
    const auto& d = j.data;
    const std::string set = d.motor_set;
    cal::AddNoload(j.side, j.fit, &r->output);
    const std::string p = std::string("drive.") + cal::SideName(j.side) + ".";
    Json s = Json::Object();
    s["files"] = Json::Array(d.paths);
    s["drive"] = cal::SideName(j.side);
    s["armature_resistance_ohm"] = d.armature_resistance_ohm;
    s["gear_ratio"] = d.gear_ratio;
    char b[512];
    for (const auto* df : {&j.fit.forward, &j.fit.reverse}) {
      if (!*df) continue;
      const auto& x = **df;
      const char* dir = x.direction > 0 ? "forward" : "reverse";
      r->json["fits"][p + "noload_current_A." + dir] = ValueStd(x.fit.coef, x.fit.std);
      Json o = FitJson(x.fit, {"c0_A", "c1_A_s", "c2_A_s2"});
      const std::size_t mi = x.index[x.fit.max_residual_index];
      o["largest_residual"]["A"] = x.fit.residuals[x.fit.max_residual_index];
      o["largest_residual"]["at"] = Where(d.paths[d.file[mi]], d.line[mi]);
      Json outl = Json::Array();
      for (std::size_t k : x.fit.outliers) outl.Push(Where(d.paths[d.file[x.index[k]]], d.line[x.index[k]]));
      o["outliers"] = outl;
      o["friction_power_W"] = Json::Array(x.friction_power_W);
      o["friction_torque_Nm"] = Json::Array(x.friction_torque_Nm);
      o["max_friction_power_W"] = x.max_friction_power_W;
      o["speed_at_max_power_radps"] = x.speed_at_max_power_radps;
      o["friction_torque_curve_Nm"] = ValueStd(x.torque_coef, x.torque_std);
      s[dir] = o;
      std::snprintf(b, sizeof b, "%s %s: I0 = c0 + c1 w + c2 w^2, c0 = %s A, c1 = %s A s, c2 = %s A s^2\n"
                    "  R^2 %.5f (weighted %.6f), %zu outliers, P_f = VI - I^2 R_a up to %.3g W at %.3g rad/s\n",
                    set.c_str(), dir, cal::FormatValueStd(x.fit.coef[0], x.fit.std[0]).c_str(),
                    cal::FormatValueStd(x.fit.coef[1], x.fit.std[1]).c_str(),
                    cal::FormatValueStd(x.fit.coef[2], x.fit.std[2]).c_str(), x.fit.r_squared,
                    x.fit.r_squared_weighted, x.fit.outliers.size(), x.max_friction_power_W,
                    x.speed_at_max_power_radps);
      r->text += b;
      std::snprintf(b, sizeof b, "  friction torque K_t I0: [%s, %s, %s] (N m, N m s, N m s^2)\n",
                    cal::FormatValueStd(x.torque_coef[0], x.torque_std[0]).c_str(),
                    cal::FormatValueStd(x.torque_coef[1], x.torque_std[1]).c_str(),
                    cal::FormatValueStd(x.torque_coef[2], x.torque_std[2]).c_str());
      r->text += b;
      r->plots.emplace_back(PlotName(set + "_" + dir) + ".png", cal::NoloadFigure(d, j.fit, x.direction));
    }
    const auto& kt = j.fit.torque_constant;
    r->json["fits"][p + "torque_constant_Nm_per_A"] = ValueStd(kt.coef[0], kt.std[0]);
    Json k = FitJson(kt, {"torque_constant_Nm_per_A"});
    k["motor_side_Nm_per_A"] = ValueStd(j.fit.motor_torque_constant_Nm_per_A, j.fit.motor_torque_constant_std);
    k["power_balance_median"] = j.fit.power_balance_median;
    s["torque_constant"] = k;
    r->json["noload"][set] = s;
    std::snprintf(b, sizeof b, "%s: K_t = %s N m/A wheel side (%s motor side), from V - I R_a = K_t w\n", set.c_str(),
                  cal::FormatValueStd(kt.coef[0], kt.std[0]).c_str(),
                  cal::FormatValueStd(j.fit.motor_torque_constant_Nm_per_A, j.fit.motor_torque_constant_std).c_str());
    r->text += b;
    r->plots.emplace_back(PlotName(set + "_torque_constant") + ".png", cal::TorqueConstantFigure(d, j.fit));
    for (const auto& w : j.fit.warnings) r->warnings.push_back(w);
  }
}

void Finish(const CommonOptions& o, const std::vector<NamedPath>& inputs, Report& r) {
  for (const auto& w : r.warnings) Progress("wmrid: warning: " + w);
  // Render every figure first: a failure there must not leave a calibration file behind either.
  std::vector<std::pair<std::string, plot::Figure>> figures = std::move(r.plots);
  if (!o.plot_dir.empty()) {
    std::vector<NamedPath> outputs;
    if (!o.out.empty()) outputs.push_back({"--out", o.out});
    for (const auto& f : figures) outputs.push_back({"--plot-dir", (fs::path(o.plot_dir) / f.first).string()});
    CheckOutputsAreNotInputs(inputs, outputs);
  }
  Json outputs = Json::Object();
  if (!o.plot_dir.empty()) {
    std::error_code ec;
    fs::create_directories(o.plot_dir, ec);
    if (ec) throw BadArgument("--plot-dir " + o.plot_dir + ": " + ec.message());
    Json list = Json::Array();
    for (const auto& [name, fig] : figures) {
      const std::string path = (fs::path(o.plot_dir) / name).string();
      plot::SavePng(fig, path);
      list.Push(path);
    }
    outputs["plots"] = list;
  }
  if (!o.out.empty()) {
    r.output.config.robot = "concic3";
    r.output.config.description = "bench calibration (wmrid calibrate) of the drives; " + std::string(kStdNote);
    std::vector<std::string> keys = r.output.keys;
    keys.push_back("description");
    WriteParams(o.out, r.output.config, &r.output.std, &keys);
    outputs["calibration"] = o.out;
  }
  r.json["std_note"] = kStdNote;
  r.json["outputs"] = outputs;
  Json warn = Json::Array(r.warnings);
  r.json["warnings"] = warn;
  if (o.json) {
    PrintJson(r.json);
  } else {
    Say(false, r.text);
    Say(false, std::string(kStdNote) + "\n");
    if (!o.out.empty()) Say(false, "wrote " + o.out + "\n");
  }
}

}  // namespace

void AddCalibrateCommand(CLI::App& app) {
  CLI::App* cal_cmd = app.add_subcommand("calibrate", "bench calibrations of thesis Appendix B: amplifier lines, "
                                                      "no-load friction, torque constant");
  cal_cmd->require_subcommand(1);

  auto co_amp = std::make_shared<CommonOptions>();
  auto ao = std::make_shared<AmpOptions>();
  CLI::App* amp = cal_cmd->add_subcommand("amp", "fit I = g V + o per DAC - amplifier set (Figs. B.1, B.2)");
  AddCommon(amp, co_amp.get(), true);
  amp->add_flag("--no-hysteresis", ao->no_hysteresis, "do not fit the up and down branches separately");
  amp->add_option("--saturation-tolerance", ao->saturation_tolerance_A,
                  "A: points this close to the extreme current may be on the clamp")
      ->check(CLI::PositiveNumber);
  amp->add_option("--confidence", ao->confidence, "of the hysteresis interval")->check(CLI::Range(0.5, 0.9999));
  amp->callback([co_amp, ao] {
    const auto inputs = DataInputs(co_amp->data, "--data");
    CheckOutputs(*co_amp, inputs);
    Report r;
    ReportAmp(RunAmp(co_amp->data, *co_amp, *ao), &r);
    Finish(*co_amp, inputs, r);
  });

  auto co_nl = std::make_shared<CommonOptions>();
  auto no = std::make_shared<NoloadOptions>();
  CLI::App* nl = cal_cmd->add_subcommand(
      "noload", "fit I0(w) = c0 + c1 w + c2 w^2 per motor set and direction and K_t (Figs. B.3 - B.6)");
  AddCommon(nl, co_nl.get(), true);
  nl->add_option("--armature-resistance-ohm", no->armature_resistance_ohm, "R_a (default: file metadata)")
      ->check(CLI::PositiveNumber);
  nl->add_option("--gear-ratio", no->gear_ratio, "gear ratio (default: file metadata)")->check(CLI::PositiveNumber);
  nl->callback([co_nl, no] {
    const auto inputs = DataInputs(co_nl->data, "--data");
    CheckOutputs(*co_nl, inputs);
    Report r;
    ReportNoload(RunNoload(co_nl->data, *co_nl, *no), &r);
    Finish(*co_nl, inputs, r);
  });

  auto co_all = std::make_shared<CommonOptions>();
  auto dir = std::make_shared<std::string>();
  auto allow_missing = std::make_shared<bool>(false);
  CLI::App* all = cal_cmd->add_subcommand("all", "every AMP_*.csv and Set_*.csv of a folder, one calibration file");
  all->add_option("--dir", *dir, "folder of the bench data")->required()->check(CLI::ExistingDirectory);
  AddCommon(all, co_all.get(), false);
  all->add_flag("--allow-missing", *allow_missing,
                "write the calibration even if a drive lacks its amplifier line or a no-load curve (the "
                "parameters' own values stay for it)");
  all->callback([co_all, dir, allow_missing] {
    std::vector<std::string> amps, sets, unused;
    for (const auto& e : fs::directory_iterator(*dir)) {
      const std::string n = e.path().filename().string();
      const bool csv = e.is_regular_file() && e.path().extension() == ".csv";
      if (csv && n.rfind("AMP_", 0) == 0) amps.push_back(e.path().string());
      else if (csv && n.rfind("Set_", 0) == 0) sets.push_back(e.path().string());
      else unused.push_back(e.path().string());
    }
    std::sort(amps.begin(), amps.end());
    std::sort(sets.begin(), sets.end());
    std::sort(unused.begin(), unused.end());
    if (amps.empty() && sets.empty()) throw BadArgument("--dir " + *dir + ": no AMP_*.csv or Set_*.csv files");
    auto inputs = DataInputs(amps, "--dir");
    for (const auto& s : DataInputs(sets, "--dir")) inputs.push_back(s);
    CheckOutputs(*co_all, inputs);
    Report r;
    const auto aj = RunAmp(amps, *co_all, AmpOptions{});
    const auto nj = RunNoload(sets, *co_all, NoloadOptions{});
    // Every drive of the robot needs its amplifier line and both no-load curves; a missing one
    // would silently keep the parameters' nominal curve.
    std::vector<std::string> missing;
    for (cal::Side side : {cal::Side::kLeft, cal::Side::kRight}) {
      const std::string p = std::string("drive.") + cal::SideName(side) + ".";
      if (std::none_of(aj.begin(), aj.end(), [&](const AmpJob& j) { return j.side == side; })) {
        missing.push_back(p + "amplifier (no AMP_*.csv for it)");
      }
      const auto set = std::find_if(nj.begin(), nj.end(), [&](const NoloadJob& j) { return j.side == side; });
      if (set == nj.end() || !set->fit.forward) missing.push_back(p + "noload_current_A.forward");
      if (set == nj.end() || !set->fit.reverse) missing.push_back(p + "noload_current_A.reverse");
    }
    std::string missing_text;
    for (const auto& m : missing) missing_text += "\n  " + m;
    if (!missing.empty() && !*allow_missing) {
      throw BadArgument("--dir " + *dir + ": no calibration data for:" + missing_text +
                        "\n(pass --allow-missing to write the calibration without them)");
    }
    if (!unused.empty()) {
      std::string list;
      for (const auto& u : unused) list += "\n  " + u;
      Progress("calibrate all: not used (it reads AMP_*.csv and Set_*.csv only):" + list);
    }
    if (!missing.empty()) r.warnings.push_back("no calibration data for (--allow-missing):" + missing_text);
    r.json["not_used"] = Json::Array(unused);
    Json miss = Json::Array(missing);
    r.json["missing"] = miss;
    ReportAmp(aj, &r);
    ReportNoload(nj, &r);
    Finish(*co_all, inputs, r);
  });

  auto truth = std::make_shared<std::string>();
  auto out_dir = std::make_shared<std::string>();
  auto seed = std::make_shared<std::uint64_t>(0);
  CLI::App* gen = cal_cmd->add_subcommand(
      "generate", "write SYNTHETIC bench data (AMP_A/B, Set_A/B forward/reverse) from a truth parameter file");
  gen->add_option("--truth", *truth, "truth parameter file (e.g. datasets/concic3/truth.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  gen->add_option("--out-dir", *out_dir, "folder to write the CSV files into (must exist)")
      ->required()
      ->check(CLI::ExistingDirectory);
  AddSeedOption(gen, "--seed", seed.get(), "seed of the noise and of the outliers")->required();
  gen->callback([truth, out_dir, seed] {
    const RobotConfig t = ReadParams(*truth);
    const auto files = cal::GenerateBench(t, *seed);
    std::vector<NamedPath> outputs;
    for (const auto& f : files) outputs.push_back({"--out-dir", (fs::path(*out_dir) / f.name).string()});
    CheckOutputsAreNotInputs({{"--truth", *truth}}, outputs);
    for (const auto& f : files) WriteFileAtomic((fs::path(*out_dir) / f.name).string(), f.content);
    for (const auto& f : files) Progress("wrote " + (fs::path(*out_dir) / f.name).string());
  });
}

}  // namespace wmrid::app
