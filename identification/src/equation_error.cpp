// Equation-error estimation (see identify.hpp for the method).
#include <ceres/crs_matrix.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <Eigen/LU>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "equation_error_internal.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/identification/identify.hpp"
#include "wmrid/models/actuator.hpp"
#include "wmrid/models/dynamics.hpp"
#include "wmrid/models/sensors.hpp"

namespace wmrid::id {
namespace {

using ee::BuildProblem;
using ee::Built;
using ee::HasOffset;
using ee::kSwingOffsetRange;
using ee::SimulatedSwing;
using ee::SwingDifferences;
using ee::SwingOffsetStart;
using ee::SwingQuantizationMeat;
using ee::WhitenAll;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// LU of a square matrix equilibrated by rows, then columns (their largest entries 1): its columns
// are of different units (kg, kg m^2, rad of a swing offset), so an invertibility test on G itself
// would follow the units. Solves G y = b and inverts G.
class EquilibratedLU {
 public:
  explicit EquilibratedLU(const Eigen::MatrixXd& G) : dr_(G.rows()), dc_(G.cols()) {
    for (Eigen::Index i = 0; i < G.rows(); ++i) {
      const double m = G.row(i).cwiseAbs().maxCoeff();
      dr_[i] = m > 0 && std::isfinite(m) ? 1 / m : 1.0;
    }
    const Eigen::MatrixXd R = dr_.asDiagonal() * G;
    for (Eigen::Index j = 0; j < G.cols(); ++j) {
      const double m = R.col(j).cwiseAbs().maxCoeff();
      dc_[j] = m > 0 && std::isfinite(m) ? 1 / m : 1.0;
    }
    lu_.compute(R * dc_.asDiagonal());
  }
  bool isInvertible() const { return lu_.isInvertible(); }
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const { return dc_.asDiagonal() * lu_.solve(dr_.asDiagonal() * b); }
  Eigen::MatrixXd inverse() const { return dc_.asDiagonal() * lu_.inverse() * dr_.asDiagonal(); }

