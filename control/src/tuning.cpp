#include "wmrid/control/tuning.hpp"

#include <cmath>
#include <stdexcept>

#include "wmrid/control/scores.hpp"

namespace wmrid {

ScoredRun RunAndScore(const RobotConfig& plant, const RobotConfig& estimated, const Reference& reference,
                      ControllerKind kind, Gains gains, double settle_s, std::uint64_t seed) {
  const int n = RunSamples(reference.duration_s(), plant.control.period_s, settle_s);
  auto ctrl = MakeController(kind, estimated, reference, gains, n);
  const DesiredColumns desired = MakeDesiredColumns(reference, plant.control.period_s, n);
  RunOptions o;
  o.seed = seed;
  o.samples = n;
  o.trajectory = reference.name();
  o.desired = &desired;
  ScoredRun out{RunClosedLoop(plant, *ctrl, o), 0.0};
  const TrackingIndices idx = ScoreRun(out.run.log, estimated.physical.geometry.wheel_radius_m,
                                       estimated.physical.geometry.half_track_m);
  out.rms_path_error_m = idx.path_length_m.rms;
  return out;
}

TuneResult TuneGains(const RobotConfig& plant, const RobotConfig& estimated, const Reference& reference,
                     const TuneOptions& o) {
  if (!(o.kp_min > 0) || !std::isfinite(o.kp_min)) throw std::invalid_argument("tune-gains: --kp-min must be a positive number");
  if (!(o.kp_max > o.kp_min) || !std::isfinite(o.kp_max)) {
    throw std::invalid_argument("tune-gains: --kp-max must be a number larger than --kp-min");
  }
  if (o.scan_points < 3 || o.scan_points > kMaxScanPoints) {
    throw std::invalid_argument("tune-gains: --points must be between 3 and " + std::to_string(kMaxScanPoints) +
                                " (each point is one or two closed-loop runs), not " + std::to_string(o.scan_points));
  }
  if (!(o.kd_over_kp > 0) || !std::isfinite(o.kd_over_kp)) throw std::invalid_argument("tune-gains: --ratio (Kd / Kp) must be a positive number");
  if (!(o.relative_tolerance > 0)) throw std::invalid_argument("tune-gains: relative_tolerance must be positive");
  if (!(o.inertia_check_scale > 0) || !std::isfinite(o.inertia_check_scale)) {
    throw std::invalid_argument("tune-gains: --inertia-check must be a positive number");
  }
  TuneResult res;
  RobotConfig light = plant;
  {
    auto& q = light.physical;
    const double f = o.inertia_check_scale;
    q.body.mass_kg *= f;
    q.body.yaw_inertia_kgm2 *= f;
    q.wheel.mass_kg *= f;
    q.wheel.spin_inertia_kgm2 *= f;
    q.wheel.yaw_inertia_kgm2 *= f;
  }
  constexpr double kInadmissible = 1e300;
  int last_clamped = 0;
  auto cost = [&](double log_kp) {
    const Gains g{std::exp(log_kp), o.kd_over_kp * std::exp(log_kp)};
    ++res.runs;
    const ScoredRun a = RunAndScore(plant, estimated, reference, ControllerKind::kPD, g, o.settle_s, o.seed);
    last_clamped = a.run.dac_clamped_samples;
    if (o.inertia_check_scale != 1.0) {
      ++res.runs;
      last_clamped += RunAndScore(light, estimated, reference, ControllerKind::kPD, g, o.settle_s, o.seed)
                          .run.dac_clamped_samples;
    }
    if (last_clamped > 0 || !std::isfinite(a.rms_path_error_m)) return kInadmissible;
    return a.rms_path_error_m;
  };
  const double a0 = std::log(o.kp_min), a1 = std::log(o.kp_max);
  const double da = (a1 - a0) / (o.scan_points - 1);
  int best = 0;
  for (int i = 0; i < o.scan_points; ++i) {
    const double x = a0 + i * da;
    res.scan_kp.push_back(std::exp(x));
    res.scan_rms_m.push_back(cost(x));
    res.scan_clamped.push_back(last_clamped);
    if (res.scan_rms_m[i] < res.scan_rms_m[best]) best = i;
  }
  double lo = a0 + std::max(0, best - 1) * da, hi = a0 + std::min(o.scan_points - 1, best + 1) * da;
  const double g = (std::sqrt(5.0) - 1) / 2;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = cost(x1), f2 = cost(x2);
  while (hi - lo > o.relative_tolerance) {
    if (f1 <= f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = cost(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = cost(x2);
    }
  }
  double x = f1 <= f2 ? x1 : x2, f = std::min(f1, f2);
  if (res.scan_rms_m[best] < f) {
    x = std::log(res.scan_kp[best]);
    f = res.scan_rms_m[best];
  }
  if (!(f < kInadmissible)) throw std::invalid_argument("TuneGains: no admissible gain in the scan range");
  res.gains = {std::exp(x), o.kd_over_kp * std::exp(x)};
  res.rms_path_error_m = f;
  return res;
}

}  // namespace wmrid
