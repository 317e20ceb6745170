// wmrid calibrate amp | noload | all | generate: the bench calibrations of thesis Appendix B
// (DESIGN.md §4, §7), for CONCIC III's drives or a robot description's motors (--robot).
// Everything is read and fitted before anything is written, so bad input leaves no output behind;
// each output file is written whole, then renamed.
#include <algorithm>
#include <filesystem>

#include "common.hpp"
#include "folder_jobs.hpp"
#include "option_checks.hpp"
#include "wmrid/calibration/bench_generator.hpp"
#include "wmrid/calibration/calibrate.hpp"
#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/datasets/robot_description.hpp"
#include "wmrid/report/calibration_figures.hpp"

namespace wmrid::app {
namespace {

namespace fs = std::filesystem;
namespace cal = wmrid::calibration;

struct CommonOptions {
  std::vector<std::string> data;
  std::string out, plot_dir, loss = "cauchy", drive, robot;
  double loss_scale = 0;
  bool json = false;
  cal::CalibrateRequest q;
  double armature_resistance_ohm = 0, gear_ratio = 0;  // noload: default from the files' metadata
  bool no_hysteresis = false;
};

void AddCommon(CLI::App* c, CommonOptions* o, bool with_data) {
  if (with_data) c->add_option("--data", o->data, "calibration CSV (repeatable)")->required()->check(CLI::ExistingFile);
  c->add_option("--out", o->out, "calibration parameter file to write (.yaml, .yml or .json)");
  c->add_option("--plot-dir", o->plot_dir, "folder for the PNG figures (created if missing)");
  c->add_option("--loss", o->loss, "robust loss: cauchy (default), huber or none")
      ->check(CLI::IsMember({"cauchy", "huber", "none"}));
  c->add_option("--loss-scale", o->loss_scale, "loss scale in the units of the fitted quantity (0: from the residuals)")
      ->check(CLI::NonNegativeNumber);
  if (with_data) c->add_option("--drive", o->drive, "drive the data belong to (default: from the file's metadata)");
  c->add_option("--robot", o->robot, "robot description whose motors the data are for (default: CONCIC III's left, right)")
      ->check(CLI::ExistingFile);
  c->add_flag("--json", o->json, "print one JSON object on stdout");
}

std::vector<NamedPath> Inputs(const std::vector<std::string>& files, const char* option) {
  std::vector<NamedPath> in;
  for (const auto& f : files) in.push_back({option, f});
  return in;
}

// Checks the destinations before any work, so a bad path is exit 2 with nothing written.
void CheckOutputs(const CommonOptions& o, const std::vector<NamedPath>& inputs) {
  if (!o.out.empty()) {
    CheckOutputsAreNotInputs(inputs, {{"--out", o.out}});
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

// Reads the files, fits, then writes the figures and the calibration file; prints unless `quiet`.
cal::CalibrateResult Calibrate(CommonOptions& o, const std::vector<std::string>& amps, const std::vector<std::string>& sets,
                               const std::vector<NamedPath>& inputs, bool quiet = false) {
  CheckOutputs(o, inputs);
  cal::CalibrateRequest& q = o.q;
  for (const auto& f : amps) q.amplifiers.push_back(cal::ReadAmplifierData(f));
  for (const auto& f : sets) q.noload.push_back(cal::ReadNoloadData(f, o.armature_resistance_ohm, o.gear_ratio));
  if (!o.robot.empty() && amps.size() + sets.size() > 0) q.drives = cal::DescriptionDrives(ReadRobotDescription(o.robot));
  if (!o.drive.empty()) q.drive = o.drive;
  q.amplifier.fit.loss = cal::ParseLoss(o.loss);
  q.amplifier.fit.loss_scale = o.loss_scale;
  q.amplifier.hysteresis = !o.no_hysteresis;
  const cal::CalibrateResult r = cal::Calibrate(q);
  for (const auto& w : r.warnings) Progress("wmrid: warning: " + w);
  if (!r.not_used.empty() && !quiet) Progress(cal::NotUsedText(r));
  // Render every figure first: a failure there must not leave a calibration file behind either.
  wmrid::Json outputs = wmrid::Json::object();
  if (!o.plot_dir.empty()) {
    const auto figures = report::CalibrationFigures(r);
    std::vector<NamedPath> plot_paths;
    if (!o.out.empty()) plot_paths.push_back({"--out", o.out});
    for (const auto& f : figures) plot_paths.push_back({"--plot-dir", (fs::path(o.plot_dir) / f.first).string()});
    CheckOutputsAreNotInputs(inputs, plot_paths);
    std::error_code ec;
    fs::create_directories(o.plot_dir, ec);
    if (ec) throw BadArgument("--plot-dir " + o.plot_dir + ": " + ec.message());
    outputs["plots"] = wmrid::Json::array();
    for (const auto& [name, fig] : figures) {
      const std::string path = (fs::path(o.plot_dir) / name).string();
      plot::SavePng(fig, path);
      outputs["plots"].push_back(path);
    }
  }
  if (!o.out.empty()) {
    cal::WriteCalibration(o.out, r);
    outputs["calibration"] = o.out;
  }
  if (quiet) return r;
  if (o.json) {
    PrintJson(cal::ToJson(r, outputs));
  } else {
    Say(false, cal::FormatText(r));
    if (!o.out.empty()) Say(false, "wrote " + o.out + "\n");
  }
  return r;
}

// `calibrate all`: the folder's bench files (CONCIC III's AMP_*.csv and Set_*.csv, or with --robot
// by their metadata); every other entry is listed as not used.
cal::CalibrateResult CalibrateFolder(CommonOptions& o, const std::string& dir, bool quiet = false) {
  const bool allow_missing = o.q.allow_missing;
  try {
    o.q = o.robot.empty() ? cal::ReadBenchFolder(dir)
                          : cal::ReadBenchFolder(dir, cal::DescriptionDrives(ReadRobotDescription(o.robot)));
    o.q.allow_missing = allow_missing;
  } catch (const InputError& e) {
    if (e.file != dir) throw;  // a bench file's own problem, with its line and key
    throw BadArgument("--dir " + dir + ": " + e.message);
  }
  const std::vector<NamedPath> inputs = Inputs(cal::InputPaths(o.q), "--dir");
  try {
    return Calibrate(o, {}, {}, inputs, quiet);
  } catch (const std::invalid_argument& e) {
    throw BadArgument("--dir " + dir + ": " + e.what());
  }
}

}  // namespace

calibration::CalibrateResult CalibrateBenchFolder(const std::string& dir, const std::string& out,
                                                  const std::string& plot_dir) {
  CommonOptions o;
  o.out = out;
  o.plot_dir = plot_dir;
  return CalibrateFolder(o, dir, true);
}

void AddCalibrateCommand(CLI::App& app) {
  CLI::App* cal_cmd = app.add_subcommand("calibrate", "bench calibrations of thesis Appendix B: amplifier lines, "
                                                      "no-load friction, torque constant");
  cal_cmd->require_subcommand(1);

  auto amp_o = std::make_shared<CommonOptions>();
  CLI::App* amp = cal_cmd->add_subcommand("amp", "fit I = g V + o per DAC - amplifier set (Figs. B.1, B.2)");
  AddCommon(amp, amp_o.get(), true);
  amp->add_flag("--no-hysteresis", amp_o->no_hysteresis, "do not fit the up and down branches separately");
  amp->add_option("--saturation-tolerance", amp_o->q.amplifier.saturation_tolerance_A,
                  "A: points this close to the extreme current may be on the clamp")
      ->check(CLI::PositiveNumber);
  amp->add_option("--confidence", amp_o->q.amplifier.confidence, "of the hysteresis interval")
      ->check(CLI::Range(0.5, 0.9999));
  amp->callback([amp_o] { Calibrate(*amp_o, amp_o->data, {}, Inputs(amp_o->data, "--data")); });

  auto nl_o = std::make_shared<CommonOptions>();
  CLI::App* nl = cal_cmd->add_subcommand(
      "noload", "fit I0(w) = c0 + c1 w + c2 w^2 per motor set and direction and K_t (Figs. B.3 - B.6)");
  AddCommon(nl, nl_o.get(), true);
  nl->add_option("--armature-resistance-ohm", nl_o->armature_resistance_ohm, "R_a (default: file metadata)")
      ->check(CLI::PositiveNumber);
  nl->add_option("--gear-ratio", nl_o->gear_ratio, "gear ratio (default: file metadata)")->check(CLI::PositiveNumber);
  nl->callback([nl_o] { Calibrate(*nl_o, {}, nl_o->data, Inputs(nl_o->data, "--data")); });

  auto all_o = std::make_shared<CommonOptions>();
  auto dir = std::make_shared<std::string>();
  CLI::App* all = cal_cmd->add_subcommand("all", "every bench file of a folder (CONCIC III's AMP_*.csv and Set_*.csv; with "
                                                 "--robot each file's '# drive:'), one calibration file");
  all->add_option("--dir,--folder", *dir, "folder of the bench data")->required()->check(CLI::ExistingDirectory);
  AddCommon(all, all_o.get(), false);
  all->add_flag("--allow-missing", all_o->q.allow_missing,
                "write the calibration even if a drive lacks its amplifier line or a no-load curve (the "
                "parameters' own values stay for it)");
  all->callback([all_o, dir] { CalibrateFolder(*all_o, *dir); });

  auto truth = std::make_shared<std::string>(), robot = std::make_shared<std::string>();
  auto out_dir = std::make_shared<std::string>();
  auto seed = std::make_shared<std::uint64_t>(0);
  CLI::App* gen = cal_cmd->add_subcommand(
      "generate", "write SYNTHETIC bench data from a truth: CONCIC III's AMP_A/B, Set_A/B forward/reverse (--truth), or "
                  "AMP_<m>, Set_<m>_forward/reverse per motor of a description (--robot)");
  auto* t = gen->add_option("--truth", *truth, "truth parameter file (e.g. datasets/concic3/truth.yaml)")->check(CLI::ExistingFile);
  gen->add_option("--robot", *robot, "truth robot description (e.g. tests/data/robots/omni_truth.yaml)")
      ->check(CLI::ExistingFile)->excludes(t);
  gen->add_option("--out-dir", *out_dir, "folder to write the CSV files into (must exist)")
      ->required()
      ->check(CLI::ExistingDirectory);
  AddSeedOption(gen, "--seed", seed.get(), "seed of the noise and of the outliers")->required();
  gen->callback([truth, robot, out_dir, seed] {
    if (truth->empty() == robot->empty()) throw BadArgument("give --truth (CONCIC III) or --robot (a description)");
    const auto files = robot->empty() ? cal::GenerateBench(ReadParams(*truth), *seed)
                                      : cal::GenerateBench(ReadRobotDescription(*robot), *robot, *seed);
    for (const auto& f : cal::WriteBench(files, *out_dir, {{"--truth", *truth}, {"--robot", *robot}})) Progress("wrote " + f);
  });
}

}  // namespace wmrid::app
