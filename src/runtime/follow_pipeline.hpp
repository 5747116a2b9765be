// SPDX-License-Identifier: Apache-2.0
// One control tick's logic: observations → tracker → follower → safety → command, with transitions logged
// through a lock-free queue. The same code runs in the daemon's control thread, the simulation and the tests.
// Thread-bound; no allocation and no lock.
#pragma once

#include <array>
#include <cstdint>

#include "control/follower.hpp"
#include "control/safety.hpp"
#include "control/trail.hpp"
#include "control/trail_planner.hpp"
#include "core/config.hpp"
#include "core/observation.hpp"
#include "runtime/log_queue.hpp"
#include "tracking/people_tracker.hpp"

namespace followd::runtime {

/// The world as the control thread sees it at one tick (from the device mailboxes).
struct TickInputs {
  TimeNs now_ns = 0;
  double dt_s = 0;
  tracking::RobotPose robot;          // odometry pose
  std::uint64_t odometry_breaks = 0;  // the odometry's discontinuities so far (a motion it missed)
  control::SafetyInputs safety;       // filled by the caller except now/last_detection/searching
  bool lidar_valid = false;
  double lidar_range_m = 0;
  TimeNs lidar_stamp_ns = 0;
};

/// What one tick decided; trivially copyable so that it can go through a mailbox.
struct TickRecord {
  TimeNs now_ns = 0;
  std::uint64_t seq = 0;
  tracking::TrackEstimate estimate;
  control::FollowerState state = control::FollowerState::kIdle;
  control::VelocityCommand wanted;   // the follower's
  control::VelocityCommand command;  // after the safety supervisor
  std::uint32_t safety_reasons = 0;
  std::uint32_t observations = 0;         // applied this tick
  std::uint32_t follow_hold_changes = 0;  // since start: switches between follow and hold
  bool trailing = false;                  // the follower drives along the person's trail
  tracking::TrackList tracks;             // everyone tracked, the followed person marked
  std::uint64_t identity_switches = 0;    // since start: times the followed track id changed
};

/// What a camera's frame processing reads of the last tick, published beside the TickRecord: the track its
/// window follows, and whether anyone else is tracked. A frame copies this (under 200 bytes) rather than the
/// whole record with its track list.
struct CameraView {
  std::uint64_t seq = 0;
  tracking::TrackEstimate estimate;
  std::uint8_t others = 0;  // tracks besides the followed person's (TrackList::others)
};

class FollowPipeline {
 public:
  explicit FollowPipeline(const Config& config);
  /// Applies a reloaded config's tunables (tracker, follower, safety).
  void reconfigure(const Tunables& tunables);
  void begin_tick(const TickInputs& in);
  void observe(const TargetObservation& obs);
  /// Finishes the tick: follower and safety. Call after begin_tick and the observations.
  const TickRecord& end_tick(const TickInputs& in);
  const TickRecord& last() const { return record_; }
  /// The state and safety changes, for a thread that may block to write them out.
  LogQueue& log_queue() { return log_; }

 private:
  // The follower's view of the person: the track, or the way along their trail where the line to them is
  // blocked or they went out of sight.
  control::TargetInput target_input(const tracking::TrackEstimate& est, const TickInputs& in);
  // Hands the tick's observations to the tracker a camera frame at a time, in the order they came.
  void apply_observations();
  tracking::PeopleTracker tracker_;
  bool aruco_ = false;  // the marker's id tells the person from other wearers
  static constexpr std::size_t kPending = 16;
  std::array<TargetObservation, kPending> pending_{};
  std::size_t pending_count_ = 0;
  FollowerConfig follower_config_;
  control::Trail trail_;
  control::ObstacleMemory obstacles_;
  TimeNs last_seen_ns_ = 0;     // the newest tick with a fresh estimate
  TimeNs last_blocked_ns_ = 0;  // ...and with the line to the person blocked
  TimeNs last_reached_ns_ = 0;  // the newest tick the robot reached a point of the trail
  TimeNs last_hold_ns_ = 0;     // ...and the follower held
  std::uint64_t odometry_breaks_ = 0;
  control::TrailPlanner planner_;
  control::Follower follower_;
  control::SafetySupervisor safety_;
  std::uint32_t last_reasons_ = 0;
  bool stopping_ = false;
  TickRecord record_;
  LogQueue log_;
};

}  // namespace followd::runtime
