// The equation error's instrumental-variables refinement (see identify.hpp): from the
// least-squares estimate, chord (simplified Gauss-Newton) steps on the moment equations
// Z'r(x) = 0 with G = Z'J fixed at the least-squares estimate, Z the Jacobian of the same residuals
// on instrument data (also fixed there): the logs' references for the wheels (free of the floor
// disturbance the controller reacts to) and the model's swing driven by them (free of the swing
// encoder's quantization, which otherwise enters both sides of the swing equation). The steps need
// residuals only; G changes by the relative size of the step, so convergence is linear and fast.
#include <ceres/crs_matrix.h>
#include <ceres/problem.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "equation_error_internal.hpp"
#include "wmrid/models/dynamics.hpp"

namespace wmrid::id::ee {
namespace {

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

// The instruments Z: the Jacobian of the logged runs' problem evaluated on instrument data (the
// reference runs, their swing replaced by the model's), at the least-squares estimate.
ceres::CRSMatrix InstrumentJacobian(const std::vector<ConditionedRun>& by_reference, const IdentifyConfig& config,
                                    FitState* st) {
  std::vector<ConditionedRun> by_instrument = by_reference;
  const RobotParams<double> p_ls = st->table.Make<double>(st->x.data(), true);
  for (std::size_t r = 0; r < by_instrument.size(); ++r) {
    ConditionedRun& c = by_instrument[r];
    if (!c.swing) continue;
    RobotParams<double> p = p_ls;
    p.load.present = true;
    c.swing_rad = SimulatedSwing(c, p, st->offsets[r]);
    SwingDifferences(c.swing_rad, c.period_s, &c.swing_rate_radps, &c.swing_accel_radps2);
  }
  Built bz = BuildProblem(st->table, by_instrument, st->noise, config, st->x.data(), &st->offsets);
  if (bz.offset_column != st->problem.offset_column)
    throw std::logic_error("instruments and residuals differ in their columns");
  std::vector<double> r_z;
  ceres::CRSMatrix Z;
  detail::EvaluateOrdered(bz.problem.get(), bz.data_blocks, bz.parameters, config.solver.threads, &r_z, &Z);
  return Z;
}

// G = Z'J over all rows.
Eigen::MatrixXd InstrumentalGain(const ceres::CRSMatrix& Z, const ceres::CRSMatrix& J, int N) {
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(N, N);
  Eigen::VectorXd zrow(N), jrow(N);
  for (int i = 0; i < J.num_rows; ++i) {
    detail::CrsRow(Z, i, &zrow);
    detail::CrsRow(J, i, &jrow);
    G.noalias() += zrow * jrow.transpose();
  }
  return G;
}

struct ChordResult {
  int steps = 0;
  bool converged = false, inside = false;  // inside: every step stayed finite and in the domains
};

// Chord steps dx = -G^-1 Z'r(x) on x and the offsets themselves (the parameter blocks of the
// problem), at most config.instrument_iterations.
ChordResult ChordSteps(const std::vector<ConditionedRun>& runs, const IdentifyConfig& config, const ceres::CRSMatrix& Z,
                       const EquilibratedLU& lu, FitState* st) {
  const ParamTable& table = st->table;
  const Built& b2 = st->problem;
  const int n = table.num_estimated(), N = b2.columns(n);
  std::vector<double>& xi = st->x;
  std::vector<double>& off = st->offsets;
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
  ChordResult out;
  out.inside = lu.isInvertible();
  for (; out.inside && out.steps < config.instrument_iterations && !out.converged; ++out.steps) {
    detail::EvaluateOrdered(b2.problem.get(), b2.data_blocks, b2.parameters, config.solver.threads, &r, nullptr);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(N), zrow(N);
    for (int i = 0; i < Z.num_rows; ++i) {
      detail::CrsRow(Z, i, &zrow);
      g += zrow * r[static_cast<std::size_t>(i)];
    }
    const Eigen::VectorXd dx = -lu.solve(g);
    out.converged = true;
    for (int j = 0; j < N; ++j) {
      double& v = *column[static_cast<std::size_t>(j)];
      v += dx[j];
      out.converged = out.converged && std::abs(dx[j]) <= 1e-10 * std::max(std::abs(v), column_scale[static_cast<std::size_t>(j)]);
      out.inside = out.inside && std::isfinite(v);
    }
    for (int j = 0; j < n; ++j) {
      const auto& e = table.entries()[static_cast<std::size_t>(table.estimated()[static_cast<std::size_t>(j)])];
      out.inside = out.inside && xi[static_cast<std::size_t>(j)] >= e.domain.lower && xi[static_cast<std::size_t>(j)] <= e.domain.upper;
    }
    out.inside = out.inside && std::all_of(xi.begin(), xi.end(), [](double v) { return std::isfinite(v); }) && offsets_inside();
  }
  return out;
}

// The load's physical bound (RespectLoadMassBound) and the schema's domains of the distributed
// physical parameters: an instrumental step across them is refused.
bool WithinPhysicalBounds(const FitState& st, const RobotConfig& reference) {
  const RobotParams<double> p = st.table.Make<double>(st.x.data(), true);
  std::string why;
  return !(LoadFirstMoment(p) * LoadFirstMoment(p) / LoadSwingInertia(p) > p.load.mass_kg) &&
         st.table.Make<double>(st.x.data(), reference.physical.load.present).IsValid(&why);
}

// The instrumental sandwich G^-1 M G^-T of all columns at the refined estimate (G = Z'J there,
// its inverse in *gain_inverse); false if G is singular or the result not finite.
bool InstrumentalCovariance(const std::vector<ConditionedRun>& runs, const IdentifyConfig& config,
                            const ceres::CRSMatrix& Z, const FitState& st, Eigen::MatrixXd* cov_full,
                            Eigen::MatrixXd* gain_inverse) {
  const Built& b2 = st.problem;
  detail::Information iv = detail::ComputeInformation(b2.problem.get(), b2.data_blocks, b2.layout, b2.parameters,
                                                      b2.columns(st.table.num_estimated()), config.hac_lags, &Z,
                                                      config.solver.threads);
  ModelSwingMeat(runs, config, st, Z, st.x, &iv);
  const EquilibratedLU lu_iv(iv.fisher);
  if (!lu_iv.isInvertible()) return false;
  const Eigen::MatrixXd Gi = lu_iv.inverse();
  *cov_full = Gi * iv.meat * Gi.transpose();
  *gain_inverse = Gi;
  return cov_full->allFinite();
}

// A parameter the instruments leave undetermined had its least-squares sigma only from the errors
// in variables or the closed-loop correlation they remove: not identifiable. One at a time, the
// least determined first, then the whole fit again: an instrument that fails (the lane change's
// swing at a first moment near zero) leaves every parameter it touches poorly determined until
// that one is held. Returns its name (empty if none) and appends the reason to st->directions.
std::string LeastDeterminedByInstruments(const Eigen::MatrixXd& iv_cov, const std::vector<double>& x_ls,
                                         const IdentifyConfig& config, FitState* st) {
  const ParamTable& table = st->table;
  const int n = table.num_estimated();
  int worst = -1;
  double worst_rel = 0, worst_rel_ls = 0;
  for (int j = 0; j < n; ++j) {
    double rel = std::sqrt(std::max(iv_cov(j, j), 0.0)) / std::max(std::abs(st->x[static_cast<std::size_t>(j)]), 1e-300);
    if (std::isnan(rel)) rel = INFINITY;
    if (rel <= config.max_relative_std || (worst >= 0 && !(rel > worst_rel))) continue;
    worst = j;
    worst_rel = rel;
    worst_rel_ls = std::sqrt(std::max(st->cov(j, j), 0.0)) / std::max(std::abs(x_ls[static_cast<std::size_t>(j)]), 1e-300);
  }
  if (worst < 0) return {};
  const auto& e = table.entries()[static_cast<std::size_t>(table.estimated()[static_cast<std::size_t>(worst)])];
  std::ostringstream d;
  d.precision(2);
  d << e.name << ": not determined once the instruments remove the errors in variables and the closed-loop "
                 "correlation (relative std "
    << worst_rel << " with instruments against " << worst_rel_ls << " by least squares)";
  st->directions.push_back(d.str());
  return e.name;
}

}  // namespace

std::vector<std::string> RefineWithInstruments(const std::vector<ConditionedRun>& runs,
                                               const std::vector<ConditionedRun>& by_reference,
                                               const RobotConfig& reference, const IdentifyConfig& config,
                                               FitState* st) {
  const int n = st->table.num_estimated(), N = st->problem.columns(n);
  const ceres::CRSMatrix Z = InstrumentJacobian(by_reference, config, st);
  if (st->x_at_jacobian != st->x || st->offsets_at_jacobian != st->offsets)
    detail::EvaluateOrdered(st->problem.problem.get(), st->problem.data_blocks, st->problem.parameters,
                            config.solver.threads, nullptr, &st->jacobian);
  if (st->jacobian.num_rows != Z.num_rows) throw std::logic_error("instruments and residuals differ in their rows");
  const std::vector<double> x_ls = st->x, off_ls = st->offsets;  // kept if the refinement fails
  const EquilibratedLU lu(InstrumentalGain(Z, st->jacobian, N));
  const ChordResult chord = ChordSteps(runs, config, Z, lu, st);
  bool inside = chord.inside && WithinPhysicalBounds(*st, reference);
  Eigen::MatrixXd iv_cov_full, iv_gain_inverse;
  if (inside) inside = InstrumentalCovariance(runs, config, Z, *st, &iv_cov_full, &iv_gain_inverse);
  std::vector<std::string> weak;
  std::ostringstream os;
  if (!inside) {
    os << "instrumental variables failed (instruments too weak, or a step left the parameter domains); the "
          "least-squares estimate is reported, which leans with the closed loop";
    st->warnings.push_back(os.str());
    st->x = x_ls;
    st->offsets = off_ls;
    return weak;
  }
  const std::string worst = LeastDeterminedByInstruments(iv_cov_full.topLeftCorner(n, n), x_ls, config, st);
  if (!worst.empty()) weak.push_back(worst);
  st->cov_full = (iv_cov_full + iv_cov_full.transpose()) / 2;
  st->cov = st->cov_full.topLeftCorner(n, n);
  st->chord_instruments = Z;
  st->chord_gain_inverse = iv_gain_inverse;
  os << "instrumental variables (the Jacobian along the logs' references and the model's swing), " << chord.steps
     << " chord steps from the least-squares estimate" << (chord.converged ? "" : " (not converged)");
  st->estimator = os.str();
  return weak;
}

}  // namespace wmrid::id::ee
