// The REMUS-100 right-hand side: reference derivatives, the spec's printed
// constants, structural identities, and finite-difference checks of every
// hand-coded derivative (kinematics, current rate, restoring potential).
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "floe/core/csv.hpp"
#include "floe/vehicle/remus100.hpp"
#include "test_support.hpp"

namespace floe::vehicle {
namespace {

using floe::core::ActuatorCommand;
using floe::core::deg_to_rad;

// Agreement to the spec's printed digits: `rel` relative, or half a unit in
// the 10th decimal place (the spec prints most constants with 10 decimals).
void expect_rel(double actual, double printed, double rel, const char* what) {
  EXPECT_NEAR(actual, printed, std::max(rel * std::abs(printed), 0.5e-10 * 1.001)) << what;
}

// ---- rhs_checks.csv ---------------------------------------------------------

struct RhsCase {
  std::string name;
  double current_speed, current_dir_deg;
  ActuatorCommand cmd;
  VehicleState x, xdot;
};

std::vector<RhsCase> load_rhs_checks(const std::string& path) {
  // The first column is the case name; the core reader is numeric only, so
  // strip it off each line and keep the names aside.
  std::ifstream in(path);
  std::stringstream numeric;
  std::vector<std::string> names;
  bool header = true;
  for (std::string line; std::getline(in, line);) {
    const auto comma = line.find(',');
    if (comma == std::string::npos) continue;
    if (!header) names.push_back(line.substr(0, comma));
    header = false;
    numeric << line.substr(comma + 1) << "\n";
  }
  const auto table = floe::core::parse_numeric_csv(numeric.str(), path, {"V_c", "beta_c_deg", "cmd_n_rpm", "d_n"});
  static const char* const states[kStateSize] = {"x", "y", "z", "phi", "theta", "psi", "u", "v",
                                                 "w", "p", "q", "r", "delta_r", "delta_s", "n"};
  std::vector<RhsCase> cases;
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    const auto& row = table.rows[i];
    RhsCase c;
    c.name = names.at(i);
    c.current_speed = row[table.column("V_c")];
    c.current_dir_deg = row[table.column("beta_c_deg")];
    c.cmd = {row[table.column("cmd_delta_r_rad")], row[table.column("cmd_delta_s_rad")], row[table.column("cmd_n_rpm")]};
    for (int k = 0; k < kStateSize; ++k) {
      c.x[k] = row[table.column(states[k])];
      c.xdot[k] = row[table.column(std::string("d_") + states[k])];
    }
    cases.push_back(c);
  }
  return cases;
}

TEST(Remus100Rhs, MatchesAllNineReferenceDerivatives) {
  const std::string missing = test::missing_reference({"rhs_checks.csv"});
  if (!missing.empty()) GTEST_SKIP() << missing;
  const auto cases = load_rhs_checks(test::reference_dir() + "rhs_checks.csv");
  ASSERT_EQ(cases.size(), 9u);
  // 1e-10 relative to the reference component; absolute floor 1e-13 (in the
  // component's SI unit) so exact zeros must come out as zeros to roundoff.
  double worst_rel = 0.0;
  for (const auto& c : cases) {
    const Remus100 model({}, OceanCurrent{c.current_speed, deg_to_rad(c.current_dir_deg)});
    const VehicleState got = model.derivative(c.x, c.cmd);
    for (int k = 0; k < kStateSize; ++k) {
      const double tol = 1e-10 * std::abs(c.xdot[k]) + 1e-13;
      EXPECT_NEAR(got[k], c.xdot[k], tol) << c.name << " component " << k;
      if (c.xdot[k] != 0.0) {
        const double rel = std::abs(got[k] - c.xdot[k]) / std::abs(c.xdot[k]);
        if (rel > 1e-13) std::cout << "  " << c.name << "[" << k << "]: rel " << rel << " (ref " << c.xdot[k] << ")\n";
        worst_rel = std::max(worst_rel, rel);
      }
    }
  }
  std::cout << "[ rhs_checks ] worst relative error " << worst_rel << "\n";
}

// ---- the spec's printed constants -------------------------------------------

TEST(Remus100Constants, DerivedQuantitiesMatchSpec) {
  const Remus100 model;
  const Remus100Derived& d = model.derived();
  const double rel = 2e-10;  // M^-1 is printed with 11 significant digits
  expect_rel(d.mass, 31.0293849758, rel, "mass");
  expect_rel(d.ix, 0.1120160798, rel, "Ix");
  expect_rel(d.iy, 4.0277693168, rel, "Iy");
  expect_rel(d.iz, 4.0277693168, rel, "Iz");
  expect_rel(d.weight, 304.3982666126, rel, "W");
  expect_rel(d.cd0, 0.0559596191, rel, "C_D0");
  expect_rel(d.eccentricity, 0.9929241852, rel, "e");
  expect_rel(d.alpha0, 0.0526484791, rel, "alpha0");
  expect_rel(d.beta0, 0.9736757605, rel, "beta0");
  expect_rel(d.k1, 0.0270359401, rel, "k1");
  expect_rel(d.k2, 0.9487019043, rel, "k2");
  expect_rel(d.k_prime, 0.8506470568, rel, "k'");
  const double ma[6] = {0.8389085933, 29.4376366157, 29.4376366157, 0.0336048239, 3.4262101147, 3.4262101147};
  const double mdiag[6] = {31.8682935691, 60.4670215915, 60.4670215915, 0.1580326577, 7.4663911855, 7.4539794315};
  const double dconst[6] = {1.5934146785, 3.0233510796, 3.0233510796, 0.5885193649, 10.7872672433, 7.4539794315};
  for (int i = 0; i < 6; ++i) {
    expect_rel(d.m_a(i, i), ma[i], rel, "M_A diag");
    expect_rel(d.m(i, i), mdiag[i], rel, "M diag");
    expect_rel(d.damping_constant[i], dconst[i], rel, "D constant");
  }
  expect_rel(d.m_rb(0, 4), 0.6205876995, rel, "m z_g");
  expect_rel(d.m_rb(3, 3), 0.1244278338, rel, "Ix + m z_g^2");
  expect_rel(d.m_rb(4, 4), 4.0401810708, rel, "Iy + m z_g^2");
  EXPECT_DOUBLE_EQ(d.m(0, 4), d.m(4, 0));
  expect_rel(d.m(0, 4), 0.6205876995, rel, "M15");
  expect_rel(d.m(1, 3), -0.6205876995, rel, "M24");
  // The only off-diagonal entries are M15 = M51 and M24 = M42.
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      const bool allowed = i == j || (i == 0 && j == 4) || (i == 4 && j == 0) || (i == 1 && j == 3) || (i == 3 && j == 1);
      if (!allowed) {
        EXPECT_EQ(d.m(i, j), 0.0) << i << "," << j;
      }
    }
  // M^-1, 1-based entries of the spec's table (printed to 11 digits).
  const Matrix6d& mi = model.mass_matrix_inverse();
  expect_rel(mi(0, 0), 3.1430023438e-02, rel, "Minv11");
  expect_rel(mi(0, 4), -2.6123846791e-03, rel, "Minv15");
  expect_rel(mi(4, 0), -2.6123846791e-03, rel, "Minv51");
  expect_rel(mi(1, 1), 1.7232466142e-02, rel, "Minv22");
  expect_rel(mi(1, 3), 6.7671180610e-02, rel, "Minv24");
  expect_rel(mi(3, 1), 6.7671180610e-02, rel, "Minv42");
  expect_rel(mi(2, 2), 1.6537940412e-02, rel, "Minv33");
  expect_rel(mi(3, 3), 6.5935479260e+00, rel, "Minv44");
  expect_rel(mi(4, 4), 1.3415064774e-01, rel, "Minv55");
  expect_rel(mi(5, 5), 1.3415652796e-01, rel, "Minv66");
  EXPECT_LT((mi * model.mass_matrix() - Matrix6d::Identity()).cwiseAbs().maxCoeff(), 1e-14);

