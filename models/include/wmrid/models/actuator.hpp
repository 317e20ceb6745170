// The actuator chain of each drive (thesis §7.2.1, App. B.2): 12-bit DAC over +-10 V held for a
// control period (zero-order hold), PWM amplifier in current mode I = g V + o, clamped at the peak
// current (25 A) with the continuous limit (12.5 A) checked but not clamped. The motor side,
// K_t (I - I0(w)) at the wheel, lives in dynamics.hpp (detail::MotorTorques).
#pragma once

#include <algorithm>
#include <cmath>

#include "wmrid/models/params.hpp"
#include "wmrid/models/scalar.hpp"

namespace wmrid {

// The voltage a DAC of `bits` over +-range_V really puts out for a requested voltage: the nearest
// code, saturated at the end codes (two's complement: -2^(n-1) .. 2^(n-1)-1).
inline double QuantizeDac(double volts, double bits, double range_V) {
  const double codes = std::ldexp(1.0, static_cast<int>(bits));
  const double lsb = 2.0 * range_V / codes;
  if (!std::isfinite(volts)) volts = 0.0;
  const double code = std::clamp(std::nearbyint(volts / lsb), -codes / 2, codes / 2 - 1);
  return code * lsb;
}

// Amplifier output for a reference voltage: I = g V + o, clamped at +-peak.
template <typename T>
T AmplifierCurrent(const DriveParams<T>& d, const T& volts) {
  const T i = d.amplifier_gain_A_per_V * volts + d.amplifier_offset_A;
  if (Value(i) > Value(d.peak_current_A)) return d.peak_current_A;
  if (Value(i) < -Value(d.peak_current_A)) return -d.peak_current_A;
  return i;
}

// The voltage that asks the amplifier for `current`: the inverse amplifier line, unclamped.
template <typename T>
T AmplifierVoltage(const DriveParams<T>& d, const T& current_A) {
  return (current_A - d.amplifier_offset_A) / d.amplifier_gain_A_per_V;
}

}  // namespace wmrid
