// Speed and honesty of the equation-error and output-error identification.
//   ./build/bench/wmrid_bench_identification --calibration cal.yaml --benchmark_repetitions=5
//       (add --benchmark_report_aggregates_only=true for medians only)
//     BM_EquationErrorShipped: one joint fit over every datasets/concic3/runs/*.csv (target <= 100 ms);
//       wall time and the CPU time of the whole process (Ceres evaluates on solver.threads threads)
//     BM_EquationErrorLong/<seconds>: a synthetic open-loop log at 100 Hz, 6 .. 60 min (target: 1 h
//       <= 5 s, <= 1 GB resident; the max RSS is reported as a counter)
//     BM_OutputErrorShipped/<solver>: the output error over the same runs from the equation-error
//       estimate (made once, outside the timing; target <= 5 s), with each linear solver:
//       0 SPARSE_SCHUR (the default), 1 SPARSE_NORMAL_CHOLESKY, 2 DENSE_SCHUR, 3 DENSE_QR; counters:
//       Ceres' total and linear-solver seconds summed over the solves, iterations, final cost
//       (equal for all four: the same problem).
//   ./build/bench/wmrid_bench_identification --long-spread ROWS [--pieces K] [--long-period P] [--config C]
//       [--calibration cal.yaml]
//     a long synthetic log fitted whole (estimate against the truth in its sigma: total, the fit's
//     and the calibration's part, z in the total and in the fit's sigma) and in K pieces (their
//     spread against their fit sigma: they share one calibration): LongSpreadMain. Without
//     --calibration the drives are as the plant has them; with it, as the bench calibrated them,
//     and sigma includes the calibration's covariance.
//   ./build/bench/wmrid_bench_identification --seeds 50 [--method output-error]
//     (optionally --config C) seed spread: reported sigma against the spread of the estimates, 95 % coverage of the truth;
//     with output-error also the equation error's and the two methods' agreement within their combined sigma.
// cal.yaml: `wmrid calibrate all --dir datasets/concic3/calibration --out cal.yaml`.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "spread.hpp"
#include "wmrid/control/runner.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/identification/identify.hpp"
#include "wmrid/identification/output_error.hpp"

