#include "floe/vehicle/remus100.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace floe::vehicle {

using floe::core::ActuatorCommand;
using floe::core::kPi;

namespace {

double clamp_sym(double v, double limit) { return std::clamp(v, -limit, limit); }

}  // namespace

Remus100Derived derive(const Remus100Parameters& p) {
  if (!(p.length > 0 && p.diameter > 0 && p.diameter < p.length && p.rho > 0 && p.gravity > 0))
    throw std::invalid_argument("Remus100Parameters: need 0 < diameter < length, rho > 0, gravity > 0");
  if (!(p.fin_time_constant > 0 && p.prop_time_constant > 0 && p.rudder_max > 0 && p.stern_max > 0 &&
        p.rpm_max > 0))
    throw std::invalid_argument("Remus100Parameters: actuator limits and time constants must be > 0");
  Remus100Derived d;
  d.a = p.length / 2.0;
  d.b = p.diameter / 2.0;

  // §2: rigid body = uniform spheroid of water.
  d.mass = 4.0 / 3.0 * kPi * p.rho * d.a * d.b * d.b;
  d.ix = 2.0 / 5.0 * d.mass * d.b * d.b;
  d.iy = 1.0 / 5.0 * d.mass * (d.a * d.a + d.b * d.b);
  d.iz = d.iy;
  d.weight = d.mass * p.gravity;
  d.buoyancy = d.weight;

  // §3.2: M_RB = H(r_bg)^T diag(m, m, m, Ix, Iy, Iz) H(r_bg), H = [I, S(r)^T; 0, I].
  Matrix6d h = Matrix6d::Identity();
  h.block<3, 3>(0, 3) = skew(p.r_bg).transpose();
  Vector6d mrb_cg;
  mrb_cg << d.mass, d.mass, d.mass, d.ix, d.iy, d.iz;
  d.m_rb = h.transpose() * mrb_cg.asDiagonal() * h;

  // §3.3: Lamb's k-factors for a prolate spheroid.
  const double e = std::sqrt(1.0 - (d.b / d.a) * (d.b / d.a));
  const double e2 = e * e, e3 = e2 * e;
  const double log_term = std::log((1.0 + e) / (1.0 - e));
  d.eccentricity = e;
  d.alpha0 = 2.0 * (1.0 - e2) / e3 * (0.5 * log_term - e);
  d.beta0 = 1.0 / e2 - (1.0 - e2) / (2.0 * e3) * log_term;
  d.k1 = d.alpha0 / (2.0 - d.alpha0);
  d.k2 = d.beta0 / (2.0 - d.beta0);
  d.k_prime = e2 * e2 * (d.beta0 - d.alpha0) /
              ((2.0 - e2) * (2.0 * e2 - (2.0 - e2) * (d.beta0 - d.alpha0)));
  Vector6d ma;
  ma << d.mass * d.k1, d.mass * d.k2, d.mass * d.k2, p.roll_added_inertia_ratio * d.ix, d.k_prime * d.iy,
      d.k_prime * d.iy;
  d.m_a = ma.asDiagonal();

  // §3.4
  d.m = d.m_rb + d.m_a;
  d.m_inv = d.m.inverse();

  // §5: linear damping from time constants and damping ratios, on diag(M).
  const double zg_w = p.r_bg.z() * d.weight - p.r_bb.z() * d.buoyancy;  // N m; > 0: stable
  if (!(zg_w > 0)) throw std::invalid_argument("Remus100Parameters: the CG must be below the CB");
  d.omega_roll = std::sqrt(zg_w / d.m(3, 3));
  d.omega_pitch = std::sqrt(zg_w / d.m(4, 4));
  const double t_heave = p.t_sway;
  d.damping_constant << d.m(0, 0) / p.t_surge, d.m(1, 1) / p.t_sway, d.m(2, 2) / t_heave,
      2.0 * p.zeta_roll * d.omega_roll * d.m(3, 3), 2.0 * p.zeta_pitch * d.omega_pitch * d.m(4, 4),
      d.m(5, 5) / p.t_yaw;

  // §6.1 propeller
  d.rho_dp4 = p.rho * std::pow(p.prop_diameter, 4);
  d.rho_dp5 = p.rho * std::pow(p.prop_diameter, 5);
  d.kt_slope = (p.kt_max - p.kt0) / p.j_max;
  d.kq_slope = (p.kq_max - p.kq0) / p.j_max;

  // §6.2 fins at the tail
  d.rudder_area = 2.0 * p.fin_area;
  d.stern_area = 2.0 * p.fin_area;
  d.x_rudder = -d.a;
  d.x_stern = -d.a;
  d.rudder_coeff = 0.5 * p.rho * d.rudder_area * p.rudder_lift_slope;
  d.stern_coeff = 0.5 * p.rho * d.stern_area * p.stern_lift_slope;

  // §2, §6.4 hull lift and drag
  d.planform_area = p.planform_area_factor * p.length * p.diameter;
  d.cd0 = p.axial_drag_coefficient * kPi * d.b * d.b / d.planform_area;
  const double span = p.diameter;
  d.aspect_ratio = span * span / d.planform_area;
  d.cl_alpha = kPi * d.aspect_ratio / (1.0 + std::sqrt(1.0 + (d.aspect_ratio / 2.0) * (d.aspect_ratio / 2.0)));
  d.induced_drag_factor = 1.0 / (kPi * p.oswald_efficiency * d.aspect_ratio);
  d.half_rho_s = 0.5 * p.rho * d.planform_area;

  // §6.5 cross-flow: beam B = draft T = d, so Hoerner's curve is read at B/(2T) = 0.5.
  const double ratio = p.diameter / (2.0 * p.diameter);
  d.crossflow_cd2d = p.hoerner_cd_lo + (ratio - p.hoerner_ratio_lo) / (p.hoerner_ratio_hi - p.hoerner_ratio_lo) *
                                           (p.hoerner_cd_hi - p.hoerner_cd_lo);
  const double dx = p.length / (kCrossflowStrips - 1);
  const double draft = p.diameter;
  d.crossflow_coeff = 0.5 * p.rho * draft * d.crossflow_cd2d * dx;
  // Built by repeated addition like the source, so the strips agree bit for bit.
  double x = -p.length / 2.0;
  for (int k = 0; k < kCrossflowStrips; ++k) {
    d.strip_x[static_cast<std::size_t>(k)] = x;
    x += dx;
  }
  return d;
}

