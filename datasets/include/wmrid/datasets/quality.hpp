// Data-quality report of a logged run, before any fit: what a log can and cannot tell.
//
// It is computed on the source samples of each channel (before resampling), because resampling
// hides what it looks for:
// - rate and jitter: median sample step, its spread, and the largest departure from it;
// - time gaps: steps longer than 1.5 median steps;
// - quantization: the step q of the lattice the non-zero values sit on: the smallest gap between
//   distinct non-zero values divided by the first m in 1..8 for which the lattice through the
//   commonest value, its step refined by least squares, holds at least 90 % of the non-zero
//   samples (within q/5) and the range spans at most 10^5 steps. It is the coarsest such
//   lattice: a run that holds only a few levels may show a multiple of the sensor's step. With
//   fewer than 5 distinct non-zero values there is no verdict (the text says how few there are);
// - dropouts: runs of exact zeros (a real sensor with noise or a bias rarely reads exactly 0;
//   a channel at rest may: the report lists them, it does not judge them);
// - unsigned currents: a current channel never below zero while the wheel of its side turns
//   backwards (the wheel speed is below zero), so the sign of the torque was lost;
// - saturation: the channel's value of largest magnitude held for 3 or more consecutive samples.
// Each finding says where it happens: the index range into the channel's samples, the source's
// own label for them (CSV file lines, bag message numbers) and the time range.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace wmrid {

// One channel's source samples, as the importer read them (SI units, time in s from the start
// of the run's source).
struct QualityInput {
  std::string column;                   // run-log column it feeds, e.g. "current_left_A"
  std::string source;                   // "pro_00.csv:curL", "/joint_states:velocity[left]"
  std::string quantity;                 // the mapping's quantity, e.g. "current", "wheel_speed"
  std::string side;                     // "left", "right" or ""
  std::vector<double> t_s, value;       // same length
  std::vector<long long> label;         // the source's number of each sample (file line, message number)
  std::string label_name = "line";      // what label counts: "line", "message"
};

struct QualitySpan {
  std::size_t first = 0, last = 0;  // indices into the channel's samples, inclusive
  long long first_label = 0, last_label = 0;
  double t_first_s = 0, t_last_s = 0;
};

struct ChannelQuality {
  std::string column, source, quantity, side, label_name;
  std::size_t samples = 0;
  double rate_hz = 0;              // 1 / median step
  double median_step_s = 0;
  double step_std_s = 0;           // standard deviation of the steps
  double max_step_deviation_s = 0; // largest |step - median step|
  std::vector<QualitySpan> gaps;   // each from the sample before the gap to the one after
  bool quantized = false;
  double quantization_step = 0;    // in the column's SI unit; 0 when not quantized
  std::size_t distinct_values = 0;
  double min_value = 0, max_value = 0;
  std::size_t zero_samples = 0;
  std::vector<QualitySpan> zero_runs;   // runs of exact zeros (dropouts)
  bool unsigned_current = false;        // current channel never negative while its wheel reverses
  std::size_t reverse_samples = 0;      // samples of its side's wheel speed below zero
  std::vector<QualitySpan> reverse_runs;  // where the wheel turns backwards (in the wheel channel)
  std::vector<QualitySpan> saturation_runs;  // extreme value held for >= 3 samples
  double saturation_value = 0;
};

struct QualityReport {
  std::string run;  // the run's name
  std::vector<ChannelQuality> channels;
  std::vector<std::string> notes;  // e.g. missing optional sources
};

// Throws std::invalid_argument when a channel's t_s, value and label differ in length or t_s
// does not increase strictly.
QualityReport AssessQuality(const std::string& run, const std::vector<QualityInput>& channels);

// Human text: one block per channel, findings with where they happen (at most `max_spans`
// spans per finding listed, with the count of the rest).
std::string FormatQualityText(const QualityReport& report, std::size_t max_spans = 5);
// One JSON object: {"run", "notes", "channels": [{"column", "source", "samples", "rate_hz",
// "jitter": {...}, "gaps": [...], "quantization": {...}, "dropouts": {...}, "unsigned_current":
// {...}, "saturation": {...}}]}; spans as {"first", "last", "t_first_s", "t_last_s"} with first
// and last the source labels.
std::string FormatQualityJson(const QualityReport& report);

// `text` as a JSON string literal (quotes and escapes included).
std::string JsonString(const std::string& text);

}  // namespace wmrid
