// Definition of a shooting segment's simulation (output_error_internal.hpp), included only by
// the translation units that instantiate it: output_error_segment_double.cpp and
// output_error_segment_jet.cpp.
#pragma once

#include "output_error_internal.hpp"
#include "wmrid/models/integrators.hpp"

namespace wmrid::id::oe {

template <typename State, typename T>
void SegmentModel::Measure(const State& s, int row, T* out) const {
  const auto k = static_cast<std::size_t>(row);
  int c = 0;
  if (!seg->held) {
    out[c++] = s[kThetaLeft] - T(run->wheel_left_rad[k]);
    out[c++] = s[kThetaRight] - T(run->wheel_right_rad[k]);
  }
  if (run->swing) out[c] = s[kSwing] - T(run->swing_rad[k]);
}

template <typename T>
void SegmentModel::Raw(const T* x, const T* s0, const double* s1, T* out) const {
  const RobotParams<T> p = table->Make<T>(x, run->load);
  VehicleState<T> s;
  for (int i = 0; i < kStateSize; ++i) s[i] = s0[i];
  const int nch = Channels();
  const int rows = MeasuredRows();
  for (int i = 0; i <= seg->periods; ++i) {
    const int row = seg->first_row + i;
    if (i < rows) Measure(s, row, out + i * nch);
    if (i == seg->periods) break;
    const auto k = static_cast<std::size_t>(row);
    const DriveInput<T> in{T(run->current_left_A[k]), T(run->current_right_A[k])};
    s = IntegrateHeld(p, s, in, run->period_s, substeps, seg->held);
  }
  if (!seg->has_next) return;
  T* c = out + rows * nch;
  const T& r = p.geometry.wheel_radius_m;
  const T& b = p.geometry.half_track_m;
  c[0] = s[kThetaLeft] - T(s1[kThetaLeft]);
  c[1] = s[kThetaRight] - T(s1[kThetaRight]);
  c[2] = s[kSwing] - T(s1[kSwing]);
  const T du1 = s[kU1] - T(s1[kU1]), du6 = s[kU6] - T(s1[kU6]);
  c[3] = (du1 - b * du6) / r;
  c[4] = (du1 + b * du6) / r;
  c[5] = s[kU7] - T(s1[kU7]);
}

}  // namespace wmrid::id::oe