  expect_rel(d.omega_roll, 6.2067272840, rel, "omega_roll");
  expect_rel(d.omega_pitch, 0.9029853727, rel, "omega_pitch");
  expect_rel(d.kt_slope, -0.4173703257, rel, "k_T");
  expect_rel(d.kq_slope, -0.0585042220, rel, "k_Q");
  expect_rel(d.rho_dp4, 0.39414816, 1e-12, "rho D^4");
  expect_rel(d.rho_dp5, 0.0551807424, 1e-12, "rho D^5");
  expect_rel(d.rudder_coeff, 3.41145, 1e-12, "0.5 rho A_r C_L");
  expect_rel(d.stern_coeff, 4.77603, 1e-12, "0.5 rho A_s C_L");
  expect_rel(d.aspect_ratio, 0.1696428571, rel, "AR");
  expect_rel(d.cl_alpha, 0.2659967942, rel, "C_L alpha");
  expect_rel(d.induced_drag_factor, 2.6805043047, rel, "1/(pi e AR)");
  expect_rel(d.half_rho_s, 109.1664, 1e-12, "0.5 rho S");
  expect_rel(d.crossflow_cd2d, 1.1977288344, rel, "Hoerner C_d");
  expect_rel(d.crossflow_coeff, 9.3394103588, rel, "cross-flow coefficient");
  EXPECT_EQ(d.strip_x.size(), 21u);
  EXPECT_NEAR(d.strip_x.front(), -0.8, 1e-15);
  EXPECT_NEAR(d.strip_x.back(), 0.8, 1e-14);  // end point included
  expect_rel(d.x_rudder, -0.8, 1e-15, "x_r");
  // g = [0, 0, 0, z_g W cos(theta) sin(phi), z_g W sin(theta), 0]
  Vector6d eta;
  eta << 0, 0, 0, 0.3, -0.2, 1.0;
  const Vector6d g = model.restoring(eta);
  expect_rel(g[3], 6.0879653323 * std::cos(-0.2) * std::sin(0.3), rel, "g_K");
  expect_rel(g[4], 6.0879653323 * std::sin(-0.2), rel, "g_M");
  EXPECT_EQ(g[0], 0.0);
  EXPECT_EQ(g[1], 0.0);
  EXPECT_EQ(g[2], 0.0);
  EXPECT_EQ(g[5], 0.0);
}