namespace {

std::string g_calibration, g_config, g_method = "equation-error";

double MaxRssMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

struct Shipped {
  wmrid::RobotConfig ref;
  std::vector<wmrid::RunLog> logs;
};
const Shipped& ShippedRuns() {
  static const Shipped s = [] {
    Shipped out;
    out.ref = wmrid::ReadParams("datasets/concic3/nominal.yaml");
    wmrid::ApplyParamOverlay(g_calibration, out.ref);
    std::vector<std::string> paths;
    for (const auto& e : std::filesystem::directory_iterator("datasets/concic3/runs"))
      if (e.path().extension() == ".csv") paths.push_back(e.path().string());
    std::sort(paths.begin(), paths.end());
    for (const auto& p : paths) out.logs.push_back(wmrid::ReadRunLog(p));
    return out;
  }();
  return s;
}

void BM_EquationErrorShipped(benchmark::State& state) {
  if (g_calibration.empty()) {
    state.SkipWithError("--calibration cal.yaml is needed for the shipped runs");
    return;
  }
  const auto& ref = ShippedRuns().ref;
  const auto& logs = ShippedRuns().logs;
  const wmrid::id::IdentifyConfig cfg = wmrid::id::DefaultConfig();
  for (auto _ : state) {
    const auto runs = wmrid::id::ConditionRuns(logs, ref, cfg);
    benchmark::DoNotOptimize(wmrid::id::EstimateEquationError(runs, ref, cfg));
  }
  state.counters["runs"] = static_cast<double>(logs.size());
}
BENCHMARK(BM_EquationErrorShipped)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

// A "<label> <seconds> s" figure from the output error's summary warning (Ceres' timings).
double WarningSeconds(const wmrid::id::FitResult& r, const std::string& label) {
  for (const auto& w : r.warnings) {
    const auto at = w.find(label + " ");
    if (w.rfind("output-error:", 0) == 0 && at != std::string::npos) return std::atof(w.c_str() + at + label.size() + 1);
  }
  return NAN;
}

void BM_OutputErrorShipped(benchmark::State& state) {
  if (g_calibration.empty()) {
    state.SkipWithError("--calibration cal.yaml is needed for the shipped runs");
    return;
  }
  static const ceres::LinearSolverType kSolvers[4] = {ceres::SPARSE_SCHUR, ceres::SPARSE_NORMAL_CHOLESKY, ceres::DENSE_SCHUR, ceres::DENSE_QR};
  const auto& ref = ShippedRuns().ref;
  const auto& logs = ShippedRuns().logs;
  wmrid::id::IdentifyConfig cfg = wmrid::id::DefaultConfig();
  static const wmrid::id::FitResult start = wmrid::id::EstimateEquationError(wmrid::id::ConditionRuns(logs, ref, cfg), ref, cfg);
  cfg.output_error.linear_solver = kSolvers[state.range(0)];
  wmrid::id::FitResult r;
  double ceres_s = 0, linear_s = 0;
  for (auto _ : state) {
    r = wmrid::id::EstimateOutputError(logs, ref, cfg, &start);
    ceres_s += r.solver.time_s;
    linear_s += WarningSeconds(r, "(linear solver");
  }
  state.SetLabel(ceres::LinearSolverTypeToString(kSolvers[state.range(0)]));
  const double n = static_cast<double>(state.iterations());
  state.counters["ceres_s"] = ceres_s / n;
  state.counters["linear_solver_s"] = linear_s / n;
  state.counters["iterations"] = r.solver.iterations;
  state.counters["final_cost"] = r.solver.final_cost;
  state.counters["segments"] = r.solver.residual_blocks;
}
BENCHMARK(BM_OutputErrorShipped)->DenseRange(0, 3)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

// Long logs (--long-spread ROWS [--pieces K] [--long-period P]): the sums of sines of Long() for
// ROWS rows at period P (default 0.1 s, the shipped runs' rate) on the truth plant without load,
// fitted whole and as K consecutive pieces. Per estimated parameter: the whole log's estimate
// against the truth in its own sigma (a bias that grows with the length shows as a z growing
// like sqrt(ROWS)), and the pieces' spread against their reported sigma (sigma / spread near 1
// when the covariance is right).
using wmrid::test::SinesLog;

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
    out.log = SinesLog(out.plant, 360000, 7);
    return out;
  }();
  return l;
}

// The first `seconds` of the long log fitted with the least-squares solver asked for (normal
// equations accumulated per residual block, or Ceres's) on `threads` threads.
void EquationErrorLong(benchmark::State& state, long seconds, bool normal_equations, int threads) {
  const LongLog& l = Long();
  wmrid::RobotConfig ref = wmrid::ReadParams("datasets/concic3/nominal.yaml");
  ref.control.period_s = 0.01;
  ref.physical.left = l.plant.physical.left;  // the drive calibration (amplifier, no-load, K_t) as known
  ref.physical.right = l.plant.physical.right;
  const auto n = static_cast<std::size_t>(seconds * 100);
  wmrid::RunLog log = l.log;
  for (auto* v : {&log.t_s, &log.wheel_left_rad, &log.wheel_right_rad, &log.dac_left_V, &log.dac_right_V,
                  &log.current_left_A, &log.current_right_A})
    v->resize(n);
  wmrid::id::IdentifyConfig cfg = wmrid::id::DefaultConfig();
  cfg.wheel_difference_span = 30;  // the same +-0.3 s stencil as 3 periods at 10 Hz
  cfg.chunk_samples = 500;
  cfg.solver.normal_equations = normal_equations;
  cfg.solver.threads = threads;
  double yaw = 0;
  int rows = 0, iterations = 0;
  for (auto _ : state) {
    const auto runs = wmrid::id::ConditionRuns({log}, ref, cfg);
    const auto r = wmrid::id::EstimateEquationError(runs, ref, cfg);
    yaw = r.base[1].value;
    rows = runs[0].used_wheel;
    iterations = r.solver.iterations;
  }
  state.counters["samples"] = static_cast<double>(n);
  state.counters["yaw_inertia"] = yaw;
  state.counters["rows_used"] = static_cast<double>(rows);
  state.counters["iterations"] = iterations;
  state.counters["max_rss_MiB"] = MaxRssMiB();
}

