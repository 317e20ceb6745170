// Base parameters from the generic model's regressor (base_parameters.hpp).
#include "wmrid/identification/base_parameters.hpp"

#include <ceres/jet.h>

#include <Eigen/QR>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "wmrid/models/rng.hpp"
#include "wmrid/models/robot/assembly.hpp"
#include "wmrid/models/robot/regressor.hpp"

namespace wmrid::id {
namespace {

using Kind = PhysicalParameter::Kind;
constexpr int kSlots = 8;  // derivative slots per model evaluation
using Jet = ceres::Jet<double, kSlots>;

std::string GroupName(const robot::RobotDescription<double>& d, const std::vector<int>& units) {
  if (units.size() == 1) return d.units[static_cast<std::size_t>(units[0])].name;
  std::string s = "{";
  for (std::size_t k = 0; k < units.size(); ++k) s += (k ? "," : "") + d.units[static_cast<std::size_t>(units[k])].name;
  return s + "}";
}

// Units split into groups of equal values (when tying) or one group each.
template <typename Same>
std::vector<std::vector<int>> Groups(const std::vector<int>& candidates, bool tie, Same same) {
  std::vector<std::vector<int>> groups;
  for (int u : candidates) {
    bool placed = false;
    if (tie) {
      for (auto& g : groups) {
        if (same(g[0], u)) {
          g.push_back(u);
          placed = true;
          break;
        }
      }
    }
    if (!placed) groups.push_back({u});
  }
  return groups;
}

bool IsFriction(Kind k) {
  return k == Kind::kTireRolling || k == Kind::kTireSpeed || k == Kind::kLateralCoulomb || k == Kind::kLateralViscous;
}

// Random motions: swing within +-1.2 rad, steer angles anywhere, speeds and accelerations of
// order one in SI units.
struct Motion {
  robot::Configuration<double> q;
  robot::Vec4<double> u = robot::Vec4<double>::Zero(), u_dot = robot::Vec4<double>::Zero();
};
std::vector<Motion> DrawMotions(int n_speeds, std::uint64_t seed, int samples) {
  Rng rng(seed);
  auto uniform = [&rng](double a) { return a * (2 * rng.Uniform() - 1); };
  std::vector<Motion> out(static_cast<std::size_t>(samples));
  for (auto& m : out) {
    m.q.swing_rad = uniform(1.2);
    for (auto& a : m.q.steer_rad) a = uniform(3.14159);
    for (int j = 0; j < n_speeds; ++j) m.u[j] = uniform(1.0), m.u_dot[j] = uniform(1.0);
  }
  return out;
}

// Evaluates the needs with the Jet slots seeded on `chunk` (parameter indices); returns the
// derivative block (rows x chunk size). The load is set through (m_E, m_E z, J1 = I1E + m_E z^2,
// J2 = I2E + m_E z^2, I3E), which the model is linear in and which can be set independently.
Eigen::MatrixXd EvaluateChunk(const robot::RobotDescription<double>& ref, const std::vector<PhysicalParameter>& params,
                              const std::vector<int>& chunk, bool friction_on, const std::vector<Motion>& motions,
                              int n) {
  robot::RobotDescription<double> base = ref;
  if (!friction_on) {
    for (auto& w : base.units) {
      w.tire.rolling_coefficient = 0;
      w.tire.speed_coefficient_s_per_m = 0;
      w.lateral.coulomb_coefficient = 0;
      w.lateral.viscous_Ns_per_m = 0;
      // Without friction the columns do not depend on the inertial values, and the model leaves
      // out a wheel whose mass and inertias are all zero: give such a wheel some (where the model
      // accepts a massive wheel) so its column is its sensitivity, not zero.
      const bool massless = w.mass_kg == 0 && w.spin_inertia_kgm2 == 0 && w.yaw_inertia_kgm2 == 0;
      if (robot::HasFixedHeading(w.type) && massless && w.radius_m <= ref.body.centre_height_m) {
        w.mass_kg = 1;
        w.spin_inertia_kgm2 = w.yaw_inertia_kgm2 = 0.01;
      }
    }
  }
  robot::RobotDescription<Jet> d = base.Cast<Jet>();
  // The load through (m_E, F, J1, J2, I3E).
  Jet mE(ref.load.mass_kg), F(ref.load.mass_kg * ref.load.arm_length_m);
  const double S = ref.load.mass_kg * ref.load.arm_length_m * ref.load.arm_length_m;
  Jet J1(ref.load.inertia_kgm2[0] + S), J2(ref.load.inertia_kgm2[1] + S), I3(ref.load.inertia_kgm2[2]);
  for (std::size_t s = 0; s < chunk.size(); ++s) {
    const PhysicalParameter& p = params[static_cast<std::size_t>(chunk[s])];
    const int k = static_cast<int>(s);
    switch (p.kind) {
      case Kind::kBodyMass: d.body.mass_kg.v[k] = 1; break;
      case Kind::kBodyYawInertia: d.body.yaw_inertia_kgm2.v[k] = 1; break;
      case Kind::kUnitMass: for (int u : p.units) d.units[static_cast<std::size_t>(u)].mass_kg.v[k] = 1; break;
      case Kind::kUnitSpinInertia:
        for (int u : p.units) d.units[static_cast<std::size_t>(u)].spin_inertia_kgm2.v[k] = 1;
        break;
      case Kind::kUnitYawInertia:
        for (int u : p.units) d.units[static_cast<std::size_t>(u)].yaw_inertia_kgm2.v[k] = 1;
        break;
      case Kind::kLoadMass: mE.v[k] = 1; break;
      case Kind::kLoadFirstMoment: F.v[k] = 1; break;
      case Kind::kLoadInertia1: J1.v[k] = 1; break;
      case Kind::kLoadInertia2: J2.v[k] = 1; break;
      case Kind::kLoadInertia3: I3.v[k] = 1; break;
      case Kind::kLoadSecondMoment: break;  // its column is J1's plus J2's (ComputeRegressor)
      case Kind::kLoadDamping: d.load.pivot_damping_Nms.v[k] = 1; break;
      case Kind::kTireRolling:
        for (int u : p.units) d.units[static_cast<std::size_t>(u)].tire.rolling_coefficient.v[k] = 1;
        break;
      case Kind::kTireSpeed:
        for (int u : p.units) d.units[static_cast<std::size_t>(u)].tire.speed_coefficient_s_per_m.v[k] = 1;
        break;
      case Kind::kLateralCoulomb:
        for (int u : p.units) d.units[static_cast<std::size_t>(u)].lateral.coulomb_coefficient.v[k] = 1;
        break;
      case Kind::kLateralViscous:
        for (int u : p.units) d.units[static_cast<std::size_t>(u)].lateral.viscous_Ns_per_m.v[k] = 1;
        break;
    }
  }
  if (ref.load.present) {
    d.load.mass_kg = mE;
    d.load.arm_length_m = F / mE;
    d.load.inertia_kgm2[0] = J1 - F * F / mE;
    d.load.inertia_kgm2[1] = J2 - F * F / mE;
    d.load.inertia_kgm2[2] = I3;
  }
  const robot::RobotModel<Jet> model = robot::Assemble(d);
  Eigen::MatrixXd out(static_cast<Eigen::Index>(motions.size()) * n, static_cast<Eigen::Index>(chunk.size()));
  for (std::size_t i = 0; i < motions.size(); ++i) {
    const Motion& m = motions[i];
    robot::Configuration<Jet> q;
    q.swing_rad = Jet(m.q.swing_rad);
    for (int c = 0; c < robot::kMaxUnits; ++c) q.steer_rad[static_cast<std::size_t>(c)] = Jet(m.q.steer_rad[static_cast<std::size_t>(c)]);
    const robot::Vec4<Jet> need =
        robot::RequiredGeneralisedForce(model, q, robot::Vec4<Jet>(m.u.cast<Jet>()), robot::Vec4<Jet>(m.u_dot.cast<Jet>()));
    for (int j = 0; j < n; ++j)
      for (std::size_t s = 0; s < chunk.size(); ++s)
        out(static_cast<Eigen::Index>(i) * n + j, static_cast<Eigen::Index>(s)) = need[j].v[static_cast<int>(s)];
  }
  return out;
}

std::string FormatCoefficient(double c) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", c);
  return buf;
}

}  // namespace

