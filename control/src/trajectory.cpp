#include "wmrid/control/trajectory.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "wmrid/datasets/error.hpp"

namespace wmrid {
namespace {

// Arc length by composite 8-point Gauss-Legendre: the integrand sqrt(1 + y'^2) is analytic and
// y' is at most 1.875 y_l / x_l, so 32 panels are exact to rounding for any sensible lane change.
constexpr int kPanels = 32;
constexpr std::array<double, 4> kGaussNode = {0.1834346424956498, 0.5255324099163290,
                                              0.7966664774136267, 0.9602898564975363};
constexpr std::array<double, 4> kGaussWeight = {0.3626837833783620, 0.3137066458778873,
                                                0.2223810344533745, 0.1012285362903763};

// Slope of the lazy-S, dy/dx, at chi = x / x_l.
double Slope(const TrajectorySegment& g, double chi) {
  const double one_minus = 1.0 - chi;
  return g.lateral_offset_m / g.along_m * 30.0 * chi * chi * one_minus * one_minus;
}

// Integral of sqrt(1 + y'^2) over [x_a, x_b] (metres along the lane, segment-local).
double ArcLength(const TrajectorySegment& g, double x_a, double x_b) {
  if (g.lateral_offset_m == 0.0) return x_b - x_a;
  const double half = 0.5 * (x_b - x_a);
  const double mid = 0.5 * (x_a + x_b);
  double sum = 0.0;
  for (std::size_t i = 0; i < kGaussNode.size(); ++i) {
    for (const double sign : {-1.0, 1.0}) {
      const double p = Slope(g, (mid + sign * half * kGaussNode[i]) / g.along_m);
      sum += kGaussWeight[i] * std::sqrt(1.0 + p * p);
    }
  }
  return half * sum;
}

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("Trajectory: " + what);
}

std::string Num(double v) {
  if (std::isnan(v)) return "NaN";
  std::ostringstream os;
  os << v;
  return os.str();
}

// Time law chi(tau) and its first three derivatives in tau.
struct TimeLaw {
  double chi, dchi, ddchi, dddchi;
};

TimeLaw EvalTimeLaw(double c1, double c3, double c4, double c5, double tau) {
  const double t2 = tau * tau;
  return {tau * (c1 + t2 * (c3 + tau * (c4 + tau * c5))),
          c1 + t2 * (3.0 * c3 + tau * (4.0 * c4 + tau * 5.0 * c5)),
          tau * (6.0 * c3 + tau * (12.0 * c4 + tau * 20.0 * c5)),
          6.0 * c3 + tau * (24.0 * c4 + tau * 60.0 * c5)};
}

}  // namespace

