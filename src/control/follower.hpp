// SPDX-License-Identifier: Apache-2.0
// The paper's follower: GoToHuman(ξ − d) while ‖ξ − d‖ ≥ ε, else stop; a PID on range error and on bearing
// with windup limits and derivative on measurement, plus the person's own speed as feed-forward. Turns in
// place toward a person behind, searches when the person is lost. Pure logic; thread-bound; no allocation.
#pragma once

#include <cstdint>

#include "control/limits.hpp"
#include "core/config.hpp"
#include "core/time.hpp"

namespace followd::control {

enum class FollowerState : std::uint8_t { kIdle, kFollow, kHold, kSearch, kLost, kSafetyStop };
const char* follower_state_name(FollowerState s);

/// What the follower needs to know about the person (from the tracker), in the base frame.
struct TargetInput {
  bool valid = false;  // a confirmed track
  double age_s = 0;    // since the newest observation that supported it
  double range_m = 0;
  double bearing_rad = 0;
  double vx_mps = 0, vy_mps = 0;  // the person's velocity over ground, in the base frame
  double position_sigma_m = 0;    // the tracker's uncertainty: the decisions' margins widen with it
  // On the person's trail: range is the way along it (plus the standoff once they are out of sight), bearing
  // that of the next point on it; age_s does not count as the detection latency.
  bool trail = false;
  // The person's beacon code is being read on the wearers in view: neither driven to nor searched for yet.
  bool reading_code = false;
};

struct FollowerOutput {
  VelocityCommand command;
  FollowerState state = FollowerState::kIdle;
  bool changed = false;     // the state changed on this tick
  const char* reason = "";  // why, when it changed
};

/// The distance the follower keeps from a person walking away at `away_mps`: the standoff plus what the robot
/// covers before it sees them stop (`latency_s` and the configured reaction) and while it brakes. The paper's
/// d for a person who stands.
double aimed_distance_m(const FollowerConfig& config, double away_mps, double latency_s);

class Follower {
 public:
  explicit Follower(const FollowerConfig& config);
  void set_config(const FollowerConfig& config);
  /// One control tick of `dt_s`. `safety_stop` is the supervisor's verdict from the previous tick.
  FollowerOutput update(const TargetInput& target, double dt_s, bool safety_stop);
  FollowerState state() const { return state_; }
  /// The distance the follower aims for now (the speed-aware standoff; d while the person stands).
  double aimed_distance() const { return aim_m_; }

 private:
  void enter(FollowerState s, const char* why, FollowerOutput& out);
  VelocityCommand follow(const TargetInput& t, double dt_s);
  void reset_pid();

  FollowerConfig config_;
  FollowerState state_ = FollowerState::kIdle;
  RateLimiter v_limiter_, w_limiter_;
  double range_integral_ = 0, bearing_integral_ = 0;
  double last_range_ = 0, last_bearing_ = 0;
  bool have_last_ = false;
  double lost_for_s_ = 0;  // since the track was last valid
  double last_seen_bearing_rad_ = 0;
  double searched_s_ = 0, searched_rad_ = 0;
  bool ever_seen_ = false;
  bool person_moving_ = false;
  double standing_s_ = 0;        // how long a walker's speed has stayed below standing_mps
  double walking_s_ = 0;         // how long a stander's speed has stayed above walking_mps
  double since_switch_s_ = 1e9;  // since the last switch between follow and hold
  bool rotating_ = false;        // turning in place toward a person far to the side or behind
  double latency_s_ = -1;        // the observations' mean age at the tick (-1: none yet)
  double aim_m_;                 // the distance aimed for: d until a walker is followed
  bool coasting_ = false;
};

}  // namespace followd::control
