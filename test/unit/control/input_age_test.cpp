// floe::core::InputAge and the default age limits (include/floe/core/input_age.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "floe/core/input_age.hpp"

using floe::core::default_max_age;
using floe::core::InputAge;

TEST(InputAge, DefaultLimitIsThreePeriodsWithAHalfSecondFloor) {
  EXPECT_DOUBLE_EQ(default_max_age(20.0), 0.55);  // 0.05 + 0.5 > 0.15
  EXPECT_DOUBLE_EQ(default_max_age(5.0), 0.7);    // 0.2 + 0.5 > 0.6
  EXPECT_DOUBLE_EQ(default_max_age(1.0), 3.0);    // 3 periods > 1.5
  EXPECT_DOUBLE_EQ(default_max_age(0.5), 6.0);
  EXPECT_DOUBLE_EQ(default_max_age(4.0), 0.75);   // the crossover: 3 T = T + 0.5 at T = 0.25 s
  EXPECT_THROW(default_max_age(0.0), std::invalid_argument);
  EXPECT_THROW(default_max_age(-1.0), std::invalid_argument);
  EXPECT_THROW(default_max_age(std::numeric_limits<double>::infinity()), std::invalid_argument);
}

TEST(InputAge, FreshUpToTheLimitThenStaleWithHowLongAndSinceWhen) {
  InputAge a("reference", 0.7);
  ASSERT_TRUE(a.stamp(10.0));
  EXPECT_TRUE(a.fresh(10.0));
  EXPECT_TRUE(a.fresh(10.7));  // the limit itself is still fresh
  const auto s = a.at(11.5);
  EXPECT_TRUE(s.stale());
  EXPECT_DOUBLE_EQ(s.age_s, 1.5);
  EXPECT_DOUBLE_EQ(s.stale_since_s, 10.7);
  EXPECT_NEAR(s.stale_for_s, 0.8, 1e-12);
  ASSERT_TRUE(a.stamp(11.4));  // a new message: fresh again
  EXPECT_TRUE(a.fresh(11.5));
  EXPECT_DOUBLE_EQ(a.at(11.5).stale_for_s, 0.0);
}

TEST(InputAge, UsesTheMessageStampNotTheArrival) {
  // A message stamped 9.0 s that arrives at 10.0 s is already 1 s old.
  InputAge a("state", 0.55);
  a.stamp(9.0);
  EXPECT_FALSE(a.fresh(10.0));
  EXPECT_DOUBLE_EQ(a.at(10.0).age_s, 1.0);
}

TEST(InputAge, NeverReceivedIsWaitingUntilTheGraceThenStale) {
  InputAge a("reference", 0.7, 5.0, 30.0);
  EXPECT_EQ(a.at(0.0).state, InputAge::State::waiting);
  EXPECT_EQ(a.at(35.0).state, InputAge::State::waiting);
  const auto s = a.at(36.0);
  EXPECT_TRUE(s.stale());
  EXPECT_DOUBLE_EQ(s.stale_since_s, 35.0);
  EXPECT_DOUBLE_EQ(s.stale_for_s, 1.0);
  EXPECT_TRUE(std::isinf(s.age_s));
}

TEST(InputAge, RefusesNonFiniteAndOlderStamps) {
  InputAge a("ice", 3.0);
  EXPECT_FALSE(a.stamp(std::nan("")));
  EXPECT_FALSE(a.received());
  EXPECT_TRUE(a.stamp(4.0));
  EXPECT_FALSE(a.stamp(3.0));  // reordered: the age does not go back
  EXPECT_DOUBLE_EQ(*a.last_stamp(), 4.0);
  EXPECT_TRUE(a.stamp(4.0));   // a repeat of the newest is fine
}

TEST(InputAge, AStampAheadOfTheConsumerHasAgeZero) {
  InputAge a("state", 0.55);
  a.stamp(10.2);
  const auto s = a.at(10.0);
  EXPECT_TRUE(s.fresh());
  EXPECT_DOUBLE_EQ(s.age_s, 0.0);
}

TEST(InputAge, PollReportsEachChangeOnce) {
  InputAge a("reference", 0.7);
  EXPECT_FALSE(a.poll(0.0));  // waiting, as before the first poll
  a.stamp(0.1);
  auto tr = a.poll(0.2);
  ASSERT_TRUE(tr);
  EXPECT_EQ(tr->from, InputAge::State::waiting);
  EXPECT_EQ(tr->to, InputAge::State::fresh);
  EXPECT_FALSE(a.poll(0.5));
  tr = a.poll(1.0);
  ASSERT_TRUE(tr);
  EXPECT_EQ(tr->to, InputAge::State::stale);
  EXPECT_DOUBLE_EQ(tr->stale_since_s, 0.8);
  EXPECT_FALSE(a.poll(2.0));
  a.stamp(3.0);
  tr = a.poll(3.05);
  ASSERT_TRUE(tr);
  EXPECT_EQ(tr->from, InputAge::State::stale);
  EXPECT_EQ(tr->to, InputAge::State::fresh);
  EXPECT_NEAR(tr->stale_for_s, 3.05 - 0.8, 1e-12);
}

TEST(InputAge, RejectsBadLimits) {
  EXPECT_THROW(InputAge("x", 0.0), std::invalid_argument);
  EXPECT_THROW(InputAge("x", -1.0), std::invalid_argument);
  EXPECT_THROW(InputAge("x", 1.0, 0.0, -1.0), std::invalid_argument);
  EXPECT_THROW(InputAge("x", std::nan("")), std::invalid_argument);
}

TEST(InputAge, RefusesAStampFarAheadOfTheConsumer) {
  // A corrupt stamp far in the future would make every later message look old.
  InputAge a("reference", 0.7);
  EXPECT_FALSE(a.stamp(1e6, 10.0));
  EXPECT_TRUE(a.stamp(10.5, 10.0));  // within the limit ahead: a clock offset, accepted
  EXPECT_TRUE(a.stamp(10.6, 10.6));
  EXPECT_TRUE(a.fresh(10.6));
}
