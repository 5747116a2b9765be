// SPDX-License-Identifier: Apache-2.0
// The target particle filter.
#include "tracking/particle_filter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

namespace followd::tracking {
namespace {

constexpr double kLidarHalfWidthM = 0.15;       // half a torso: the target is in the beam when |y| below this
constexpr double kLidarGateM = 0.5;             // a lidar range this far from the track is something else
constexpr double kLidarRefuteHalfWidthM = 0.1;  // a track this near the beam's axis would be hit by it
constexpr double kLidarRefuteMaxRangeM = 10.0;  // (a person beyond this may not return the beam)
constexpr double kReacquireGateFactor = 2.0;    // a lost track re-locks at once within this many gates
constexpr double kTorsoHalfWidthM = 0.2;        // the narrow beam hits the person anywhere across the torso
constexpr double kLidarAcrossSigmaM = 0.1;      // how sharply that bounds the person sideways
constexpr TimeNs kTentativeStaleNs = 300 * kNsPerMs;  // an acquiring track unseen this long gives way
constexpr double kMinRangeSigmaM = 0.02;
constexpr TimeNs kChallengeUnsupportedNs = 250 * kNsPerMs;  // unseen this long, a track may be replaced
// An observation within the gate updates the track only if some particle explains it within this many
// sigmas: one farther off belongs to someone else (a second person beside the target), and pulling the
// cloud toward it a frame at a time would walk the track over to them.
constexpr double kConsistentSigmas = 4.0;
constexpr double kStartSpreadM = 0.15;  // a confirmed target's particles start this spread

double wrap(double a) {
  return std::remainder(a, 2.0 * std::numbers::pi);
}

}  // namespace

const char* track_state_name(TrackState s) {
  switch (s) {
    case TrackState::kNone:
      return "none";
    case TrackState::kTentative:
      return "tentative";
    case TrackState::kTracking:
      return "tracking";
    case TrackState::kLost:
      return "lost";
  }
  return "?";
}

void PoseHistory::push(TimeNs stamp_ns, const RobotPose& pose) {
  if (size_ > 0 && stamp_ns < entries_[head_].stamp_ns) return;  // time going backwards: ignore
  head_ = (head_ + 1) % kCapacity;
  entries_[head_] = {stamp_ns, pose};
  size_ = std::min(size_ + 1, kCapacity);
}

RobotPose PoseHistory::at(TimeNs stamp_ns) const {
  if (size_ == 0) return {};
  const Entry* newer = &entries_[head_];
  if (stamp_ns >= newer->stamp_ns) return newer->pose;
  for (std::size_t k = 1; k < size_; ++k) {
    const Entry* older = &entries_[(head_ + kCapacity - k) % kCapacity];
    if (older->stamp_ns <= stamp_ns) {
      const double span = static_cast<double>(newer->stamp_ns - older->stamp_ns);
      const double f = span > 0 ? static_cast<double>(stamp_ns - older->stamp_ns) / span : 1.0;
      return {older->pose.x_m + f * (newer->pose.x_m - older->pose.x_m),
              older->pose.y_m + f * (newer->pose.y_m - older->pose.y_m),
              older->pose.yaw_rad + f * wrap(newer->pose.yaw_rad - older->pose.yaw_rad)};
    }
    newer = older;
  }
  return newer->pose;  // older than the history: the oldest known pose
}

TargetTracker::TargetTracker(const TrackerConfig& config)
    : config_(config),
      rng_(config.seed != 0 ? static_cast<std::uint32_t>(config.seed)
                            : static_cast<std::uint32_t>(monotonic_now_ns())) {
  const auto n = static_cast<std::size_t>(std::max<std::int64_t>(config.particles, 16));
  particles_.resize(n);
  scratch_.resize(n);
  errors_.resize(n);
  weights_.assign(n, 1.0 / static_cast<double>(n));
}

void TargetTracker::set_config(const TrackerConfig& config) {
  const std::int64_t particles = config_.particles;
  const std::int64_t seed = config_.seed;
  config_ = config;
  config_.particles = particles;
  config_.seed = seed;
}

void TargetTracker::reset() {
  state_ = TrackState::kNone;
  tentative_hits_ = challenger_hits_ = 0;
  lidar_support_ns_ = lidar_refuted_ns_ = hidden_hold_ns_ = 0;
  estimate_ = {};
}

TargetTracker::Point TargetTracker::to_odom(const TargetCandidate& c, const RobotPose& robot) const {
  const double cs = std::cos(robot.yaw_rad), sn = std::sin(robot.yaw_rad);
  return {robot.x_m + cs * c.x_m - sn * c.y_m, robot.y_m + sn * c.x_m + cs * c.y_m};
}

void TargetTracker::initialise(const Point& at, double spread_m, double vx_mps, double vy_mps) {
  lidar_support_ns_ = lidar_refuted_ns_ = hidden_hold_ns_ = 0;
  const auto spread = static_cast<float>(spread_m);
  const auto vx = static_cast<float>(vx_mps), vy = static_cast<float>(vy_mps);
  for (Particle& p : particles_) {
    p = {static_cast<float>(at.x) + spread * normal_(rng_), static_cast<float>(at.y) + spread * normal_(rng_),
         vx + 0.3f * normal_(rng_), vy + 0.3f * normal_(rng_)};
  }
  std::fill(weights_.begin(), weights_.end(), 1.0 / static_cast<double>(weights_.size()));
}

void TargetTracker::predict(TimeNs now_ns, const RobotPose& robot) {
  if (!std::isfinite(robot.x_m) || !std::isfinite(robot.y_m) || !std::isfinite(robot.yaw_rad)) return;
  const TimeNs previous_ns = now_ns_;  // (a hold behind someone made in the last tick still holds)
  const double dt = now_ns_ == 0 ? 0.0 : ns_to_s(now_ns - now_ns_);
  if (now_ns_ != 0 && dt < 0) return;  // time going backwards: keep the last state
  now_ns_ = now_ns;
  robot_ = robot;
  poses_.push(now_ns, robot);
  if (dt > 0 && state_ != TrackState::kNone) {
    const double sdt = std::sqrt(dt);
    const auto pos_noise = static_cast<float>(config_.position_noise_mps * sdt);
    const auto vel_noise = static_cast<float>(config_.velocity_noise_mps2 * sdt);
    const auto fdt = static_cast<float>(dt);
    for (Particle& p : particles_) {
      p.x += p.vx * fdt + pos_noise * normal_(rng_);
      p.y += p.vy * fdt + pos_noise * normal_(rng_);
      p.vx += vel_noise * normal_(rng_);
      p.vy += vel_noise * normal_(rng_);
    }
  }
  if (state_ == TrackState::kTracking) {
    const double age = ns_to_s(now_ns_ - std::max({last_update_ns_, lidar_support_ns_, hidden_hold_ns_}));
    refresh_estimate();
    // The lidar sees through where the person should stand, and no camera has seen them since.
    const bool refuted = config_.lidar_refute_s > 0 && lidar_refuted_ns_ != 0 &&
                         last_update_ns_ < lidar_refuted_ns_ &&
                         ns_to_s(now_ns_ - lidar_refuted_ns_) >= config_.lidar_refute_s;
    // Hidden behind someone tracked (held in the last tick): the spread grows while the person goes
    // unseen, but where they are is bounded by the one who hides them; the hold itself ends the track in
    // time.
    const bool hidden = hidden_hold_ns_ != 0 && hidden_hold_ns_ >= previous_ns;
    const bool spread = estimate_.position_sigma_m > config_.max_position_sigma_m && !hidden;
    if (age > config_.lost_after_s || spread || refuted) {
      state_ = TrackState::kLost;
      lidar_refuted_ns_ = 0;
    }
  }
  refresh_estimate();
}

TargetTracker::Weighed TargetTracker::weigh(const Point& candidate, const TargetObservation& obs,
                                            double dt_back_s, double max_sigmas) {
  // Likelihood of each particle in range and bearing from where the robot was at capture time. With
  // max_sigmas, an observation no particle explains within that many sigmas leaves the weights as they are.
  const RobotPose at = poses_.at(obs.stamp_ns);
  const auto back = static_cast<float>(dt_back_s);
  const double cr = std::hypot(candidate.x - at.x_m, candidate.y - at.y_m);
  const double cb = std::atan2(candidate.y - at.y_m, candidate.x - at.x_m);
  const double sr = std::max(kMinRangeSigmaM, config_.range_sigma_m * std::max(1.0, cr));
  double nearest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    const Particle& p = particles_[i];
    const double px = p.x - p.vx * back, py = p.y - p.vy * back;  // where this particle was at capture time
    const double pr = std::hypot(px - at.x_m, py - at.y_m);
    const double pb = std::atan2(py - at.y_m, px - at.x_m);
    const double er = (pr - cr) / sr, eb = wrap(pb - cb) / config_.bearing_sigma_rad;
    errors_[i] = er * er + eb * eb;
    nearest = std::min(nearest, errors_[i]);
  }
  if (max_sigmas > 0 && !(nearest <= max_sigmas * max_sigmas)) return Weighed::kInconsistent;
  double total = 0;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    weights_[i] *= std::exp(-0.5 * errors_[i]) + 1e-300;
    total += weights_[i];
  }
  return total > 0 && std::isfinite(total) ? Weighed::kApplied : Weighed::kDegenerate;
}

