// wmrid demo: the whole pipeline on the shipped CONCIC III data, as the commands a user would type:
//   1. calibrate the bench data, 2. identify from the logged runs, 3. compare nominal (before)
//   against identified (after) against truth (oracle), 4. write the report.
// Progress and each step's own output go to stderr; the three summary tables go to stdout.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "common.hpp"
#include "compare_output.hpp"
#include "demo_report.hpp"
#include "wmrid/control/compare.hpp"
#include "wmrid/datasets/params_io.hpp"

namespace wmrid::app {
namespace {

namespace fs = std::filesystem;

struct DemoArgs {
  std::string out = "out/demo";
  std::string data = "datasets/concic3";
};

// Runs one wmrid command in this process with its stdout sent to stderr.
int RunQuietly(const std::vector<std::string>& args) {
  std::ostringstream cmd;
  cmd << "$ wmrid";
  for (const auto& x : args) cmd << ' ' << x;
  Progress(cmd.str());
  std::fflush(stdout);
  const int saved = ::dup(1);
  ::dup2(2, 1);
  const int rc = RunCommandLine(args);
  std::fflush(stdout);
  ::dup2(saved, 1);
  ::close(saved);
  if (rc != kExitOk) throw NoResult("demo step failed (exit " + std::to_string(rc) + "): " + cmd.str());
  return rc;
}

std::vector<std::string> Pngs(const fs::path& dir, const fs::path& relative_to) {
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".png") out.push_back(fs::relative(e.path(), relative_to).generic_string());
  std::sort(out.begin(), out.end());
  return out;
}

void RunDemo(const DemoArgs& a) {
  const auto start = std::chrono::steady_clock::now();
  PrepareOutputFolder(a.out);
  const std::string d = a.data, o = a.out;
  const RobotConfig nominal = ReadParams(d + "/nominal.yaml");
  const RobotConfig truth = ReadParams(d + "/truth.yaml");

  Progress("\n== 1. calibrate the bench data (amplifier lines, no-load friction, torque constant)");
  RunQuietly({"calibrate", "all", "--dir", d + "/calibration", "--out", o + "/calibration.yaml", "--plot-dir",
              o + "/calibration"});

  Progress("\n== 2. identify inertial, tire-friction and load parameters from the logged runs");
  RunQuietly({"identify", "--params", d + "/nominal.yaml", "--calibration", o + "/calibration.yaml", "--log-dir",
              d + "/runs", "--out", o + "/identified.yaml", "--report", o + "/identification"});

  Progress("\n== 3. re-score PD, FF and CT: nominal (before) vs identified (after) vs truth (oracle)");
  Progress("$ wmrid compare --plant " + d + "/truth.yaml --before " + d + "/nominal.yaml --after " + o +
           "/identified.yaml --out " + o + "/compare");
  const RobotConfig after = ReadParams(o + "/identified.yaml");
  CompareOptions co;
  const CompareResult cr = Compare(truth, nominal, after, co);
  const CompareSources src{d + "/truth.yaml", d + "/nominal.yaml", o + "/identified.yaml", false};
  const std::vector<std::string> compare_plots = WriteCompareOutputs(cr, co, src, o + "/compare");

  ReportInputs rep;
  rep.out_dir = o;
  rep.calibration = CalibrationSummary(nominal, truth, o + "/calibration.yaml");
  rep.identification = IdentificationSummary(nominal, truth, o + "/identified.yaml",
                                             o + "/identification/identification.json", &rep.identification_remarks);
  rep.tracking = TrackingSummary(cr, co);
  rep.thesis_pattern = CheckThesisPattern(cr).summary;
  rep.compare_text = control::FormatCompareTables(cr, co, src);
  rep.calibration_plots = Pngs(fs::path(o) / "calibration", o);
  for (const char* run : {"LC_2_FF_equation_error", "LC_2_FF_simulation", "swing_release_simulation"}) {
    const fs::path p = fs::path(o) / "identification" / (std::string(run) + ".png");
    if (fs::exists(p)) rep.identification_plots.push_back(fs::relative(p, o).generic_string());
  }
  for (const auto& p : compare_plots) rep.compare_plots.push_back("compare/" + p);
  {
    // Headline lines for the top of the report, from the tables themselves.
    int pass = 0, checks = 0;
    for (const auto& row : rep.tracking.rows)
      if (!row.back().empty()) checks++, pass += row.back() == "pass";
    rep.summary.push_back("Tracking: " + std::to_string(pass) + " of " + std::to_string(checks) +
                          " before/after acceptance checks pass (FF to a third of its nominal error and within 15 % or 2 mm "
                          "of the oracle; CT within 15 % or 2 mm of its oracle).");
    for (const auto& row : rep.identification.rows)
      if (row[0] == "base.effective_mass_kg" || row[0] == "base.effective_yaw_inertia_kgm2" ||
          row[0] == "tire.rolling_coefficient")
        rep.summary.push_back("Identified " + row[0] + " = " + row[3] + " +- " + row[4] + " (nominal " + row[1] +
                              ", truth " + row[2] + ", error " + row[5] + ").");
    rep.summary.push_back(rep.thesis_pattern.substr(0, rep.thesis_pattern.find(" Ratios:")));
  }
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  Progress("\n== 4. report");
  WriteHtmlReport(rep);
  std::fflush(stderr);
  std::printf("%s\n%s\n%s\n%s\n", FormatSummaryTable(rep.calibration).c_str(),
              FormatSummaryTable(rep.identification).c_str(), FormatSummaryTable(rep.tracking).c_str(),
              rep.thesis_pattern.c_str());
  std::fflush(stdout);
  std::ostringstream os;
  os << "\ndemo: done in " << rep.seconds << " s; report: " << o << "/report.html";
  Progress(os.str());
}

}  // namespace

void AddDemoCommand(CLI::App& app) {
  auto args = std::make_shared<DemoArgs>();
  CLI::App* sub = app.add_subcommand("demo", "Run the whole pipeline on the shipped CONCIC III data and write the report");
  sub->add_option("--out", args->out, "output folder")->capture_default_str();
  sub->add_option("--data", args->data, "data folder (nominal.yaml, truth.yaml, calibration/, runs/)")->capture_default_str();
  sub->callback([args] { RunDemo(*args); });
}

}  // namespace wmrid::app
