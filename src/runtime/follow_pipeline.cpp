// SPDX-License-Identifier: Apache-2.0
// One control tick: tracker, follower, safety.
#include "runtime/follow_pipeline.hpp"

#include <algorithm>
#include <cmath>

namespace followd::runtime {

using control::TrailPoint;

namespace {
tracking::BlinkParams person_code(const BeaconConfig& beacon, const TrackerConfig& tracker) {
  return {beacon.blink_period_s, beacon.blink_dark_s, tracker.blink_tolerance_s};
}
}  // namespace

FollowPipeline::FollowPipeline(const Config& config)
    : tracker_(config.tracker, config.detector == Detector::kAruco
                                   ? static_cast<std::int32_t>(config.aruco.marker_id)
                                   : kNoIdentity),
      aruco_(config.detector == Detector::kAruco),
      follower_config_(config.follower),
      follower_(config.follower),
      safety_(config.safety, config.follower) {
  if (!aruco_) tracker_.set_person_code(person_code(config.beacon, config.tracker));
}

void FollowPipeline::reconfigure(const Tunables& tunables) {
  tracker_.set_config(tunables.tracker);
  if (aruco_) tracker_.set_person_identity(static_cast<std::int32_t>(tunables.aruco.marker_id));
  if (!aruco_) tracker_.set_person_code(person_code(tunables.beacon, tunables.tracker));
  follower_.set_config(tunables.follower);
  follower_config_ = tunables.follower;
  safety_.set_config(tunables.safety, tunables.follower);
}

void FollowPipeline::begin_tick(const TickInputs& in) {
  tracker_.predict(in.now_ns, in.robot);
  record_.observations = 0;
}

void FollowPipeline::observe(const TargetObservation& obs) {
  if (pending_count_ == kPending) apply_observations();
  pending_[pending_count_++] = obs;
  ++record_.observations;
}

void FollowPipeline::apply_observations() {
  // The observations of one frame share its camera, sequence number and capture time. They come one after
  // the other from the frame's thread, but another camera's may come between.
  std::array<bool, kPending> done{};
  std::array<TargetObservation, kPending> frame;
  for (std::size_t i = 0; i < pending_count_; ++i) {
    if (done[i]) continue;
    const TargetObservation& first = pending_[i];
    std::size_t n = 0;
    for (std::size_t j = i; j < pending_count_; ++j) {
      const TargetObservation& o = pending_[j];
      if (!done[j] && o.camera == first.camera && o.frame_seq == first.frame_seq &&
          o.stamp_ns == first.stamp_ns) {
        frame[n++] = o;
        done[j] = true;
      }
    }
    tracker_.update_frame(frame.data(), n);
  }
  pending_count_ = 0;
}

const TickRecord& FollowPipeline::end_tick(const TickInputs& in) {
  apply_observations();
  if (in.lidar_valid) tracker_.update_lidar(in.lidar_stamp_ns, in.lidar_range_m);
  const tracking::TrackEstimate est = tracker_.estimate();
  const control::FollowerOutput f = follower_.update(target_input(est, in), in.dt_s, stopping_);
  if (f.changed) {
    const auto follow_or_hold = [](control::FollowerState s) {
      return s == control::FollowerState::kFollow || s == control::FollowerState::kHold;
    };
    if (follow_or_hold(f.state) && follow_or_hold(record_.state)) ++record_.follow_hold_changes;
    (void)log_.push(LogLevel::kInfo, "control", in.now_ns, "%s: %s", control::follower_state_name(f.state),
                    f.reason);
  }
  control::SafetyInputs s = in.safety;
  s.now_ns = in.now_ns;
  s.last_detection_ns = est.supported_ns;
  s.searching = f.state == control::FollowerState::kSearch;
  s.trailing = planner_.trailing() && f.state == control::FollowerState::kFollow;
  const control::SafetyOutput out = safety_.apply(f.command, s, in.dt_s);
  // The follower gives up its state only for a real stop, not for a stale detection, which it handles itself.
  const std::uint32_t stop_reasons = out.reasons & ~static_cast<std::uint32_t>(control::kStaleDetection);
  stopping_ = control::SafetyOutput{out.command, stop_reasons}.stopping();
  if (out.reasons != last_reasons_) {
    const std::uint32_t added = out.reasons & ~last_reasons_;
    if (added != 0)
      (void)log_.push(LogLevel::kWarn, "control", in.now_ns, "safety: %s",
                      control::safety_reason_text(added));
    if ((last_reasons_ & ~out.reasons) != 0)
      (void)log_.push(LogLevel::kInfo, "control", in.now_ns, "safety cleared: %s",
                      control::safety_reason_text(last_reasons_ & ~out.reasons));
    last_reasons_ = out.reasons;
  }
  record_.now_ns = in.now_ns;
  ++record_.seq;
  record_.estimate = est;
  record_.state = f.state;
  record_.wanted = f.command;
  record_.command = out.command;
  record_.safety_reasons = out.reasons;
  record_.trailing = planner_.trailing();
  record_.tracks = tracker_.tracks();
  record_.identity_switches = tracker_.identity_switches();
  return record_;
}

control::TargetInput FollowPipeline::target_input(const tracking::TrackEstimate& est, const TickInputs& in) {
  const FollowerConfig& fc = follower_config_;
  const double age_s = ns_to_s(in.now_ns - est.supported_ns);
  control::TargetInput t{.valid = est.valid(),
                         .age_s = age_s,
                         .range_m = est.range_m,
                         .bearing_rad = est.bearing_rad,
                         .vx_mps = est.vx_mps,
                         .vy_mps = est.vy_mps,
                         .position_sigma_m = est.position_sigma_m,
                         .reading_code = est.reading_code};
  if (!fc.trail_enabled) {
    // No trail kept: the control tick does none of its work (a reload that enables it starts afresh).
    trail_.clear();
    obstacles_.clear();
    last_seen_ns_ = last_blocked_ns_ = last_reached_ns_ = last_hold_ns_ = 0;
    planner_.reset();
    return t;
  }
  const tracking::RobotPose& r = in.robot;
  const double cs = std::cos(r.yaw_rad), sn = std::sin(r.yaw_rad);
  const bool fresh = est.valid() && age_s <= fc.target_timeout_s;
  // The odometry missed a motion of the robot (its link was down too long to tell it): what was kept in its
  // frame is no longer where it was.
  if (in.odometry_breaks != odometry_breaks_) {
    odometry_breaks_ = in.odometry_breaks;
    trail_.clear();
    obstacles_.clear();
    planner_.reset();
  }
  // Where the person is in the odometry frame, once each tick they are seen.
  const double px = r.x_m + cs * est.x_m - sn * est.y_m, py = r.y_m + sn * est.x_m + cs * est.y_m;
  if (fresh) {
    // Seen again after longer than a trail is driven: the trail kept is not the way to them any more (it
    // would bend the way to them for good).
    if (last_seen_ns_ != 0 && ns_to_s(in.now_ns - last_seen_ns_) > fc.trail_max_s) trail_.clear();
    trail_.add(px, py);
    last_seen_ns_ = in.now_ns;
  }
  if (trail_.advance(r.x_m, r.y_m) > 0) last_reached_ns_ = in.now_ns;
  // What the lidar meets besides the person: walls and bodies near the robot. With a track (without one,
  // what the lidar meets may be the person), only what stands nearer than the person counts (their own body,
  // or what is behind them, is no obstacle on the way), unless the beam looks well away from them; and
  // never a return near the track, which may be the person where a lagging track has not caught up yet (a
  // marker seen late while they walk round the robot).
  constexpr double kObstacleWithinM = 2.5, kPersonM = 0.5, kObstacleMemoryS = 5.0, kBeamAwayRad = 0.3;
  constexpr double kMaybePersonM = 0.7;
  const double now_s = ns_to_s(in.now_ns);
  const bool lidar_near =
      in.lidar_valid && std::isfinite(in.lidar_range_m) && in.lidar_range_m < kObstacleWithinM;
  // Nor a return on someone else's track: a person passing is a body that moves on, not a wall to drive
  // round.
  const tracking::TrackList& people = tracker_.tracks();
  const bool on_someone = std::any_of(
      people.tracks.begin(), people.tracks.begin() + people.count, [&](const tracking::PersonTrack& p) {
        return !p.followed && std::hypot(p.x_m - in.lidar_range_m, p.y_m) <= kMaybePersonM;
      });
  if (lidar_near && est.valid() && !on_someone &&
      (std::abs(est.bearing_rad) > kBeamAwayRad || in.lidar_range_m < est.range_m - kPersonM)) {
    const double hx = r.x_m + cs * in.lidar_range_m, hy = r.y_m + sn * in.lidar_range_m;
    if (std::hypot(hx - px, hy - py) > kMaybePersonM) obstacles_.add(hx, hy, now_s);
  }
  if (last_seen_ns_ == 0 || trail_.empty()) {
    planner_.reset();  // nobody seen yet, or nothing left to drive
    return t;
  }
  // Blocked: the lidar, looking ahead where the person is, sees something nearer than them.
  constexpr double kAheadRad = 0.35;
  const bool blocked = fresh && lidar_near && std::abs(est.bearing_rad) < kAheadRad &&
                       in.lidar_range_m < est.range_m - fc.trail_blocked_margin_m;
  if (blocked) last_blocked_ns_ = in.now_ns;
  const bool unseen = !fresh && ns_to_s(in.now_ns - last_seen_ns_) <= fc.trail_max_s;
  // Bent: the way along the trail to the person (or to where they were last seen) runs well longer than the
  // straight line, so the person walked round something between (in the open the trail runs nearly
  // straight). Sharp: the trail up to its newest point alone is a good deal longer than the straight line,
  // and it bends ahead of the robot (a robot that cut the corner the person turned in the open, and comes
  // to their path from the side, has a long way to the trail's next point but a straight trail ahead).
  constexpr double kBentM = 0.1, kSharpM = 0.25, kSharpBendM = 0.3, kOnTrailM = 0.5, kBlockedRecentlyS = 1.0;
  constexpr double kReachedRecentlyS = 2.0, kAfterHoldS = 3.0;
  const TrailPoint end = trail_.newest(), next = trail_.next();
  const double trail_m = trail_.length_from(r.x_m, r.y_m);
  const double to_person_m = fresh ? trail_m + std::hypot(px - end.x_m, py - end.y_m) : trail_m;
  // The person, or where they were last seen.
  const double gx = fresh ? px : end.x_m, gy = fresh ? py : end.y_m;
  const double straight_m = std::hypot(gx - r.x_m, gy - r.y_m);
  const bool bent = to_person_m - straight_m > kBentM;
  const bool sharp = trail_m - straight_m > kSharpM && trail_.bend_to(gx, gy) > kSharpBendM;
  // On the trail: near it, and driving along it (it reached a point of it lately). A robot that stands
  // while the person walks round it is near their path but not on it.
  const bool on_trail = std::hypot(next.x_m - r.x_m, next.y_m - r.y_m) <= kOnTrailM &&
                        last_reached_ns_ != 0 && ns_to_s(in.now_ns - last_reached_ns_) <= kReachedRecentlyS;
  // The turn walked without a stop: a person who stopped and sets off another way walked round nothing, and
  // the robot, which held behind them, turns toward them.
  if (record_.state == control::FollowerState::kHold) last_hold_ns_ = in.now_ns;
  const bool walked_on = last_hold_ns_ == 0 || ns_to_s(in.now_ns - last_hold_ns_) > kAfterHoldS;
  const bool among_obstacles = obstacles_.any_within(r.x_m, r.y_m, kObstacleWithinM, now_s, kObstacleMemoryS);
  const bool blocked_recently =
      last_blocked_ns_ != 0 && ns_to_s(in.now_ns - last_blocked_ns_) <= kBlockedRecentlyS;
  const control::TrailMode was = planner_.mode();
  planner_.update({.fresh = fresh,
                   .unseen = unseen,
                   .blocked = blocked,
                   .blocked_recently = blocked_recently,
                   .bent = bent,
                   .sharp = sharp,
                   .on_trail = on_trail,
                   .walked_on = walked_on,
                   .among_obstacles = among_obstacles});
  if (planner_.changed()) {
    (void)log_.push(LogLevel::kInfo, "control", in.now_ns, "trail: %s -> %s: %s",
                    control::trail_mode_name(was), control::trail_mode_name(planner_.mode()),
                    planner_.reason());
  }
  if (!planner_.trailing()) return t;
  constexpr double kLookAheadM = 0.45;
  const TrailPoint aim = trail_.ahead(r.x_m, r.y_m, kLookAheadM);
  const double dx = aim.x_m - r.x_m, dy = aim.y_m - r.y_m;
  t.valid = true;
  t.trail = true;
  t.age_s = 0;
  t.bearing_rad = std::atan2(-sn * dx + cs * dy, cs * dx + sn * dy);
  // In the open (the trail taken for its sharp turn alone), the robot steers no further from the person in
  // view than this: driven exactly round a right-angled turn, it would see them at 1.3-1.5 rad, near the edge
  // of the fisheye where a marker is lost, and fall behind (the heading lags the aim by 0.2-0.3 rad).
  constexpr double kInViewRad = 0.9;
  if (fresh && !among_obstacles && !blocked_recently) {
    const double off = std::remainder(t.bearing_rad - est.bearing_rad, 2 * M_PI);
    t.bearing_rad = std::remainder(est.bearing_rad + std::clamp(off, -kInViewRad, kInViewRad), 2 * M_PI);
  }
  // The way along the trail to the person; out of sight, to where they were last seen (the standoff short of
  // it), as slowly as the safety supervisor allows on an old sighting.
  t.range_m = to_person_m;
  if (!fresh) t.vx_mps = t.vy_mps = 0;
  t.position_sigma_m = 0;
  return t;
}

}  // namespace followd::runtime