Matrix3d skew(const Vector3d& l) {
  Matrix3d s;
  s << 0.0, -l.z(), l.y(), l.z(), 0.0, -l.x(), -l.y(), l.x(), 0.0;
  return s;
}

Matrix6d coriolis_from_mass(const Matrix6d& m, const Vector6d& nu) {
  const Matrix6d ms = 0.5 * (m + m.transpose());
  const Vector3d d1 = ms.block<3, 3>(0, 0) * nu.head<3>() + ms.block<3, 3>(0, 3) * nu.tail<3>();
  const Vector3d d2 = ms.block<3, 3>(3, 0) * nu.head<3>() + ms.block<3, 3>(3, 3) * nu.tail<3>();
  Matrix6d c = Matrix6d::Zero();
  const Matrix3d s1 = skew(d1);
  c.block<3, 3>(0, 3) = -s1;
  c.block<3, 3>(3, 0) = -s1;
  c.block<3, 3>(3, 3) = -skew(d2);
  return c;
}

Matrix3d rotation_zyx(double phi, double theta, double psi) {
  const double cphi = std::cos(phi), sphi = std::sin(phi);
  const double cth = std::cos(theta), sth = std::sin(theta);
  const double cpsi = std::cos(psi), spsi = std::sin(psi);
  Matrix3d r;
  r << cpsi * cth, -spsi * cphi + cpsi * sth * sphi, spsi * sphi + cpsi * cphi * sth,  //
      spsi * cth, cpsi * cphi + sphi * sth * spsi, -cpsi * sphi + sth * spsi * cphi,   //
      -sth, cth * sphi, cth * cphi;
  return r;
}

Matrix3d euler_rate_matrix(double phi, double theta) {
  const double cphi = std::cos(phi), sphi = std::sin(phi);
  const double cth = std::cos(theta), tth = std::tan(theta);
  Matrix3d t;
  t << 1.0, sphi * tth, cphi * tth,  //
      0.0, cphi, -sphi,              //
      0.0, sphi / cth, cphi / cth;
  return t;
}

Remus100::Remus100(Remus100Parameters params, OceanCurrent current)
    : params_(std::move(params)), current_(current), d_(derive(params_)) {
  if (!std::isfinite(current_.speed) || current_.speed < 0 || !std::isfinite(current_.direction))
    throw std::invalid_argument("OceanCurrent: speed must be finite and >= 0, direction finite");
  cos_beta_c_ = std::cos(current_.direction);
  sin_beta_c_ = std::sin(current_.direction);
  const Matrix6d rb = 0.5 * (d_.m_rb + d_.m_rb.transpose());
  const Matrix6d ad = 0.5 * (d_.m_a + d_.m_a.transpose());
  rb11_ = rb.block<3, 3>(0, 0);
  rb12_ = rb.block<3, 3>(0, 3);
  rb21_ = rb.block<3, 3>(3, 0);
  rb22_ = rb.block<3, 3>(3, 3);
  a11_ = ad.block<3, 3>(0, 0);
  a12_ = ad.block<3, 3>(0, 3);
  a21_ = ad.block<3, 3>(3, 0);
  a22_ = ad.block<3, 3>(3, 3);
}

