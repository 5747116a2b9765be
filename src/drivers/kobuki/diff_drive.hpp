// SPDX-License-Identifier: Apache-2.0
// Kobuki kinematics: (v, ω) → Base Control (speed, radius) exactly as kobuki_core converts it, and the
// inverse.
#pragma once

#include <cstdint>

namespace followd::kobuki {

constexpr double kWheelbaseM = 0.230;                        // hardware.md 1.6
constexpr double kWheelRadiusM = 0.035;                      // hardware.md 1.6
constexpr double kTickToRad = 0.002436916871363930187454;    // hardware.md 1.6
constexpr double kMaxSpeedMps = 0.70;                        // hardware.md 1.6
constexpr double kMaxYawRateRadps = 3.14159265358979323846;  // 180 deg/s, hardware.md 1.6

struct BaseControl {
  std::int16_t speed_mmps = 0;
  std::int16_t radius_mm = 0;
  bool operator==(const BaseControl&) const = default;
};

/// kobuki_core DiffDrive::velocityCommands: straight (radius 0), pure rotation (radius 1, speed ω·b/2),
/// arcs with the outer wheel's speed, both fields clamped to int16 (the speed computed from the unclamped
/// radius).
BaseControl to_base_control(double v_mps, double w_radps);

/// What a Base Control command asks of the wheels: (v, ω) of the robot's centre.
struct Twist {
  double v_mps = 0;
  double w_radps = 0;
};
Twist from_base_control(BaseControl command);

}  // namespace followd::kobuki
