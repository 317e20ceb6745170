// The estimators' results in named parameters: values, std, base combinations by the delta
// method, the identified parameter file, the solver report (internal.hpp).
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "internal.hpp"
#include "wmrid/models/dynamics.hpp"

namespace wmrid::id::detail {

namespace {

double NamedValue(const ParamTable& t, const std::vector<double>& x, bool load, const std::string& name) {
  const RobotParams<double> p = t.Make<double>(x.data(), true);
  (void)load;
  if (name == kPendulumFrequencyName) return LoadPendulumFrequency(p);
  double v = 0;
  ValueOf(p, name, &v);
  return v;
}

// d value / d x (central differences: a derived quantity, not a model derivative).
Eigen::VectorXd Gradient(const ParamTable& t, const std::vector<double>& x, const std::string& name) {
  Eigen::VectorXd g(static_cast<int>(x.size()));
  for (std::size_t j = 0; j < x.size(); ++j) {
    const double h = 1e-6 * std::max(std::abs(x[j]), 1e-3);
    std::vector<double> a = x, b = x;
    a[j] += h;
    b[j] -= h;
    g[static_cast<int>(j)] = (NamedValue(t, a, true, name) - NamedValue(t, b, true, name)) / (2 * h);
  }
  return g;
}

}  // namespace

void AssembleEstimates(const ParamTable& table, const std::vector<double>& x, const Eigen::MatrixXd& cov,
                       const RobotConfig& reference, const IdentifyConfig& config,
                       const std::vector<std::string>& dropped, FitResult* r) {
  auto is_dropped = [&dropped](const std::string& n) { return std::find(dropped.begin(), dropped.end(), n) != dropped.end(); };
  r->parameters.clear();
  r->estimated_names.clear();
  r->not_identifiable.clear();
  r->identified_std.std.clear();  // r->warnings are kept: the estimator's own come first
  r->covariance = cov;
  const int n = table.num_estimated();
  std::vector<int> pos(table.entries().size(), -1);
  for (int j = 0; j < n; ++j) pos[static_cast<std::size_t>(table.estimated()[static_cast<std::size_t>(j)])] = j;
  for (std::size_t e = 0; e < table.entries().size(); ++e) {
    const auto& en = table.entries()[e];
    Estimate est;
    est.name = en.name;
    est.nominal = en.reference;
    if (pos[e] >= 0) {
      const int j = pos[e];
      est.value = x[static_cast<std::size_t>(j)];
      est.std = std::sqrt(std::max(cov(j, j), 0.0));
      est.estimated = true;
      r->estimated_names.push_back(en.name);
      const double rel = est.std / std::max(std::abs(est.value), 1e-12);
      if (rel > config.weak_relative_std) {
        std::ostringstream os;
        os << en.name << " is weakly excited by these runs: relative std " << std::setprecision(2) << 100 * rel
           << " % (95 % interval " << std::setprecision(4) << est.value - 1.96 * est.std << " .. "
           << est.value + 1.96 * est.std << ")";
        r->warnings.push_back(os.str());
        est.note = "weakly excited";
      }
      if (en.status == ParamStatus::kPrior) est.note += (est.note.empty() ? "" : "; ") + std::string("with a prior");
      if (en.slot >= 0) r->identified_std.std[en.name] = {est.std};
    } else {
      est.value = en.value;
      est.identifiable = !is_dropped(en.name);
      est.note = est.identifiable ? "fixed by the config" : "not identifiable from these runs: held at its --params value";
      if (!est.identifiable) r->not_identifiable.push_back(en.name);
    }
    r->parameters.push_back(est);
  }
  // Base combinations and the pendulum frequency, by the delta method.
  r->base.clear();
  std::vector<std::string> bases(kBaseNames, kBaseNames + kBaseCount);
  bases.push_back(kPendulumFrequencyName);
  for (const auto& name : bases) {
    Estimate est;
    est.name = name;
    est.value = NamedValue(table, x, true, name);
    RobotParams<double> nom = reference.physical;
    nom.load.present = true;
    if (name == kPendulumFrequencyName) {
      est.nominal = LoadPendulumFrequency(nom);
    } else {
      ValueOf(nom, name, &est.nominal);
    }
    const Eigen::VectorXd g = Gradient(table, x, name);
    // Relative sensitivity to the estimated values: round-off in the central differences of a
    // quantity that follows from held parameters only must not count as "estimated".
    double sens = 0;
    for (int j = 0; j < g.size(); ++j) sens += std::abs(g[j] * x[static_cast<std::size_t>(j)]);
    est.estimated = sens > 1e-7 * std::max(std::abs(est.value), 1e-12);
    est.std = est.estimated ? std::sqrt(std::max(g.dot(cov * g), 0.0)) : 0.0;
    // Not estimated: not identifiable if it depends on a dropped parameter.
    bool depends_on_dropped = false;
    for (const auto& d : dropped) {
      for (const auto& en : table.entries()) {
        if (en.name != d) continue;
        const double h = 1e-6 * std::max(std::abs(en.value), 1e-3);
        const double up = NamedValue(table.WithFixed(d, en.value + h), x, true, name);
        if (std::abs(up - est.value) > 1e-12 * std::max(1.0, std::abs(est.value))) depends_on_dropped = true;
      }
    }
    if (depends_on_dropped && !est.estimated) {
      est.identifiable = false;
      est.note = "not identifiable from these runs";
      r->not_identifiable.push_back(name);
    } else if (!est.estimated) {
      est.note = "not estimated (follows from fixed parameters)";
    }
    r->base.push_back(est);
  }
  // The parameter file: the reference with the identified values mapped onto the schema.
  r->identified = reference;
  r->identified.physical = table.Make<double>(x.data(), reference.physical.load.present);
  r->identified.description = "identified by wmrid identify (" +
                              std::string(r->method == Method::kEquationError ? "equation error" : "output error") +
                              "); base values distributed by '" +
                              (config.distribution == Distribution::kScale ? "scale" : "body") + "'";
  std::string why;
  if (!r->identified.physical.IsValid(&why))
    throw NotIdentifiable("the identified parameters leave the schema domain at '" + why + "'");
  r->correlation = cov;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double d = std::sqrt(cov(i, i) * cov(j, j));
      r->correlation(i, j) = d > 0 ? cov(i, j) / d : 0.0;
    }
}

}  // namespace wmrid::id::detail