// ---- structural identities ----------------------------------------------------

Vector6d random_nu(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> lin(-2.5, 2.5), ang(-0.5, 0.5);
  Vector6d nu;
  nu << lin(rng), lin(rng), lin(rng), ang(rng), ang(rng), ang(rng);
  return nu;
}

TEST(Remus100Identities, MassMatrixIsSymmetricPositiveDefinite) {
  const Remus100 model;
  const Matrix6d& m = model.mass_matrix();
  EXPECT_EQ((m - m.transpose()).cwiseAbs().maxCoeff(), 0.0);
  Eigen::LLT<Matrix6d> llt(m);
  EXPECT_EQ(llt.info(), Eigen::Success);
  Eigen::SelfAdjointEigenSolver<Matrix6d> eig(m);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.1);  // roll is the smallest, ~0.157 kg m^2
}

TEST(Remus100Identities, CoriolisMatricesAreSkewSymmetricAndDoNoWork) {
  const Remus100 model;
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const Vector6d nu = random_nu(rng);
    const Matrix6d crb = model.coriolis_rigid_body(nu);
    const Matrix6d ca = model.coriolis_added_mass(nu);
    EXPECT_NEAR(nu.dot(crb * nu), 0.0, 1e-12);
    EXPECT_NEAR(nu.dot(ca * nu), 0.0, 1e-12);
    EXPECT_LT((crb + crb.transpose()).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((ca + ca.transpose()).cwiseAbs().maxCoeff(), 1e-15);
    // The spec's closed form C_RB nu = [nu2 x d1; nu1 x d1 + nu2 x d2].
    const Remus100Derived& d = model.derived();
    const double zg = model.parameters().r_bg.z(), m = d.mass;
    const Vector3d n1 = nu.head<3>(), n2 = nu.tail<3>();
    const Vector3d d1 = m * Vector3d(nu[0] + zg * nu[4], nu[1] - zg * nu[3], nu[2]);
    const Vector3d d2((d.ix + m * zg * zg) * nu[3] - m * zg * nu[1], (d.iy + m * zg * zg) * nu[4] + m * zg * nu[0],
                      d.iz * nu[5]);
    Vector6d expected_rb;
    expected_rb << n2.cross(d1), n1.cross(d1) + n2.cross(d2);
    EXPECT_LT((crb * nu - expected_rb).cwiseAbs().maxCoeff(), 1e-12);
    // The spec's check table for the modified C_A with diagonal M_A.
    const Matrix6d& a = model.added_mass_matrix();
    const double u = nu[0], v = nu[1], w = nu[2], p = nu[3], q = nu[4], r = nu[5];
    Vector6d expected_a;
    expected_a << 0.0, -a(2, 2) * w * p, a(1, 1) * v * p, (a(2, 2) - a(1, 1)) * v * w + (a(5, 5) - a(4, 4)) * q * r,
        (a(3, 3) - a(5, 5)) * p * r, (a(4, 4) - a(3, 3)) * p * q;
    (void)u;
    EXPECT_LT((ca * nu - expected_a).cwiseAbs().maxCoeff(), 1e-12);
    // The hot path's cross-product form equals the matrices' product.
    EXPECT_LT((model.coriolis_force(nu) - (crb + ca) * nu).cwiseAbs().maxCoeff(), 1e-13);
  }
  // Exactly the eight listed entries of C_A are zeroed (1-based (5,1) ... (2,6)).
  Vector6d nu;
  nu << 1.1, -0.4, 0.3, 0.2, -0.1, 0.25;
  const Matrix6d full = coriolis_from_mass(model.added_mass_matrix(), nu);
  const Matrix6d mod = model.coriolis_added_mass(nu);
  int changed = 0;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      if (full(i, j) != mod(i, j)) {
        ++changed;
        EXPECT_EQ(mod(i, j), 0.0);
      }
  EXPECT_EQ(changed, 8);
}

