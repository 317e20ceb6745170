// Run log of DESIGN.md §4: one CSV row per control sample, '# format: wmrid-run-log 1'.
//
// Metadata: format (required), control_period_s (required, > 0), robot, trajectory, controller,
// seed (unsigned integer), synthetic (free text: how the log was made), load_present (0/1,
// true/false); any other metadata is kept in extra_metadata, in file order.
// Columns: t_s, wheel_{left,right}_rad, current_{left,right}_A (required); dac_{left,right}_V
// (optional, both or none: a log without them is current-only, as a real robot's usually is);
// swing_rad (optional); s_d_m, psi_d_rad, u1_d_mps, u6_d_radps (optional, all four or none: a log
// without them was driven by hand). Any other column (all cells are numbers) is kept by name in
// extra_columns, in file order, e.g. imu_yaw_rate_radps, imu_accel_forward_mps2.
// t_s is strictly increasing in steps of control_period_s (1e-6 relative); at least 3 rows.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "wmrid/datasets/csv.hpp"

namespace wmrid {

struct RunLog {
  std::string path;  // where it was read from ("" if built in memory)
  std::string robot, trajectory, controller, synthetic_note;
  double control_period_s = 0.1;
  std::uint64_t seed = 0;
  bool load_present = false;
  std::vector<std::pair<std::string, std::string>> extra_metadata;
  std::vector<double> t_s, wheel_left_rad, wheel_right_rad, dac_left_V, dac_right_V, current_left_A, current_right_A;
  std::vector<double> swing_rad;                               // empty if absent
  std::vector<double> s_d_m, psi_d_rad, u1_d_mps, u6_d_radps;  // empty if absent (all four or none)
  // Further numeric columns by name, in file order (written after the columns above).
  std::vector<std::pair<std::string, std::vector<double>>> extra_columns;

  std::size_t size() const { return t_s.size(); }
  bool has_swing() const { return !swing_rad.empty(); }
  bool has_desired() const { return !s_d_m.empty(); }
  // False for a current-only log: dac_left_V and dac_right_V are then empty.
  bool has_dac() const { return !dac_left_V.empty(); }
  // The extra column `name`, or nullptr when the log has none of that name.
  const std::vector<double>* Extra(const std::string& name) const;
};

// Throws InputError(log.path, 0, 0, "dac_left_V", ...) for a current-only log, naming `what`
// (the computation that needs the commanded voltages, and the way out where there is one).
void RequireDac(const RunLog& log, const std::string& what);

inline constexpr const char* kRunLogFormat = "wmrid-run-log 1";
inline constexpr double kRunLogPeriodTolerance = 1e-6;  // relative, on each step of t_s
inline constexpr std::size_t kRunLogMinRows = 3;

// Throws InputError naming the file and the line (and column or metadata key) of the problem.
RunLog ReadRunLog(const std::string& path);

// The metadata of a run log (any robot's) read as a CSV table: format (required), control_period_s
// (required, 1e-5 .. 100 s), seed, load_present, robot, trajectory, controller, synthetic; the rest
// in extra_metadata. InputError naming the file and the metadata line otherwise.
struct RunLogHeader {
  std::string robot, trajectory, controller, synthetic_note;
  double control_period_s = 0.1;
  std::uint64_t seed = 0;
  bool load_present = false;
  std::vector<std::pair<std::string, std::string>> extra_metadata;
};
RunLogHeader ReadRunLogHeader(const CsvTable& table);
// The metadata lines a run log is written with, in file order (format first). Throws
// std::invalid_argument for a period that is not positive or an extra key that is reserved.
std::vector<std::pair<std::string, std::string>> RunLogMetadata(const RunLogHeader& header);
// The sample times of a log read from `path`: strictly increasing in steps of `period_s`
// (kRunLogPeriodTolerance); otherwise InputError at the row's line (row_line[i], 0 if absent)
// naming the step, a gap or a mismatched period.
void CheckRunLogTimes(const std::string& path, const std::vector<double>& t_s, const std::vector<int>& row_line,
                      double period_s);
// Throws std::invalid_argument if the columns differ in length, the DAC columns are not both or
// none, the desired columns are not all four or none, an extra column has a standard column's
// name, a name twice or a name the CSV reader would not read back, a value is not finite, or metadata would not read back (a clash of an
// extra_metadata key with a reserved one, a newline).
std::string FormatRunLog(const RunLog& log);
void WriteRunLog(const std::string& path, const RunLog& log);

}  // namespace wmrid