ActuatorCommand Remus100::clamp_command(const ActuatorCommand& cmd) const {
  return {clamp_sym(cmd.rudder_rad, params_.rudder_max), clamp_sym(cmd.stern_rad, params_.stern_max),
          clamp_sym(cmd.rpm, params_.rpm_max)};
}

Vector3d Remus100::effective_actuators(const Vector3d& a) const {
  return {clamp_sym(a[0], params_.rudder_max), clamp_sym(a[1], params_.stern_max), clamp_sym(a[2], params_.rpm_max)};
}

Vector6d Remus100::current_velocity(double psi) const {
  Vector6d nu_c = Vector6d::Zero();
  nu_c[0] = current_.speed * std::cos(current_.direction - psi);
  nu_c[1] = current_.speed * std::sin(current_.direction - psi);
  return nu_c;
}

Matrix6d Remus100::coriolis_rigid_body(const Vector6d& nu_r) const { return coriolis_from_mass(d_.m_rb, nu_r); }

Matrix6d Remus100::coriolis_added_mass(const Vector6d& nu_r) const {
  Matrix6d c = coriolis_from_mass(d_.m_a, nu_r);
  // Munk moments removed by the source (no quadratic rotational damping to
  // balance them): 0-based (4,0), (0,4), (4,2), (2,4), (5,0), (0,5), (5,1), (1,5).
  c(4, 0) = c(0, 4) = 0.0;
  c(4, 2) = c(2, 4) = 0.0;
  c(5, 0) = c(0, 5) = 0.0;
  c(5, 1) = c(1, 5) = 0.0;
  return c;
}

Matrix6d Remus100::damping(const Vector6d& nu_r) const {
  const double fade = std::exp(-3.0 * nu_r.head<3>().norm());
  Vector6d diag = d_.damping_constant;
  diag[0] *= fade;
  diag[1] *= fade;
  return diag.asDiagonal();
}

Vector6d Remus100::coriolis_force(const Vector6d& nu_r) const {
  const Vector3d n1 = nu_r.head<3>(), n2 = nu_r.tail<3>();
  Vector6d out;
  const Vector3d d1 = rb11_ * n1 + rb12_ * n2, d2 = rb21_ * n1 + rb22_ * n2;
  out.head<3>() = n2.cross(d1);
  out.tail<3>() = n1.cross(d1) + n2.cross(d2);
  const Vector3d a1 = a11_ * n1 + a12_ * n2, a2 = a21_ * n1 + a22_ * n2;
  out.head<3>() += n2.cross(a1);
  out.tail<3>() += n1.cross(a1) + n2.cross(a2);
  // Remove the zeroed C_A entries' products (C_A = [0, -S(a1); -S(a1), -S(a2)]):
  // 0-based (0,4) = a1z, (0,5) = -a1y, (1,5) = a1x, (2,4) = -a1x,
  //         (4,0) = -a1z, (4,2) = a1x, (5,0) = a1y, (5,1) = -a1x.
  const double u = nu_r[0], v = nu_r[1], w = nu_r[2], q = nu_r[4], r = nu_r[5];
  out[0] -= a1.z() * q - a1.y() * r;
  out[1] -= a1.x() * r;
  out[2] -= -a1.x() * q;
  out[4] -= -a1.z() * u + a1.x() * w;
  out[5] -= a1.y() * u - a1.x() * v;
  return out;
}

Vector6d Remus100::restoring(const Vector6d& eta) const {
  return restoring(std::sin(eta[3]), std::cos(eta[3]), std::sin(eta[4]), std::cos(eta[4]));
}

Vector6d Remus100::restoring(double sphi, double cphi, double sth, double cth) const {
  const double w = d_.weight, b = d_.buoyancy;
  const Vector3d& rg = params_.r_bg;
  const Vector3d& rb = params_.r_bb;
  const double mx = rg.x() * w - rb.x() * b, my = rg.y() * w - rb.y() * b, mz = rg.z() * w - rb.z() * b;
  Vector6d g;
  g << (w - b) * sth, -(w - b) * cth * sphi, -(w - b) * cth * cphi,  //
      -my * cth * cphi + mz * cth * sphi,                              //
      mz * sth + mx * cth * cphi,                                      //
      -mx * cth * sphi - my * sth;
  return g;
}

