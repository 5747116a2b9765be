// SPDX-License-Identifier: Apache-2.0
// The safety supervisor, the last word before the motors: contacts, obstacles, stale detections, device
// health, loop overruns and the battery. Pure logic; thread-bound; no allocation.
#pragma once

#include <cstdint>

#include "control/limits.hpp"
#include "core/config.hpp"
#include "core/time.hpp"

namespace followd::control {

/// Why the supervisor is stopping or restricting the robot (a bit set).
enum SafetyReason : std::uint32_t {
  kSafetyNone = 0,
  kBumper = 1u << 0,
  kCliff = 1u << 1,
  kWheelDrop = 1u << 2,
  kContactLatched = 1u << 3,  // a contact cleared less than contact_hold_s ago
  kObstacle = 1u << 4,        // lidar: something closer than min_clearance_m ahead (forward motion only)
  kStaleDetection = 1u << 5,
  kLinkDown = 1u << 6,
  kImuLost = 1u << 7,
  kCameraLost = 1u << 8,
  kOverrun = 1u << 9,
  kBatteryLow = 1u << 10,   // dangerous level
  kBadCommand = 1u << 11,   // the follower produced a non-finite command
  kContactSide = 1u << 12,  // after a contact: no driving toward the side that was hit
};

/// Text naming every reason in `reasons`, e.g. "bumper, stale detection" (static storage).
const char* safety_reason_text(std::uint32_t reasons);

enum ContactSide : std::uint8_t { kSideNone = 0, kSideRight = 1, kSideCentre = 2, kSideLeft = 4 };

struct SafetyInputs {
  TimeNs now_ns = 0;
  bool base_link_up = false;
  std::uint8_t bumper = 0;      // Kobuki flags: 0x01 right, 0x02 centre, 0x04 left
  std::uint8_t cliff = 0;       // same sides
  std::uint8_t wheel_drop = 0;  // 0x01 right, 0x02 left
  bool battery_dangerous = false;
  bool lidar_enabled = false;
  bool lidar_valid = false;
  double lidar_range_m = 0;
  bool imu_enabled = false;
  bool imu_healthy = true;
  bool camera_healthy = true;        // a frame from some camera within camera_timeout_s
  TimeNs last_detection_ns = 0;      // capture time of the newest observation of the person; 0 = never
  std::int64_t overrun_periods = 0;  // missed control periods in a row
  bool searching = false;            // the follower is turning in place to find the person
  bool trailing = false;             // the follower drives along the person's trail, out of their sight
};

struct SafetyOutput {
  VelocityCommand command;
  std::uint32_t reasons = kSafetyNone;
  bool stopping() const { return (reasons & ~static_cast<std::uint32_t>(kObstacle | kContactSide)) != 0; }
};

class SafetySupervisor {
 public:
  SafetySupervisor(const SafetyConfig& safety, const FollowerConfig& limits);
  void set_config(const SafetyConfig& safety, const FollowerConfig& limits);
  /// Filters the follower's command for one tick of `dt_s`.
  SafetyOutput apply(const VelocityCommand& wanted, const SafetyInputs& in, double dt_s);

 private:
  SafetyConfig config_;
  FollowerConfig limits_;
  RateLimiter v_, w_;            // deceleration of soft stops
  TimeNs contact_clear_ns_ = 0;  // when the last contact cleared
  bool contact_active_ = false;
  std::uint8_t hit_side_ = kSideNone;
  TimeNs last_now_ns_ = 0;
};

}  // namespace followd::control
