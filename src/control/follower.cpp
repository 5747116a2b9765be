// SPDX-License-Identifier: Apache-2.0
// The follower state machine and its PID.
#include "control/follower.hpp"

#include <algorithm>
#include <cmath>

namespace followd::control {
namespace {
constexpr double kHoldExitFactor = 2.0;  // hysteresis: leave hold only beyond twice the deadband
constexpr double kLatencyAlpha = 0.02;   // the measured latency's smoothing per tick (about 1 s at 50 Hz)
constexpr double kMinRangeM = 0.2;   // bearing margins are the position margin seen from at least this far
constexpr double kMaxMarginM = 0.3;  // an uncertain track widens the margins no further than this
}  // namespace

double aimed_distance_m(const FollowerConfig& c, double away_mps, double latency_s) {
  if (!c.speed_aware_standoff || !(away_mps > 0) || !std::isfinite(latency_s)) return c.standoff_m;
  const double v = std::min(away_mps, c.max_speed_mps);
  return c.standoff_m + v * (std::max(0.0, latency_s) + c.stop_reaction_s) +
         v * v / (2.0 * c.stop_decel_mps2);
}

const char* follower_state_name(FollowerState s) {
  switch (s) {
    case FollowerState::kIdle:
      return "idle";
    case FollowerState::kFollow:
      return "follow";
    case FollowerState::kHold:
      return "hold";
    case FollowerState::kSearch:
      return "search";
    case FollowerState::kLost:
      return "lost";
    case FollowerState::kSafetyStop:
      return "safety_stop";
  }
  return "?";
}

Follower::Follower(const FollowerConfig& config)
    : config_(config),
      v_limiter_(config.max_accel_mps2, config.max_decel_mps2, config.max_jerk_mps3),
      w_limiter_(config.max_yaw_accel_radps2, config.max_yaw_accel_radps2,
                 10.0 * config.max_yaw_accel_radps2),
      aim_m_(config.standoff_m) {}

void Follower::set_config(const FollowerConfig& config) {
  config_ = config;
  if (!person_moving_) aim_m_ = config.standoff_m;
  v_limiter_.set_limits(config.max_accel_mps2, config.max_decel_mps2, config.max_jerk_mps3);
  w_limiter_.set_limits(config.max_yaw_accel_radps2, config.max_yaw_accel_radps2,
                        10.0 * config.max_yaw_accel_radps2);
}

void Follower::enter(FollowerState s, const char* why, FollowerOutput& out) {
  if (s == state_) return;
  state_ = s;
  out.changed = true;
  if (s == FollowerState::kFollow || s == FollowerState::kHold) since_switch_s_ = 0;
  out.reason = why;
  if (s != FollowerState::kFollow) reset_pid();
  if (s == FollowerState::kSearch) searched_s_ = searched_rad_ = 0;
}

void Follower::reset_pid() {
  range_integral_ = bearing_integral_ = 0;
  have_last_ = false;
}

VelocityCommand Follower::follow(const TargetInput& t, double dt_s) {
  const double range_error = t.range_m - aim_m_;
  const double bearing = t.bearing_rad;
  double d_range = 0, d_bearing = 0;
  if (have_last_ && dt_s > 0) {
    d_range = (t.range_m - last_range_) / dt_s;  // derivative on measurement: no kick when d changes
    d_bearing = std::remainder(bearing - last_bearing_, 2 * M_PI) / dt_s;
  }
  last_range_ = t.range_m;
  last_bearing_ = bearing;
  have_last_ = true;

  const double lim = config_.integral_limit;
  if (config_.ki_range > 0) {
    range_integral_ =
        std::clamp(range_integral_ + range_error * dt_s, -lim / config_.ki_range, lim / config_.ki_range);
  }
  if (config_.ki_bearing > 0) {
    bearing_integral_ =
        std::clamp(bearing_integral_ + bearing * dt_s, -lim / config_.ki_bearing, lim / config_.ki_bearing);
  }
  // The person's own speed along the robot's heading: without it a P controller lags by v/kp.
  const double feedforward = config_.velocity_feedforward * t.vx_mps * std::max(0.0, std::cos(bearing));
  // The error is range − d and d is constant, so the derivative of the error is that of the measurement.
  double v = feedforward + config_.kp_range * range_error + config_.ki_range * range_integral_ +
             config_.kd_range * d_range;
  double w =
      config_.kp_bearing * bearing + config_.ki_bearing * bearing_integral_ + config_.kd_bearing * d_bearing;
  // Hysteresis: once turning in place, it turns until the person is well inside the limit.
  rotating_ =
      std::abs(bearing) >= config_.rotate_in_place_rad - (rotating_ ? config_.rotate_exit_margin_rad : 0);
  if (rotating_) {
    v = 0;  // the person is behind or far to the side: turn toward them first (rear camera case)
  } else {
    v *= std::max(0.0, std::cos(bearing));  // less speed while the person is off to the side
  }
  if (coasting_) v = std::min(v, std::max(0.0, v_limiter_.value()));  // on a prediction: never speed up
  if (config_.speed_aware_standoff && !config_.allow_reverse) {
    // Never faster than the robot can stop from before d if the person stops now: near the standoff the
    // robot brakes on the distance itself, not on the person's speed estimate, which lags their stop.
    const double driving = std::max(0.0, v_limiter_.value());
    const double react_s = std::max(0.0, latency_s_) + config_.stop_reaction_s;
    const double room_m = t.range_m - config_.standoff_m - driving * react_s;
    v = std::min(v, std::sqrt(2.0 * config_.stop_decel_mps2 * std::max(0.0, room_m)));
  }
  if (!config_.allow_reverse) v = std::max(0.0, v);
  v = std::clamp(v, config_.allow_reverse ? -config_.max_speed_mps : 0.0, config_.max_speed_mps);
  w = std::clamp(w, -config_.max_yaw_rate_radps, config_.max_yaw_rate_radps);
  return {v, w};
}

FollowerOutput Follower::update(const TargetInput& target, double dt_s, bool safety_stop) {
  FollowerOutput out;
  if (!std::isfinite(dt_s) || dt_s < 0) dt_s = 0;
  // A short gap in the observations (a dropped frame, a brief occlusion) is bridged on the tracker's
  // prediction for up to coast_s without speeding up; after that the person counts as lost.
  const bool usable = target.valid && std::isfinite(target.range_m) && std::isfinite(target.bearing_rad) &&
                      std::isfinite(target.vx_mps) && std::isfinite(target.vy_mps) && target.range_m >= 0 &&
                      std::isfinite(target.age_s) && target.age_s <= config_.coast_s;
  coasting_ = usable && target.age_s > config_.target_timeout_s;
  VelocityCommand wanted{};
  bool brake = false;

  if (safety_stop) {
    enter(FollowerState::kSafetyStop, "the safety supervisor stopped the robot", out);
    brake = true;
  } else if (usable) {
    ever_seen_ = true;
    lost_for_s_ = 0;
    last_seen_bearing_rad_ = target.bearing_rad;
    if (!target.trail)
      latency_s_ = latency_s_ < 0 ? target.age_s : latency_s_ + kLatencyAlpha * (target.age_s - latency_s_);
    // Walking and standing, each confirmed for its dwell: the speed estimate of a person who stands is noisy
    // (more so from a robot that moves), and one who walks dips below walking pace for a tick or two.
    const double speed = std::hypot(target.vx_mps, target.vy_mps);
    if (person_moving_) {
      standing_s_ = speed < config_.standing_mps ? standing_s_ + dt_s : 0.0;
      if (standing_s_ >= config_.standing_dwell_s) person_moving_ = false, walking_s_ = 0;
    } else {
      walking_s_ = speed > config_.walking_mps ? walking_s_ + dt_s : 0.0;
      if (walking_s_ >= config_.walking_dwell_s) person_moving_ = true, standing_s_ = 0;
    }
    // The speed-aware standoff: far enough from a walker to stop at d if they stop now. The stopping distance
    // is the robot's own: at the speed it drives (no faster than the person walks away), so that it sets off
    // at once behind a walker who starts and falls back to d as both slow down.
    const double away =
        target.vx_mps * std::cos(target.bearing_rad) + target.vy_mps * std::sin(target.bearing_rad);
    const double driving = std::max(0.0, v_limiter_.value());
    aim_m_ = aimed_distance_m(config_, person_moving_ ? std::min(away, driving) : 0.0, latency_s_);
    // Holding and too close are decided against d, the distance the robot rests at.
    const double range_error = target.range_m - config_.standoff_m;
    // Margins sized from the tracker's uncertainty: a decision is undone only by more than noise.
    const double sigma =
        std::isfinite(target.position_sigma_m) ? std::max(0.0, target.position_sigma_m) : 0.0;
    const double margin_m = std::min(kMaxMarginM, config_.noise_margin_sigmas * sigma);
    const double margin_rad = std::min(0.5, margin_m / std::max(target.range_m, kMinRangeM));
    const double bearing = std::abs(target.bearing_rad);
    const bool holding = state_ == FollowerState::kHold;
    const bool inside = std::abs(range_error) < config_.deadband_m && bearing < config_.deadband_bearing_rad;
    const bool outside = std::abs(range_error) >= kHoldExitFactor * config_.deadband_m + margin_m ||
                         bearing >= kHoldExitFactor * config_.deadband_bearing_rad + margin_rad;
    // Closer than d ahead (the robot may not back away, and the person's speed estimate may still say they
    // walk): held until the person is beyond the deadband by more than the noise, or off to the side. A
    // walker who sets off is followed once that far, about where the speed-aware standoff keeps them.
    const bool ahead =
        bearing < config_.deadband_bearing_rad +
                      (holding ? (kHoldExitFactor - 1) * config_.deadband_bearing_rad + margin_rad : 0);
    const bool too_close =
        !config_.allow_reverse && ahead &&
        (holding ? range_error < std::max(config_.deadband_m, margin_m) : range_error < 0.0);
    bool hold = too_close || (!person_moving_ && (holding ? !outside : inside)) || target.reading_code;
    // Dwell: no switch back within state_dwell_s of the last one, but a person too close is held at once.
    since_switch_s_ += dt_s;
    const bool switching = hold != holding && (holding || state_ == FollowerState::kFollow);
    if (switching && since_switch_s_ < config_.state_dwell_s && !(hold && (too_close || target.reading_code)))
      hold = holding;
    if (hold) {
      enter(FollowerState::kHold,
            target.reading_code    ? "reading the beacon's code"
            : too_close && !inside ? "the person is too close"
                                   : "the person stands inside the deadband",
            out);
      brake = true;
    } else {
      enter(FollowerState::kFollow,
            state_ == FollowerState::kHold
                ? (person_moving_ ? "the person walks on" : "the person left the deadband")
                : "the person is in view",
            out);
      wanted = follow(target, dt_s);
    }
  } else {
    lost_for_s_ += dt_s;
    brake = true;
    if (!ever_seen_) {
      enter(FollowerState::kIdle, "no person seen yet", out);
    } else if (state_ == FollowerState::kSearch) {
      // Wearers in view whose codes are being read: the search waits, standing (turning would take them out
      // of the cameras' best view before it is known whether one is the person).
      if (lost_for_s_ >= config_.search_delay_s && !target.reading_code) {  // first come to a stop, then turn
        searched_s_ += dt_s;
        const double w = w_limiter_.value();
        searched_rad_ += std::abs(w) * dt_s;
        const double stopping_rad =
            w * w / (2.0 * config_.max_yaw_accel_radps2);  // still turned while braking
        if (searched_s_ >= config_.search_max_s ||
            searched_rad_ + stopping_rad >= config_.search_max_angle_rad) {
          enter(FollowerState::kLost, "the search did not find the person", out);
        } else {
          brake = false;
          wanted = {0.0, std::copysign(config_.search_yaw_rate_radps, last_seen_bearing_rad_)};
        }
      }
    } else if (state_ != FollowerState::kLost) {
      enter(config_.search_max_s > 0 ? FollowerState::kSearch : FollowerState::kLost,
            state_ == FollowerState::kSafetyStop ? "the safety stop cleared and the person is not in view"
                                                 : "the person was lost",
            out);
    }
    // kLost stands still until the person is seen again.
  }

  if (brake) {
    out.command = {v_limiter_.brake(0.0, dt_s, config_.max_decel_mps2),
                   w_limiter_.brake(0.0, dt_s, config_.max_yaw_accel_radps2)};
  } else {
    out.command = {v_limiter_.step(wanted.v_mps, dt_s), w_limiter_.step(wanted.w_radps, dt_s)};
  }
  out.state = state_;
  return out;
}

}  // namespace followd::control
