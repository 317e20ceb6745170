// The floor torques' effect on a shooting segment's residuals: the model's Jet linearisation
// along the simulated segment, in a translation unit of its own (it instantiates the integrator
// with the state-and-torque Jet; output_error_noise.cpp builds the noise model from it).
#include "output_error_internal.hpp"
#include "wmrid/models/integrators.hpp"

namespace wmrid::id {
namespace oe {

// Sensitivity G of the raw residuals to the floor torques (dL, dR) of each period of the segment,
// by the model's linearisation along the simulated segment (columns 2k, 2k + 1: period k).
Eigen::MatrixXd DisturbanceSensitivity(const SegmentModel& model, const RobotParams<double>& p, const double* s0) {
  const ShootingSegment& seg = *model.seg;
  const ShootingRun& run = *model.run;
  const int P = seg.periods, m = model.NumResiduals(), nch = model.Channels();
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(m, 2 * P);
  if (seg.held) return G;  // at rest the wheels stick: the floor torque moves nothing
  using StateJet = ceres::Jet<double, kStateSize + 2>;  // the state and the two floor torques
  const RobotParams<StateJet> pj = p.Cast<StateJet>();
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(kStateSize, 2 * P);  // d x_i / d (d_0 .. d_{P-1})
  VehicleState<double> x;
  for (int i = 0; i < kStateSize; ++i) x[i] = s0[i];
  auto measured = [&](int i) {
    int c = 0;
    G.row(i * nch + c++) = S.row(kThetaLeft);
    G.row(i * nch + c++) = S.row(kThetaRight);
    if (run.swing) G.row(i * nch + c) = S.row(kSwing);
  };
  const int rows = model.MeasuredRows();
  for (int i = 0; i < P; ++i) {
    if (i < rows) measured(i);
    const auto k = static_cast<std::size_t>(seg.first_row + i);
    VehicleState<StateJet> xj;
    for (int c = 0; c < kStateSize; ++c) xj[c] = StateJet(x[c], c);
    const DriveInput<StateJet> in{StateJet(run.current_left_A[k]), StateJet(run.current_right_A[k]), StateJet(0.0, kStateSize), StateJet(0.0, kStateSize + 1)};
    const VehicleState<StateJet> y = IntegrateHeld(pj, xj, in, run.period_s, model.substeps, false);
    Eigen::Matrix<double, kStateSize, kStateSize> A;
    Eigen::Matrix<double, kStateSize, 2> B;
    for (int r = 0; r < kStateSize; ++r) {
      x[r] = y[r].a;
      A.row(r) = y[r].v.head<kStateSize>().transpose();
      B.row(r) = y[r].v.tail<2>().transpose();
    }
    S = A * S;
    S.middleCols(2 * i, 2) += B;
  }
  if (rows > P) measured(P);
  if (seg.has_next) {
    const int d = model.NumMeasured();
    const double r = p.geometry.wheel_radius_m, b = p.geometry.half_track_m;
    G.row(d + 0) = S.row(kThetaLeft);
    G.row(d + 1) = S.row(kThetaRight);
    G.row(d + 2) = S.row(kSwing);
    G.row(d + 3) = (S.row(kU1) - b * S.row(kU6)) / r;
    G.row(d + 4) = (S.row(kU1) + b * S.row(kU6)) / r;
    G.row(d + 5) = S.row(kU7);
  }
  return G;
}

}  // namespace oe
}  // namespace wmrid::id