void TargetTracker::normalise_and_resample() {
  double total = 0;
  for (double w : weights_) total += w;
  const double n = static_cast<double>(weights_.size());
  if (!(total > 0) || !std::isfinite(total)) {
    std::fill(weights_.begin(), weights_.end(), 1.0 / n);
    return;
  }
  double sum_sq = 0;
  for (double& w : weights_) {
    w /= total;
    sum_sq += w * w;
  }
  const double ess = 1.0 / sum_sq;
  if (ess >= config_.resample_threshold * n) return;
  // Systematic resampling.
  std::uniform_real_distribution<double> u(0.0, 1.0 / n);
  double target = u(rng_), cumulative = weights_[0];
  std::size_t j = 0;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    while (target > cumulative && j + 1 < weights_.size()) cumulative += weights_[++j];
    scratch_[i] = particles_[j];
    target += 1.0 / n;
  }
  particles_.swap(scratch_);
  std::fill(weights_.begin(), weights_.end(), 1.0 / n);
}

TargetTracker::Point TargetTracker::mean_position() const {
  double x = 0, y = 0;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    x += weights_[i] * particles_[i].x;
    y += weights_[i] * particles_[i].y;
  }
  return {x, y};
}

void TargetTracker::update(const TargetObservation& obs) {
  if (obs.count == 0 || obs.count > kMaxCandidates || obs.stamp_ns <= 0) return;
  for (std::size_t c = 0; c < obs.count; ++c) {
    if (!std::isfinite(obs.candidates[c].x_m) || !std::isfinite(obs.candidates[c].y_m)) return;
  }
  if (poses_.empty()) return;  // no robot pose yet: the observation cannot be placed
  const RobotPose at = poses_.at(obs.stamp_ns);
  std::array<Point, kMaxCandidates> odom{};
  for (std::size_t c = 0; c < obs.count; ++c) odom[c] = to_odom(obs.candidates[c], at);
  const double dt_back = std::max(0.0, ns_to_s(now_ns_ - obs.stamp_ns));

  auto distance = [](const Point& a, const Point& b) { return std::hypot(a.x - b.x, a.y - b.y); };
  auto nearest = [&](const Point& to) {
    std::size_t best = 0;
    for (std::size_t c = 1; c < obs.count; ++c) {
      if (distance(odom[c], to) < distance(odom[best], to)) best = c;
    }
    return best;
  };

  switch (state_) {
    case TrackState::kNone:
    case TrackState::kLost: {
      if (state_ == TrackState::kLost) {
        // Re-lock at once on an observation near where the lost track should be by now.
        const Point predicted = mean_position();
        const std::size_t c = nearest(predicted);
        if (distance(odom[c], predicted) <= kReacquireGateFactor * config_.gate_m) {
          initialise(odom[c], 0.1);
          state_ = TrackState::kTracking;
          last_update_ns_ = obs.stamp_ns;
          ++estimate_.updates;
          (void)weigh(odom[c], obs, 0.0, 0.0);
          normalise_and_resample();
          refresh_estimate();
          return;
        }
      }
      state_ = TrackState::kTentative;
      tentative_ = odom[0];
      tentative_hits_ = 1;
      tentative_ns_ = obs.stamp_ns;
      break;
    }
    case TrackState::kTentative: {
      const std::size_t c = nearest(tentative_);
      if (distance(odom[c], tentative_) <= config_.gate_m) {
        tentative_ = odom[c];
        tentative_ns_ = std::max(tentative_ns_, obs.stamp_ns);
        if (++tentative_hits_ >= config_.confirm_observations) {
          initialise(tentative_, kStartSpreadM);
          state_ = TrackState::kTracking;
          last_update_ns_ = obs.stamp_ns;
          (void)weigh(odom[c], obs, 0.0, 0.0);
          normalise_and_resample();
        }
      } else {
        // Two sources in view while acquiring: the person to follow stands nearest the robot, so a farther
        // one takes over only once the nearer has gone unseen. (Alternating observations of a person and a
        // lamp must not let whichever shows twice in a row win.)
        const Point robot{at.x_m, at.y_m};
        const bool nearer = distance(odom[0], robot) < distance(tentative_, robot);
        const bool stale = obs.stamp_ns - tentative_ns_ > kTentativeStaleNs;
        if (nearer || stale) {
          tentative_ = odom[0];
          tentative_hits_ = 1;
          tentative_ns_ = obs.stamp_ns;
        }
      }
      break;
    }
    case TrackState::kTracking: {
      const Point mean = mean_position();
      const std::size_t c = nearest(mean);
      const double gate = config_.gate_m + 2.0 * estimate_.position_sigma_m;
      // Only the candidate the track's prior favours updates it: the mirror solution is never mixed in.
      const Weighed weighed = distance(odom[c], mean) <= gate
                                  ? weigh(odom[c], obs, dt_back, kConsistentSigmas)
                                  : Weighed::kInconsistent;
      if (weighed != Weighed::kInconsistent) {
        if (weighed == Weighed::kApplied) {
          normalise_and_resample();
          last_update_ns_ = std::max(last_update_ns_, obs.stamp_ns);
          if (lidar_refuted_ns_ != 0 && obs.stamp_ns >= lidar_refuted_ns_) lidar_refuted_ns_ = 0;
          estimate_.last_camera = obs.camera;
          ++estimate_.updates;
        } else {
          std::fill(weights_.begin(), weights_.end(), 1.0 / static_cast<double>(weights_.size()));
        }
        challenger_hits_ = 0;
      } else {
        ++estimate_.rejected;
        const std::size_t k = challenger_hits_ > 0 ? nearest(challenger_) : 0;
        if (challenger_hits_ > 0 && distance(odom[k], challenger_) <= config_.gate_m) {
          challenger_ = odom[k];
          ++challenger_hits_;
        } else {
          challenger_ = odom[k];
          challenger_hits_ = 1;
          challenger_first_ns_ = obs.stamp_ns;
        }
        // A track a camera saw a moment ago is not given up for someone else: it may be one frame or three
        // of the person missed while another person stays in view (the rear camera sees one walk away).
        const bool track_unsupported = last_update_ns_ < challenger_first_ns_ &&
                                       obs.stamp_ns - last_update_ns_ >= kChallengeUnsupportedNs;
        if (challenger_hits_ >= config_.confirm_observations && track_unsupported) {
          initialise(challenger_, kStartSpreadM);
          last_update_ns_ = obs.stamp_ns;
          challenger_hits_ = 0;
          ++estimate_.replaced;
        }
      }
      break;
    }
  }
  refresh_estimate();
}

