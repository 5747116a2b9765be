// SPDX-License-Identifier: Apache-2.0
// Rate limiting of velocity commands.
#include "control/limits.hpp"

#include <algorithm>
#include <cmath>

namespace followd::control {

double finite_or_zero(double x) {
  return std::isfinite(x) ? x : 0.0;
}

void RateLimiter::set_limits(double max_accel, double max_decel, double max_jerk) {
  max_accel_ = std::max(1e-6, finite_or_zero(max_accel));
  max_decel_ = std::max(1e-6, finite_or_zero(max_decel));
  max_jerk_ = std::max(1e-6, finite_or_zero(max_jerk));
}

double RateLimiter::step(double target, double dt_s) {
  target = finite_or_zero(target);
  if (!(dt_s > 0) || !std::isfinite(dt_s)) return value_;
  const double error = target - value_;
  // Slowing down (toward zero or through it) may use the deceleration limit.
  const double limit = value_ * error < 0 ? max_decel_ : max_accel_;
  // The acceleration falls off as sqrt(jerk·|error|) so that it can reach zero, at the jerk limit, by the
  // time the value reaches the target.
  const double wanted = std::copysign(std::min(limit, std::sqrt(max_jerk_ * std::abs(error))), error);
  accel_ = std::clamp(wanted, accel_ - max_jerk_ * dt_s, accel_ + max_jerk_ * dt_s);
  double next = value_ + accel_ * dt_s;
  if ((target - value_) * (target - next) <= 0) {  // reached or crossed the target
    next = target;
    accel_ = 0;
  }
  value_ = next;
  return value_;
}

double RateLimiter::brake(double target, double dt_s, double decel) {
  target = finite_or_zero(target);
  if (!(dt_s > 0) || !std::isfinite(dt_s)) return value_;
  const double max_step = std::max(0.0, decel) * dt_s;
  value_ = value_ + std::clamp(target - value_, -max_step, max_step);
  accel_ = 0;
  return value_;
}

}  // namespace followd::control