double Remus100::restoring_potential(const Vector6d& eta) const {
  // Weight W at the CG pulls toward +z (down), buoyancy B at the CB toward -z:
  // V = -W z_CG + B z_CB, with z_CG = z + (R r_g)_z. Offset so V(upright) = 0.
  const double sphi = std::sin(eta[3]), cphi = std::cos(eta[3]);
  const double sth = std::sin(eta[4]), cth = std::cos(eta[4]);
  const double w = d_.weight, b = d_.buoyancy;
  const Vector3d& rg = params_.r_bg;
  const Vector3d& rb = params_.r_bb;
  const Vector3d m = rg * w - rb * b;
  return -(w - b) * eta[2] - (-sth * m.x() + cth * sphi * m.y() + cth * cphi * m.z()) + m.z();
}

void Remus100::propeller(double rpm, double ground_speed, double& thrust, double& torque) const {
  const double n = rpm / 60.0;  // rev/s
  if (n > 0.0) {
    const double va = params_.advance_speed_ratio * ground_speed;  // advance speed, m/s
    const double j_term = va / params_.prop_diameter;              // = J n
    thrust = d_.rho_dp4 * (params_.kt0 * std::abs(n) * n + d_.kt_slope * j_term * std::abs(n));
    torque = d_.rho_dp5 * (params_.kq0 * std::abs(n) * n + d_.kq_slope * j_term * std::abs(n));
  } else {
    // Reverse or stopped: no advance-speed term.
    thrust = d_.rho_dp4 * params_.kt0 * std::abs(n) * n;
    torque = d_.rho_dp5 * params_.kq0 * std::abs(n) * n;
  }
}

Vector6d Remus100::control_force(double ground_speed, const Vector6d& nu_r, const Vector3d& a_eff) const {
  double x_prop = 0.0, k_prop = 0.0;
  propeller(a_eff[2], ground_speed, x_prop, k_prop);
  const double u_rh2 = nu_r[0] * nu_r[0] + nu_r[1] * nu_r[1];  // horizontal-plane speed^2
  const double u_rv2 = nu_r[0] * nu_r[0] + nu_r[2] * nu_r[2];  // vertical-plane speed^2
  const double dr = a_eff[0], ds = a_eff[1];
  const double x_r = -u_rh2 * d_.rudder_coeff * dr * dr;  // rudder drag
  const double x_s = -u_rv2 * d_.stern_coeff * ds * ds;   // stern-plane drag
  const double y_r = -u_rh2 * d_.rudder_coeff * dr;       // rudder side force
  const double z_s = -u_rv2 * d_.stern_coeff * ds;        // stern-plane heave force
  Vector6d tau;
  tau << (1.0 - params_.thrust_deduction) * x_prop + x_r + x_s, y_r, z_s, params_.roll_torque_factor * k_prop,
      -d_.x_stern * z_s, d_.x_rudder * y_r;
  return tau;
}

Vector6d Remus100::lift_drag(const Vector6d& nu_r) const {
  // alpha = atan2(w_r, u_r) over four quadrants (atan2(0, 0) = 0 at rest).
  const double alpha = std::atan2(nu_r[2], nu_r[0]);
  const double ur2 = nu_r.head<3>().squaredNorm();
  const double cl = d_.cl_alpha * alpha;
  const double cd = d_.cd0 + cl * cl * d_.induced_drag_factor;
  const double f_d = d_.half_rho_s * ur2 * cd;
  const double f_l = d_.half_rho_s * ur2 * cl;
  // cos(alpha), sin(alpha) without the trig: (u_r, w_r) / |(u_r, w_r)|.
  const double uw = std::sqrt(nu_r[0] * nu_r[0] + nu_r[2] * nu_r[2]);
  const double ca = uw > 0.0 ? nu_r[0] / uw : 1.0, sa = uw > 0.0 ? nu_r[2] / uw : 0.0;
  Vector6d tau = Vector6d::Zero();
  tau[0] = -f_d * ca + f_l * sa;
  tau[2] = -f_d * sa - f_l * ca;
  return tau;
}

Vector6d Remus100::crossflow_drag(const Vector6d& nu_r) const {
  const double v = nu_r[1], r = nu_r[5];
  double sum_y = 0.0, sum_n = 0.0;
  for (const double x : d_.strip_x) {
    const double uk = v + x * r;
    const double q = std::abs(uk) * uk;
    sum_y += q;
    sum_n += x * q;
  }
  Vector6d tau = Vector6d::Zero();
  tau[1] = -d_.crossflow_coeff * sum_y;
  tau[5] = -d_.crossflow_coeff * sum_n;
  return tau;
}

