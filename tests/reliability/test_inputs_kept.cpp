// Inputs are never overwritten and reads are bounded: every command that writes refuses an output
// that is one of its inputs (by resolved path or inode), an output that is a device node, and an
// input that is not a regular file (a FIFO would hang, /dev/zero would fill the memory), with exit
// 2, a message naming the paths, and the input left byte for byte as it was.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "cli_util.hpp"

namespace wmrid {
namespace {

namespace fs = std::filesystem;
using test::RunWmrid;
using test::ScratchDir;
using test::Slurp;

constexpr const char* kTruth = "datasets/concic3/truth.yaml";
constexpr const char* kCommands = "tests/data/bad/ok/commands.csv";

fs::path CopyInto(const fs::path& dir, const std::string& from, const std::string& name) {
  const fs::path to = dir / name;
  fs::copy_file(from, to, fs::copy_options::overwrite_existing);
  return to;
}

struct Refusal {
  std::string args;                // wmrid arguments
  std::string input;               // the input that must stay as it was
  std::vector<std::string> named;  // substrings the message must contain
};

void ExpectRefused(const Refusal& c) {
  const std::string before = Slurp(c.input);
  const auto r = RunWmrid(c.args);
  EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
  for (const auto& n : c.named) EXPECT_NE(r.err.find(n), std::string::npos) << "'" << n << "' not in: " << r.err;
  EXPECT_EQ(Slurp(c.input), before) << c.input << " was changed by: " << c.args;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
}

TEST(InputsKept, SimulateLogIsTheCommands) {
  const fs::path d = ScratchDir("kept_simulate");
  const std::string cmd = CopyInto(d, kCommands, "commands.csv").string();
  ExpectRefused({"simulate --params " + std::string(kTruth) + " --commands " + cmd + " --log " + cmd, cmd,
                 {"--log " + cmd, "the input --commands " + cmd}});
  // Another spelling of the same path, and a symlink to it.
  const std::string dotted = (d / "." / "commands.csv").string();
  ExpectRefused({"simulate --params " + std::string(kTruth) + " --commands " + cmd + " --log " + dotted, cmd,
                 {"--log " + dotted, cmd}});
  const std::string link = (d / "link.csv").string();
  ASSERT_EQ(::symlink(cmd.c_str(), link.c_str()), 0);
  ExpectRefused({"simulate --params " + std::string(kTruth) + " --commands " + link + " --log " + cmd, cmd,
                 {"--log " + cmd, link}});
  const std::string hard = (d / "hard.csv").string();
  ASSERT_EQ(::link(cmd.c_str(), hard.c_str()), 0);
  ExpectRefused({"simulate --params " + std::string(kTruth) + " --commands " + cmd + " --log " + hard, cmd,
                 {"--log " + hard, cmd}});
}

TEST(InputsKept, SimulateLogIsTheParams) {
  const fs::path d = ScratchDir("kept_simulate_params");
  const std::string params = CopyInto(d, kTruth, "truth.yaml").string();
  ExpectRefused({"simulate --params " + params + " --commands " + kCommands + " --log " + params, params,
                 {"--log " + params, "--params " + params}});
}

TEST(InputsKept, RunLogIsTheTrajectoryTable) {
  const fs::path d = ScratchDir("kept_run");
  const std::string table = (d / "table.csv").string();
  ASSERT_EQ(RunWmrid("trajectory SL_2 --params " + std::string(kTruth) + " --out " + table).status, 0);
  ExpectRefused({"run --plant " + std::string(kTruth) + " --controller PD --controller-params " + kTruth +
                     " --trajectory " + table + " --log " + table,
                 table, {"--log " + table, "--trajectory " + table}});
}

TEST(InputsKept, RunFeedForwardTableIsThePlant) {
  const fs::path d = ScratchDir("kept_run_ff");
  const std::string plant = CopyInto(d, kTruth, "plant.yaml").string();
  const std::string log = (d / "log.csv").string();
  ExpectRefused({"run --plant " + plant + " --controller FF --controller-params " + kTruth +
                     " --trajectory SL_2 --log " + log + " --ff-table " + plant,
                 plant, {"--ff-table " + plant, "--plant " + plant}});
  EXPECT_FALSE(fs::exists(log));
  // The default table path next to the log, and a table on the log itself.
  ExpectRefused({"run --plant " + plant + " --controller FF --controller-params " + kTruth +
                     " --trajectory SL_2 --log " + log + " --ff-table " + log,
                 plant, {"--ff-table " + log, "the output --log " + log}});
  EXPECT_FALSE(fs::exists(log));
}

TEST(InputsKept, TrajectoryOutIsTheSpec) {
  const fs::path d = ScratchDir("kept_trajectory");
  const std::string spec = CopyInto(d, "fuzz/corpus/trajectory_yaml/lane_change_lc2.yaml", "lc2.yaml").string();
  ExpectRefused({"trajectory " + spec + " --out " + spec, spec, {"--out " + spec, "the input trajectory " + spec}});
}

TEST(InputsKept, CalibrateOutIsTheData) {
  const fs::path d = ScratchDir("kept_calibrate");
  // A calibration file read as --data cannot be named like the output (.yaml), so the case is a
  // plot named like an input: --data AMP_A.png (a CSV under that name) with --plot-dir beside it.
  const std::string amp = CopyInto(d, "datasets/concic3/calibration/AMP_A.csv", "AMP_A.png").string();
  ExpectRefused({"calibrate amp --data " + amp + " --plot-dir " + d.string(), amp,
                 {"--plot-dir " + amp, "the input --data " + amp}});
}

TEST(InputsKept, CalibrateGenerateOverTheTruth) {
  // The truth must be YAML or JSON and generate writes CSV files, so the collision is through a
  // symlink: out/AMP_A.csv -> truth.yaml.
  const fs::path d = ScratchDir("kept_generate");
  const std::string truth = CopyInto(d, kTruth, "truth.yaml").string();
  fs::create_directory(d / "out");
  const std::string amp = (d / "out" / "AMP_A.csv").string();
  ASSERT_EQ(::symlink(truth.c_str(), amp.c_str()), 0);
  ExpectRefused({"calibrate generate --truth " + truth + " --out-dir " + (d / "out").string() + " --seed 1", truth,
                 {"--out-dir " + amp, "the input --truth " + truth}});
  EXPECT_TRUE(fs::is_symlink(amp));
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d / "out")) ++n;
  EXPECT_EQ(n, 1) << "generate wrote files next to the refused one";
}

