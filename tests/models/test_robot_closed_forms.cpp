// The generic assembly against the closed forms of the thesis's case studies (§3.5), written out
// here in the thesis's symbols, at 200 random parameter sets and states each, to 1e-10 relative:
//   differential drive, Eq. 3.63 (Tables 3.17-3.20);
//   tricycle, Eq. 3.54 (Tables 3.12-3.15), corrected for the body's lateral speed (below);
//   omnidirectional robot, Eq. 3.68 (Tables 3.22-3.25), with Table 3.23a's signs (below).
// The friction torques tau_f = -r F_f (Eq. 3.23) take Eq. 3.8 with the vertical loads the
// assembly reports (the loads themselves are checked against the hand model and statics
// elsewhere), castors aligned with their swivel point's velocity, signs smoothed as in the model.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "robot_fixture.hpp"
#include "wmrid/models/robot/assembly.hpp"

namespace wmrid {
namespace {

using robot::Vec4;
constexpr double kTol = 1e-10;
constexpr double kEps = kSmoothSpeed_mps;

double Sgn(double v) { return v / std::sqrt(v * v + kEps * kEps); }
double Abs(double v) { return std::sqrt(v * v + kEps * kEps); }
// Eq. 3.8 as a torque on the wheel, tau_f = -r F_f, at rolling speed v and load Q3.
double FrictionTorque(const test::Symbols& s, double v, double Q3) {
  return -s.r * Sgn(v) * s.Cf * (1 + s.Df * Abs(v)) * Q3;
}
double NoLoad(const DriveParams<double>& d, double w, double r) { return robot::detail::NoLoad(d, w, kEps / r); }
double Torque(const DriveParams<double>& d, double current, double w, double r, double dist) {
  return d.torque_constant_Nm_per_A * (current - NoLoad(d, w, r)) + dist;
}

::testing::AssertionResult Rel(double a, double b, double scale, const char* what) {
  if (std::abs(a - b) <= kTol * std::max(scale, 1e-300)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << what << ": generic " << a << " closed form " << b;
}

TEST(ClosedForms, DifferentialDriveEq363) {
  std::mt19937 gen(363);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const test::Symbols s = test::RandomSymbols(gen);
    const auto desc = test::DifferentialDrive(s, &gen);
    const auto model = robot::Assemble(desc);
    ASSERT_EQ(model.n, 2);
    const double u1 = U(gen), u6 = U(gen);
    robot::MotorInput<double> in;
    for (int m = 0; m < 2; ++m) in.current_A[m] = 10 * U(gen), in.disturbance_Nm[m] = 0.1 * U(gen);
    robot::Loads<double> L;
    const Vec4<double> ud = robot::ForwardDynamics(model, robot::Configuration<double>(), Vec4<double>(u1, u6, 0, 0), in, &L);
    // Eq. 3.30: wheel rates; Eq. 3.8 with the loads.
    const double wl = (u1 - s.b * u6) / s.r, wr = (u1 + s.b * u6) / s.r;
    const double tdl = Torque(desc.drives[0], in.current_A[0], wl, s.r, in.disturbance_Nm[0]);
    const double tdr = Torque(desc.drives[1], in.current_A[1], wr, s.r, in.disturbance_Nm[1]);
    const double tfl = FrictionTorque(s, s.r * wl, L.unit[0].vertical_N);
    const double tfr = FrictionTorque(s, s.r * wr, L.unit[1].vertical_N);
    // Castors: delta from the swivel point velocities (u1, +-l u6), speed smoothed as the model.
    const double v = std::sqrt(u1 * u1 + s.l * s.l * u6 * u6 + kEps * kEps);
    const double cdf = u1 / v, sdf = s.l * u6 / v, cdb = u1 / v, sdb = -s.l * u6 / v;
    const double tff = -s.r * s.Cf * (1 + s.Df * v) * L.unit[2].vertical_N;
    const double tfb = -s.r * s.Cf * (1 + s.Df * v) * L.unit[3].vertical_N;
    const double M11 = s.md + 2 * s.mw + 2 * s.I2w / (s.r * s.r);
    const double M22 = s.I3d + 2 * s.b * s.b * s.mw + 2 * s.I1w + 2 * s.b * s.b * s.I2w / (s.r * s.r);
    const double f1 = (tdl + tdr) / s.r + (tfl + tfr) / s.r + (tff * cdf + tfb * cdb) / s.r;
    // The rear castor's term with -l for l (Table 3.18's note): the scan's single l/r s_delta sum
    // reads as one castor angle for both.
    const double f6 = s.b / s.r * (tdr - tdl) + s.b / s.r * (tfr - tfl) + s.l / s.r * (sdf * tff - sdb * tfb);
    ASSERT_TRUE(Rel(M11 * ud[0], f1, std::abs(f1) + M11 * std::abs(ud[0]), "u1 equation")) << trial;
    ASSERT_TRUE(Rel(M22 * ud[1], f6, std::abs(f6) + M22 * std::abs(ud[1]), "u6 equation")) << trial;
    // The mass matrix alone.
    const auto M = robot::MassMatrix(model, robot::Configuration<double>());
    ASSERT_TRUE(Rel(M(0, 0), M11, M11, "M11"));
    ASSERT_TRUE(Rel(M(1, 1), M22, M22, "M22"));
    ASSERT_TRUE(Rel(M(0, 1), 0.0, M11, "M12"));
  }
}

// Eq. 3.54 with Eq. 3.52's body acceleration a_D = u1_dot n1 + u1 u6 n2. With the castors behind
// G (c != 0) the body has the lateral speed u2 = c u6 (Eq. 3.50), so a_D = (u1_dot - c u6^2) n1 +
// (c u6_dot + u1 u6) n2 and v_D's partial for u6 is c n2: the scan drops these terms. Checked
// below in the corrected form (an independent derivation: Kane's equations for D with u2 = c u6),
// and the scanned form exactly where it holds, c = 0.
struct TricycleForm {
  double lhs1, rhs1, lhs6, rhs6;
};
TricycleForm TricycleClosedForm(const test::Symbols& s, const robot::RobotDescription<double>& d, double u1,
                                double u6, double phi, const Vec4<double>& ud, const robot::MotorInput<double>& in,
                                const robot::Loads<double>& L, bool corrected) {
  const double cp = std::cos(phi), sp = std::sin(phi);
  // Eq. 3.51: steer rate and wheel rate of the steer-drive unit.
  const double phid = -sp / s.d * u1 + ((s.l + s.c) / s.d * cp - 1) * u6;
  const double thd = (cp * u1 + (s.l + s.c) * sp * u6) / s.r;
  const double td = Torque(d.drives[0], in.current_A[0], thd, s.r, in.disturbance_Nm[0]);
  const double ts = Torque(d.drives[1], in.current_A[1], phid, s.r, in.disturbance_Nm[1]);
  const double tfw = FrictionTorque(s, s.r * thd, L.unit[0].vertical_N);
  const double tfr = FrictionTorque(s, u1 + s.b * u6, L.unit[1].vertical_N);  // right castor at y = -b
  const double tfl = FrictionTorque(s, u1 - s.b * u6, L.unit[2].vertical_N);
  TricycleForm f;
  f.rhs1 = (td + tfw) / s.r * cp - ts / s.d * sp + (tfr + tfl) / s.r;
  f.rhs6 = ((s.l + s.c) / s.d * cp - 1) * ts + (s.l + s.c) / s.r * sp * (td + tfw) + s.b / s.r * (tfr - tfl);
  f.lhs1 = s.md * ud[0];
  f.lhs6 = s.I3d * ud[1];
  if (corrected) {
    f.lhs1 -= s.md * s.c * u6 * u6;
    f.lhs6 += s.md * s.c * (s.c * ud[1] + u1 * u6);
  }
  return f;
}

void CheckTricycle(bool c_zero, int seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    test::Symbols s = test::RandomSymbols(gen);
    if (c_zero) s.c = 0;
    const auto desc = test::Tricycle(s, &gen);
    const auto model = robot::Assemble(desc);
    ASSERT_EQ(model.n, 2);
    EXPECT_NEAR(model.C(1, 1), s.c, 1e-15);  // u2 = c u6, Eq. 3.50
    const double u1 = U(gen), u6 = U(gen), phi = 1.2 * U(gen);
    robot::Configuration<double> q;
    q.steer_rad[0] = phi;
    robot::MotorInput<double> in;
    for (int m = 0; m < 2; ++m) in.current_A[m] = 10 * U(gen), in.disturbance_Nm[m] = 0.1 * U(gen);
    robot::Loads<double> L;
    const Vec4<double> ud = robot::ForwardDynamics(model, q, Vec4<double>(u1, u6, 0, 0), in, &L);
    const TricycleForm f = TricycleClosedForm(s, desc, u1, u6, phi, ud, in, L, !c_zero);
    const double sc1 = std::abs(f.lhs1) + std::abs(f.rhs1) + s.md * std::abs(ud[0]);
    const double sc6 = std::abs(f.lhs6) + std::abs(f.rhs6) + s.I3d * std::abs(ud[1]);
    ASSERT_TRUE(Rel(f.lhs1, f.rhs1, sc1, "u1 equation")) << trial;
    ASSERT_TRUE(Rel(f.lhs6, f.rhs6, sc6, "u6 equation")) << trial;
  }
}

TEST(ClosedForms, TricycleEq354CorrectedForTheLateralSpeed) { CheckTricycle(false, 354); }
TEST(ClosedForms, TricycleEq354AsScannedWithCastorsUnderG) { CheckTricycle(true, 3540); }

TEST(ClosedForms, TricycleScannedFormFailsWithCastorsBehindG) {
  // The scanned Eq. 3.54 is not the dynamics when c != 0: the uncorrected residual is large.
  test::Symbols s;
  const auto desc = test::Tricycle(s);
  const auto model = robot::Assemble(desc);
  robot::Configuration<double> q;
  q.steer_rad[0] = 0.3;
  robot::MotorInput<double> in;
  in.current_A[0] = 5;
  in.current_A[1] = 1;
  robot::Loads<double> L;
  const Vec4<double> ud = robot::ForwardDynamics(model, q, Vec4<double>(0.5, 0.4, 0, 0), in, &L);
  const TricycleForm f = TricycleClosedForm(s, desc, 0.5, 0.4, 0.3, ud, in, L, false);
  EXPECT_GT(std::abs(f.lhs6 - f.rhs6), 1e-3 * std::abs(f.rhs6));
}

// Eq. 3.68 with the signs of Table 3.23a: the scan's first line reads -(tau_d + tau_f)/r c_phi,
// Table 3.23a (and phi_dot, theta_dot of Eq. 3.65) give +. Table 3.25's "u2" for u2_dot is a typo.
TEST(ClosedForms, OmniEq368) {
  std::mt19937 gen(368);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const test::Symbols s = test::RandomSymbols(gen);
    const auto desc = test::Omni(s, &gen);
    const auto model = robot::Assemble(desc);
    ASSERT_EQ(model.n, 3);
    const double u1 = U(gen), u2 = U(gen), u6 = U(gen);
    robot::Configuration<double> q;
    for (int k = 0; k < 4; ++k) q.steer_rad[k] = 3 * U(gen);
    robot::MotorInput<double> in;
    for (int m = 0; m < 8; ++m) in.current_A[m] = 10 * U(gen), in.disturbance_Nm[m] = 0.1 * U(gen);
    robot::Loads<double> L;
    const Vec4<double> ud = robot::ForwardDynamics(model, q, Vec4<double>(u1, u2, u6, 0), in, &L);
    double f1 = 0, f2 = 0, f6 = 0, sc = 0;
    for (int k = 0; k < 4; ++k) {
      const auto& w = desc.units[k];
      const double x = w.x_m, y = w.y_m, cp = std::cos(q.steer_rad[k]), sp = std::sin(q.steer_rad[k]);
      const double phid = (-sp * u1 + cp * u2 + (y * sp + x * cp - s.d) * u6) / s.d;  // Eq. 3.65
      const double thd = (cp * u1 + sp * u2 + (x * sp - y * cp) * u6) / s.r;
      const double td = Torque(desc.drives[2 * k], in.current_A[2 * k], thd, s.r, in.disturbance_Nm[2 * k]);
      const double ts = Torque(desc.drives[2 * k + 1], in.current_A[2 * k + 1], phid, s.r, in.disturbance_Nm[2 * k + 1]);
      const double tf = FrictionTorque(s, s.r * thd, L.unit[k].vertical_N);
      f1 += -ts / s.d * sp + (td + tf) / s.r * cp;
      f2 += ts / s.d * cp + (td + tf) / s.r * sp;
      f6 += ts / s.d * (y * sp + x * cp - s.d) + (td + tf) / s.r * (x * sp - y * cp);
      sc += std::abs(ts / s.d) + std::abs((td + tf) / s.r) * (1 + std::abs(x) + std::abs(y));
    }
    ASSERT_TRUE(Rel(s.md * (ud[0] - u2 * u6), f1, sc + s.md * std::abs(ud[0]), "u1 equation")) << trial;
    ASSERT_TRUE(Rel(s.md * (ud[1] + u1 * u6), f2, sc + s.md * std::abs(ud[1]), "u2 equation")) << trial;
    ASSERT_TRUE(Rel(s.I3d * ud[2], f6, sc + s.I3d * std::abs(ud[2]), "u6 equation")) << trial;
    // Eq. 3.69's first line: the four vertical loads carry the weight (D at G, massless units).
    double sumQ = 0;
    for (int k = 0; k < 4; ++k) sumQ += L.unit[k].vertical_N;
    ASSERT_TRUE(Rel(sumQ, s.md * desc.gravity_mps2, s.md * 9.8, "sum Q3"));
  }
}

}  // namespace
}  // namespace wmrid
