// Timings of the generic model (models/robot/): CONCIC III forward and inverse dynamics through
// the assembly (the hand-written model's are BM_ForwardDynamics / BM_InverseDynamics in
// bench_models.cpp), the omni's (four steer-drive units, eight motors), 30 s of simulation at
// 10 Hz for every shipped description (with the right-hand sides per period as a counter) and one
// simulator right-hand side. Run from the project root:
//   ./build/bench/wmrid_bench_robot --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <string>

#include "wmrid/datasets/robot_description.hpp"
#include "wmrid/datasets/shipped_robots.hpp"
#include "sine_excitation.hpp"
#include "wmrid/models/robot/assembly.hpp"
#include "wmrid/models/robot/simulate.hpp"

namespace {

using wmrid::robot::Vec4;

const wmrid::RobotFile& File(const std::string& name) {
  static std::map<std::string, wmrid::RobotFile> files;
  auto it = files.find(name);
  if (it == files.end()) it = files.emplace(name, wmrid::ReadRobotDescription(wmrid::ShippedRobotPath(name))).first;
  return it->second;
}
const wmrid::robot::RobotModel<double>& Model(const std::string& name) {
  static std::map<std::string, wmrid::robot::RobotModel<double>> models;
  auto it = models.find(name);
  if (it == models.end()) it = models.emplace(name, wmrid::robot::Assemble(File(name).model)).first;
  return it->second;
}

// The state of bench_models.cpp's CONCIC III benchmarks.
void BM_Concic3Forward(benchmark::State& state) {
  const auto& m = Model("concic3");
  wmrid::robot::Configuration<double> q;
  q.swing_rad = 0.1;
  Vec4<double> u(0.6, 0.04, 0.2, 0);
  wmrid::robot::MotorInput<double> in;
  in.current_A[0] = 4;
  in.current_A[1] = 5;
  for (auto _ : state) {
    benchmark::DoNotOptimize(u);
    auto ud = wmrid::robot::ForwardDynamics(m, q, u, in);
    benchmark::DoNotOptimize(ud);
  }
}
BENCHMARK(BM_Concic3Forward);

void BM_Concic3Inverse(benchmark::State& state) {
  const auto& m = Model("concic3");
  wmrid::robot::Configuration<double> q;
  q.swing_rad = 0.1;
  Vec4<double> u(0.6, 0.04, 0.2, 0), ud(0.1, 0.01, -0.3, 0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(u);
    auto r = wmrid::robot::InverseDynamics(m, q, u, ud);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_Concic3Inverse);

void BM_OmniForward(benchmark::State& state) {
  const auto& m = Model("omni");
  wmrid::robot::Configuration<double> q;
  for (int k = 0; k < 4; ++k) q.steer_rad[k] = 0.2 * (k + 1);
  Vec4<double> u(0.5, 0.1, 0.2, 0);
  wmrid::robot::MotorInput<double> in;
  for (int k = 0; k < 8; ++k) in.current_A[k] = k % 2 ? 0.3 : 4.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(u);
    auto ud = wmrid::robot::ForwardDynamics(m, q, u, in);
    benchmark::DoNotOptimize(ud);
  }
}
BENCHMARK(BM_OmniForward);

void BM_OmniInverse(benchmark::State& state) {
  const auto& m = Model("omni");
  wmrid::robot::Configuration<double> q;
  for (int k = 0; k < 4; ++k) q.steer_rad[k] = 0.2 * (k + 1);
  Vec4<double> u(0.5, 0.1, 0.2, 0), ud(0.1, -0.05, 0.02, 0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(u);
    auto r = wmrid::robot::InverseDynamics(m, q, u, ud);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_OmniInverse);

// 300 control periods of an open-loop DAC command (drives: a slow sine with a left/right split,
// steer motors: a small sine) through RobotSimulator::Step.
void BM_Simulate30s(benchmark::State& state, const std::string& name) {
  const auto& f = File(name);
  const auto& m = Model(name);
  for (auto _ : state) {
    wmrid::robot::RobotSimulator sim(m, f.sensors, f.control);
    sim.Reset({});
    std::vector<double> dac(m.n_motors);
    for (int k = 0; k < 300; ++k) {
      const double t = 0.1 * k;
      wmrid::testing::SineExcitationDac(f.model, t, &dac);
      auto info = sim.Step(dac);
      benchmark::DoNotOptimize(info);
    }
    benchmark::DoNotOptimize(sim.state());
    state.counters["rhs_per_period"] = static_cast<double>(sim.derivative_evaluations()) / 300.0;
  }
}
BENCHMARK_CAPTURE(BM_Simulate30s, concic3, std::string("concic3"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Simulate30s, concic3_truth, std::string("concic3_truth"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Simulate30s, differential_drive, std::string("differential_drive"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Simulate30s, tricycle, std::string("tricycle"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Simulate30s, omni, std::string("omni"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Simulate30s, skid_steer_4w, std::string("skid_steer_4w"))->Unit(benchmark::kMillisecond);

// One right-hand side of the simulator (RobotSimulator::Derivative) at a moving state.
void BM_SimDerivative(benchmark::State& state, const std::string& name) {
  const auto& f = File(name);
  const auto& m = Model(name);
  wmrid::robot::RobotSimulator sim(m, f.sensors, f.control);
  wmrid::robot::SimState s;
  s.u[0] = 0.5;
  s.u[1] = 0.2;
  if (m.n > 2) s.u[2] = 0.1;
  s.swing_rad = 0.1;
  for (int c = 0; c < m.n_units; ++c) s.steer_rad[c] = 0.1 * (c + 1);
  const std::vector<double> y = sim.Pack(s);
  std::vector<double> dy(y.size());
  wmrid::robot::MotorInput<double> in;
  for (int mo = 0; mo < m.n_motors; ++mo) in.current_A[mo] = 3.0 + 0.5 * mo;
  for (auto _ : state) {
    benchmark::DoNotOptimize(y.data());
    sim.Derivative(y, in, dy);
    benchmark::DoNotOptimize(dy.data());
  }
}
BENCHMARK_CAPTURE(BM_SimDerivative, concic3, std::string("concic3"));
BENCHMARK_CAPTURE(BM_SimDerivative, differential_drive, std::string("differential_drive"));
BENCHMARK_CAPTURE(BM_SimDerivative, tricycle, std::string("tricycle"));
BENCHMARK_CAPTURE(BM_SimDerivative, omni, std::string("omni"));
BENCHMARK_CAPTURE(BM_SimDerivative, skid_steer_4w, std::string("skid_steer_4w"));

}  // namespace

BENCHMARK_MAIN();
