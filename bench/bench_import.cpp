// Speed of the importer: the BorealTC logs (../shared/real/borealtc, skipped when absent) with the
// shipped mapping, and a synthetic MCAP bag read back. Run from the project root:
//   ./build/bench/wmrid_bench_import --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>

#include "wmrid/datasets/cdr.hpp"
#include "wmrid/datasets/import.hpp"
#include "wmrid/datasets/mcap.hpp"
#include "wmrid/datasets/run_log.hpp"

namespace {

// Reading, resampling and assessing every run (no output written).
void BM_ImportBorealTC(benchmark::State& state) {
  const std::string in = "../shared/real/borealtc";
  if (!std::filesystem::is_directory(in)) {
    state.SkipWithError("../shared/real/borealtc is absent");
    return;
  }
  std::size_t rows = 0;
  for (auto _ : state) {
    const wmrid::ImportResult r = wmrid::ImportRuns({"datasets/borealtc/mapping.yaml", in, ""});
    rows = 0;
    for (const auto& run : r.runs) rows += run.log.size();
    benchmark::DoNotOptimize(rows);
  }
  state.counters["log_rows"] = static_cast<double>(rows);
}
BENCHMARK(BM_ImportBorealTC)->Unit(benchmark::kMillisecond)->UseRealTime();

// One hour of JointState at 100 Hz in zstd chunks: decompress and decode every message.
void BM_McapJointStateHour(benchmark::State& state) {
  wmrid::McapWriteOptions o;
  o.compression = wmrid::McapCompression::kZstd;
  o.chunk_messages = 1000;
  wmrid::McapWriter w(o);
  const auto ch = w.AddChannel("/joint_states", "sensor_msgs/msg/JointState");
  wmrid::JointStateMsg j;
  j.name = {"left_wheel_joint", "right_wheel_joint"};
  for (int k = 0; k < 360000; ++k) {
    j.velocity = {std::sin(0.01 * k), std::cos(0.01 * k)};
    j.position = {0.01 * k, -0.01 * k};
    j.effort = {1, 2};
    w.Write(ch, static_cast<std::uint64_t>(k) * 10000000u, wmrid::EncodeJointState(j));
  }
  const std::string bytes = w.Finish();
  for (auto _ : state) {
    const wmrid::McapContent c = wmrid::ReadMcap("bench.mcap", bytes);
    double sum = 0;
    for (const auto& m : c.messages) sum += wmrid::DecodeJointState(m.data).velocity[0];
    benchmark::DoNotOptimize(sum);
  }
  state.counters["file_MB"] = static_cast<double>(bytes.size()) / 1e6;
}
BENCHMARK(BM_McapJointStateHour)->Unit(benchmark::kMillisecond)->UseRealTime();

// One hour of a 100 Hz run log (7 columns, about 40 MB of CSV) read back: the CSV reader's
// throughput, in file bytes per second of wall time.
void BM_ReadRunLogHour(benchmark::State& state) {
  wmrid::RunLog log;
  log.robot = "concic3";
  log.trajectory = "bench-read";
  log.control_period_s = 0.01;
  for (int k = 0; k < 360000; ++k) {
    const double t = 0.01 * k;
    log.t_s.push_back(t);
    log.wheel_left_rad.push_back(3.1 * t + 0.2 * std::sin(t));
    log.wheel_right_rad.push_back(2.9 * t - 0.3 * std::cos(1.3 * t));
    log.dac_left_V.push_back(4.0 * std::sin(0.27 * t));
    log.dac_right_V.push_back(3.0 * std::cos(0.41 * t));
    log.current_left_A.push_back(2.5 * std::sin(0.27 * t + 0.1));
    log.current_right_A.push_back(1.5 * std::cos(0.41 * t - 0.2));
  }
  const std::string path =
      (std::filesystem::temp_directory_path() / "wmrid_bench_read_run_log_hour.csv").string();
  wmrid::WriteRunLog(path, log);
  const auto bytes = static_cast<double>(std::filesystem::file_size(path));
  std::size_t rows = 0;
  for (auto _ : state) {
    const wmrid::RunLog back = wmrid::ReadRunLog(path);
    rows = back.size();
    benchmark::DoNotOptimize(rows);
  }
  std::filesystem::remove(path);
  state.counters["file_MB"] = bytes / 1e6;
  state.counters["rows"] = static_cast<double>(rows);
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes) * state.iterations());
}
BENCHMARK(BM_ReadRunLogHour)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
