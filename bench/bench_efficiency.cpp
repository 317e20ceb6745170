// Statistical efficiency of the two estimators: their RMSE over seeds of the shipped-run setup
// (the joint runs of tests/identification/runs.hpp on truth.yaml, the swing release from
// 0.1 (1 + 0.05 sin seed) rad as in wmrid_bench_identification's seed spread) against the
// Cramér–Rao bound.
//   ./build/bench/wmrid_bench_efficiency [--seeds 50] [--crlb-seeds 10] [--config C]
//
// The bound is computed from the true model (truth.yaml) along each seed's logged DAC commands,
// conditional on them (the closed loop's inputs are treated as known), with the initial states
// known, for the estimated entries of the identification config (the base combinations and the
// friction and load parameters, as the estimators see them):
//   y = the wheel angles (and the swing angle in loaded runs) at every log row, simulated by the
//       plant of models/plant.hpp (stiction on) from the parameters theta;
//   J = dy/dtheta by central differences (step 1e-4 relative);
//   noise, two models:
//     measurement  encoder quantization only: white, sigma = q / sqrt(12) per channel;
//     + process    and the floor-disturbance torque of truth.yaml (first-order Gauss-Markov per
//                  wheel, held over each period, starting at zero as the plant's does), entering
//                  through G = dy/dd (central differences, one period's torque at a time):
//                  R = sigma_q^2 I + G Sigma_d G^T;
//   Fisher information F = sum over runs of J^T R^-1 J (runs independent), CRLB = F^-1,
//   averaged over the first `crlb-seeds` seeds.
// The bound leaves out what the estimators must also estimate (each run's swing offset; the output
// error's segment initial states), which they pay for in variance; and the read-back noise, which
// the default estimators (current: dac) do not use.
#include <Eigen/Dense>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "spread.hpp"
#include "wmrid/identification/identify.hpp"
#include "wmrid/identification/output_error.hpp"
#include "wmrid/identification/parameters.hpp"
#include "wmrid/models/actuator.hpp"
#include "wmrid/models/plant.hpp"
#include "wmrid/models/sensors.hpp"

