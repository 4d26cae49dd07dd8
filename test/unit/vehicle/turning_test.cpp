// Steady turns of the REMUS-100 model at fixed rudder: the turning radius the
// failsafe's loiter circle and its box-exit bounds are sized from
// (include/floe/control/failsafe.hpp). Printed and checked against the
// values quoted there.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "floe/core/angles.hpp"
#include "floe/vehicle/integrator.hpp"
#include "floe/vehicle/remus100.hpp"

namespace {

// Radius (m) of the steady turn at `speed` m/s (propeller at the spec §9 map)
// and a fixed rudder angle: ground speed over yaw rate, averaged over 10 s
// after 60 s of settling.
double turn_radius(double speed, double rudder_deg) {
  using namespace floe::vehicle;
  const Remus100 model;
  VehicleState x = VehicleState::Zero();
  x(kZ) = 10.0;
  x(kU) = speed;
  const double rpm = speed * 1000.0 / 1.6741;
  x(kRpm) = rpm;
  IntegratorOptions o;
  o.method = IntegratorOptions::Method::Adams;
  o.rtol = o.atol = 1e-6;
  VehicleIntegrator v(model, o, x, 0.0);
  v.set_command({floe::core::deg_to_rad(rudder_deg), 0.0, rpm});
  v.advance_to(60.0);
  const double psi0 = v.state()(kPsi);
  v.advance_to(70.0);
  const double r = (v.state()(kPsi) - psi0) / 10.0;
  return v.state().segment<3>(kU).norm() / r;
}

}  // namespace

TEST(Remus100Turning, TightestTurnIsAbout20m) {
  const double r2 = turn_radius(2.0, 15.0), r15 = turn_radius(1.5, 15.0);
  const double r15_5 = turn_radius(1.5, 5.0), r15_8 = turn_radius(1.5, 8.0);
  std::cout << "[turning] 15 deg rudder: radius " << r2 << " m at 2 m/s, " << r15 << " m at 1.5 m/s; at 1.5 m/s "
            << r15_5 << " m with 5 deg, " << r15_8 << " m with 8 deg\n";
  EXPECT_NEAR(r2, 19.4, 0.1);
  EXPECT_NEAR(r15, 20.9, 0.1);
  // A 40 m loiter circle at 1.5 m/s lies between 5 and 8 degrees of rudder.
  EXPECT_GT(r15_5, 40.0);
  EXPECT_LT(r15_8, 40.0);
}