void TargetTracker::update_frame(const TargetObservation* frame, std::size_t count) {
  if (count == 0) return;
  if (count == 1 || poses_.empty()) {
    update(frame[0]);
    return;
  }
  // The observation nearest a point (over its candidates), in the odometry frame at its capture time.
  auto distance_to = [&](const TargetObservation& obs, const Point& to) {
    const RobotPose at = poses_.at(obs.stamp_ns);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t c = 0; c < std::min<std::size_t>(obs.count, kMaxCandidates); ++c) {
      const Point p = to_odom(obs.candidates[c], at);
      const double d = std::hypot(p.x - to.x, p.y - to.y);
      if (std::isfinite(d)) best = std::min(best, d);
    }
    return best;
  };
  auto nearest_to = [&](auto&& where) {
    std::size_t best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < count; ++i) {
      const double d = distance_to(frame[i], where(frame[i]));
      if (d < best_d) best = i, best_d = d;
    }
    return std::pair{best, best_d};
  };
  const auto robot_at = [&](const TargetObservation& obs) {
    const RobotPose at = poses_.at(obs.stamp_ns);
    return Point{at.x_m, at.y_m};
  };
  Point reference{0, 0};
  double gate = -1;  // none: nothing is the track's
  switch (state_) {
    case TrackState::kTracking:
      reference = mean_position();
      gate = config_.gate_m + 2.0 * estimate_.position_sigma_m;
      break;
    case TrackState::kLost:
      reference = mean_position();
      gate = kReacquireGateFactor * config_.gate_m;
      break;
    case TrackState::kTentative:
      reference = tentative_;
      gate = config_.gate_m;
      break;
    case TrackState::kNone:
      break;
  }
  const auto [track, track_d] = nearest_to([&](const TargetObservation&) { return reference; });
  if (gate >= 0 && track_d <= gate) {
    update(frame[track]);  // the track's own; the others in the frame are someone or something else
    return;
  }
  // None is the track's: the one to acquire (or to challenge the track with) stands nearest the robot, or
  // continues the challenger already seen.
  if (state_ == TrackState::kTracking && challenger_hits_ > 0) {
    const auto [next, next_d] = nearest_to([&](const TargetObservation&) { return challenger_; });
    if (next_d <= config_.gate_m) {
      update(frame[next]);
      return;
    }
  }
  update(frame[nearest_to(robot_at).first]);
}