namespace {

using wmrid::RobotConfig;
using wmrid::RunLog;

// The plant under the log's DAC commands from the run's true initial state, with an explicit
// disturbance torque per wheel and period; outputs the true (unquantized) angles at every row,
// stacked channel by channel: wheel left, wheel right, then the swing where `swing`.
Eigen::VectorXd Simulate(const RunLog& log, const RobotConfig& cfg, double swing0_rad, bool swing,
                         const std::vector<double>& dl, const std::vector<double>& dr) {
  const auto n = static_cast<Eigen::Index>(log.size());
  const double T = cfg.control.period_s;
  wmrid::PlantOptions options;
  options.disturbance = false;
  wmrid::Plant plant(cfg, log.seed, options);
  wmrid::PlantState initial;
  initial.stuck = true;
  initial.swing_rad = swing ? swing0_rad : 0.0;
  plant.Reset(initial);
  Eigen::VectorXd y((swing ? 3 : 2) * n);
  const auto& p = cfg.physical;
  for (Eigen::Index k = 0; k < n; ++k) {
    const wmrid::PlantState& x = plant.state();
    y[k] = x.theta_left_rad;
    y[n + k] = x.theta_right_rad;
    if (swing) y[2 * n + k] = x.swing_rad;
    if (k + 1 == n) break;
    const auto i = static_cast<std::size_t>(k);
    const double vl = wmrid::QuantizeDac(log.dac_left_V[i], cfg.sensors.dac_bits, cfg.sensors.dac_range_V);
    const double vr = wmrid::QuantizeDac(log.dac_right_V[i], cfg.sensors.dac_bits, cfg.sensors.dac_range_V);
    plant.Advance(wmrid::DriveInput<double>{wmrid::AmplifierCurrent(p.left, vl), wmrid::AmplifierCurrent(p.right, vr),
                                            dl[i], dr[i]},
                  T);
  }
  return y;
}

struct Bound {
  Eigen::MatrixXd measurement, process;  // Fisher information of both noise models
};

// Fisher information of one run (see the file comment).
Bound RunInformation(const RunLog& log, const RobotConfig& truth, const wmrid::id::ParamTable& table,
                     double swing0_rad) {
  const bool swing = log.load_present && log.has_swing();
  const std::size_t n = log.size();
  const std::vector<double> zero(n, 0.0);
  const int np = table.num_estimated();
  const std::vector<double> x0 = table.InitialValues();
  auto config_at = [&](const std::vector<double>& x) {
    RobotConfig c = truth;
    c.physical = table.Make(x.data(), log.load_present);
    return c;
  };
  const RobotConfig at_truth = config_at(x0);
  const Eigen::VectorXd y0 = Simulate(log, at_truth, swing0_rad, swing, zero, zero);
  const auto m = y0.size();
  Eigen::MatrixXd J(m, np);
  for (int j = 0; j < np; ++j) {
    const double h = 1e-4 * std::max(std::abs(x0[static_cast<std::size_t>(j)]), 1e-3);
    std::vector<double> up = x0, down = x0;
    up[static_cast<std::size_t>(j)] += h;
    down[static_cast<std::size_t>(j)] -= h;
    J.col(j) = (Simulate(log, config_at(up), swing0_rad, swing, zero, zero) -
                Simulate(log, config_at(down), swing0_rad, swing, zero, zero)) / (2 * h);
  }
  const auto& s = truth.sensors;
  const double qw = 1.0 / wmrid::CountsPerRad(s.wheel_encoder_lines, truth.physical.left.gear_ratio);
  const double qs = 1.0 / wmrid::CountsPerRad(s.swing_encoder_lines, s.swing_gear_ratio);
  Eigen::VectorXd var(m);
  const auto nn = static_cast<Eigen::Index>(n);
  var.head(2 * nn).setConstant(qw * qw / 12);
  if (swing) var.tail(nn).setConstant(qs * qs / 12);
  Bound b;
  b.measurement = J.transpose() * var.cwiseInverse().asDiagonal() * J;

  // Disturbance: G = dy/dd per side and period, Sigma_d of the Gauss-Markov torque from zero.
  const double sd = truth.disturbance.torque_std_Nm;
  Eigen::MatrixXd R = var.asDiagonal();
  if (sd > 0) {
    const double phi = std::exp(-truth.control.period_s / truth.disturbance.correlation_time_s);
    const double eps = 0.01 * sd;
    const auto periods = nn - 1;
    Eigen::MatrixXd Sigma(periods, periods);
    for (Eigen::Index a = 0; a < periods; ++a)
      for (Eigen::Index c = 0; c < periods; ++c)
        Sigma(a, c) = sd * sd * std::pow(phi, static_cast<double>(std::abs(a - c))) *
                      (1 - std::pow(phi, 2.0 * static_cast<double>(std::min(a, c) + 1)));
    for (int side = 0; side < 2; ++side) {
      Eigen::MatrixXd G(m, periods);
      for (Eigen::Index k = 0; k < periods; ++k) {
        std::vector<double> u = zero, d = zero;
        u[static_cast<std::size_t>(k)] = eps;
        d[static_cast<std::size_t>(k)] = -eps;
        const Eigen::VectorXd yu = side == 0 ? Simulate(log, at_truth, swing0_rad, swing, u, zero)
                                             : Simulate(log, at_truth, swing0_rad, swing, zero, u);
        const Eigen::VectorXd yd = side == 0 ? Simulate(log, at_truth, swing0_rad, swing, d, zero)
                                             : Simulate(log, at_truth, swing0_rad, swing, zero, d);
        G.col(k) = (yu - yd) / (2 * eps);
      }
      R += G * Sigma * G.transpose();
    }
  }
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(R);
  b.process = J.transpose() * ldlt.solve(J);
  return b;
}

int Main(int seeds, int crlb_seeds, const std::string& config_path) {
  using wmrid::id::Estimate;
  const wmrid::id::IdentifyConfig cfg =
      config_path.empty() ? wmrid::id::DefaultConfig() : wmrid::id::ReadIdentifyConfig(config_path);
  const RobotConfig truth = wmrid::test::Truth(), nominal = wmrid::test::Nominal();
  wmrid::RobotParams<double> truth_loaded = truth.physical;
  truth_loaded.load.present = true;
  const wmrid::id::ParamTable table(truth_loaded, cfg.parameters, cfg.distribution);
  std::vector<std::string> names;
  for (int e : table.estimated()) names.push_back(table.entries()[static_cast<std::size_t>(e)].name);
  const auto np = static_cast<Eigen::Index>(names.size());

  Eigen::MatrixXd crlb_measurement = Eigen::MatrixXd::Zero(np, np), crlb_process = crlb_measurement;
  std::map<std::string, std::vector<double>> ee, oe;
  int bounds = 0, failed = 0;
  for (int s = 0; s < seeds; ++s) {
    const std::uint64_t seed = 1000 + 10 * static_cast<std::uint64_t>(s);
    // The swing release starts from a slightly different angle per seed: from one angle its encoder
    // quantization would be the same pattern in every seed (the robot stands, so no disturbance),
    // a deterministic error that no spread over seeds would show.
    const double swing0_rad = 0.1 * (1 + 0.05 * std::sin(static_cast<double>(seed)));
    std::vector<RunLog> logs = wmrid::test::JointRuns(truth, nominal, seed);
    logs.back() = wmrid::test::MakeSwingRelease(truth, seed + 4, swing0_rad);
    if (s < crlb_seeds) {
      Eigen::MatrixXd Fm = Eigen::MatrixXd::Zero(np, np), Fp = Fm;
      for (const RunLog& log : logs) {
        const Bound b = RunInformation(log, truth, table, log.trajectory == "swing-release" ? swing0_rad : 0.0);
        Fm += b.measurement;
        Fp += b.process;
      }
      crlb_measurement += Fm.inverse();
      crlb_process += Fp.inverse();
      ++bounds;
    }
    try {
      const wmrid::id::FitResult e = wmrid::id::EstimateEquationError(wmrid::id::ConditionRuns(logs, nominal, cfg), nominal, cfg);
      const wmrid::id::FitResult o = wmrid::id::EstimateOutputError(logs, nominal, cfg, &e);
      auto collect = [](const wmrid::id::FitResult& r, std::map<std::string, std::vector<double>>* into) {
        std::set<std::string> seen;
        for (const auto* list : {&r.parameters, &r.base})
          for (const Estimate& x : *list)
            if (x.estimated && seen.insert(x.name).second) (*into)[x.name].push_back(x.value);
      };
      collect(e, &ee);
      collect(o, &oe);
    } catch (const std::exception& ex) {
      std::printf("failed: seed %llu: %s\n", static_cast<unsigned long long>(seed), ex.what());
      ++failed;
    }
    std::fprintf(stderr, "seed %d/%d\n", s + 1, seeds);
  }
  crlb_measurement /= bounds;
  crlb_process /= bounds;
  std::printf("efficiency over %d seeds (%d failed; joint runs of tests/identification/runs.hpp on truth.yaml), "
              "CRLB averaged over %d seeds; %% of the truth\n",
              seeds, failed, bounds);
  std::printf("%-36s %10s | %9s %9s | %9s %6s | %9s %6s\n", "parameter", "truth", "sqrtCRLB m", "sqrtCRLB p",
              "EE rmse", "/p", "OE rmse", "/p");
  for (Eigen::Index j = 0; j < np; ++j) {
    const std::string& name = names[static_cast<std::size_t>(j)];
    const double t = wmrid::test::TruthValue(truth, name);
    auto rmse = [&](const std::vector<double>& v) {
      double s2 = 0;
      for (double x : v) s2 += (x - t) * (x - t);
      return v.empty() ? NAN : std::sqrt(s2 / static_cast<double>(v.size()));
    };
    const double bm = std::sqrt(crlb_measurement(j, j)), bp = std::sqrt(crlb_process(j, j));
    const double re = rmse(ee[name]), ro = rmse(oe[name]);
    const double pct = 100 / std::abs(t);
    std::printf("%-36s %10.4g | %9.4f %9.4f | %9.4f %6.2f | %9.4f %6.2f\n", name.c_str(), t, bm * pct, bp * pct,
                re * pct, re / bp, ro * pct, ro / bp);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 50, crlb_seeds = 10;
  std::string config;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--seeds") == 0 && i + 1 < argc) seeds = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--crlb-seeds") == 0 && i + 1 < argc) crlb_seeds = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--config") == 0 && i + 1 < argc) config = argv[++i];
    else {
      std::fprintf(stderr, "usage: %s [--seeds N] [--crlb-seeds K] [--config identify.yaml]\n", argv[0]);
      return 2;
    }
  }
  if (seeds < 2 || crlb_seeds < 1 || crlb_seeds > seeds) {
    std::fprintf(stderr, "--seeds must be >= 2 and --crlb-seeds between 1 and --seeds\n");
    return 2;
  }
  return Main(seeds, crlb_seeds, config);
}