TEST(InputsKept, CompareOutFolderHoldsThePlant) {
  const fs::path d = ScratchDir("kept_compare");
  fs::create_directories(d / "plots");
  const std::string plant = CopyInto(d / "plots", kTruth, "truth.yaml").string();
  ExpectRefused({"compare --plant " + plant + " --before " + kTruth + " --after " + kTruth +
                     " --trajectories SL_2 --controllers PD --out " + d.string(),
                 plant, {"the input --plant " + plant, "lies inside the output folder"}});
  EXPECT_FALSE(fs::exists(d / "compare.txt"));
}

TEST(InputsKept, DeviceOutputIsNotReplaced) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const auto r = RunWmrid("simulate --params " + std::string(kTruth) + " --commands " + kCommands + " --log /dev/full");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--log /dev/full is a character device"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
  const auto t = RunWmrid("trajectory SL_2 --out /dev/full");
  EXPECT_EQ(t.status, 2) << t.err;
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
}

// A FIFO with no writer: the command must not wait for one (if it did, this test would hang).
TEST(InputsKept, FifoInputIsRefused) {
  const fs::path d = ScratchDir("kept_fifo");
  const std::string fifo = (d / "commands.csv").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string log = (d / "log.csv").string();
  auto r = RunWmrid("simulate --params " + std::string(kTruth) + " --commands " + fifo + " --log " + log);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(fifo + ": cannot read: the path is a FIFO"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(log));
  const std::string pfifo = (d / "params.yaml").string();
  ASSERT_EQ(::mkfifo(pfifo.c_str(), 0600), 0);
  r = RunWmrid("trajectory SL_2 --params " + pfifo);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(pfifo + ": cannot read: the path is a FIFO"), std::string::npos) << r.err;
  r = RunWmrid("score --log " + fifo);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(fifo), std::string::npos) << r.err;
}

// Endless devices are refused before a byte is read (they used to grow to 4 GB in memory).
TEST(InputsKept, EndlessDeviceInputIsRefused) {
  for (const std::string dev : {"/dev/zero", "/dev/urandom"}) {
    if (!fs::exists(dev)) continue;
    const fs::path d = ScratchDir("kept_dev");
    const std::string log = (d / "log.csv").string();
    const std::string params = (d / "params.yaml").string();  // the parameter reader wants an extension
    ASSERT_EQ(::symlink(dev.c_str(), params.c_str()), 0);
    auto r = RunWmrid("simulate --params " + params + " --commands " + kCommands + " --log " + log);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find(params + ": cannot read: the path is a character device"), std::string::npos) << r.err;
    r = RunWmrid("simulate --params " + std::string(kTruth) + " --commands " + dev + " --log " + log);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find(dev + ": cannot read: the path is a character device"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(log));
  }
}

}  // namespace
}  // namespace wmrid
