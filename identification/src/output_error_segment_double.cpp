// A shooting segment's simulation in double (residuals without derivatives, the noise model's
// raw residuals) and the analytic Jacobian of its continuity defects.
#include "output_error_segment.hpp"

namespace wmrid::id::oe {

template void SegmentModel::Raw<double>(const double*, const double*, const double*, double*) const;

Eigen::MatrixXd SegmentModel::NextStateJacobian(const double* x) const {
  const RobotParams<double> p = table->Make<double>(x, run->load);
  const double r = p.geometry.wheel_radius_m, b = p.geometry.half_track_m;
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(NumResiduals(), kStateSize);
  const int m = NumMeasured();
  D(m + 0, kThetaLeft) = D(m + 1, kThetaRight) = D(m + 2, kSwing) = D(m + 5, kU7) = -1;
  D(m + 3, kU1) = D(m + 4, kU1) = -1 / r;
  D(m + 3, kU6) = b / r;
  D(m + 4, kU6) = -b / r;
  return D;
}

}  // namespace wmrid::id::oe
