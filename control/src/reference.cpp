#include "wmrid/control/reference.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/error.hpp"

namespace wmrid {
namespace {

bool EndsWith(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  std::string tail = s.substr(s.size() - suffix.size());
  std::transform(tail.begin(), tail.end(), tail.begin(), [](unsigned char c) { return std::tolower(c); });
  return tail == suffix;
}

// Cubic Hermite on [0, h] at fraction a of the interval, values y0, y1 and slopes m0, m1.
double Hermite(double y0, double m0, double y1, double m1, double h, double a) {
  const double a2 = a * a, a3 = a2 * a;
  return (2 * a3 - 3 * a2 + 1) * y0 + (a3 - 2 * a2 + a) * h * m0 + (-2 * a3 + 3 * a2) * y1 +
         (a3 - a2) * h * m1;
}

}  // namespace

Reference::Reference(Trajectory trajectory)
    : name_(trajectory.name()), load_(trajectory.load()), duration_s_(trajectory.duration_s()),
      trajectory_(std::move(trajectory)) {}

Reference::Reference(std::string name, std::vector<DesiredState> rows, LoadSpec load)
    : name_(std::move(name)), load_(load), rows_(std::move(rows)) {
  if (rows_.size() < 2) throw std::invalid_argument("Reference: at least 2 rows are needed");
  dt_ = rows_[1].t_s - rows_[0].t_s;
  if (!(dt_ > 0) || !std::isfinite(dt_) || rows_[0].t_s != 0.0) {
    throw std::invalid_argument("Reference: rows must start at t = 0 with a positive step");
  }
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    if (std::abs(rows_[i].t_s - static_cast<double>(i) * dt_) > 1e-6 * dt_ * static_cast<double>(i + 1)) {
      throw std::invalid_argument("Reference: rows must be uniformly spaced in time");
    }
  }
  duration_s_ = rows_.back().t_s;
}

DesiredState Reference::At(double t_s) const {
  if (!std::isfinite(t_s)) throw std::invalid_argument("Reference::At: time is not finite");
  if (trajectory_) return Evaluate(*trajectory_, t_s);
  DesiredState d;
  d.t_s = t_s;
  if (t_s <= 0) {
    const DesiredState& f = rows_.front();
    d.x_m = f.x_m;
    d.y_m = f.y_m;
    d.s_m = f.s_m;
    d.psi_rad = f.psi_rad;
    return d;
  }
  if (t_s >= duration_s_) {
    const DesiredState& e = rows_.back();
    d.s_m = e.s_m;
    d.psi_rad = e.psi_rad;
    d.x_m = e.x_m;
    d.y_m = e.y_m;
    return d;
  }
  const std::size_t i = std::min(rows_.size() - 2, static_cast<std::size_t>(t_s / dt_));
  const DesiredState& a = rows_[i];
  const DesiredState& b = rows_[i + 1];
  const double f = (t_s - a.t_s) / dt_;
  d.s_m = Hermite(a.s_m, a.u1_mps, b.s_m, b.u1_mps, dt_, f);
  d.psi_rad = Hermite(a.psi_rad, a.u6_radps, b.psi_rad, b.u6_radps, dt_, f);
  d.u1_mps = Hermite(a.u1_mps, a.du1_mps2, b.u1_mps, b.du1_mps2, dt_, f);
  d.u6_radps = Hermite(a.u6_radps, a.du6_radps2, b.u6_radps, b.du6_radps2, dt_, f);
  d.du1_mps2 = a.du1_mps2 + f * (b.du1_mps2 - a.du1_mps2);
  d.du6_radps2 = a.du6_radps2 + f * (b.du6_radps2 - a.du6_radps2);
  d.x_m = a.x_m + f * (b.x_m - a.x_m);
  d.y_m = a.y_m + f * (b.y_m - a.y_m);
  return d;
}

Reference ReadReferenceCsv(const std::string& path) {
  DesiredTable t = ReadDesiredTable(path);
  return Reference(std::move(t.name), std::move(t.rows), t.load);
}

Reference LoadReference(const std::string& name_or_path) {
  for (const std::string& n : PresetNames()) {
    if (n == name_or_path) return Reference(MakePreset(n));
  }
  if (EndsWith(name_or_path, ".csv")) return ReadReferenceCsv(name_or_path);
  if (EndsWith(name_or_path, ".yaml") || EndsWith(name_or_path, ".yml") || EndsWith(name_or_path, ".json")) {
    return Reference(ReadTrajectorySpec(name_or_path));
  }
  return Reference(MakePreset(name_or_path));  // throws, listing the valid names
}

void ApplyLoad(const LoadSpec& load, RobotConfig* config) {
  LoadParams<double>& l = config->physical.load;
  l.present = load.present;
  if (!load.present) return;
  if (l.mass_kg > 0) {
    const double ratio = load.mass_kg / l.mass_kg;
    for (double& i : l.inertia_kgm2) i *= ratio;
  }
  l.mass_kg = load.mass_kg;
  l.arm_length_m = load.arm_length_m;
  l.pivot_height_m = load.pivot_height_m;
}

int RunSamples(double duration_s, double period_s, double settle_s) {
  if (!(period_s > 0) || !(duration_s >= 0) || !(settle_s >= 0)) {
    throw std::invalid_argument("RunSamples: need a positive period and non-negative durations");
  }
  const double n = std::ceil((duration_s + settle_s) / period_s - 1e-9) + 1;
  if (!(n <= kMaxRunSamples)) {
    char b[320];
    std::snprintf(b, sizeof b,
                  "a run of %.6g s (trajectory) + %.6g s (settling) at a period of %.6g s would have %.3g samples "
                  "(about %.3g GB in memory), more than the limit of %.0f samples",
                  duration_s, settle_s, period_s, n, n * 1e3 / 1e9, kMaxRunSamples);
    throw std::invalid_argument(b);
  }
  return static_cast<int>(std::ceil((duration_s + settle_s) / period_s - 1e-9)) + 1;
}

}  // namespace wmrid