bool TargetTracker::apply_assigned(const TargetObservation& obs, double vx_mps, double vy_mps) {
  if (obs.count == 0 || obs.count > kMaxCandidates || obs.stamp_ns <= 0 || poses_.empty()) return false;
  for (std::size_t c = 0; c < obs.count; ++c) {
    if (!std::isfinite(obs.candidates[c].x_m) || !std::isfinite(obs.candidates[c].y_m)) return false;
  }
  const RobotPose at = poses_.at(obs.stamp_ns);
  std::array<Point, kMaxCandidates> odom{};
  for (std::size_t c = 0; c < obs.count; ++c) odom[c] = to_odom(obs.candidates[c], at);
  const bool tracking = state_ == TrackState::kTracking;
  const Point reference = tracking || state_ == TrackState::kLost ? mean_position() : odom[0];
  std::size_t c = 0;
  for (std::size_t k = 1; k < obs.count; ++k) {
    if (std::hypot(odom[k].x - reference.x, odom[k].y - reference.y) <
        std::hypot(odom[c].x - reference.x, odom[c].y - reference.y))
      c = k;
  }
  bool applied = false;
  if (tracking) {
    const double dt_back = std::max(0.0, ns_to_s(now_ns_ - obs.stamp_ns));
    const Weighed weighed = weigh(odom[c], obs, dt_back, kConsistentSigmas);
    if (weighed == Weighed::kApplied) {
      normalise_and_resample();
      applied = true;
    } else if (weighed == Weighed::kDegenerate) {
      std::fill(weights_.begin(), weights_.end(), 1.0 / static_cast<double>(weights_.size()));
    }
  } else {
    initialise(odom[c], 0.1, vx_mps, vy_mps);
    state_ = TrackState::kTracking;
    (void)weigh(odom[c], obs, 0.0, 0.0);
    normalise_and_resample();
    applied = true;
  }
  if (applied) {
    last_update_ns_ = std::max(last_update_ns_, obs.stamp_ns);
    if (lidar_refuted_ns_ != 0 && obs.stamp_ns >= lidar_refuted_ns_) lidar_refuted_ns_ = 0;
    estimate_.last_camera = obs.camera;
    ++estimate_.updates;
  } else {
    ++estimate_.rejected;
  }
  refresh_estimate();
  return applied;
}

