#include <gtest/gtest.h>

#include "floe/runtime/supervision.hpp"

namespace fr = floe::runtime;

namespace {
fr::ChildExitState exited(bool normally, fr::OnExit on_exit = fr::OnExit::Abort) {
  fr::ChildExitState c;
  c.exited_normally = normally;
  c.seconds_since_exit = 5.0;
  c.on_exit = on_exit;
  return c;
}
}  // namespace

TEST(Supervision, RunningAndRestartingChildrenNeedNothing) {
  fr::ChildExitState c;
  c.running = true;
  EXPECT_EQ(fr::decide_child(c, false), fr::ChildDecision::Running);
  c.running = false;
  c.restart_pending = true;
  EXPECT_EQ(fr::decide_child(c, false), fr::ChildDecision::Restarting);
}

TEST(Supervision, ANormalExitEndsWithTheMission) {
  EXPECT_EQ(fr::decide_child(exited(true), true), fr::ChildDecision::Ended);
  fr::ChildExitState c = exited(true);
  c.finished = true;
  EXPECT_EQ(fr::decide_child(c, false), fr::ChildDecision::Ended) << "it said FINISHED";
}

TEST(Supervision, ANormalExitWaitsBrieflyForItsLastStatus) {
  fr::ChildExitState c = exited(true);
  c.seconds_since_exit = 0.5;
  EXPECT_EQ(fr::decide_child(c, false), fr::ChildDecision::AwaitStatus);
  c.seconds_since_exit = fr::kStatusGraceS;
  EXPECT_EQ(fr::decide_child(c, false), fr::ChildDecision::Abort) << "exited early without a word";
}

TEST(Supervision, ADeathRestartsOnlyWithRestartsLeftWhileTheMissionGoesOn) {
  fr::ChildExitState c = exited(false, fr::OnExit::Restart);
  c.restarts = 2;
  c.max_restarts = 3;
  EXPECT_EQ(fr::decide_child(c, false), fr::ChildDecision::Restart);
  c.restarts = 3;
  EXPECT_EQ(fr::decide_child(c, false), fr::ChildDecision::Abort) << "no restarts left";
  c.restarts = 0;
  EXPECT_EQ(fr::decide_child(c, true), fr::ChildDecision::Abort) << "a death after the end is still a death";
  EXPECT_EQ(fr::decide_child(exited(false, fr::OnExit::Abort), false), fr::ChildDecision::Abort);
}

TEST(Supervision, BackoffDoublesUpToFiveSeconds) {
  EXPECT_DOUBLE_EQ(fr::restart_backoff_s(0), 0.25);
  EXPECT_DOUBLE_EQ(fr::restart_backoff_s(1), 0.5);
  EXPECT_DOUBLE_EQ(fr::restart_backoff_s(4), 4.0);
  EXPECT_DOUBLE_EQ(fr::restart_backoff_s(5), 5.0);
  EXPECT_DOUBLE_EQ(fr::restart_backoff_s(30), 5.0);
}