TEST(Remus100Identities, DampingFadesOnlyInSurgeAndSway) {
  const Remus100 model;
  Vector6d nu_r;
  nu_r << 1.5, 0.3, -0.2, 0.1, 0.1, 0.1;
  const Matrix6d d = model.damping(nu_r);
  const double fade = std::exp(-3.0 * nu_r.head<3>().norm());
  const Vector6d& c = model.derived().damping_constant;
  EXPECT_DOUBLE_EQ(d(0, 0), c[0] * fade);
  EXPECT_DOUBLE_EQ(d(1, 1), c[1] * fade);
  for (int i = 2; i < 6; ++i) EXPECT_DOUBLE_EQ(d(i, i), c[i]);
  EXPECT_EQ((d - Matrix6d(d.diagonal().asDiagonal())).cwiseAbs().maxCoeff(), 0.0);
}

// ---- finite-difference checks of the hand-coded derivatives -----------------

// Random attitude within +-max_angle (rad) and body rates within +-max_rate;
// position and actuators zero.
VehicleState random_state(std::mt19937_64& rng, double max_angle, double max_rate) {
  std::uniform_real_distribution<double> angle(-max_angle, max_angle), rate(-max_rate, max_rate);
  VehicleState x = VehicleState::Zero();
  for (int i = kPhi; i <= kPsi; ++i) x[i] = angle(rng);
  for (int i = kU; i <= kR; ++i) x[i] = rate(rng);
  return x;
}

