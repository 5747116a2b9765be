// SPDX-License-Identifier: Apache-2.0
// A reload reaches every thread: for each group of tunables (follower, tracker, safety, beacon, ArUco) one
// key is changed in a config file, the file is loaded as a SIGHUP loads it and handed to the running robot,
// and the change shows in what the robot does (not in a log line).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "app/lockstep.hpp"
#include "loop_rig.hpp"

namespace followd {
namespace {

namespace fs = std::filesystem;

// The config a reload would read from `yaml` (the same loader as SIGHUP's), on top of `base` overrides.
Config load_reloaded(const std::string& yaml, const std::vector<std::string>& overrides = {}) {
  const fs::path dir = fs::temp_directory_path() / ("followd-reload-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "followd.yaml";
  std::ofstream(file) << "version: 1\n" << yaml;
  const ConfigLoader loader = load_config(file.string(), overrides, false);
  EXPECT_TRUE(loader.ok()) << (loader.ok() ? "" : loader.errors()[0].to_string());
  fs::remove_all(dir);
  return loader.config();
}

// A person standing 2.5 m ahead for the whole run.
sim::Scenario standing_person(double duration_s) {
  sim::Scenario s;
  s.name = "standing";
  s.duration_s = duration_s;
  s.start_x_m = 2.5;
  s.path = {{0, 0, 0, duration_s + 10}};
  return s;
}

Config sim_config(const std::vector<std::string>& overrides) {
  std::vector<std::string> all = {"telemetry.enabled=false", "tracker.seed=1"};
  all.insert(all.end(), overrides.begin(), overrides.end());
  const ConfigLoader loader = load_config("", all, true);
  EXPECT_TRUE(loader.ok());
  return loader.config();
}

double distance_to(const sim::World& world, double t, const kobuki::Pose2d& robot) {
  const sim::Trajectory::Sample p = world.at(t);
  return std::hypot(p.x_m - robot.x_m, p.y_m - robot.y_m);
}

TEST(Reload, TheHeldDistanceMovesWithTheStandoff) {
  const Config config = sim_config({});
  const Config reloaded = load_reloaded("follower:\n  standoff_m: 0.6\n", {"telemetry.enabled=false"});
  app::Lockstep sim(config, standing_person(30), {});
  ASSERT_TRUE(sim.start());
  bool done = false;
  double before = 0, after = 0;
  sim.run(30, [&](double t, const kobuki::Pose2d& robot, const runtime::TickRecord&) {
    if (t >= 12 && !done) {
      before = distance_to(sim.world(), t, robot);
      EXPECT_EQ(sim.robot().reload(reloaded).revision, 1u);
      done = true;
    }
    after = distance_to(sim.world(), t, robot);
  });
  EXPECT_NEAR(before, 1.0, 0.15) << "held at the configured standoff";
  EXPECT_NEAR(after, 0.6, 0.15) << "held at the reloaded standoff";
  EXPECT_EQ(sim.loop().applied_revision(), 1u);
}

// The front camera's detections of a standing person with `config`, counted at a reload to `reloaded` at
// `reload_at_s`, a frame later (a frame already processed when the reload came may still count) and at the
// end.
struct DetectionCounts {
  std::uint64_t at_reload = 0, a_frame_later = 0, at_end = 0;
};
DetectionCounts detections_around_a_reload(const Config& config, const Config& reloaded, double reload_at_s,
                                           double duration_s) {
  app::Lockstep sim(config, standing_person(duration_s), {});
  EXPECT_TRUE(sim.start());
  DetectionCounts c;
  bool done = false;
  sim.run(duration_s, [&](double t, const kobuki::Pose2d&, const runtime::TickRecord&) {
    const std::uint64_t d = sim.robot().cameras()[0]->stats().detections;
    if (t >= reload_at_s && !done) {
      c.at_reload = d;
      sim.robot().reload(reloaded);
      done = true;
    }
    if (t < reload_at_s + 0.1) c.a_frame_later = d;
  });
  c.at_end = sim.robot().cameras()[0]->stats().detections;
  return c;
}

// A beacon threshold above the LEDs' brightness: no detection on the frames after the reload.
TEST(Reload, ABeaconThresholdAboveTheLedsStopsDetections) {
  const Config config = sim_config({"sim_cameras=rendered", "detector=ir"});
  const Config reloaded =
      load_reloaded("beacon:\n  threshold: 255\n", {"sim_cameras=rendered", "telemetry.enabled=false"});
  const DetectionCounts c = detections_around_a_reload(config, reloaded, 4, 8);
  EXPECT_GT(c.at_reload, 60u) << "the front camera saw the beacon before the reload";
  EXPECT_LE(c.a_frame_later, c.at_reload + 2);
  EXPECT_EQ(c.at_end, c.a_frame_later) << "a detection after the threshold rose above the LEDs";
}

// Another marker id: the person's marker is no longer followed.
TEST(Reload, AnotherMarkerIdStopsDetections) {
  const Config config = sim_config({"sim_cameras=rendered", "detector=aruco"});
  const Config reloaded = load_reloaded(
      "aruco:\n  marker_id: 9\n", {"sim_cameras=rendered", "detector=aruco", "telemetry.enabled=false"});
  const DetectionCounts c = detections_around_a_reload(config, reloaded, 3, 6);
  EXPECT_GT(c.at_reload, 40u);
  EXPECT_LE(c.a_frame_later, c.at_reload + 2);
  EXPECT_EQ(c.at_end, c.a_frame_later) << "the old marker id is still detected";
}

// A smaller safety.camera_timeout_s stops the robot sooner when the cameras stall.
TEST(Reload, ASmallerCameraTimeoutStopsSooner) {
  const Config config = sim_config({"lidar.device=disabled", "imu.device=disabled"});
  const Config reloaded =
      load_reloaded("safety:\n  camera_timeout_s: 0.2\n",
                    {"lidar.device=disabled", "imu.device=disabled", "telemetry.enabled=false"});
  test::LoopRig running(config), tuned(config);
  for (test::LoopRig* rig : {&running, &tuned}) {
    for (int i = 0; i < 10; ++i) {
      rig->see_person();
      rig->tick();
    }
  }
  tuned.loop.publish(tunables_of(reloaded, 1));
  // The cameras stall: 0.4 s without a frame.
  for (int i = 0; i < 20; ++i) {
    running.tick();
    tuned.tick();
  }
  const auto lost = [](const test::LoopRig& r) {
    return (r.loop.records().load().safety_reasons & control::kCameraLost) != 0;
  };
  EXPECT_FALSE(lost(running)) << "within the configured 1 s";
  EXPECT_TRUE(lost(tuned)) << "past the reloaded 0.2 s";
  EXPECT_EQ(tuned.loop.applied_revision(), 1u);
}

// A shorter tracker.lost_after_s gives up an unseen person sooner.
TEST(Reload, AShorterLostAfterGivesUpSooner) {
  const Config config = sim_config({"lidar.device=disabled", "imu.device=disabled"});
  const Config reloaded =
      load_reloaded("tracker:\n  lost_after_s: 0.2\n",
                    {"lidar.device=disabled", "imu.device=disabled", "telemetry.enabled=false"});
  test::LoopRig running(config), tuned(config);
  for (test::LoopRig* rig : {&running, &tuned}) {
    for (int i = 0; i < 25; ++i) {
      rig->see_person();
      rig->tick();
    }
    ASSERT_TRUE(rig->loop.records().load().estimate.valid());
  }
  tuned.loop.publish(tunables_of(reloaded, 1));
  for (int i = 0; i < 20; ++i) {  // 0.4 s unseen; frames keep coming, without the person
    running.loop.note_frame(CameraId::kFront, running.now);
    tuned.loop.note_frame(CameraId::kFront, tuned.now);
    running.tick();
    tuned.tick();
  }
  EXPECT_TRUE(running.loop.records().load().estimate.valid()) << "within the configured 1 s";
  EXPECT_FALSE(tuned.loop.records().load().estimate.valid()) << "past the reloaded 0.2 s";
}

// A key that needs a restart is named, and keeps its running value.
TEST(Reload, KeysThatNeedARestartAreNamedAndKeptUntilThen) {
  const Config config = sim_config({});
  const Config reloaded = load_reloaded("control:\n  rate_hz: 40\nfollower:\n  standoff_m: 1.2\n",
                                        {"telemetry.enabled=false", "tracker.seed=1"});
  app::Lockstep sim(config, standing_person(2), {});
  ASSERT_TRUE(sim.start());
  const runtime::ReloadOutcome out = sim.robot().reload(reloaded);
  EXPECT_EQ(out.restart_keys, std::vector<std::string>{"control.rate_hz"});
  EXPECT_DOUBLE_EQ(sim.robot().config().control.rate_hz, 50.0);
  EXPECT_DOUBLE_EQ(sim.robot().config().follower.standoff_m, 1.2);
  const std::string status = sim.robot().status_json(sim.robot().t0_ns());
  EXPECT_NE(status.find("\"revision\": 1"), std::string::npos) << status;
  EXPECT_NE(status.find("control.rate_hz changed: takes effect at restart"), std::string::npos) << status;
}

}  // namespace
}  // namespace followd
