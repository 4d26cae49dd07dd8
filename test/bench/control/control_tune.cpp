// How the default autopilot gains were tuned (not a test; run by hand):
//   build-<you>/bin/control_tune [linear|steps|guidance|sweep|all]
//  1. linear: trim the REMUS-100 model at the cruise speed (1194.7 rpm, fins
//     0), take the central-difference Jacobian of its 15-state right-hand
//     side, print the pitch and yaw plant coefficients, and the eigenvalues of
//     the linearised closed loop with the default gains (continuous PID with
//     the integrator states appended; the 20 Hz ZOH is not in it).
//  2. sweep: closed-loop simulations (guidance + autopilot + model at 20 Hz)
//     over grids of pitch and heading gains: depth-step overshoot and
//     settling, dive tracking and fin activity, turn tracking.
#include <Eigen/Eigenvalues>
#include <cstdio>
#include <cstring>
#include <string>

#include "closed_loop.hpp"

using floe::control::AutopilotGains;
using floe::control::ReferenceKind;
using floe::control::testing::ClosedLoopSetup;
using floe::control::testing::evaluate;
using floe::control::testing::run_closed_loop;
using floe::core::deg_to_rad;
using floe::core::rad_to_deg;
namespace fv = floe::vehicle;

namespace {

constexpr double kCruise = 2.0;  // m/s

fv::VehicleState trim_state(const fv::Remus100& model, double rpm) {
  fv::VehicleState x = fv::VehicleState::Zero();
  x(fv::kZ) = 12.0;
  x(fv::kU) = kCruise;
  x(fv::kRpm) = rpm;
  fv::VehicleIntegrator integ(model, fv::IntegratorOptions{}, x, 0.0);
  floe::core::ActuatorCommand c;
  c.rpm = rpm;
  integ.set_command(c);
  integ.advance_to(200.0);
  return integ.state();
}

void linear() {
  const fv::Remus100 model;
  const AutopilotGains g;
  const double rpm = kCruise * g.speed_feedforward;
  const fv::VehicleState x0 = trim_state(model, rpm);
  std::printf("trim at %.1f rpm: u %.4f m/s, w %.5f m/s, theta %.4f deg, phi %.4f deg, depth rate %.5f m/s\n", rpm,
              x0(fv::kU), x0(fv::kW), rad_to_deg(x0(fv::kTheta)), rad_to_deg(x0(fv::kPhi)),
              model.derivative(x0, {0, 0, rpm})(fv::kZ));
  floe::core::ActuatorCommand c0{0.0, 0.0, rpm};
  c0.rpm = rpm;
  // A = ∂f/∂x, B = ∂f/∂[δ_r,c δ_s,c n_c] by central differences.
  Eigen::Matrix<double, 15, 15> a;
  Eigen::Matrix<double, 15, 3> b;
  for (int j = 0; j < 15; ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(x0(j)));
    fv::VehicleState xp = x0, xm = x0;
    xp(j) += h;
    xm(j) -= h;
    a.col(j) = (model.derivative(xp, c0) - model.derivative(xm, c0)) / (2 * h);
  }
  for (int j = 0; j < 3; ++j) {
    const double h = j == 2 ? 1e-3 : 1e-7;
    floe::core::ActuatorCommand cp = c0, cm = c0;
    (j == 0 ? cp.rudder_rad : j == 1 ? cp.stern_rad : cp.rpm) += h;
    (j == 0 ? cm.rudder_rad : j == 1 ? cm.stern_rad : cm.rpm) -= h;
    b.col(j) = (model.derivative(x0, cp) - model.derivative(x0, cm)) / (2 * h);
  }
  std::printf("pitch: dq/dt = %.4f theta %+.4f q %+.4f w %+.4f u %+.4f delta_s   (1/s^2, 1/s, 1/(m s), 1/s^2)\n",
              a(fv::kQ, fv::kTheta), a(fv::kQ, fv::kQ), a(fv::kQ, fv::kW), a(fv::kQ, fv::kU), a(fv::kQ, fv::kDeltaS));
  std::printf("heave: dw/dt = %.4f theta %+.4f q %+.4f w %+.4f delta_s\n", a(fv::kW, fv::kTheta), a(fv::kW, fv::kQ),
              a(fv::kW, fv::kW), a(fv::kW, fv::kDeltaS));
  std::printf("yaw:   dr/dt = %+.4f r %+.4f v %+.4f delta_r;  dv/dt = %+.4f v %+.4f r %+.4f delta_r\n",
              a(fv::kR, fv::kR), a(fv::kR, fv::kV), a(fv::kR, fv::kDeltaR), a(fv::kV, fv::kV), a(fv::kV, fv::kR),
              a(fv::kV, fv::kDeltaR));
  std::printf("surge: du/dt = %+.4f u %+.6f n  (1/s, m/s^2 per rpm)\n", a(fv::kU, fv::kU), a(fv::kU, fv::kRpm));

