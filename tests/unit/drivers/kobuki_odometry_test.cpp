// SPDX-License-Identifier: Apache-2.0
// Odometry: wrap-safe encoder and timestamp deltas, the reference kinematics, gyro heading and reseeding.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "drivers/kobuki/diff_drive.hpp"
#include "drivers/kobuki/odometry.hpp"

namespace followd::kobuki {
namespace {

BasicSensorData sample(std::uint16_t t_ms, std::uint16_t left, std::uint16_t right) {
  BasicSensorData b;
  b.timestamp_ms = t_ms;
  b.left_encoder = left;
  b.right_encoder = right;
  return b;
}

TEST(KobukiOdometry, FirstSampleSeedsWithoutJump) {
  Odometry o(false);
  o.update(sample(100, 40000, 12345), nullptr);
  EXPECT_EQ(o.state().pose.x_m, 0.0);
  EXPECT_EQ(o.state().pose.yaw_rad, 0.0);
}

TEST(KobukiOdometry, StraightAcrossTheEncoderWrap) {
  Odometry o(false);
  o.update(sample(65530, 65530, 65530), nullptr);
  o.update(sample(14, 4, 4), nullptr);  // +10 ticks each, timestamp wrapped: dt = 20 ms
  const double ds = 10 * kTickToRad * kWheelRadiusM;
  EXPECT_NEAR(o.state().pose.x_m, ds, 1e-12);
  EXPECT_NEAR(o.state().v_mps, ds / 0.020, 1e-9);
  EXPECT_NEAR(o.state().pose.yaw_rad, 0.0, 1e-12);
  o.update(sample(34, 65534, 65534), nullptr);  // −6 ticks: backwards across the wrap
  EXPECT_NEAR(o.state().pose.x_m, 4 * kTickToRad * kWheelRadiusM, 1e-12);
}

TEST(KobukiOdometry, RotationInPlace) {
  Odometry o(false);
  o.update(sample(0, 1000, 1000), nullptr);
  // a quarter turn: Δψ = r (dR − dL) / b = π/2 with dR = −dL
  const double ticks = (std::numbers::pi / 2) * kWheelbaseM / (2 * kWheelRadiusM * kTickToRad);
  // over ten packets (the base turns at most about 180 deg/s: a quarter turn in one packet is not motion)
  for (int k = 1; k <= 10; ++k) {
    const auto t = static_cast<std::uint16_t>(std::lround(ticks * k / 10));
    o.update(sample(static_cast<std::uint16_t>(20 * k), static_cast<std::uint16_t>(1000 - t),
                    static_cast<std::uint16_t>(1000 + t)),
             nullptr);
  }
  EXPECT_NEAR(o.state().pose.yaw_rad, std::numbers::pi / 2, 0.002);
  EXPECT_NEAR(o.state().pose.x_m, 0.0, 1e-12);
}

TEST(KobukiOdometry, GyroHeadingOverridesWheels) {
  Odometry o(true);
  Inertial in{9000, 0};  // the first reading is the zero heading
  o.update(sample(0, 0, 0), &in);
  in = {9000 + 450, 1000};  // 4.5 degrees in a packet (a quarter of the base's fastest turn)
  o.update(sample(20, 0, 0), &in);
  EXPECT_NEAR(o.state().pose.yaw_rad, std::numbers::pi / 40, 1e-9);
  EXPECT_NEAR(o.state().w_radps, 10.0 * std::numbers::pi / 180.0, 1e-9);
}

TEST(KobukiOdometry, ReseedKeepsThePoseAcrossAGap) {
  Odometry o(true);
  Inertial in{0, 0};
  o.update(sample(0, 0, 0), &in);
  o.update(sample(20, 100, 100), &in);
  const Pose2d before = o.state().pose;
  o.reseed();
  in = {12000, 0};  // the base turned and moved while the link was down
  o.update(sample(5000, 30000, 20000), &in);
  EXPECT_DOUBLE_EQ(o.state().pose.x_m, before.x_m);
  EXPECT_DOUBLE_EQ(o.state().pose.yaw_rad, before.yaw_rad);
  o.update(sample(5020, 30010, 30010 - 10000), &in);
  EXPECT_NEAR(o.state().pose.yaw_rad, before.yaw_rad, 1e-9);  // heading continues from where it was
}

// A short gap (a cable pulled and put back, the base driving on at its last command): the base's clock ran
// the same time, and the wheels' travel during it is integrated. A base that restarted (its clock does not
// match) or a gap too long for the counters re-seeds, and says so.
TEST(KobukiOdometry, ResumeTakesTheMotionOfAShortGap) {
  Odometry o(true);
  Inertial in{0, 0};
  o.update(sample(0, 0, 0), &in);
  o.update(sample(20, 100, 100), &in);
  const Pose2d before = o.state().pose;
  o.resume(2.0);
  in = {1000, 0};                // 10 degrees turned by the gyro
  constexpr int kTicks = 20000;  // 1.7 m on each wheel
  o.update(sample(2020, 100 + kTicks, 100 + kTicks), &in);
  const double travel = kTicks * kTickToRad * kWheelRadiusM;
  EXPECT_NEAR(o.state().pose.x_m - before.x_m, travel, 1e-9);
  EXPECT_NEAR(o.state().pose.yaw_rad, 10.0 * std::numbers::pi / 180.0, 1e-9);
  EXPECT_EQ(o.discontinuities(), 0u);

  const Pose2d resumed = o.state().pose;
  o.resume(2.0);
  o.update(sample(40, 5000, 5000), &in);  // the base restarted: its clock says 40 ms
  EXPECT_DOUBLE_EQ(o.state().pose.x_m, resumed.x_m);
  EXPECT_EQ(o.discontinuities(), 1u);

  o.resume(5.0);  // too long for the counters
  o.update(sample(5040, 9000, 9000), &in);
  EXPECT_DOUBLE_EQ(o.state().pose.x_m, resumed.x_m);
  EXPECT_EQ(o.discontinuities(), 2u);
  o.update(sample(5060, 9100, 9100), &in);  // and goes on from there, heading 10 degrees
  EXPECT_NEAR(std::hypot(o.state().pose.x_m - resumed.x_m, o.state().pose.y_m - resumed.y_m),
              100 * kTickToRad * kWheelRadiusM, 1e-9);
}

TEST(KobukiOdometry, WrapAngle) {
  EXPECT_NEAR(std::abs(wrap_angle(3 * std::numbers::pi)), std::numbers::pi, 1e-9);
  EXPECT_NEAR(std::abs(wrap_angle(-3 * std::numbers::pi)), std::numbers::pi, 1e-9);
  EXPECT_NEAR(wrap_angle(0.5), 0.5, 1e-12);
  EXPECT_EQ(wrap_angle(std::nan("")), 0.0);
}

// A packet that passed the checksum by chance with bit 15 of an encoder flipped: 2.8 m of one wheel in 20 ms.
// Found by a day's soak (seed 9): two such packets moved the pose 1.4 m each, the person's track with it,
// and the robot turned away from them and lost them for 25 s.
TEST(KobukiOdometry, AnImplausibleStepIsLeftOut) {
  Odometry o(false);
  o.update(sample(0, 1000, 1000), nullptr);
  o.update(sample(20, 1010, 1010), nullptr);  // 10 ticks: 8.5 mm
  const double step_m = 10 * kTickToRad * kWheelRadiusM;
  EXPECT_NEAR(o.state().pose.x_m, step_m, 1e-12);
  o.update(sample(40, static_cast<std::uint16_t>(1020 ^ 0x8000), 1020), nullptr);
  EXPECT_NEAR(o.state().pose.x_m, step_m, 1e-12) << "the corrupted step was taken";
  EXPECT_EQ(o.implausible_steps(), 1u);
  o.update(sample(60, 1030, 1030), nullptr);  // from the last good counters: 20 ticks
  EXPECT_NEAR(o.state().pose.x_m, 3 * step_m, 1e-12);
  EXPECT_NEAR(o.state().pose.yaw_rad, 0.0, 1e-12);
  EXPECT_EQ(o.discontinuities(), 0u);
  // The fastest the base really drives is taken: 0.7 m/s ahead for one packet.
  const auto fast = static_cast<std::uint16_t>(1030 + std::lround(0.7 * 0.02 / (kTickToRad * kWheelRadiusM)));
  o.update(sample(80, fast, fast), nullptr);
  EXPECT_NEAR(o.state().v_mps, 0.7, 0.01);
  EXPECT_EQ(o.implausible_steps(), 1u);
}

TEST(KobukiOdometry, AGyroHeadingThatJumpsIsLeftOut) {
  Odometry o(true);
  Inertial in{0, 0};
  o.update(sample(0, 0, 0), &in);
  in = {9000, 0};  // 90 degrees in 20 ms
  o.update(sample(20, 0, 0), &in);
  EXPECT_NEAR(o.state().pose.yaw_rad, 0.0, 1e-12);
  EXPECT_EQ(o.implausible_steps(), 1u);
  in = {100, 500};
  o.update(sample(40, 0, 0), &in);
  EXPECT_NEAR(o.state().pose.yaw_rad, std::numbers::pi / 180.0, 1e-9);
}

TEST(KobukiOdometry, CountersThatStayFarOffReseed) {
  Odometry o(false);
  o.update(sample(0, 1000, 1000), nullptr);
  for (int i = 1; i <= Odometry::kMaxImplausibleInRow; ++i) {
    o.update(sample(static_cast<std::uint16_t>(20 * i), static_cast<std::uint16_t>(30000 + 10 * i), 30000),
             nullptr);
  }
  EXPECT_EQ(o.discontinuities(), 1u);
  o.update(sample(100, 30040, 30000), nullptr);  // re-seeds here
  o.update(sample(120, 30050, 30010), nullptr);
  EXPECT_NEAR(o.state().pose.x_m, 10 * kTickToRad * kWheelRadiusM, 1e-12);
}

}  // namespace
}  // namespace followd::kobuki