// Conditioning and fit of the first range(0) seconds, the default solver on 2 threads.
void BM_EquationErrorLong(benchmark::State& state) { EquationErrorLong(state, state.range(0), true, 2); }
BENCHMARK(BM_EquationErrorLong)->Arg(360)->Arg(900)->Arg(1800)->Arg(3600)->Unit(benchmark::kMillisecond)->Iterations(1)->MeasureProcessCPUTime()->UseRealTime();

// The hour by solver (range(0): 1 normal equations, 0 Ceres) and threads (range(1)): the
// normal equations against Ceres, and 1 against 2 threads.
void BM_EquationErrorHourSolver(benchmark::State& state) {
  EquationErrorLong(state, 3600, state.range(0) != 0, static_cast<int>(state.range(1)));
}
BENCHMARK(BM_EquationErrorHourSolver)->Args({1, 1})->Args({1, 2})->Args({0, 2})->Unit(benchmark::kMillisecond)->Iterations(1)->MeasureProcessCPUTime()->UseRealTime();


wmrid::RunLog Rows(const wmrid::RunLog& log, std::size_t first, std::size_t n) {
  wmrid::RunLog out = log;
  for (auto* v : {&out.t_s, &out.wheel_left_rad, &out.wheel_right_rad, &out.dac_left_V, &out.dac_right_V,
                  &out.current_left_A, &out.current_right_A}) {
    std::vector<double> part(v->begin() + static_cast<std::ptrdiff_t>(first),
                             v->begin() + static_cast<std::ptrdiff_t>(first + n));
    *v = std::move(part);
  }
  const double t0 = out.t_s.front();
  for (double& t : out.t_s) t -= t0;
  return out;
}