std::vector<PhysicalParameter> PhysicalParameters(const BaseParameterRequest& rq) {
  const robot::RobotDescription<double>& d = rq.description;
  std::vector<PhysicalParameter> out;
  auto add = [&out](std::string name, std::string symbol, Kind kind, std::vector<int> units, double value) {
    PhysicalParameter p;
    p.name = std::move(name);
    p.symbol = std::move(symbol);
    p.kind = kind;
    p.units = std::move(units);
    p.friction = IsFriction(kind);
    p.value = value;
    out.push_back(std::move(p));
  };
  add("body.mass_kg", "m_D", Kind::kBodyMass, {}, d.body.mass_kg);
  add("body.yaw_inertia_kgm2", "I3D", Kind::kBodyYawInertia, {}, d.body.yaw_inertia_kgm2);
  const int nu = static_cast<int>(d.units.size());
  std::vector<int> fixed_heading, slipping, shared_tire, own_tire;
  for (int u = 0; u < nu; ++u) {
    const auto& w = d.units[static_cast<std::size_t>(u)];
    if (robot::HasFixedHeading(w.type)) fixed_heading.push_back(u);
    if (w.type == robot::UnitType::kSlipping) slipping.push_back(u);
    const bool own = static_cast<std::size_t>(u) < rq.own_tire.size() && rq.own_tire[static_cast<std::size_t>(u)];
    (own ? own_tire : shared_tire).push_back(u);
  }
  const auto inertial_groups = Groups(fixed_heading, rq.tie_equal_units, [&d](int a, int b) {
    const auto &x = d.units[static_cast<std::size_t>(a)], &y = d.units[static_cast<std::size_t>(b)];
    return x.type == y.type && x.radius_m == y.radius_m && x.mass_kg == y.mass_kg &&
           x.spin_inertia_kgm2 == y.spin_inertia_kgm2 && x.yaw_inertia_kgm2 == y.yaw_inertia_kgm2;
  });
  for (const auto& g : inertial_groups) {
    const auto& w = d.units[static_cast<std::size_t>(g[0])];
    const std::string base = "wheels." + GroupName(d, g) + ".";
    add(base + "mass_kg", base + "mass_kg", Kind::kUnitMass, g, w.mass_kg);
    add(base + "spin_inertia_kgm2", base + "spin_inertia_kgm2", Kind::kUnitSpinInertia, g, w.spin_inertia_kgm2);
    add(base + "yaw_inertia_kgm2", base + "yaw_inertia_kgm2", Kind::kUnitYawInertia, g, w.yaw_inertia_kgm2);
  }
  if (d.load.present) {
    const auto& L = d.load;
    add("load.mass_kg", "m_E", Kind::kLoadMass, {}, L.mass_kg);
    add("load.mass_kg*load.arm_length_m", "m_E*z", Kind::kLoadFirstMoment, {}, L.mass_kg * L.arm_length_m);
    add("load.inertia_kgm2[0]", "I1E", Kind::kLoadInertia1, {}, L.inertia_kgm2[0]);
    add("load.inertia_kgm2[1]", "I2E", Kind::kLoadInertia2, {}, L.inertia_kgm2[1]);
    add("load.inertia_kgm2[2]", "I3E", Kind::kLoadInertia3, {}, L.inertia_kgm2[2]);
    add("load.mass_kg*load.arm_length_m^2", "m_E*z^2", Kind::kLoadSecondMoment, {},
        L.mass_kg * L.arm_length_m * L.arm_length_m);
    add("load.pivot_damping_Nms", "c_E", Kind::kLoadDamping, {}, L.pivot_damping_Nms);
  }
  if (!shared_tire.empty()) {
    const auto& t = d.units[static_cast<std::size_t>(shared_tire[0])].tire;
    add("tire.rolling_coefficient", "C_f", Kind::kTireRolling, shared_tire, t.rolling_coefficient);
    add("tire.speed_coefficient_s_per_m", "D_f", Kind::kTireSpeed, shared_tire, t.speed_coefficient_s_per_m);
  }
  for (int u : own_tire) {
    const auto& w = d.units[static_cast<std::size_t>(u)];
    const std::string base = "wheels." + w.name + ".tire.";
    add(base + "rolling_coefficient", base + "rolling_coefficient", Kind::kTireRolling, {u}, w.tire.rolling_coefficient);
    add(base + "speed_coefficient_s_per_m", base + "speed_coefficient_s_per_m", Kind::kTireSpeed, {u},
        w.tire.speed_coefficient_s_per_m);
  }
  const auto lateral_groups = Groups(slipping, rq.tie_equal_units, [&d](int a, int b) {
    const auto &x = d.units[static_cast<std::size_t>(a)].lateral, &y = d.units[static_cast<std::size_t>(b)].lateral;
    return x.coulomb_coefficient == y.coulomb_coefficient && x.viscous_Ns_per_m == y.viscous_Ns_per_m &&
           x.smoothing_speed_mps == y.smoothing_speed_mps;
  });
  for (const auto& g : lateral_groups) {
    const auto& l = d.units[static_cast<std::size_t>(g[0])].lateral;
    const std::string base = "wheels." + GroupName(d, g) + ".lateral_friction.";
    add(base + "coulomb_coefficient", base + "coulomb_coefficient", Kind::kLateralCoulomb, g, l.coulomb_coefficient);
    add(base + "viscous_Ns_per_m", base + "viscous_Ns_per_m", Kind::kLateralViscous, g, l.viscous_Ns_per_m);
  }
  return out;
}

