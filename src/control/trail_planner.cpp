// SPDX-License-Identifier: Apache-2.0
// The trail planner's transitions.
#include "control/trail_planner.hpp"

namespace followd::control {

const char* trail_mode_name(TrailMode mode) {
  switch (mode) {
    case TrailMode::kDirect:
      return "direct";
    case TrailMode::kAlongTrail:
      return "along the trail";
    case TrailMode::kBlocked:
      return "blocked";
  }
  return "?";
}

void TrailPlanner::reset() {
  mode_ = TrailMode::kDirect;
  changed_ = false;
  reason_ = "start";
}

TrailMode TrailPlanner::update(const TrailSituation& s) {
  const bool trailing = mode_ != TrailMode::kDirect;
  bool drive_trail = trailing;
  const char* why = reason_;
  if (!s.fresh && !s.unseen) {
    drive_trail = false;
    why = "the person is out of sight too long";
  } else if (s.blocked) {
    drive_trail = true;
    why = "something stands between the robot and the person";
  } else if (s.unseen && ((s.bent && s.among_obstacles) || s.blocked_recently || trailing)) {
    drive_trail = true;
    why = "the person went out of sight round something: the trail is driven to its end";
  } else if (s.bent && (s.among_obstacles || (s.sharp && s.on_trail && s.walked_on))) {
    // Among walls or bodies the lidar met lately, or where the path turns sharply ahead of a robot on it:
    // where the person walked is clear.
    drive_trail = true;
    why = s.among_obstacles ? "the person walked round something among obstacles"
                            : "the person's path turns sharply ahead";
  } else if (trailing && s.fresh && !s.bent) {
    drive_trail = false;
    why = "back on the straight line to the person";
  }
  TrailMode next = TrailMode::kDirect;
  if (drive_trail) next = s.blocked || s.blocked_recently ? TrailMode::kBlocked : TrailMode::kAlongTrail;
  if (next == TrailMode::kAlongTrail && mode_ == TrailMode::kBlocked && why == reason_)
    why = "nothing stands between any more: the rest of the trail is driven";
  changed_ = next != mode_;
  if (changed_) reason_ = why;
  mode_ = next;
  return mode_;
}

}  // namespace followd::control
