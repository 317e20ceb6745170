#include "wmrid/identification/parameters.hpp"

#include <set>
#include <stdexcept>

namespace wmrid::id {
namespace {

// Scalar schema slot of `name` in ForEachPhysical order, or -1; *count gets the element count.
int SlotOf(const std::string& name, int* count, Domain* domain) {
  RobotParams<double> p{};
  int slot = 0, found = -1;
  ForEachPhysical(p, [&](const char* n, double*, int c, Domain d) {
    if (found < 0 && name == n) {
      found = slot;
      *count = c;
      *domain = d;
    }
    slot += c;
  });
  return found;
}

int BaseOf(const std::string& name) {
  for (int i = 0; i < kBaseCount; ++i)
    if (name == kBaseNames[i]) return i;
  return -1;
}

double BaseValue(const RobotParams<double>& p, int base) {
  switch (base) {
    case kBaseEffectiveMass: return EffectiveMass(p);
    case kBaseEffectiveYaw: return EffectiveYawInertia(p);
    case kBaseLoadFirstMoment: return LoadFirstMoment(p);
    default: return LoadSwingInertia(p);
  }
}

}  // namespace

bool IsKnownName(const std::string& name) {
  int count = 0;
  Domain d{};
  return BaseOf(name) >= 0 || (SlotOf(name, &count, &d) >= 0 && count == 1);
}

bool ValueOf(const RobotParams<double>& p, const std::string& name, double* value) {
  const int base = BaseOf(name);
  if (base >= 0) {
    *value = BaseValue(p, base);
    return true;
  }
  bool found = false;
  ForEachPhysical(p, [&](const char* n, const double* v, int c, Domain) {
    if (!found && c == 1 && name == n) {
      *value = v[0];
      found = true;
    }
  });
  return found;
}

ParamTable::ParamTable(const RobotParams<double>& reference, const std::vector<ParamSpec>& specs,
                       Distribution distribution)
    : reference_(reference), distribution_(distribution) {
  std::set<std::string> seen;
  for (const ParamSpec& s : specs) {
    if (!seen.insert(s.name).second) throw std::invalid_argument("parameter '" + s.name + "' is listed twice");
    Entry e;
    e.name = s.name;
    e.status = s.status;
    e.base = BaseOf(s.name);
    if (e.base < 0) {
      int count = 0;
      e.slot = SlotOf(s.name, &count, &e.domain);
      if (e.slot < 0) throw std::invalid_argument("unknown parameter '" + s.name + "'");
      if (count != 1) throw std::invalid_argument("parameter '" + s.name + "' is a vector: name a scalar");
    } else {
      e.domain = Domain{1e-6, 1e5};  // masses and inertias: positive
    }
    // Divisions in the mapping: the load mass and the wheel radius stay away from zero.
    if (s.name == "load.mass_kg") e.domain.lower = std::max(e.domain.lower, 1e-3);
    ValueOf(reference_, s.name, &e.reference);
    e.value = s.value.value_or(e.reference);
    if (s.status == ParamStatus::kPrior) {
      if (!(s.prior_std > 0) || !std::isfinite(s.prior_std))
        throw std::invalid_argument("parameter '" + s.name + "': a prior needs std > 0");
      e.prior_mean = e.value;
      e.prior_std = s.prior_std;
    }
    if (!e.domain.Contains(e.value))
      throw std::invalid_argument("parameter '" + s.name + "': value " + std::to_string(e.value) +
                                  " outside its domain [" + std::to_string(e.domain.lower) + ", " +
                                  std::to_string(e.domain.upper) + "]");
    entries_.push_back(e);
  }
  Index();
}

void ParamTable::Index() {
  int slots = 0;
  RobotParams<double> p{};
  ForEachPhysical(p, [&](const char*, double*, int c, Domain) { slots += c; });
  slot_entry_.assign(static_cast<std::size_t>(slots), -1);
  for (int& b : base_entry_) b = -1;
  estimated_.clear();
  for (std::size_t e = 0; e < entries_.size(); ++e) {
    const Entry& en = entries_[e];
    if (en.slot >= 0) slot_entry_[static_cast<std::size_t>(en.slot)] = static_cast<int>(e);
    if (en.base >= 0) base_entry_[en.base] = static_cast<int>(e);
    if (en.status != ParamStatus::kFixed) estimated_.push_back(static_cast<int>(e));
  }
}

std::vector<double> ParamTable::InitialValues() const {
  std::vector<double> x;
  for (int e : estimated_) x.push_back(entries_[static_cast<std::size_t>(e)].value);
  return x;
}

ParamTable ParamTable::WithFixed(const std::string& name, double value) const {
  ParamTable t = *this;
  for (Entry& e : t.entries_) {
    if (e.name == name) {
      e.status = ParamStatus::kFixed;
      e.value = value;
    }
  }
  t.Index();
  return t;
}

}  // namespace wmrid::id
