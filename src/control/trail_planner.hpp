// SPDX-License-Identifier: Apache-2.0
// Whether the robot drives straight at the person or along the way they walked: a small state machine whose
// states are named and whose every transition says why. The follow pipeline measures the situation each
// tick (the person in view, the lidar blocked, the trail bending, ...); the planner decides. Pure logic;
// thread-bound; no allocation.
#pragma once

#include <cstdint>

namespace followd::control {

enum class TrailMode : std::uint8_t {
  kDirect,      // straight at the person (the paper's go-to-human rule)
  kAlongTrail,  // along the person's trail: they walked round something, or went out of sight round it
  kBlocked,     // along the trail, exactly, with the lidar seeing something between (now or within 1 s)
};
const char* trail_mode_name(TrailMode mode);

/// What the pipeline measured this tick.
struct TrailSituation {
  bool fresh = false;             // the person is tracked, and seen lately
  bool unseen = false;            // ...or not, but within follower.trail_max_s of the last sighting
  bool blocked = false;           // the lidar, looking at the person, sees something nearer than them
  bool blocked_recently = false;  // ...this tick or within the last second
  bool bent = false;              // the way along the trail runs well longer than the straight line
  bool sharp = false;             // the trail alone turns sharply ahead of the robot
  bool on_trail = false;          // the robot is near the trail and has been reaching its points
  bool walked_on = false;         // the person turned without stopping (the follower did not hold lately)
  bool among_obstacles = false;   // the lidar met walls or bodies near the robot lately
};

class TrailPlanner {
 public:
  /// Takes this tick's situation; returns the mode to drive in.
  TrailMode update(const TrailSituation& s);
  TrailMode mode() const { return mode_; }
  bool trailing() const { return mode_ != TrailMode::kDirect; }
  /// Whether the last update changed the mode, and why it did (or why it stayed, when unchanged).
  bool changed() const { return changed_; }
  const char* reason() const { return reason_; }
  void reset();

 private:
  TrailMode mode_ = TrailMode::kDirect;
  bool changed_ = false;
  const char* reason_ = "start";
};

}  // namespace followd::control