  // Closed loop: x' = A x + B c, c = K(x, ξ); ξ' = errors (integrators).
  // Regulation about trim with zero desired deviations; the speed loop's
  // feedforward is a constant at trim and drops out.
  Eigen::Matrix<double, 18, 18> acl = Eigen::Matrix<double, 18, 18>::Zero();
  acl.topLeftCorner<15, 15>() = a;
  // Controller rows: commands as linear functions of [x, ξ_ψ, ξ_θ, ξ_u].
  Eigen::Matrix<double, 3, 18> k = Eigen::Matrix<double, 3, 18>::Zero();
  // rudder = kp(−ψ) − kd ψ' + ki ξ_ψ,   ξ_ψ' = −ψ   (ψ' ≈ r)
  k(0, fv::kPsi) = -g.heading.kp;
  k(0, fv::kR) = -g.heading.kd;
  k(0, 15) = g.heading.ki;
  // stern = −[kp(−θ) − kd q + ki ξ_θ],   ξ_θ' = −θ
  k(1, fv::kTheta) = g.pitch.kp;
  k(1, fv::kQ) = g.pitch.kd;
  k(1, 16) = -g.pitch.ki;
  // rpm = kp(−u) + ki ξ_u, ξ_u' = −u
  k(2, fv::kU) = -g.speed.kp;
  k(2, 17) = g.speed.ki;
  acl.topRows<15>() += b * k;
  acl(15, fv::kPsi) = -1;
  acl(16, fv::kTheta) = -1;
  acl(17, fv::kU) = -1;
  // Position states (x, y, z) are pure integrators the autopilot does not see; drop them.
  Eigen::MatrixXd reduced(15, 15);
  int rows[15], n = 0;
  for (int i = 3; i < 18; ++i) rows[n++] = i;
  for (int i = 0; i < 15; ++i)
    for (int j = 0; j < 15; ++j) reduced(i, j) = acl(rows[i], rows[j]);
  Eigen::EigenSolver<Eigen::MatrixXd> es(reduced);
  std::printf("closed-loop eigenvalues (default gains, linearised at %.1f m/s):\n", kCruise);
  for (int i = 0; i < 15; ++i) {
    const auto l = es.eigenvalues()(i);
    const double w = std::abs(l), zeta = w > 0 ? -l.real() / w : 1.0;
    if (l.imag() >= 0) std::printf("  %+9.4f %+9.4fi  |l| %.3f rad/s  zeta %.3f\n", l.real(), l.imag(), w, zeta);
  }
}

ClosedLoopSetup base(ReferenceKind kind) {
  ClosedLoopSetup s;
  s.reference.kind = kind;
  s.initial_speed = kCruise;
  return s;
}

// Depth step: the vehicle cruises at 2 m/s, 3 m above a level reference.
void depth_step(const AutopilotGains& g, double& overshoot, double& settle, double& rms) {
  ClosedLoopSetup s = base(ReferenceKind::line);
  s.autopilot = g;
  s.start.z() = 9.0;
  s.duration = 120;
  const auto log = run_closed_loop(s);
  overshoot = 0;
  settle = 0;
  for (const auto& e : log) {
    const double dz = e.state.eta(2) - e.reference.position.z();
    overshoot = std::max(overshoot, dz);  // below the reference = overshoot (started above)
    if (std::abs(dz) > 0.1) settle = e.t;
  }
  rms = evaluate(log, 60).rms_depth_error;
}

