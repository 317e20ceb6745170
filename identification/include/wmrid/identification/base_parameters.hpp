// Base (identifiable) parameters of any robot description, computed from the generic model's
// regressor instead of written by hand (DESIGN.md §10).
//
// The equations of motion in the independent speeds (models/robot/regressor.hpp),
//   need(q, u, u_dot; theta) = generalised motor force  (zero on the speeds no motor acts on),
// are linear in the inertial parameters when the friction is left out: the body's mass and yaw
// inertia, each fixed-heading wheel's mass, spin and yaw inertia, and the load's mass m_E, first
// moment m_E z, inertias I1E, I2E, I3E, second moment m_E z^2 and pivot damping. (The load's arm z
// enters only through m_E z and m_E z^2; m_E z^2 is a parameter of its own, and the computation
// finds that it never appears apart from I1E and I2E.) The friction parameters (the tire's C_f and
// D_f of Eq. 3.8, shared or per unit; a slipping wheel's lateral mu and viscous c) enter through
// the wheel loads; their columns are the local sensitivities at the description's values.
//
//   Y = d need / d theta   stacked over random motions (q, u, u_dot), fixed seed,
//
// inertial columns with the friction coefficients set to zero (so they are exact: the friction's
// dependence on the masses through the loads, of relative size C_f, is not used to tell masses
// apart), friction columns at the description's friction. Each column by ceres::Jet through the
// generic model. Then, in the parameters' order (body, wheels in the file's order, load, friction:
// the first parameter of a group of dependent ones names it), a column is independent when its
// part orthogonal to the columns kept before it exceeds `rank_tolerance` of its norm (ordered
// Gram-Schmidt: the QR of Y without pivoting, the rank decided column by column). Every dependent
// column is a combination of the kept ones, Y_d = Y_b K, so the model sees only
//   beta = theta_b + K theta_d        (Y theta = Y_b beta for every theta),
// one base parameter per kept column, written as its physical parameters with coefficients. A
// parameter whose column is zero is not identifiable at all. For CONCIC III with symmetric wheels
// this gives M11 = m_D + 2 m_w + 2 I2w / r^2 + m_E and M22 = I3D + 2 b^2 (m_w + I2w / r^2) + 2 I1w
// + I3E, m_E z, I1E + m_E z^2 (DESIGN.md §3's base set, with the load's mass and I3E where M11 and
// M22 carry them), I2E - I3E + m_E z^2 (M22's sin^2 zeta term and D2, D3; the hand-written set holds
// I2E and I3E at the reference), the pivot damping, C_f and D_f.
//
// Units whose inertial values (type, radius, mass, spin and yaw inertia) are equal in the
// description share one set of parameters when `tie_equal_units` (named wheels.{a,b}.mass_kg):
// the old schema's one wheel.*; otherwise every unit has its own, and a left-right difference is a
// base parameter of its own (it couples u1 and u6). Slipping units' lateral friction ties the same
// way; the tire friction is shared by the units that use the description's top-level tire section
// and per unit for those with their own (RobotFile::own_tire).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "wmrid/models/robot/description.hpp"

