// predict_batch allocates nothing once its per-thread workspace has grown
// (counts every malloc of the process by interposing glibc's allocator; its
// own executable so the other tests are not affected).
#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <cstdlib>

#include "gp_test_support.hpp"

// Under a sanitizer (scripts/test-sanitized) the sanitizer owns malloc:
// interposing it too crashes the program, even while ctest lists its tests.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define FLOE_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define FLOE_SANITIZED 1
#endif
#endif

namespace {
std::atomic<long> g_allocations{0};
}

#ifndef FLOE_SANITIZED
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
}


extern "C" {
void* malloc(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  *out = __libc_memalign(alignment, size);
  return *out ? 0 : 12;  // ENOMEM
}
}
#endif

namespace floe::gp {
namespace {

TEST(GpAlloc, PredictBatchDoesNotAllocateInSteadyState) {
#ifdef FLOE_SANITIZED
  GTEST_SKIP() << "built with a sanitizer: malloc is not interposed";
#endif
  GaussianProcess gp(Hyperparameters{}, test::paper_prior());
  const auto xs = test::lawnmower(300);
  for (std::size_t i = 0; i < xs.size(); ++i) gp.add(i, xs[i], test::chla(xs[i]));
  test::Rng rng(1);
  Eigen::Matrix3Xd pts(3, 20);
  for (int j = 0; j < 20; ++j) pts.col(j) = rng.point({0, 0, 0}, {300, 300, 30});
  std::vector<PointPrediction> out;
  gp.predict_batch(pts, Derivatives::Hessian, out);  // grows the workspace and `out`
  const long before = g_allocations.load();
  for (int rep = 0; rep < 10; ++rep)
    for (Derivatives d : {Derivatives::None, Derivatives::Gradient, Derivatives::Hessian}) {
      pts(0, 0) += 0.5;
      gp.predict_batch(pts, d, out);
      const PointPrediction single = gp.predict(pts.col(3), d);
      EXPECT_EQ(single.mean, out[3].mean);
    }
  EXPECT_EQ(g_allocations.load() - before, 0);
  // The counter does count: an add allocates.
  gp.add(1000, {150, 150, 10}, 0.5);
  EXPECT_GT(g_allocations.load() - before, 0);
}

}  // namespace
}  // namespace floe::gp
