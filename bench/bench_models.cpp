// Timings of the model: one forward and one inverse dynamics evaluation with the load
// and the dynamic wheel loads, and 30 s of plant simulation at a 10 Hz command rate.
#include <benchmark/benchmark.h>

#include <cmath>

#include "wmrid/datasets/params_io.hpp"
#include "wmrid/models/dynamics.hpp"
#include "wmrid/models/plant.hpp"

namespace {

const wmrid::RobotConfig& Nominal() {
  static const wmrid::RobotConfig cfg = wmrid::ReadParams("datasets/concic3/nominal.yaml");
  return cfg;
}

void BM_ForwardDynamics(benchmark::State& state) {
  const auto& p = Nominal().physical;
  wmrid::Motion<double> m{0.1, wmrid::Vec3<double>(0.6, 0.04, 0.2)};
  wmrid::DriveInput<double> in{4.0, 5.0};
  for (auto _ : state) {
    benchmark::DoNotOptimize(m);
    auto ud = wmrid::ForwardDynamics(p, m, in);
    benchmark::DoNotOptimize(ud);
  }
}
BENCHMARK(BM_ForwardDynamics);

void BM_InverseDynamics(benchmark::State& state) {
  const auto& p = Nominal().physical;
  wmrid::Motion<double> m{0.1, wmrid::Vec3<double>(0.6, 0.04, 0.2)};
  wmrid::Vec3<double> ud(0.1, 0.01, -0.3);
  for (auto _ : state) {
    benchmark::DoNotOptimize(m);
    auto r = wmrid::InverseDynamics(p, m, ud);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_InverseDynamics);

// 300 control periods of a lane-change-like open-loop command with the load swinging.
void BM_Simulate30s(benchmark::State& state) {
  wmrid::RobotConfig cfg = Nominal();
  cfg.disturbance.torque_std_Nm = 0.03;
  for (auto _ : state) {
    wmrid::Plant plant(cfg, 7);
    wmrid::PlantState s;
    plant.Reset(s);
    for (int k = 0; k < 300; ++k) {
      const double t = 0.1 * k;
      const double v = 4.0 * std::sin(0.2 * t);
      auto info = plant.Step(v + 0.5 * std::sin(0.5 * t), v - 0.5 * std::sin(0.5 * t));
      benchmark::DoNotOptimize(info);
    }
    benchmark::DoNotOptimize(plant.state());
  }
}
BENCHMARK(BM_Simulate30s)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
