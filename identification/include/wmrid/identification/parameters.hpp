// The named-parameter table of an identification: which parameters Ceres estimates, how they map
// onto RobotParams<T>, their bounds (from the schema domains, models/params.hpp) and priors.
//
// Names are the schema's scalar dotted names (ForEachPhysical, count 1) or the base combinations
// of DESIGN.md §3, which the logged currents can determine where the physical parameters cannot:
//   base.effective_mass_kg           M11 without load = m_D + 2 (m_w + I2w / r^2)
//   base.effective_yaw_inertia_kgm2  M22 without load = I3D + 2 b^2 (m_w + I2w / r^2) + 2 I1w
//   base.load_first_moment_kgm       F = m_E z
//   base.load_swing_inertia_kgm2     J = I1E + m_E z^2
// Mapping (Make): the reference parameters (--params with the calibration on top), then every
// physical entry, then every base entry distributed over the physical parameters it sums:
//   Distribution::kScale  M11: m_D, m_w, I2w scaled by one factor; M22: with the masses already
//                         set, I3D and I1w scaled by one factor (ratios stay as in --params);
//   Distribution::kBody   the body absorbs the difference (m_D, I3D), wheels stay at --params;
//   load                  z = F / m_E, I1E = J - m_E z^2 (I2E, I3E stay at --params).
// A base name not in the table follows from the physical ones. The mapping is smooth in the
// estimated values, so Ceres differentiates through it (it is templated on the scalar).
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "wmrid/models/dynamics.hpp"
#include "wmrid/models/params.hpp"

namespace wmrid::id {

enum class ParamStatus { kFree, kFixed, kPrior };
enum class Distribution { kScale, kBody };

// The base names, in the order Make applies them.
enum BaseId { kBaseEffectiveMass = 0, kBaseEffectiveYaw = 1, kBaseLoadFirstMoment = 2, kBaseLoadSwingInertia = 3 };
inline constexpr int kBaseCount = 4;
inline const char* const kBaseNames[kBaseCount] = {"base.effective_mass_kg", "base.effective_yaw_inertia_kgm2",
                                                   "base.load_first_moment_kgm", "base.load_swing_inertia_kgm2"};
// Derived and reported, never a parameter: omega0 = sqrt(g F / J).
inline constexpr const char* kPendulumFrequencyName = "base.load_pendulum_frequency_radps";

// One line of a config's `parameters` map.
struct ParamSpec {
  std::string name;
  ParamStatus status = ParamStatus::kFree;
  std::optional<double> value;  // initial (free), held (fixed) or prior mean; unset: from --params
  double prior_std = 0;         // kPrior only, > 0
};

// The base value of `name` (a base name or a scalar physical name) in `p`; false if unknown.
bool ValueOf(const RobotParams<double>& p, const std::string& name, double* value);
bool IsKnownName(const std::string& name);

class ParamTable {
 public:
  struct Entry {
    std::string name;
    int slot = -1;            // index of the scalar in ForEachPhysical order, or -1
    int base = -1;            // BaseId, or -1
    ParamStatus status = ParamStatus::kFree;
    double value = 0;         // initial / fixed value
    double reference = 0;     // value in the reference parameters (--params + calibration)
    double prior_mean = 0, prior_std = 0;
    Domain domain{-INFINITY, INFINITY};
  };

  // Throws std::invalid_argument naming an unknown or duplicated name, a non-scalar schema name,
  // a prior without a positive std, or a value outside its domain.
  ParamTable(const RobotParams<double>& reference, const std::vector<ParamSpec>& specs, Distribution distribution);

  const RobotParams<double>& reference() const { return reference_; }
  const std::vector<Entry>& entries() const { return entries_; }
  Distribution distribution() const { return distribution_; }
  // Entries Ceres estimates (free or with a prior), in table order.
  const std::vector<int>& estimated() const { return estimated_; }
  int num_estimated() const { return static_cast<int>(estimated_.size()); }
  std::vector<double> InitialValues() const;

