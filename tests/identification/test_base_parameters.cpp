// Base parameters computed from the generic model's regressor (identification/base_parameters.hpp):
// CONCIC III gives the hand-derived set of DESIGN.md §2-3 (Eq. 3.74); for every shipped robot the
// computed set is checked by construction (a fresh regressor is reproduced by its kept columns
// times the base map, its rank equals the count, the regressor times the parameters is the
// model's generalised force); the tricycle, omni and skid steer against sets derived by hand here.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <map>
#include <random>

#include "wmrid/datasets/robot_description.hpp"
#include "wmrid/datasets/shipped_robots.hpp"
#include "wmrid/identification/base_parameters.hpp"
#include "wmrid/models/rng.hpp"
#include "wmrid/models/robot/assembly.hpp"
#include "wmrid/models/robot/regressor.hpp"

namespace wmrid {
namespace {

using id::BaseParameterRequest;
using id::BaseParameterResult;

BaseParameterRequest Request(const std::string& robot) {
  const RobotFile f = ReadRobotDescription(ShippedRobotPath(robot));
  BaseParameterRequest rq;
  rq.description = f.model;
  rq.own_tire = f.own_tire;
  return rq;
}

// A base parameter as {physical name: coefficient}.
using Combination = std::map<std::string, double>;

Combination Terms(const BaseParameterResult& r, const std::string& base_name) {
  for (const auto& b : r.base) {
    if (b.name != base_name) continue;
    Combination c;
    for (const auto& t : b.terms) c[r.parameters[static_cast<std::size_t>(t.parameter)].name] = t.coefficient;
    return c;
  }
  ADD_FAILURE() << "no base parameter " << base_name;
  return {};
}

void ExpectCombination(const BaseParameterResult& r, const std::string& base_name, const Combination& expected) {
  const Combination got = Terms(r, base_name);
  ASSERT_EQ(got.size(), expected.size()) << base_name;
  for (const auto& [name, coefficient] : expected) {
    ASSERT_TRUE(got.count(name)) << base_name << " lacks " << name;
    EXPECT_NEAR(got.at(name), coefficient, 1e-9 * std::max(1.0, std::abs(coefficient))) << base_name << ": " << name;
  }
}

std::vector<std::string> BaseNames(const BaseParameterResult& r) {
  std::vector<std::string> names;
  for (const auto& b : r.base) names.push_back(b.name);
  return names;
}

const char* const kWheelMass = "wheels.{left,right}.mass_kg";
const char* const kWheelSpin = "wheels.{left,right}.spin_inertia_kgm2";
const char* const kWheelYaw = "wheels.{left,right}.yaw_inertia_kgm2";

// CONCIC III with its load (Eq. 3.74, DESIGN.md §2). With the load present its mass joins M11 and
// I3E joins M22 at zeta = 0; M12 = -m_E z sin(zeta) and M33 = m_E z^2 + I1E give the load's first
// moment and swing inertia; M22's sin^2(zeta) term and D2, D3 carry I2E - I3E + m_E z^2; the pivot
// damping and the tire friction stand alone. m_E z^2 is absorbed into two of them.
TEST(BaseParameters, ConcicThreeEqualsTheHandDerivedSet) {
  for (const char* robot : {"concic3", "concic3_truth"}) {
    SCOPED_TRACE(robot);
    const BaseParameterRequest rq = Request(robot);
    const BaseParameterResult r = id::ComputeBaseParameters(rq);
    const double rr = rq.description.units[0].radius_m, b = rq.description.units[0].y_m;
    ASSERT_EQ(BaseNames(r), (std::vector<std::string>{"base.body.mass_kg", "base.body.yaw_inertia_kgm2",
                                                      "base.load.mass_kg*load.arm_length_m", "base.load.inertia_kgm2[0]",
                                                      "base.load.inertia_kgm2[1]", "base.load.pivot_damping_Nms",
                                                      "base.tire.rolling_coefficient",
                                                      "base.tire.speed_coefficient_s_per_m"}));
    ExpectCombination(r, "base.body.mass_kg",
                      {{"body.mass_kg", 1}, {kWheelMass, 2}, {kWheelSpin, 2 / (rr * rr)}, {"load.mass_kg", 1}});
    ExpectCombination(r, "base.body.yaw_inertia_kgm2",
                      {{"body.yaw_inertia_kgm2", 1},
                       {kWheelMass, 2 * b * b},
                       {kWheelSpin, 2 * b * b / (rr * rr)},
                       {kWheelYaw, 2},
                       {"load.inertia_kgm2[2]", 1}});
    ExpectCombination(r, "base.load.mass_kg*load.arm_length_m", {{"load.mass_kg*load.arm_length_m", 1}});
    ExpectCombination(r, "base.load.inertia_kgm2[0]",
                      {{"load.inertia_kgm2[0]", 1}, {"load.mass_kg*load.arm_length_m^2", 1}});
    ExpectCombination(r, "base.load.inertia_kgm2[1]",
                      {{"load.inertia_kgm2[1]", 1}, {"load.inertia_kgm2[2]", -1}, {"load.mass_kg*load.arm_length_m^2", 1}});
    EXPECT_TRUE(r.not_identifiable.empty());
    // The values are DESIGN.md §3's base set (plus the load's terms): M11 = 123.75 + 2 (14.58 +
    // 0.04747 / 0.075^2) + 20 for the truth.
    const auto& d = rq.description;
    const auto& w = d.units[0];
    const double M11 = d.body.mass_kg + 2 * (w.mass_kg + w.spin_inertia_kgm2 / (rr * rr)) + d.load.mass_kg;
    EXPECT_NEAR(r.base[0].value, M11, 1e-9 * M11);
  }
}

// Without the load: exactly DESIGN.md §3's base.effective_mass_kg and base.effective_yaw_inertia_kgm2.
TEST(BaseParameters, DifferentialDriveGivesTheEffectiveMassAndYawInertia) {
  const BaseParameterRequest rq = Request("differential_drive");
  const BaseParameterResult r = id::ComputeBaseParameters(rq);
  const double rr = rq.description.units[0].radius_m, b = rq.description.units[0].y_m;
  ASSERT_EQ(BaseNames(r), (std::vector<std::string>{"base.body.mass_kg", "base.body.yaw_inertia_kgm2",
                                                    "base.tire.rolling_coefficient",
                                                    "base.tire.speed_coefficient_s_per_m"}));
  ExpectCombination(r, "base.body.mass_kg", {{"body.mass_kg", 1}, {kWheelMass, 2}, {kWheelSpin, 2 / (rr * rr)}});
  ExpectCombination(r, "base.body.yaw_inertia_kgm2",
                    {{"body.yaw_inertia_kgm2", 1}, {kWheelMass, 2 * b * b}, {kWheelSpin, 2 * b * b / (rr * rr)}, {kWheelYaw, 2}});
  const auto& d = rq.description;
  const auto& w = d.units[0];
  EXPECT_NEAR(r.base[0].value, 148.5 + 2 * (17.5 + 0.05696 / (0.075 * 0.075)), 1e-9 * 200);
  EXPECT_NEAR(r.base[1].value, d.body.yaw_inertia_kgm2 + 2 * b * b * (w.mass_kg + w.spin_inertia_kgm2 / (rr * rr)) + 2 * w.yaw_inertia_kgm2,
              1e-9 * 50);
  // Only in combination: the wheels' parameters.
  EXPECT_EQ(r.only_in_combination.size(), 3u);
}

// Per unit (no tying), a left-right difference of the wheels couples u1 and u6 (M12 = b (m_R +
// I2R/r^2 - m_L - I2L/r^2)): one more base parameter, led by the left wheel's mass.
TEST(BaseParameters, UntiedWheelsAddTheirLeftRightDifference) {
  BaseParameterRequest rq = Request("differential_drive");
  rq.tie_equal_units = false;
  const BaseParameterResult r = id::ComputeBaseParameters(rq);
  const double rr = rq.description.units[0].radius_m, b = rq.description.units[0].y_m;
  ASSERT_EQ(r.base.size(), 5u);
  ExpectCombination(r, "base.wheels.left.mass_kg",
                    {{"wheels.left.mass_kg", 1},
                     {"wheels.left.spin_inertia_kgm2", 1 / (rr * rr)},
                     {"wheels.right.mass_kg", -1},
                     {"wheels.right.spin_inertia_kgm2", -1 / (rr * rr)}});
  ExpectCombination(r, "base.body.mass_kg",
                    {{"body.mass_kg", 1}, {"wheels.right.mass_kg", 2}, {"wheels.right.spin_inertia_kgm2", 2 / (rr * rr)}});
  ExpectCombination(r, "base.body.yaw_inertia_kgm2",
                    {{"body.yaw_inertia_kgm2", 1},
                     {"wheels.right.mass_kg", 2 * b * b},
                     {"wheels.right.spin_inertia_kgm2", 2 * b * b / (rr * rr)},
                     {"wheels.left.yaw_inertia_kgm2", 1},
                     {"wheels.right.yaw_inertia_kgm2", 1}});
}

// Tricycle (Table 3.11): the body's mass centre G sits 0.3 m ahead of the rear axle, so the body's
// mass has a first moment about the axle (M12, D) the rear wheels' masses have not: m_D stands
// alone, the wheels give M11's rest 2 (m_w + I2w / r^2), and the yaw inertias add up.
TEST(BaseParameters, TricycleSeparatesBodyAndRearWheelMasses) {
  const BaseParameterRequest rq = Request("tricycle");
  const BaseParameterResult r = id::ComputeBaseParameters(rq);
  const double rr = rq.description.units[1].radius_m;
  const std::string m = "wheels.{right,left}.mass_kg", s = "wheels.{right,left}.spin_inertia_kgm2",
                    y = "wheels.{right,left}.yaw_inertia_kgm2";
  ASSERT_EQ(BaseNames(r), (std::vector<std::string>{"base.body.mass_kg", "base.body.yaw_inertia_kgm2", "base." + m,
                                                    "base.tire.rolling_coefficient",
                                                    "base.tire.speed_coefficient_s_per_m"}));
  ExpectCombination(r, "base.body.mass_kg", {{"body.mass_kg", 1}});
  ExpectCombination(r, "base.body.yaw_inertia_kgm2", {{"body.yaw_inertia_kgm2", 1}, {y, 2}});
  ExpectCombination(r, "base." + m, {{m, 1}, {s, 1 / (rr * rr)}});
}

// Omni (Table 3.21): massless units, so the body's mass and yaw inertia are all there is.
TEST(BaseParameters, OmniHasTheBodyAlone) {
  const BaseParameterResult r = id::ComputeBaseParameters(Request("omni"));
  ASSERT_EQ(BaseNames(r), (std::vector<std::string>{"base.body.mass_kg", "base.body.yaw_inertia_kgm2",
                                                    "base.tire.rolling_coefficient",
                                                    "base.tire.speed_coefficient_s_per_m"}));
  ExpectCombination(r, "base.body.mass_kg", {{"body.mass_kg", 1}});
  ExpectCombination(r, "base.body.yaw_inertia_kgm2", {{"body.yaw_inertia_kgm2", 1}});
}

// Skid steer (four slipping wheels at (+-x, +-y), all three planar speeds free): the wheels' masses
// move with the body in every direction (4 m_w with m_D, 4 (x^2 + y^2) m_w with I3D), their spin
// inertia only along the rolling direction (M11 and y^2 in M66, not the lateral speed): a base
// parameter of its own. Lateral friction: Coulomb and viscous apart.
TEST(BaseParameters, SkidSteerSeparatesTheSpinInertia) {
  const BaseParameterRequest rq = Request("skid_steer_4w");
  const BaseParameterResult r = id::ComputeBaseParameters(rq);
  const std::string g = "wheels.{left_front,right_front,left_rear,right_rear}.";
  const double x = rq.description.units[0].x_m, y = rq.description.units[0].y_m;
  ASSERT_EQ(BaseNames(r),
            (std::vector<std::string>{"base.body.mass_kg", "base.body.yaw_inertia_kgm2", "base." + g + "spin_inertia_kgm2",
                                      "base.tire.rolling_coefficient", "base.tire.speed_coefficient_s_per_m",
                                      "base." + g + "lateral_friction.coulomb_coefficient",
                                      "base." + g + "lateral_friction.viscous_Ns_per_m"}));
  ExpectCombination(r, "base.body.mass_kg", {{"body.mass_kg", 1}, {g + "mass_kg", 4}});
  ExpectCombination(r, "base.body.yaw_inertia_kgm2",
                    {{"body.yaw_inertia_kgm2", 1}, {g + "mass_kg", 4 * (x * x + y * y)}, {g + "yaw_inertia_kgm2", 4}});
  ExpectCombination(r, "base." + g + "spin_inertia_kgm2", {{g + "spin_inertia_kgm2", 1}});
}

// By construction, for every shipped robot: on a regressor from another seed, Y = Y(:, lead) *
// base_map column by column, the rank of Y is the number of base parameters, and the regressor's
// inertial columns times the parameters are the model's generalised force (friction off).
class ShippedRobot : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedRobot, BaseMapReproducesTheRegressor) {
  const BaseParameterRequest rq = Request(GetParam());
  const BaseParameterResult r = id::ComputeBaseParameters(rq);
  const Eigen::MatrixXd Y = id::Regressor(rq, 99, 60);
  ASSERT_EQ(Y.cols(), static_cast<Eigen::Index>(r.parameters.size()));
  Eigen::MatrixXd Yb(Y.rows(), static_cast<Eigen::Index>(r.lead.size()));
  for (std::size_t i = 0; i < r.lead.size(); ++i) Yb.col(static_cast<Eigen::Index>(i)) = Y.col(r.lead[i]);
  const Eigen::MatrixXd rebuilt = Yb * r.base_map;
  double largest = 0;
  for (Eigen::Index k = 0; k < Y.cols(); ++k) largest = std::max(largest, Y.col(k).norm());
  for (Eigen::Index k = 0; k < Y.cols(); ++k) {
    EXPECT_LE((Y.col(k) - rebuilt.col(k)).norm(), 1e-9 * Y.col(k).norm() + 1e-13 * largest)
        << r.parameters[static_cast<std::size_t>(k)].name;
  }
  // Rank of the column-normalised regressor (zero columns left out).
  std::vector<Eigen::Index> nonzero;
  for (Eigen::Index k = 0; k < Y.cols(); ++k)
    if (Y.col(k).norm() > 1e-13 * largest) nonzero.push_back(k);
  Eigen::MatrixXd Yn(Y.rows(), static_cast<Eigen::Index>(nonzero.size()));
  for (std::size_t i = 0; i < nonzero.size(); ++i) Yn.col(static_cast<Eigen::Index>(i)) = Y.col(nonzero[i]).normalized();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Yn);
  const Eigen::VectorXd sv = svd.singularValues();
  int rank = 0;
  for (Eigen::Index i = 0; i < sv.size(); ++i) rank += sv[i] > 1e-7 * sv[0];
  EXPECT_EQ(rank, static_cast<int>(r.base.size()));
  // The kept columns are well apart from dependence (a clear gap, not a tolerance call).
  if (rank < sv.size()) {
    EXPECT_LT(sv[rank], 1e-12 * sv[0]);
  }
  EXPECT_GT(sv[rank - 1], 1e-5 * sv[0]);
}