Trajectory::Trajectory(std::string name, std::vector<TrajectorySegment> segments, LoadSpec load)
    : name_(std::move(name)), segments_(std::move(segments)), load_(load) {
  Require(!segments_.empty(), "'" + name_ + "' has no segments");
  if (load_.present) {
    Require(std::isfinite(load_.mass_kg) && load_.mass_kg > 0.0, "load mass_kg must be > 0");
    Require(std::isfinite(load_.arm_length_m) && load_.arm_length_m > 0.0,
            "load arm_length_m must be > 0");
    Require(std::isfinite(load_.pivot_height_m), "load pivot_height_m must be finite");
  }
  // Speeds must join to this relative precision; a spec that writes 0.4286 for 3 m / 7 s passes.
  constexpr double kSpeedJoinTol = 1e-6;
  constexpr double kMinSegmentDuration_s = 1e-3;
  double t0 = 0.0, x0 = 0.0, y0 = 0.0, s0 = 0.0;
  for (std::size_t k = 0; k < segments_.size(); ++k) {
    const TrajectorySegment& g = segments_[k];
    const std::string at = "segment " + std::to_string(k) + ": ";
    Require(std::isfinite(g.along_m) && g.along_m > 0.0, at + "along_m must be finite and > 0");
    Require(std::isfinite(g.duration_s) && g.duration_s > 0.0,
            at + "duration_s must be finite and > 0");
    // Shorter than a millisecond (a hundredth of the 10 Hz control period) no controller can
    // follow, and along / duration^2 overflows long before duration reaches the smallest double.
    Require(g.duration_s >= kMinSegmentDuration_s,
            at + "duration_s " + Num(g.duration_s) + " is shorter than " + Num(kMinSegmentDuration_s) + " s");
    Require(std::isfinite(g.along_m / (g.duration_s * g.duration_s)) && std::isfinite(t0 + g.duration_s) &&
                std::isfinite(x0 + g.along_m) && std::isfinite(y0 + g.lateral_offset_m),
            at + "the path or its acceleration is not finite (" + Num(g.along_m) + " m in " + Num(g.duration_s) + " s)");
    Require(std::isfinite(g.lateral_offset_m), at + "lateral_offset_m must be finite");
    Require(std::isfinite(g.start_speed_mps) && g.start_speed_mps >= 0.0,
            at + "start_speed_mps must be finite and >= 0");
    Require(std::isfinite(g.end_speed_mps) && g.end_speed_mps >= 0.0,
            at + "end_speed_mps must be finite and >= 0");
    if (k == 0) {
      Require(g.start_speed_mps == 0.0, "the first segment must start at rest");
    } else {
      const double v_prev = segments_[k - 1].end_speed_mps;
      Require(std::abs(v_prev - g.start_speed_mps) <= kSpeedJoinTol * std::max(1.0, v_prev),
              at + "starts at " + Num(g.start_speed_mps) + " m/s but segment " +
                  std::to_string(k - 1) + " ends at " + Num(v_prev) + " m/s");
    }
    if (k + 1 == segments_.size()) {
      Require(g.end_speed_mps == 0.0, "the last segment must end at rest");
    }

    Piece p;
    p.t0_s = t0;
    p.x0_m = x0;
    p.y0_m = y0;
    p.s0_m = s0;
    // Eq. 5.12 and the closed-form solution of Eq. 5.13 (derivation in the header).
    const double chi0 = g.duration_s / g.along_m * g.start_speed_mps;
    const double chi1 = g.duration_s / g.along_m * g.end_speed_mps;
    const double a = chi1 - chi0, b = 1.0 - chi0;
    p.c1 = chi0;
    p.c3 = 10.0 * b - 4.0 * a;
    p.c4 = 7.0 * a - 15.0 * b;
    p.c5 = 6.0 * b - 3.0 * a;
    // A quintic asked to cover too little or too much distance for its speeds runs backwards
    // for part of the time; the heading would not follow, so reject it.
    constexpr int kReversalChecks = 2000;
    for (int i = 0; i <= kReversalChecks; ++i) {
      const double dchi = EvalTimeLaw(p.c1, p.c3, p.c4, p.c5, double(i) / kReversalChecks).dchi;
      Require(dchi >= -1e-12,
              at + "its time law reverses along the path (" + Num(g.along_m) + " m in " +
                  Num(g.duration_s) + " s from " + Num(g.start_speed_mps) + " to " +
                  Num(g.end_speed_mps) + " m/s)");
    }
    p.panel_s_m.resize(kPanels + 1);
    p.panel_s_m[0] = 0.0;
    const double h = g.along_m / kPanels;
    for (int i = 0; i < kPanels; ++i) {
      p.panel_s_m[i + 1] = p.panel_s_m[i] + ArcLength(g, i * h, (i + 1) * h);
    }
    pieces_.push_back(std::move(p));

    t0 += g.duration_s;
    x0 += g.along_m;
    y0 += g.lateral_offset_m;
    s0 += pieces_.back().panel_s_m.back();
  }
  Require(std::isfinite(s0) && std::isfinite(t0), "the path length or the duration is not finite");
  duration_s_ = t0;
  path_length_m_ = s0;
  end_x_m_ = x0;
  end_y_m_ = y0;
}