 private:
  Eigen::VectorXd dr_, dc_;
  Eigen::FullPivLU<Eigen::MatrixXd> lu_;
};

ceres::Solver::Summary Solve(ceres::Problem* problem, const IdentifyConfig& config) {
  ceres::Solver::Options o = detail::SolverOptions(config.solver, detail::ParseLinearSolver(config.solver.linear_solver));
  ceres::Solver::Summary s;
  ceres::Solve(o, problem, &s);
  return s;
}

}  // namespace

FitResult EstimateEquationError(const std::vector<ConditionedRun>& runs, const RobotConfig& reference,
                                     const IdentifyConfig& config) {
  const auto t0 = std::chrono::steady_clock::now();
  ParamTable table(reference.physical, config.parameters, config.distribution);
  if (table.num_estimated() == 0) throw std::invalid_argument("the config estimates no parameter");
  std::vector<RunNoise> noise;
  for (const auto& r : runs) noise.push_back(AnalyticNoise(r));
  std::vector<double> x = table.InitialValues();
  // The runs' swing offsets (HasOffset), nuisance parameters estimated with x: columns after x's
  // in every Jacobian (Built::offset_column), marginalized out of what is reported of x
  // (detail::Marginal).
  std::vector<double> off(runs.size(), 0.0);
  for (std::size_t r = 0; r < runs.size(); ++r)
    if (HasOffset(runs[r], config)) off[r] = SwingOffsetStart(runs[r]);
  auto columns = [&](const Built& b) { return table.num_estimated() + static_cast<int>(b.parameters.size()) - 1; };

  // Pass 1 (with an AR noise model only): analytic noise levels, then the AR noise of its residuals.
  FitResult res;
  std::vector<std::string> dropped, directions;
  int total_iterations = 0;
  if (config.ar_order > 0) {
    Built b1 = BuildProblem(table, runs, noise, config, x.data(), &off);
    if (b1.data_blocks.empty())
      throw NotIdentifiable("no sample is usable: the robot never moves faster than min_contact_speed_mps and no swing is logged");
    // Only the residuals' correlation is taken from this pass: it stops at 1e-6 relative changes.
    IdentifyConfig loose = config;
    loose.solver.function_tolerance = std::max(config.solver.function_tolerance, 1e-6);
    loose.solver.parameter_tolerance = std::max(config.solver.parameter_tolerance, 1e-6);
    ceres::Solver::Summary s1 = Solve(b1.problem.get(), loose);
    if (!s1.IsSolutionUsable()) throw NotIdentifiable("the first equation-error pass failed: " + s1.message);
    total_iterations += s1.iterations.empty() ? 0 : static_cast<int>(s1.iterations.size()) - 1;
    for (std::size_t r = 0; r < runs.size(); ++r) {
      const RawResiduals raw = EvaluateRaw(table, x, runs[r], off[r]);
      noise[r].channel[0] = FitArNoise(raw.left, config.ar_order, runs[r].sigma_wheel_A[0]);
      noise[r].channel[1] = FitArNoise(raw.right, config.ar_order, runs[r].sigma_wheel_A[1]);
      noise[r].channel[2] = FitArNoise(raw.swing, config.ar_order, runs[r].sigma_swing_Nm);
    }
  }
  // The runs as if the robot had followed its reference (where the log has one): what the
  // reference excites. In closed loop, motion the reference does not ask for (a turn on a straight
  // line) comes from the controller correcting the floor disturbance; it makes the current and the
  // residual correlated, so a parameter excited only by it is biased however long the log (measured:
  // yaw inertia +16 % from straight lines, with a relative std of 8.8 %).
  std::vector<ConditionedRun> by_reference;
  bool any_reference = false;
  for (const ConditionedRun& r : runs) {
    by_reference.push_back(r);
    if (!r.has_reference()) continue;
    any_reference = true;
    ConditionedRun& c = by_reference.back();
    c.wl = r.ref_wl;
    c.wr = r.ref_wr;
    c.al = r.ref_al;
    c.ar = r.ref_ar;
    c.cur_l = r.ref_cur_l;
    c.cur_r = r.ref_cur_r;
  }
  // Solve, then fix what the data cannot determine (by the sandwich's relative std) or what only
  // the controller's corrections excite, and solve again.
  ceres::Solver::Summary s2;
  Built b2;
  detail::Information info, info_full;  // of x alone (the offsets marginalized), of all columns
  const int threads = config.solver.threads;
  // The logged runs' Jacobian at the least-squares estimate (and the x and offsets it was evaluated
  // at), kept for the instrumental-variables refinement; Z: the instruments.
  ceres::CRSMatrix J_ls, Z;
  std::vector<double> x_at_J, off_at_J;
  // Fix the named parameters at their starting values (not identifiable) and go on without them.
  auto fix_parameters = [&](const std::vector<std::string>& fix) {
    std::vector<double> keep;
    ParamTable next = table;
    for (const auto& name : fix) {
      for (const auto& e : table.entries())
        if (e.name == name) next = next.WithFixed(name, e.value);
      dropped.push_back(name);
    }
    for (int e : next.estimated()) {
      const auto& est = table.estimated();
      const auto it = std::find(est.begin(), est.end(), e);
      keep.push_back(x[static_cast<std::size_t>(it - est.begin())]);
    }
    table = next;
    x = keep;
    for (std::size_t r = 0; r < runs.size(); ++r)  // the offsets start afresh too
      if (HasOffset(runs[r], config)) off[r] = SwingOffsetStart(runs[r]);
    if (table.num_estimated() == 0) {
      std::string list;
      for (const auto& d : directions) list += "\n  " + d;
      throw NotIdentifiable("no estimated parameter is determined by these data:" + list);
    }
  };
  // The swing rows' part of the meat from the swing encoder's quantization (SwingQuantizationMeat),
  // in place of their scores' kernel estimate; z the rows of `rows` (J, or the instruments).
  auto model_swing = [&](detail::Information* inf, const ceres::CRSMatrix& rows, const std::vector<double>& at) {
    if (config.hac_lags <= 0 || !config.swing_quantization_covariance) return;
    inf->meat += SwingQuantizationMeat(table, at, off, runs, noise, b2.layout, rows) - inf->swing_scores;
  };
  // The least-squares information at x and the offsets, of all columns and of x alone.
  auto ls_information = [&]() {
    std::vector<double> r_ls;
    detail::EvaluateOrdered(b2.problem.get(), b2.data_blocks, b2.parameters, threads, &r_ls, &J_ls);
    x_at_J = x;
    off_at_J = off;
    info_full = detail::ComputeInformation(J_ls, r_ls, b2.layout, columns(b2), config.hac_lags);
    model_swing(&info_full, J_ls, x);
    info = detail::Marginal(info_full, table.num_estimated());
  };
  Eigen::MatrixXd cov, cov_full;  // of x; of all columns
  std::string estimator, bound_note;
  // Passes: least squares with its identifiability loop, then the instrumental variables; a
  // parameter the instruments leave undetermined is fixed and the whole fit repeated.
  for (int pass = 0;; ++pass) {
  bound_note.clear();
  for (int round = 0;; ++round) {
    b2 = BuildProblem(table, runs, noise, config, x.data(), &off);
    if (b2.data_blocks.empty())
      throw NotIdentifiable("no sample is usable: the robot never moves faster than min_contact_speed_mps and no swing is logged");
    s2 = Solve(b2.problem.get(), config);
    total_iterations += s2.iterations.empty() ? 0 : static_cast<int>(s2.iterations.size()) - 1;
    if (!s2.IsSolutionUsable()) throw NotIdentifiable("the equation-error solve failed: " + s2.message);
    Eigen::VectorXd sv;
    ls_information();
    std::vector<std::string> fix =
        detail::Unidentifiable(info, x.data(), table, config.max_relative_std, &directions, &sv);
    res.singular_values = sv;
    if (fix.empty() && any_reference) {
      // The information the reference alone would give (same noise weights) against that of the
      // logged motion: a parameter the reference leaves undetermined (relative std above
      // max_relative_std) that the logged motion determines 3 times better is excited only by the
      // corrections.
      Built br = BuildProblem(table, by_reference, noise, config, x.data(), &off);
      if (!br.data_blocks.empty()) {
        std::vector<double> r_ref;
        ceres::CRSMatrix Jr;
        detail::EvaluateOrdered(br.problem.get(), br.data_blocks, br.parameters, threads, &r_ref, &Jr);
        const Eigen::MatrixXd Fr =
            detail::Marginal(detail::ComputeInformation(Jr, r_ref, br.layout, columns(br), 0), table.num_estimated())
                .fisher;
        const Eigen::VectorXd ref_rel = detail::MarginalRelativeStd(Fr, x.data(), table);
        const Eigen::VectorXd log_rel = detail::MarginalRelativeStd(info.fisher, x.data(), table);
        for (int j = 0; j < table.num_estimated(); ++j) {
          if (!(ref_rel[j] > config.max_relative_std && ref_rel[j] > 3 * log_rel[j])) continue;
          const auto& e = table.entries()[static_cast<std::size_t>(table.estimated()[static_cast<std::size_t>(j)])];
          std::ostringstream os;
          os.precision(2);
          os << e.name << ": not excited by the logs' references, only by the controller's corrections (relative std "
             << ref_rel[j] << " from the reference motion against " << log_rel[j] << " from the logged motion)";
          directions.push_back(os.str());
          fix.push_back(e.name);
        }
      }
    }
    if (fix.empty()) break;
    fix_parameters(fix);
    if (round > 20) throw NotIdentifiable("identifiability analysis did not settle");
  }

  // A rigid load's central inertia J - F^2 / m_E is positive: with the swing inertia J held and
  // m_E, F free, an estimate below m_E = F^2 / J is impossible. Put the load's mass on that bound
  // (F moves little: it is far better determined) and solve again.
  for (int attempt = 0; attempt < 3; ++attempt) {
    if (!detail::PutLoadMassOnItsBound(table, &x, b2.problem.get(), &bound_note)) break;
    s2 = Solve(b2.problem.get(), config);
    if (!s2.IsSolutionUsable()) throw NotIdentifiable("the equation-error solve failed: " + s2.message);
    ls_information();
  }

  bool any_swing = false;
  for (const ConditionedRun& r : runs) any_swing = any_swing || r.swing;
  const bool use_instruments = config.instruments == Instruments::kReference && (any_reference || any_swing);
  // The least-squares covariance, the sandwich F^-1 M F^-1. F = J'J is formed with the meat; its
  // inverse is what ceres::Covariance (SuiteSparse QR) gives for this one dense parameter block,
  // and its QR of the whole Jacobian took 1.65 s of the 1-hour log's 6.1 s (24 ms of the shipped fit).
  if (!detail::InverseFisher(info_full.fisher, &cov_full))
    throw NotIdentifiable("the covariance is rank deficient at the solution");
  if (config.hac_lags > 0) cov_full = cov_full * info_full.meat * cov_full;
  cov = cov_full.topLeftCorner(table.num_estimated(), table.num_estimated());

  // Instrumental variables (see identify.hpp): from the least-squares estimate, chord (simplified
  // Gauss-Newton) steps on the moment equations Z'r(x) = 0 with G = Z'J fixed at the least-squares
  // estimate, Z the Jacobian of the same residuals on instrument data (also fixed there): the logs'
  // references for the wheels (free of the floor disturbance the controller reacts to) and the
  // model's swing driven by them (free of the swing encoder's quantization, which otherwise enters
  // both sides of the swing equation). The steps need residuals only; G changes by the relative
  // size of the step, so convergence is linear and fast.
  estimator = "least squares";
  std::vector<std::string> weak;
  if (use_instruments) {
    const int n = table.num_estimated(), N = columns(b2);
    {
      std::vector<ConditionedRun> by_instrument = by_reference;
      const RobotParams<double> p_ls = table.Make<double>(x.data(), true);
      for (std::size_t r = 0; r < by_instrument.size(); ++r) {
        ConditionedRun& c = by_instrument[r];
        if (!c.swing) continue;
        RobotParams<double> p = p_ls;
        p.load.present = true;
        c.zeta = SimulatedSwing(c, p, off[r]);
        SwingDifferences(c.zeta, c.period_s, &c.u7, &c.a7);
      }
      Built bz = BuildProblem(table, by_instrument, noise, config, x.data(), &off);
      if (bz.offset_column != b2.offset_column) throw std::logic_error("instruments and residuals differ in their columns");
      std::vector<double> r_z;
      detail::EvaluateOrdered(bz.problem.get(), bz.data_blocks, bz.parameters, threads, &r_z, &Z);
    }
    if (x_at_J != x || off_at_J != off)
      detail::EvaluateOrdered(b2.problem.get(), b2.data_blocks, b2.parameters, threads, nullptr, &J_ls);
    if (J_ls.num_rows != Z.num_rows) throw std::logic_error("instruments and residuals differ in their rows");
    // Iterate on x and the offsets themselves (the parameter blocks of both problems); the
    // least-squares estimate is kept.
    const std::vector<double> x_ls = x, off_ls = off;
    std::vector<double>& xi = x;
    // Column j's value (x, then the offsets), and a scale for its convergence test.
    std::vector<double*> column(static_cast<std::size_t>(N));
    std::vector<double> column_scale(static_cast<std::size_t>(N), 1e-12);
    for (int j = 0; j < n; ++j) column[static_cast<std::size_t>(j)] = &xi[static_cast<std::size_t>(j)];
    for (std::size_t r = 0; r < runs.size(); ++r) {
      const int j = b2.offset_column[r];
      if (j < 0) continue;
      column[static_cast<std::size_t>(j)] = &off[r];
      column_scale[static_cast<std::size_t>(j)] = runs[r].swing_step_rad;
    }
    auto offsets_inside = [&]() {
      for (std::size_t r = 0; r < runs.size(); ++r)
        if (b2.offset_column[r] >= 0 && !(std::abs(off[r] - SwingOffsetStart(runs[r])) <= kSwingOffsetRange)) return false;
      return true;
    };
    std::vector<double> r;
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(N, N);
    {
      Eigen::VectorXd zrow(N), jrow(N);
      for (int i = 0; i < J_ls.num_rows; ++i) {
        detail::CrsRow(Z, i, &zrow);
        detail::CrsRow(J_ls, i, &jrow);
        G.noalias() += zrow * jrow.transpose();
      }
    }
    const EquilibratedLU lu(G);
    int steps = 0;
    bool converged = false, inside = lu.isInvertible();
    for (; inside && steps < config.instrument_iterations && !converged; ++steps) {
      detail::EvaluateOrdered(b2.problem.get(), b2.data_blocks, b2.parameters, threads, &r, nullptr);
      Eigen::VectorXd g = Eigen::VectorXd::Zero(N), zrow(N);
      for (int i = 0; i < Z.num_rows; ++i) {
        detail::CrsRow(Z, i, &zrow);
        g += zrow * r[static_cast<std::size_t>(i)];
      }
      const Eigen::VectorXd dx = -lu.solve(g);
      converged = true;
      for (int j = 0; j < N; ++j) {
        double& v = *column[static_cast<std::size_t>(j)];
        v += dx[j];
        converged = converged && std::abs(dx[j]) <= 1e-10 * std::max(std::abs(v), column_scale[static_cast<std::size_t>(j)]);
        inside = inside && std::isfinite(v);
      }
      for (int j = 0; j < n; ++j) {
        const auto& e = table.entries()[static_cast<std::size_t>(table.estimated()[static_cast<std::size_t>(j)])];
        inside = inside && xi[static_cast<std::size_t>(j)] >= e.domain.lower && xi[static_cast<std::size_t>(j)] <= e.domain.upper;
      }
      inside = inside && std::all_of(xi.begin(), xi.end(), [](double v) { return std::isfinite(v); }) && offsets_inside();
    }
    if (inside) {
      const RobotParams<double> p = table.Make<double>(xi.data(), true);
      // The load's physical bound (above) and the schema's domains of the distributed physical
      // parameters: an instrumental step across them is refused.
      std::string why;
      inside = !(LoadFirstMoment(p) * LoadFirstMoment(p) / LoadSwingInertia(p) > p.load.mass_kg) &&
               table.Make<double>(xi.data(), reference.physical.load.present).IsValid(&why);
    }
    Eigen::MatrixXd iv_cov, iv_cov_full;
    if (inside) {
      detail::Information iv = detail::ComputeInformation(b2.problem.get(), b2.data_blocks, b2.layout, b2.parameters, N,
                                                          config.hac_lags, &Z, threads);
      model_swing(&iv, Z, xi);
      const EquilibratedLU lu_iv(iv.fisher);
      if (lu_iv.isInvertible()) {
        const Eigen::MatrixXd Gi = lu_iv.inverse();
        iv_cov_full = Gi * iv.meat * Gi.transpose();
        iv_cov = iv_cov_full.topLeftCorner(n, n);
        inside = iv_cov_full.allFinite();
      } else {
        inside = false;
      }
    }
    std::ostringstream os;
    if (inside) {
      // A parameter the instruments leave undetermined had its least-squares sigma only from the
      // errors in variables or the closed-loop correlation they remove (measured: the load's first
      // moment from lane changes alone, whose swing is a few encoder counts: least squares 3.79 +-
      // 0.37 kg m, truth 8; instruments 3.5 +- 10.8): not identifiable. One at a time, the least
      // determined first, then the whole fit again: an instrument that fails (the lane change's
      // swing at a first moment near zero) leaves every parameter it touches poorly determined
      // (measured: the yaw inertia's relative std 50 beside the first moment's 250 there, 0.054
      // once the first moment is held).
      int worst = -1;
      double worst_rel = 0, worst_rel_ls = 0;
      for (int j = 0; j < n; ++j) {
        double rel = std::sqrt(std::max(iv_cov(j, j), 0.0)) / std::max(std::abs(xi[static_cast<std::size_t>(j)]), 1e-300);
        if (std::isnan(rel)) rel = INFINITY;
        if (rel <= config.max_relative_std || (worst >= 0 && !(rel > worst_rel))) continue;
        worst = j;
        worst_rel = rel;
        worst_rel_ls = std::sqrt(std::max(cov(j, j), 0.0)) / std::max(std::abs(x_ls[static_cast<std::size_t>(j)]), 1e-300);
      }
      if (worst >= 0) {
        const auto& e = table.entries()[static_cast<std::size_t>(table.estimated()[static_cast<std::size_t>(worst)])];
        std::ostringstream d;
        d.precision(2);
        d << e.name << ": not determined once the instruments remove the errors in variables and the closed-loop "
                       "correlation (relative std "
          << worst_rel << " with instruments against " << worst_rel_ls << " by least squares)";
        directions.push_back(d.str());
        weak.push_back(e.name);
      }
      cov_full = (iv_cov_full + iv_cov_full.transpose()) / 2;
      cov = cov_full.topLeftCorner(n, n);
      os << "instrumental variables (the Jacobian along the logs' references and the model's swing), " << steps
         << " chord steps from the least-squares estimate" << (converged ? "" : " (not converged)");
      estimator = os.str();
    } else {
      os << "instrumental variables failed (instruments too weak, or a step left the parameter domains); the "
            "least-squares estimate is reported, which leans with the closed loop";
      res.warnings.push_back(os.str());
      x = x_ls;
      off = off_ls;
    }
  }
  if (weak.empty()) break;
  fix_parameters(weak);
  if (pass > 10) throw NotIdentifiable("identifiability analysis did not settle");
  }

  res.method = Method::kEquationError;
  res.current = config.current;
  res.directions = directions;
  res.noise = noise;
  detail::FillSolverReport(s2, "equation-error", &res);
  res.solver.iterations = total_iterations;
  res.solver.residuals = b2.residuals;
  res.solver.residual_blocks = static_cast<int>(b2.data_blocks.size());
  res.solver.estimator = estimator;
  detail::AssembleEstimates(table, x, cov, reference, config, dropped, &res);
  if (!bound_note.empty()) res.warnings.push_back(bound_note);
  res.swing_offset_rad.assign(runs.size(), kNaN);
  res.swing_offset_std_rad.assign(runs.size(), kNaN);
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const int j = b2.offset_column[r];
    if (j < 0 || j >= cov_full.rows()) continue;
    res.swing_offset_rad[r] = off[r];
    res.swing_offset_std_rad[r] = std::sqrt(std::max(cov_full(j, j), 0.0));
  }
  for (std::size_t r = 0; r < runs.size(); ++r) {
    RawResiduals raw = EvaluateRaw(table, x, runs[r], off[r]);
    res.whitened[0].push_back(WhitenAll(raw.left, noise[r].channel[0]));
    res.whitened[1].push_back(WhitenAll(raw.right, noise[r].channel[1]));
    res.whitened[2].push_back(WhitenAll(raw.swing, noise[r].channel[2]));
    res.residuals.push_back(std::move(raw));
  }
  res.solver.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace wmrid::id
