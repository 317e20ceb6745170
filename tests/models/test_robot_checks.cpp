// Checks of the generic model on every shipped description (datasets/robots/): double vs Jet,
// inverse(forward) = identity, vertical loads at rest carry the weight, floor forces in a steady
// turn equal the centripetal force, mirror symmetry, and the energy balance over 20 s of
// simulation (d/dt of kinetic plus potential energy = power of the motors, friction and damping).
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "wmrid/datasets/robot_description.hpp"
#include "wmrid/datasets/shipped_robots.hpp"
#include "wmrid/models/robot/assembly.hpp"
#include "wmrid/models/robot/simulate.hpp"

namespace wmrid {
namespace {

using robot::Configuration;
using robot::MotorInput;
using robot::RobotModel;
using robot::Vec4;

robot::RobotDescription<double> Load(const std::string& name) {
  return ReadRobotDescription(ShippedRobotPath(name)).model;
}

struct RandomState {
  Configuration<double> q;
  Vec4<double> u = Vec4<double>::Zero();
  MotorInput<double> in;
};

RandomState Draw(const RobotModel<double>& m, std::mt19937& gen) {
  std::uniform_real_distribution<double> U(-1, 1);
  RandomState s;
  s.q.swing_rad = 0.6 * U(gen);
  for (auto& a : s.q.steer_rad) a = 3 * U(gen);
  for (int j = 0; j < m.n; ++j) s.u[j] = U(gen);
  for (int k = 0; k < m.n_motors; ++k) s.in.current_A[k] = 8 * U(gen), s.in.disturbance_Nm[k] = 0.05 * U(gen);
  return s;
}

class ShippedRobot : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedRobot, JetAgreesWithDouble) {
  using J = ceres::Jet<double, 3>;
  const auto d = Load(GetParam());
  const RobotModel<double> md = robot::Assemble(d);
  robot::RobotDescription<J> dj = d.Cast<J>();
  dj.body.mass_kg.v[0] = 1;
  dj.units[0].tire.rolling_coefficient.v[1] = 1;
  dj.drives[0].torque_constant_Nm_per_A.v[2] = 1;
  const RobotModel<J> mj = robot::Assemble(dj);
  std::mt19937 gen(7);
  for (int trial = 0; trial < 20; ++trial) {
    const RandomState s = Draw(md, gen);
    Configuration<J> qj;
    qj.swing_rad = J(s.q.swing_rad);
    for (int k = 0; k < robot::kMaxUnits; ++k) qj.steer_rad[k] = J(s.q.steer_rad[k]);
    const Vec4<J> uj = s.u.cast<J>();
    MotorInput<J> inj;
    inj.current_A = s.in.current_A.cast<J>();
    inj.disturbance_Nm = s.in.disturbance_Nm.cast<J>();
    const Vec4<J> udj = robot::ForwardDynamics(mj, qj, uj, inj);
    const Vec4<double> ud = robot::ForwardDynamics(md, s.q, s.u, s.in);
    // Central differences of the double model for the three seeded parameters.
    auto perturbed = [&](int which, double h) {
      robot::RobotDescription<double> p = d;
      if (which == 0) p.body.mass_kg += h;
      if (which == 1) p.units[0].tire.rolling_coefficient += h;
      if (which == 2) p.drives[0].torque_constant_Nm_per_A += h;
      return robot::ForwardDynamics(robot::Assemble(p), s.q, s.u, s.in);
    };
    const double steps[3] = {1e-4 * d.body.mass_kg, 1e-7, 1e-6};
    for (int j = 0; j < md.n; ++j) {
      ASSERT_NEAR(udj[j].a, ud[j], 1e-13 * (1 + std::abs(ud[j])));
      for (int k = 0; k < 3; ++k) {
        const double fd = (perturbed(k, steps[k])[j] - perturbed(k, -steps[k])[j]) / (2 * steps[k]);
        ASSERT_NEAR(udj[j].v[k], fd, 1e-6 * (std::abs(fd) + std::abs(ud[j]) / std::max(steps[k], 1e-3) * 1e-3) + 1e-9)
            << "speed " << j << " parameter " << k;
      }
    }
    // The inverse too.
    const Vec4<J> udd = ud.cast<J>();
    const auto ij = robot::InverseDynamics(mj, qj, uj, udd);
    const auto id = robot::InverseDynamics(md, s.q, s.u, ud);
    for (int m = 0; m < md.n_motors; ++m) ASSERT_NEAR(ij.current_A[m].a, id.current_A[m], 1e-11);
  }
}

TEST_P(ShippedRobot, InverseOfForwardIsIdentity) {
  const auto d = Load(GetParam());
  const RobotModel<double> m = robot::Assemble(d);
  int na = 0;
  for (int j = 0; j < m.n; ++j) na += m.actuated[j];
  std::mt19937 gen(11);
  for (int trial = 0; trial < 200; ++trial) {
    const RandomState s = Draw(m, gen);
    const Vec4<double> ud = robot::ForwardDynamics(m, s.q, s.u, s.in);
    const auto inv = robot::InverseDynamics(m, s.q, s.u, ud, s.in.disturbance_Nm);
    for (int j = 0; j < m.n; ++j) ASSERT_NEAR(inv.residual[j], 0.0, 1e-9) << "unactuated speed " << j;
    if (m.n_motors == na) {
      for (int k = 0; k < m.n_motors; ++k) ASSERT_NEAR(inv.current_A[k], s.in.current_A[k], 1e-9) << k;
    } else {
      // Over-actuated: the minimum-norm currents give the same motion, and are a fixed point.
      MotorInput<double> mn;
      mn.current_A = inv.current_A;
      mn.disturbance_Nm = s.in.disturbance_Nm;
      const Vec4<double> ud2 = robot::ForwardDynamics(m, s.q, s.u, mn);
      for (int j = 0; j < m.n; ++j) ASSERT_NEAR(ud2[j], ud[j], 1e-9 * (1 + std::abs(ud[j])));
      const auto inv2 = robot::InverseDynamics(m, s.q, s.u, ud2, s.in.disturbance_Nm);
      double nmn = 0, nin = 0;
      for (int k = 0; k < m.n_motors; ++k) {
        ASSERT_NEAR(inv2.current_A[k], inv.current_A[k], 1e-9);
        nmn += inv.current_A[k] * inv.current_A[k];
        nin += s.in.current_A[k] * s.in.current_A[k];
      }
      EXPECT_LE(nmn, nin * (1 + 1e-12));  // no larger than the currents that produced the motion
    }
  }
}

double TotalWeight(const robot::RobotDescription<double>& d) {
  double m = d.body.mass_kg + (d.load.present ? d.load.mass_kg : 0);
  for (const auto& u : d.units) m += u.mass_kg;
  return m * d.gravity_mps2;
}

TEST_P(ShippedRobot, VerticalLoadsAtRestCarryTheWeight) {
  const auto d = Load(GetParam());
  const RobotModel<double> m = robot::Assemble(d);
  std::mt19937 gen(3);
  const double W = TotalWeight(d);
  for (int trial = 0; trial < 20; ++trial) {
    RandomState s = Draw(m, gen);
    s.q.swing_rad = 0;
    const auto L = robot::WheelLoads(m, s.q, Vec4<double>::Zero().eval(), Vec4<double>::Zero().eval());
    double sum = 0;
    for (int c = 0; c < m.n_units; ++c) {
      sum += L.unit[c].vertical_N;
      EXPECT_GT(L.unit[c].vertical_N, 0) << d.units[c].name;
    }
    ASSERT_NEAR(sum, W, 1e-12 * W);
  }
}

// Floor forces in the vehicle frame from the unit loads.
void FloorForce(const RobotModel<double>& m, const robot::Loads<double>& L, double* fx, double* fy) {
  *fx = *fy = 0;
  for (int c = 0; c < m.n_units; ++c) {
    const double h = L.unit[c].heading_rad;
    *fx += L.unit[c].longitudinal_N * std::cos(h) - L.unit[c].lateral_N * std::sin(h);
    *fy += L.unit[c].longitudinal_N * std::sin(h) + L.unit[c].lateral_N * std::cos(h);
  }
}

// Secant root of f on [a, b].
double Root(const std::function<double(double)>& f, double a, double b) {
  double fa = f(a), fb = f(b);
  for (int i = 0; i < 60 && std::abs(fb) > 1e-13; ++i) {
    const double c = b - fb * (b - a) / (fb - fa);
    a = b, fa = fb, b = c, fb = f(b);
  }
  return b;
}

TEST_P(ShippedRobot, FloorForcesInASteadyTurnAreTheCentripetalForce) {
  const auto d = Load(GetParam());
  const RobotModel<double> m = robot::Assemble(d);
  const double u1 = 0.5, u6 = 0.3;
  Configuration<double> q;
  Vec4<double> u = Vec4<double>::Zero();
  int j2 = -1, j7 = -1;
  for (int j = 0; j < m.n; ++j) {
    if (m.full_index[j] == robot::kFullU1) u[j] = u1;
    if (m.full_index[j] == robot::kFullU6) u[j] = u6;
    if (m.full_index[j] == robot::kFullU2) j2 = j;
    if (m.full_index[j] == robot::kFullU7) j7 = j;
  }
  // Steady turn: the unactuated speeds where their equations balance at zero acceleration: a
  // skid steer slips sideways (u2), the load hangs out at its swing angle.
  const Vec4<double> zero = Vec4<double>::Zero();
  if (j7 >= 0) {
    q.swing_rad = Root([&](double z) {
      Configuration<double> qq = q;
      qq.swing_rad = z;
      return robot::InverseDynamics(m, qq, u, zero).residual[j7];
    }, 0.0, 0.01);
  }
  if (j2 >= 0 && !m.actuated[j2]) {
    u[j2] = Root([&](double v) {
      Vec4<double> uu = u;
      uu[j2] = v;
      return robot::InverseDynamics(m, q, uu, zero).residual[j2];
    }, 0.0, 0.01);
    EXPECT_LT(u[j2], 0) << "a skid steer turning left slips outwards";
  }
  const auto inv = robot::InverseDynamics(m, q, u, zero);
  for (int j = 0; j < m.n; ++j) ASSERT_NEAR(inv.residual[j], 0.0, 1e-9);
  double fx, fy;
  FloorForce(m, inv.loads, &fx, &fy);
  // sum m a of the bodies in the steady turn: a = (-u6 v_y, u6 v_x) at each mass centre.
  const Vec4<double> U = m.C * u;
  double ex = 0, ey = 0;
  auto add = [&](double mass, double x, double y) {
    ex += -mass * u6 * (U[1] + x * u6);
    ey += mass * u6 * (U[0] - y * u6);
  };
  add(d.body.mass_kg, d.body.com_m[0], d.body.com_m[1]);
  for (const auto& w : d.units) add(w.mass_kg, w.x_m, w.y_m);
  if (d.load.present) add(d.load.mass_kg, d.load.pivot_offset_m, d.load.arm_length_m * std::sin(q.swing_rad));
  const double scale = std::abs(ex) + std::abs(ey);
  EXPECT_NEAR(fx, ex, 1e-9 * scale);
  EXPECT_NEAR(fy, ey, 1e-9 * scale);
}

TEST_P(ShippedRobot, MirrorSymmetry) {
  // The mechanics of every shipped robot is symmetric about n1; the drives are made identical
  // and friction-free in the motor (CONCIC III's two Appendix B sets differ) so the inputs mirror.
  auto d = Load(GetParam());
  for (auto& dr : d.drives) {
    dr = d.drives[0];
    dr.noload_forward_A = {0, 0, 0};
    dr.noload_reverse_A = {0, 0, 0};
  }
  const RobotModel<double> m = robot::Assemble(d);
  std::vector<int> mirror(m.n_units, -1);
  for (int a = 0; a < m.n_units; ++a)
    for (int b = 0; b < m.n_units; ++b)
      if (std::abs(d.units[a].x_m - d.units[b].x_m) < 1e-12 && std::abs(d.units[a].y_m + d.units[b].y_m) < 1e-12)
        mirror[a] = b;
  for (int a = 0; a < m.n_units; ++a) ASSERT_GE(mirror[a], 0) << d.units[a].name << " has no mirror unit";
  std::mt19937 gen(5);
  for (int trial = 0; trial < 50; ++trial) {
    const RandomState s = Draw(m, gen);
    RandomState t = s;
    t.q.swing_rad = -s.q.swing_rad;
    for (int a = 0; a < m.n_units; ++a) t.q.steer_rad[mirror[a]] = -s.q.steer_rad[a];
    for (int j = 0; j < m.n; ++j) t.u[j] = m.full_index[j] == robot::kFullU1 ? s.u[j] : -s.u[j];
    for (int a = 0; a < m.n_units; ++a) {
      const auto &ua = d.units[a], &ub = d.units[mirror[a]];
      if (ua.drive >= 0) t.in.current_A[ub.drive] = s.in.current_A[ua.drive], t.in.disturbance_Nm[ub.drive] = s.in.disturbance_Nm[ua.drive];
      if (ua.steer >= 0) t.in.current_A[ub.steer] = -s.in.current_A[ua.steer], t.in.disturbance_Nm[ub.steer] = -s.in.disturbance_Nm[ua.steer];
    }
    robot::Loads<double> Ls, Lt;
    const Vec4<double> a = robot::ForwardDynamics(m, s.q, s.u, s.in, &Ls);
    const Vec4<double> b = robot::ForwardDynamics(m, t.q, t.u, t.in, &Lt);
    for (int j = 0; j < m.n; ++j) {
      const double sign = m.full_index[j] == robot::kFullU1 ? 1 : -1;
      ASSERT_NEAR(b[j], sign * a[j], 1e-10 * (1 + std::abs(a[j])));
    }
    for (int c = 0; c < m.n_units; ++c) {
      ASSERT_NEAR(Lt.unit[mirror[c]].vertical_N, Ls.unit[c].vertical_N, 1e-10 * Ls.unit[c].vertical_N);
      ASSERT_NEAR(Lt.unit[mirror[c]].lateral_N, -Ls.unit[c].lateral_N, 1e-9 * (1 + std::abs(Ls.unit[c].lateral_N)));
    }
  }
}

TEST_P(ShippedRobot, EnergyBalanceOver20s) {
  const RobotFile f = ReadRobotDescription(ShippedRobotPath(GetParam()));
  const RobotModel<double> m = robot::Assemble(f.model);
  robot::SimOptions opt;
  opt.abs_tol = opt.rel_tol = 1e-11;
  robot::RobotSimulator sim(m, f.sensors, f.control, opt);
  robot::SimState s0;
  s0.swing_rad = m.desc.load.present ? 0.2 : 0.0;
  for (int c = 0; c < m.n_units; ++c) s0.steer_rad[c] = 0.1 * (c + 1);
  sim.Reset(s0);
  Configuration<double> q0;
  q0.swing_rad = s0.swing_rad;
  q0.steer_rad = s0.steer_rad;
  const double E0 = robot::MechanicalEnergy(m, q0, s0.u);
  for (int k = 0; k < 200; ++k) {  // 20 s at 10 Hz, currents held per period
    MotorInput<double> in;
    for (int mo = 0; mo < m.n_motors; ++mo) {
      const bool steer = f.model.drive_names[mo].find("steer") != std::string::npos;
      in.current_A[mo] = (steer ? 0.5 : 4.0) * std::sin(0.3 * k * 0.1 + 0.7 * mo) + (steer ? 0 : 5.0);
    }
    sim.Advance(in, 0.1);
  }
  const robot::SimState& s = sim.state();
  Configuration<double> q;
  q.swing_rad = s.swing_rad;
  q.steer_rad = s.steer_rad;
  const double E = robot::MechanicalEnergy(m, q, s.u);
  const double scale = std::max(std::abs(E - E0), std::abs(s.work_J));
  EXPECT_GT(scale, 1.0) << "the run should move the robot";
  EXPECT_NEAR(E - E0, s.work_J, 1e-6 * scale) << "E0 " << E0 << " E " << E << " work " << s.work_J;
}

// Step 1 for fixed wheels at any heading: every contact of a drive or fixed wheel has no lateral
// velocity for any independent speeds, and each wheel rate rolls its contact without slip.
TEST(GenericModel, NonHolonomicConstraintsHoldAtAnyHeading) {
  auto d = Load("concic3");
  d.units[2].type = d.units[3].type = robot::UnitType::kFixed;
  d.units[2].offset_m = d.units[3].offset_m = 0;
  d.units[2].heading_rad = 0.5;
  d.units[3].heading_rad = -0.5;  // both axles through one point on the drive axle
  const RobotModel<double> m = robot::Assemble(d);
  ASSERT_EQ(m.n, 2);  // one body speed and the swing
  std::mt19937 gen(9);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 50; ++trial) {
    const Vec4<double> u(U(gen), U(gen), 0, 0);
    const Vec4<double> Uf = m.C * u;
    const auto rates = robot::ConfigurationRates(m, Configuration<double>(), u);
    for (int c = 0; c < m.n_units; ++c) {
      const auto& w = d.units[c];
      const double vx = Uf[0] - w.y_m * Uf[2], vy = Uf[1] + w.x_m * Uf[2];
      const double h = w.heading_rad;
      EXPECT_NEAR(-std::sin(h) * vx + std::cos(h) * vy, 0.0, 1e-14) << w.name;
      EXPECT_NEAR(w.radius_m * rates.wheel_radps[c], std::cos(h) * vx + std::sin(h) * vy, 1e-14) << w.name;
    }
    EXPECT_NE(Uf[2], 0.0);  // the motion left is a rotation about the axles' common point
  }
}

INSTANTIATE_TEST_SUITE_P(Descriptions, ShippedRobot,
                         ::testing::Values("concic3", "concic3_truth", "differential_drive", "tricycle", "omni",
                                           "skid_steer_4w"));

}  // namespace
}  // namespace wmrid