DesiredState Evaluate(const Trajectory& trajectory, double t_s) {
  if (!std::isfinite(t_s)) throw std::invalid_argument("Evaluate: t_s must be finite");
  DesiredState out;
  out.t_s = t_s;
  if (t_s >= trajectory.duration_s_) {
    out.s_m = trajectory.path_length_m_;
    out.x_m = trajectory.end_x_m_;
    out.y_m = trajectory.end_y_m_;
    return out;
  }
  if (t_s <= 0.0) return out;

  const auto& pieces = trajectory.pieces_;
  const auto it = std::upper_bound(pieces.begin(), pieces.end(), t_s,
                                   [](double t, const Trajectory::Piece& p) { return t < p.t0_s; });
  const std::size_t k = static_cast<std::size_t>(it - pieces.begin()) - 1;
  const Trajectory::Piece& p = pieces[k];
  const TrajectorySegment& g = trajectory.segments_[k];

  const double T = g.duration_s, xl = g.along_m, yl = g.lateral_offset_m;
  const double tau = std::clamp((t_s - p.t0_s) / T, 0.0, 1.0);
  const TimeLaw law = EvalTimeLaw(p.c1, p.c3, p.c4, p.c5, tau);
  const double chi = law.chi;
  const double x = xl * chi;
  const double xdot = xl / T * law.dchi;
  const double xddot = xl / (T * T) * law.ddchi;

  // Lazy-S (Eq. 5.8) and its x-derivatives through Eq. 5.4.
  const double om = 1.0 - chi;
  const double eta = chi * chi * chi * (10.0 + chi * (-15.0 + 6.0 * chi));
  const double q = yl / (xl * xl) * 60.0 * chi * om * (1.0 - 2.0 * chi);
  const double w = yl / (xl * xl * xl) * 60.0 * (1.0 + chi * (-6.0 + 6.0 * chi));
  const double pp = Slope(g, chi);

  const double g2 = 1.0 + pp * pp;
  const double g1 = std::sqrt(g2);  // ds/dx
  const double kappa = q / (g2 * g1);
  const double dkappa_dx = w / (g2 * g1) - 3.0 * pp * q * q / (g2 * g2 * g1);
  const double dkappa_ds = dkappa_dx / g1;

  const double h = xl / kPanels;
  const int panel = std::min(kPanels - 1, static_cast<int>(x / h));
  out.s_m = p.s0_m + p.panel_s_m[panel] + ArcLength(g, panel * h, x);
  out.psi_rad = std::atan(pp);
  out.u1_mps = g1 * xdot;
  out.u6_radps = kappa * out.u1_mps;
  out.du1_mps2 = g1 * xddot + pp * q * xdot * xdot / g1;
  out.du6_radps2 = dkappa_ds * out.u1_mps * out.u1_mps + kappa * out.du1_mps2;
  out.x_m = p.x0_m + x;
  out.y_m = p.y0_m + yl * eta;
  return out;
}

TrajectoryTable Sample(const Trajectory& trajectory, double wheel_radius_m, double half_track_m,
                       double period_s) {
  if (!(std::isfinite(period_s) && period_s > 0.0))
    throw std::invalid_argument("Sample: period_s must be finite and > 0");
  if (!(std::isfinite(wheel_radius_m) && wheel_radius_m > 0.0))
    throw std::invalid_argument("Sample: wheel_radius_m must be finite and > 0");
  if (!(std::isfinite(half_track_m) && half_track_m > 0.0))
    throw std::invalid_argument("Sample: half_track_m must be finite and > 0");
  // The relative slack keeps a duration that is a whole number of periods from adding a row.
  const auto n = static_cast<std::size_t>(std::ceil(trajectory.duration_s() / period_s - 1e-9));
  TrajectoryTable tab;
  const double r = wheel_radius_m, b = half_track_m;
  for (std::size_t k = 0; k <= n; ++k) {
    const DesiredState d = Evaluate(trajectory, static_cast<double>(k) * period_s);
    tab.t_s.push_back(d.t_s);
    tab.s_m.push_back(d.s_m);
    tab.psi_rad.push_back(d.psi_rad);
    tab.u1_mps.push_back(d.u1_mps);
    tab.u6_radps.push_back(d.u6_radps);
    tab.du1_mps2.push_back(d.du1_mps2);
    tab.du6_radps2.push_back(d.du6_radps2);
    tab.x_m.push_back(d.x_m);
    tab.y_m.push_back(d.y_m);
    tab.theta_left_rad.push_back((d.s_m - b * d.psi_rad) / r);
    tab.theta_right_rad.push_back((d.s_m + b * d.psi_rad) / r);
    tab.dtheta_left_radps.push_back((d.u1_mps - b * d.u6_radps) / r);
    tab.dtheta_right_radps.push_back((d.u1_mps + b * d.u6_radps) / r);
    tab.ddtheta_left_radps2.push_back((d.du1_mps2 - b * d.du6_radps2) / r);
    tab.ddtheta_right_radps2.push_back((d.du1_mps2 + b * d.du6_radps2) / r);
  }
  return tab;
}