void TargetTracker::start_at(const TargetObservation& obs) {
  if (obs.count == 0 || obs.count > kMaxCandidates || poses_.empty() ||
      !std::isfinite(obs.candidates[0].x_m) || !std::isfinite(obs.candidates[0].y_m))
    return;
  const Point at = to_odom(obs.candidates[0], poses_.at(obs.stamp_ns));
  initialise(at, kStartSpreadM);
  state_ = TrackState::kTracking;
  last_update_ns_ = obs.stamp_ns;
  tentative_hits_ = challenger_hits_ = 0;
  (void)weigh(at, obs, 0.0, 0.0);
  normalise_and_resample();
  refresh_estimate();
}

OdomState TargetTracker::odom_state() const {
  OdomState o;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    const double w = weights_[i];
    o.x_m += w * particles_[i].x;
    o.y_m += w * particles_[i].y;
    o.vx_mps += w * particles_[i].vx;
    o.vy_mps += w * particles_[i].vy;
  }
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    const double w = weights_[i], dx = particles_[i].x - o.x_m, dy = particles_[i].y - o.y_m;
    o.cov_xx += w * dx * dx;
    o.cov_xy += w * dx * dy;
    o.cov_yy += w * dy * dy;
  }
  return o;
}

void TargetTracker::hold_hidden(TimeNs now_ns) {
  if (state_ != TrackState::kTracking || ns_to_s(now_ns - last_update_ns_) > config_.lidar_hold_s) return;
  hidden_hold_ns_ = std::max(hidden_hold_ns_, now_ns);
  refresh_estimate();
}