TEST_P(ShippedRobot, RegressorTimesParametersIsTheGeneralisedForce) {
  BaseParameterRequest rq = Request(GetParam());
  for (auto& w : rq.description.units) {
    w.tire.rolling_coefficient = w.tire.speed_coefficient_s_per_m = 0;
    w.lateral.coulomb_coefficient = w.lateral.viscous_Ns_per_m = 0;
  }
  const std::vector<id::PhysicalParameter> params = id::PhysicalParameters(rq);
  const Eigen::MatrixXd Y = id::Regressor(rq, 5, 20);
  // Perturb every inertial parameter at random (the load's arm and inertias too) and compare the
  // double model's change of the generalised force with Y times the change of the parameters.
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> f(0.5, 1.5);
  robot::RobotDescription<double> d2 = rq.description;
  d2.body.mass_kg *= f(gen);
  d2.body.yaw_inertia_kgm2 *= f(gen);
  for (auto& w : d2.units) {
    if (!robot::HasFixedHeading(w.type)) continue;
    w.mass_kg = (w.mass_kg + 1) * f(gen);
    w.spin_inertia_kgm2 = (w.spin_inertia_kgm2 + 0.01) * f(gen);
    w.yaw_inertia_kgm2 = (w.yaw_inertia_kgm2 + 0.01) * f(gen);
  }
  // Tied groups keep equal values.
  for (const auto& p : params)
    for (int u : p.kind == id::PhysicalParameter::Kind::kUnitMass ? p.units : std::vector<int>{}) {
      auto& w = d2.units[static_cast<std::size_t>(u)];
      const auto& lead = d2.units[static_cast<std::size_t>(p.units[0])];
      w.mass_kg = lead.mass_kg, w.spin_inertia_kgm2 = lead.spin_inertia_kgm2, w.yaw_inertia_kgm2 = lead.yaw_inertia_kgm2;
    }
  if (d2.load.present) {
    d2.load.mass_kg *= f(gen);
    d2.load.arm_length_m *= f(gen);
    for (auto& i : d2.load.inertia_kgm2) i *= f(gen);
    d2.load.pivot_damping_Nms *= f(gen);
  }
  BaseParameterRequest rq2 = rq;
  rq2.description = d2;
  const std::vector<id::PhysicalParameter> params2 = id::PhysicalParameters(rq2);
  ASSERT_EQ(params2.size(), params.size());
  Eigen::VectorXd dtheta(static_cast<Eigen::Index>(params.size()));
  for (std::size_t k = 0; k < params.size(); ++k) dtheta[static_cast<Eigen::Index>(k)] = params2[k].value - params[k].value;
  const Eigen::VectorXd predicted = Y * dtheta;
  // The same motions as Regressor(rq, 5, 20) draws: recompute the model at both parameter sets.
  const robot::RobotModel<double> m1 = robot::Assemble(rq.description), m2 = robot::Assemble(d2);
  Rng rng(5);
  auto uniform = [&rng](double a) { return a * (2 * rng.Uniform() - 1); };
  const int n = m1.n;
  double worst = 0, scale = 0;
  for (int s = 0; s < 20; ++s) {
    robot::Configuration<double> q;
    robot::Vec4<double> u = robot::Vec4<double>::Zero(), ud = robot::Vec4<double>::Zero();
    q.swing_rad = uniform(1.2);
    for (auto& a : q.steer_rad) a = uniform(3.14159);
    for (int j = 0; j < n; ++j) u[j] = uniform(1.0), ud[j] = uniform(1.0);
    const robot::Vec4<double> change =
        robot::RequiredGeneralisedForce(m2, q, u, ud) - robot::RequiredGeneralisedForce(m1, q, u, ud);
    for (int j = 0; j < n; ++j) {
      worst = std::max(worst, std::abs(change[j] - predicted[s * n + j]));
      scale = std::max(scale, std::abs(change[j]));
    }
  }
  ASSERT_GT(scale, 0);
  EXPECT_LT(worst, 1e-10 * scale);
}

