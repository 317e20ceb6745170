// Import of foreign logs into the run-log format (DESIGN.md §4, §10), driven by a mapping file.
//
// Sources: CSV files of any layout (several files per run joined on time), ROS 2 bags in the
// rosbag2 sqlite3 storage (.db3) and in MCAP (.mcap), CDR-decoded.
//
// The mapping file (YAML or JSON, read through OpenStructuredFile) names, per channel, the source
// column (CSV) or message field (bag), the physical quantity it is, the wheel side, the unit and
// a scale and a sign: value = sign * scale * unit_factor * raw, in the run log's SI unit. See
// datasets/borealtc/mapping.yaml for a CSV example; the keys:
//   format: "wmrid-import-mapping 1"           (required)
//   robot: NAME                                ('# robot:' of the logs)
//   robot_description: PATH                   (recorded as '# robot_description:'; not read)
//   period_s: T | rate_hz: F                   (the control period the runs are resampled onto)
//   wheel_radius: R, wheel_separation: W       (m; ROS 2 diff_drive_controller names; the radius
//                                               turns m/s wheel speeds into rad/s; both are
//                                               recorded as '# wheel_radius_m:', '# half_track_m:')
//   left_wheel_names: [..], right_wheel_names: [..]   (JointState joints of each side; several
//                                               joints of a side are averaged; defaults
//                                               [left_wheel_joint], [right_wheel_joint])
//   folder_metadata: KEY                       (the run's folder name is recorded as '# KEY:')
//   metadata: {key: value, ...}                (recorded as is)
//   csv: {files: [FILE, ...]}   or   rosbag2: {topics: [TOPIC, ...]}
// FILE: name (a pattern with one "{run}", e.g. "pro_{run}.csv"; the first file's matches define
//   the runs), optional (true: a run without it is imported without its channels, and a note
//   says so), delimiter (one character, default ","), header_line (1-based line of the column
//   names, default 1; 0: no header, columns are numbered from 1), data_line (first data line,
//   default header_line + 1), time: {column, unit: s|ms|us|ns} or {sec, nsec}, channels: [CHANNEL].
// TOPIC: topic, type (optional check against the bag), stamp: header|receive (default header
//   where the message has one), channels: [CHANNEL] (for JointState, one per field, both sides).
// CHANNEL: column (CSV: the header name, or the 1-based number without a header) or field (bag),
//   quantity (below), side (left|right for wheel quantities), unit, scale (default 1), sign
//   (1 or -1, default 1), resample (linear|hold|mean; default by quantity), name (quantity
//   "extra": the run-log column).
//
// Quantities, their run-log columns and default resampling:
//   wheel_angle      wheel_{side}_rad     rad    linear
//   wheel_speed      wheel_{side}_rad     rad/s  linear onto the grid, then integrated to an
//                                                angle by the trapezoid rule from 0 at the first row
//   current          current_{side}_A     A      linear
//   dac              dac_{side}_V         V      hold
//   swing_angle      swing_rad            rad    linear
//   imu_{roll,pitch,yaw}_rate     imu_*_rate_radps           rad/s  mean
//   imu_accel_{forward,lateral,vertical}  imu_accel_*_mps2   m/s2   mean
//   cmd_forward_speed, cmd_yaw_rate       cmd_u1_mps, cmd_u6_radps    hold
//   odom_forward_speed, odom_yaw_rate     odom_u1_mps, odom_u6_radps  linear
//   extra            NAME                 unit as given (factor 1 for an unknown unit name)
// Resampling: the grid is t0 + k T for k = 0.. while every channel present has samples on
// both sides (t0 the latest first sample of the channels); "linear" interpolates between the two
// source samples around a grid time, "hold" takes the last source sample at or before it (a
// command is held to the next), "mean" averages the source samples in [t - T/2, t + T/2) (an
// anti-aliasing box filter for fast channels such as a 100 Hz IMU; linear where the window
// holds none). The log's t_s is k T.
// Units: s ms us ns | rad deg rev | rad/s deg/s rpm rps m/s (wheel: / wheel_radius) | A mA |
//   V mV | m/s2 g | 1.
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "wmrid/datasets/quality.hpp"
#include "wmrid/datasets/run_log.hpp"

