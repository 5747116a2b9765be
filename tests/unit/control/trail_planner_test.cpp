// SPDX-License-Identifier: Apache-2.0
// The trail planner's transitions, one by one.
#include "control/trail_planner.hpp"

#include <gtest/gtest.h>

#include <string>

namespace followd::control {
namespace {

TrailSituation in_view() {
  TrailSituation s;
  s.fresh = true;
  return s;
}

TEST(TrailPlanner, StartsDirectAndStaysDirectInTheOpen) {
  TrailPlanner p;
  EXPECT_EQ(p.mode(), TrailMode::kDirect);
  EXPECT_EQ(p.update(in_view()), TrailMode::kDirect);
  EXPECT_FALSE(p.changed());
  // A bent trail in the open, with no sharp turn ahead of a robot on it, is no reason either.
  TrailSituation s = in_view();
  s.bent = true;
  EXPECT_EQ(p.update(s), TrailMode::kDirect);
}

TEST(TrailPlanner, BlockedDrivesTheTrailExactlyUntilTheLineIsClearForASecond) {
  TrailPlanner p;
  TrailSituation s = in_view();
  s.blocked = s.blocked_recently = true;
  s.bent = true;
  EXPECT_EQ(p.update(s), TrailMode::kBlocked);
  EXPECT_TRUE(p.changed());
  EXPECT_STREQ(p.reason(), "something stands between the robot and the person");
  s.blocked = false;  // still within the second
  EXPECT_EQ(p.update(s), TrailMode::kBlocked);
  EXPECT_FALSE(p.changed());
  s.blocked_recently = false;  // the person walked round it: the trail is still longer than the line
  s.among_obstacles = true;
  EXPECT_EQ(p.update(s), TrailMode::kAlongTrail);
  EXPECT_TRUE(p.changed());
  s.bent = false;  // back on the straight line
  EXPECT_EQ(p.update(s), TrailMode::kDirect);
  EXPECT_STREQ(p.reason(), "back on the straight line to the person");
}

TEST(TrailPlanner, OutOfSightRoundSomethingDrivesTheTrailToItsEnd) {
  TrailPlanner p;
  TrailSituation s;
  s.unseen = true;
  s.bent = true;
  EXPECT_EQ(p.update(s), TrailMode::kDirect);  // open ground: nothing the person went round
  s.among_obstacles = true;
  EXPECT_EQ(p.update(s), TrailMode::kAlongTrail);
  EXPECT_NE(std::string(p.reason()).find("out of sight round something"), std::string::npos) << p.reason();
  s.bent = s.among_obstacles = false;  // driving on it, it stays until the person is seen or long gone
  EXPECT_EQ(p.update(s), TrailMode::kAlongTrail);
  s.unseen = false;  // out of sight longer than follower.trail_max_s
  EXPECT_EQ(p.update(s), TrailMode::kDirect);
  EXPECT_STREQ(p.reason(), "the person is out of sight too long");
}

TEST(TrailPlanner, ASharpTurnIsTakenOnlyByARobotOnTheTrailWhoseTurnWasWalkedOn) {
  TrailPlanner p;
  TrailSituation s = in_view();
  s.bent = s.sharp = true;
  s.on_trail = true;
  s.walked_on = false;  // the person stopped, then set off another way
  EXPECT_EQ(p.update(s), TrailMode::kDirect);
  s.on_trail = false;
  s.walked_on = true;  // a robot that cut the corner, beside the path
  EXPECT_EQ(p.update(s), TrailMode::kDirect);
  s.on_trail = true;
  EXPECT_EQ(p.update(s), TrailMode::kAlongTrail);
  EXPECT_STREQ(p.reason(), "the person's path turns sharply ahead");
  p.reset();
  EXPECT_EQ(p.mode(), TrailMode::kDirect);
}

}  // namespace
}  // namespace followd::control
