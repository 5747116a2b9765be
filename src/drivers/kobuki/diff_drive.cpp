// SPDX-License-Identifier: Apache-2.0
// Kobuki kinematics: (v, ω) → Base Control (speed, radius) and back.
#include "drivers/kobuki/diff_drive.hpp"

#include <cmath>
#include <limits>

namespace followd::kobuki {
namespace {

constexpr double kEpsilon = 1e-4;  // kobuki_core's threshold for "zero" v and ω

std::int16_t bound(double v) {
  if (!std::isfinite(v)) return 0;
  constexpr double lo = std::numeric_limits<std::int16_t>::min();
  constexpr double hi = std::numeric_limits<std::int16_t>::max();
  // kobuki_core assigns the double to a short after bounding, which truncates toward zero.
  return static_cast<std::int16_t>(v < lo ? lo : (v > hi ? hi : v));
}

}  // namespace

BaseControl to_base_control(double v_mps, double w_radps) {
  if (!std::isfinite(v_mps) || !std::isfinite(w_radps)) return {};
  const double b_mm = kWheelbaseM * 1000.0;
  if (std::abs(w_radps) < kEpsilon) return {bound(1000.0 * v_mps), 0};
  const double radius_mm = 1000.0 * v_mps / w_radps;
  if (std::abs(v_mps) < kEpsilon || std::abs(radius_mm) <= 1.0) {
    return {bound(b_mm * w_radps / 2.0), 1};
  }
  const double speed =
      radius_mm > 0 ? (radius_mm + b_mm / 2.0) * w_radps : (radius_mm - b_mm / 2.0) * w_radps;
  return {bound(speed), bound(radius_mm)};
}

Twist from_base_control(BaseControl command) {
  const double b_mm = kWheelbaseM * 1000.0;
  const double speed = command.speed_mmps;
  if (command.radius_mm == 0) return {speed / 1000.0, 0.0};
  if (command.radius_mm == 1 || command.radius_mm == -1) {
    return {0.0, 2.0 * speed / b_mm};
  }
  const double r = command.radius_mm;
  // speed is the outer wheel's: |r| + b/2 from the centre of the arc.
  const double w = r > 0 ? speed / (r + b_mm / 2.0) : speed / (r - b_mm / 2.0);
  return {w * r / 1000.0, w};
}

}  // namespace followd::kobuki