TEST(Remus100FiniteDifferences, KinematicsMatchRotationRate) {
  // With Theta' = T(phi, theta) w, the rotation matrix must satisfy
  // R' = R S(w) and p' = R v: check both with central differences of R.
  const Remus100 model;
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    const VehicleState x = random_state(rng, 1.2, 0.6);
    const VehicleState f = model.derivative(x, {});
    const Matrix3d r = rotation_zyx(x[kPhi], x[kTheta], x[kPsi]);
    EXPECT_LT((r.transpose() * r - Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-14);
    EXPECT_LT((f.head<3>() - r * x.segment<3>(kU)).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((f.segment<3>(kPhi) - euler_rate_matrix(x[kPhi], x[kTheta]) * x.segment<3>(kP)).cwiseAbs().maxCoeff(),
              1e-14);
    const double h = 1e-6;
    const Vector3d th = x.segment<3>(kPhi), th_dot = f.segment<3>(kPhi);
    const Vector3d tp = th + h * th_dot, tm = th - h * th_dot;
    const Matrix3d r_dot =
        (rotation_zyx(tp[0], tp[1], tp[2]) - rotation_zyx(tm[0], tm[1], tm[2])) / (2.0 * h);
    const Matrix3d s_w = r.transpose() * r_dot;
    EXPECT_LT((s_w - skew(x.segment<3>(kP))).cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial;
  }
}

TEST(Remus100FiniteDifferences, CurrentRateIsTheDerivativeOfTheBodyCurrent) {
  // nu_c' = [r v_c, -r u_c] is d/dt nu_c(psi) at level attitude (psi' = r).
  const Remus100 model({}, OceanCurrent{0.4, deg_to_rad(35.0)});
  VehicleState x = VehicleState::Zero();
  x[kPsi] = 0.7;
  x[kU] = 0.4 * std::cos(deg_to_rad(35.0) - 0.7);  // moving with the water: nu_r = 0 in surge/sway
  x[kV] = 0.4 * std::sin(deg_to_rad(35.0) - 0.7);
  x[kR] = 0.05;
  const double h = 1e-5;
  const Vector6d fd = (model.current_velocity(x[kPsi] + h * x[kR]) - model.current_velocity(x[kPsi] - h * x[kR])) / (2 * h);
  const Vector6d nu_c = model.current_velocity(x[kPsi]);
  EXPECT_NEAR(fd[0], x[kR] * nu_c[1], 1e-11);
  EXPECT_NEAR(fd[1], -x[kR] * nu_c[0], 1e-11);
}

TEST(Remus100FiniteDifferences, RestoringForceIsThePotentialsPower) {
  // dV/dt along eta' = J(eta) nu equals nu^T g(eta).
  Remus100Parameters params;
  params.r_bb = Vector3d(0.003, -0.002, -0.001);  // exercise the general formula too
  for (const auto& p : {Remus100Parameters{}, params}) {
    const Remus100 model(p);
    std::mt19937_64 rng(3);
    for (int trial = 0; trial < 30; ++trial) {
      const VehicleState x = random_state(rng, 1.0, 0.5);
      const VehicleState f = model.derivative(x, {});
      const double h = 1e-6;
      const Vector6d ep = x.head<6>() + h * f.head<6>(), em = x.head<6>() - h * f.head<6>();
      const double dv = (model.restoring_potential(ep) - model.restoring_potential(em)) / (2 * h);
      EXPECT_NEAR(dv, x.segment<6>(kU).dot(model.restoring(x.head<6>())), 1e-8);
    }
  }
}

TEST(Remus100FiniteDifferences, ForwardDifferenceJacobianMatchesCentralDifferences) {
  const Remus100 model({}, OceanCurrent{0.3, 0.8});
  VehicleState x;
  x << 3, -2, 12, 0.05, -0.1, 0.7, 1.6, -0.12, 0.06, 0.02, -0.03, 0.05, 0.08, -0.04, 1100;
  const ActuatorCommand cmd{0.1, -0.02, 1200};
  const VehicleState f = model.derivative(x, cmd);
  VehicleState inc;
  for (int i = 0; i < kStateSize; ++i) inc[i] = 1e-7 * std::max(1.0, std::abs(x[i]));
  Eigen::Matrix<double, kStateSize, kStateSize> jac;
  model.forward_difference_jacobian(x.data(), cmd, f.data(), inc.data(), jac.data());
  for (int c = 0; c < kStateSize; ++c) {
    const double h = 1e-5 * std::max(1.0, std::abs(x[c]));
    VehicleState xp = x, xm = x;
    xp[c] += h;
    xm[c] -= h;
    const VehicleState central = (model.derivative(xp, cmd) - model.derivative(xm, cmd)) / (2 * h);
    for (int r = 0; r < kStateSize; ++r)
      EXPECT_NEAR(jac(r, c), central[r], 1e-6 * std::max(1.0, std::abs(central[r]))) << r << "," << c;
  }
  // Actuator rows: -1/T on the diagonal inside the limits.
  EXPECT_NEAR(jac(kDeltaR, kDeltaR), -10.0, 1e-6);
  EXPECT_NEAR(jac(kRpm, kRpm), -1.0, 1e-6);
}

// ---- forces, signs, actuators --------------------------------------------------

TEST(Remus100Forces, ActuatorSaturationActsOnTheState) {
  const Remus100 model;
  const double lim = deg_to_rad(15.0);
  EXPECT_EQ(model.effective_actuators(Vector3d(0.5, -0.5, 2000))[0], lim);
  EXPECT_EQ(model.effective_actuators(Vector3d(0.5, -0.5, 2000))[1], -lim);
  EXPECT_EQ(model.effective_actuators(Vector3d(0.5, -0.5, -2000))[2], -1525.0);
  VehicleState x = VehicleState::Zero();
  x[kDeltaR] = 0.3;   // beyond the 15 deg limit
  x[kRpm] = 1600.0;  // beyond 1525
  const VehicleState f = model.derivative(x, {0.3, 0.0, 1600.0});
  EXPECT_NEAR(f[kDeltaR], (0.3 - lim) / 0.1, 1e-12);  // (cmd - effective) / T
  EXPECT_NEAR(f[kRpm], 75.0, 1e-12);
  const ActuatorCommand c = model.clamp_command({1.0, -1.0, 3000.0});
  EXPECT_EQ(c.rudder_rad, lim);
  EXPECT_EQ(c.stern_rad, -lim);
  EXPECT_EQ(c.rpm, 1525.0);
}

TEST(Remus100Forces, PropellerUsesGroundSpeedAndReverseHasNoAdvanceTerm) {
  const Remus100 model;
  double t0 = 0, q0 = 0, t1 = 0, q1 = 0;
  model.propeller(1200.0, 0.0, t0, q0);
  model.propeller(1200.0, 2.0, t1, q1);
  EXPECT_NEAR(t0, 0.39414816 * 0.4566 * 20.0 * 20.0, 1e-9);
  EXPECT_LT(t1, t0);  // advance speed reduces thrust
  EXPECT_NEAR(t1, 0.39414816 * (0.4566 * 400.0 - 0.4173703257 * 0.944 * 2.0 / 0.14 * 20.0), 1e-6);
  double tr = 0, qr = 0, tr2 = 0, qr2 = 0;
  model.propeller(-600.0, 0.0, tr, qr);
  model.propeller(-600.0, 2.0, tr2, qr2);
  EXPECT_LT(tr, 0.0);
  EXPECT_EQ(tr, tr2);
  EXPECT_EQ(qr, qr2);
  // Thrust depends on the ground speed, not the water-relative one: with a
  // current, the same body velocity gives the same thrust.
  Vector6d nu_r = Vector6d::Zero();
  const Vector6d a = model.control_force(1.5, nu_r, Vector3d(0, 0, 1000));
  nu_r[0] = 1.5;
  const Vector6d b = model.control_force(1.5, nu_r, Vector3d(0, 0, 1000));
  EXPECT_EQ(a[0], b[0]);
  EXPECT_GT(a[3], 0.0);  // positive roll torque for forward rpm
}

TEST(Remus100Forces, FinSignsAndCrossflowStrips) {
  const Remus100 model;
  Vector6d nu_r = Vector6d::Zero();
  nu_r[0] = 2.0;
  const Vector6d rudder = model.control_force(2.0, nu_r, Vector3d(0.1, 0, 0));
  EXPECT_LT(rudder[1], 0.0);  // Y_r < 0: force to port at the tail
  EXPECT_GT(rudder[5], 0.0);  // N > 0: turns to starboard
  EXPECT_NEAR(rudder[5], -0.8 * -(4.0 * 3.41145 * 0.1), 1e-12);  // N = x_r Y_r
  const Vector6d stern = model.control_force(2.0, nu_r, Vector3d(0, 0.1, 0));
  EXPECT_LT(stern[2], 0.0);  // Z_s < 0: upward force at the tail
  EXPECT_LT(stern[4], 0.0);  // M < 0: nose down
  // Pure sway: all 21 strips see v, so Y = -coeff * 21 v|v|.
  Vector6d sway = Vector6d::Zero();
  sway[1] = 0.3;
  const Vector6d cf = model.crossflow_drag(sway);
  EXPECT_NEAR(cf[1], -9.3394103588 * 21.0 * 0.09, 1e-8);
  EXPECT_NEAR(cf[5], 0.0, 1e-12);
  EXPECT_EQ(cf[0], 0.0);
  EXPECT_EQ(cf[2], 0.0);
  EXPECT_EQ(cf[4], 0.0);
  // Pure yaw: sum over x_k^3 |.|: N = -coeff r|r| sum |x_k|^3 (x_k r has the sign of x_k).
  Vector6d yaw = Vector6d::Zero();
  yaw[5] = 0.2;
  double sum = 0;
  for (int k = 0; k <= 20; ++k) sum += std::pow(std::abs(-0.8 + 0.08 * k), 3);
  EXPECT_NEAR(model.crossflow_drag(yaw)[5], -9.3394103588 * 0.04 * sum, 1e-9);
  EXPECT_NEAR(model.crossflow_drag(yaw)[1], 0.0, 1e-12);
}

TEST(Remus100Forces, LiftDragAtRestAndBacking) {
  const Remus100 model;
  EXPECT_EQ(model.lift_drag(Vector6d::Zero()).cwiseAbs().maxCoeff(), 0.0);
  Vector6d nu_r = Vector6d::Zero();
  nu_r[0] = 2.0;
  const Vector6d fwd = model.lift_drag(nu_r);
  EXPECT_NEAR(fwd[0], -109.1664 * 4.0 * 0.0559596191, 1e-7);
  EXPECT_NEAR(fwd[2], 0.0, 1e-12);
  // Heave at small alpha: lift opposes w (Z < 0 for w > 0).
  nu_r[2] = 0.1;
  EXPECT_LT(model.lift_drag(nu_r)[2], 0.0);
}

TEST(Remus100Forces, DerivativeDoesNotDependOnPositionOrHeadingWithoutCurrent) {
  const Remus100 model;
  VehicleState x = VehicleState::Zero();
  x[kU] = 1.5;
  x[kV] = 0.1;
  x[kR] = 0.05;
  x[kRpm] = 1000;
  const VehicleState f1 = model.derivative(x, {0.1, 0.05, 1000});
  x[kX] = 100;
  x[kY] = -50;
  x[kZ] = 3;
  x[kPsi] = 2.0;
  const VehicleState f2 = model.derivative(x, {0.1, 0.05, 1000});
  EXPECT_LT((f1.segment<9>(kU) - f2.segment<9>(kU)).cwiseAbs().maxCoeff(), 1e-15);
}

}  // namespace
}  // namespace floe::vehicle
