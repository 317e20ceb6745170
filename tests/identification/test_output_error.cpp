// Output-error identification with multiple shooting (identification/output_error.hpp) and the
// fixed-step integrator it simulates with (models/integrators.hpp).
#include <gtest/gtest.h>

#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>

#include <Eigen/Cholesky>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>

#include "runs.hpp"
#include "spread.hpp"
#include "wmrid/identification/identify.hpp"
#include "wmrid/identification/output_error.hpp"
#include "wmrid/models/integrators.hpp"
#include "wmrid/models/plant.hpp"

namespace wmrid::id {
namespace {

// RK4 with 4 substeps per 0.1 s period against the adaptive RK45 plant (tolerances 1e-12), both
// without stiction and disturbance, over a second of motion under changing held currents.
void CheckIntegratorAgainstPlant(bool load) {
  RobotConfig cfg = test::Truth();
  cfg.physical.load.present = load;
  PlantOptions po;
  po.stiction = false;
  po.disturbance = false;
  po.abs_tol = po.rel_tol = 1e-12;
  Plant plant(cfg, 1, po);
  PlantState s0;
  s0.u1_mps = 0.6;
  s0.u6_radps = 0.4;
  s0.swing_rad = load ? 0.08 : 0.0;
  s0.u7_radps = load ? -0.2 : 0.0;
  s0.theta_left_rad = 1.0;
  s0.theta_right_rad = -2.0;
  s0.stuck = false;
  plant.Reset(s0);
  VehicleState<double> x;
  x << s0.theta_left_rad, s0.theta_right_rad, s0.swing_rad, s0.u1_mps, s0.u6_radps, s0.u7_radps;
  const double T = cfg.control.period_s;
  double worst = 0;
  for (int k = 0; k < 10; ++k) {
    const DriveInput<double> in{4.0 + 3.0 * std::sin(0.7 * k), 2.0 - 4.0 * std::cos(0.9 * k)};
    plant.Advance(in, T);
    x = IntegrateHeld(cfg.physical, x, in, T, 4);
    const PlantState& ps = plant.state();
    worst = std::max({worst, std::abs(x[kThetaLeft] - ps.theta_left_rad), std::abs(x[kThetaRight] - ps.theta_right_rad),
                      std::abs(x[kSwing] - ps.swing_rad)});
  }
  ASSERT_GT(plant.state().u1_mps, 0.05);  // still moving: the comparison is on a moving segment
  std::printf("  RK4 (4 substeps) vs adaptive plant, load %d: worst angle error over 1 s %.3g rad\n", load, worst);
  EXPECT_LT(worst, 1e-6);
}

TEST(Integrators, Rk4AgreesWithAdaptivePlantWithoutLoad) { CheckIntegratorAgainstPlant(false); }
TEST(Integrators, Rk4AgreesWithAdaptivePlantWithLoad) { CheckIntegratorAgainstPlant(true); }

struct Fixture {
  RobotConfig truth = test::Truth(), nominal = test::Nominal();
  std::vector<RunLog> logs = test::JointRuns(truth, nominal, 100);
  // The same presets and seeds without the floor disturbance (quantization and read-back noise stay).
  std::vector<RunLog> calm = Calm();
  std::vector<RunLog> Calm() const {
    PlantOptions po;
    po.disturbance = false;
    return {test::MakePresetRun("SL_1", truth, nominal, 100, 2.0, po), test::MakePresetRun("SL_2", truth, nominal, 101, 2.0, po),
            test::MakePresetRun("LC_1", truth, nominal, 102, 2.0, po), test::MakePresetRun("LC_2", truth, nominal, 103, 2.0, po),
            test::MakeSwingRelease(truth, 104)};
  }
};
const Fixture& Runs() {
  static const Fixture f;
  return f;
}

TEST(OutputError, SegmentsSkipStandingStill) {
  const auto& f = Runs();
  const IdentifyConfig cfg = DefaultConfig();
  const auto segs = MakeSegments(f.logs, f.nominal, cfg);
  int held = 0, moving = 0;
  for (const auto& s : segs) {
    (s.held ? held : moving) += 1;
    EXPECT_GE(s.periods, 3);
    EXPECT_LE(s.periods, 2 * cfg.output_error.segment_samples);
    const auto& log = f.logs[static_cast<std::size_t>(s.run)];
    if (s.held) {
      EXPECT_TRUE(log.load_present);
    }
    if (!s.held) {  // both wheels turn in every period of a moving segment
      for (int k = s.first_row; k < s.first_row + s.periods; ++k) {
        const auto u = static_cast<std::size_t>(k);
        EXPECT_NE(log.wheel_left_rad[u + 1], log.wheel_left_rad[u]);
        EXPECT_NE(log.wheel_right_rad[u + 1], log.wheel_right_rad[u]);
      }
    }
  }
  EXPECT_GT(moving, 0);
  EXPECT_GT(held, 0);  // the swing release
  EXPECT_THROW(EstimateOutputError({test::MakeStill(f.truth, 7)}, f.nominal, cfg), NotIdentifiable);
}

// The first moving segment with a successor on a run with the load (every term of the model).
const ShootingSegment* MovingLoadSegmentWithSuccessor(const std::vector<ShootingSegment>& segs,
                                                      const std::vector<RunLog>& logs) {
  for (const auto& s : segs)
    if (!s.held && s.has_next && logs[static_cast<std::size_t>(s.run)].load_present) return &s;
  return nullptr;
}

// A segment the model cannot simulate (here: a non-finite effective mass) is a failed evaluation,
// with and without Jacobians, so that Ceres rejects the step quietly instead of dumping the
// residual block; the estimator counts these per run (warning non_finite_evaluations).
TEST(OutputError, ANonFiniteSegmentIsAFailedEvaluation) {
  const auto& f = Runs();
  const IdentifyConfig cfg = DefaultConfig();
  const ParamTable table(f.nominal.physical, cfg.parameters, cfg.distribution);
  const auto segs = MakeSegments(f.logs, f.nominal, cfg);
  const ShootingSegment* seg = MovingLoadSegmentWithSuccessor(segs, f.logs);
  ASSERT_NE(seg, nullptr);
  const ShootingRun run = MakeShootingRun(f.logs[static_cast<std::size_t>(seg->run)], f.nominal, cfg);
  std::vector<double> x = table.InitialValues();
  const auto s0 = InitialSegmentState(run, *seg, table.Make<double>(x.data(), true));
  std::vector<double> a(s0.data(), s0.data() + 6), b = a;
  std::unique_ptr<ceres::CostFunction> cost(MakeOutputErrorCost(&table, &run, seg, &cfg.output_error));
  const double* blocks[3] = {x.data(), a.data(), b.data()};
  std::vector<double> r(static_cast<std::size_t>(cost->num_residuals()));
  ASSERT_TRUE(cost->Evaluate(blocks, r.data(), nullptr));
  x[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(cost->Evaluate(blocks, r.data(), nullptr));
  std::vector<double> j0(r.size() * x.size()), j1(r.size() * 6), j2(r.size() * 6);
  double* jac[3] = {j0.data(), j1.data(), j2.data()};
  EXPECT_FALSE(cost->Evaluate(blocks, r.data(), jac));
}

// The cost's Jacobians (forward-mode Jets over the parameters and the initial state, the next
// state's analytic) against central differences of the double evaluation (h = 1e-7 max(|v|, 1e-2)),
// for a moving segment with a successor on a run with the load (every term of the model), with the
// measurement-noise weights and with the process-noise whitening.
void CheckSegmentJacobians(bool process) {
  const auto& f = Runs();
  const IdentifyConfig cfg = DefaultConfig();
  const ParamTable table(f.nominal.physical, cfg.parameters, cfg.distribution);
  const auto segs = MakeSegments(f.logs, f.nominal, cfg);
  const ShootingSegment* seg = MovingLoadSegmentWithSuccessor(segs, f.logs);
  ASSERT_NE(seg, nullptr);
  const ShootingRun run = MakeShootingRun(f.logs[static_cast<std::size_t>(seg->run)], f.nominal, cfg);
  std::vector<double> x = table.InitialValues();
  const RobotParams<double> p = table.Make<double>(x.data(), true);
  const auto s0 = InitialSegmentState(run, *seg, p);
  ShootingSegment next = *seg;
  next.first_row += seg->periods;
  const auto s1 = InitialSegmentState(run, next, p);
  std::vector<double> a(s0.data(), s0.data() + 6), b(s1.data(), s1.data() + 6);
  Eigen::MatrixXd whitening;
  if (process) {
    const Eigen::MatrixXd C = SegmentResidualCovariance(table, x.data(), run, *seg, a.data(), cfg.output_error, 0.03, 0.05);
    whitening = Eigen::MatrixXd(C.llt().matrixL()).triangularView<Eigen::Lower>().solve(
        Eigen::MatrixXd::Identity(C.rows(), C.cols()));
  }
  std::unique_ptr<ceres::CostFunction> cost(
      MakeOutputErrorCost(&table, &run, seg, &cfg.output_error, process ? &whitening : nullptr));
  std::vector<double>* vals[3] = {&x, &a, &b};
  const double* blocks[3] = {x.data(), a.data(), b.data()};
  const int m = cost->num_residuals();
  std::vector<double> r0(static_cast<std::size_t>(m)), rp(r0), rm(r0);
  std::vector<std::vector<double>> J(3);
  double* jac[3];
  for (int i = 0; i < 3; ++i) {
    J[static_cast<std::size_t>(i)].resize(static_cast<std::size_t>(m) * vals[i]->size());
    jac[i] = J[static_cast<std::size_t>(i)].data();
  }
  ASSERT_TRUE(cost->Evaluate(blocks, r0.data(), jac));
  double worst = 0;
  for (int i = 0; i < 3; ++i) {
    const int nb = static_cast<int>(vals[i]->size());
    for (int j = 0; j < nb; ++j) {
      double& v = (*vals[i])[static_cast<std::size_t>(j)];
      const double v0 = v, h = 1e-7 * std::max(std::abs(v0), 1e-2);
      v = v0 + h;
      ASSERT_TRUE(cost->Evaluate(blocks, rp.data(), nullptr));
      v = v0 - h;
      ASSERT_TRUE(cost->Evaluate(blocks, rm.data(), nullptr));
      v = v0;
      // Tolerance: 1e-5 of the column's largest entry plus the rounding of the differences.
      double scale = 0, rmax = 0;
      for (int k = 0; k < m; ++k) {
        scale = std::max(scale, std::abs(jac[i][k * nb + j]));
        rmax = std::max(rmax, std::abs(r0[static_cast<std::size_t>(k)]));
      }
      const double tol = 1e-5 * scale + 100 * std::numeric_limits<double>::epsilon() * rmax / h;
      for (int k = 0; k < m; ++k) {
        const double nd = (rp[static_cast<std::size_t>(k)] - rm[static_cast<std::size_t>(k)]) / (2 * h);
        const double err = std::abs(nd - jac[i][k * nb + j]);
        worst = std::max(worst, err / tol);
        EXPECT_LT(err, tol) << "block " << i << " column " << j << " residual " << k;
      }
    }
  }
  std::printf("  %s weights: worst Jacobian error / tolerance %.3g\n", process ? "process-noise" : "measurement", worst);
  // ceres::GradientChecker (Ridders' extrapolation from a 1e-4 relative step, as in
  // tests/models/test_dynamics.cpp). Over ten simulated periods its rounding floor is about 1e-11
  // absolute, which the smallest entries (1e-8 .. 1e-5, the pivot-damping column) see as relative
  // errors up to 3e-5 (measured), so the precision is 1e-4 here.
  ceres::NumericDiffOptions nd;
  nd.ridders_relative_initial_step_size = 1e-4;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(cost.get(), no_manifolds, nd);
  ceres::GradientChecker::ProbeResults probe;
  EXPECT_TRUE(checker.Probe(blocks, 1e-4, &probe)) << probe.error_log;
  std::printf("  GradientChecker: max relative error %.3g\n", probe.maximum_relative_error);
}

TEST(OutputError, JacobiansMatchCentralDifferencesMeasurementWeights) { CheckSegmentJacobians(false); }
TEST(OutputError, JacobiansMatchCentralDifferencesProcessWeights) { CheckSegmentJacobians(true); }

// The disturbance's share of a segment's residual covariance, sigma_d^2 G Q0 G' from the model's
// linearisation, against a Monte Carlo of the segment itself: the same initial state and held
// currents, floor torques drawn per period as the plant draws them (Gauss-Markov, held over the
// period), 2000 draws. The covariance is in the residual layout: measured angles per row, then the
// defects (angles, wheel rates (u1 -+ b u6)/r, swing rate) at the segment's end.
TEST(OutputError, SegmentCovarianceMatchesMonteCarlo) {
  const auto& f = Runs();
  const IdentifyConfig cfg = DefaultConfig();
  const ParamTable table(f.nominal.physical, cfg.parameters, cfg.distribution);
  const auto segs = MakeSegments(f.logs, f.nominal, cfg);
  const ShootingSegment* seg = MovingLoadSegmentWithSuccessor(segs, f.logs);
  ASSERT_NE(seg, nullptr);
  const ShootingRun run = MakeShootingRun(f.logs[static_cast<std::size_t>(seg->run)], f.nominal, cfg);
  const std::vector<double> x = table.InitialValues();
  const RobotParams<double> p = table.Make<double>(x.data(), true);
  const auto s0 = InitialSegmentState(run, *seg, p);
  const double sigma = 0.03, tau = 0.05, T = run.period_s, phi = std::exp(-T / tau);
  const Eigen::MatrixXd C = SegmentResidualCovariance(table, x.data(), run, *seg, s0.data(), cfg.output_error, sigma, tau);
  const Eigen::MatrixXd C0 = SegmentResidualCovariance(table, x.data(), run, *seg, s0.data(), cfg.output_error, 0.0, tau);
  const Eigen::MatrixXd model = C - C0;
  const int m = static_cast<int>(C.rows()), P = seg->periods;
  ASSERT_EQ(m, 3 * P + 6);  // a load run with swing: three channels, and the defects
  auto simulate = [&](const std::vector<double>& dl, const std::vector<double>& dr) {
    Eigen::VectorXd v(m);
    VehicleState<double> s = s0;
    const double r = p.geometry.wheel_radius_m, b = p.geometry.half_track_m;
    for (int i = 0; i < P; ++i) {
      v.segment(3 * i, 3) << s[kThetaLeft], s[kThetaRight], s[kSwing];
      const auto k = static_cast<std::size_t>(seg->first_row + i);
      const DriveInput<double> in{run.current_left_A[k], run.current_right_A[k], dl[static_cast<std::size_t>(i)], dr[static_cast<std::size_t>(i)]};
      s = IntegrateHeld(p, s, in, T, cfg.output_error.substeps);
    }
    v.tail(6) << s[kThetaLeft], s[kThetaRight], s[kSwing], (s[kU1] - b * s[kU6]) / r, (s[kU1] + b * s[kU6]) / r, s[kU7];
    return v;
  };
  const std::vector<double> zero(static_cast<std::size_t>(P), 0.0);
  const Eigen::VectorXd mean0 = simulate(zero, zero);
  std::mt19937_64 rng(42);
  std::normal_distribution<double> normal;
  const int draws = 2000;
  Eigen::MatrixXd emp = Eigen::MatrixXd::Zero(m, m);
  for (int n = 0; n < draws; ++n) {
    std::vector<double> dl(zero), dr(zero);
    double l = sigma * normal(rng), rr = sigma * normal(rng);  // stationary start
    for (int i = 0; i < P; ++i) {
      if (i > 0) {
        l = phi * l + sigma * std::sqrt(1 - phi * phi) * normal(rng);
        rr = phi * rr + sigma * std::sqrt(1 - phi * phi) * normal(rng);
      }
      dl[static_cast<std::size_t>(i)] = l;
      dr[static_cast<std::size_t>(i)] = rr;
    }
    const Eigen::VectorXd d = simulate(dl, dr) - mean0;
    emp += d * d.transpose() / draws;
  }
  // Monte Carlo error of a covariance from 2000 draws: about sqrt(2 / 2000) = 3 % of its entries.
  const double rel = (emp - model).norm() / model.norm();
  std::printf("  segment of %d periods: |C_mc - C_model| / |C_model| = %.3g; end-rate std model %.3g, MC %.3g rad/s\n", P,
              rel, std::sqrt(model(m - 3, m - 3)), std::sqrt(emp(m - 3, m - 3)));
  EXPECT_LT(rel, 0.08);
  for (int i = 0; i < m; ++i) {
    if (model(i, i) > 1e-3 * model.diagonal().maxCoeff()) {
      EXPECT_NEAR(emp(i, i) / model(i, i), 1.0, 0.15) << "row " << i;
    }
  }
}

const Estimate& Find(const FitResult& r, const std::string& name) {
  for (const auto* list : {&r.parameters, &r.base})
    for (const auto& e : *list)
      if (e.name == name) return e;
  throw std::runtime_error("no estimate " + name);
}

double TruthOf(const RobotConfig& truth, const std::string& name) { return test::TruthValue(truth, name); }

struct BothMethods {
  FitResult ee, oe, oe_dense;
};

// Equation error, then the output error from its estimate, SPARSE_SCHUR (the default) and, with
// `dense`, DENSE_QR on the same problem; prints the solver comparison and both estimates against
// the truth.
BothMethods FitBoth(const std::vector<RunLog>& logs, const RobotConfig& nominal, const RobotConfig& truth, bool dense) {
  const IdentifyConfig cfg = DefaultConfig();
  BothMethods b;
  b.ee = EstimateEquationError(ConditionRuns(logs, nominal, cfg), nominal, cfg);
  b.oe = EstimateOutputError(logs, nominal, cfg, &b.ee);
  std::vector<const FitResult*> solved = {&b.oe};
  if (dense) {
    IdentifyConfig d = cfg;
    d.output_error.linear_solver = ceres::DENSE_QR;
    b.oe_dense = EstimateOutputError(logs, nominal, d, &b.ee);
    solved.push_back(&b.oe_dense);
  }
  for (const auto* r : solved)
    std::printf("  %-14s %3d iterations, cost %.6g -> %.6g, %d residuals, %d parameters, solve %.3f s (%s)\n",
                r->solver.linear_solver.c_str(), r->solver.iterations, r->solver.initial_cost, r->solver.final_cost,
                r->solver.residuals, r->solver.parameters, r->solver.time_s, r->solver.termination.c_str());
  for (const auto& w : b.oe.warnings) std::printf("  OE warning: %s\n", w.c_str());
  std::printf("  %-36s %-26s %-26s %s\n", "name", "equation-error", "output-error", "truth");
  for (const auto* list : {&b.oe.parameters, &b.oe.base})
    for (const auto& e : *list) {
      if (!e.estimated && e.std == 0) continue;
      const Estimate& q = Find(b.ee, e.name);
      std::printf("  %-36s %12.6g +- %-10.3g %12.6g +- %-10.3g %12.6g  (EE %+.2f %%, OE %+.2f %%, EE-OE %+.2f sigma)\n",
                  e.name.c_str(), q.value, q.std, e.value, e.std, TruthOf(truth, e.name),
                  100 * (q.value / TruthOf(truth, e.name) - 1), 100 * (e.value / TruthOf(truth, e.name) - 1),
                  (q.value - e.value) / std::hypot(q.std, e.std));
    }
  return b;
}

// One fit of each set per test binary, shared by the tests below.
const BothMethods& JointFit() {
  static const BothMethods b = FitBoth(Runs().logs, Runs().nominal, Runs().truth, true);
  return b;
}
const BothMethods& CalmFit() {
  static const BothMethods b = FitBoth(Runs().calm, Runs().nominal, Runs().truth, false);
  return b;
}

double Rel(const FitResult& r, const RobotConfig& truth, const std::string& n) {
  return Find(r, n).value / TruthOf(truth, n) - 1;
}

// The estimated floor-torque std, the last value of the sequence in the output-error warning.
double EstimatedDisturbanceStd(const FitResult& r) {
  const std::string& w = r.warnings.back();
  const auto at = w.rfind("-> ");
  return at == std::string::npos ? NAN : std::atof(w.c_str() + at + 3);
}

// The test's joint runs (the shipped presets under the test controller, seed 100, truth plant with
// floor disturbance), the estimates within their tolerances of the truth, and agreement of the methods within their combined sigma.
// Measured (K = 10, 1 RK4 step per period, the disturbance std estimated 0.01 -> 0.0335 -> 0.0297 N m
// against the truth's 0.03): effective mass OE +0.06 % (EE +0.05 %), yaw inertia -0.60 % +- 2.6 %
// (EE +1.80 % +- 2.3 %, +0.69 combined sigma), C_f +0.89 % (EE +1.10 %), load mass -1.81 %
// (EE -1.63 %), pendulum frequency +0.001 % +- 0.002 % (EE figures: equation_error.cpp of this
// build). With measurement-noise weights only (the former method, noise: measurement) the yaw
// inertia came out +6.9 %.
TEST(OutputError, JointFitWithinToleranceAndAgreesWithEquationError) {
  const auto& f = Runs();
  const BothMethods& b = JointFit();
  ASSERT_TRUE(b.oe.solver.usable);
  EXPECT_EQ(b.oe.method, Method::kOutputError);
  EXPECT_LT(std::abs(Rel(b.oe, f.truth, "base.effective_mass_kg")), 0.01);
  EXPECT_LT(std::abs(Rel(b.oe, f.truth, "base.effective_yaw_inertia_kgm2")), 0.03);
  EXPECT_LT(std::abs(Rel(b.oe, f.truth, "tire.rolling_coefficient")), 0.05);
  EXPECT_LT(std::abs(Rel(b.oe, f.truth, "load.mass_kg")), 0.10);
  EXPECT_LT(std::abs(Rel(b.oe, f.truth, kPendulumFrequencyName)), 0.01);
  for (const char* n : {"base.effective_mass_kg", "base.effective_yaw_inertia_kgm2", "tire.rolling_coefficient",
                        "tire.speed_coefficient_s_per_m", "load.mass_kg", "load.pivot_damping_Nms"}) {
    const Estimate &x = Find(b.ee, n), &y = Find(b.oe, n);
    EXPECT_LT(std::abs(x.value - y.value), std::hypot(x.std, y.std)) << n << ": the methods disagree";
  }
  // The disturbance level comes from the data (nominal.yaml says 0), near the truth's.
  EXPECT_NEAR(EstimatedDisturbanceStd(b.oe), f.truth.disturbance.torque_std_Nm, 0.2 * f.truth.disturbance.torque_std_Nm);
  // The two linear solvers solve the same problem.
  EXPECT_NEAR(b.oe_dense.solver.final_cost, b.oe.solver.final_cost, 1e-6 * b.oe.solver.final_cost);
  // Residual bookkeeping for the report: every run with a segment has innovations.
  ASSERT_EQ(b.oe.residuals.size(), f.logs.size());
  ASSERT_EQ(b.oe.whitened[kFitWheelLeft].size(), f.logs.size());
}

// The load's swing parameters. The output error resolves the pendulum with the exact model (seed
// spread over 29 seeds: bias 0.000 %, spread 0.001 %). The equation error's least squares sat
// -0.04 % low on the pendulum frequency (seed spread 0.005 %: a bias of its swing residual, from the
// Numerov stencil's truncation and the swing encoder's quantization, identify.hpp). With the delta^4
// term and the simulated-swing instruments, measured here: pendulum frequency EE -0.016 % +- 0.026 %,
// OE +0.001 % (-0.66 combined sigma); first moment likewise; pivot damping EE +1.47 %, OE +0.23 %
// (+0.34 sigma). Over 50 seeds the methods agree on the first moment and pendulum frequency in 98 %
// (0 % before).
TEST(OutputError, LoadSwingAgreementWithEquationError) {
  const BothMethods& b = JointFit();
  for (const char* n : {kPendulumFrequencyName, "base.load_first_moment_kgm"}) {
    const Estimate &x = Find(b.ee, n), &y = Find(b.oe, n);
    EXPECT_LT(std::abs(x.value - y.value), std::hypot(x.std, y.std)) << n << ": the methods disagree";
  }
}

// Seed 1040 of the seed spread (bench/bench_identification.cpp): the output error's load mass went
// below the physical bound F^2 / J (J held), the parameter file left the schema at
// load.inertia_kgm2[0] and the fit failed (exit 3 for the user). It now sits on the bound and says so.
TEST(OutputError, LoadMassStopsAtItsPhysicalBound) {
  const RobotConfig truth = test::Truth(), nominal = test::Nominal();
  const std::uint64_t seed = 1040;
  auto logs = test::JointRuns(truth, nominal, seed);
  logs.back() = test::MakeSwingRelease(truth, seed + 4, 0.1 * (1 + 0.05 * std::sin(static_cast<double>(seed))));
  const IdentifyConfig cfg = DefaultConfig();
  const FitResult ee = EstimateEquationError(ConditionRuns(logs, nominal, cfg), nominal, cfg);
  FitResult oe;
  ASSERT_NO_THROW(oe = EstimateOutputError(logs, nominal, cfg, &ee));
  std::string why;
  EXPECT_TRUE(oe.identified.physical.IsValid(&why)) << why;
  bool said = false;
  for (const auto& w : oe.warnings) said = said || w.find("physical bound") != std::string::npos;
  EXPECT_TRUE(said);
  EXPECT_LT(std::abs(Rel(oe, truth, "load.mass_kg")), 0.10);
}

// A swing encoder whose zero is off by 0.05 rad (8.5 counts, added to the logged swing): the
// output error takes the equation error's per-run swing offsets as known, so its estimates are
// those of the unshifted logs.
TEST(OutputError, HoldsTheEquationErrorsSwingOffsets) {
  const RobotConfig truth = test::Truth(), nominal = test::Nominal();
  const auto logs = test::JointRuns(truth, nominal, 21);
  auto shifted = logs;
  for (RunLog& l : shifted)
    if (l.has_swing())
      for (double& z : l.swing_rad) z += 0.05;
  const IdentifyConfig cfg = DefaultConfig();
  const FitResult ee = EstimateEquationError(ConditionRuns(logs, nominal, cfg), nominal, cfg);
  const FitResult ee_s = EstimateEquationError(ConditionRuns(shifted, nominal, cfg), nominal, cfg);
  const FitResult oe = EstimateOutputError(logs, nominal, cfg, &ee);
  const FitResult oe_s = EstimateOutputError(shifted, nominal, cfg, &ee_s);
  int checked = 0;
  for (const auto& e : oe.parameters) {
    if (!e.estimated) continue;
    ++checked;
    EXPECT_NEAR(Find(oe_s, e.name).value, e.value, 1e-3 * e.std) << e.name;
  }
  EXPECT_EQ(checked, 7);
}

// Without the floor disturbance the output error is the exact model of the data: every
// identifiable parameter well within the tolerances, the estimated disturbance near zero (measured
// 0.00046 N m), and the methods agree.
TEST(OutputError, CalmRunsRecoverTheTruth) {
  const auto& f = Runs();
  const BothMethods& b = CalmFit();
  ASSERT_TRUE(b.oe.solver.usable);
  EXPECT_LT(std::abs(Rel(b.oe, f.truth, "base.effective_mass_kg")), 0.01);
  EXPECT_LT(std::abs(Rel(b.oe, f.truth, "base.effective_yaw_inertia_kgm2")), 0.03);
  EXPECT_LT(std::abs(Rel(b.oe, f.truth, "tire.rolling_coefficient")), 0.05);
  EXPECT_LT(std::abs(Rel(b.oe, f.truth, "load.mass_kg")), 0.10);
  EXPECT_LT(std::abs(Rel(b.oe, f.truth, kPendulumFrequencyName)), 0.01);
  EXPECT_LT(EstimatedDisturbanceStd(b.oe), 0.005);
  for (const char* n : {"base.effective_mass_kg", "base.effective_yaw_inertia_kgm2", "load.mass_kg"}) {
    const Estimate &x = Find(b.ee, n), &y = Find(b.oe, n);
    EXPECT_LT(std::abs(x.value - y.value), std::hypot(x.std, y.std)) << n << ": the methods disagree";
  }
}

// datasets/concic3/identify.yaml spells out the output error's defaults.
TEST(OutputError, ShippedConfigEqualsBuiltIn) {
  const OutputErrorConfig c = ReadIdentifyConfig("datasets/concic3/identify.yaml").output_error, d;
  EXPECT_EQ(c.segment_samples, d.segment_samples);
  EXPECT_EQ(c.substeps, d.substeps);
  EXPECT_EQ(c.linear_solver, d.linear_solver);
  EXPECT_EQ(c.noise, d.noise);
  EXPECT_EQ(c.disturbance_std_Nm, d.disturbance_std_Nm);
  EXPECT_EQ(c.disturbance_passes, d.disturbance_passes);
  EXPECT_EQ(c.disturbance_pass_iterations, d.disturbance_pass_iterations);
  EXPECT_EQ(c.continuity_angle_std_rad, d.continuity_angle_std_rad);
  EXPECT_EQ(c.continuity_rate_std_radps, d.continuity_rate_std_radps);
}

// Bad configs are invalid arguments of the library (the CLI reports them as bad input).
TEST(OutputError, RejectsNonPositiveContinuityStd) {
  const auto& f = Runs();
  IdentifyConfig cfg = DefaultConfig();
  cfg.output_error.continuity_rate_std_radps = 0;
  EXPECT_THROW(EstimateOutputError(f.logs, f.nominal, cfg), std::invalid_argument);
}

}  // namespace
}  // namespace wmrid::id
