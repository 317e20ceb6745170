// Outputs and reproducibility: a wmrid command killed mid-write leaves its target absent
// or complete, never half written; the documented commands regenerate the shipped data exactly;
// degenerate logs give "not identifiable" (exit 3), never a number.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "cli_util.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/datasets/run_log.hpp"

namespace wmrid {
namespace {

namespace fs = std::filesystem;
using test::JsonArrayText;
using test::RunWmrid;
using test::ScratchDir;
using test::Slurp;

// The calibration file every identify call here uses, made once from the shipped bench data.
const std::string& Calibration() {
  static const std::string path = [] {
    const fs::path d = ScratchDir("calibration");
    const std::string out = (d / "cal.yaml").string();
    RunWmrid("calibrate all --dir datasets/concic3/calibration --out " + out);
    return out;
  }();
  return path;
}

std::string Bin() {
  const char* b = std::getenv("WMRID_BIN");
  return b ? b : "build/apps/wmrid";
}

// Starts `wmrid args...` with stdout/stderr to /dev/null, kills it with SIGKILL after `delay`.
// Returns true if it was still running when killed.
bool KillAfter(const std::vector<std::string>& args, std::chrono::milliseconds delay) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<std::string> all = {Bin()};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  std::this_thread::sleep_for(delay);
  const bool running = ::waitpid(pid, nullptr, WNOHANG) == 0;
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  return running;
}

TEST(Outputs, KilledMidWriteLeavesTheTargetAbsentOrComplete) {
  const fs::path d = ScratchDir("kill");
  int killed_running = 0;
  for (int ms : {2, 10, 30, 60, 100, 150, 250, 400}) {
    const fs::path out = d / ("id_" + std::to_string(ms) + ".yaml");
    const fs::path rep = d / ("rep_" + std::to_string(ms));
    killed_running += KillAfter({"identify", "--params", "datasets/concic3/nominal.yaml", "--calibration",
                                 Calibration(), "--log-dir",
                                 "datasets/concic3/runs", "--out", out.string(), "--report", rep.string()},
                                std::chrono::milliseconds(ms));
    if (fs::exists(out)) {
      EXPECT_NO_THROW(ReadParams(out.string())) << out << " exists but is not a complete parameter file";
    }
    const fs::path json = rep / "identification.json";
    if (fs::exists(json)) {
      const std::string text = Slurp(json.string());
      ASSERT_FALSE(text.empty());
      EXPECT_EQ(text.find_last_not_of(" \n"), text.rfind('}')) << json << " is cut short";
    }
  }
  EXPECT_GT(killed_running, 3) << "the command finished too fast for the kills to land mid-run";
}

// The shipped runs: the documented command (datasets/concic3/runs/generate.sh) with the same seed
// gives the same bytes. Only the log's own path differs, in its `# synthetic:` command line.
TEST(Outputs, ShippedRunsRegenerateExactly) {
  const fs::path d = ScratchDir("regen");
  struct Case {
    const char* trajectory;
    const char* controller;
    int seed;
  };
  for (const Case& c : {Case{"SL_2", "FF", 105}, Case{"LC_2", "CT", 112}, Case{"LC_1", "PD", 107}}) {
    const std::string name = std::string(c.trajectory) + "_" + c.controller;
    const fs::path log = d / (name + ".csv");
    const auto r = RunWmrid(std::string("run --plant datasets/concic3/truth.yaml --controller ") + c.controller +
                            " --controller-params datasets/concic3/nominal.yaml --trajectory " + c.trajectory +
                            " --log " + log.string() + " --ff-table " + (d / (name + "_ff.csv")).string() +
                            " --seed " + std::to_string(c.seed));
    ASSERT_EQ(r.status, 0) << r.err;
    auto strip = [](std::string s) {
      std::istringstream in(s);
      std::string line, out;
      while (std::getline(in, line))
        if (line.rfind("# synthetic:", 0) != 0) out += line + "\n";
      return out;
    };
    const std::string shipped = strip(Slurp("datasets/concic3/runs/" + name + ".csv"));
    ASSERT_FALSE(shipped.empty()) << name;
    EXPECT_TRUE(shipped == strip(Slurp(log.string()))) << name << " differs from the shipped file";
    if (std::string(c.controller) == "FF") {
      EXPECT_TRUE(strip(Slurp("datasets/concic3/runs/ff_tables/" + name + ".csv")) ==
                  strip(Slurp((d / (name + "_ff.csv")).string())))
          << name << " feed-forward table differs from the shipped one";
    }
  }
}

// 20 s of 0 V on the truth plant (with or without the load), logged to d/still.csv.
bool SimulateStandingStill(const fs::path& d, bool load) {
  std::string cmd = "t_s,dac_left_V,dac_right_V\n";
  for (int k = 0; k < 200; ++k) cmd += std::to_string(k / 10) + "." + std::to_string(k % 10) + ",0,0\n";
  std::ofstream(d / "cmd.csv") << cmd;
  return RunWmrid(std::string("simulate --params datasets/concic3/truth.yaml") + (load ? "" : " --no-load") +
                  " --commands " + (d / "cmd.csv").string() + " --log " + (d / "still.csv").string())
             .status == 0;
}

// A log that cannot excite the parameters: the robot standing still with 0 V.
TEST(Outputs, StandingStillIsNotIdentifiable) {
  const fs::path d = ScratchDir("still");
  ASSERT_TRUE(SimulateStandingStill(d, false));
  const auto r = RunWmrid("identify --params datasets/concic3/nominal.yaml --calibration " + Calibration() +
                          " --log " + (d / "still.csv").string() +
                          " --out " + (d / "id.yaml").string());
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("not identifiable"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "id.yaml"));
}

