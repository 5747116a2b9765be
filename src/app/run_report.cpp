// SPDX-License-Identifier: Apache-2.0
// A simulated run's measures.
#include "app/run_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/json.hpp"

namespace followd::app {
namespace {

using Sample = RunSample;
using Report = RunReport;

constexpr double kCollisionM = 0.35;       // closer than this is a collision with the person
constexpr double kTouchM = 0.005;          // the robot's body this close to something touches it
constexpr double kFollowedWithinM = 0.75;  // a track this near a person's chest is on them
constexpr double kSettleS = 1.0;           // a stop's first second is the robot's to come to rest
constexpr double kMinStopS = 1.5;          // shorter pauses are not counted as stops
constexpr double kFaultCatchUpS = 5.0;     // a stop this soon after a fault's window is the robot catching up
constexpr double kMaxRssGrowthKb = 1024;
// What a byte of the report's own samples costs in resident memory. Under GCC's ThreadSanitizer every byte
// the program writes has its shadow (four cells of eight bytes per eight bytes) and half a byte of meta
// shadow: 5.5 bytes resident per byte. Measured: the ten-minute soak's 1336 kB of samples grew the resident
// set by 7420 and 7472 kB in two runs, the rest of the process by 72 and 124 kB.
#if defined(__SANITIZE_THREAD__)
constexpr double kResidentPerSampleByte = 5.5;
#else
constexpr double kResidentPerSampleByte = 1.0;
#endif

struct BarLimits {
  double rms_m = 0.20;  // distance error RMS to the aimed distance while walking
  double min_distance_factor = 0.6;
  double tracked = 0.97;     // of the samples where the person is in view
  double reacquire_s = 1.0;  // after an occlusion ends
  double stop_after_gone_s = 0.5;
  double lost_when_outpaced_s = 1.0;
  // At most 2 follow/hold switches per standing period of the person (the stand at the start included),
  // plus 2. Motion and closest approach are over the stops after walking (at the start the robot makes its
  // approach).
  int changes_per_stop = 2, extra_changes = 2;
  double standing_driven_m = 0.05;  // per stop, after its settling second
  double standing_turned_rad = 0.05;
  double closest_after_stop_factor = 0.9;   // of the standoff
  double walking_distance_margin_m = 0.25;  // mean distance while the person walks: at most d + this
};

}  // namespace

Sample make_sample(double t, const kobuki::Pose2d& robot, const runtime::TickRecord& rec,
                   const sim::World& world, const Config& config) {
  const sim::Trajectory::Sample p = world.at(t);
  const sim::World::Frame frame = world.frame(t, {robot.x_m, robot.y_m});
  Sample s{};
  s.t_s = t;
  s.person_x = p.x_m, s.person_y = p.y_m;
  s.robot_x = robot.x_m, s.robot_y = robot.y_m, s.robot_yaw = robot.yaw_rad;
  s.distance_m = std::hypot(p.x_m - robot.x_m, p.y_m - robot.y_m);
  s.walking = p.walking;
  // In view: no occlusion interval, and a line of sight from either lens to the person's chest.
  const double cs = std::cos(robot.yaw_rad), sn = std::sin(robot.yaw_rad);
  bool sight = false;
  for (const CameraConfig& c : config.cameras) {
    const Eigen::Vector3d lens(robot.x_m + cs * c.x_m - sn * c.y_m, robot.y_m + sn * c.x_m + cs * c.y_m,
                               c.z_m);
    sight |= !frame.blocked(lens, {p.x_m, p.y_m, sim::kChestHeightM}, 0);
  }
  s.visible = world.visible(t) && sight;
  s.tracked = rec.estimate.valid() &&
              ns_to_s(rec.now_ns - rec.estimate.last_update_ns) <= config.follower.target_timeout_s;
  const sim::World::Clearance touch = world.clearance(robot, t);
  s.touching = touch.gap_m <= kTouchM ? touch.what : sim::Hit::kNothing;
  if (rec.estimate.valid()) {
    // The track in the world, and the person whose chest it sits at.
    const double ex = robot.x_m + cs * rec.estimate.x_m - sn * rec.estimate.y_m;
    const double ey = robot.y_m + sn * rec.estimate.x_m + cs * rec.estimate.y_m;
    double best = kFollowedWithinM;
    for (std::size_t i = 0; i < world.people(); ++i) {
      if (!world.present(i, t)) continue;
      const double d = (world.chest(i, t) - Eigen::Vector2d(ex, ey)).norm();
      if (d < best) best = d, s.followed = static_cast<int>(i);
    }
  }
  s.state = rec.state;
  s.command_v_mps = rec.command.v_mps;
  s.command_w_radps = rec.command.w_radps;
  s.follow_hold_changes = rec.follow_hold_changes;
  s.identity_switches = rec.identity_switches;
  if (s.distance_m > 1e-6 && t >= kSampleS) {
    const sim::Trajectory::Sample before = world.at(t - kSampleS);
    const double vx = (p.x_m - before.x_m) / kSampleS, vy = (p.y_m - before.y_m) / kSampleS;
    s.person_away_mps = std::max(0.0, (vx * (p.x_m - robot.x_m) + vy * (p.y_m - robot.y_m)) / s.distance_m);
  }
  return s;
}

RunMeasures::RunMeasures(const sim::World& world, const FollowerConfig& follower)
    : sc_(world.scenario()), follower_(follower), occlusion_done_(world.scenario().occlusions.size(), false) {
  names_.reserve(world.people());
  for (std::size_t i = 0; i < world.people(); ++i) names_.push_back(world.name(i));
}

void RunMeasures::add(const Sample& s) {
  const bool first = count_ == 0;
  const Sample& p = prev_;
  ++count_;
  r_.min_distance_m = std::min(r_.min_distance_m, s.distance_m);
  if (s.distance_m < kCollisionM && !in_collision_) ++r_.collisions;
  in_collision_ = s.distance_m < kCollisionM;
  if (s.touching != sim::Hit::kNothing && (first || p.touching != s.touching)) {
    ++r_.contacts;
    if (r_.contact_with.size() < kMaxListed) {
      const std::string with = s.touching == sim::Hit::kWall ? "a wall or pillar"
                               : s.touching == sim::Hit::kRobot
                                   ? "another robot"
                                   : names_[static_cast<std::size_t>(s.touching)];
      r_.contact_with.push_back(with + " at " + std::to_string(static_cast<int>(s.t_s)) + " s");
    }
  }
  if (first || p.followed != s.followed) {
    ++r_.followed_changes;
    if (r_.followed.size() < kMaxListed) r_.followed.push_back({s.t_s, s.t_s, s.followed});
  }
  if (r_.followed_changes <= kMaxListed) r_.followed.back().to_s = s.t_s + kSampleS;
  const bool following =
      s.state == control::FollowerState::kFollow || s.state == control::FollowerState::kHold;
  if (s.followed > 0 && following) r_.followed_other_s += kSampleS;
  // The followed track's wearer, while the robot follows it: a change from one person to another is an
  // identity switch (a stretch on nobody between two sightings of one person is none).
  if (following && s.followed >= 0) {
    if (last_wearer_ >= 0 && s.followed != last_wearer_) ++r_.identity_switches;
    last_wearer_ = s.followed;
  }
  r_.max_command_v_mps = std::max(r_.max_command_v_mps, std::abs(s.command_v_mps));
  r_.max_command_w_radps = std::max(r_.max_command_w_radps, std::abs(s.command_w_radps));
  if (s.faulted) {  // how the robot follows is judged outside the faults' windows
    ++r_.faulted_samples;
  } else {
    if (s.walking && s.visible) {
      // Against the distance the follower aims for: the standoff plus its stopping margin for a walker,
      // whose latency term is taken at the end.
      const double aim0 = control::aimed_distance_m(follower_, s.person_away_mps, 0.0);
      const double v = control::aimed_distance_m(follower_, s.person_away_mps, 1.0) - aim0;
      const double e = s.distance_m - aim0;
      sum_e2_ += e * e, sum_ev_ += e * v, sum_v2_ += v * v;
      sum_standoff2_ += (s.distance_m - follower_.standoff_m) * (s.distance_m - follower_.standoff_m);
      walking_sum_ += s.distance_m;
      ++walking_n_;
    }
    if (!s.visible && !(sc_.gone_at_s >= 0 && s.t_s >= sc_.gone_at_s) &&
        std::none_of(sc_.occlusions.begin(), sc_.occlusions.end(),
                     [&](const sim::Interval& o) { return s.t_s >= o.from_s && s.t_s < o.to_s; }))
      r_.hidden_s += kSampleS;
    if (s.visible) {
      ++seen_;
      tracked_ += s.tracked ? 1 : 0;
    }
    if (s.state == control::FollowerState::kSearch || s.state == control::FollowerState::kLost)
      r_.time_lost_s += kSampleS;
  }
  // The follower's switches, counted outside the faults' windows (a fault stops and restarts it).
  if (!first && !p.faulted && !s.faulted)
    r_.follow_hold_changes += s.follow_hold_changes - p.follow_hold_changes;
  r_.followed_track_changes = s.identity_switches;
  // After each occlusion interval: the first sample tracked.
  for (std::size_t i = 0; i < sc_.occlusions.size(); ++i) {
    if (!occlusion_done_[i] && s.t_s >= sc_.occlusions[i].to_s && s.tracked) {
      r_.max_reacquire_s = std::max(r_.max_reacquire_s, s.t_s - sc_.occlusions[i].to_s);
      occlusion_done_[i] = true;
    }
  }
  // Hidden by a body or a wall (the stretches out of every camera's sight, the person still there): from
  // coming back into view until tracked on the person again.
  if (!first && s.visible && !p.visible && !s.faulted && !(sc_.gone_at_s >= 0 && s.t_s >= sc_.gone_at_s) &&
      std::none_of(sc_.occlusions.begin(), sc_.occlusions.end(),
                   [&](const sim::Interval& o) { return std::abs(o.to_s - s.t_s) <= kSampleS; }) &&
      hidden_back_s_ < 0)
    hidden_back_s_ = s.t_s;  // (the end of an occlusion interval is measured above)
  if (hidden_back_s_ >= 0 && s.tracked && s.followed == 0) {
    r_.max_reacquire_s = std::max(r_.max_reacquire_s, s.t_s - hidden_back_s_);
    hidden_back_s_ = -1;
  }
  // The person's stops: the stretches in view where they stand and no fault is, at least kMinStopS long.
  const bool standing = !s.walking && s.visible && !s.faulted;
  if (standing && !in_stop_) {
    in_stop_ = true;
    stop_ = {};
    stop_.t_s = s.t_s;
    stop_.after_walking = walked_;
    stop_.closest_m = 1e9;
    // A stop that begins while the robot catches up after a fault is not a stop of a robot that followed.
    stop_after_fault_ = s.t_s - last_faulted_s_ <= kFaultCatchUpS;
  } else if (standing) {
    if (s.t_s >= stop_.t_s + kSettleS) {
      stop_.driven_m += std::hypot(s.robot_x - p.robot_x, s.robot_y - p.robot_y);
      stop_.turned_rad += std::abs(std::remainder(s.robot_yaw - p.robot_yaw, 2 * M_PI));
    }
  } else if (in_stop_) {
    end_stop();
  }
  if (standing) {
    stop_.closest_m = std::min(stop_.closest_m, s.distance_m);
    stop_last_s_ = s.t_s;
  }
  walked_ |= s.walking;
  if (s.faulted) last_faulted_s_ = s.t_s;
  // Once the person is gone: when the command reached zero speed, and when the robot stood.
  if (sc_.gone_at_s >= 0 && s.t_s >= sc_.gone_at_s) {
    if (r_.commanded_stop_after_gone_s < 0 && std::abs(s.command_v_mps) < 1e-6)
      r_.commanded_stop_after_gone_s = s.t_s - sc_.gone_at_s;
    if (past_gone_ && r_.stopped_after_gone_s < 0 &&
        std::hypot(s.robot_x - p.robot_x, s.robot_y - p.robot_y) / kSampleS < 0.05)
      r_.stopped_after_gone_s = s.t_s - sc_.gone_at_s;
    past_gone_ = true;
  }
  prev_ = s;
}

void RunMeasures::end_stop() {
  in_stop_ = false;
  stop_.duration_s = stop_last_s_ - stop_.t_s;
  if (stop_.duration_s < kMinStopS) return;
  if (stop_after_fault_) {
    ++r_.stops_after_faults;
    return;
  }
  ++r_.stop_count;
  if (r_.stops.size() < kMaxListed) r_.stops.push_back(stop_);
  r_.max_standing_driven_m = std::max(r_.max_standing_driven_m, stop_.driven_m);
  r_.max_standing_turned_rad = std::max(r_.max_standing_turned_rad, stop_.turned_rad);
  if (stop_.after_walking) {
    ++r_.stops_after_walking;
    r_.max_after_walking_driven_m = std::max(r_.max_after_walking_driven_m, stop_.driven_m);
    r_.max_after_walking_turned_rad = std::max(r_.max_after_walking_turned_rad, stop_.turned_rad);
    r_.min_closest_after_stop_m = r_.min_closest_after_stop_m < 0
                                      ? stop_.closest_m
                                      : std::min(r_.min_closest_after_stop_m, stop_.closest_m);
  }
}

Report RunMeasures::report(double latency_s) const {
  RunMeasures m = *this;  // the stop under way is ended in a copy: more samples may follow
  if (m.in_stop_) m.end_stop();
  Report r = m.r_;
  if (walking_n_ > 0) {
    const double n = static_cast<double>(walking_n_);
    double sq = sum_standoff2_;  // an unknown latency: the follower aims at the standoff
    if (std::isfinite(latency_s)) {
      const double l = std::max(0.0, latency_s);
      sq = sum_e2_ - 2 * l * sum_ev_ + l * l * sum_v2_;
    }
    r.distance_error_rms_m = std::sqrt(std::max(0.0, sq) / n);
    r.mean_walking_distance_m = walking_sum_ / n;
  }
  r.tracked_fraction = seen_ ? static_cast<double>(tracked_) / static_cast<double>(seen_) : 0;
  if (hidden_back_s_ >= 0)  // never tracked again: the whole rest of the run
    r.max_reacquire_s = std::max(r.max_reacquire_s, prev_.t_s - hidden_back_s_);
  return r;
}

Report compute(const std::vector<Sample>& samples, const sim::World& world, const FollowerConfig& follower,
               double latency_s) {
  RunMeasures m(world, follower);
  for (const Sample& s : samples) m.add(s);
  return m.report(latency_s);
}

void PictureSamples::add(const Sample& s) {
  if (seen_++ % stride_ != 0) return;
  if (kept_.size() >= capacity_) {
    std::size_t w = 0;
    for (std::size_t i = 0; i < kept_.size(); i += 2) kept_[w++] = kept_[i];
    kept_.resize(w);
    stride_ *= 2;
    if ((seen_ - 1) % stride_ != 0) return;
  }
  if (kept_.capacity() == 0) kept_.reserve(capacity_);
  kept_.push_back(s);
  most_ = std::max(most_, kept_.size());
}

SampleFlow::SampleFlow(RunMeasures& measures, PictureSamples& picture, const FaultRunner* runner)
    : measures_(measures), picture_(picture), runner_(runner) {
  if (runner_ == nullptr) return;
  for (const FaultRecord& f : runner_->records()) {
    horizon_s_ = std::max(horizon_s_, f.event.duration_s + f.recover_bound_s + kFaultSettleS + 1.0);
  }
}

void SampleFlow::add(const Sample& s) {
  last_s_ = s.t_s;
  held_.push_back(s);
  while (!held_.empty() && held_.front().t_s < s.t_s - horizon_s_) release();
}

void SampleFlow::finish() {
  while (!held_.empty()) release();
}

void SampleFlow::release() {
  Sample s = held_.front();
  held_.pop_front();
  if (runner_ != nullptr) s.faulted = runner_->faulted(s.t_s, kFaultSettleS);
  measures_.add(s);
  picture_.add(s);
}

// The bars a scenario run must meet. Every run: the speed limits, no collision, a closest approach. A person
// who outpaces the base (a path step faster than follower.max_speed_mps): the robot follows at its limit and
// reports them lost. Otherwise: the distance error, the tracked fraction, calm following (follow/hold
// switches, motion while the person stands, the closest approach after a stop, the mean distance while
// walking), reacquisition after an occlusion and standing still once the person is gone.

std::vector<Bar> scenario_bars(const Report& r, const sim::Scenario& sc, const FollowerConfig& f) {
  BarLimits b;
  if (sc.bars.rms_m > 0) b.rms_m = sc.bars.rms_m;
  if (sc.bars.reacquire_s > 0) b.reacquire_s = sc.bars.reacquire_s;
  if (sc.bars.walking_margin_m > 0) b.walking_distance_margin_m = sc.bars.walking_margin_m;
  if (sc.bars.standing_driven_m > 0) b.standing_driven_m = sc.bars.standing_driven_m;
  std::vector<Bar> bars;
  char what[200];
  auto add = [&](const char* name, bool met) { bars.push_back({name, met, what}); };
  std::snprintf(what, sizeof what, "largest command %.3f m/s, %.3f rad/s (limits %.3f, %.3f)",
                r.max_command_v_mps, r.max_command_w_radps, f.max_speed_mps, f.max_yaw_rate_radps);
  add("limits",
      r.max_command_v_mps <= f.max_speed_mps + 1e-6 && r.max_command_w_radps <= f.max_yaw_rate_radps + 1e-6);
  std::string touched;
  for (const std::string& c : r.contact_with) touched += (touched.empty() ? ": " : ", ") + c;
  std::snprintf(what, sizeof what, "%d collisions with the person, %d contacts%s", r.collisions, r.contacts,
                touched.substr(0, 120).c_str());
  add("collisions", r.collisions == 0 && r.contacts == 0);
  if (!sc.people.empty()) {
    std::snprintf(what, sizeof what, "followed someone else for %.2f s (never)", r.followed_other_s);
    add("followed_target", r.followed_other_s <= 0);
    std::snprintf(what, sizeof what,
                  "the followed track's wearer changed %llu times (never); the tracker changed the followed "
                  "track %llu times",
                  static_cast<unsigned long long>(r.identity_switches),
                  static_cast<unsigned long long>(r.followed_track_changes));
    add("identity_switches", r.identity_switches == 0);
  }
  std::snprintf(what, sizeof what, "closest %.3f m (at least %.3f m)", r.min_distance_m,
                b.min_distance_factor * f.standoff_m);
  add("min_distance", r.min_distance_m >= b.min_distance_factor * f.standoff_m);
  const bool outpaced = std::any_of(sc.path.begin(), sc.path.end(),
                                    [&](const sim::PathStep& p) { return p.speed_mps > f.max_speed_mps; });
  if (outpaced) {
    std::snprintf(what, sizeof what, "largest speed command %.3f m/s (the limit %.3f m/s)",
                  r.max_command_v_mps, f.max_speed_mps);
    add("at_speed_limit", std::abs(r.max_command_v_mps - f.max_speed_mps) <= 1e-6);
    std::snprintf(what, sizeof what, "reported lost for %.1f s (more than %.1f s)", r.time_lost_s,
                  b.lost_when_outpaced_s);
    add("reported_lost", r.time_lost_s > b.lost_when_outpaced_s);
    return bars;
  }
  std::snprintf(what, sizeof what, "RMS %.3f m (at most %.3f m)", r.distance_error_rms_m, b.rms_m);
  add("rms", r.distance_error_rms_m <= b.rms_m);
  std::snprintf(what, sizeof what, "tracked %.3f (at least %.3f)", r.tracked_fraction, b.tracked);
  add("tracked", r.tracked_fraction >= b.tracked);
  const int after_walking = static_cast<int>(r.stops_after_walking);
  const double driven = r.max_after_walking_driven_m, turned = r.max_after_walking_turned_rad;
  const double closest = r.min_closest_after_stop_m;
  const auto standing = static_cast<unsigned>(r.stop_count + r.stops_after_faults);
  const auto allowed =
      static_cast<unsigned>(b.changes_per_stop) * standing + static_cast<unsigned>(b.extra_changes);
  std::snprintf(what, sizeof what, "%u follow/hold changes for %u standing periods (at most %u)",
                r.follow_hold_changes, standing, allowed);
  add("state_changes", r.follow_hold_changes <= allowed);
  std::snprintf(what, sizeof what, "moved %.3f m, %.3f rad while the person stood (at most %.3f m, %.3f rad)",
                driven, turned, b.standing_driven_m, b.standing_turned_rad);
  add("standing_motion", driven <= b.standing_driven_m && turned <= b.standing_turned_rad);
  if (after_walking > 0) {
    std::snprintf(what, sizeof what, "closest after a stop %.3f m (at least %.3f m)", closest,
                  b.closest_after_stop_factor * f.standoff_m);
    add("closest_after_stop", closest >= b.closest_after_stop_factor * f.standoff_m);
  }
  std::snprintf(what, sizeof what, "mean distance while walking %.3f m (at most %.3f m)",
                r.mean_walking_distance_m, f.standoff_m + b.walking_distance_margin_m);
  add("walking_distance", r.mean_walking_distance_m <= f.standoff_m + b.walking_distance_margin_m);
  if (!sc.occlusions.empty()) {
    std::snprintf(what, sizeof what, "reacquired after %.2f s (at most %.2f s)", r.max_reacquire_s,
                  b.reacquire_s);
    add("reacquire", r.max_reacquire_s <= b.reacquire_s);
  }
  if (sc.gone_at_s >= 0) {
    std::snprintf(what, sizeof what, "stood still %.2f s after the person was gone (at most %.2f s)",
                  r.stopped_after_gone_s, b.stop_after_gone_s);
    add("stop_after_gone", r.stopped_after_gone_s >= 0 && r.stopped_after_gone_s <= b.stop_after_gone_s);
  }
  return bars;
}

// Under a fault plan: every fault noticed and recovered from within its bound, the telemetry complete, and
// (over more than two minutes) the resident memory after the first minute grown by at most 1 MB.
void add_fault_bars(const Report& r, const FaultRunner& runner, double ran_s, std::vector<Bar>& bars) {
  char what[200];
  int applied = 0, noticed = 0, recovered = 0;
  std::string late_notice, late_recovery;
  for (const FaultRecord& f : runner.records()) {
    if (!f.applied) continue;
    ++applied;
    if (f.noticed_in_time()) {
      ++noticed;
    } else if (late_notice.empty()) {
      std::snprintf(what, sizeof what, "; first late: %s at %.1f s (%.3f s, bound %.3f s)",
                    f.event.label().c_str(), f.event.start_s, f.notice_delay_s(), f.notice_bound_s);
      late_notice = what;
    }
    if (f.recovered_in_time()) {
      ++recovered;
    } else if (late_recovery.empty()) {
      std::snprintf(what, sizeof what, "; first late: %s at %.1f s (%.3f s, bound %.3f s)",
                    f.event.label().c_str(), f.event.start_s, f.recover_delay_s(), f.recover_bound_s);
      late_recovery = what;
    }
  }
  std::snprintf(what, sizeof what, "%d of %d faults noticed within their bounds", noticed, applied);
  bars.push_back({"faults_noticed", noticed == applied, what + late_notice});
  std::snprintf(what, sizeof what, "%d of %d faults recovered from within their bounds", recovered, applied);
  bars.push_back({"faults_recovered", recovered == applied, what + late_recovery});
  std::snprintf(what, sizeof what, "%llu telemetry records dropped",
                static_cast<unsigned long long>(r.telemetry_dropped));
  bars.push_back({"telemetry_complete", r.telemetry_dropped == 0, what});
  if (ran_s > 120 && r.rss_first_minute_kb > 0) {
    const double samples_kb = r.samples_kb * kResidentPerSampleByte;
    const double growth = r.rss_end_kb - r.rss_first_minute_kb - samples_kb;
    std::snprintf(
        what, sizeof what,
        "resident memory grew %.0f kB after the first minute, %.0f kB of it this report's samples%s: "
        "%.0f kB (at most %.0f kB)",
        r.rss_end_kb - r.rss_first_minute_kb, samples_kb,
        kResidentPerSampleByte > 1 ? " with their sanitizer shadow" : "", growth, kMaxRssGrowthKb);
    bars.push_back({"memory", growth <= kMaxRssGrowthKb, what});
  }
}

std::string report_json(const Report& r, const std::vector<Bar>& bars, const sim::Scenario& sc,
                        double duration_s, const std::string& picture, const std::string& cameras,
                        bool lockstep, double wall_s, const FaultRunner* faults) {
  JsonWriter j(4, 2);
  j.begin_object().field("scenario", sc.name).field("duration_s", duration_s);
  j.field("mode", lockstep ? "lockstep" : "realtime").field("wall_s", wall_s).field("cameras", cameras);
  j.field("distance_error_rms_m", r.distance_error_rms_m).field("min_distance_m", r.min_distance_m);
  j.field("tracked_fraction", r.tracked_fraction).field("max_reacquire_s", r.max_reacquire_s);
  j.field("collisions", r.collisions).field("time_lost_s", r.time_lost_s);
  j.field("contacts", r.contacts).field("identity_switches", r.identity_switches);
  j.field("followed_track_changes", r.followed_track_changes);
  j.field("followed_other_s", r.followed_other_s).field("hidden_s", r.hidden_s);
  j.key("contact_with").begin_array();
  for (const std::string& c : r.contact_with) j.value(c);
  j.end_array();
  j.key("followed").begin_array();
  for (const Report::Followed& f : r.followed) {
    j.begin_object().field("from_s", f.from_s).field("to_s", f.to_s);
    j.field("who", f.who < 0    ? std::string("nobody")
                   : f.who == 0 ? sc.target_name
                                : sc.people[static_cast<std::size_t>(f.who - 1)].name);
    j.end_object();
  }
  j.end_array();
  j.field("stopped_after_gone_s", r.stopped_after_gone_s);
  j.field("commanded_stop_after_gone_s", r.commanded_stop_after_gone_s);
  j.field("max_command_v_mps", r.max_command_v_mps).field("max_command_w_radps", r.max_command_w_radps);
  j.field("cpu_s", r.cpu_s).field("cpu_fraction", r.cpu_s / duration_s).field("max_tick_ms", r.max_tick_ms);
  j.field("jitter_p50_ms", r.jitter_p50_ms).field("jitter_p99_ms", r.jitter_p99_ms);
  j.field("jitter_max_ms", r.jitter_max_ms).field("tick_p99_ms", r.tick_p99_ms);
  j.field("latency_p50_ms", r.latency_p50_ms).field("latency_p99_ms", r.latency_p99_ms);
  j.key("camera_frames").begin_array();
  for (const Report::CameraFigures& c : r.cameras) {
    j.begin_object().field("name", c.name).field("frames", c.frames).field("skipped", c.skipped);
    j.field("corrupt", c.corrupt).field("tracked", c.tracked).field("idle", c.idle).end_object();
  }
  j.end_array();
  j.key("thread_cpu_s").begin_object();
  for (const auto& [name, cpu] : r.thread_cpu_s) j.field(name, cpu);
  j.end_object();
  j.field("missed_periods", r.missed_periods).field("ticks", r.ticks).field("observations", r.observations);
  j.field("dropped_observations", r.dropped_observations);
  j.field("follow_hold_changes", r.follow_hold_changes)
      .field("mean_walking_distance_m", r.mean_walking_distance_m);
  j.field("max_standing_driven_m", r.max_standing_driven_m);
  j.field("max_standing_turned_rad", r.max_standing_turned_rad);
  j.field("min_closest_after_stop_m", r.min_closest_after_stop_m);
  j.field("stop_count", r.stop_count).field("stops_after_walking", r.stops_after_walking);
  j.field("followed_changes", r.followed_changes);
  j.key("stops").begin_array();
  for (const Report::Stop& s : r.stops) {
    j.begin_object().field("t_s", s.t_s).field("duration_s", s.duration_s).field("driven_m", s.driven_m);
    j.field("turned_rad", s.turned_rad)
        .field("closest_m", s.closest_m)
        .field("after_walking", s.after_walking);
    j.end_object();
  }
  j.end_array();
  j.field("faulted_samples", static_cast<std::uint64_t>(r.faulted_samples));
  j.field("rss_first_minute_kb", r.rss_first_minute_kb).field("rss_end_kb", r.rss_end_kb);
  j.field("rss_samples_kb", r.samples_kb);
  j.key("rss_hourly_kb").begin_array();
  for (const double kb : r.rss_hourly_kb) j.value(kb);
  j.end_array();
  j.field("telemetry_dropped", r.telemetry_dropped);
  if (faults) faults->write_json(j);
  j.key("bars").begin_array();
  for (const Bar& b : bars)
    j.begin_object().field("bar", b.name).field("met", b.met).field("what", b.what).end_object();
  j.end_array();
  j.field("bars_met", std::all_of(bars.begin(), bars.end(), [](const Bar& b) { return b.met; }));
  j.field("picture", picture).end_object();
  return j.take() + "\n";
}

}  // namespace followd::app
