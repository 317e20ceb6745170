// Sensor models (thesis §7.2.2, §7.3; DESIGN.md §2): incremental encoders read in quadrature,
// wheel encoder 1024 lines on the motor shaft behind the 9.9:1 gear (40 550.4 counts per wheel
// turn), swing encoder 256 lines through a 1:6 step-up; speeds by first differences at the control
// rate; amplifier current read back as the mean of a block of 16 noisy samples.
#pragma once

#include <cmath>

#include "wmrid/models/params.hpp"
#include "wmrid/models/rng.hpp"

namespace wmrid {

inline constexpr double kTwoPi = 6.283185307179586;

// Counts per radian of the measured axis for an encoder of `lines` read in quadrature through a
// gear of `ratio` encoder turns per axis turn.
inline double CountsPerRad(double lines, double ratio) { return 4.0 * lines * ratio / kTwoPi; }

// What an incremental encoder reports for a true angle: whole counts since zero.
inline double QuantizeAngle(double angle_rad, double counts_per_rad) {
  return std::floor(angle_rad * counts_per_rad) / counts_per_rad;
}

// Speed by first difference of two consecutive samples (§7.3.2).
inline double FirstDifference(double now, double before, double period_s) {
  return (now - before) / period_s;
}

// One read-back of the amplifier current: the mean of `samples` readings with white noise.
inline double ReadBackCurrent(double current_A, const SensorParams& s, Rng& rng) {
  const int n = static_cast<int>(s.current_average_samples);
  double sum = 0;
  for (int k = 0; k < n; ++k) sum += current_A + s.current_noise_A * rng.Normal();
  return sum / n;
}

}  // namespace wmrid
