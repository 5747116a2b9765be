// SPDX-License-Identifier: Apache-2.0
// Deterministic closed loop without rendering: the control tick's pipeline, a point-mass person walking
// scripted paths and a differential-drive robot with motor lag. Detections come from the person's true
// position with noise, latency, dropped frames and the cameras' fields of view.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <numbers>
#include <random>
#include <vector>

#include "runtime/follow_pipeline.hpp"

namespace followd {
namespace {

using control::FollowerState;

struct Waypoint {
  double x, y, speed;  // walk to (x, y) at speed; speed 0 = stand there for `pause_s`
  double pause_s = 0;
};

/// A person walking a polyline in the world frame.
class Person {
 public:
  Person(double x, double y, std::vector<Waypoint> path) : x_(x), y_(y), path_(std::move(path)) {}
  void step(double dt) {
    walking_ = false;
    if (next_ >= path_.size()) return;
    const Waypoint& w = path_[next_];
    if (w.speed <= 0) {
      speed_ = 0;
      paused_ += dt;
      if (paused_ >= w.pause_s) ++next_, paused_ = 0;
      return;
    }
    const double dx = w.x - x_, dy = w.y - y_, d = std::hypot(dx, dy);
    // People take a moment to reach their pace and to stop.
    const bool stop_next = next_ + 1 >= path_.size() || path_[next_ + 1].speed <= 0;
    const double brake_limit = stop_next ? std::sqrt(2.0 * kAccelMps2 * d) : w.speed;
    speed_ = std::min({w.speed, speed_ + kAccelMps2 * dt, std::max(brake_limit, 0.05)});
    const double step = speed_ * dt;
    walking_ = true;
    if (d <= step) {
      x_ = w.x, y_ = w.y;
      ++next_;
    } else {
      x_ += dx / d * step, y_ += dy / d * step;
    }
  }
  double x() const { return x_; }
  double y() const { return y_; }
  bool walking() const { return walking_; }
  bool done() const { return next_ >= path_.size(); }

 private:
  double x_, y_;
  std::vector<Waypoint> path_;
  std::size_t next_ = 0;
  double paused_ = 0;
  double speed_ = 0;
  bool walking_ = false;
  static constexpr double kAccelMps2 = 1.0;
};

struct Scenario {
  const char* name;
  double start_x = 1.5, start_y = 0.0;
  std::vector<Waypoint> path;
  double duration_s = 20;
  double front_half_fov_rad = 1.75;  // fisheye: about 200° each
  bool rear_camera = true;
  double vanish_at_s = -1;  // the person's beacon stops being seen from then on
};

struct Metrics {
  double error_rms_m = 0;  // |distance − standoff| while the person walks
  double min_distance_m = 1e9;
  double stop_after_vanish_s = -1;
  double stop_after_stale_s = -1;
  double final_abs_bearing_rad = 0;
  double final_distance_m = 0;
  double tracked_fraction = 0;
  bool exceeded_limit = false;
  bool searched = false;
  double reacquired_after_search_s = -1;
  double trailed_s = 0;              // on the person's trail with them in view...
  double max_trail_bearing_rad = 0;  // ...and how far they were off the robot's heading then
};

Metrics simulate(const Scenario& sc, std::uint32_t seed = 3) {
  Config config;
  config.tracker.seed = seed;
  runtime::FollowPipeline pipeline(config);
  Person person(sc.start_x, sc.start_y, sc.path);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0, 1);
  std::uniform_real_distribution<double> u01(0, 1);

  constexpr double kDt = 0.02;
  constexpr TimeNs kTickNs = 20 * kNsPerMs;
  constexpr double kFramePeriodS = 1.0 / 30.0;
  constexpr TimeNs kLatencyNs = 40 * kNsPerMs;
  constexpr double kMotorTau = 0.08;
  double rx = 0, ry = 0, ryaw = 0, rv = 0, rw = 0;
  double next_frame_s = 0;
  std::deque<TargetObservation> in_flight;
  TimeNs now = kNsPerSecond;
  control::VelocityCommand cmd;
  TimeNs last_seen_ns = 0;
  Metrics m;
  double err_sq = 0;
  int err_n = 0, in_view = 0, tracked = 0;
  double search_started = -1;
  double last_px = person.x(), last_py = person.y();