  // The same table with `name` fixed at `value`.
  ParamTable WithFixed(const std::string& name, double value) const;
  // The same table over other reference parameters (the values of the parameters it holds, such
  // as a drive constant moved by its calibration's sigma); the entries stay as they are.
  ParamTable WithReference(const RobotParams<double>& reference) const {
    ParamTable t = *this;
    t.reference_ = reference;
    return t;
  }

  // Robot parameters for the estimated values x (num_estimated() of them); load.present as given.
  template <typename T>
  RobotParams<T> Make(const T* x, bool load_present) const;

 private:
  ParamTable() = default;
  void Index();
  RobotParams<double> reference_;
  std::vector<Entry> entries_;
  std::vector<int> estimated_;
  std::vector<int> slot_entry_;  // ForEachPhysical scalar slot -> entry, or -1
  int base_entry_[kBaseCount] = {-1, -1, -1, -1};
  Distribution distribution_ = Distribution::kScale;
};

template <typename T>
RobotParams<T> ParamTable::Make(const T* x, bool load_present) const {
  RobotParams<T> p = reference_.Cast<T>();
  p.load.present = load_present;
  std::vector<T> val(entries_.size());
  for (std::size_t e = 0; e < entries_.size(); ++e) val[e] = T(entries_[e].value);
  for (std::size_t j = 0; j < estimated_.size(); ++j) val[static_cast<std::size_t>(estimated_[j])] = x[j];
  int slot = 0;
  ForEachPhysical(p, [&](const char*, T* v, int n, Domain) {
    for (int j = 0; j < n; ++j, ++slot) {
      const int e = slot_entry_[static_cast<std::size_t>(slot)];
      if (e >= 0) v[j] = val[static_cast<std::size_t>(e)];
    }
  });
  const T& r = p.geometry.wheel_radius_m;
  const T& b = p.geometry.half_track_m;
  if (base_entry_[kBaseEffectiveMass] >= 0) {
    const T target = val[static_cast<std::size_t>(base_entry_[kBaseEffectiveMass])];
    if (distribution_ == Distribution::kScale) {
      const T k = target / EffectiveMass(p);
      p.body.mass_kg *= k;
      p.wheel.mass_kg *= k;
      p.wheel.spin_inertia_kgm2 *= k;
    } else {
      p.body.mass_kg = target - T(2) * (p.wheel.mass_kg + p.wheel.spin_inertia_kgm2 / (r * r));
    }
  }
  if (base_entry_[kBaseEffectiveYaw] >= 0) {
    const T target = val[static_cast<std::size_t>(base_entry_[kBaseEffectiveYaw])];
    const T wheels = T(2) * b * b * (p.wheel.mass_kg + p.wheel.spin_inertia_kgm2 / (r * r));
    if (distribution_ == Distribution::kScale) {
      const T k = (target - wheels) / (p.body.yaw_inertia_kgm2 + T(2) * p.wheel.yaw_inertia_kgm2);
      p.body.yaw_inertia_kgm2 *= k;
      p.wheel.yaw_inertia_kgm2 *= k;
    } else {
      p.body.yaw_inertia_kgm2 = target - wheels - T(2) * p.wheel.yaw_inertia_kgm2;
    }
  }
  const int ef = base_entry_[kBaseLoadFirstMoment], ej = base_entry_[kBaseLoadSwingInertia];
  if (ef >= 0 || ej >= 0) {
    const T& mE = p.load.mass_kg;
    const T F = ef >= 0 ? val[static_cast<std::size_t>(ef)] : mE * p.load.arm_length_m;
    const T J = ej >= 0 ? val[static_cast<std::size_t>(ej)]
                        : p.load.inertia_kgm2[0] + mE * p.load.arm_length_m * p.load.arm_length_m;
    p.load.arm_length_m = F / mE;
    p.load.inertia_kgm2[0] = J - F * F / mE;
  }
  return p;
}

}  // namespace wmrid::id
