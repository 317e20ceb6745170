// DAC - power amplifier calibration (thesis Appendix B.2): I = g V + o per channel, current mode.
//
// Data (DESIGN.md §4): `dac_V` [V], `current_A` [A], optional `pin9_V` (reference signal read back
// from the amplifier) and `pin8_V` (current monitor), optional `branch` = up / down, the direction
// the DAC ramp was moving when the point was taken. Metadata `drive` (a motor of the robot
// description), `amplifier` (for CONCIC III AMP_A -> left drive, AMP_B -> right: drives.hpp),
// `serial`, `channel`.
//
// The fit excludes the points on the amplifier's current clamp, fits the line with a robust loss,
// tests hysteresis by fitting the up and down branches separately, and fits the read-back pins:
// pin9_V = k9 dac_V + o9 and current_A = k8 pin8_V + o8 (the scale a controller needs to turn the
// monitor voltage into amps).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "wmrid/calibration/drives.hpp"
#include "wmrid/calibration/robust_fit.hpp"

namespace wmrid::calibration {

struct AmplifierData {
  std::string path, name, serial, channel;
  std::string drive;                                     // `# drive:`, empty when absent
  int drive_line = 0;                                    // its file line
  std::vector<double> dac_V, current_A, pin9_V, pin8_V;  // pins empty when absent
  std::vector<int> branch;                               // +1 up, -1 down; empty when absent
  std::vector<int> line;                                 // file line of each point
  int current_column = 0;                                // 1-based, for messages
};

// Reads and validates one file. Throws InputError naming file:line:column (bad cell, bad branch
// word) or the metadata key; at least 3 rows.
AmplifierData ReadAmplifierData(const std::string& path);
// The drive from the metadata (drives.hpp's TellDrive); throws InputError naming the key
// (`drive`, or `amplifier` when neither tells it).
std::string AmplifierDrive(const AmplifierData& data, const BenchDrives& drives);

struct AmplifierFitOptions {
  FitOptions fit;
  double saturation_tolerance_A = 0.05;  // a point within this of the extreme current may be clamped
  double saturation_sigmas = 4.0;        // ... and is, if the line predicts more than this x scale
  bool hysteresis = true;
  double confidence = 0.95;              // of the hysteresis interval (normal quantile)
};

struct LineFit {
  FitResult fit;
  std::vector<std::size_t> index;  // data index of each fitted point
};

struct AmplifierFit {
  LineFit line;                      // all unsaturated points: coef = {o, g}
  std::vector<std::size_t> saturated;  // data indices excluded as clamped
  std::optional<double> clamp_positive_A, clamp_negative_A;  // mean clamped current per polarity
  std::optional<double> clamp_std_A;                         // std of the mean over both polarities
  std::optional<LineFit> up, down;   // per branch, when both are present and hysteresis is asked
  double hysteresis_offset_A = 0, hysteresis_offset_std_A = 0;  // o_up - o_down
  double hysteresis_ci_low_A = 0, hysteresis_ci_high_A = 0;
  double hysteresis_gain_A_per_V = 0, hysteresis_gain_std_A_per_V = 0;  // g_up - g_down
  bool hysteresis_significant = false;
  std::optional<LineFit> pin9;       // pin9_V vs dac_V, every point
  std::optional<LineFit> pin8;       // current_A vs pin8_V, every point
  std::vector<std::string> warnings;
};

// Throws InputError (naming the file and the column current_A as the key) when the data cannot
// be fitted: all points clamped, fewer unsaturated points than coefficients. Returns false
// with *why when the solver or the covariance fails (no usable result).
bool FitAmplifier(const AmplifierData& data, const AmplifierFitOptions& options, AmplifierFit* out,
                  std::string* why);

// Normal quantile for a two-sided interval of the given confidence (0 < c < 1).
double TwoSidedNormalQuantile(double confidence);

}  // namespace wmrid::calibration
