// wmrid demo: the whole pipeline on the shipped CONCIC III data, through the same library calls the
// commands make: 1. calibrate the bench data, 2. identify from the logged runs, 3. compare nominal
// (before) against identified (after) against truth (oracle), 4. the other shipped robots
// (report/robot_demo.hpp), 5. write the report (written into a temporary folder beside --out,
// renamed to --out at the end). The tables (or --json) go to stdout, progress to stderr.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "common.hpp"
#include "folder_jobs.hpp"
#include "wmrid/control/compare.hpp"
#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/report/compare_report.hpp"
#include "wmrid/report/demo_report.hpp"
#include "wmrid/report/robot_demo.hpp"

namespace wmrid::app {
namespace {

namespace fs = std::filesystem;

struct DemoArgs {
  std::string out = "out/demo";
  std::string data = "datasets/concic3";
  bool json = false;
};

// Steps 1-3 into `tmp`; the tables and the report name the final folder `o`.
report::DemoResult RunSteps(const DemoArgs& a, const std::string& tmp) {
  const std::string d = a.data, o = a.out;
  report::DemoResult r;
  r.nominal = ReadParams(d + "/nominal.yaml");
  r.truth = ReadParams(d + "/truth.yaml");
  Progress("\n== 1. calibrate the bench data (amplifier lines, no-load friction, torque constant)");
  Progress("$ wmrid calibrate all --dir " + d + "/calibration --out " + o + "/calibration.yaml --plot-dir " + o +
           "/calibration");
  CalibrateBenchFolder(d + "/calibration", tmp + "/calibration.yaml", tmp + "/calibration");
  r.calibrated = r.nominal;
  ApplyParamOverlay(tmp + "/calibration.yaml", r.calibrated, &r.calibration_std);
  r.calibration_file = o + "/calibration.yaml";

  Progress("\n== 2. identify inertial, tire-friction and load parameters from the logged runs");
  Progress("$ wmrid identify --params " + d + "/nominal.yaml --calibration " + o + "/calibration.yaml --log-dir " + d +
           "/runs --out " + o + "/identified.yaml --report " + o + "/identification");
  r.identification = IdentifyLogFolder(d + "/nominal.yaml", tmp + "/calibration.yaml", d + "/runs",
                                       tmp + "/identified.yaml", tmp + "/identification");
  r.identified_file = o + "/identified.yaml";

  Progress("\n== 3. re-score PD, FF and CT: nominal (before) vs identified (after) vs truth (oracle)");
  Progress("$ wmrid compare --plant " + d + "/truth.yaml --before " + d + "/nominal.yaml --after " + o +
           "/identified.yaml --out " + o + "/compare");
  r.compare = control::Compare(r.truth, r.nominal, r.identification.fit.identified, r.compare_options);
  r.compare_sources = {d + "/truth.yaml", d + "/nominal.yaml", o + "/identified.yaml", false};
  r.compare_plots = report::WriteCompareReport(r.compare, r.compare_options, r.compare_sources, tmp + "/compare");
  return r;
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
    report::DemoResult r = RunSteps(a, tmp);
    Progress("\n== 4. tricycle, omni, skid steer: identify from synthetic runs of each truth, re-score PD, FF, CT");
    std::vector<report::RobotDemoEntry> robots = report::RunRobotDemos(report::ReadShippedRobots(), {});
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    Progress("\n== 5. report");
    report::WriteDemoReport(r, tmp);
    fs::remove_all(out, ec);
    fs::rename(tmp, out);
    std::fflush(stderr);
    if (a.json) PrintJson(report::DemoJson(r, robots));
    Say(a.json, report::FormatDemoSummary(r) + report::FormatRobotDemo(robots));
    Progress("\ndemo: done in " + FormatNumber(r.seconds) + " s; report: " + a.out + "/report.html");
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
  sub->add_flag("--json", args->json, "print {\"robots\": [...]} (identification and RMS path errors) on stdout");
  sub->callback([args] { RunDemo(*args); });
}

}  // namespace wmrid::app