TrajectoryPeaks FindPeaks(const Trajectory& trajectory, double step_s) {
  if (!(std::isfinite(step_s) && step_s > 0.0))
    throw std::invalid_argument("FindPeaks: step_s must be finite and > 0");
  using Field = double DesiredState::*;
  const std::array<Field, 4> fields = {&DesiredState::u1_mps, &DesiredState::du1_mps2,
                                       &DesiredState::u6_radps, &DesiredState::du6_radps2};
  const double end = trajectory.duration_s();
  // Beyond kMaxPeakSamples grid points (10^4 s at the default 10 ms) the grid is coarsened to
  // duration / kMaxPeakSamples so the work stays bounded; a peak narrower than that grid step
  // (a short segment inside a very long trajectory) can then be underestimated.
  constexpr double kMaxPeakSamples = 1e6;
  if (end / step_s > kMaxPeakSamples) step_s = end / kMaxPeakSamples;
  const auto n = static_cast<std::size_t>(std::ceil(end / step_s));
  std::array<double, 4> best{}, best_t{};
  for (std::size_t k = 0; k <= n; ++k) {
    const double t = std::min(end, static_cast<double>(k) * step_s);
    const DesiredState d = Evaluate(trajectory, t);
    for (std::size_t f = 0; f < fields.size(); ++f) {
      if (std::abs(d.*fields[f]) > best[f]) {
        best[f] = std::abs(d.*fields[f]);
        best_t[f] = t;
      }
    }
  }
  // Golden-section refinement of |f| on the two grid cells around the best sample.
  const double inv_phi = (std::sqrt(5.0) - 1.0) / 2.0;
  for (std::size_t f = 0; f < fields.size(); ++f) {
    const auto value = [&](double t) { return std::abs(Evaluate(trajectory, t).*fields[f]); };
    double lo = std::max(0.0, best_t[f] - step_s), hi = std::min(end, best_t[f] + step_s);
    for (int it = 0; it < 60 && hi - lo > 1e-12; ++it) {
      const double m1 = hi - inv_phi * (hi - lo), m2 = lo + inv_phi * (hi - lo);
      if (value(m1) < value(m2)) {
        lo = m1;
      } else {
        hi = m2;
      }
    }
    best[f] = std::max(best[f], value(0.5 * (lo + hi)));
  }
  return {best[0], best[1], best[2], best[3]};
}

Trajectory MakeLaneChange(std::string name, double along_m, double offset_m, double duration_s,
                          LoadSpec load) {
  return Trajectory(std::move(name), {RestToRest(along_m, duration_s, offset_m)}, load);
}

std::vector<std::string> PresetNames() {
  return {"SL_1", "SL_2", "LC_1", "LC_2", "SLC_1", "MLC_1", "HLC_1", "HSLC"};
}

Trajectory MakePreset(const std::string& name) {
  // The 20 kg load of §6.4 / §8.3.3 and the 40 kg load of §6.5.
  const LoadSpec load20{true, 20.0, 0.4, 0.65};
  const LoadSpec load40{true, 40.0, 0.5, 0.75};
  if (name == "SL_1") {
    // DESIGN.md §5 / thesis §8.3.1: each speed change is the quintic of Eq. 5.13 with the end
    // speeds 0 and 0.5 m/s, 5 m in 15 s. Those six conditions fix chi = 4 tau^3 - 4.5 tau^4 +
    // 1.5 tau^5, whose speed overshoots to 1.536 x 5/15 = 0.512 m/s at tau = 0.8 (t = 12 s) and
    // returns to 0.5 m/s at 15 s, with a peak acceleration of 3.151 x 5/15^2 = 0.0700 m/s^2:
    // the thesis's "peak speed 0.512 m/s, peak acceleration 0.07 m/s^2" (§8.3.1 prints the
    // acceleration as "0.8", a scan error). Total 5 + 5 + 5 m in 15 + 10 + 15 = 40 s.
    return Trajectory(name, {RestToSpeed(5.0, 15.0, 0.5), ConstantSpeed(5.0, 10.0),
                             SpeedToRest(5.0, 15.0, 0.5)});
  }
  if (name == "SL_2") return Trajectory(name, {RestToRest(10.0, 19.0)});
  if (name == "LC_1") return MakeLaneChange(name, 15.0, 2.0, 30.0, load20);
  if (name == "LC_2") return MakeLaneChange(name, 10.0, 1.0, 20.0, load20);
  if (name == "SLC_1") return MakeLaneChange(name, 10.0, 1.0, 20.0);
  if (name == "MLC_1") return MakeLaneChange(name, 10.0, 1.0, 10.0);
  if (name == "HLC_1") return MakeLaneChange(name, 10.0, 1.0, 5.0);
  if (name == "HSLC") return MakeLaneChange(name, 10.0, 1.0, 10.0, load40);
  std::string valid;
  for (const std::string& n : PresetNames()) valid += (valid.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown trajectory preset '" + name + "'; valid names: " + valid);
}

Trajectory TrajectoryFromSpec(const TrajectorySpec& spec) {
  try {
    return Trajectory(spec.name, spec.segments, spec.load);
  } catch (const std::invalid_argument& e) {
    // Joins, rest at the ends and reversal concern the segments as a whole.
    throw InputError(spec.file, 0, 0, spec.segments_key, e.what());
  }
}

Trajectory ReadTrajectorySpec(const std::string& path) { return TrajectoryFromSpec(ReadTrajectorySpecFile(path)); }

}  // namespace wmrid