int LongSpreadMain(int rows, int pieces, double period_s) {
  using wmrid::id::Estimate;
  wmrid::RobotConfig plant = wmrid::ReadParams("datasets/concic3/truth.yaml");
  plant.physical.load.present = false;
  plant.control.period_s = period_s;
  wmrid::RobotConfig ref = wmrid::ReadParams("datasets/concic3/nominal.yaml");
  ref.control.period_s = period_s;
  if (g_calibration.empty()) {
    ref.physical.left = plant.physical.left;  // the drive calibration (amplifier, no-load, K_t) as known
    ref.physical.right = plant.physical.right;
  } else {
    wmrid::ApplyParamOverlay(g_calibration, ref);  // as a user has it: from the bench measurements
  }
  wmrid::id::IdentifyConfig cfg = g_config.empty() ? wmrid::id::DefaultConfig() : wmrid::id::ReadIdentifyConfig(g_config);
  // The same +-0.3 s stencil at any rate.
  cfg.wheel_difference_span = std::max(3, static_cast<int>(std::lround(0.3 / period_s)));
  const auto t0 = std::chrono::steady_clock::now();
  const wmrid::RunLog log = SinesLog(plant, rows, 7);
  const auto t1 = std::chrono::steady_clock::now();
  std::printf("long log: %d rows at %g s (%.0f s simulated in %.1f s)\n", rows, period_s, rows * period_s,
              std::chrono::duration<double>(t1 - t0).count());
  // The calibration's covariance (its file's covariance section) goes into sigma as in wmrid
  // identify, unless the config ignores it.
  const wmrid::id::CalibrationCovariance cal =
      g_calibration.empty() ? wmrid::id::CalibrationCovariance{} : wmrid::id::ReadCalibrationCovariance(g_calibration);
  const bool include = cfg.calibration_covariance && !cal.empty();
  auto fit = [&](const wmrid::RunLog& l) {
    const std::vector<wmrid::RunLog> logs{l};
    const auto runs = wmrid::id::ConditionRuns(logs, ref, cfg);
    return include ? wmrid::id::EstimateEquationError(runs, ref, cfg, wmrid::id::CalibrationInput{cal, &logs})
                   : wmrid::id::EstimateEquationError(runs, ref, cfg);
  };
  std::printf("sigma: %s\n", include ? "the fit's and the calibration's (S Sigma_c S')"
                                      : cal.empty() ? "the fit's alone (no calibration covariance given)"
                                                    : "the fit's alone (calibration_covariance: ignore)");
  auto estimated = [](const wmrid::id::FitResult& r) {
    std::map<std::string, Estimate> out;
    for (const auto* list : {&r.parameters, &r.base})
      for (const Estimate& e : *list)
        if (e.estimated) out.emplace(e.name, e);
    return out;
  };
  const auto whole = estimated(fit(log));
  const auto t2 = std::chrono::steady_clock::now();
  std::printf("whole log fitted in %.1f s\n", std::chrono::duration<double>(t2 - t1).count());
  std::map<std::string, wmrid::test::SpreadRow> spread;
  const std::size_t n = log.size() / static_cast<std::size_t>(std::max(1, pieces));
  for (int k = 0; k < pieces && pieces > 1; ++k) {
    try {
      for (const auto& [name, e] : estimated(fit(Rows(log, static_cast<std::size_t>(k) * n, n)))) {
        auto& row = spread[name];
        row.name = name;
        row.truth = wmrid::test::TruthValue(plant, name);
        // The pieces share one calibration: their spread is the fit's, against the fit's sigma.
        const double sd = std::isfinite(e.std_fit) ? e.std_fit : e.std;
        row.values.push_back(e.value);
        row.stds.push_back(sd);
        row.covered += std::abs(e.value - row.truth) <= 1.96 * sd;
        ++row.seeds;
      }
    } catch (const wmrid::id::NotIdentifiable& e) {
      std::printf("piece %d: %s\n", k, e.what());
    }
  }
  std::printf("%-34s %11s %11s %9s %9s %9s %8s %8s | %5s %11s %9s %9s %7s %6s\n", "parameter", "truth", "whole",
              "sigma", "sig_fit", "sig_cal", "z", "z_fit", "pieces", "mean", "spread", "rms sigma", "ratio", "cover");
  for (const auto& [name, e] : whole) {
    const double truth = wmrid::test::TruthValue(plant, name);
    const double sd_fit = std::isfinite(e.std_fit) ? e.std_fit : e.std;
    std::printf("%-34s %11.6g %11.6g %9.3g %9.3g %9.3g %+8.2f %+8.2f |", name.c_str(), truth, e.value, e.std, sd_fit,
                e.std_calibration, (e.value - truth) / e.std, (e.value - truth) / sd_fit);
    const auto it = spread.find(name);
    if (it != spread.end() && it->second.values.size() > 1) {
      const auto& r = it->second;
      std::printf(" %5zu %11.6g %9.3g %9.3g %7.2f %5.0f%%", r.values.size(), r.Mean(), r.Spread(), r.RmsStd(), r.Ratio(),
                  100 * r.Coverage());
    }
    std::printf("\n");
  }
  return 0;
}