namespace wmrid {

inline constexpr const char* kImportMappingFormat = "wmrid-import-mapping 1";

enum class Resample { kLinear, kHold, kMean };

struct ImportChannel {
  std::string key;       // dotted mapping key, e.g. "csv.files[0].channels[2]", for messages
  std::string source;    // CSV column name or number, or the message field
  std::string quantity;  // one of the quantities above
  std::string side;      // "left", "right" or ""
  std::string column;    // the run-log column it becomes
  std::string unit;
  double factor = 1;     // sign * scale * unit factor: raw -> SI
  Resample resample = Resample::kLinear;
  bool integrate = false;  // wheel_speed: integrated to wheel_{side}_rad
};

struct ImportCsvFile {
  std::string key;
  std::string pattern;   // with one "{run}"
  bool optional = false;
  char delimiter = ',';
  int header_line = 1;   // 0: no header
  int data_line = 2;
  std::string time_column, time_sec_column, time_nsec_column;  // column, or sec + nsec
  double time_factor = 1;  // to seconds
  std::vector<ImportChannel> channels;
};

struct ImportTopic {
  std::string key;
  std::string topic, type;
  bool header_stamp = true;
  bool optional = false;
  std::vector<ImportChannel> channels;
};

struct ImportMapping {
  std::string path;
  std::string robot, robot_description, folder_metadata;
  double period_s = 0;
  double wheel_radius_m = 0, wheel_separation_m = 0;  // 0: not given
  std::vector<std::string> left_wheel_names{"left_wheel_joint"}, right_wheel_names{"right_wheel_joint"};
  std::vector<std::pair<std::string, std::string>> metadata;
  bool bag = false;  // rosbag2 topics, else CSV files
  std::vector<ImportCsvFile> files;
  std::vector<ImportTopic> topics;
};

// Throws InputError naming the mapping file and the dotted key of the problem.
ImportMapping ReadImportMapping(const std::string& path);

// One source sample stream, in SI units, before resampling.
struct ImportSignal {
  ImportChannel channel;
  QualityInput samples;  // t_s from the source's clock, value in SI, labels
};

// One run found in the input: its name, folder, source files and the signals read from them.
struct ImportedRun {
  std::string name;         // e.g. "ASPHALT_00" (folder and run id) or the bag's stem
  std::string folder;       // the name of the folder holding the run's sources
  std::vector<std::string> sources;
  std::vector<ImportSignal> signals;
  std::vector<std::string> notes;  // e.g. "imu_04.csv absent: imported without its channels"
  RunLog log;               // resampled
  QualityReport quality;    // of the source samples
};

struct ImportRequest {
  std::string mapping_path;
  std::string in_path;   // a folder (searched recursively, in name order) or one file
  std::string out_dir;   // must exist; the logs are written there as NAME.csv
};

struct ImportResult {
  ImportMapping mapping;
  std::vector<ImportedRun> runs;
  std::vector<std::string> written;  // output paths, in the order of runs
};

// Reads the sources of every run in request.in_path, resamples them and assesses their quality.
// Throws InputError for bad input (mapping, sources), naming file and line, column or key; no
// run is returned then.
ImportResult ImportRuns(const ImportRequest& request);
// Writes every run's log atomically to out_dir/NAME.csv. Throws InputError, before writing
// anything, when an output would overwrite one of the inputs or two runs share a name.
void WriteImportedRuns(const ImportRequest& request, ImportResult* result);

// The resampling step alone: the signals of one run onto the mapping's period (see above).
// Throws InputError(run_name, ...) when the signals share no time range of 3 periods or a
// wheel side has no angle or speed or no current.
RunLog ResampleRun(const ImportMapping& mapping, const std::string& run_name, const std::vector<ImportSignal>& signals);

// The signals of one run's CSV files (pattern-substituted names in `paths`, "" for an absent
// optional file), read with the mapping's layouts.
std::vector<ImportSignal> ReadCsvSignals(const ImportMapping& mapping, const std::vector<std::string>& paths);
// The signals of one bag file (.db3 or .mcap) with the mapping's topics.
std::vector<ImportSignal> ReadBagSignals(const ImportMapping& mapping, const std::string& path,
                                         std::vector<std::string>* notes);

// The JSON object printed by `wmrid import --json`: {"mapping", "runs": [{"name", "out",
// "rows", "sources", "notes", "quality"}]}.
std::string FormatImportJson(const ImportResult& result);

}  // namespace wmrid
