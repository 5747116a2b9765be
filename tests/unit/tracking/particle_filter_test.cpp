// SPDX-License-Identifier: Apache-2.0
// The target tracker: confirmation, motion, late frames, the beacon's mirror ambiguity, distractors, loss.
#include "tracking/particle_filter.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>

namespace followd::tracking {
namespace {

constexpr TimeNs kTick = 20 * kNsPerMs;

TrackerConfig test_config() {
  TrackerConfig c;
  c.seed = 42;
  return c;
}

TargetObservation obs_at(TimeNs stamp, double x, double y, CameraId cam = CameraId::kFront) {
  TargetObservation o;
  o.stamp_ns = stamp;
  o.camera = cam;
  o.count = 1;
  o.candidates[0] = {static_cast<float>(x), static_cast<float>(y), 0.5f};
  return o;
}

/// Runs `seconds` of ticks with the robot standing at the origin and a target at (x(t), y(t)) in view.
template <class Path>
void run(TargetTracker& t, TimeNs& now, double seconds, Path path, const RobotPose& robot = {}) {
  for (int i = 0; i < static_cast<int>(seconds / 0.02); ++i) {
    now += kTick;
    t.predict(now, robot);
    const auto [x, y] = path(ns_to_s(now));
    t.update(obs_at(now, x, y));
  }
}

TEST(Tracker, ConfirmsAfterConsistentObservations) {
  TargetTracker t(test_config());
  TimeNs now = kNsPerSecond;
  t.predict(now, {});
  EXPECT_EQ(t.estimate().state, TrackState::kNone);
  t.update(obs_at(now, 2.0, 0.5));
  EXPECT_EQ(t.estimate().state, TrackState::kTentative);
  for (int i = 0; i < 2; ++i) {
    now += kTick;
    t.predict(now, {});
    t.update(obs_at(now, 2.0, 0.5));
  }
  ASSERT_TRUE(t.estimate().valid());
  run(t, now, 1.0, [](double) { return std::pair{2.0, 0.5}; });
  const TrackEstimate e = t.estimate();
  EXPECT_NEAR(e.x_m, 2.0, 0.05);
  EXPECT_NEAR(e.y_m, 0.5, 0.05);
  EXPECT_NEAR(e.range_m, std::hypot(2.0, 0.5), 0.05);
  EXPECT_NEAR(e.bearing_rad, std::atan2(0.5, 2.0), 0.03);
  EXPECT_GT(e.confidence, 0.5);
}

TEST(Tracker, FollowsAMovingTargetAndEstimatesItsVelocity) {
  TargetTracker t(test_config());
  TimeNs now = kNsPerSecond;
  auto path = [](double s) { return std::pair{1.0 + 0.6 * s, 0.2}; };
  run(t, now, 3.0, path);
  // The estimate over the next second: position error and the mean velocity (one sample is noisy by design:
  // the velocity process noise lets the filter follow a person who changes pace).
  double vx = 0, vy = 0, worst = 0;
  const int n = 50;
  for (int i = 0; i < n; ++i) {
    run(t, now, 0.02, path);
    const TrackEstimate e = t.estimate();
    worst = std::max(worst, std::abs(e.x_m - path(ns_to_s(now)).first));
    vx += e.vx_mps / n;
    vy += e.vy_mps / n;
  }
  EXPECT_LT(worst, 0.08);
  EXPECT_NEAR(vx, 0.6, 0.1);
  EXPECT_NEAR(vy, 0.0, 0.1);
}

TEST(Tracker, RobotMotionIsCompensatedThroughOdometry) {
  TargetTracker t(test_config());
  TimeNs now = kNsPerSecond;
  // A target standing still at (3, 0) in the odometry frame while the robot drives toward it and turns.
  RobotPose robot;
  for (int i = 0; i < 150; ++i) {
    now += kTick;
    robot.x_m += 0.01;
    robot.yaw_rad += 0.004;
    t.predict(now, robot);
    const double dx = 3.0 - robot.x_m, dy = 0.0 - robot.y_m;
    const double c = std::cos(robot.yaw_rad), s = std::sin(robot.yaw_rad);
    t.update(obs_at(now, c * dx + s * dy, -s * dx + c * dy));
  }
  const TrackEstimate e = t.estimate();
  EXPECT_NEAR(e.range_m, 3.0 - robot.x_m, 0.05);
  EXPECT_NEAR(e.bearing_rad, -robot.yaw_rad, 0.03);
  EXPECT_NEAR(std::hypot(e.vx_mps, e.vy_mps), 0.0, 0.15);  // the target itself does not move
}

TEST(Tracker, LateFrameDoesNotPullTheEstimateBackwards) {
  // A person crossing in front of the robot at 1 m/s, 2 m away.
  auto path = [](double s) { return std::pair{2.0, -2.0 + 1.0 * s}; };
  auto late_frames = [&](TargetTracker& t, TimeNs now, bool stamped) {
    const TimeNs late = now - 200 * kNsPerMs;  // captured 200 ms ago, arriving now
    const auto [x, y] = path(ns_to_s(late));
    for (int i = 0; i < 5; ++i) t.update(obs_at(stamped ? late : now, x, y));
  };
  TargetTracker t(test_config());
  TimeNs now = kNsPerSecond;
  run(t, now, 3.0, path);
  const double before = t.estimate().y_m;
  late_frames(t, now, true);
  EXPECT_NEAR(t.estimate().y_m, before, 0.03);
  // The same frames treated as if captured now drag the estimate back toward where the person was.
  TargetTracker naive(test_config());
  TimeNs now2 = kNsPerSecond;
  run(naive, now2, 3.0, path);
  late_frames(naive, now2, false);
  EXPECT_LT(naive.estimate().y_m, before - 0.08);
}

TEST(Tracker, MirrorSolutionDoesNotCaptureTheTrack) {
  TargetTracker t(test_config());
  TimeNs now = kNsPerSecond;
  run(t, now, 1.0, [](double) { return std::pair{2.0, 0.0}; });
  ASSERT_NEAR(t.estimate().x_m, 2.0, 0.05);
  // Now every frame has two solutions, and the wrong one (0.6 m farther, slightly to the side) comes first
  // with the smaller reprojection error, as a mirrored isosceles triangle can.
  for (int i = 0; i < 100; ++i) {
    now += kTick;
    t.predict(now, {});
    TargetObservation o = obs_at(now, 2.6, 0.3);
    o.count = 2;
    o.candidates[0].reprojection_px = 0.3f;
    o.candidates[1] = {2.0f, 0.0f, 0.4f};
    t.update(o);
  }
  EXPECT_NEAR(t.estimate().x_m, 2.0, 0.05);
  EXPECT_NEAR(t.estimate().y_m, 0.0, 0.05);
}

TEST(Tracker, DistractorIsRejectedWhileThePersonIsSeen) {
  TargetTracker t(test_config());
  TimeNs now = kNsPerSecond;
  run(t, now, 1.0, [](double) { return std::pair{1.5, 0.0}; });
  for (int i = 0; i < 100; ++i) {
    now += kTick;
    t.predict(now, {});
    t.update(obs_at(now, 1.5, 0.0));
    t.update(obs_at(now, 3.0, -1.5));  // a reflection or a second marker in every frame
  }
  EXPECT_NEAR(t.estimate().x_m, 1.5, 0.05);
  EXPECT_EQ(t.estimate().replaced, 0u);
  EXPECT_GT(t.estimate().rejected, 50u);
}

// Acquisition with a lamp in view: the person (near, in front) and the lamp are observed alternately, and
// now and then a frame of the person is dropped. The lamp, seen twice in a row then, must not win.
TEST(Tracker, AcquiresTheNearerSourceWhenTwoAlternate) {
  TargetTracker t(test_config());
  TimeNs now = kNsPerSecond;
  for (int frame = 0; frame < 60; ++frame) {
    now += kTick;
    t.predict(now, {});
    if (frame % 7 != 3) t.update(obs_at(now, 1.1, 0.0));  // the person; every 7th frame dropped
    t.update(obs_at(now, 4.0, -1.5));                     // the lamp
  }
  ASSERT_TRUE(t.estimate().valid());
  EXPECT_NEAR(t.estimate().x_m, 1.1, 0.1);
  EXPECT_NEAR(t.estimate().y_m, 0.0, 0.1);
}

TEST(Tracker, UnsupportedTrackIsReplacedByAConfirmedNewTarget) {
  TargetTracker t(test_config());
  TimeNs now = kNsPerSecond;
  run(t, now, 1.0, [](double) { return std::pair{1.5, 0.0}; });
  run(t, now, 0.3, [](double) { return std::pair{3.0, -1.5}; });
  EXPECT_EQ(t.estimate().replaced, 1u);
  EXPECT_NEAR(t.estimate().x_m, 3.0, 0.1);
}

// Two people walk side by side, 0.8 m apart (inside the gate), both wearing a beacon: every frame shows both.
// The track stays on the one it has; applied one after the other, each frame would pull it toward the other.
TEST(Tracker, SideBySideFramesKeepTheTrackOnItsPerson) {
  TargetTracker t(test_config());
  TimeNs now = kNsPerSecond;
  std::uint64_t seq = 0;
  for (int i = 0; i < 400; ++i) {  // 8 s at 0.5 m/s
    now += kTick;
    const double x = 1.5 + 0.5 * ns_to_s(now - kNsPerSecond);
    t.predict(now, {x - 1.5, 0.0, 0.0});  // the robot keeps 1.5 m behind
    std::array<TargetObservation, 2> frame = {obs_at(now, 1.5, 0.8), obs_at(now, 1.5, 0.0)};
    for (TargetObservation& o : frame) o.frame_seq = seq;
    ++seq;
    // Now and then a frame misses the person: only the companion is in it.
    t.update_frame(frame.data(), i % 9 == 4 ? 1 : 2);
  }
  ASSERT_TRUE(t.estimate().valid());
  EXPECT_NEAR(t.estimate().y_m, 0.0, 0.1);
  EXPECT_NEAR(t.estimate().x_m, 1.5, 0.15);
  EXPECT_EQ(t.estimate().replaced, 0u);
}

// Acquisition with two beacons in one frame: the nearer person is the one acquired, whichever comes first.
TEST(Tracker, AFrameWithTwoBeaconsAcquiresTheNearer) {
  TargetTracker t(test_config());
  TimeNs now = kNsPerSecond;
  for (std::uint64_t seq = 0; seq < 10; ++seq) {
    now += kTick;
    t.predict(now, {});
    std::array<TargetObservation, 2> frame = {obs_at(now, 1.1, 0.8), obs_at(now, 1.1, 0.0)};
    for (TargetObservation& o : frame) o.frame_seq = seq;
    t.update_frame(frame.data(), frame.size());
  }
  ASSERT_TRUE(t.estimate().valid());
  EXPECT_NEAR(t.estimate().y_m, 0.0, 0.1);
}

// A track seen a moment ago is not given up for another person in view (three frames of the person missed):
// only one unseen for a while is.
TEST(Tracker, ATrackSeenAMomentAgoIsNotReplaced) {
  TargetTracker t(test_config());
  TimeNs now = kNsPerSecond;
  run(t, now, 1.0, [](double) { return std::pair{1.5, 0.0}; });
  for (int gap = 0; gap < 20; ++gap) {
    for (int i = 0; i < 5; ++i) {  // 0.1 s of the other person alone
      now += kTick;
      t.predict(now, {});
      t.update(obs_at(now, 1.5, -2.5, CameraId::kRear));
    }
    run(t, now, 0.1, [](double) { return std::pair{1.5, 0.0}; });
  }
  EXPECT_EQ(t.estimate().replaced, 0u);
  EXPECT_NEAR(t.estimate().y_m, 0.0, 0.1);
}

TEST(Tracker, LostAfterStalenessAndRelocksNearby) {
  TrackerConfig c = test_config();
  c.lost_after_s = 0.5;
  TargetTracker t(c);
  TimeNs now = kNsPerSecond;
  run(t, now, 1.0, [](double) { return std::pair{2.0, 0.0}; });
  for (int i = 0; i < 30; ++i) {
    now += kTick;
    t.predict(now, {});
  }
  EXPECT_EQ(t.estimate().state, TrackState::kLost);
  EXPECT_FALSE(t.estimate().valid());
  now += kTick;
  t.predict(now, {});
  t.update(obs_at(now, 2.1, 0.1));  // one observation near the lost track re-locks it
  EXPECT_TRUE(t.estimate().valid());
}

// An occluded beacon: while the forward lidar sees the person at the predicted range, the track holds
// (tracker.lidar_hold_s) and stays with the walking person; a return from something else (a wall behind
// where the person was) does not hold it.
TEST(Tracker, TheLidarHoldsAnOccludedTrackOnlyWhileItSeesThePerson) {
  for (const bool person_in_beam : {true, false}) {
    TargetTracker t(test_config());
    TimeNs now = kNsPerSecond;
    auto walker = [](double ts) { return std::pair{1.0 + 0.5 * (ts - 1.0), 0.0}; };
    run(t, now, 2.0, walker);
    ASSERT_TRUE(t.estimate().valid());
    for (int i = 0; i < static_cast<int>(1.5 / 0.02); ++i) {  // 1.5 s without a camera observation
      now += kTick;
      t.predict(now, {});
      const double x = walker(ns_to_s(now)).first;
      t.update_lidar(now, person_in_beam ? x : 8.0);
    }
    const TrackEstimate e = t.estimate();
    if (person_in_beam) {
      ASSERT_TRUE(e.valid()) << "the lidar saw the person all along";
      EXPECT_NEAR(e.x_m, walker(ns_to_s(now)).first, 0.15);
      EXPECT_NEAR(e.y_m, 0.0, 0.2);
      EXPECT_LT(ns_to_s(now - e.supported_ns), 0.05);
      EXPECT_GT(ns_to_s(now - e.last_update_ns), 1.4) << "no camera observation counts as one";
    } else {
      EXPECT_FALSE(e.valid()) << "a wall behind the person's place does not hold the track";
    }
  }
}

// A person who vanishes in the beam: the lidar sees past where the track stands and no camera sees them, so
// the track is lost after tracker.lidar_refute_s instead of coasting until tracker.lost_after_s. While a
// camera still sees the person (the beam misses them), or the track lies off the beam's axis, the lidar
// decides nothing.
TEST(Tracker, TheLidarSeeingPastAnUnseenTrackLosesItAtOnce) {
  auto lost_after = [](double y, bool camera_sees, double refute_s = TrackerConfig{}.lidar_refute_s) {
    TrackerConfig config = test_config();
    config.lidar_refute_s = refute_s;
    TargetTracker t(config);
    TimeNs now = kNsPerSecond;
    run(t, now, 2.0, [y](double) { return std::pair{1.2, y}; });
    EXPECT_TRUE(t.estimate().valid());
    const TimeNs from = now;
    for (int i = 0; i < 50; ++i) {
      now += kTick;
      t.predict(now, {});
      if (!t.estimate().valid()) return ns_to_s(now - from);
      if (camera_sees) t.update(obs_at(now, 1.2, y));
      t.update_lidar(now, 8.0);  // the wall behind
    }
    return 1e9;
  };
  EXPECT_LE(lost_after(0.0, false), 0.07) << "gone from the beam's axis";
  EXPECT_EQ(lost_after(0.0, true), 1e9) << "a camera still sees the person";
  EXPECT_GT(lost_after(0.13, false), 0.5) << "off the axis the beam may miss a person who is there";
  EXPECT_GT(lost_after(0.0, false, 0.0), 0.5) << "tracker.lidar_refute_s: 0 turns it off";
}

TEST(Tracker, RearCameraObservationAndLidar) {
  TargetTracker t(test_config());
  TimeNs now = kNsPerSecond;
  for (int i = 0; i < 50; ++i) {
    now += kTick;
    t.predict(now, {});
    t.update(obs_at(now, -2.0, 0.1, CameraId::kRear));
  }
  EXPECT_NEAR(std::abs(t.estimate().bearing_rad), std::numbers::pi - 0.05, 0.05);
  EXPECT_EQ(t.estimate().last_camera, CameraId::kRear);

  TargetTracker ahead(test_config());
  TimeNs n2 = kNsPerSecond;
  run(ahead, n2, 0.5, [](double) { return std::pair{2.0, 0.0}; });
  const double sigma = ahead.estimate().position_sigma_m;
  for (int i = 0; i < 10; ++i) ahead.update_lidar(n2, 2.0);
  EXPECT_LT(ahead.estimate().position_sigma_m, sigma);
}

TEST(Tracker, BadInputIsIgnored) {
  TargetTracker t(test_config());
  TimeNs now = kNsPerSecond;
  run(t, now, 0.5, [](double) { return std::pair{2.0, 0.0}; });
  const TrackEstimate before = t.estimate();
  t.update(obs_at(now, std::nan(""), 0.0));
  t.update(obs_at(now, INFINITY, 0.0));
  TargetObservation none = obs_at(now, 1, 1);
  none.count = 0;
  t.update(none);
  t.predict(now - kNsPerSecond, {});  // time going backwards
  t.predict(now, {std::nan(""), 0, 0});
  EXPECT_DOUBLE_EQ(t.estimate().x_m, before.x_m);
  EXPECT_TRUE(t.estimate().valid());
}

TEST(PoseHistory, InterpolatesAndClamps) {
  PoseHistory h;
  h.push(100, {0, 0, 0});
  h.push(200, {1, 2, 0.2});
  EXPECT_NEAR(h.at(150).x_m, 0.5, 1e-12);
  EXPECT_NEAR(h.at(150).yaw_rad, 0.1, 1e-12);
  EXPECT_NEAR(h.at(50).x_m, 0.0, 1e-12);
  EXPECT_NEAR(h.at(500).y_m, 2.0, 1e-12);
}

}  // namespace
}  // namespace followd::tracking
