// SPDX-License-Identifier: Apache-2.0
// Follower states and transitions, the PID, the deadband, the rear-camera turn and the search.
#include "control/follower.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace followd::control {
namespace {

constexpr double kDt = 0.02;

TargetInput at(double range, double bearing, double vx = 0) {
  return {.valid = true, .age_s = 0.0, .range_m = range, .bearing_rad = bearing, .vx_mps = vx, .vy_mps = 0};
}

FollowerOutput run(Follower& f, const TargetInput& t, double seconds) {
  FollowerOutput out;
  for (int i = 0; i < static_cast<int>(seconds / kDt); ++i) out = f.update(t, kDt, false);
  return out;
}

TEST(Follower, IdleUntilThePersonIsSeen) {
  Follower f(FollowerConfig{});
  const FollowerOutput out = f.update({}, kDt, false);
  EXPECT_EQ(out.state, FollowerState::kIdle);
  EXPECT_EQ(out.command, (VelocityCommand{0, 0}));
}

TEST(Follower, FollowsTowardThePersonWithinLimits) {
  FollowerConfig c;
  Follower f(c);
  FollowerOutput out = f.update(at(3.0, 0.2), kDt, false);
  EXPECT_TRUE(out.changed);
  EXPECT_EQ(out.state, FollowerState::kFollow);
  EXPECT_STRNE(out.reason, "");
  double last_v = 0;
  for (int i = 0; i < 200; ++i) {
    out = f.update(at(3.0, 0.2), kDt, false);
    EXPECT_LE(out.command.v_mps - last_v, c.max_accel_mps2 * kDt + 1e-9);  // acceleration limit
    last_v = out.command.v_mps;
    EXPECT_LE(out.command.v_mps, c.max_speed_mps + 1e-12);
  }
  EXPECT_GT(out.command.v_mps, 0.5);
  EXPECT_GT(out.command.w_radps, 0.0);  // person to the left: turn left
}

TEST(Follower, HoldsInsideTheDeadbandWithHysteresis) {
  FollowerConfig c;
  Follower f(c);
  run(f, at(2.0, 0.0), 1.0);
  FollowerOutput out = run(f, at(c.standoff_m + 0.05, 0.02), 1.0);
  EXPECT_EQ(out.state, FollowerState::kHold);
  EXPECT_NEAR(out.command.v_mps, 0.0, 1e-9);
  out = f.update(at(c.standoff_m + 1.5 * c.deadband_m, 0.0), kDt, false);  // inside the exit band: stay
  EXPECT_EQ(out.state, FollowerState::kHold);
  out = f.update(at(c.standoff_m + 2.5 * c.deadband_m, 0.0), kDt, false);
  EXPECT_EQ(out.state, FollowerState::kFollow);
  EXPECT_TRUE(out.changed);
}

TEST(Follower, NeverReversesUnlessAllowed) {
  FollowerConfig c;
  Follower f(c);
  FollowerOutput out = run(f, at(0.5, 0.0), 1.0);
  EXPECT_GE(out.command.v_mps, 0.0);
  EXPECT_EQ(out.state, FollowerState::kHold);
  c.allow_reverse = true;
  Follower r(c);
  out = run(r, at(0.5, 0.3), 1.0);
  EXPECT_LT(out.command.v_mps, 0.0);
}

TEST(Follower, PersonBehindMakesItTurnInPlace) {
  FollowerConfig c;
  Follower f(c);
  const FollowerOutput out = run(f, at(2.0, 2.8), 1.0);  // seen by the rear camera
  EXPECT_EQ(out.command.v_mps, 0.0);
  EXPECT_NEAR(out.command.w_radps, c.max_yaw_rate_radps, 1e-9);
  const FollowerOutput right = run(f, at(2.0, -2.8), 2.0);
  EXPECT_LT(right.command.w_radps, 0.0);
}

TEST(Follower, SearchTurnsTowardTheLastSeenSideThenGivesUp) {
  FollowerConfig c;
  c.search_max_s = 3.0;
  Follower f(c);
  run(f, at(2.0, 0.5), 1.0);
  FollowerOutput out = f.update({}, kDt, false);
  EXPECT_EQ(out.state, FollowerState::kSearch);
  EXPECT_TRUE(out.changed);
  // First it slows to a stop...
  out = run(f, {}, c.search_delay_s - 0.1);
  EXPECT_NEAR(out.command.v_mps, 0.0, 1e-9);
  EXPECT_NEAR(out.command.w_radps, 0.0, 1e-9);
  // ...then turns left, where the person was last seen.
  out = run(f, {}, 1.0);
  EXPECT_EQ(out.command.v_mps, 0.0);
  EXPECT_NEAR(out.command.w_radps, c.search_yaw_rate_radps, 1e-6);
  out = run(f, {}, 4.0);
  EXPECT_EQ(out.state, FollowerState::kLost);
  out = run(f, {}, 1.0);
  EXPECT_NEAR(out.command.w_radps, 0.0, 1e-9);
  out = f.update(at(2.0, 0.0), kDt, false);
  EXPECT_EQ(out.state, FollowerState::kFollow);
}

// The person's beacon carries a code not read yet on the wearers in view: the robot holds still rather than
// drive to one who may be someone else, or turn away searching; once it is read it follows.
TEST(Follower, HoldsStillWhileThePersonsCodeIsRead) {
  FollowerConfig c;
  Follower f(c);
  TargetInput unread = at(3.0, 0.3, 0.5);
  unread.reading_code = true;
  FollowerOutput out = run(f, unread, 1.0);
  EXPECT_EQ(out.state, FollowerState::kHold);
  EXPECT_EQ(out.command, (VelocityCommand{0, 0}));
  out = run(f, at(3.0, 0.3, 0.5), 1.0);
  EXPECT_EQ(out.state, FollowerState::kFollow);
  EXPECT_GT(out.command.v_mps, 0.3);
  // Followed, then the track ends (its code was another's): the search waits, standing, while codes are read.
  TargetInput none;
  none.reading_code = true;
  out = run(f, none, c.search_delay_s + 1.0);
  EXPECT_EQ(out.state, FollowerState::kSearch);
  EXPECT_NEAR(out.command.v_mps, 0.0, 1e-9);
  EXPECT_NEAR(out.command.w_radps, 0.0, 1e-9) << "no turn while the wearers' codes are read";
  out = run(f, {}, 1.0);
  EXPECT_NEAR(out.command.w_radps, c.search_yaw_rate_radps, 1e-6) << "nobody left to read: it turns";
}

TEST(Follower, SearchStopsAtTheAngleLimit) {
  FollowerConfig c;
  c.search_max_s = 100;
  c.search_max_angle_rad = 1.0;
  Follower f(c);
  run(f, at(2.0, -0.5), 0.5);
  double turned = 0;
  FollowerOutput out;
  for (int i = 0; i < 1000 && out.state != FollowerState::kLost; ++i) {
    out = f.update({}, kDt, false);
    turned += std::abs(out.command.w_radps) * kDt;
  }
  EXPECT_EQ(out.state, FollowerState::kLost);
  EXPECT_NEAR(turned, 1.0, 0.1);
}

// A walker is followed once beyond the deadband (the robot, which may not back away, holds while they are
// closer: it sets off when they are about as far ahead as the speed-aware standoff keeps them).
TEST(Follower, DeadbandHoldsForAStanderButNotForAWalker) {
  FollowerConfig c;
  c.speed_aware_standoff = false;  // the plain PID, to check its command
  Follower f(c);
  FollowerOutput out = run(f, at(c.standoff_m + 0.05, 0.0, 0.0), 2.0);
  EXPECT_EQ(out.state, FollowerState::kHold);
  EXPECT_NEAR(out.command.v_mps, 0.0, 1e-9);
  out = run(f, at(c.standoff_m + 0.05, 0.0, 0.5), 2.0);  // walking, but not yet beyond the deadband
  EXPECT_EQ(out.state, FollowerState::kHold);
  out = run(f, at(c.standoff_m + 0.15, 0.0, 0.3), 2.0);  // the person walks on: follow at their pace
  EXPECT_EQ(out.state, FollowerState::kFollow);
  EXPECT_NEAR(out.command.v_mps, 0.3 + c.kp_range * 0.15, 0.05);
}

// A walker's estimated speed is noisy: a dip below standing speed for a tick or two must not make the robot
// brake into hold and set off again (it would fall behind at every start); standing for a while does.
TEST(Follower, AWalkerWhoseSpeedDipsIsStillFollowed) {
  FollowerConfig c;
  Follower f(c);
  const double range = c.standoff_m + 0.15;
  FollowerOutput out = run(f, at(range, 0.0, 0.5), 1.0);
  ASSERT_EQ(out.state, FollowerState::kFollow);
  for (int dip = 0; dip < 5; ++dip) {
    out = run(f, at(range, 0.0, 0.02), 0.1);  // a 0.1 s dip of the estimate
    EXPECT_EQ(out.state, FollowerState::kFollow) << "dip " << dip;
    out = run(f, at(range, 0.0, 0.5), 0.2);
    EXPECT_EQ(out.state, FollowerState::kFollow);
  }
  out = run(f, at(c.standoff_m + 0.05, 0.0, 0.02), 0.5);  // the person stops, the robot closes up
  EXPECT_EQ(out.state, FollowerState::kHold);
}

// A person standing at the standoff, seen with the noise of rendered ArUco frames (range ±3 cm, bearing
// ±0.03 rad, a speed estimate of 0.1-0.4 m/s): once settled the robot holds and its command is exactly zero.
// Without the hysteresis and dwell it flips between follow and hold every few ticks.
TEST(Follower, ANoisyStanderAtTheDeadbandEdgeIsHeldStill) {
  FollowerConfig c;
  Follower f(c);
  std::mt19937 rng(5);
  std::normal_distribution<double> n01(0, 1);
  std::uniform_real_distribution<double> heading(-M_PI, M_PI);
  auto noisy = [&] {
    const double speed = std::abs(0.25 + 0.1 * n01(rng)), dir = heading(rng);
    return TargetInput{.valid = true,
                       .age_s = 0.04,
                       .range_m = c.standoff_m + 0.03 * n01(rng),
                       .bearing_rad = 0.03 * n01(rng),
                       .vx_mps = speed * std::cos(dir),
                       .vy_mps = speed * std::sin(dir),
                       .position_sigma_m = 0.05};
  };
  for (int i = 0; i < 50; ++i) (void)f.update(noisy(), kDt, false);  // 1 s to settle
  int changes = 0;
  for (int i = 0; i < 500; ++i) {
    const FollowerOutput out = f.update(noisy(), kDt, false);
    changes += out.changed ? 1 : 0;
    EXPECT_EQ(out.command, (VelocityCommand{0, 0})) << "tick " << i;
  }
  EXPECT_EQ(changes, 0);
  EXPECT_EQ(f.state(), FollowerState::kHold);
}

TEST(Follower, TheStandoffGrowsWithAWalkersSpeedAndIsDForAStander) {
  FollowerConfig c;
  EXPECT_DOUBLE_EQ(aimed_distance_m(c, 0.0, 0.05), c.standoff_m);
  EXPECT_DOUBLE_EQ(aimed_distance_m(c, -0.5, 0.05), c.standoff_m) << "walking toward the robot";
  const double v = 0.6;
  EXPECT_NEAR(aimed_distance_m(c, v, 0.05),
              c.standoff_m + v * (0.05 + c.stop_reaction_s) + v * v / (2 * c.stop_decel_mps2), 1e-12);
  c.speed_aware_standoff = false;
  EXPECT_DOUBLE_EQ(aimed_distance_m(c, v, 0.05), c.standoff_m);
  // Following a steady walker, the robot keeps the longer distance and rests at d once they stand.
  FollowerConfig on;
  Follower f(on);
  (void)run(f, at(1.5, 0.0, 0.6), 3.0);
  EXPECT_GT(f.aimed_distance(), on.standoff_m + 0.15);
  (void)run(f, at(1.05, 0.0, 0.0), 2.0);
  EXPECT_DOUBLE_EQ(f.aimed_distance(), on.standoff_m);
  EXPECT_EQ(f.state(), FollowerState::kHold);
}

TEST(Follower, IntegralIsBounded) {
  FollowerConfig c;
  c.kp_range = 0;
  c.kd_range = 0;
  c.ki_range = 1.0;
  c.integral_limit = 0.2;
  c.velocity_feedforward = 0;
  Follower f(c);
  const FollowerOutput out = run(f, at(10.0, 0.0), 30.0);
  EXPECT_NEAR(out.command.v_mps, 0.2, 1e-6);
}

TEST(Follower, FeedForwardRemovesTheLagBehindAWalker) {
  FollowerConfig c;
  c.kp_range = 1.0;
  c.speed_aware_standoff = false;  // the plain PID: the feed-forward alone
  Follower with(c);
  c.velocity_feedforward = 0;
  Follower without(c);
  // just beyond the deadband, the person walking away at 0.5 m/s
  const double v_with = run(with, at(c.standoff_m + 0.15, 0.0, 0.5), 2.0).command.v_mps;
  const double v_without = run(without, at(c.standoff_m + 0.15, 0.0, 0.5), 2.0).command.v_mps;
  EXPECT_GT(v_with, v_without + 0.4);
}

TEST(Follower, SafetyStopAndBadInput) {
  Follower f(FollowerConfig{});
  run(f, at(3.0, 0.0), 2.0);
  FollowerOutput out = f.update(at(3.0, 0.0), kDt, true);
  EXPECT_EQ(out.state, FollowerState::kSafetyStop);
  EXPECT_TRUE(out.changed);
  out = f.update({true, 0.0, std::nan(""), 0, 0, 0}, kDt, false);
  EXPECT_TRUE(std::isfinite(out.command.v_mps));
  EXPECT_NE(out.state, FollowerState::kFollow);
  out = f.update(at(3.0, 0.0), -1.0, false);
  EXPECT_TRUE(std::isfinite(out.command.v_mps));
}

}  // namespace
}  // namespace followd::control
