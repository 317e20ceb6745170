// Speed of the control layer: one Cartesian CT control cycle with the load (swing from
// the encoder, first differences, SwingAcceleration, inverse dynamics with dynamic wheel loads,
// amplifier inverse), and a whole LC_1 closed-loop CT run (30 s + 10 s settling, RK45 plant).
//   ./build/bench/wmrid_bench_control --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "wmrid/control/controllers.hpp"
#include "wmrid/control/tuning.hpp"
#include "wmrid/datasets/params_io.hpp"

namespace {

wmrid::RobotConfig Nominal(const wmrid::Reference& ref) {
  wmrid::RobotConfig c = wmrid::ReadParams("datasets/concic3/nominal.yaml");
  wmrid::ApplyLoad(ref.load(), &c);
  return c;
}

void BM_CtCycleWithLoad(benchmark::State& state) {
  const wmrid::Reference ref(wmrid::MakePreset("LC_1"));
  const wmrid::RobotConfig c = Nominal(ref);
  wmrid::ComputedTorqueController ctrl(c, ref, wmrid::kThesisGains);
  wmrid::ControlSample s{0, 0.0, {0.0, 0.0, 0.0}};
  int k = 0;
  for (auto _ : state) {
    // A moving, swinging measurement so every term is live; wraps inside the trajectory.
    k = (k + 1) % 300;
    s.k = k;
    s.t_s = 0.1 * k;
    s.measurement.wheel_left_rad = 0.05 * k;
    s.measurement.wheel_right_rad = 0.051 * k;
    s.measurement.swing_rad = 0.02 * ((k % 7) - 3);
    benchmark::DoNotOptimize(ctrl.Update(s));
  }
}
BENCHMARK(BM_CtCycleWithLoad);

void BM_Lc1CtRun(benchmark::State& state) {
  const wmrid::Reference ref(wmrid::MakePreset("LC_1"));
  const wmrid::RobotConfig c = Nominal(ref);
  for (auto _ : state) {
    benchmark::DoNotOptimize(wmrid::RunAndScore(c, c, ref, wmrid::ControllerKind::kCT, wmrid::kThesisGains));
  }
}
BENCHMARK(BM_Lc1CtRun)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
