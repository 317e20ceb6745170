// wmrid demo: the whole pipeline on the shipped CONCIC III data, as the commands a user would type.
// Each step is an ordinary wmrid command run in this process; the commands are echoed on stderr so
// the demo doubles as a worked example. Outputs go to --out (default out/demo).
#include <chrono>
#include <filesystem>
#include <sstream>

#include "common.hpp"

namespace wmrid::app {
namespace {

struct DemoArgs {
  std::string out = "out/demo";
  std::string data = "datasets/concic3";
};

struct Step {
  std::string what;
  std::vector<std::string> args;
  void (*available)(CLI::App&);
};

void RunDemo(const DemoArgs& a) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(a.out, ec);
  if (ec) throw BadArgument("cannot create the output folder '" + a.out + "': " + ec.message());
  const std::string d = a.data, o = a.out;
  const std::vector<Step> steps = {
      {"calibrate the bench data (amplifier lines, no-load friction, torque constant)",
       {"calibrate", "all", "--dir", d + "/calibration", "--out", o + "/calibration.yaml", "--plot-dir",
        o + "/calibration"},
       AddCalibrateCommand},
      {"identify inertial, tire-friction and load parameters from the logged runs",
       {"identify", "--params", d + "/nominal.yaml", "--calibration", o + "/calibration.yaml", "--log-dir",
        d + "/runs", "--out", o + "/identified.yaml", "--report", o + "/identification"},
       AddIdentifyCommand},
      {"re-score PD, FF and CT: nominal (before) vs identified (after) vs truth (oracle)",
       {"compare", "--plant", d + "/truth.yaml", "--before", d + "/nominal.yaml", "--after", o + "/identified.yaml",
        "--out", o + "/compare"},
       AddCompareCommand},
  };
  const auto start = std::chrono::steady_clock::now();
  int done = 0;
  for (const Step& s : steps) {
    std::ostringstream cmd;
    cmd << "$ wmrid";
    for (const auto& x : s.args) cmd << ' ' << x;
    Progress("\n== " + s.what + "\n" + cmd.str());
    if (!s.available) {
      Progress("   (this step's command is not part of this build yet: skipped)");
      continue;
    }
    const int rc = RunCommandLine(s.args);
    if (rc != kExitOk) throw NoResult("demo step failed (exit " + std::to_string(rc) + "): " + cmd.str());
    ++done;
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::ostringstream os;
  os << "\ndemo: " << done << " of " << steps.size() << " steps in " << secs << " s; outputs in " << o << "\n";
  Progress(os.str());
}

}  // namespace

void AddDemoCommand(CLI::App& app) {
  auto args = std::make_shared<DemoArgs>();
  CLI::App* sub = app.add_subcommand("demo", "Run the whole pipeline on the shipped CONCIC III data");
  sub->add_option("--out", args->out, "output folder")->capture_default_str();
  sub->add_option("--data", args->data, "data folder (nominal.yaml, truth.yaml, calibration/, runs/)")->capture_default_str();
  sub->callback([args] { RunDemo(*args); });
}

}  // namespace wmrid::app
