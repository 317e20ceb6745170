// wmrid demo: the whole pipeline on the shipped CONCIC III data, through the same library calls the
// commands make: 1. calibrate the bench data, 2. identify from the logged runs, 3. compare nominal
// (before) against identified (after) against truth (oracle), 4. write the report. Everything is
// written into a temporary folder beside --out, renamed to --out at the end: an interrupted or
// failed demo leaves no partial folder. The summary tables go to stdout, progress to stderr.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "common.hpp"
#include "compare_output.hpp"
#include "demo_report.hpp"
#include "folder_jobs.hpp"
#include "wmrid/control/compare.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/params_io.hpp"

namespace wmrid::app {
namespace {

namespace fs = std::filesystem;

struct DemoArgs {
  std::string out = "out/demo";
  std::string data = "datasets/concic3";
};

std::vector<std::string> Pngs(const fs::path& dir, const fs::path& relative_to) {
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".png") out.push_back(fs::relative(e.path(), relative_to).generic_string());
  std::sort(out.begin(), out.end());
  return out;
}

// The headline lines at the top of the report, from the tables themselves.
std::vector<std::string> Headlines(const ReportInputs& rep) {
  std::vector<std::string> lines;
  int pass = 0, checks = 0;
  for (const auto& row : rep.tracking.rows)
    if (!row.back().empty()) checks++, pass += row.back() == "pass";
  lines.push_back("Tracking: " + std::to_string(pass) + " of " + std::to_string(checks) +
                  " before/after acceptance checks pass (FF to a third of its nominal error and within 15 % or 2 mm "
                  "of the oracle; CT within 15 % or 2 mm of its oracle).");
  for (const auto& row : rep.identification.rows)
    if (row[0] == "base.effective_mass_kg" || row[0] == "base.effective_yaw_inertia_kgm2" ||
        row[0] == "tire.rolling_coefficient")
      lines.push_back("Identified " + row[0] + " = " + row[3] + " +- " + row[4] + " (nominal " + row[1] + ", truth " +
                      row[2] + ", error " + row[5] + ").");
  lines.push_back(rep.thesis_pattern.substr(0, rep.thesis_pattern.find(" Ratios:")));
  return lines;
}

// Steps 1-4 into `tmp`; paths in the tables and the report name the final folder `o`.
ReportInputs RunSteps(const DemoArgs& a, const std::string& tmp) {
  const std::string d = a.data, o = a.out;
  const RobotConfig nominal = ReadParams(d + "/nominal.yaml");
  const RobotConfig truth = ReadParams(d + "/truth.yaml");
  Progress("\n== 1. calibrate the bench data (amplifier lines, no-load friction, torque constant)");
  Progress("$ wmrid calibrate all --dir " + d + "/calibration --out " + o + "/calibration.yaml --plot-dir " + o +
           "/calibration");
  CalibrateBenchFolder(d + "/calibration", tmp + "/calibration.yaml", tmp + "/calibration");

  Progress("\n== 2. identify inertial, tire-friction and load parameters from the logged runs");
  Progress("$ wmrid identify --params " + d + "/nominal.yaml --calibration " + o + "/calibration.yaml --log-dir " + d +
           "/runs --out " + o + "/identified.yaml --report " + o + "/identification");
  const id::IdentifyResult identified = IdentifyLogFolder(d + "/nominal.yaml", tmp + "/calibration.yaml", d + "/runs",
                                                          tmp + "/identified.yaml", tmp + "/identification");

  Progress("\n== 3. re-score PD, FF and CT: nominal (before) vs identified (after) vs truth (oracle)");
  Progress("$ wmrid compare --plant " + d + "/truth.yaml --before " + d + "/nominal.yaml --after " + o +
           "/identified.yaml --out " + o + "/compare");
  CompareOptions co;
  const CompareResult cr = control::Compare(truth, nominal, identified.fit.identified, co);
  const CompareSources src{d + "/truth.yaml", d + "/nominal.yaml", o + "/identified.yaml", false};
  const std::vector<std::string> compare_plots = WriteCompareOutputs(cr, co, src, tmp + "/compare");

  ReportInputs rep;
  rep.out_dir = tmp;
  rep.calibration = CalibrationSummary(nominal, truth, tmp + "/calibration.yaml", o + "/calibration.yaml");
  rep.identification =
      IdentificationSummary(nominal, truth, identified, o + "/identified.yaml", &rep.identification_remarks);
  rep.tracking = TrackingSummary(cr, co);
  rep.thesis_pattern = CheckThesisPattern(cr).summary;
  rep.compare_text = control::FormatCompareTables(cr, co, src);
  rep.calibration_plots = Pngs(fs::path(tmp) / "calibration", tmp);
  for (const char* run : {"LC_2_FF_equation_error", "LC_2_FF_simulation", "swing_release_simulation"}) {
    const fs::path p = fs::path(tmp) / "identification" / (std::string(run) + ".png");
    if (fs::exists(p)) rep.identification_plots.push_back(fs::relative(p, tmp).generic_string());
  }
  for (const auto& p : compare_plots) rep.compare_plots.push_back("compare/" + p);
  rep.summary = Headlines(rep);
  return rep;
}

void RunDemo(const DemoArgs& a) {
  const auto start = std::chrono::steady_clock::now();
  const fs::path out(a.out);
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec)) throw BadArgument("--out " + a.out + ": exists and is not a folder");
  const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  const std::string tmp = (parent / (out.filename().string() + ".tmp-" + std::to_string(::getpid()))).string();
  fs::remove_all(tmp, ec);
  PrepareOutputFolder(tmp);
  try {
    ReportInputs rep = RunSteps(a, tmp);
    rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    Progress("\n== 4. report");
    WriteHtmlReport(rep);
    fs::remove_all(out, ec);
    fs::rename(tmp, out);
    std::fflush(stderr);
    std::printf("%s\n%s\n%s\n%s\n", FormatSummaryTable(rep.calibration).c_str(),
                FormatSummaryTable(rep.identification).c_str(), FormatSummaryTable(rep.tracking).c_str(),
                rep.thesis_pattern.c_str());
    std::fflush(stdout);
    std::ostringstream os;
    os << "\ndemo: done in " << rep.seconds << " s; report: " << a.out << "/report.html";
    Progress(os.str());
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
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
