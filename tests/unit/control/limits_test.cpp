// SPDX-License-Identifier: Apache-2.0
// The rate limiter: acceleration, deceleration and jerk bounds, no overshoot.
#include "control/limits.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace followd::control {
namespace {

TEST(RateLimiter, RespectsAccelerationJerkAndReachesTheTarget) {
  RateLimiter r(0.5, 1.0, 2.0);
  const double dt = 0.02;
  double v = 0, a = 0;
  for (int i = 0; i < 300; ++i) {
    const double next = r.step(0.6, dt);
    const double na = (next - v) / dt;
    EXPECT_LE(na, 0.5 + 1e-9);
    EXPECT_LE(std::abs(na - a), 2.0 * dt + 1e-9);
    EXPECT_LE(next, 0.6 + 1e-12);
    v = next;
    a = na;
  }
  EXPECT_DOUBLE_EQ(v, 0.6);
}

TEST(RateLimiter, SlowsDownWithTheDecelerationLimitAndBrakes) {
  RateLimiter r(0.5, 2.0, 100.0);
  r.reset(0.6);
  const double next = r.step(0.0, 0.02);
  EXPECT_NEAR(0.6 - next, 2.0 * 0.02, 1e-9);
  r.reset(0.6);
  EXPECT_NEAR(r.brake(0.0, 0.1, 3.0), 0.3, 1e-12);
  EXPECT_NEAR(r.brake(0.0, 0.2, 3.0), 0.0, 1e-12);
}

TEST(RateLimiter, NonFiniteTargetsAndTimesAreHarmless) {
  RateLimiter r(1, 1, 1);
  EXPECT_EQ(r.step(std::nan(""), 0.02), 0.0);
  EXPECT_EQ(r.step(1.0, std::nan("")), 0.0);
  EXPECT_EQ(r.step(1.0, -1.0), 0.0);
  EXPECT_EQ(finite_or_zero(INFINITY), 0.0);
}

}  // namespace
}  // namespace followd::control