void TargetTracker::set_mean_velocity(double vx_mps, double vy_mps) {
  if (state_ != TrackState::kTracking || !std::isfinite(vx_mps) || !std::isfinite(vy_mps)) return;
  const OdomState o = odom_state();
  const auto dvx = static_cast<float>(vx_mps - o.vx_mps), dvy = static_cast<float>(vy_mps - o.vy_mps);
  for (Particle& p : particles_) p.vx += dvx, p.vy += dvy;
  refresh_estimate();
}

void TargetTracker::update_lidar(TimeNs stamp_ns, double range_m) {
  if (state_ != TrackState::kTracking || !std::isfinite(range_m) || range_m <= 0) return;
  if (std::abs(estimate_.y_m) > kLidarHalfWidthM || estimate_.x_m <= 0) return;  // not in the beam
  if (range_m > estimate_.range_m + kLidarGateM) {
    // The beam passes where the person should be. Squarely in it and in reach, that refutes the track.
    if (std::abs(estimate_.y_m) <= kLidarRefuteHalfWidthM && estimate_.range_m <= kLidarRefuteMaxRangeM &&
        lidar_refuted_ns_ == 0) {
      lidar_refuted_ns_ = stamp_ns;
    }
    return;
  }
  lidar_refuted_ns_ = 0;
  if (range_m < estimate_.range_m - kLidarGateM) return;  // something stands between the robot and the person
  // The person, still there where the track predicts, with the beacon hidden: the track holds a while.
  if (ns_to_s(stamp_ns - last_update_ns_) <= config_.lidar_hold_s) {
    lidar_support_ns_ = std::max(lidar_support_ns_, stamp_ns);
  }
  const RobotPose at = poses_.at(stamp_ns);
  const double cs = std::cos(at.yaw_rad), sn = std::sin(at.yaw_rad);
  double total = 0;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    const Particle& p = particles_[i];
    const double along = cs * (p.x - at.x_m) + sn * (p.y - at.y_m);  // range along the beam
    const double e = (along - range_m) / config_.lidar_sigma_m;
    // The return comes from the person only if they stand in the beam: that bounds them sideways too.
    const double across = -sn * (p.x - at.x_m) + cs * (p.y - at.y_m);
    const double outside = std::max(0.0, std::abs(across) - kTorsoHalfWidthM) / kLidarAcrossSigmaM;
    weights_[i] *= std::exp(-0.5 * (e * e + outside * outside)) + 1e-300;
    total += weights_[i];
  }
  if (!(total > 0) || !std::isfinite(total)) {
    std::fill(weights_.begin(), weights_.end(), 1.0 / static_cast<double>(weights_.size()));
    return;
  }
  normalise_and_resample();
  refresh_estimate();
}

