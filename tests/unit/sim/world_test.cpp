// SPDX-License-Identifier: Apache-2.0
// The world's bodies: what rays meet, which lines of sight are blocked, what the robot touches, and what the
// lidar reads through a crowd and a wall.
#include "sim/world.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/simulated_devices.hpp"
#include "world_fixtures.hpp"

namespace followd::sim {
namespace {

using test::standing;
using test::stranger;

TEST(World, TheLidarMeetsTheTargetsChestAsBefore) {
  const World w(standing(2.0, 0.0));
  // The torso stands behind the chest, its front kChestGapM behind the beacon.
  EXPECT_NEAR(forward_lidar_range_m(w, 1.0, {}), 2.0 + kChestGapM, 1e-3);
  // Off the beam's axis by more than the torso: the open room.
  EXPECT_DOUBLE_EQ(forward_lidar_range_m(w, 1.0, {0, 0, 0.5}), kLidarOpenRangeM);
  // Facing away: nothing.
  EXPECT_DOUBLE_EQ(forward_lidar_range_m(w, 1.0, {0, 0, M_PI}), kLidarOpenRangeM);
}

TEST(World, TheLidarSeesAStrangerInFrontOfTheTarget) {
  Scenario s = standing(3.0, 0.0);
  s.people.push_back(stranger(1.5, 0.05));
  const World w(s);
  EXPECT_NEAR(forward_lidar_range_m(w, 1.0, {}), 1.5 + kChestGapM, 0.02);
}

TEST(World, AWallStopsTheLidarAndTheLineOfSight) {
  Scenario s = standing(4.0, 0.0);
  s.walls.push_back({{{2.0, -1.0}, {2.0, 1.0}}});
  const World w(s);
  EXPECT_NEAR(forward_lidar_range_m(w, 1.0, {}), 2.0, 1e-9);
  const Eigen::Vector2d robot(0, 0);
  EXPECT_TRUE(w.blocked({0, 0, 0.45}, {4.0, 0, kChestHeightM}, 1.0, robot, 0));
  // Over the wall's top: a lamp high above the far side is hidden only where the ray is below 2.5 m.
  EXPECT_FALSE(w.blocked({0, 0, 0.45}, {4.0, 0, 10.0}, 1.0, robot));
  // Beside the wall's end: clear.
  EXPECT_FALSE(w.blocked({0, 0, 0.45}, {4.0, 3.0, kChestHeightM}, 1.0, robot, 0));
}

TEST(World, APersonsOwnBodyDoesNotHideWhatTheyWear) {
  const World w(standing(2.0, 0.5));
  const Eigen::Vector2d robot(0, 0);
  EXPECT_FALSE(w.blocked({0.1, 0, 0.45}, {2.0, 0.5, kChestHeightM}, 1.0, robot, 0));
  // But it hides what stands behind them, up to their height only.
  EXPECT_TRUE(w.blocked({0.1, 0, 0.45}, {4.0, 1.0, kChestHeightM}, 1.0, robot));
  EXPECT_FALSE(w.blocked({0.1, 0, 0.45}, {4.0, 1.0, 6.0}, 1.0, robot));
}

TEST(World, ARoundPillarAndAPolygonPillarBlock) {
  Scenario s = standing(6.0, 0.0);
  Pillar round;
  round.points = {{3.0, 0.0}};
  round.radius_m = 0.3;
  s.pillars.push_back(round);
  s.pillars.push_back({{{3.0, 2.0}, {3.5, 2.0}, {3.5, 2.5}, {3.0, 2.5}}, 0});
  const World w(s);
  const Eigen::Vector2d robot(0, 0);
  EXPECT_NEAR(forward_lidar_range_m(w, 1.0, {}), 2.7, 1e-6);
  const Hit h = w.cast({0, 2.25, 0.3}, {1, 0, 0}, 1.0, robot, 20);
  EXPECT_EQ(h.what, Hit::kWall);
  EXPECT_NEAR(h.distance_m, 3.0, 1e-9);
  EXPECT_FALSE(w.blocked({0, 1.0, 0.45}, {6.0, 1.0, 1.1}, 1.0, robot, 0));
}

TEST(World, TheRobotTouchesWhatItsRoundBodyReaches) {
  Scenario s = standing(5.0, 0.0);
  s.walls.push_back({{{1.0, -1.0}, {1.0, 1.0}}});
  const World w(s);
  const World::Clearance far = w.clearance({0.5, 0.0, 0.0}, 1.0);
  EXPECT_NEAR(far.gap_m, 0.5 - kRobotRadiusM, 1e-9);
  EXPECT_EQ(far.what, Hit::kWall);
  EXPECT_NEAR(far.direction_rad, 0.0, 1e-9);
  const World::Clearance touching = w.clearance({1.0 - kRobotRadiusM + 0.01, 0.3, 0.0}, 1.0);
  EXPECT_LT(touching.gap_m, 0);
  // A person: the gap is to their torso, which stands behind their chest.
  const World::Clearance person = w.clearance({4.0, 0.0, 0.0}, 1.0);
  EXPECT_EQ(person.what, 0);
  EXPECT_NEAR(person.gap_m, 1.0 + kChestGapM - kRobotRadiusM, 1e-9);
}

// The base is opened, and its sensors read, before the robot's t0: until then the world stands at its start,
// whatever the clock reads. (Timed from the clock's zero instead, a person whose path crosses the robot's
// start stood on it, and the simulated base's bumper pressed, on a machine up at the wrong moment.)
TEST(World, TheSimulatedBaseMeetsTheWorldAsItStartsUntilTheRobotBegins) {
  Scenario s = standing(-1.0, 0.0);
  s.path.push_back({1.1, 0.0, 0.5, 0});  // through the robot's start: at it 2 s in
  SimulatedDevices devices(Config{}, s, 1, Stepping::kRealTime, monotonic_now_ns);
  const auto& clearance = devices.base_options().clearance;
  ASSERT_TRUE(clearance);
  const kobuki::Pose2d origin{0, 0, 0};
  double toward = 0;
  const TimeNs two_s = 2 * kNsPerSecond;
  for (const TimeNs now : {TimeNs{0}, two_s, 1000 * kNsPerSecond + two_s}) {
    EXPECT_NEAR(clearance(origin, now, toward), 1.0 + kChestGapM - kRobotRadiusM, 1e-3) << now;
    EXPECT_NEAR(std::abs(toward), M_PI, 1e-9);
  }
  Mailbox<kobuki::KobukiSnapshot> base;
  devices.begin(1000 * kNsPerSecond, base);
  EXPECT_LT(clearance(origin, 1000 * kNsPerSecond + two_s, toward), 0);
  EXPECT_NEAR(clearance(origin, 1000 * kNsPerSecond, toward), 1.0 + kChestGapM - kRobotRadiusM, 1e-3);
}

TEST(World, EveryPersonWalksTheirOwnPath) {
  Scenario s = standing(2.0, 0.0);
  Person p = stranger(0.0, 3.0, "ir");
  p.path.push_back({0.0, -3.0, 1.2, 0});
  s.people.push_back(p);
  const World w(s);
  ASSERT_EQ(w.people(), 2u);
  EXPECT_EQ(w.wears(1), "ir");
  EXPECT_EQ(w.name(1), "stranger");
  EXPECT_NEAR(w.chest(1, 0.0).y(), 3.0, 1e-3);  // the first sample is one step on
  EXPECT_LT(w.chest(1, 4.0).y(), 0.0);
  EXPECT_NEAR(w.chest(0, 4.0).x(), 2.0, 1e-9);
  // The target leaves the world when gone; the others stay.
  s.gone_at_s = 2.0;
  const World g(s);
  EXPECT_FALSE(g.present(0, 3.0));
  EXPECT_TRUE(g.present(1, 3.0));
  EXPECT_DOUBLE_EQ(forward_lidar_range_m(g, 3.0, {}), kLidarOpenRangeM);
}

// A fleet: each robot sees the scenario from where it starts, follows its own person, and the other robots
// are bodies in its world, as low as a robot is (the lidar meets them; a line of sight to a chest passes
// over them), and the robot's round body touches them.
TEST(World, AFleetsRobotsEachSeeTheWorldFromTheirStartAndAreBodiesToEachOther) {
  Scenario fleet;
  fleet.duration_s = 10;
  Person alice = stranger(1.1, -0.7, "both");
  alice.name = "alice";
  alice.blink_period_s = 0.5;
  alice.marker_id = 7;
  Person bob = stranger(12.9, 0.7, "ir");
  bob.name = "bob";
  bob.blink_period_s = 0.7;
  fleet.people = {alice, bob};
  fleet.walls.push_back({{{-2.0, 1.8}, {16.0, 1.8}}});
  fleet.robots = {{"east", 0.0, -0.7, 0.0, "alice", {}},
                  {"west", 14.0, 0.7, M_PI, "bob", {"follower.standoff_m=1.2"}}};
  const Scenario east = fleet_view(fleet, 0), west = fleet_view(fleet, 1);
  EXPECT_EQ(east.target_name, "alice");
  EXPECT_EQ(west.target_name, "bob");
  EXPECT_EQ(west.target, "ir");
  EXPECT_NEAR(east.start_x_m, 1.1, 1e-9);
  EXPECT_NEAR(east.start_y_m, 0.0, 1e-9);
  // West faces -x from (14, 0.7): bob stands 1.1 m ahead of it, alice 12.9 m ahead and 1.4 m to its left...
  EXPECT_NEAR(west.start_x_m, 1.1, 1e-9);
  EXPECT_NEAR(west.start_y_m, 0.0, 1e-9);
  ASSERT_EQ(west.people.size(), 1u);
  EXPECT_NEAR(west.people[0].start_x_m, 12.9, 1e-9);
  EXPECT_NEAR(west.people[0].start_y_m, 1.4, 1e-9);
  // ...and the wall at y = 1.8 lies 1.1 m to its right.
  EXPECT_NEAR(west.walls[0].points[0].second, -1.1, 1e-9);
  // Each person's code and marker are their own in every view, on one phase.
  const World we(east), ww(west);
  BeaconConfig robot_beacon;
  robot_beacon.blink_period_s = 0.0;  // a robot configured otherwise does not change what alice wears
  EXPECT_DOUBLE_EQ(we.beacon_code(0, robot_beacon).period_s, 0.5);
  EXPECT_DOUBLE_EQ(ww.beacon_code(1, robot_beacon).period_s, 0.5);
  EXPECT_DOUBLE_EQ(we.beacon_code(0, robot_beacon).phase_s, ww.beacon_code(1, robot_beacon).phase_s);
  EXPECT_DOUBLE_EQ(we.beacon_code(1, robot_beacon).phase_s, ww.beacon_code(0, robot_beacon).phase_s);
  EXPECT_EQ(we.marker_id(0, 3), 7);
  EXPECT_EQ(ww.marker_id(1, 3), 7);
  EXPECT_EQ(ww.marker_id(0, 3), 3) << "bob has no marker id of his own: the robot's";
  const std::vector<std::string> west_set = fleet_overrides(fleet, 1);
  EXPECT_EQ(west_set.front(), "beacon.blink_period_s=0.7");
  EXPECT_EQ(west_set.back(), "follower.standoff_m=1.2");

  // The other robot as a body: alone, no robot; with west 2 m behind east, east's lidar meets it.
  World a(east), b(west);
  EXPECT_DOUBLE_EQ(forward_lidar_range_m(a, 0.0, {0, 0, M_PI}), kLidarOpenRangeM);
  FleetBodies bodies(2);
  a.join_fleet(&bodies, 0);
  b.join_fleet(&bodies, 1);
  bodies.set(0, a.to_fleet({}));
  bodies.set(1, {-2.0, -0.7, 0.0});
  ASSERT_EQ(a.other_robots().size(), 1u);
  EXPECT_NEAR(a.other_robots()[0].x(), -2.0, 1e-9);
  EXPECT_NEAR(a.other_robots()[0].y(), 0.0, 1e-9);
  ASSERT_EQ(b.other_robots().size(), 1u);
  EXPECT_NEAR(b.other_robots()[0].x(), 14.0, 1e-9) << "east, seen from west's start";
  EXPECT_NEAR(b.other_robots()[0].y(), 1.4, 1e-9);
  EXPECT_NEAR(forward_lidar_range_m(a, 0.0, {0, 0, M_PI}), 2.0 - kRobotRadiusM, 1e-6);
  // Low: a camera's line of sight over it to a chest beyond is clear; one below its top is not.
  EXPECT_FALSE(a.blocked({0, 0, 0.45}, {-4.0, 0, kChestHeightM}, 0.0, {0, 0}));
  EXPECT_TRUE(a.blocked({0, 0, 0.3}, {-4.0, 0, 0.3}, 0.0, {0, 0}));
  const World::Frame f = a.frame(0.0, {0, 0});
  EXPECT_EQ(f.cast({0, 0, 0.3}, {-1, 0, 0}, 10.0).what, Hit::kRobot);
  ASSERT_EQ(f.robots().size(), 1u);
  // Touching: the round bodies meet.
  bodies.set(1, {-2.0 * kRobotRadiusM - 0.01, -0.7, 0.0});
  const World::Clearance c = a.clearance({}, 0.0);
  EXPECT_EQ(c.what, Hit::kRobot);
  EXPECT_NEAR(c.gap_m, 0.01, 1e-9);
}

}  // namespace
}  // namespace followd::sim
