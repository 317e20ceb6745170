// Desired trajectories of the thesis, Chapter 5: lane changes and multi-segment straight lines.
//
// Frame: a local lane frame with its origin at the start pose, x along the lane, y across it
// (left positive, as n2), heading psi from x towards y. Units SI, named in the fields.
//
// Each segment is one "lazy-S" (Eq. 5.8) of along-lane length x_l and lateral offset y_l
// (y_l = 0: a straight line),
//     y(x) = y_l eta(x / x_l),   eta(chi) = 10 chi^3 - 15 chi^4 + 6 chi^5,
// zero slope and curvature at both ends, traversed with a quintic time law on x (Eqs. 5.9-5.13),
//     x(t) = x_l chi(tau),  tau = t / T,  chi = c1 tau + c3 tau^3 + c4 tau^4 + c5 tau^5,
//     c1 = chi'_0,  c3 = 10 B - 4 A,  c4 = 7 A - 15 B,  c5 = 6 B - 3 A,
//     A = chi'_1 - chi'_0,  B = 1 - chi'_0,  chi'_{0,1} = (T / x_l) v_{start,end}   (Eq. 5.12),
// which solves the 3x3 system of Eq. 5.13: zero acceleration at both ends, speeds v_start, v_end.
// Rest to rest gives c = (0, 10, -15, 6). Consecutive segments join with equal speed and zero
// acceleration, so position, speed and acceleration are continuous (the jerk is not, §8.2.1).
//
// With p = y', q = y'', w = y''' (d/dx) and the dots d/dt of the time law:
//     s    = integral of sqrt(1 + p^2) dx          (Gauss-Legendre; exact for straight lines)
//     psi  = atan(p)                                (Eq. 5.2)
//     u1   = ds/dt = sqrt(1 + p^2) xdot
//     kappa = dpsi/ds = q / (1 + p^2)^(3/2)         (Eq. 5.5)
//     u6   = dpsi/dt = kappa u1
//     du1  = sqrt(1 + p^2) xddot + p q xdot^2 / sqrt(1 + p^2)
//     du6  = (dkappa/ds) u1^2 + kappa du1,  dkappa/ds = [w / (1 + p^2)^(3/2) - 3 p q^2 / (1 + p^2)^(5/2)] / sqrt(1 + p^2)
// These equal the thesis's Cartesian forms (Eqs. 5.15-5.19); the scan prints the third
// derivatives in Eqs. 5.17-5.19 as barred symbols and the x-coefficient of Eq. 5.10 as "x_1".
//
// Joint table (Eq. 5.20 with Eq. 3.30): dtheta_{L,R} = (u1 -+ b u6) / r, and, because s and psi
// are the integrals of u1 and u6 from a zero start, theta_{L,R} = (s -+ b psi) / r exactly.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "wmrid/datasets/trajectory_files.hpp"

namespace wmrid {

// A validated sequence of segments starting at rest at the origin with heading 0 and ending at
// rest with heading 0. Immutable; the per-segment coefficients and arc-length tables are built once.
class Trajectory {
 public:
  // Throws std::invalid_argument for non-finite or out-of-domain values, a speed jump between
  // segments, a start or an end not at rest, or a time law that would reverse along the path.
  Trajectory(std::string name, std::vector<TrajectorySegment> segments, LoadSpec load = {});

  const std::string& name() const { return name_; }
  const LoadSpec& load() const { return load_; }
  const std::vector<TrajectorySegment>& segments() const { return segments_; }
  double duration_s() const { return duration_s_; }
  double path_length_m() const { return path_length_m_; }  // s at the end
  double end_x_m() const { return end_x_m_; }              // final position in the lane frame
  double end_y_m() const { return end_y_m_; }

 private:
  friend DesiredState Evaluate(const Trajectory& trajectory, double t_s);
  struct Piece {
    double t0_s, x0_m, y0_m, s0_m;  // segment start: time, lane-frame position, path length
    double c1, c3, c4, c5;          // time law chi(tau)
    std::vector<double> panel_s_m;  // arc length from the segment start at the panel boundaries
  };
  std::string name_;
  std::vector<TrajectorySegment> segments_;
  LoadSpec load_;
  std::vector<Piece> pieces_;
  double duration_s_ = 0.0;
  double path_length_m_ = 0.0;
  double end_x_m_ = 0.0;
  double end_y_m_ = 0.0;
};

// The state at time t_s. Before 0: the start pose at rest; after the end: the final pose with zero
// speeds and accelerations. Throws std::invalid_argument for a non-finite t_s.
DesiredState Evaluate(const Trajectory& trajectory, double t_s);

// The desired trajectory table of DESIGN.md §4 / thesis §8.2.3, one row per control period.
struct TrajectoryTable {
  std::vector<double> t_s, s_m, psi_rad, u1_mps, u6_radps, du1_mps2, du6_radps2, x_m, y_m;
  // joint table (Eq. 5.20)
  std::vector<double> theta_left_rad, theta_right_rad, dtheta_left_radps, dtheta_right_radps,
      ddtheta_left_radps2, ddtheta_right_radps2;
  std::size_t size() const { return t_s.size(); }
};

// Rows at t = k * period_s for k = 0 .. ceil(duration / period) (the last row holds the end).
// wheel_radius_m (r) and half_track_m (b) > 0. Throws std::invalid_argument on bad arguments.
TrajectoryTable Sample(const Trajectory& trajectory, double wheel_radius_m, double half_track_m,
                       double period_s = 0.1);

// Peak magnitudes over the trajectory, found on a grid of step_s and refined by golden-section
// search around the best grid point (the functions are smooth within a segment).
struct TrajectoryPeaks {
  double u1_mps = 0.0;
  double du1_mps2 = 0.0;
  double u6_radps = 0.0;
  double du6_radps2 = 0.0;
};
TrajectoryPeaks FindPeaks(const Trajectory& trajectory, double step_s = 0.01);

// A single-segment lane change from rest to rest (thesis §5.3): along_m = x_l, offset_m = y_l.
Trajectory MakeLaneChange(std::string name, double along_m, double offset_m, double duration_s,
                          LoadSpec load = {});

// The presets of DESIGN.md §5 by name: SL_1, SL_2, LC_1, LC_2, SLC_1, MLC_1, HLC_1, HSLC.
// An unknown name throws std::invalid_argument listing the valid ones.
std::vector<std::string> PresetNames();
Trajectory MakePreset(const std::string& name);

// The trajectory a spec describes (datasets/trajectory_files.hpp); a problem with how its segments
// join throws InputError naming the spec's file and key.
Trajectory TrajectoryFromSpec(const TrajectorySpec& spec);
// ReadTrajectorySpecFile, then TrajectoryFromSpec.
Trajectory ReadTrajectorySpec(const std::string& path);

}  // namespace wmrid
