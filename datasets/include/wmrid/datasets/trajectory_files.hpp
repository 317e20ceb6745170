// Desired-trajectory files (DESIGN.md §4, §5): YAML/JSON trajectory specs and desired
// trajectory tables (CSV), read into plain data; control/ turns them into a Trajectory or a
// Reference (control/include/wmrid/control/trajectory.hpp, reference.hpp).
#pragma once

#include <string>
#include <vector>

namespace wmrid {

// The payload a preset carries (DESIGN.md §5, thesis §6.4, §6.5): a mass at the end of a rigid arm
// hung from a pivot above G. Plain data; whoever builds the plant turns it into LoadParams.
struct LoadSpec {
  bool present = false;
  double mass_kg = 0.0;         // m_E
  double arm_length_m = 0.0;    // z: pivot to load centre
  double pivot_height_m = 0.0;  // k: pivot above G
};

// One segment of path and time law (control/trajectory.hpp's header comment). Speeds are along
// the lane, and at the segment ends, where the slope is zero, they are the forward speed u1.
struct TrajectorySegment {
  double along_m = 0.0;           // x_l > 0
  double lateral_offset_m = 0.0;  // y_l: > 0 to the left, < 0 to the right, 0 straight
  double duration_s = 0.0;        // T > 0
  double start_speed_mps = 0.0;   // >= 0
  double end_speed_mps = 0.0;     // >= 0
};

TrajectorySegment RestToRest(double along_m, double duration_s, double lateral_offset_m = 0.0);
TrajectorySegment RestToSpeed(double along_m, double duration_s, double end_speed_mps);
TrajectorySegment ConstantSpeed(double along_m, double duration_s);  // at along_m / duration_s
TrajectorySegment SpeedToRest(double along_m, double duration_s, double start_speed_mps);

// A trajectory spec as read: the segments are checked key by key here; whether they join into a
// trajectory (speeds, rest at the ends, no reversal) is checked when control/ builds it, and a
// problem there is reported on `segments_key` of `file`.
struct TrajectorySpec {
  std::string file;
  std::string name;
  std::vector<TrajectorySegment> segments;
  LoadSpec load;
  std::string segments_key;  // "duration_s" (lane change) or "segments" (straight)
};

// A custom trajectory from a YAML or JSON spec read with cv::FileStorage (YAML files start with
// the "%YAML:1.0" line cv::FileStorage requires):
//   type: lane_change           length_m, offset_m, duration_s
//   type: straight              segments: [{law, length_m, duration_s, speed_mps}, ...]
//                               law: rest_to_rest | rest_to_speed | constant_speed | speed_to_rest
//                               (speed_mps: end speed / start speed; constant: length / duration)
// optional: name (default: the file name), load: {mass_kg, arm_length_m, pivot_height_m}.
// Any problem throws wmrid::InputError naming the file and the dotted key.
TrajectorySpec ReadTrajectorySpecFile(const std::string& path);

// The desired state at one instant (DESIGN.md §4 columns).
struct DesiredState {
  double t_s = 0.0;
  double s_m = 0.0;           // path length
  double psi_rad = 0.0;       // heading
  double u1_mps = 0.0;        // forward speed ds/dt
  double u6_radps = 0.0;      // yaw rate dpsi/dt
  double du1_mps2 = 0.0;
  double du6_radps2 = 0.0;
  double x_m = 0.0;           // position of G in the lane frame
  double y_m = 0.0;
};

struct DesiredTable {
  std::string name;                // the `trajectory` metadata, else the path
  std::vector<DesiredState> rows;  // t_s = 0, dt, 2 dt, ...
  LoadSpec load;
};

// A DESIGN.md §4 desired trajectory table: columns t_s, s_m, psi_rad, u1_mps, u6_radps,
// du1_mps2, du6_radps2 (x_m, y_m optional; the joint columns are ignored); t_s from 0 in uniform
// steps. Optional metadata: `trajectory` (the name), `load_mass_kg`, `load_arm_length_m`,
// `load_pivot_height_m` (all three or none). Throws InputError naming file, line and column.
DesiredTable ReadDesiredTable(const std::string& path);

}  // namespace wmrid