// Autopilot alone, a fixed setpoint from trim at 2 m/s: loop step responses.
struct Step {
  double overshoot = 0, rise = 0, settle = 0;  // fraction of the step, s (10-90 %), s (within 5 %)
};
Step step_response(const AutopilotGains& g, int loop, double size, double duration = 60) {
  const fv::Remus100 model;
  fv::VehicleState x = fv::VehicleState::Zero();
  x(fv::kZ) = 12;
  x(fv::kU) = kCruise;
  x(fv::kRpm) = kCruise * g.speed_feedforward;
  fv::IntegratorOptions o;
  o.rtol = o.atol = 1e-7;
  fv::VehicleIntegrator integ(model, o, x, 0.0);
  floe::control::Autopilot ap(g);
  floe::control::GuidanceOutput d;
  d.speed = kCruise + (loop == 0 ? size : 0.0);
  d.pitch = loop == 1 ? size : 0.0;
  d.heading = loop == 2 ? size : 0.0;
  const int idx = loop == 0 ? fv::kU : loop == 1 ? fv::kTheta : fv::kPsi;
  const double y0 = loop == 0 ? kCruise : 0.0;
  Step st;
  double t10 = -1, t90 = -1;
  for (int k = 0; k < static_cast<int>(duration * 20); ++k) {
    const double t = k * 0.05;
    const double y = (integ.state()(idx) - y0) / size;
    if (t10 < 0 && y >= 0.1) t10 = t;
    if (t90 < 0 && y >= 0.9) t90 = t;
    st.overshoot = std::max(st.overshoot, y - 1.0);
    if (std::abs(y - 1.0) > 0.05) st.settle = t;
    integ.set_command(ap.update(integ.motion_state(), d, k == 0 ? 0.0 : 0.05));
    integ.advance_to(t + 0.05);
  }
  st.rise = t90 - t10;
  return st;
}

void steps() {
  const AutopilotGains g;
  std::printf("\nloop step responses, default gains, from trim at 2 m/s (autopilot alone, 20 Hz ZOH):\n");
  std::printf("  loop     step        overshoot %%  rise 10-90 s  settle 5%% s\n");
  const char* names[] = {"speed", "pitch", "heading"};
  const double small[] = {0.2, deg_to_rad(2.0), deg_to_rad(5.0)};
  const double large[] = {0.5, deg_to_rad(10.0), deg_to_rad(45.0)};
  const char* units[] = {"m/s", "rad", "rad"};
  for (int loop = 0; loop < 3; ++loop)
    for (double size : {small[loop], large[loop]}) {
      const Step st = step_response(g, loop, size);
      std::printf("  %-8s %5.3f %-4s %10.1f %12.2f %12.2f\n", names[loop], size, units[loop], 100 * st.overshoot,
                  st.rise, st.settle);
    }
}

void guidance_sweep() {
  std::printf("\nguidance integral (depth step 3 m; dive -10 deg to 25 m), default autopilot:\n");
  std::printf("  kappa_i  limit deg  zone m | overshoot m  settle(0.1 m) s  rms(t>60) m | dive rms m\n");
  for (double kappa : {0.0, 0.003, 0.01})
    for (double limit : {2.0, 5.0})
      for (double zone : {1e9, 2.0, 1.0, 0.5}) {
      if (kappa == 0.0 && (limit != 5.0 || zone < 1e9)) continue;
      ClosedLoopSetup s = base(ReferenceKind::line);
      s.guidance.kappa_i = kappa;
      s.guidance.integral_limit = deg_to_rad(limit);
      s.guidance.integral_zone = zone;
      s.start.z() = 9.0;
      s.duration = 150;
      const auto log = run_closed_loop(s);
      double os = 0, st = 0;
      for (const auto& e : log) {
        const double dz = e.state.eta(2) - e.reference.position.z();
        os = std::max(os, dz);
        if (std::abs(dz) > 0.1) st = e.t;
      }
      ClosedLoopSetup d = base(ReferenceKind::dive);
      d.guidance = s.guidance;
      d.reference.depth_max = 25.0;
      d.duration = 60;
      std::printf("  %7.3f %6.1f %9.1f | %9.3f %12.1f %12.3f | %8.3f\n", kappa, limit, zone, os, st,
                  evaluate(log, 60).rms_depth_error, evaluate(run_closed_loop(d), 15).rms_position_error);
    }
}