Eigen::MatrixXd Regressor(const BaseParameterRequest& rq, std::uint64_t seed, int samples) {
  if (samples < 1) throw std::invalid_argument("base parameters: samples must be >= 1");
  const robot::RobotModel<double> model = robot::Assemble(rq.description);
  const int n = model.n;
  const std::vector<PhysicalParameter> params = PhysicalParameters(rq);
  const std::vector<Motion> motions = DrawMotions(n, seed, samples);
  const Eigen::Index rows = static_cast<Eigen::Index>(samples) * n;
  Eigen::MatrixXd Y = Eigen::MatrixXd::Zero(rows, static_cast<Eigen::Index>(params.size()));
  // Inertial and friction variables in chunks of kSlots.
  for (const bool friction : {false, true}) {
    std::vector<int> vars;
    for (int k = 0; k < static_cast<int>(params.size()); ++k) {
      const PhysicalParameter& p = params[static_cast<std::size_t>(k)];
      if (p.friction == friction && p.kind != Kind::kLoadSecondMoment) vars.push_back(k);
    }
    for (std::size_t start = 0; start < vars.size(); start += kSlots) {
      const std::vector<int> chunk(vars.begin() + static_cast<std::ptrdiff_t>(start),
                                   vars.begin() + static_cast<std::ptrdiff_t>(std::min(vars.size(), start + kSlots)));
      const Eigen::MatrixXd block = EvaluateChunk(rq.description, params, chunk, friction, motions, n);
      for (std::size_t s = 0; s < chunk.size(); ++s) Y.col(chunk[s]) = block.col(static_cast<Eigen::Index>(s));
    }
  }
  // m_E z^2 moves J1 and J2 together.
  int j1 = -1, j2 = -1, s2 = -1;
  for (int k = 0; k < static_cast<int>(params.size()); ++k) {
    const Kind kind = params[static_cast<std::size_t>(k)].kind;
    if (kind == Kind::kLoadInertia1) j1 = k;
    if (kind == Kind::kLoadInertia2) j2 = k;
    if (kind == Kind::kLoadSecondMoment) s2 = k;
  }
  if (s2 >= 0) Y.col(s2) = Y.col(j1) + Y.col(j2);
  return Y;
}

