// SPDX-License-Identifier: Apache-2.0
// Wheel odometry from Basic Sensor Data, wrap-safe over the 16-bit encoders and timestamp, with optional gyro
// heading; kobuki_core's DiffDrive::update and ECL's pose composition. Thread-bound.
#pragma once

#include <cstdint>
#include <numbers>
#include <optional>

#include "drivers/kobuki/protocol.hpp"

namespace followd::kobuki {

struct Pose2d {
  double x_m = 0, y_m = 0, yaw_rad = 0;
};

struct OdometryState {
  Pose2d pose;                // in the odometry frame (where the robot started)
  double v_mps = 0;           // forward speed
  double w_radps = 0;         // yaw rate
  double left_wheel_rad = 0;  // cumulative wheel angles
  double right_wheel_rad = 0;
};

double wrap_angle(double a);

class Odometry {
 public:
  explicit Odometry(bool use_gyro_heading) : use_gyro_(use_gyro_heading) {}
  /// One feedback packet; `inertial` when the packet carried one.
  void update(const BasicSensorData& basic, const Inertial* inertial);
  /// After a gap in the stream: the next sample re-seeds the encoders and the gyro offset so the pose
  /// continues where it was instead of jumping by whatever happened during the gap.
  void reseed() {
    seeded_ = false;
    resuming_ = false;
  }
  /// After a gap of `gap_s` on the driver's clock (a reconnect), before the first sample after it: when the
  /// base's own clock ran the same time (the same base, not restarted) and the gap is short enough for the
  /// 16-bit counters to tell the wheels' travel (kMaxResumeS), the motion during the gap (the base keeps its
  /// last command while its link is down) is integrated; otherwise the sample re-seeds, and the pose has
  /// missed that motion (counted in discontinuities()).
  void resume(double gap_s) {
    resuming_ = seeded_;
    gap_s_ = gap_s;
  }
  static constexpr double kMaxResumeS = 3.0;  // 0.7 m/s for 3 s is 2.1 m: 25000 ticks, inside ±32767
  std::uint64_t discontinuities() const { return discontinuities_; }
  /// Packets left out because their counters stepped faster than the base can move (see update()).
  std::uint64_t implausible_steps() const { return implausible_; }
  // The plausibility bounds of one packet's step: the Kobuki's wheels turn at most about 1 m/s at the rim
  // (0.7 m/s ahead and 180 deg/s on the spot), so 1.5 m/s with slack; a step is judged over the base's own
  // time since the last packet, taken between the nominal 20 ms and 100 ms.
  static constexpr double kMaxWheelSpeedMps = 1.5;
  static constexpr double kWheelSlackM = 0.005;
  static constexpr double kMaxYawRateRadps = 2 * std::numbers::pi;
  static constexpr double kYawSlackRad = 0.05;
  static constexpr double kNominalPeriodS = 0.02;
  static constexpr double kMaxPlausiblePeriodS = 0.1;
  static constexpr int kMaxImplausibleInRow = 3;
  void reset();
  const OdometryState& state() const { return state_; }

 private:
  bool use_gyro_;
  bool seeded_ = false;
  bool resuming_ = false;
  double gap_s_ = 0;
  std::uint64_t discontinuities_ = 0;
  std::uint64_t implausible_ = 0;
  int implausible_in_row_ = 0;
  double last_gyro_rad_ = 0;
  std::uint16_t last_left_ = 0, last_right_ = 0, last_timestamp_ = 0;
  double gyro_offset_rad_ = 0;
  OdometryState state_;
};

}  // namespace followd::kobuki