  for (double t = 0; t < sc.duration_s; t += kDt) {
    // World.
    person.step(kDt);
    const double a = 1.0 - std::exp(-kDt / kMotorTau);
    rv += a * (cmd.v_mps - rv);
    rw += a * (cmd.w_radps - rw);
    rx += rv * std::cos(ryaw) * kDt;
    ry += rv * std::sin(ryaw) * kDt;
    ryaw += rw * kDt;
    now += kTickNs;

    // Cameras.
    const double dx = person.x() - rx, dy = person.y() - ry;
    const double bx = std::cos(ryaw) * dx + std::sin(ryaw) * dy,
                 by = -std::sin(ryaw) * dx + std::cos(ryaw) * dy;
    const double range = std::hypot(bx, by), bearing = std::atan2(by, bx);
    const bool visible_now =
        (sc.vanish_at_s < 0 || t < sc.vanish_at_s) && range < 6.0 &&
        (std::abs(bearing) <= sc.front_half_fov_rad ||
         (sc.rear_camera && std::abs(bearing) >= std::numbers::pi - sc.front_half_fov_rad));
    if (visible_now) ++in_view;
    if (t >= next_frame_s) {
      next_frame_s += kFramePeriodS;
      if (visible_now && u01(rng) > 0.05) {
        const double r = range * (1 + 0.03 * n01(rng)), b = bearing + 0.01 * n01(rng);
        TargetObservation o;
        o.stamp_ns = now;
        o.camera = std::abs(bearing) <= sc.front_half_fov_rad ? CameraId::kFront : CameraId::kRear;
        o.count = 1;
        o.candidates[0] = {static_cast<float>(r * std::cos(b)), static_cast<float>(r * std::sin(b)), 0.3f};
        in_flight.push_back(o);
      }
    }

    // The control tick: what the daemon's control thread does.
    runtime::TickInputs in;
    in.now_ns = now;
    in.dt_s = kDt;
    in.robot = {rx, ry, ryaw};
    in.safety.base_link_up = true;
    pipeline.begin_tick(in);
    while (!in_flight.empty() && in_flight.front().stamp_ns + kLatencyNs <= now) {
      pipeline.observe(in_flight.front());
      in_flight.pop_front();
    }
    const runtime::TickRecord& rec = pipeline.end_tick(in);
    cmd = rec.command;
    const tracking::TrackEstimate& est = rec.estimate;
    if (est.valid() && visible_now) ++tracked;
    last_seen_ns = std::max(last_seen_ns, est.last_update_ns);

    // Metrics.
    if (std::abs(cmd.v_mps) > config.follower.max_speed_mps + 1e-9 ||
        std::abs(cmd.w_radps) > config.follower.max_yaw_rate_radps + 1e-9 || !std::isfinite(cmd.v_mps)) {
      m.exceeded_limit = true;
    }
    m.min_distance_m = std::min(m.min_distance_m, range);
    if (person.walking()) {
      // Against the distance the follower aims for: the speed-aware standoff for a walker.
      const double vx = (person.x() - last_px) / kDt, vy = (person.y() - last_py) / kDt;
      const double away = range > 1e-6 ? std::max(0.0, (vx * dx + vy * dy) / range) : 0.0;
      const double aim = control::aimed_distance_m(config.follower, away, ns_to_s(kLatencyNs));
      err_sq += (range - aim) * (range - aim);
      ++err_n;
    }
    last_px = person.x();
    last_py = person.y();
    if (sc.vanish_at_s >= 0 && t >= sc.vanish_at_s && m.stop_after_vanish_s < 0 &&
        std::abs(cmd.v_mps) < 1e-3 && std::abs(cmd.w_radps) < 1e-3 && std::abs(rv) < 0.05) {
      m.stop_after_vanish_s = t - sc.vanish_at_s;
      // From the moment the last observation went stale (safety.detection_timeout_s old).
      m.stop_after_stale_s = ns_to_s(now - last_seen_ns) - config.safety.detection_timeout_s;
    }
    if (rec.state == FollowerState::kSearch && search_started < 0) {
      search_started = t;
      m.searched = true;
    }
    if (search_started >= 0 && m.reacquired_after_search_s < 0 && rec.state == FollowerState::kFollow) {
      m.reacquired_after_search_s = t - search_started;
    }
    if (rec.trailing && visible_now) {
      m.trailed_s += kDt;
      m.max_trail_bearing_rad = std::max(m.max_trail_bearing_rad, std::abs(bearing));
    }
    m.final_abs_bearing_rad = std::abs(bearing);
    m.final_distance_m = range;
  }
  m.error_rms_m = err_n ? std::sqrt(err_sq / err_n) : 0;
  m.tracked_fraction = in_view ? static_cast<double>(tracked) / in_view : 0;
  std::printf(
      "[ %-12s ] error RMS %.3f m, min distance %.2f m, tracked %.3f, final bearing %.2f rad, "
      "final distance %.2f m%s\n",
      sc.name, m.error_rms_m, m.min_distance_m, m.tracked_fraction, m.final_abs_bearing_rad,
      m.final_distance_m, m.searched ? ", searched" : "");
  return m;
}

constexpr double kStandoff = 1.0;

void expect_good_follow(const Metrics& m) {
  EXPECT_LE(m.error_rms_m, 0.15);
  EXPECT_GE(m.min_distance_m, 0.6 * kStandoff);
  EXPECT_FALSE(m.exceeded_limit);
  EXPECT_GE(m.tracked_fraction, 0.97);
}

TEST(ClosedLoop, Straight) {
  expect_good_follow(simulate({"straight", 1.1, 0, {{1.1, 0, 0, 2}, {12, 0, 0.6}}, 22}));
}

TEST(ClosedLoop, Zigzag) {
  expect_good_follow(
      simulate({"zigzag",
                1.1,
                0,
                {{1.1, 0, 0, 2}, {3, 1, 0.5}, {5, -1, 0.5}, {7, 1, 0.5}, {9, -1, 0.5}, {11, 0, 0.5}},
                27}));
}

TEST(ClosedLoop, RightAngledTurnsInTheOpenKeepThePersonInView) {
  // The trail turns sharply ahead of the robot, which drives it; driven exactly, a right angle puts the
  // person 1.42 rad off its heading, where a marker is lost at the fisheye's edge, and the robot falls behind
  // (RMS 0.30 m).
  const Metrics m = simulate(
      {"right-angles", 1.1, 0, {{1.1, 0, 0, 2}, {4, 0, 0.6}, {4, 3, 0.6}, {1, 3, 0.6}, {1, 6, 0.6}}, 22});
  expect_good_follow(m);
  std::printf("on the trail %.1f s, the person at most %.2f rad off the heading\n", m.trailed_s,
              m.max_trail_bearing_rad);
  EXPECT_GT(m.trailed_s, 1.0) << "the robot never drove the trail";
  EXPECT_LE(m.max_trail_bearing_rad, 1.25);
}

TEST(ClosedLoop, StopAndGo) {
  const Metrics m =
      simulate({"stop-and-go",
                1.1,
                0,
                {{1.1, 0, 0, 2}, {4, 0, 0.6}, {4, 0, 0, 3}, {7, 0, 0.6}, {7, 0, 0, 3}, {10, 0, 0.4}},
                27});
  expect_good_follow(m);
  // It comes to rest near the person: when a walker stops it overshoots by up to about 0.25 m and, not
  // allowed to reverse, stays there.
  EXPECT_GE(m.final_distance_m, 0.7 * kStandoff);
  EXPECT_LE(m.final_distance_m, kStandoff + 0.2);
}

TEST(ClosedLoop, WalkAroundTheRobot) {
  // The person walks a half circle around the robot to its back: the rear camera sees them and the robot
  // turns.
  std::vector<Waypoint> path;
  for (int k = 1; k <= 12; ++k) {
    const double a = k * std::numbers::pi / 12;
    path.push_back({1.4 * std::cos(a), 1.4 * std::sin(a), 0.4});
  }
  path.push_back({-1.4, 0, 0, 4});
  const Metrics m = simulate({"walk-around", 1.4, 0, path, 16});
  EXPECT_GE(m.min_distance_m, 0.6 * kStandoff);
  EXPECT_LT(m.final_abs_bearing_rad, 0.2) << "the robot faces the person at the end";
  EXPECT_FALSE(m.exceeded_limit);
  EXPECT_GE(m.tracked_fraction, 0.97);
}

TEST(ClosedLoop, StandsStillWhenThePersonVanishes) {
  const Metrics m = simulate({"vanish", 1.5, 0, {{10, 0, 0.6}}, 12, 1.75, true, 6.0});
  ASSERT_GE(m.stop_after_vanish_s, 0) << "never stopped";
  std::printf("stopped %.2f s after the person vanished, %.2f s after the detection went stale\n",
              m.stop_after_vanish_s, m.stop_after_stale_s);
  // By default no gap is bridged on the prediction (follower.coast_s = follower.target_timeout_s): the robot
  // stops on its own, about when the safety supervisor's detection timeout would make it.
  EXPECT_LE(m.stop_after_vanish_s, 0.5);
  EXPECT_FALSE(m.exceeded_limit);
}

TEST(ClosedLoop, SearchFindsAPersonWhoSteppedOutOfViewToTheSide) {
  // Only a narrow front camera (35° each side); the person steps quickly to the robot's left, out of view.
  const Metrics m =
      simulate({"step-aside", 1.2, 0, {{1.2, 0, 0, 2}, {0.0, 1.2, 2.0}, {0.0, 1.2, 0, 20}}, 16, 0.6, false});
  EXPECT_TRUE(m.searched);
  EXPECT_GE(m.reacquired_after_search_s, 0) << "the search never found the person";
  EXPECT_LT(m.final_abs_bearing_rad, 0.3);
  EXPECT_NEAR(m.final_distance_m, kStandoff, 0.25);
}

}  // namespace
}  // namespace followd