void sweep() {
  std::printf("\npitch sweep (pitch steps 2 and 10 deg; depth step 3 m at 2 m/s; dive at -10 deg to 25 m):\n");
  std::printf("   ff   kp    kd    ki | 2deg os%% rise settle | 10deg os%% settle | depth os m settle s | dive rms m  stern rev/min\n");
  for (double ff : {0.0, 1.5934})
    for (double kp : {1.0, 2.0, 3.0, 4.0})
      for (double kd : {0.5, 1.0, 1.5, 2.0})
        for (double ki : {0.0, 0.1, 0.3}) {
          AutopilotGains g;
          g.pitch_feedforward = ff;
          g.pitch.kp = kp;
          g.pitch.kd = kd;
          g.pitch.ki = ki;
          const Step s2 = step_response(g, 1, deg_to_rad(2.0), 30);
          const Step s10 = step_response(g, 1, deg_to_rad(10.0), 30);
          double os, st, rms;
          depth_step(g, os, st, rms);
          ClosedLoopSetup d = base(ReferenceKind::dive);
          d.autopilot = g;
          d.reference.depth_max = 25.0;
          d.duration = 60;
          const auto m = evaluate(run_closed_loop(d), 15);
          std::printf("  %4.2f %4.1f %5.2f %5.2f | %6.1f %5.2f %5.2f | %7.1f %6.2f | %7.3f %7.1f | %7.3f %7.1f\n", ff, kp,
                      kd, ki, 100 * s2.overshoot, s2.rise, s2.settle, 100 * s10.overshoot, s10.settle, os, st,
                      m.rms_position_error, m.stern_reversals_per_min);
        }

  std::printf("\nspeed sweep (surge steps +0.2 and -0.4 m/s from 2 m/s):\n");
  std::printf("     kp     ki | +0.2 os%%  rise  settle | -0.4 os%%  rise  settle\n");
  for (double kp : {200.0, 400.0, 600.0, 1000.0})
    for (double ki : {0.0, 25.0, 50.0, 100.0, 300.0}) {
      AutopilotGains g;
      g.speed.kp = kp;
      g.speed.ki = ki;
      const Step up = step_response(g, 0, 0.2, 40), down = step_response(g, 0, -0.4, 40);
      std::printf("  %6.0f %5.0f | %7.1f %5.2f %6.2f | %7.1f %5.2f %6.2f\n", kp, ki, 100 * up.overshoot, up.rise,
                  up.settle, 100 * down.overshoot, down.rise, down.settle);
    }

  std::printf("\nheading sweep (turn R = 100 m at 2 m/s; heading step: line 60 deg off the start heading):\n");
  std::printf("   kp    kd    ki | turn rms m  turn max m | line rms(t>60) m  rudder rev/min | 5deg os%% rise | 45deg os%% settle\n");
  for (double kp : {1.0, 1.5, 2.0, 2.5})
    for (double kd : {0.3, 0.7, 1.0, 1.2})
      for (double ki : {0.0, 0.02, 0.05}) {
        AutopilotGains g;
        g.heading.kp = kp;
        g.heading.kd = kd;
        g.heading.ki = ki;
        ClosedLoopSetup t = base(ReferenceKind::turn);
        t.autopilot = g;
        t.duration = 300;
        const auto mt = evaluate(run_closed_loop(t), 60);
        ClosedLoopSetup l = base(ReferenceKind::line);
        l.autopilot = g;
        l.reference.heading = deg_to_rad(105.0);
        l.duration = 150;
        const auto ml = evaluate(run_closed_loop(l), 60);
        const Step s5 = step_response(g, 2, deg_to_rad(5.0), 30), s45 = step_response(g, 2, deg_to_rad(45.0), 30);
        std::printf("  %4.1f %5.2f %5.2f | %9.3f %9.3f | %12.3f %10.1f | %6.1f %5.2f | %6.1f %5.2f\n", kp, kd, ki,
                    mt.rms_position_error, mt.max_position_error, ml.rms_position_error, ml.rudder_reversals_per_min,
                    100 * s5.overshoot, s5.rise, 100 * s45.overshoot, s45.settle);
      }
}

}  // namespace

int main(int argc, char** argv) {
  const std::string what = argc > 1 ? argv[1] : "all";
  if (what == "linear" || what == "all") linear();
  if (what == "steps" || what == "all") steps();
  if (what == "guidance" || what == "all") guidance_sweep();
  if (what == "sweep" || what == "all") sweep();
  return 0;
}
