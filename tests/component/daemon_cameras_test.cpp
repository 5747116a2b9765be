// SPDX-License-Identifier: Apache-2.0
// The daemon with rendered cameras on emulated V4L2 devices: unplugging one camera while it follows, it
// carries on with the other and picks the first one up again when it comes back.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "app/daemon.hpp"

namespace followd::app {
namespace {

TEST(DaemonCameras, AnUnpluggedCameraIsSurvivedAndPickedUpAgain) {
  Config config;
  config.sim_cameras = SimCameras::kRendered;
  config.imu.device.value = "disabled";
  config.lidar.device.value = "disabled";
  config.state_dir = "/tmp";
  sim::Scenario scenario;
  scenario.name = "stand";
  scenario.duration_s = 60;
  scenario.start_x_m = 1.6;
  scenario.start_y_m = 0.0;
  scenario.path = {{0, 0, 0, 60}};  // stands in front of the robot
  DaemonOptions options;
  options.world = scenario;
  Daemon daemon(config, options);
  ASSERT_EQ(daemon.start(), kExitOk);
  auto observations = [&] { return daemon.loop().stats().observations; };
  auto wait_for = [](auto pred, double s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(s);
    while (std::chrono::steady_clock::now() < end && !pred())
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    return pred();
  };
  ASSERT_TRUE(wait_for([&] { return observations() > 20; }, 10.0)) << "the rendered beacon is detected";
  auto near_standoff = [&] {
    const runtime::TickRecord r = daemon.loop().records().load();
    return r.estimate.valid() && std::abs(r.estimate.range_m - config.follower.standoff_m) < 0.3;
  };
  ASSERT_TRUE(wait_for(near_standoff, 10.0)) << "it drives up to the standoff";
  ASSERT_NE(daemon.emulated_cameras(), nullptr);

  daemon.emulated_cameras()->unplug("/emulated/rear");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto rear_frames = daemon.camera_frames().at(1);
  const auto seen = observations();
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  EXPECT_EQ(daemon.camera_frames().at(1), rear_frames) << "the rear camera is gone";
  EXPECT_GT(observations(), seen + 10) << "the front camera still sees the person";
  const runtime::TickRecord rec = daemon.loop().records().load();
  EXPECT_TRUE(rec.estimate.valid());
  EXPECT_EQ(rec.safety_reasons & control::kCameraLost, 0u);
  EXPECT_TRUE(near_standoff()) << "it holds the standoff on the front camera alone";

  daemon.emulated_cameras()->replug("/emulated/rear");
  EXPECT_TRUE(wait_for([&] { return daemon.camera_frames().at(1) > rear_frames + 5; }, 5.0))
      << "picked up again";
  daemon.stop();
}

}  // namespace
}  // namespace followd::app
