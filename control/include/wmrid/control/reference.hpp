// The desired motion a controller tracks, at any instant: a Chapter 5 trajectory evaluated
// exactly, or a DESIGN.md §4 desired trajectory table (e.g. written by `wmrid trajectory`)
// interpolated between its rows. After the end it holds the final pose at rest (§7.3.1: the
// loop runs on for 10 s so the controllers settle), before 0 the start pose.
//
// Also here: how a trajectory's load becomes the robot's (DESIGN.md §5: the preset's load
// overrides `load.present` of a parameter file).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "wmrid/control/trajectory.hpp"
#include "wmrid/models/params.hpp"

namespace wmrid {

class Reference {
 public:
  explicit Reference(Trajectory trajectory);
  // Rows at t = 0, dt, 2 dt, ... (dt > 0); s, psi by cubic Hermite on (s, u1), (psi, u6), the
  // speeds by Hermite on (u, du), the accelerations linearly. Throws std::invalid_argument for
  // fewer than 2 rows, non-uniform or non-finite times.
  Reference(std::string name, std::vector<DesiredState> rows, LoadSpec load = {});

  DesiredState At(double t_s) const;
  const std::string& name() const { return name_; }
  const LoadSpec& load() const { return load_; }
  double duration_s() const { return duration_s_; }
  const Trajectory* trajectory() const { return trajectory_ ? &*trajectory_ : nullptr; }

 private:
  std::string name_;
  LoadSpec load_;
  double duration_s_ = 0;
  std::optional<Trajectory> trajectory_;
  std::vector<DesiredState> rows_;
  double dt_ = 0;
};

// A DESIGN.md §4 desired trajectory table (datasets/trajectory_files.hpp, ReadDesiredTable) as a
// Reference.
Reference ReadReferenceCsv(const std::string& path);

// The preset name, else a DESIGN.md §4 table (*.csv), else a YAML/JSON spec (ReadTrajectorySpec).
Reference LoadReference(const std::string& name_or_path);

// Gives `config` the trajectory's load: load.present from the spec; when present, its mass, arm
// and pivot height, with the file's principal inertias scaled by the mass ratio (the same discs,
// more of them: App. C) when the file has a load mass. Pivot offset and damping stay the file's.
void ApplyLoad(const LoadSpec& load, RobotConfig* config);

// The longest closed-loop run: 2,000,000 samples (55 h at 10 Hz); the run's states, log and
// desired columns take about 1 kB a sample, so about 2 GB.
inline constexpr double kMaxRunSamples = 2e6;

// Control samples for a trajectory of `duration_s` plus `settle_s` (§7.3.1: 10 s):
// rows k T for k = 0 .. ceil((duration + settle) / T). More than kMaxRunSamples is
// std::invalid_argument with the estimate.
int RunSamples(double duration_s, double period_s, double settle_s = 10.0);

}  // namespace wmrid