void Remus100::forward_difference_jacobian(const double* x, const ActuatorCommand& cmd, const double* fx,
                                           const double* inc, double* jac) const {
  VehicleState xp = Eigen::Map<const VehicleState>(x);
  const Eigen::Map<const VehicleState> f0(fx);
  Eigen::Map<Eigen::Matrix<double, kStateSize, kStateSize>> j(jac);
  j.leftCols<3>().setZero();  // no position dependence (no depth effects in the model)
  VehicleState fp;
  for (int c = kPhi; c < kStateSize; ++c) {
    const double saved = xp[c];
    xp[c] = saved + inc[c];
    const double h = xp[c] - saved;  // the increment actually represented
    derivative(xp.data(), cmd, fp.data());
    j.col(c) = (fp - f0) / h;
    xp[c] = saved;
  }
}

VehicleState Remus100::derivative(const VehicleState& x, const ActuatorCommand& cmd) const {
  VehicleState xdot;
  derivative(x.data(), cmd, xdot.data());
  return xdot;
}

void Remus100::derivative(const double* xs, const ActuatorCommand& cmd, double* xd) const {
  const Eigen::Map<const VehicleState> x(xs);
  Eigen::Map<VehicleState> xdot(xd);
  const Vector6d eta = x.head<6>();
  const Vector6d nu = x.segment<6>(6);
  const double phi = eta[3], theta = eta[4], psi = eta[5];
  const double cphi = std::cos(phi), sphi = std::sin(phi);
  const double cth = std::cos(theta), sth = std::sin(theta);
  const double cpsi = std::cos(psi), spsi = std::sin(psi);

  // 1. Current in {b}: cos(beta - psi), sin(beta - psi) expanded with the psi
  //    terms the kinematics need anyway.
  Vector6d nu_c = Vector6d::Zero();
  Vector6d nu_c_dot = Vector6d::Zero();
  if (current_.speed != 0.0) {
    nu_c[0] = current_.speed * (cos_beta_c_ * cpsi + sin_beta_c_ * spsi);
    nu_c[1] = current_.speed * (sin_beta_c_ * cpsi - cos_beta_c_ * spsi);
    nu_c_dot[0] = nu[5] * nu_c[1];
    nu_c_dot[1] = -nu[5] * nu_c[0];
  }
  const Vector6d nu_r = nu - nu_c;
  const double ground_speed = nu.head<3>().norm();

  // 2. Effective (saturated) actuator states.
  const Vector3d a = x.tail<3>();
  const Vector3d a_eff = effective_actuators(a);

  // 3. Forces.
  const Vector6d tau = control_force(ground_speed, nu_r, a_eff);
  const Vector6d tau_ld = lift_drag(nu_r);
  const Vector6d tau_cf = crossflow_drag(nu_r);
  const Vector6d c_nu_r = coriolis_force(nu_r);
  const double fade = std::exp(-3.0 * nu_r.head<3>().norm());
  Vector6d d_nu_r = d_.damping_constant.cwiseProduct(nu_r);
  d_nu_r[0] *= fade;
  d_nu_r[1] *= fade;
  const Vector6d g = restoring(sphi, cphi, sth, cth);

  // 4. Dynamics.
  xdot.segment<6>(6) = nu_c_dot + d_.m_inv * (tau + tau_ld + tau_cf - c_nu_r - d_nu_r - g);

  // 5. Actuator lags toward the command, from the effective value.
  xdot[kDeltaR] = (cmd.rudder_rad - a_eff[0]) / params_.fin_time_constant;
  xdot[kDeltaS] = (cmd.stern_rad - a_eff[1]) / params_.fin_time_constant;
  xdot[kRpm] = (cmd.rpm - a_eff[2]) / params_.prop_time_constant;

  // 6. Kinematics with the ground velocity.
  const double u = nu[0], v = nu[1], w = nu[2], p = nu[3], q = nu[4], r = nu[5];
  xdot[kX] = cpsi * cth * u + (-spsi * cphi + cpsi * sth * sphi) * v + (spsi * sphi + cpsi * cphi * sth) * w;
  xdot[kY] = spsi * cth * u + (cpsi * cphi + sphi * sth * spsi) * v + (-cpsi * sphi + sth * spsi * cphi) * w;
  xdot[kZ] = -sth * u + cth * sphi * v + cth * cphi * w;
  const double tth = sth / cth;
  xdot[kPhi] = p + sphi * tth * q + cphi * tth * r;
  xdot[kTheta] = cphi * q - sphi * r;
  xdot[kPsi] = sphi / cth * q + cphi / cth * r;
}

}  // namespace floe::vehicle
