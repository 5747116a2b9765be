// SPDX-License-Identifier: Apache-2.0
// Wheel odometry from the Kobuki's encoders (hardware.md 1.7).
#include "drivers/kobuki/odometry.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "drivers/kobuki/diff_drive.hpp"

namespace followd::kobuki {

double wrap_angle(double a) {
  if (!std::isfinite(a)) return 0.0;
  a = std::fmod(a + std::numbers::pi, 2.0 * std::numbers::pi);
  if (a < 0) a += 2.0 * std::numbers::pi;
  return a - std::numbers::pi;
}

namespace {
std::int16_t delta16(std::uint16_t now, std::uint16_t last) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(now - last));
}
double gyro_angle_rad(const Inertial& in) {
  return static_cast<double>(in.angle_cdeg) / 100.0 * std::numbers::pi / 180.0;
}
}  // namespace

void Odometry::reset() {
  state_ = {};
  seeded_ = false;
}

void Odometry::update(const BasicSensorData& basic, const Inertial* inertial) {
  const bool after_gap = resuming_;
  if (resuming_) {
    resuming_ = false;
    constexpr double kClockToleranceS = 0.25;
    const double base_dt_s =
        static_cast<double>(static_cast<std::uint16_t>(basic.timestamp_ms - last_timestamp_)) / 1000.0;
    if (!(gap_s_ >= 0 && gap_s_ <= kMaxResumeS && std::abs(base_dt_s - gap_s_) <= kClockToleranceS)) {
      seeded_ = false;
      ++discontinuities_;
    }
  }
  if (!seeded_) {
    last_left_ = basic.left_encoder;
    last_right_ = basic.right_encoder;
    last_timestamp_ = basic.timestamp_ms;
    if (inertial != nullptr) {
      gyro_offset_rad_ = gyro_angle_rad(*inertial) - state_.pose.yaw_rad;
      last_gyro_rad_ = gyro_angle_rad(*inertial);
    }
    seeded_ = true;
    implausible_in_row_ = 0;
    state_.v_mps = state_.w_radps = 0;
    return;
  }
  const double dl = kTickToRad * delta16(basic.left_encoder, last_left_);
  const double dr = kTickToRad * delta16(basic.right_encoder, last_right_);
  const double dt_s =
      static_cast<double>(static_cast<std::uint16_t>(basic.timestamp_ms - last_timestamp_)) / 1000.0;
  // A packet whose checksum passed by chance (an 8-bit XOR passes one corrupted packet in 256) can carry any
  // counter: a flipped bit 15 of an encoder is 2.8 m of one wheel. A step faster than the base can turn its
  // wheels, or a heading step faster than it can turn, is not motion: the packet is left out and the next
  // step is taken from the last good counters. (After a link gap the step is the gap's motion, judged by the
  // base's clock instead.) Several in a row mean the counters really moved (a base restarted without a gap
  // in the stream): the next sample re-seeds, counted as a discontinuity.
  if (!after_gap) {
    const double period_s = std::clamp(dt_s, kNominalPeriodS, kMaxPlausiblePeriodS);
    const double max_wheel_rad = (kMaxWheelSpeedMps * period_s + kWheelSlackM) / kWheelRadiusM;
    bool implausible = std::abs(dl) > max_wheel_rad || std::abs(dr) > max_wheel_rad;
    if (use_gyro_ && inertial != nullptr) {
      const double dyaw = wrap_angle(gyro_angle_rad(*inertial) - last_gyro_rad_);
      implausible = implausible || std::abs(dyaw) > kMaxYawRateRadps * period_s + kYawSlackRad;
    }
    if (implausible) {
      ++implausible_;
      if (++implausible_in_row_ >= kMaxImplausibleInRow) {
        seeded_ = false;
        ++discontinuities_;
      }
      return;
    }
  }
  implausible_in_row_ = 0;
  if (inertial != nullptr) last_gyro_rad_ = gyro_angle_rad(*inertial);
  last_left_ = basic.left_encoder;
  last_right_ = basic.right_encoder;
  last_timestamp_ = basic.timestamp_ms;
  state_.left_wheel_rad += dl;
  state_.right_wheel_rad += dr;

  const double ds = kWheelRadiusM * (dl + dr) / 2.0;
  const double dpsi = wrap_angle(kWheelRadiusM * (dr - dl) / kWheelbaseM);
  Pose2d& p = state_.pose;
  p.x_m += std::cos(p.yaw_rad) * ds;
  p.y_m += std::sin(p.yaw_rad) * ds;
  p.yaw_rad = wrap_angle(p.yaw_rad + dpsi);
  if (dt_s > 0) {
    state_.v_mps = ds / dt_s;
    state_.w_radps = dpsi / dt_s;
  }
  if (use_gyro_ && inertial != nullptr) {
    p.yaw_rad = wrap_angle(gyro_angle_rad(*inertial) - gyro_offset_rad_);
    state_.w_radps = static_cast<double>(inertial->angle_rate_cdegps) / 100.0 * std::numbers::pi / 180.0;
  }
}

}  // namespace followd::kobuki