void TargetTracker::refresh_estimate() {
  TrackEstimate& e = estimate_;
  e.state = state_;
  e.stamp_ns = now_ns_;
  e.last_update_ns = last_update_ns_;
  e.supported_ns = std::max({last_update_ns_, lidar_support_ns_, hidden_hold_ns_});
  if (state_ != TrackState::kTracking && state_ != TrackState::kLost) {
    e.confidence = 0;
    return;
  }
  double x = 0, y = 0, vx = 0, vy = 0;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    const double w = weights_[i];
    x += w * particles_[i].x;
    y += w * particles_[i].y;
    vx += w * particles_[i].vx;
    vy += w * particles_[i].vy;
  }
  double cxx = 0, cxy = 0, cyy = 0, cvv = 0;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    const double w = weights_[i], dx = particles_[i].x - x, dy = particles_[i].y - y;
    cxx += w * dx * dx;
    cxy += w * dx * dy;
    cyy += w * dy * dy;
    const double dvx = particles_[i].vx - vx, dvy = particles_[i].vy - vy;
    cvv += w * (dvx * dvx + dvy * dvy);
  }
  e.velocity_sigma_mps = std::sqrt(std::max(0.0, cvv));
  // In the current base frame.
  const double cs = std::cos(robot_.yaw_rad), sn = std::sin(robot_.yaw_rad);
  const double rx = x - robot_.x_m, ry = y - robot_.y_m;
  e.x_m = cs * rx + sn * ry;
  e.y_m = -sn * rx + cs * ry;
  e.vx_mps = cs * vx + sn * vy;
  e.vy_mps = -sn * vx + cs * vy;
  e.range_m = std::hypot(e.x_m, e.y_m);
  e.bearing_rad = std::atan2(e.y_m, e.x_m);
  e.cov_xx = cs * cs * cxx + 2 * cs * sn * cxy + sn * sn * cyy;
  e.cov_yy = sn * sn * cxx - 2 * cs * sn * cxy + cs * cs * cyy;
  e.cov_xy = (cs * cs - sn * sn) * cxy + cs * sn * (cyy - cxx);
  const double tr = cxx + cyy, det = cxx * cyy - cxy * cxy;
  const double lmax = tr / 2 + std::sqrt(std::max(0.0, tr * tr / 4 - det));
  e.position_sigma_m = std::sqrt(std::max(0.0, lmax));
  const double age = ns_to_s(now_ns_ - last_update_ns_);
  e.confidence = state_ == TrackState::kTracking
                     ? std::clamp(1.0 - age / config_.lost_after_s, 0.0, 1.0) *
                           std::clamp(1.0 - e.position_sigma_m / config_.max_position_sigma_m, 0.0, 1.0)
                     : 0.0;
}

}  // namespace followd::tracking
