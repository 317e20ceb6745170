// Pieces of the output-error estimator shared by its translation units (not installed API).
//
// A segment's simulation is a template on the scalar type (SegmentModel::Raw), defined in
// output_error_segment.hpp and instantiated in translation units of its own: double
// (output_error_segment_double.cpp) and the Jet of the Jacobians (output_error_segment_jet.cpp).
#pragma once

#include <ceres/jet.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

#include "internal.hpp"
#include "wmrid/identification/output_error.hpp"

namespace wmrid::id::oe {

constexpr int kMinPeriods = 3;
constexpr int kStateSize = 6;
// Derivative columns carried per simulation pass: the default table (7 parameters) and the
// segment's initial state fit in one pass.
constexpr int kJetColumns = 16;

inline bool ProcessNoise(const OutputErrorConfig& c) { return c.noise == OutputNoise::kProcess; }

// A held segment integrates the swing alone (SwingAcceleration, cheap) and, over a long swing
// release, determines the pendulum frequency to 1e-5: it takes 4x the RK4 steps of a moving one so
// that the integrator's phase error stays below that.
constexpr int kHeldSubstepFactor = 4;
using Jet = ceres::Jet<double, kJetColumns>;

// The unweighted residuals of one segment (see output_error.hpp): measured rows, then the defects.
struct SegmentModel {
  const ParamTable* table;
  const ShootingRun* run;
  const ShootingSegment* seg;
  int substeps;

  int MeasuredRows() const { return seg->has_next ? seg->periods : seg->periods + 1; }
  int Channels() const { return seg->held ? 1 : (run->swing ? 3 : 2); }
  int NumMeasured() const { return MeasuredRows() * Channels(); }
  int NumResiduals() const { return NumMeasured() + (seg->has_next ? kStateSize : 0); }

  // The residuals' predicted measurement at `row` from the state s (T: VehicleState<T>).
  template <typename State, typename T>
  void Measure(const State& s, int row, T* out) const;
  // x: the estimated parameters, s0: the segment's initial state, s1: the next segment's (may be
  // null without a successor; held constant here, its Jacobian is analytic).
  template <typename T>
  void Raw(const T* x, const T* s0, const double* s1, T* out) const;
  // d(raw)/d(s1): -1 on the angle and swing-rate defects, the wheel-rate map on (u1, u6).
  Eigen::MatrixXd NextStateJacobian(const double* x) const;
};
extern template void SegmentModel::Raw<double>(const double*, const double*, const double*, double*) const;
extern template void SegmentModel::Raw<Jet>(const Jet*, const Jet*, const double*, Jet*) const;

inline SegmentModel MakeModel(const ParamTable& table, const ShootingRun& run, const ShootingSegment& seg,
                       const OutputErrorConfig& c) {
  const int substeps = std::max(1, c.substeps) * (seg.held ? kHeldSubstepFactor : 1);
  return SegmentModel{&table, &run, &seg, substeps};
}

// The state components a segment holds constant: at rest the wheels, without a load the swing.
std::vector<int> ConstantComponents(const ShootingRun& run, const ShootingSegment& seg);

// The parts of a segment's residual covariance C = D + sigma_d^2 G Q0 G': D diagonal (encoder
// quantization on the measured rows, the continuity floors on the defects), Q0 the unit-variance
// Gauss-Markov correlation of the per-period floor torques, phi^|k - l| within a wheel.
struct SegmentNoise {
  Eigen::VectorXd d;   // diagonal of D
  Eigen::MatrixXd gq;  // G Q0^(1/2) (m x 2P): the disturbance's share is sigma_d^2 gq gq'
};
// Sensitivity G of the raw residuals to the floor torques (dL, dR) of each period of the segment
// (columns 2k, 2k + 1: period k), by the model's linearisation (output_error_sensitivity.cpp).
Eigen::MatrixXd DisturbanceSensitivity(const SegmentModel& model, const RobotParams<double>& p, const double* s0);
// The noise of one segment at parameters p and initial state s0; phi: the floor torque's
// correlation from one period to the next (output_error_noise.cpp).
SegmentNoise MakeSegmentNoise(const SegmentModel& model, const RobotParams<double>& p, const double* s0,
                              const OutputErrorConfig& config, double phi);
// C = D + sigma_d^2 G Q0 G' for a floor-torque std sigma_d per wheel [N m].
Eigen::MatrixXd Covariance(const SegmentNoise& n, double sigma_d);
// The lower-triangular inverse Cholesky factor of C.
Eigen::MatrixXd Whitening(const Eigen::MatrixXd& C);
// sigma_d from the raw residuals at a solution (see output_error_noise.cpp).
double EstimateDisturbanceStd(const std::vector<SegmentNoise>& noise, const std::vector<Eigen::VectorXd>& raw,
                              const std::vector<int>& dof_per_segment);

// fn(j) for j in [0, count) on up to `threads` threads (each j touches only its own outputs).
template <typename Fn>
void ParallelFor(std::size_t count, int threads, const Fn& fn) {
  const std::size_t workers = std::min<std::size_t>(static_cast<std::size_t>(std::max(1, threads)), count);
  if (workers <= 1) {
    for (std::size_t j = 0; j < count; ++j) fn(j);
    return;
  }
  std::vector<std::thread> pool;
  for (std::size_t w = 0; w < workers; ++w)
    pool.emplace_back([&, w] {
      for (std::size_t j = w; j < count; j += workers) fn(j);
    });
  for (auto& t : pool) t.join();
}

}  // namespace wmrid::id::oe