namespace wmrid::id {

void AddCalibrationCovariance(const Eigen::MatrixXd& S, const CalibrationCovariance& cal, const RobotConfig& reference,
                              const IdentifyConfig& config, FitResult* fit) {
  const auto n = static_cast<Eigen::Index>(fit->estimated_names.size());
  const auto m = static_cast<Eigen::Index>(cal.names.size());
  if (S.rows() != n || S.cols() != m || cal.covariance.rows() != m || fit->covariance.rows() != n)
    throw std::invalid_argument("AddCalibrationCovariance: the sensitivity, the calibration and the fit differ in size");
  // The fit's table: the config's, with what the fit did not estimate held at its value.
  ParamTable table(reference.physical, config.parameters, config.distribution);
  for (const Estimate& e : fit->parameters)
    if (!e.estimated) table = table.WithFixed(e.name, e.value);
  std::vector<double> x;
  for (int j : table.estimated()) {
    const auto& name = table.entries()[static_cast<std::size_t>(j)].name;
    if (name != fit->estimated_names[x.size()])
      throw std::invalid_argument("AddCalibrationCovariance: the fit's estimated parameters are not the config's");
    for (const Estimate& e : fit->parameters)
      if (e.name == name) x.push_back(e.value);
  }
  fit->calibration_names = cal.names;
  fit->calibration_sensitivity = S;
  fit->covariance_fit = fit->covariance;
  fit->covariance_calibration = S * cal.covariance * S.transpose();
  fit->covariance = fit->covariance_fit + fit->covariance_calibration;
  const Eigen::MatrixXd& total = fit->covariance;
  for (Estimate& e : fit->parameters) {
    if (!e.estimated) continue;
    Eigen::Index j = 0;
    while (fit->estimated_names[static_cast<std::size_t>(j)] != e.name) ++j;
    e.std_fit = std::sqrt(std::max(fit->covariance_fit(j, j), 0.0));
    e.std_calibration = std::sqrt(std::max(fit->covariance_calibration(j, j), 0.0));
    e.std = std::sqrt(std::max(total(j, j), 0.0));
    if (fit->identified_std.std.count(e.name)) fit->identified_std.std[e.name] = {e.std};
  }
  for (Estimate& e : fit->base) {
    if (!e.estimated) continue;
    const Eigen::VectorXd g = detail::Gradient(table, x, e.name);
    e.std_fit = std::sqrt(std::max(g.dot(fit->covariance_fit * g), 0.0));
    e.std_calibration = std::sqrt(std::max(g.dot(fit->covariance_calibration * g), 0.0));
    e.std = std::sqrt(std::max(g.dot(total * g), 0.0));
  }
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      const double d = std::sqrt(total(i, i) * total(j, j));
      fit->correlation(i, j) = d > 0 ? total(i, j) / d : 0.0;
    }
}

}  // namespace wmrid::id

namespace wmrid::id::detail {

void FillSolverReport(const ceres::Solver::Summary& s, const std::string& method, FitResult* r) {
  r->solver.method = method;
  r->solver.linear_solver = ceres::LinearSolverTypeToString(s.linear_solver_type_used);
  r->solver.termination = ceres::TerminationTypeToString(s.termination_type);
  r->solver.iterations = static_cast<int>(s.iterations.size()) - 1;
  r->solver.initial_cost = s.initial_cost;
  r->solver.final_cost = s.final_cost;
  r->solver.usable = s.IsSolutionUsable();
  r->solver.parameters = s.num_effective_parameters;
}

}  // namespace wmrid::id::detail
