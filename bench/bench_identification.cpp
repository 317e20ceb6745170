// Speed and honesty of the equation-error identification (issue 5).
//   ./build/bench/wmrid_bench_identification --calibration cal.yaml --benchmark_repetitions=5
//       (add --benchmark_report_aggregates_only=true for medians only)
//     BM_EquationErrorShipped: one joint fit over every datasets/concic3/runs/*.csv (target <= 100 ms)
//     BM_EquationErrorLong/<seconds>: a synthetic open-loop log at 100 Hz, 6 .. 60 min (target: 1 h
//       <= 5 s, <= 1 GB resident; the max RSS is reported as a counter)
//   ./build/bench/wmrid_bench_identification --seeds 50
//     (optionally --config C) seed spread: reported sigma against the spread of the estimates, 95 % coverage of the truth.
// cal.yaml: `wmrid calibrate all --dir datasets/concic3/calibration --out cal.yaml`.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "../tests/identification/spread.hpp"
#include "wmrid/control/runner.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/identification/identify.hpp"

namespace {

std::string g_calibration, g_config;

double MaxRssMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

void BM_EquationErrorShipped(benchmark::State& state) {
  if (g_calibration.empty()) {
    state.SkipWithError("--calibration cal.yaml is needed for the shipped runs");
    return;
  }
  wmrid::RobotConfig ref = wmrid::ReadParams("datasets/concic3/nominal.yaml");
  wmrid::ApplyParamOverlay(g_calibration, ref);
  std::vector<std::string> paths;
  for (const auto& e : std::filesystem::directory_iterator("datasets/concic3/runs"))
    if (e.path().extension() == ".csv") paths.push_back(e.path().string());
  std::sort(paths.begin(), paths.end());
  std::vector<wmrid::RunLog> logs;
  for (const auto& p : paths) logs.push_back(wmrid::ReadRunLog(p));
  const wmrid::id::IdentifyConfig cfg = wmrid::id::DefaultConfig();
  for (auto _ : state) {
    const auto runs = wmrid::id::ConditionRuns(logs, ref, cfg);
    benchmark::DoNotOptimize(wmrid::id::EstimateEquationError(runs, ref, cfg));
  }
  state.counters["runs"] = static_cast<double>(logs.size());
}
BENCHMARK(BM_EquationErrorShipped)->Unit(benchmark::kMillisecond);

// One hour at 100 Hz on the truth plant (no load): two sums of sines on the DAC, so that forward
// motion and yaw are both excited; made once, shorter lengths are its first rows.
struct LongLog {
  wmrid::RobotConfig plant;
  wmrid::RunLog log;
};
const LongLog& Long() {
  static const LongLog l = [] {
    LongLog out;
    out.plant = wmrid::ReadParams("datasets/concic3/truth.yaml");
    out.plant.physical.load.present = false;
    out.plant.control.period_s = 0.01;
    const int n = 360000;
    std::vector<double> vl(n), vr(n);
    for (int k = 0; k < n; ++k) {
      const double t = 0.01 * k;
      vl[static_cast<std::size_t>(k)] = 2.5 * std::sin(2 * M_PI * t / 23.0) + 1.0 * std::sin(2 * M_PI * t / 4.1);
      vr[static_cast<std::size_t>(k)] = 2.5 * std::sin(2 * M_PI * t / 23.0 + 0.6) + 1.0 * std::sin(2 * M_PI * t / 3.3);
    }
    wmrid::ReplayController ctrl(vl, vr);
    wmrid::RunOptions o;
    o.seed = 7;
    o.samples = n;
    o.trajectory = "bench-sines";
    out.log = wmrid::RunClosedLoop(out.plant, ctrl, o).log;
    return out;
  }();
  return l;
}

void BM_EquationErrorLong(benchmark::State& state) {
  const LongLog& l = Long();
  wmrid::RobotConfig ref = wmrid::ReadParams("datasets/concic3/nominal.yaml");
  ref.control.period_s = 0.01;
  ref.physical.left = l.plant.physical.left;  // the drive calibration (amplifier, no-load, K_t) as known
  ref.physical.right = l.plant.physical.right;
  const auto n = static_cast<std::size_t>(state.range(0) * 100);
  wmrid::RunLog log = l.log;
  for (auto* v : {&log.t_s, &log.wheel_left_rad, &log.wheel_right_rad, &log.dac_left_V, &log.dac_right_V,
                  &log.current_left_A, &log.current_right_A})
    v->resize(n);
  wmrid::id::IdentifyConfig cfg = wmrid::id::DefaultConfig();
  cfg.wheel_difference_span = 30;  // the same +-0.3 s stencil as 3 periods at 10 Hz
  cfg.chunk_samples = 500;
  double yaw = 0;
  for (auto _ : state) {
    const auto runs = wmrid::id::ConditionRuns({log}, ref, cfg);
    const auto r = wmrid::id::EstimateEquationError(runs, ref, cfg);
    yaw = r.base[1].value;
  }
  state.counters["samples"] = static_cast<double>(n);
  state.counters["yaw_inertia"] = yaw;
  state.counters["max_rss_MiB"] = MaxRssMiB();
}
BENCHMARK(BM_EquationErrorLong)->Arg(360)->Arg(900)->Arg(1800)->Arg(3600)->Unit(benchmark::kMillisecond)->Iterations(1);

int SeedSpreadMain(int seeds) {
  std::vector<std::string> failures;
  const wmrid::id::IdentifyConfig cfg =
      g_config.empty() ? wmrid::id::DefaultConfig() : wmrid::id::ReadIdentifyConfig(g_config);
  const auto rows = wmrid::test::SeedSpread(1000, seeds, cfg, &failures);
  for (const auto& f : failures) std::printf("failed: %s\n", f.c_str());
  std::printf("seed spread over %d seeds (joint runs of tests/identification/runs.hpp, default config)\n", seeds);
  std::printf("%-36s %12s %12s %10s %10s %8s %9s\n", "parameter", "truth", "mean", "spread", "rms sigma", "ratio",
              "coverage");
  for (const auto& r : rows)
    std::printf("%-36s %12.6g %12.6g %10.3g %10.3g %8.2f %8.0f%%\n", r.name.c_str(), r.truth, r.Mean(), r.Spread(),
                r.RmsStd(), r.Ratio(), 100 * r.Coverage());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> rest;
  int seeds = 0;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--seeds") == 0 && i + 1 < argc) seeds = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--calibration") == 0 && i + 1 < argc) g_calibration = argv[++i];
    else if (std::strcmp(argv[i], "--config") == 0 && i + 1 < argc) g_config = argv[++i];
    else rest.push_back(argv[i]);
  }
  if (seeds > 0) return SeedSpreadMain(seeds);
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