BaseParameterResult ComputeBaseParameters(const BaseParameterRequest& rq) {
  BaseParameterResult r;
  r.parameters = PhysicalParameters(rq);
  const Eigen::MatrixXd Y = Regressor(rq, rq.seed, rq.samples);
  const Eigen::Index p = Y.cols();
  r.rows = static_cast<int>(Y.rows());
  if (Y.rows() < p) {
    throw std::invalid_argument("base parameters: " + std::to_string(Y.rows()) + " regressor rows for " +
                                std::to_string(p) + " parameters: raise the samples");
  }
  // Zero columns: their scaled size (column norm times the parameter's value, or 1 where the value
  // is 0) negligible against the largest.
  Eigen::VectorXd norm(p), scaled(p);
  for (Eigen::Index k = 0; k < p; ++k) {
    norm[k] = Y.col(k).norm();
    const double v = std::abs(r.parameters[static_cast<std::size_t>(k)].value);
    scaled[k] = norm[k] * (v > 0 ? v : 1.0);
  }
  const double largest = scaled.maxCoeff();
  // Ordered Gram-Schmidt (two passes for orthogonality).
  Eigen::MatrixXd Q(Y.rows(), p);
  int rank = 0;
  std::vector<int> dependent;
  for (Eigen::Index k = 0; k < p; ++k) {
    if (!(scaled[k] > 1e-13 * largest)) {
      r.not_identifiable.push_back(static_cast<int>(k));
      continue;
    }
    Eigen::VectorXd v = Y.col(k) / norm[k];
    for (int pass = 0; pass < 2; ++pass) v -= Q.leftCols(rank) * (Q.leftCols(rank).transpose() * v);
    const double left = v.norm();
    if (left > rq.rank_tolerance) {
      Q.col(rank++) = v / left;
      r.lead.push_back(static_cast<int>(k));
    } else {
      dependent.push_back(static_cast<int>(k));
    }
  }
  // Y_d = Y_b K, by QR of the norm-scaled kept columns.
  const Eigen::Index nb = rank;
  Eigen::MatrixXd Yb(Y.rows(), nb);
  for (Eigen::Index i = 0; i < nb; ++i) Yb.col(i) = Y.col(r.lead[static_cast<std::size_t>(i)]) / norm[r.lead[static_cast<std::size_t>(i)]];
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Yb);
  r.base_map = Eigen::MatrixXd::Zero(nb, p);
  for (Eigen::Index i = 0; i < nb; ++i) r.base_map(i, r.lead[static_cast<std::size_t>(i)]) = 1;
  for (int k : dependent) {
    const Eigen::VectorXd x = qr.solve(Eigen::VectorXd(Y.col(k)));
    bool absorbed = false;
    for (Eigen::Index i = 0; i < nb; ++i) {
      // Term i of column k, relative to the column: below 1e-9 it is rounding, not structure.
      if (std::abs(x[i]) <= 1e-9 * norm[k]) continue;
      r.base_map(i, k) = x[i] / norm[r.lead[static_cast<std::size_t>(i)]];
      absorbed = true;
    }
    if (absorbed) r.only_in_combination.push_back(k);
  }
  for (Eigen::Index i = 0; i < nb; ++i) {
    BaseParameter b;
    const int lead = r.lead[static_cast<std::size_t>(i)];
    b.name = "base." + r.parameters[static_cast<std::size_t>(lead)].name;
    b.terms.push_back({lead, 1.0});
    for (Eigen::Index k = 0; k < p; ++k)
      if (k != lead && r.base_map(i, k) != 0) b.terms.push_back({static_cast<int>(k), r.base_map(i, k)});
    for (const BaseTerm& t : b.terms) {
      const std::string& name = r.parameters[static_cast<std::size_t>(t.parameter)].name;
      b.value += t.coefficient * r.parameters[static_cast<std::size_t>(t.parameter)].value;
      if (b.expression.empty()) {
        b.expression = name;
      } else {
        const double c = t.coefficient;
        b.expression += (c < 0 ? " - " : " + ") + (std::abs(c) == 1 ? "" : FormatCoefficient(std::abs(c)) + " ") + name;
      }
    }
    r.base.push_back(std::move(b));
  }
  return r;
}

}  // namespace wmrid::id
