// The output error's noise model per shooting segment: encoder quantization, continuity floors
// and the floor torque as a Gauss-Markov process noise through the model's linearisation.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdlib>

#include "output_error_internal.hpp"

namespace wmrid::id {
namespace oe {

SegmentNoise MakeSegmentNoise(const SegmentModel& model, const RobotParams<double>& p, const double* s0,
                              const OutputErrorConfig& config, double phi) {
  SegmentNoise out;
  const int m = model.NumResiduals(), nch = model.Channels(), meas = model.NumMeasured();
  out.d.resize(m);
  for (int i = 0; i < meas; ++i) {
    const bool swing = model.seg->held || i % nch == 2;
    out.d[i] = std::pow(swing ? model.run->sigma_swing_rad : model.run->sigma_wheel_rad, 2);
  }
  for (int i = meas; i < m; ++i)
    out.d[i] = std::pow(i - meas < 3 ? config.continuity_angle_std_rad : config.continuity_rate_std_radps, 2);
  const int P = model.seg->periods;
  if (!ProcessNoise(config) || model.seg->held) {
    out.gq = Eigen::MatrixXd::Zero(m, 0);
    return out;
  }
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(2 * P, 2 * P);
  for (int k = 0; k < P; ++k)
    for (int l = 0; l < P; ++l)
      for (int w = 0; w < 2; ++w) Q(2 * k + w, 2 * l + w) = std::pow(phi, std::abs(k - l));
  const Eigen::MatrixXd L = Q.llt().matrixL();
  out.gq = DisturbanceSensitivity(model, p, s0) * L;
  return out;
}

Eigen::MatrixXd Covariance(const SegmentNoise& n, double sigma_d) {
  Eigen::MatrixXd C = (sigma_d * sigma_d) * (n.gq * n.gq.transpose());
  C.diagonal() += n.d;
  return C;
}

Eigen::MatrixXd Whitening(const Eigen::MatrixXd& C) {
  const Eigen::LLT<Eigen::MatrixXd> llt(C);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(C.rows(), C.cols());
  return llt.matrixL().solve(I);
}

// sigma_d from the raw residuals at a solution: the value at which the weighted sum of squares of
// the segments the disturbance reaches (moving ones), sum_j r_j' C_j(sigma_d)^-1 r_j, equals their
// degrees of freedom, residuals minus free state components (a moment estimator that allows for
// the fitted states; the shared parameters are few against thousands of residuals). With
// D^-1/2 G Q0 G' D^-1/2 = V diag(lambda) V' and z = V' D^-1/2 r,
// r' C^-1 r = sum_k z_k^2 / (1 + sigma_d^2 lambda_k), decreasing in sigma_d.
double EstimateDisturbanceStd(const std::vector<SegmentNoise>& noise, const std::vector<Eigen::VectorXd>& raw,
                              const std::vector<int>& dof_per_segment) {
  std::vector<Eigen::VectorXd> z2(noise.size()), lambda(noise.size());
  double dof = 0;
  for (std::size_t j = 0; j < noise.size(); ++j) {
    if (noise[j].gq.cols() == 0) continue;
    dof += dof_per_segment[j];
    const Eigen::VectorXd inv_sqrt = noise[j].d.cwiseSqrt().cwiseInverse();
    const Eigen::MatrixXd A = inv_sqrt.asDiagonal() * noise[j].gq;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A * A.transpose());
    lambda[j] = es.eigenvalues().cwiseMax(0.0);
    z2[j] = (es.eigenvectors().transpose() * inv_sqrt.cwiseProduct(raw[j])).array().square();
  }
  auto chi2 = [&](double var) {
    double s = 0;
    for (std::size_t j = 0; j < noise.size(); ++j)
      if (lambda[j].size() > 0) s += (z2[j].array() / (1.0 + var * lambda[j].array())).sum();
    return s;
  };
  if (dof <= 0 || chi2(0.0) <= dof) return 0.0;
  double lo = -30, hi = 5;  // log10 of sigma_d^2 [N^2 m^2]
  if (chi2(std::pow(10.0, hi)) > dof) return std::pow(10.0, hi / 2);
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    (chi2(std::pow(10.0, mid)) > dof ? lo : hi) = mid;
  }
  return std::pow(10.0, 0.25 * (lo + hi));
}

}  // namespace oe

using oe::Covariance;
using oe::MakeModel;
using oe::MakeSegmentNoise;
using oe::SegmentModel;

Eigen::MatrixXd SegmentResidualCovariance(const ParamTable& table, const double* x, const ShootingRun& run,
                                          const ShootingSegment& seg, const double* s0, const OutputErrorConfig& config,
                                          double disturbance_std_Nm, double correlation_time_s) {
  const SegmentModel model = MakeModel(table, run, seg, config);
  const double phi = std::exp(-run.period_s / correlation_time_s);
  return Covariance(MakeSegmentNoise(model, table.Make<double>(x, run.load), s0, config, phi), disturbance_std_Nm);
}

}  // namespace wmrid::id
