// SPDX-License-Identifier: Apache-2.0
// Wheel odometry from Basic Sensor Data, wrap-safe over the 16-bit encoders and timestamp, with optional gyro
// heading; kobuki_core's DiffDrive::update and ECL's pose composition. Thread-bound.
#pragma once

#include <cstdint>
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
  /// After a gap in the stream (reconnect): the next sample re-seeds the encoders and the gyro offset so the
  /// pose continues where it was instead of jumping by whatever happened during the gap.
  void reseed() { seeded_ = false; }
  void reset();
  const OdometryState& state() const { return state_; }

 private:
  bool use_gyro_;
  bool seeded_ = false;
  std::uint16_t last_left_ = 0, last_right_ = 0, last_timestamp_ = 0;
  double gyro_offset_rad_ = 0;
  OdometryState state_;
};

}  // namespace followd::kobuki
