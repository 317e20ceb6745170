// Identification of any described robot from its logs (identification/robot_identify.hpp): the
// wall time of one identification on three synthetic 30 s runs per robot (tests/identification/
// robot_runs.hpp; the simulation is outside the timed loop), and with --seeds N the Monte Carlo of
// the estimates over N seed sets per robot: per estimated parameter the bias, the spread of the
// estimates, the rms of the reported sigma, their ratio (sigma / spread) and how often the 95 %
// interval (+-1.96 sigma) covers the truth.
//   ./build/bench/wmrid_bench_robot_identify --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//   ./build/bench/wmrid_bench_robot_identify --seeds 50 [--robot tricycle]
// Run from the project root.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "robot_cases.hpp"
#include "wmrid/identification/robot_identify.hpp"

namespace {

using namespace wmrid;

using Case = test::RobotCase;
Case Load(const std::string& robot) { return test::LoadRobotCase(robot); }
id::RobotIdentifyRequest Request(const Case& c, std::uint64_t first_seed, int runs) {
  return test::SyntheticRequest(c, first_seed, runs);
}

const char* kRobots[] = {"tricycle", "omni"};

void BM_IdentifyRobot(benchmark::State& state) {
  const Case c = Load(kRobots[state.range(0)]);
  const id::RobotIdentifyRequest rq = Request(c, 1, 3);
  for (auto _ : state) benchmark::DoNotOptimize(id::IdentifyRobot(rq));
  state.SetLabel(std::string(kRobots[state.range(0)]) + ", 3 runs of 30 s");
}
BENCHMARK(BM_IdentifyRobot)->DenseRange(0, 1)->Unit(benchmark::kMillisecond)->UseRealTime();

int SeedsMain(int seeds, const std::string& only) {
  for (const char* robot : kRobots) {
    if (!only.empty() && only != robot) continue;
    const Case c = Load(robot);
    const std::size_t ne = c.config.estimated.size();
    std::vector<std::vector<double>> values(ne), stds(ne);
    std::vector<int> covered(ne, 0);
    int failed = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int s = 0; s < seeds; ++s) {
      try {
        const id::RobotIdentifyResult r = id::IdentifyRobot(Request(c, 1000 + 3 * static_cast<std::uint64_t>(s), 3));
        for (std::size_t i = 0; i < ne; ++i) {
          const double truth = c.TruthOf(i);
          values[i].push_back(r.estimates[i].value);
          stds[i].push_back(r.estimates[i].std);
          covered[i] += std::abs(r.estimates[i].value - truth) <= 1.96 * r.estimates[i].std;
        }
      } catch (const std::exception& e) {
        ++failed;
        std::printf("%s seed set %d: %s\n", robot, s, e.what());
      }
    }
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%s: %d seed sets of 3 runs x 30 s (seeds 1000 + 3 s .. + 2), %d failed, %.1f s\n", robot, seeds, failed, secs);
    std::printf("%-40s %12s %12s %9s %9s %9s %6s %8s\n", "parameter", "truth", "mean", "bias %", "spread %", "sigma %",
                "ratio", "cover95");
    for (std::size_t i = 0; i < ne; ++i) {
      const std::size_t n = values[i].size();
      if (n < 2) continue;
      const double truth = c.TruthOf(i);
      double m = 0, ss = 0, s2 = 0;
      for (double v : values[i]) m += v;
      m /= static_cast<double>(n);
      for (double v : values[i]) ss += (v - m) * (v - m);
      for (double v : stds[i]) s2 += v * v;
      const double spread = std::sqrt(ss / static_cast<double>(n - 1)), rms = std::sqrt(s2 / static_cast<double>(n));
      const double scale = truth != 0 ? 100 / std::abs(truth) : NAN;
      std::printf("%-40s %12.6g %12.6g %+9.3f %9.3f %9.3f %6.2f %7.0f%%\n", c.config.estimated[i].name.c_str(), truth, m,
                  (m - truth) * scale, spread * scale, rms * scale, rms / spread, 100.0 * covered[i] / static_cast<double>(n));
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> rest;
  int seeds = 0;
  std::string only;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--seeds") == 0 && i + 1 < argc) seeds = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--robot") == 0 && i + 1 < argc) only = argv[++i];
    else rest.push_back(argv[i]);
  }
  if (seeds > 0) return SeedsMain(seeds, only);
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
