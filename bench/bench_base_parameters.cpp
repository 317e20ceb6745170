// Base parameter computation per shipped robot description (issue: <= 10 ms). Run from the
// project root:
//   ./build/bench/wmrid_bench_base_parameters --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "wmrid/datasets/robot_description.hpp"
#include "wmrid/datasets/shipped_robots.hpp"
#include "wmrid/identification/base_parameters.hpp"

namespace {

const std::vector<std::string> kRobots = {"concic3", "differential_drive", "tricycle", "omni", "skid_steer_4w"};

void BM_BaseParameters(benchmark::State& state) {
  const std::string robot = kRobots[static_cast<std::size_t>(state.range(0))];
  const wmrid::RobotFile f = wmrid::ReadRobotDescription(wmrid::ShippedRobotPath(robot));
  wmrid::id::BaseParameterRequest rq;
  rq.description = f.model;
  rq.own_tire = f.own_tire;
  std::size_t count = 0;
  for (auto _ : state) {
    const wmrid::id::BaseParameterResult r = wmrid::id::ComputeBaseParameters(rq);
    count = r.base.size();
    benchmark::DoNotOptimize(r.base_map.data());
  }
  state.SetLabel(robot + ": " + std::to_string(count) + " base parameters");
}
BENCHMARK(BM_BaseParameters)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
