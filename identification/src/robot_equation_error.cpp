// Equation error over the generic inverse dynamics (robot_equation_error.hpp).
#include "wmrid/identification/robot_equation_error.hpp"

#include <ceres/ceres.h>

#include <cmath>
#include <memory>
#include <stdexcept>

#include "wmrid/models/robot/regressor.hpp"

namespace wmrid::id {
namespace {

constexpr int kStride = 4;

// One block of samples; the base parameters are the only parameter block.
class RobotEquationErrorResidual {
 public:
  RobotEquationErrorResidual(const BaseParameterResult* base, const robot::RobotDescription<double>* ref,
                             std::vector<RobotSample> samples, int n_speeds)
      : base_(base), ref_(ref), samples_(std::move(samples)), n_(n_speeds) {}

  static ceres::CostFunction* Create(const BaseParameterResult* base, const robot::RobotDescription<double>* ref,
                                     std::vector<RobotSample> samples, int n_speeds) {
    const int rows = static_cast<int>(samples.size()) * n_speeds;
    auto* cost = new ceres::DynamicAutoDiffCostFunction<RobotEquationErrorResidual, kStride>(
        new RobotEquationErrorResidual(base, ref, std::move(samples), n_speeds));
    cost->AddParameterBlock(static_cast<int>(base->base.size()));
    cost->SetNumResiduals(rows);
    return cost;
  }

  template <typename T>
  bool operator()(T const* const* params, T* residuals) const {
    const robot::RobotDescription<T> d = DescriptionFromBase(*base_, *ref_, params[0]);
    if (robot::FindProblem(d, static_cast<robot::DescriptionProblem*>(nullptr))) return false;  // e.g. a mass < 0
    const robot::RobotModel<T> model = robot::Assemble(d);
    for (std::size_t k = 0; k < samples_.size(); ++k) {
      const RobotSample& s = samples_[k];
      robot::Configuration<T> q;
      q.swing_rad = T(s.q.swing_rad);
      for (int c = 0; c < robot::kMaxUnits; ++c) q.steer_rad[static_cast<std::size_t>(c)] = T(s.q.steer_rad[static_cast<std::size_t>(c)]);
      const robot::Vec4<T> u = s.u.cast<T>(), ud = s.u_dot.cast<T>();
      robot::MotorInput<T> in;
      in.current_A = s.current_A.cast<T>();
      const robot::Vec4<T> need = robot::RequiredGeneralisedForce(model, q, u, ud);
      const robot::Vec4<T> motor = robot::MotorGeneralisedForce(model, q, u, in);
      for (int j = 0; j < n_; ++j) residuals[static_cast<int>(k) * n_ + j] = need[j] - motor[j];
    }
    return true;
  }

 private:
  const BaseParameterResult* base_;
  const robot::RobotDescription<double>* ref_;
  std::vector<RobotSample> samples_;
  int n_;
};

}  // namespace

RobotEquationErrorResult IdentifyRobotEquationError(const RobotEquationErrorRequest& rq) {
  if (rq.samples.empty()) throw std::invalid_argument("equation error: no samples");
  if (rq.samples_per_block < 1) throw std::invalid_argument("equation error: samples_per_block must be >= 1");
  RobotEquationErrorResult out;
  out.base = ComputeBaseParameters(rq.base);
  const robot::RobotModel<double> model = robot::Assemble(rq.base.description);
  const int n = model.n;
  const std::size_t nb = out.base.base.size();
  std::vector<double> beta(nb);
  for (std::size_t i = 0; i < nb; ++i) beta[i] = out.base.base[i].value;
  ceres::Problem problem;
  for (std::size_t start = 0; start < rq.samples.size(); start += static_cast<std::size_t>(rq.samples_per_block)) {
    const std::size_t end = std::min(rq.samples.size(), start + static_cast<std::size_t>(rq.samples_per_block));
    std::vector<RobotSample> block(rq.samples.begin() + static_cast<std::ptrdiff_t>(start),
                                   rq.samples.begin() + static_cast<std::ptrdiff_t>(end));
    problem.AddResidualBlock(RobotEquationErrorResidual::Create(&out.base, &rq.base.description, std::move(block), n),
                             nullptr, beta.data());
  }
  // A combination of wheel parameters that are all zero in the description (massless wheels) is
  // held at zero: the model leaves a massless wheel out, so the currents carry no gradient for it.
  out.held.assign(nb, false);
  std::vector<int> constant;
  for (std::size_t i = 0; i < nb; ++i) {
    bool massless_wheels = true;
    for (const BaseTerm& t : out.base.base[i].terms) {
      const PhysicalParameter& p = out.base.parameters[static_cast<std::size_t>(t.parameter)];
      const bool wheel = p.kind == PhysicalParameter::Kind::kUnitMass || p.kind == PhysicalParameter::Kind::kUnitSpinInertia ||
                         p.kind == PhysicalParameter::Kind::kUnitYawInertia;
      massless_wheels = massless_wheels && wheel && p.value == 0;
    }
    if (massless_wheels) {
      out.held[i] = true;
      constant.push_back(static_cast<int>(i));
    }
  }
  if (static_cast<std::size_t>(constant.size()) == nb) throw std::invalid_argument("equation error: nothing to estimate");
  if (!constant.empty()) problem.SetManifold(beta.data(), new ceres::SubsetManifold(static_cast<int>(nb), constant));
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = rq.max_iterations;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  out.usable = summary.IsSolutionUsable();
  out.iterations = static_cast<int>(summary.iterations.size());
  out.value = beta;
  const double rows = static_cast<double>(rq.samples.size()) * n;
  out.rms_residual = std::sqrt(2 * summary.final_cost / rows);
  out.std.assign(nb, NAN);
  if (out.usable && rows > static_cast<double>(nb - constant.size())) {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    ceres::Covariance cov(co);
    const std::vector<std::pair<const double*, const double*>> blocks = {{beta.data(), beta.data()}};
    if (cov.Compute(blocks, &problem)) {
      std::vector<double> C(nb * nb);
      cov.GetCovarianceBlock(beta.data(), beta.data(), C.data());
      const double free_count = static_cast<double>(nb - constant.size());
      const double sigma2_free = 2 * summary.final_cost / (rows - free_count);
      for (std::size_t i = 0; i < nb; ++i) out.std[i] = out.held[i] ? 0.0 : std::sqrt(C[i * nb + i] * sigma2_free);
    }
  }
  return out;
}

}  // namespace wmrid::id
