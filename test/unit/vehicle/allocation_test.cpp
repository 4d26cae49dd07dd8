// The hot path allocates nothing: derivative() and CVODE stepping with
// command changes (restarts) run without operator new. Counts every C++
// allocation in this test binary; CVODE's own C workspace is allocated once
// at construction (it does not allocate per step).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "floe/vehicle/integrator.hpp"
#include "test_support.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace floe::vehicle {
namespace {

TEST(HotPath, DerivativeDoesNotAllocate) {
  const Remus100 model({}, OceanCurrent{0.3, 1.0});
  VehicleState x = test::reference_initial_state();
  x[kU] = 1.5;
  x[kR] = 0.05;
  x[kRpm] = 1000;
  VehicleState xdot;
  const long before = g_allocations.load();
  for (int i = 0; i < 1000; ++i) {
    x[kPsi] = 0.001 * i;
    model.derivative(x.data(), {0.1, 0.05, 1100}, xdot.data());
  }
  xdot = model.derivative(x, {0.1, 0.05, 1100});
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(xdot.allFinite());
}

TEST(HotPath, AdvancingWithCommandChangesDoesNotAllocate) {
  const Remus100 model;
  for (const auto method : {IntegratorOptions::Method::Bdf, IntegratorOptions::Method::Adams}) {
    IntegratorOptions o;
    o.method = method;
    VehicleIntegrator integ(model, o, test::reference_initial_state(), 0.0);
    integ.set_command({0.0, 0.0, 1000});
    integ.advance_to(1.0);
    const long before = g_allocations.load();
    for (int k = 0; k < 100; ++k) {
      integ.set_command({0.01 * (k % 7), -0.01 * (k % 5), 1001.0 + k});  // changes every tick
      integ.advance_to(1.0 + 0.05 * (k + 1));
    }
    EXPECT_EQ(g_allocations.load() - before, 0) << (method == IntegratorOptions::Method::Bdf ? "bdf" : "adams");
    EXPECT_EQ(integ.stats().reinits, 100);
  }
}

}  // namespace
}  // namespace floe::vehicle
