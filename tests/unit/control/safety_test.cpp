// SPDX-License-Identifier: Apache-2.0
// Each safety trigger with its latch, and a property test over random inputs.
#include "control/safety.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace followd::control {
namespace {

constexpr double kDt = 0.02;
constexpr TimeNs kTick = 20 * kNsPerMs;

struct Fixture {
  SafetyConfig safety;
  FollowerConfig limits;
  SafetySupervisor sup{safety, limits};
  SafetyInputs in;
  Fixture() {
    in.now_ns = 10 * kNsPerSecond;
    in.base_link_up = true;
    in.last_detection_ns = in.now_ns;
  }
  SafetyOutput tick(VelocityCommand cmd, double fresh = true) {
    in.now_ns += kTick;
    if (fresh) in.last_detection_ns = in.now_ns;
    return sup.apply(cmd, in, kDt);
  }
};

TEST(Safety, PassesACleanCommand) {
  Fixture f;
  const SafetyOutput out = f.tick({0.4, 0.2});
  EXPECT_EQ(out.reasons, kSafetyNone);
  EXPECT_EQ(out.command, (VelocityCommand{0.4, 0.2}));
}

TEST(Safety, BumperStopsAtOnceLatchesAndThenBlocksTheHitSide) {
  Fixture f;
  f.tick({0.5, 0.0});
  f.in.bumper = 0x04;  // left
  SafetyOutput out = f.tick({0.5, 0.0});
  EXPECT_EQ(out.command, (VelocityCommand{0, 0}));
  EXPECT_TRUE(out.reasons & kBumper);
  EXPECT_TRUE(out.stopping());
  f.in.bumper = 0;
  for (double t = 0; t < f.safety.contact_hold_s - 0.05; t += kDt) {
    out = f.tick({0.5, 0.3});
    ASSERT_EQ(out.command, (VelocityCommand{0, 0})) << "released too early at " << t;
    ASSERT_TRUE(out.reasons & kContactLatched);
  }
  for (int i = 0; i < 5; ++i) out = f.tick({0.5, 0.3});
  EXPECT_FALSE(out.reasons & kContactLatched);
  EXPECT_EQ(out.command.v_mps, 0.0) << "forward while turning toward the left side that was hit";
  EXPECT_TRUE(out.reasons & kContactSide);
  out = f.tick({0.5, -0.3});
  EXPECT_EQ(out.command, (VelocityCommand{0.5, -0.3})) << "turning away to the right is allowed";
  for (double t = 0; t < f.safety.contact_memory_s + 0.1; t += kDt) out = f.tick({0.5, 0.3});
  EXPECT_EQ(out.command, (VelocityCommand{0.5, 0.3})) << "the memory of the contact expires";
}

TEST(Safety, CliffAndWheelDropStopAtOnce) {
  for (int which = 0; which < 2; ++which) {
    Fixture f;
    f.tick({0.5, 0});
    (which == 0 ? f.in.cliff : f.in.wheel_drop) = 0x01;
    const SafetyOutput out = f.tick({0.5, 0.5});
    EXPECT_EQ(out.command, (VelocityCommand{0, 0}));
    EXPECT_TRUE(out.reasons & (which == 0 ? kCliff : kWheelDrop));
  }
}

TEST(Safety, LidarObstacleBlocksOnlyForwardMotion) {
  Fixture f;
  f.in.lidar_enabled = f.in.lidar_valid = true;
  f.in.lidar_range_m = f.safety.min_clearance_m - 0.05;
  const SafetyOutput out = f.tick({0.5, 0.4});
  EXPECT_EQ(out.command, (VelocityCommand{0, 0.4}));
  EXPECT_TRUE(out.reasons & kObstacle);
  EXPECT_FALSE(out.stopping());
  f.in.lidar_valid = false;  // an invalid reading is not an obstacle
  EXPECT_EQ(f.tick({0.5, 0.4}).command.v_mps, 0.5);
}

TEST(Safety, StaleDetectionDeceleratesToAStopButAllowsTheSearchTurn) {
  Fixture f;
  f.tick({0.6, 0.3});
  f.in.last_detection_ns = f.in.now_ns;
  double last = 0.6;
  SafetyOutput out;
  for (int i = 0; i < 60; ++i) {
    out = f.tick({0.6, 0.3}, false);
    if (ns_to_s(f.in.now_ns - f.in.last_detection_ns) <= f.safety.detection_timeout_s) continue;
    EXPECT_TRUE(out.reasons & kStaleDetection);
    EXPECT_LE(out.command.v_mps, last + 1e-12);
    EXPECT_GE(out.command.v_mps, last - f.limits.max_decel_mps2 * kDt - 1e-9);
    last = out.command.v_mps;
  }
  EXPECT_EQ(out.command, (VelocityCommand{0, 0}));
  f.in.searching = true;
  out = f.tick({0.0, 0.8}, false);
  EXPECT_EQ(out.command, (VelocityCommand{0, 0.8}));
}

TEST(Safety, DeviceHealthOverrunAndBatteryStop) {
  auto check = [](auto set, SafetyReason reason, bool hard) {
    Fixture f;
    f.tick({0.5, 0.5});
    set(f.in);
    const SafetyOutput out = f.tick({0.5, 0.5});
    EXPECT_TRUE(out.reasons & reason) << safety_reason_text(out.reasons);
    if (hard) {
      EXPECT_EQ(out.command, (VelocityCommand{0, 0}));
    } else {
      EXPECT_LT(out.command.v_mps, 0.5);
      SafetyOutput later;
      for (int i = 0; i < 50; ++i) later = f.tick({0.5, 0.5});
      EXPECT_EQ(later.command, (VelocityCommand{0, 0}));
    }
  };
  check([](SafetyInputs& in) { in.base_link_up = false; }, kLinkDown, true);
  check([](SafetyInputs& in) { in.imu_enabled = true, in.imu_healthy = false; }, kImuLost, false);
  check([](SafetyInputs& in) { in.camera_healthy = false; }, kCameraLost, false);
  check([](SafetyInputs& in) { in.overrun_periods = 100; }, kOverrun, false);
  check([](SafetyInputs& in) { in.battery_dangerous = true; }, kBatteryLow, false);
  // An IMU that is disabled is not a reason to stop.
  Fixture f;
  f.in.imu_enabled = false;
  f.in.imu_healthy = false;
  EXPECT_EQ(f.tick({0.3, 0}).reasons, kSafetyNone);
}

TEST(Safety, ReasonText) {
  EXPECT_STREQ(safety_reason_text(kBumper | kStaleDetection), "bumper, stale detection");
  EXPECT_STREQ(safety_reason_text(0), "none");
}

// Random inputs, including NaN, infinities, huge values and time going backwards: no command ever exceeds a
// limit, is non-finite, or moves during a contact.
TEST(SafetyProperty, RandomInputsNeverProduceABadCommand) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> coin(0, 19);
  const double specials[] = {std::nan(""), INFINITY, -INFINITY, 1e300, -1e300, 0.0};
  auto weird = [&](double scale) {
    const int k = coin(rng);
    return k < 2 ? specials[static_cast<std::size_t>(coin(rng)) % 6] : scale * u(rng);
  };
  SafetyConfig safety;
  FollowerConfig limits;
  SafetySupervisor sup(safety, limits);
  // Time in whole nanoseconds: forward by up to 0.3 s, or backwards by up to 0.1 s.
  std::uniform_int_distribution<TimeNs> jump(-100 * kNsPerMs, 300 * kNsPerMs);
  TimeNs now = 1000 * kNsPerSecond;
  for (int i = 0; i < 200000; ++i) {
    SafetyInputs in;
    now += jump(rng);  // sometimes backwards, sometimes huge jumps
    in.now_ns = now;
    in.base_link_up = coin(rng) != 0;
    in.bumper = static_cast<std::uint8_t>(coin(rng) == 0 ? 1u << (coin(rng) % 3) : 0u);
    in.cliff = static_cast<std::uint8_t>(coin(rng) == 0 ? 1 : 0);
    in.wheel_drop = static_cast<std::uint8_t>(coin(rng) == 0 ? 2 : 0);
    in.battery_dangerous = coin(rng) == 0;
    in.lidar_enabled = coin(rng) < 10;
    in.lidar_valid = coin(rng) < 15;
    in.lidar_range_m = weird(5.0);
    in.imu_enabled = coin(rng) < 10;
    in.imu_healthy = coin(rng) != 0;
    in.camera_healthy = coin(rng) != 0;
    in.last_detection_ns = now - std::abs(jump(rng));
    in.overrun_periods = coin(rng);
    in.searching = coin(rng) < 5;
    const SafetyOutput out = sup.apply({weird(5.0), weird(10.0)}, in, weird(0.05));
    ASSERT_TRUE(std::isfinite(out.command.v_mps) && std::isfinite(out.command.w_radps)) << i;
    ASSERT_LE(std::abs(out.command.v_mps), limits.max_speed_mps + 1e-12) << i;
    ASSERT_LE(std::abs(out.command.w_radps), limits.max_yaw_rate_radps + 1e-12) << i;
    ASSERT_GE(out.command.v_mps, 0.0) << "reversing is not allowed by default, " << i;
    if (in.bumper || in.cliff || in.wheel_drop || !in.base_link_up) {
      ASSERT_EQ(out.command, (VelocityCommand{0, 0})) << i;
    }
    if (out.reasons & kContactLatched) {
      ASSERT_EQ(out.command, (VelocityCommand{0, 0})) << i;
    }
  }
}

}  // namespace
}  // namespace followd::control
