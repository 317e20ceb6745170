// The output error's data: the logs as shooting runs, their segments and initial states.
#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "output_error_internal.hpp"
#include "wmrid/models/actuator.hpp"
#include "wmrid/models/integrators.hpp"
#include "wmrid/models/kinematics.hpp"
#include "wmrid/models/sensors.hpp"

namespace wmrid::id {
namespace oe {

std::vector<int> ConstantComponents(const ShootingRun& run, const ShootingSegment& seg) {
  if (seg.held) return {kThetaLeft, kThetaRight, kU1, kU6};
  if (!run.load) return {kSwing, kU7};
  return {};
}

}  // namespace oe

using oe::kMinPeriods;

ShootingRun MakeShootingRun(const RunLog& log, const RobotConfig& ref, const IdentifyConfig& config,
                            double swing_offset_rad) {
  const RobotParams<double>& p = ref.physical;
  ShootingRun s;
  s.load = log.load_present;
  s.swing = log.load_present && log.has_swing();
  s.period_s = ref.control.period_s;
  const std::size_t n = log.size();
  s.current_left_A.resize(n);
  s.current_right_A.resize(n);
  s.wheel_left_rad.resize(n);
  s.wheel_right_rad.resize(n);
  s.swing_rad.assign(n, 0.0);
  if (config.current == CurrentSource::kDac) RequireDac(log, "the output error with current: dac (current: readback uses the logged currents)");
  const double qw = 1.0 / CountsPerRad(ref.sensors.wheel_encoder_lines, p.left.gear_ratio);
  const double qs = 1.0 / CountsPerRad(ref.sensors.swing_encoder_lines, ref.sensors.swing_gear_ratio);
  s.sigma_wheel_rad = qw / std::sqrt(12.0);
  s.sigma_swing_rad = qs / std::sqrt(12.0);
  for (std::size_t k = 0; k < n; ++k) {
    if (config.current == CurrentSource::kDac) {
      s.current_left_A[k] = AmplifierCurrent(p.left, log.dac_left_V[k]);
      s.current_right_A[k] = AmplifierCurrent(p.right, log.dac_right_V[k]);
    } else {
      s.current_left_A[k] = log.current_left_A[k];
      s.current_right_A[k] = log.current_right_A[k];
    }
    s.wheel_left_rad[k] = log.wheel_left_rad[k] + qw / 2;
    s.wheel_right_rad[k] = log.wheel_right_rad[k] + qw / 2;
    if (s.swing) s.swing_rad[k] = std::isfinite(swing_offset_rad) ? log.swing_rad[k] - swing_offset_rad : log.swing_rad[k] + qs / 2;
  }
  return s;
}

std::vector<ShootingSegment> MakeSegments(const std::vector<RunLog>& logs, const RobotConfig& ref,
                                          const IdentifyConfig& config) {
  std::vector<ShootingSegment> out;
  const double T = ref.control.period_s;
  const double r = ref.physical.geometry.wheel_radius_m;
  const double vmin = config.min_contact_speed_mps;
  const int K = std::max(kMinPeriods, config.output_error.segment_samples);
  for (std::size_t li = 0; li < logs.size(); ++li) {
    const RunLog& log = logs[li];
    const int n = static_cast<int>(log.size());
    const bool swing = log.load_present && log.has_swing();
    // Kind of each period k (rows k -> k + 1): 1 moving, 2 at rest (held, with a swing), 0 neither.
    // Both need their neighbours of the same kind (the plant sticks or breaks away at period
    // starts, and a period next to a stop may end in the stiff region near rest).
    const std::size_t np0 = static_cast<std::size_t>(std::max(n - 1, 0));
    std::vector<int> fast(np0, 0), rest(np0, 0), kind(np0, 0);
    for (std::size_t u = 0; u < np0; ++u) {
      const double dl = log.wheel_left_rad[u + 1] - log.wheel_left_rad[u];
      const double dr = log.wheel_right_rad[u + 1] - log.wheel_right_rad[u];
      fast[u] = std::abs(dl) * r / T >= vmin && std::abs(dr) * r / T >= vmin;
      rest[u] = swing && dl == 0 && dr == 0;
    }
    for (std::size_t u = 0; u < np0; ++u) {
      const bool first = u == 0, last = u + 1 == np0;
      if (!first && !last && fast[u - 1] && fast[u] && fast[u + 1]) kind[u] = 1;
      if (rest[u] && (first || rest[u - 1]) && (last || rest[u + 1])) kind[u] = 2;
    }
    int k = 0;
    const int np = static_cast<int>(kind.size());
    while (k < np) {
      const int c = kind[static_cast<std::size_t>(k)];
      if (c != 1 && c != 2) {
        ++k;
        continue;
      }
      int e = k;
      while (e < np && kind[static_cast<std::size_t>(e)] == c) ++e;
      // Stretch [k, e) of kind c: segments of K periods, a short tail joins the last one.
      std::vector<ShootingSegment> stretch;
      for (int a = k; a < e; a += K) {
        int len = std::min(K, e - a);
        if (len < kMinPeriods) {
          if (!stretch.empty()) stretch.back().periods += len;
          break;
        }
        stretch.push_back(ShootingSegment{static_cast<int>(li), a, len, c == 2, false});
      }
      for (std::size_t j = 0; j + 1 < stretch.size(); ++j) stretch[j].has_next = true;
      out.insert(out.end(), stretch.begin(), stretch.end());
      k = e;
    }
  }
  return out;
}

Eigen::Matrix<double, 6, 1> InitialSegmentState(const ShootingRun& run, const ShootingSegment& seg,
                                                const RobotParams<double>& p) {
  const int n = static_cast<int>(run.wheel_left_rad.size());
  const int a = seg.first_row;
  const int lo = std::max(a - 1, 0), hi = std::min(a + 1, n - 1);
  const double dt = (hi - lo) * run.period_s;
  const auto ua = static_cast<std::size_t>(a), ul = static_cast<std::size_t>(lo), uh = static_cast<std::size_t>(hi);
  Eigen::Matrix<double, 6, 1> s = Eigen::Matrix<double, 6, 1>::Zero();
  s[kThetaLeft] = run.wheel_left_rad[ua];
  s[kThetaRight] = run.wheel_right_rad[ua];
  if (run.swing) {
    s[kSwing] = run.swing_rad[ua];
    s[kU7] = (run.swing_rad[uh] - run.swing_rad[ul]) / dt;
  }
  if (!seg.held) BodyFromWheelRates(p, (run.wheel_left_rad[uh] - run.wheel_left_rad[ul]) / dt, (run.wheel_right_rad[uh] - run.wheel_right_rad[ul]) / dt, &s[kU1], &s[kU6]);
  return s;
}

}  // namespace wmrid::id
