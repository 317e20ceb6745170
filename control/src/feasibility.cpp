#include "wmrid/control/feasibility.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "wmrid/control/controllers.hpp"
#include "wmrid/models/actuator.hpp"
#include "wmrid/models/dynamics.hpp"

namespace wmrid {
namespace {

struct Sample {
  double t;
  InverseResult<double> inv;
};

// The feasibility walk's bound: 2e7 swing-prediction steps of 5 ms (28 h of trajectory).
constexpr double kMaxFeasibilitySteps = 2e7;

template <typename F>
void Walk(const RobotParams<double>& p, const Reference& ref, double step_s, F&& f) {
  if (!(step_s > 0)) throw std::invalid_argument("feasibility: step_s must be > 0");
  std::string why;
  if (!p.IsValid(&why)) throw std::invalid_argument("feasibility: invalid parameter " + why);
  const double end = ref.duration_s();
  // The swing prediction steps at most 5 ms: bound the work before starting it.
  const double steps = (end + step_s) / std::min(step_s, 0.005);
  if (!(steps <= kMaxFeasibilitySteps)) {
    char b[256];
    std::snprintf(b, sizeof b,
                  "feasibility: trajectory %s of %.6g s would take %.3g model evaluations, more than the limit of %.0f "
                  "(about %.0f s of trajectory)",
                  ref.name().c_str(), end, steps, kMaxFeasibilitySteps, kMaxFeasibilitySteps * 0.005);
    throw std::invalid_argument(b);
  }
  const SwingPrediction swing = PredictSwing(p, ref, end + step_s, std::min(step_s, 0.005));
  const int n = static_cast<int>(std::ceil(end / step_s - 1e-9)) + 1;
  for (int i = 0; i < n; ++i) {
    const double t = std::min(end, i * step_s);
    const DesiredState d = ref.At(t);
    double z, zd;
    swing.At(t, &z, &zd);
    const Motion<double> m{z, Vec3<double>(d.u1_mps, d.u6_radps, zd)};
    const double zdd = SwingAcceleration(p, m, d.du1_mps2, d.du6_radps2);
    f(t, InverseDynamics(p, m, Vec3<double>(d.du1_mps2, d.du6_radps2, zdd)));
  }
}

std::string Fmt(double v) {
  std::ostringstream os;
  os.precision(4);
  os << v;
  return os.str();
}

// Tracks one exceedance kind on one wheel: first time, worst value, total duration.
struct Exceed {
  bool hit = false;
  double t0 = 0, worst = 0, dur = 0;
  void Add(double t, double v, double dt) {
    if (!hit) t0 = t;
    hit = true;
    worst = std::max(worst, v);
    dur += dt;
  }
};

}  // namespace

FeasibilityReport CheckFeasibility(const RobotParams<double>& p, const Reference& ref, const FeasibilityOptions& o) {
  if (!(o.friction_coefficient > 0) || !(o.dac_range_V > 0)) {
    throw std::invalid_argument("feasibility: friction coefficient and DAC range must be > 0");
  }
  FeasibilityReport rep;
  {
    const Motion<double> rest{0.0, Vec3<double>::Zero()};
    const WheelLoads<double> q = ComputeWheelLoads(p, rest, Vec3<double>(Vec3<double>::Zero()));
    rep.static_vertical_load_N[0] = q.vertical_left_N;
    rep.static_vertical_load_N[1] = q.vertical_right_N;
  }
  const DriveParams<double>* drive[2] = {&p.left, &p.right};
  Exceed peak[2], cont[2], dac[2], slip[2];
  double sum_sq[2] = {0, 0};
  int count = 0;
  Walk(p, ref, o.step_s, [&](double t, const InverseResult<double>& inv) {
    ++count;
    const double cur[2] = {inv.current_left_A, inv.current_right_A};
    const double side[2] = {inv.loads.lateral_left_N, inv.loads.lateral_right_N};
    const double vert[2] = {inv.loads.vertical_left_N, inv.loads.vertical_right_N};
    const double trac[2] = {inv.loads.traction_left_N, inv.loads.traction_right_N};
    for (int w = 0; w < 2; ++w) {
      const double a = std::abs(cur[w]);
      sum_sq[w] += cur[w] * cur[w];
      if (a > rep.peak_current_A[w]) {
        rep.peak_current_A[w] = a;
        rep.peak_current_t_s[w] = t;
      }
      const double v = std::abs(AmplifierVoltage(*drive[w], cur[w]));
      rep.peak_dac_V[w] = std::max(rep.peak_dac_V[w], v);
      if (std::abs(side[w]) > rep.peak_side_force_N[w]) {
        rep.peak_side_force_N[w] = std::abs(side[w]);
        rep.peak_side_force_t_s[w] = t;
      }
      const double ratio = vert[w] / rep.static_vertical_load_N[w];
      if (ratio > rep.peak_vertical_load_ratio[w]) {
        rep.peak_vertical_load_ratio[w] = ratio;
        rep.peak_vertical_load_ratio_t_s[w] = t;
      }
      const double slip_ratio = std::abs(trac[w]) / (o.friction_coefficient * std::max(vert[w], 1e-9));
      rep.peak_slip_ratio[w] = std::max(rep.peak_slip_ratio[w], slip_ratio);
      if (a > drive[w]->peak_current_A) peak[w].Add(t, a, o.step_s);
      if (a > drive[w]->continuous_current_A) cont[w].Add(t, a, o.step_s);
      if (v > o.dac_range_V) dac[w].Add(t, v, o.step_s);
      if (slip_ratio > 1) slip[w].Add(t, std::abs(trac[w]), o.step_s);
    }
  });
  const char* names[2] = {"left", "right"};
  auto report = [&](const char* kind, int w, const Exceed& e, double limit, const std::string& what) {
    if (!e.hit) return;
    FeasibilityProblem pr{kind, names[w], e.t0, e.worst, limit, e.dur, ""};
    pr.message = std::string(names[w]) + " wheel: " + what + " " + Fmt(e.worst) + " over the limit " +
                 Fmt(limit) + ", from t = " + Fmt(e.t0) + " s for " + Fmt(e.dur) + " s";
    rep.problems.push_back(pr);
  };
  for (int w = 0; w < 2; ++w) {
    rep.rms_current_A[w] = std::sqrt(sum_sq[w] / std::max(1, count));
    report("peak_current", w, peak[w], drive[w]->peak_current_A, "feed-forward current [A]");
    report("continuous_current", w, cont[w], drive[w]->continuous_current_A, "feed-forward current [A]");
    report("dac_range", w, dac[w], o.dac_range_V, "DAC voltage needed [V]");
    // The slip limit varies with Q3, so the worst value is the traction at the worst ratio.
    report("wheel_slip", w, slip[w], o.friction_coefficient, "drive force [N] beyond mu Q3 (mu shown)");
    if (rep.rms_current_A[w] > drive[w]->continuous_current_A) {
      FeasibilityProblem pr{"rms_current", names[w], 0, rep.rms_current_A[w], drive[w]->continuous_current_A, 0, ""};
      pr.message = std::string(names[w]) + " wheel: RMS feed-forward current " + Fmt(pr.value) +
                   " A over the continuous limit " + Fmt(pr.limit) + " A";
      rep.problems.push_back(pr);
    }
  }
  return rep;
}

double PeakFeedForwardCurrent(const RobotParams<double>& p, const Reference& ref, double step_s) {
  double peak = 0;
  Walk(p, ref, step_s, [&](double, const InverseResult<double>& inv) {
    peak = std::max({peak, std::abs(inv.current_left_A), std::abs(inv.current_right_A)});
  });
  return peak;
}

Trajectory ScaleDuration(const Trajectory& tr, double factor) {
  if (!(factor > 0) || !std::isfinite(factor)) throw std::invalid_argument("ScaleDuration: factor must be > 0");
  std::vector<TrajectorySegment> segs = tr.segments();
  for (TrajectorySegment& g : segs) {
    g.duration_s *= factor;
    g.start_speed_mps /= factor;
    g.end_speed_mps /= factor;
  }
  return Trajectory(tr.name(), std::move(segs), tr.load());
}

StretchResult StretchToCurrentLimit(const RobotParams<double>& p, const Trajectory& tr, double fraction, double step_s) {
  if (!(fraction > 0)) throw std::invalid_argument("StretchToCurrentLimit: fraction must be > 0");
  StretchResult res;
  res.target_current_A = fraction * std::min(p.left.continuous_current_A, p.right.continuous_current_A);
  auto peak_at = [&](double f) {
    ++res.iterations;
    return PeakFeedForwardCurrent(p, Reference(ScaleDuration(tr, f)), step_s);
  };
  // Bracket: lo fails (or is tiny), hi meets the target.
  double lo = 1, hi = 1;
  if (peak_at(1) <= res.target_current_A) {
    lo = 1;
    while (lo > 1e-2 && peak_at(lo / 2) <= res.target_current_A) lo /= 2;
    hi = lo;
    lo = hi / 2;
  } else {
    while (peak_at(hi * 2) > res.target_current_A) {
      hi *= 2;
      if (hi > 100) {
        throw std::invalid_argument("StretchToCurrentLimit: even 100 times the duration needs more than " +
                                    Fmt(res.target_current_A) + " A");
      }
    }
    lo = hi;
    hi *= 2;
  }
  while (hi - lo > 1e-5 * hi) {
    const double mid = 0.5 * (lo + hi);
    (peak_at(mid) <= res.target_current_A ? hi : lo) = mid;
  }
  res.factor = hi;
  res.duration_s = tr.duration_s() * hi;
  res.peak_current_A = peak_at(hi);
  return res;
}

}  // namespace wmrid