namespace wmrid::id {

// One physical parameter (or a group of tied ones) the base parameters are written in.
struct PhysicalParameter {
  enum class Kind {
    kBodyMass, kBodyYawInertia, kUnitMass, kUnitSpinInertia, kUnitYawInertia,
    kLoadMass, kLoadFirstMoment, kLoadInertia1, kLoadInertia2, kLoadInertia3, kLoadSecondMoment, kLoadDamping,
    kTireRolling, kTireSpeed, kLateralCoulomb, kLateralViscous
  };
  std::string name;        // dotted: body.mass_kg, wheels.{left,right}.spin_inertia_kgm2, tire.rolling_coefficient
  std::string symbol;      // the thesis's symbol where there is one (m_D, I2w, m_E*z^2, C_f), else the name
  Kind kind = Kind::kBodyMass;
  std::vector<int> units;  // units it applies to (tied or shared: several)
  bool friction = false;   // column is the local sensitivity at the description's values
  double value = 0;        // in the description
};

struct BaseTerm {
  int parameter = -1;      // index into BaseParameterResult::parameters
  double coefficient = 0;
};

struct BaseParameter {
  std::string name;              // "base." + the name of the parameter that leads it
  std::vector<BaseTerm> terms;   // the lead first (coefficient 1), then those it absorbs
  std::string expression;        // e.g. "body.mass_kg + 2 wheels.{left,right}.mass_kg + ..."
  double value = 0;              // sum of coefficient * value in the description
};

struct BaseParameterRequest {
  robot::RobotDescription<double> description;
  std::vector<bool> own_tire;    // per unit: its own tire section (RobotFile::own_tire); empty: all shared
  bool tie_equal_units = true;   // see the header
  int samples = 40;              // random motions; rows = samples x independent speeds
  std::uint64_t seed = 1;
  double rank_tolerance = 1e-8;  // relative part of a column outside the span of those before it
};

struct BaseParameterResult {
  std::vector<PhysicalParameter> parameters;  // in priority order
  std::vector<BaseParameter> base;            // one per independent column, in the same order
  std::vector<int> lead;                      // parameter index leading each base parameter
  std::vector<int> not_identifiable;          // parameters whose column is zero
  std::vector<int> only_in_combination;       // parameters absorbed into a base parameter
  // beta = base_map * theta (base x parameters): Y = Y(:, lead) * base_map.
  Eigen::MatrixXd base_map;
  int rows = 0;                               // regressor rows used
};

// The physical parameters of a description, in priority order (see the header).
std::vector<PhysicalParameter> PhysicalParameters(const BaseParameterRequest& rq);

// The regressor (samples x independent speeds rows, one column per PhysicalParameters entry) over
// `samples` random motions drawn from `seed`. Throws std::invalid_argument for a description the
// model cannot assemble.
Eigen::MatrixXd Regressor(const BaseParameterRequest& rq, std::uint64_t seed, int samples);

// The base parameters (see the header). Throws std::invalid_argument as Regressor does, or when
// the samples give fewer rows than parameters.
BaseParameterResult ComputeBaseParameters(const BaseParameterRequest& rq);

// The description whose base parameters take the values beta (r.base.size() of them): the
// parameters a base parameter absorbs stay at `ref`, its lead takes the rest,
//   theta_lead(i) = beta_i - sum_{k != lead(i)} base_map(i, k) theta_ref(k),
// tied units move together, and the load is set through (m_E, m_E z, J1 = I1E + m_E z^2,
// J2 = I2E + m_E z^2, I3E) so that m_E z^2 follows the first moment. Smooth in beta (Ceres Jets).
template <typename T>
robot::RobotDescription<T> DescriptionFromBase(const BaseParameterResult& r, const robot::RobotDescription<double>& ref,
                                               const T* beta) {
  using Kind = PhysicalParameter::Kind;
  const std::size_t np = r.parameters.size();
  std::vector<T> theta(np);
  for (std::size_t k = 0; k < np; ++k) theta[k] = T(r.parameters[k].value);
  for (std::size_t i = 0; i < r.lead.size(); ++i) {
    T v = beta[i];
    for (std::size_t k = 0; k < np; ++k) {
      if (static_cast<int>(k) == r.lead[i]) continue;
      const double c = r.base_map(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k));
      if (c != 0) v -= T(c * r.parameters[k].value);
    }
    theta[static_cast<std::size_t>(r.lead[i])] = v;
  }
  robot::RobotDescription<T> d = ref.template Cast<T>();
  T mE(ref.load.mass_kg), F(ref.load.mass_kg * ref.load.arm_length_m), I1(ref.load.inertia_kgm2[0]),
      I2(ref.load.inertia_kgm2[1]), I3(ref.load.inertia_kgm2[2]);
  T S(ref.load.mass_kg * ref.load.arm_length_m * ref.load.arm_length_m);
  for (std::size_t k = 0; k < np; ++k) {
    const PhysicalParameter& p = r.parameters[k];
    const T& v = theta[k];
    switch (p.kind) {
      case Kind::kBodyMass: d.body.mass_kg = v; break;
      case Kind::kBodyYawInertia: d.body.yaw_inertia_kgm2 = v; break;
      case Kind::kUnitMass: for (int u : p.units) d.units[static_cast<std::size_t>(u)].mass_kg = v; break;
      case Kind::kUnitSpinInertia: for (int u : p.units) d.units[static_cast<std::size_t>(u)].spin_inertia_kgm2 = v; break;
      case Kind::kUnitYawInertia: for (int u : p.units) d.units[static_cast<std::size_t>(u)].yaw_inertia_kgm2 = v; break;
      case Kind::kLoadMass: mE = v; break;
      case Kind::kLoadFirstMoment: F = v; break;
      case Kind::kLoadInertia1: I1 = v; break;
      case Kind::kLoadInertia2: I2 = v; break;
      case Kind::kLoadInertia3: I3 = v; break;
      case Kind::kLoadSecondMoment: S = v; break;
      case Kind::kLoadDamping: d.load.pivot_damping_Nms = v; break;
      case Kind::kTireRolling: for (int u : p.units) d.units[static_cast<std::size_t>(u)].tire.rolling_coefficient = v; break;
      case Kind::kTireSpeed:
        for (int u : p.units) d.units[static_cast<std::size_t>(u)].tire.speed_coefficient_s_per_m = v;
        break;
      case Kind::kLateralCoulomb:
        for (int u : p.units) d.units[static_cast<std::size_t>(u)].lateral.coulomb_coefficient = v;
        break;
      case Kind::kLateralViscous: for (int u : p.units) d.units[static_cast<std::size_t>(u)].lateral.viscous_Ns_per_m = v; break;
    }
  }
  if (ref.load.present) {
    const T J1 = I1 + S, J2 = I2 + S;
    d.load.mass_kg = mE;
    d.load.arm_length_m = F / mE;
    d.load.inertia_kgm2[0] = J1 - F * F / mE;
    d.load.inertia_kgm2[1] = J2 - F * F / mE;
    d.load.inertia_kgm2[2] = I3;
  }
  return d;
}

}  // namespace wmrid::id