INSTANTIATE_TEST_SUITE_P(Robots, ShippedRobot,
                         ::testing::Values("concic3", "concic3_truth", "differential_drive", "tricycle", "omni",
                                           "skid_steer_4w"));

// A parameter the model does not see at the description's values: with C_f = 0, D_f (which only
// scales C_f) is not identifiable at all.
TEST(BaseParameters, SpeedCoefficientWithoutRollingFrictionIsNotIdentifiable) {
  BaseParameterRequest rq = Request("differential_drive");
  for (auto& w : rq.description.units) w.tire.rolling_coefficient = 0;
  const BaseParameterResult r = id::ComputeBaseParameters(rq);
  ASSERT_EQ(r.not_identifiable.size(), 1u);
  EXPECT_EQ(r.parameters[static_cast<std::size_t>(r.not_identifiable[0])].name, "tire.speed_coefficient_s_per_m");
  EXPECT_EQ(r.base.size(), 3u);
}

// A unit with its own tire section has its own friction parameters; the others share the top-level one.
TEST(BaseParameters, OwnTireSectionGivesPerUnitFriction) {
  BaseParameterRequest rq = Request("tricycle");
  rq.own_tire = {true, false, false};
  rq.description.units[0].tire.rolling_coefficient = 0.003;
  const BaseParameterResult r = id::ComputeBaseParameters(rq);
  const auto names = BaseNames(r);
  for (const char* want : {"base.tire.rolling_coefficient", "base.wheels.front.tire.rolling_coefficient",
                           "base.wheels.front.tire.speed_coefficient_s_per_m"})
    EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want;
}

}  // namespace
}  // namespace wmrid
