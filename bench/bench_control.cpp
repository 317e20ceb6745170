// Speed of the control layer: one Cartesian CT control cycle with the load (swing from
// the encoder, first differences, SwingAcceleration, inverse dynamics with dynamic wheel loads,
// amplifier inverse), and a whole LC_1 closed-loop CT run (30 s + 10 s settling, RK45 plant); on
// the described robots (control/robot_control.hpp) one LC_1 CT run on the generic simulator and one
// whole CompareRobot (before / oracle, the default trajectories, PD, FF, CT) per shipped robot.
//   ./build/bench/wmrid_bench_control --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "wmrid/control/controllers.hpp"
#include "wmrid/control/robot_control.hpp"
#include "wmrid/control/robot_excitation.hpp"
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

const char* const kRobots[] = {"tricycle", "omni", "skid_steer_4w"};

void BM_RobotLc1CtRun(benchmark::State& state) {
  const std::string name = kRobots[state.range(0)];
  const wmrid::RobotFile truth = wmrid::ReadRobotDescription(wmrid::control::RobotTruthPath(name));
  const auto model = wmrid::robot::Assemble(truth.model);
  const auto spec = wmrid::control::ParseRobotTrajectory("LC_1", model);
  const wmrid::control::RobotReference ref(model, spec);
  const int samples = wmrid::RunSamples(ref.duration_s(), truth.control.period_s);
  state.SetLabel(name);
  for (auto _ : state) {
    wmrid::control::RobotController c(wmrid::ControllerKind::kCT, truth, spec, wmrid::kThesisGains, samples);
    benchmark::DoNotOptimize(wmrid::control::RunRobotClosedLoop(truth, c, samples, 1));
  }
}
BENCHMARK(BM_RobotLc1CtRun)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

void BM_CompareRobot(benchmark::State& state) {
  const std::string name = kRobots[state.range(0)];
  const wmrid::RobotFile truth = wmrid::ReadRobotDescription(wmrid::control::RobotTruthPath(name));
  const wmrid::RobotFile nominal = wmrid::ReadRobotDescription(wmrid::control::RobotNominalPath(name));
  state.SetLabel(name);
  for (auto _ : state) benchmark::DoNotOptimize(wmrid::control::CompareRobot(truth, nominal, &truth, {}));
}
BENCHMARK(BM_CompareRobot)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
