// SPDX-License-Identifier: Apache-2.0
// Velocity commands and the limiters that keep them within speed, acceleration and jerk limits.
#pragma once

namespace followd::control {

struct VelocityCommand {
  double v_mps = 0;    // forward
  double w_radps = 0;  // yaw rate, positive left
  bool operator==(const VelocityCommand&) const = default;
};

/// A first-order value with acceleration limits (separate for speeding up and slowing down) and a jerk limit.
/// Reentrant; one per controlled quantity.
class RateLimiter {
 public:
  RateLimiter(double max_accel, double max_decel, double max_jerk) {
    set_limits(max_accel, max_decel, max_jerk);
  }
  void set_limits(double max_accel, double max_decel, double max_jerk);
  /// Moves toward `target` over `dt_s`; returns the new value.
  double step(double target, double dt_s);
  /// Moves toward `target` with deceleration up to `decel` and no jerk limit (for stops).
  double brake(double target, double dt_s, double decel);
  double value() const { return value_; }
  void reset(double value = 0) {
    value_ = value;
    accel_ = 0;
  }

 private:
  double max_accel_ = 1, max_decel_ = 1, max_jerk_ = 10;
  double value_ = 0, accel_ = 0;
};

/// Returns `x` if finite, else 0.
double finite_or_zero(double x);

}  // namespace followd::control