// Straight lines only: the yaw inertia and the load are reported, by name, as not identifiable.
TEST(Outputs, NoTurningAndNoSwingAreReportedNotNumbered) {
  const fs::path d = ScratchDir("straight");
  const auto r = RunWmrid("identify --params datasets/concic3/nominal.yaml --calibration " + Calibration() +
                          " --log datasets/concic3/runs/SL_1_PD.csv "
                          "--log datasets/concic3/runs/SL_2_FF.csv --out " + (d / "id.yaml").string() + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string list = JsonArrayText(r.out, "not_identifiable");
  ASSERT_FALSE(list.empty());
  EXPECT_NE(list.find("load"), std::string::npos) << list;
  EXPECT_NE(list.find("base.effective_yaw_inertia_kgm2"), std::string::npos) << list;
}

// The load on, but its swing barely moving: lane changes (a few swing-encoder counts) and the
// loaded robot standing still. Least squares gave the first moment 3.79 +- 0.37 kg m (truth 8):
// the quantization's errors in variables; the swing's parameters must be reported, by name, as not
// identifiable, the wheel-driven ones still estimated.
TEST(Outputs, NoLoadSwingLeavesTheSwingParametersNotIdentifiable) {
  const fs::path d = ScratchDir("noswing");
  ASSERT_TRUE(SimulateStandingStill(d, true));
  const auto r = RunWmrid("identify --params datasets/concic3/nominal.yaml --calibration " + Calibration() +
                          " --log datasets/concic3/runs/SL_1_PD.csv --log datasets/concic3/runs/SL_2_FF.csv"
                          " --log datasets/concic3/runs/LC_1_FF.csv --log " + (d / "still.csv").string() +
                          " --out " + (d / "id.yaml").string() + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string list = JsonArrayText(r.out, "not_identifiable");
  ASSERT_FALSE(list.empty());
  for (const char* name : {"base.load_first_moment_kgm", "load.pivot_damping_Nms", "base.load_pendulum_frequency_radps"})
    EXPECT_NE(list.find(name), std::string::npos) << name << " in " << list;
  EXPECT_EQ(list.find("base.effective_mass_kg"), std::string::npos) << list;
  EXPECT_TRUE(fs::exists(d / "id.yaml"));
}

}  // namespace
}  // namespace wmrid
