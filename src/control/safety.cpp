// SPDX-License-Identifier: Apache-2.0
// The safety supervisor.
#include "control/safety.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace followd::control {

const char* safety_reason_text(std::uint32_t reasons) {
  static constexpr std::pair<std::uint32_t, const char*> kNames[] = {{kBumper, "bumper"},
                                                                     {kCliff, "cliff"},
                                                                     {kWheelDrop, "wheel drop"},
                                                                     {kContactLatched, "contact hold"},
                                                                     {kObstacle, "obstacle ahead"},
                                                                     {kStaleDetection, "stale detection"},
                                                                     {kLinkDown, "base link down"},
                                                                     {kImuLost, "IMU lost"},
                                                                     {kCameraLost, "cameras lost"},
                                                                     {kOverrun, "control loop overrun"},
                                                                     {kBatteryLow, "battery low"},
                                                                     {kBadCommand, "non-finite command"},
                                                                     {kContactSide, "toward the side hit"}};
  // One buffer per reason set would be unbounded; a thread-local buffer keeps this allocation-free after
  // first use.
  thread_local char text[256];
  std::size_t at = 0;
  text[0] = '\0';
  for (const auto& [bit, name] : kNames) {
    if ((reasons & bit) == 0) continue;
    const int n = std::snprintf(text + at, sizeof text - at, "%s%s", at ? ", " : "", name);
    if (n < 0 || static_cast<std::size_t>(n) >= sizeof text - at) break;
    at += static_cast<std::size_t>(n);
  }
  return at ? text : "none";
}

SafetySupervisor::SafetySupervisor(const SafetyConfig& safety, const FollowerConfig& limits)
    : config_(safety),
      limits_(limits),
      v_(limits.max_accel_mps2, limits.max_decel_mps2, limits.max_jerk_mps3),
      w_(limits.max_yaw_accel_radps2, limits.max_yaw_accel_radps2, 10 * limits.max_yaw_accel_radps2) {}

void SafetySupervisor::set_config(const SafetyConfig& safety, const FollowerConfig& limits) {
  config_ = safety;
  limits_ = limits;
}

SafetyOutput SafetySupervisor::apply(const VelocityCommand& wanted, const SafetyInputs& in, double dt_s) {
  SafetyOutput out;
  if (!std::isfinite(dt_s) || dt_s < 0) dt_s = 0;
  TimeNs now = in.now_ns;
  if (now < last_now_ns_) now = last_now_ns_;  // time going backwards: treat as no time passing
  last_now_ns_ = now;

  VelocityCommand cmd = wanted;
  if (!std::isfinite(cmd.v_mps) || !std::isfinite(cmd.w_radps)) {
    out.reasons |= kBadCommand;
    cmd = {};
  }

  // Contacts: zero at once, latched until clear for contact_hold_s.
  const bool contact = in.bumper != 0 || in.cliff != 0 || in.wheel_drop != 0;
  if (in.bumper) out.reasons |= kBumper;
  if (in.cliff) out.reasons |= kCliff;
  if (in.wheel_drop) out.reasons |= kWheelDrop;
  if (contact) {
    contact_active_ = true;
    hit_side_ |= static_cast<std::uint8_t>((in.bumper | in.cliff) & (kSideRight | kSideCentre | kSideLeft));
    if (in.wheel_drop) hit_side_ |= kSideCentre;
    contact_clear_ns_ = now;
  } else if (contact_active_) {
    contact_active_ = false;
    contact_clear_ns_ = now;
  }
  const double since_clear = ns_to_s(now - contact_clear_ns_);
  const bool latched = !contact && hit_side_ != kSideNone && since_clear < config_.contact_hold_s;
  if (latched) out.reasons |= kContactLatched;
  if (!contact && hit_side_ != kSideNone &&
      since_clear >= config_.contact_hold_s + config_.contact_memory_s) {
    hit_side_ = kSideNone;
  }

  if (!in.base_link_up) out.reasons |= kLinkDown;
  const bool hard_stop = contact || latched || !in.base_link_up;

  // Conditions that bring the robot to a controlled stop.
  if (in.battery_dangerous) out.reasons |= kBatteryLow;
  if (in.imu_enabled && !in.imu_healthy) out.reasons |= kImuLost;
  if (!in.camera_healthy) out.reasons |= kCameraLost;
  if (in.overrun_periods > config_.max_overrun_ticks) out.reasons |= kOverrun;
  const bool stale =
      in.last_detection_ns == 0 || ns_to_s(now - in.last_detection_ns) > config_.detection_timeout_s;
  if (stale) out.reasons |= kStaleDetection;
  const bool soft_stop = (out.reasons & (kBatteryLow | kImuLost | kCameraLost | kOverrun | kBadCommand)) != 0;

  if (hard_stop) {
    cmd = {};
    v_.reset(0);
    w_.reset(0);
  } else {
    // Absolute limits whatever the follower asked for.
    const double v_min = limits_.allow_reverse ? -limits_.max_speed_mps : 0.0;
    cmd.v_mps = std::clamp(cmd.v_mps, v_min, limits_.max_speed_mps);
    cmd.w_radps = std::clamp(cmd.w_radps, -limits_.max_yaw_rate_radps, limits_.max_yaw_rate_radps);
    if (in.lidar_enabled && in.lidar_valid && std::isfinite(in.lidar_range_m) &&
        in.lidar_range_m < config_.min_clearance_m) {
      out.reasons |= kObstacle;
      cmd.v_mps = std::min(cmd.v_mps, 0.0);
    }
    if (hit_side_ != kSideNone && cmd.v_mps > 0) {
      // After a contact the robot may turn away from the side that was hit, but not drive into it.
      const bool into = (hit_side_ & kSideCentre) || ((hit_side_ & kSideLeft) && cmd.w_radps >= 0) ||
                        ((hit_side_ & kSideRight) && cmd.w_radps <= 0);
      if (into) {
        out.reasons |= kContactSide;
        cmd.v_mps = 0;
      }
    }
    // A stale detection still lets the follower drive the person's trail, slowly and for a while.
    const bool trail = stale && !soft_stop && in.trailing && in.last_detection_ns != 0 &&
                       ns_to_s(now - in.last_detection_ns) <= limits_.trail_max_s;
    if (trail) cmd.v_mps = std::min(cmd.v_mps, limits_.trail_speed_mps);
    if (soft_stop || (stale && !trail)) {
      // Decelerate to a stop (never faster than the follower asked); a stale detection still allows the
      // follower's search turn in place.
      const bool may_turn = stale && !soft_stop && in.searching;
      const double bv = v_.brake(0.0, dt_s, limits_.max_decel_mps2);
      cmd.v_mps = may_turn ? 0.0 : (std::abs(cmd.v_mps) < std::abs(bv) ? cmd.v_mps : bv);
      if (!may_turn) {
        const double bw = w_.brake(0.0, dt_s, limits_.max_yaw_accel_radps2);
        cmd.w_radps = std::abs(cmd.w_radps) < std::abs(bw) ? cmd.w_radps : bw;
      }
    }
    v_.reset(cmd.v_mps);
    w_.reset(cmd.w_radps);
  }
  out.command = cmd;
  return out;
}

}  // namespace followd::control
