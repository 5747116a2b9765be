// SPDX-License-Identifier: Apache-2.0
// The real Kobuki driver, through LibSerial, against the simulated base on a real pseudo-terminal.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <thread>

#include "drivers/kobuki/driver.hpp"
#include "sim/kobuki_sim.hpp"

namespace followd {
namespace {

using kobuki::KobukiDriver;
using kobuki::LinkState;
using sim::KobukiSim;

bool wait_until(const std::function<bool()>& pred, double timeout_s) {
  const TimeNs end = monotonic_now_ns() + s_to_ns(timeout_s);
  while (monotonic_now_ns() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return pred();
}

std::string temp_link() {
  return "/tmp/followd-kobuki-test-" + std::to_string(::getpid());
}

class KobukiDriverTest : public ::testing::Test {
 protected:
  void SetUp() override {
    (void)log_sink().set_levels("kobuki=debug");
    make(sim::KobukiSimOptions{});
  }
  void make(sim::KobukiSimOptions options) {
    driver_.reset();
    sim_.reset();
    options.link = temp_link();
    sim_ = std::make_unique<KobukiSim>(options);
    ASSERT_TRUE(sim_->open());
    sim_->start();
    KobukiConfig config;
    driver_ = std::make_unique<KobukiDriver>(config, sim_->path(), hal::make_libserial_link());
    driver_->start();
  }
  bool link_up(double timeout_s = 2.0) {
    return wait_until([&] { return driver_->latest().link == LinkState::kUp; }, timeout_s);
  }
  /// Commands (v, ω) at 50 Hz for `seconds`, like the control loop.
  void drive(double v, double w, double seconds) {
    const int ticks = static_cast<int>(seconds * 50);
    for (int i = 0; i < ticks; ++i) {
      driver_->command(v, w, static_cast<std::uint64_t>(i));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  void TearDown() override {
    driver_.reset();
    sim_.reset();
  }
  std::unique_ptr<KobukiSim> sim_;
  std::unique_ptr<KobukiDriver> driver_;
};

TEST_F(KobukiDriverTest, HandshakeReportsVersions) {
  ASSERT_TRUE(link_up());
  const auto s = driver_->latest();
  EXPECT_EQ(s.firmware, (kobuki::Version{1, 2, 0}));
  EXPECT_EQ(s.hardware, (kobuki::Version{1, 0, 4}));
  EXPECT_EQ(s.udid.words[0], 0x12345678u);
  EXPECT_NEAR(s.battery_v, 16.2, 1e-9);
  EXPECT_GT(s.battery_percent, 90.0);
}

TEST_F(KobukiDriverTest, CommandedMotionComesBackAsOdometry) {
  ASSERT_TRUE(link_up());
  drive(0.3, 0.0, 2.0);
  drive(0.0, 1.0, 1.5);
  drive(0.2, -0.5, 1.0);
  drive(0.0, 0.0, 0.5);
  const auto truth = sim_->truth();
  const auto s = driver_->latest();
  EXPECT_GT(truth.pose.x_m, 0.5);
  EXPECT_NEAR(s.pose.x_m, truth.pose.x_m, 0.03);
  EXPECT_NEAR(s.pose.y_m, truth.pose.y_m, 0.03);
  EXPECT_NEAR(std::remainder(s.pose.yaw_rad - truth.pose.yaw_rad, 2 * M_PI), 0.0, 0.03);
  EXPECT_NEAR(s.v_mps, 0.0, 0.02);
}

TEST_F(KobukiDriverTest, BumperReachesTheSnapshotWithinOneFeedbackPeriod) {
  ASSERT_TRUE(link_up());
  const std::uint64_t packets_before = driver_->latest().packets;
  sim_->set_bumper(kobuki::kBumperLeft);
  const std::uint64_t sim_packets = sim_->feedback_packets();
  ASSERT_TRUE(wait_until([&] { return driver_->latest().bumper == kobuki::kBumperLeft; }, 1.0));
  // The first packet the base sent after the press already carried it: at most one period plus transit.
  EXPECT_LE(driver_->latest().packets, packets_before + (sim_->feedback_packets() - sim_packets) + 1);
  EXPECT_LE(sim_->feedback_packets() - sim_packets, 2u);
}

// The world's hook: driven into a wall the base stops against it, its wheels slip (the encoders count on) and
// the bumper on the side of the contact presses; backing off releases it.
TEST_F(KobukiDriverTest, AWallStopsTheBaseAndPressesTheBumperOnItsSide) {
  constexpr double kWallX = 0.5, kRadius = 0.176;
  std::atomic<double> side{0.0};  // where the wall is, relative to +x (the base's heading stays ~0 here)
  sim::KobukiSimOptions options;
  options.clearance = [&](const kobuki::Pose2d& pose, TimeNs, double& direction_rad) {
    direction_rad = side.load();
    return kWallX - pose.x_m - kRadius;  // the gap measured along x, whatever the side
  };
  make(options);
  ASSERT_TRUE(link_up());
  drive(0.2, 0.0, 3.0);
  drive(0.0, 0.0, 0.3);
  const auto truth = sim_->truth();
  EXPECT_LE(truth.pose.x_m, kWallX - kRadius + 1e-3);
  EXPECT_GT(truth.pose.x_m, kWallX - kRadius - 0.01);
  EXPECT_GT(driver_->latest().pose.x_m, truth.pose.x_m + 0.1) << "the wheels slip against the wall";
  EXPECT_EQ(driver_->latest().bumper, kobuki::kBumperCentre);
  side = 1.2;
  EXPECT_TRUE(wait_until([&] { return driver_->latest().bumper == kobuki::kBumperLeft; }, 1.0));
  side = -1.2;
  EXPECT_TRUE(wait_until([&] { return driver_->latest().bumper == kobuki::kBumperRight; }, 1.0));
  side = M_PI;  // behind the base: the bumper ring covers only the front half
  EXPECT_TRUE(wait_until([&] { return driver_->latest().bumper == 0; }, 1.0));
  side = 0.0;
  EXPECT_TRUE(wait_until([&] { return driver_->latest().bumper == kobuki::kBumperCentre; }, 1.0));
  drive(-0.1, 0.0, 1.0);
  EXPECT_EQ(driver_->latest().bumper, 0);
  EXPECT_LT(sim_->truth().pose.x_m, kWallX - kRadius - 0.05);
}

TEST_F(KobukiDriverTest, OnePercentCorruptedBytesLoseOnlyTheCorruptedPackets) {
  ASSERT_TRUE(link_up());
  sim_->set_byte_faults(0.01, 0.0);
  const auto before = driver_->latest().packets;
  const auto sent_before = sim_->feedback_packets();
  const auto corrupt_before = sim_->corrupted_packets();
  std::this_thread::sleep_for(std::chrono::seconds(4));
  sim_->set_byte_faults(0.0, 0.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto received = driver_->latest().packets - before;
  const auto sent = sim_->feedback_packets() - sent_before;
  const auto corrupted = sim_->corrupted_packets() - corrupt_before;
  EXPECT_GT(corrupted, 10u);  // the fault injection did something
  EXPECT_GE(received + corrupted, sent)
      << "received " << received << " sent " << sent << " corrupted " << corrupted;
  EXPECT_EQ(driver_->latest().link, LinkState::kUp);
}

TEST_F(KobukiDriverTest, DriverSendsZeroWhenCommandsStop) {
  ASSERT_TRUE(link_up());
  drive(0.2, 0.0, 0.5);
  EXPECT_EQ(sim_->truth().last_command.speed_mmps, 200);
  // the control loop goes quiet; within command_timeout_s (0.2 s) the driver stops the base itself
  ASSERT_TRUE(wait_until([&] { return sim_->truth().last_command.speed_mmps == 0; }, 0.5));
  EXPECT_GT(driver_->latest().watchdog_zeros, 0u);
}

TEST_F(KobukiDriverTest, SilentBaseIsReportedStale) {
  ASSERT_TRUE(link_up());
  sim_->set_silent(true);
  const TimeNs t0 = monotonic_now_ns();
  ASSERT_TRUE(wait_until([&] { return driver_->latest().link == LinkState::kStale; }, 1.0));
  EXPECT_LT(ns_to_s(monotonic_now_ns() - t0), 0.3);
  sim_->set_silent(false);
  EXPECT_TRUE(link_up(1.0));
}

TEST_F(KobukiDriverTest, UnplugAndReplugRecoverWithoutOdometryJump) {
  ASSERT_TRUE(link_up());
  drive(0.3, 0.0, 1.0);
  drive(0.0, 0.0, 0.5);
  const auto before = driver_->latest();
  sim_->unplug();
  ASSERT_TRUE(wait_until([&] { return driver_->latest().link == LinkState::kDisconnected; }, 1.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_TRUE(sim_->replug());
  ASSERT_TRUE(link_up(4.0));
  const auto after = driver_->latest();
  EXPECT_GE(after.reconnects, 1u);
  EXPECT_NEAR(after.pose.x_m, before.pose.x_m, 0.01);
  EXPECT_NEAR(after.pose.yaw_rad, before.pose.yaw_rad, 0.01);
  drive(0.2, 0.0, 0.5);
  EXPECT_EQ(sim_->truth().last_command.speed_mmps, 200);
}

// Unplugged while it drives, the base drives on at its last command (the simulator's worst case); plugged
// back within seconds, the odometry takes the way it went from the wheel counters, as the base's own clock
// ran the same gap.
TEST_F(KobukiDriverTest, AShortUnplugWhileDrivingKeepsTheWayTheBaseWent) {
  ASSERT_TRUE(link_up());
  drive(0.3, 0.0, 1.0);
  const auto before = driver_->latest();
  const auto truth_before = sim_->truth();
  sim_->unplug();
  ASSERT_TRUE(wait_until([&] { return driver_->latest().link == LinkState::kDisconnected; }, 1.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ASSERT_TRUE(sim_->replug());
  ASSERT_TRUE(link_up(4.0));
  const auto after = driver_->latest();
  const auto truth_after = sim_->truth();
  const double driven =
      std::hypot(truth_after.pose.x_m - truth_before.pose.x_m, truth_after.pose.y_m - truth_before.pose.y_m);
  ASSERT_GT(driven, 0.15) << "the base drove on while unplugged";
  const double seen = std::hypot(after.pose.x_m - before.pose.x_m, after.pose.y_m - before.pose.y_m);
  EXPECT_NEAR(seen, driven, 0.03);
  EXPECT_EQ(after.odometry_discontinuities, 0u);
  drive(0.0, 0.0, 0.2);
}

TEST_F(KobukiDriverTest, StopLeavesTheBaseAtZero) {
  ASSERT_TRUE(link_up());
  drive(0.25, 0.3, 0.3);
  driver_->stop();
  std::this_thread::sleep_for(std::chrono::milliseconds(60));
  EXPECT_EQ(sim_->truth().last_command, (kobuki::BaseControl{0, 0}));
}

TEST_F(KobukiDriverTest, IncompatibleFirmwareIsNeverDriven) {
  sim::KobukiSimOptions options;
  options.firmware = {2, 0, 0};
  make(options);
  ASSERT_TRUE(wait_until([&] { return driver_->latest().link == LinkState::kIncompatible; }, 2.0));
  drive(0.3, 0.0, 0.3);
  EXPECT_EQ(sim_->truth().commands, 0u);
}

}  // namespace
}  // namespace followd