// Both methods on the seeds of SeedSpread (the output error from each seed's equation-error
// estimate): per estimated parameter the bias, spread, reported sigma and coverage of each, and how
// often they agree within their combined sigma.
int OutputErrorSpreadMain(int seeds, const wmrid::id::IdentifyConfig& cfg) {
  using wmrid::id::Estimate;
  const wmrid::RobotConfig truth = wmrid::test::Truth(), nominal = wmrid::test::Nominal();
  struct Row {
    double truth = NAN;
    std::vector<double> ee, ee_std, oe, oe_std;
  };
  std::vector<std::string> order;
  std::map<std::string, Row> rows;
  for (int s = 0; s < seeds; ++s) {
    const std::uint64_t seed = 1000 + 10 * static_cast<std::uint64_t>(s);
    auto logs = wmrid::test::JointRuns(truth, nominal, seed);
    logs.back() = wmrid::test::MakeSwingRelease(truth, seed + 4, 0.1 * (1 + 0.05 * std::sin(static_cast<double>(seed))));
    wmrid::id::FitResult ee, oe;
    try {
      ee = wmrid::id::EstimateEquationError(wmrid::id::ConditionRuns(logs, nominal, cfg), nominal, cfg);
      oe = wmrid::id::EstimateOutputError(logs, nominal, cfg, &ee);
    } catch (const wmrid::id::NotIdentifiable& e) {
      std::printf("failed: seed %llu: %s\n", static_cast<unsigned long long>(seed), e.what());
      continue;
    }
    std::set<std::string> seen;
    for (const auto* list : {&oe.parameters, &oe.base})
      for (const Estimate& y : *list) {
        if (!y.estimated || !seen.insert(y.name).second) continue;
        const Estimate* x = nullptr;
        for (const auto* l2 : {&ee.parameters, &ee.base})
          for (const Estimate& e : *l2)
            if (e.name == y.name && e.estimated) x = &e;
        if (!x) continue;
        auto [it, fresh] = rows.try_emplace(y.name);
        if (fresh) {
          order.push_back(y.name);
          it->second.truth = wmrid::test::TruthValue(truth, y.name);
        }
        it->second.ee.push_back(x->value);
        it->second.ee_std.push_back(x->std);
        it->second.oe.push_back(y.value);
        it->second.oe_std.push_back(y.std);
      }
  }
  auto stats = [](const std::vector<double>& v, const std::vector<double>& sd, double t, double* bias, double* spread,
                  double* rms, double* cover) {
    const double n = static_cast<double>(v.size());
    double m = 0, ss = 0, s2 = 0, c = 0;
    for (double x : v) m += x / n;
    for (std::size_t i = 0; i < v.size(); ++i) {
      ss += (v[i] - m) * (v[i] - m);
      s2 += sd[i] * sd[i];
      c += std::abs(v[i] - t) <= 1.96 * sd[i];
    }
    *bias = 100 * (m / t - 1);
    *spread = 100 * std::sqrt(ss / (n - 1)) / std::abs(t);
    *rms = 100 * std::sqrt(s2 / n) / std::abs(t);
    *cover = 100 * c / n;
  };
  std::printf("seed spread over %d seeds (joint runs of tests/identification/runs.hpp), equation error | output error; "
              "%% of the truth\n", seeds);
  std::printf("%-36s %4s | %8s %7s %7s %5s %5s | %8s %7s %7s %5s %5s | %6s\n", "parameter", "n", "bias", "spread", "sigma",
              "ratio", "cov", "bias", "spread", "sigma", "ratio", "cov", "agree");
  for (const auto& name : order) {
    const Row& r = rows[name];
    if (r.oe.size() < 2) continue;
    double b1, s1, q1, c1, b2, s2, q2, c2;
    stats(r.ee, r.ee_std, r.truth, &b1, &s1, &q1, &c1);
    stats(r.oe, r.oe_std, r.truth, &b2, &s2, &q2, &c2);
    int agree = 0;
    for (std::size_t i = 0; i < r.oe.size(); ++i) agree += std::abs(r.ee[i] - r.oe[i]) <= std::hypot(r.ee_std[i], r.oe_std[i]);
    std::printf("%-36s %4zu | %+8.3f %7.3f %7.3f %5.2f %4.0f%% | %+8.3f %7.3f %7.3f %5.2f %4.0f%% | %5.0f%%\n", name.c_str(),
                r.oe.size(), b1, s1, q1, q1 / s1, c1, b2, s2, q2, q2 / s2, c2, 100.0 * agree / static_cast<double>(r.oe.size()));
  }
  return 0;
}

int SeedSpreadMain(int seeds) {
  std::vector<std::string> failures;
  const wmrid::id::IdentifyConfig cfg =
      g_config.empty() ? wmrid::id::DefaultConfig() : wmrid::id::ReadIdentifyConfig(g_config);
  if (g_method == "output-error") return OutputErrorSpreadMain(seeds, cfg);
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
  int seeds = 0, long_rows = 0, pieces = 10;
  double long_period = 0.1;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--seeds") == 0 && i + 1 < argc) seeds = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--calibration") == 0 && i + 1 < argc) g_calibration = argv[++i];
    else if (std::strcmp(argv[i], "--config") == 0 && i + 1 < argc) g_config = argv[++i];
    else if (std::strcmp(argv[i], "--method") == 0 && i + 1 < argc) g_method = argv[++i];
    else if (std::strcmp(argv[i], "--long-spread") == 0 && i + 1 < argc) long_rows = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--pieces") == 0 && i + 1 < argc) pieces = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--long-period") == 0 && i + 1 < argc) long_period = std::atof(argv[++i]);
    else rest.push_back(argv[i]);
  }
  if (seeds > 0) return SeedSpreadMain(seeds);
  if (long_rows > 0) return LongSpreadMain(long_rows, pieces, long_period);
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
