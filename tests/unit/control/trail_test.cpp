// SPDX-License-Identifier: Apache-2.0
// The person's trail: spaced points, dropped as the robot passes them, and the way along it.
#include "control/trail.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace followd::control {
namespace {

TEST(Trail, KeepsAPointEverySpacing) {
  Trail t;
  for (int i = 0; i <= 100; ++i) t.add(i * 0.01, 0.0);  // a metre in centimetre steps
  EXPECT_EQ(t.size(), 7u);                              // 0, 0.15, ..., 0.90 (give or take a step)
  EXPECT_NEAR(t.newest().x_m, 0.9, 0.011);
  EXPECT_NEAR(t.length_from(-1.0, 0.0), 1.9, 0.011);
}

TEST(Trail, TheRobotDropsWhatItPassed) {
  Trail t;
  // Round a corner: along x to (2, 0), then up y to (2, 2).
  for (int i = 0; i <= 20; ++i) t.add(i * 0.1, 0.0);
  for (int i = 1; i <= 20; ++i) t.add(2.0, i * 0.1);
  t.advance(0.0, 0.0);
  EXPECT_GT(t.next().x_m, 0.29);  // the points within reach are gone
  EXPECT_NEAR(t.next().y_m, 0.0, 1e-9);
  t.advance(1.5, 0.0);  // halfway along the first leg
  EXPECT_GT(t.next().x_m, 1.5);
  EXPECT_NEAR(t.length_from(1.5, 0.0), 0.5 + 2.0, 0.16);
  // Never skips the corner: short of it, the next point is the corner itself.
  t.advance(1.6, 0.0);
  EXPECT_NEAR(t.next().x_m, 2.0, 1e-9);
  EXPECT_NEAR(t.next().y_m, 0.0, 1e-9);
  t.advance(2.0, 1.0);
  EXPECT_GT(t.next().y_m, 1.0);
  EXPECT_NEAR(t.next().x_m, 2.0, 1e-9);
}

// What the robot reached (came within reach of) is counted; what it dropped from afar is not: a robot that
// stands while the person walks round it is near their path, not on it.
TEST(Trail, CountsThePointsTheRobotReached) {
  Trail t;
  for (int i = 0; i <= 20; ++i) t.add(i * 0.1, 0.0);  // points every 0.15 m from 0 to 2
  EXPECT_EQ(t.advance(0.0, 0.0), 2u);                 // 0 and 0.15 are within 0.3 m
  EXPECT_EQ(t.advance(0.0, 0.0), 0u);                 // nothing more within reach
  EXPECT_EQ(t.advance(1.0, 0.6), 0u);  // beside the path, 0.6 m off: some dropped, none reached
  EXPECT_EQ(t.advance(1.5, 0.0), 2u);  // back on it
}

TEST(Trail, SteersAtAPointAhead) {
  Trail t;
  for (int i = 0; i <= 10; ++i) t.add(i * 0.2, 0.0);  // 0, 0.2, ..., 2.0
  EXPECT_NEAR(t.ahead(0.0, 0.0, 0.45).x_m, 0.6, 1e-9);
  EXPECT_NEAR(t.ahead(-1.0, 0.0, 0.45).x_m, 0.0, 1e-9);  // the first point is far enough already
  EXPECT_NEAR(t.ahead(0.0, 0.0, 5.0).x_m, 2.0, 1e-9);    // shorter than asked: the newest
}

TEST(Trail, TheBendIsHowFarTheTrailAheadLeavesItsChord) {
  Trail t;
  EXPECT_DOUBLE_EQ(t.bend_to(1, 1), 0.0);
  // Round a corner: along x to (2, 0), then up y to (2, 2); the person at (2, 2).
  for (int i = 0; i <= 20; ++i) t.add(i * 0.1, 0.0);
  for (int i = 1; i <= 20; ++i) t.add(2.0, i * 0.1);
  EXPECT_NEAR(t.bend_to(2.0, 2.0), std::sqrt(2.0), 0.01);  // the corner, off the diagonal from (0, 0)
  // Past the corner, the trail ahead is straight, wherever the robot is.
  for (const double y : {0.0, 0.3, 0.6, 0.9}) t.advance(y == 0.0 ? 1.9 : 2.0, y);
  ASSERT_NEAR(t.next().x_m, 2.0, 1e-9);
  EXPECT_NEAR(t.bend_to(2.0, 2.0), 0.0, 1e-9);
  // Beside a straight trail, having cut the corner: the way to the next point is long, the bend none.
  Trail beside;
  for (int i = 0; i <= 20; ++i) beside.add(i * 0.1, 0.01 * ((i % 3) - 1));  // a wobble of a centimetre
  beside.advance(0.5, 0.4);
  EXPECT_GT(beside.length_from(0.5, 0.4) - std::hypot(1.5, 0.4), 0.25);
  EXPECT_LT(beside.bend_to(2.0, 0.0), 0.02);
  // A person off to the side of the trail's next point: the chord runs up to them, and the trail runs away
  // from it, its end the farthest.
  EXPECT_NEAR(beside.bend_to(beside.next().x_m, 1.0), 2.0 - beside.next().x_m, 0.02);
}

TEST(Trail, AFullTrailForgetsItsOldestPoints) {
  Trail t;
  for (std::size_t i = 0; i < Trail::kCapacity + 10; ++i) t.add(static_cast<double>(i), 0.0);
  EXPECT_EQ(t.size(), Trail::kCapacity);
  EXPECT_DOUBLE_EQ(t.next().x_m, 10.0);
  EXPECT_DOUBLE_EQ(t.newest().x_m, static_cast<double>(Trail::kCapacity + 9));
}

TEST(Trail, IgnoresPointsThatAreNotNumbers) {
  Trail t;
  t.add(std::nan(""), 0.0);
  t.add(0.0, std::numeric_limits<double>::infinity());
  EXPECT_TRUE(t.empty());
  t.advance(0, 0);
  EXPECT_DOUBLE_EQ(t.length_from(1, 1), 0.0);
}

}  // namespace
}  // namespace followd::control
