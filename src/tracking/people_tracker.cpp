// SPDX-License-Identifier: Apache-2.0
// Tracks for everyone in view, the followed identity among them.
#include "tracking/people_tracker.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace followd::tracking {
namespace {

constexpr double kGateChi2 = 13.8;  // 99.9 % of a true match in two dimensions
// An observation the person's by a likelihood ratio below 4 (2 ln 4 in negative log-likelihood) against
// someone else's could be either's.
constexpr double kAmbiguousNll = 2.77;
constexpr TimeNs kTentativeStaleNs = 300 * kNsPerMs;  // an unconfirmed track unseen this long was nothing
constexpr double kMinLifeS = 0.5;                     // a confirmed track unseen this long ends...
constexpr double kLifePerSeenS = 0.5;  // ...plus this much per second it was seen (at most hidden_hold_s)
constexpr double kCoastAfterS = 0.3;   // unseen this long, a track's velocity starts to decay...
constexpr double kCoastDecayS = 1.0;   // ...with this time constant
constexpr TimeNs kBesideNs = 200 * kNsPerMs;       // observed this close in time to the person: someone else
constexpr TimeNs kReadingSeenNs = 500 * kNsPerMs;  // a wearer seen this lately may be the person, code unread
constexpr TimeNs kReappearAfterNs = 300 * kNsPerMs;  // a hidden person may reappear as a new track
constexpr double kReappearMps = 1.0;           // where they may be grows this fast while they are hidden...
constexpr double kMaxReappearM = 3.0;          // ...up to this far beyond the gate
constexpr double kLidarBeamHalfWidthM = 0.25;  // someone this near the beam's axis returns it
constexpr double kLidarMatchM = 0.5;
constexpr double kMinRangeSigmaM = 0.02;
constexpr double kMaxGateSigmaM = 0.5;  // someone else's gate grows with their uncertainty up to this
// ...and reaches no farther than this, plus a brisk walk for the time since the track's last observation.
constexpr double kStepSlackM = 0.3;
constexpr double kStepMps = 2.0;
constexpr double kRelockGates = 2.0;  // the person's lost track takes an observation this many gates off
constexpr double kInitialVelocitySigmaMps = 1.0;
constexpr TimeNs kHidingSeenNs = 200 * kNsPerMs;  // someone seen this lately may hide the person...
constexpr double kHidingNearerM = 0.2;            // ...standing at least this much nearer the robot...
constexpr double kShadowHalfWidthM = 0.4;  // ...and this near the line of sight (a body and the beacon)
// Someone this near the person overlaps them in view: either may hide the other.
constexpr double kOverlapM = 0.3;
// The held person's prediction: where they were walking to, at their pace, this uncertain at first and
// growing this fast (their own filter's spread grows with the velocity noise, and soon reaches everyone
// near).
constexpr double kCoastSigmaM = 0.15;
constexpr double kCoastSigmaMps = 0.25;
constexpr double kHeldReachSigmas = 2.0;
constexpr double kWalkedOverS = 1.0;  // the hidden person's prediction coasts at their pace over this long
constexpr double kInitialPositionSigmaM = 0.3;
// Across the line of sight a camera places a beacon or marker within millimetres (its bearing), along it
// within centimetres (its size): an observation this far across the line of sight from the person's last one
// in the same camera a moment before (or the configured bearing noise at its range, where more; plus a
// walker's pace since) is someone else's. (Someone turning back in front of the person hides them, and their
// beacon shows a step aside from the person's.)
constexpr double kAcrossSlackM = 0.08;
constexpr double kAcrossMps = 1.5;
constexpr TimeNs kAcrossWithinNs = 100 * kNsPerMs;

}  // namespace

PeopleTracker::PeopleTracker(const TrackerConfig& config, std::int32_t person_identity)
    : config_(config), person_identity_(person_identity), pf_(config) {}

void PeopleTracker::set_config(const TrackerConfig& config) {
  pf_.set_config(config);
  const std::int64_t particles = config_.particles, seed = config_.seed;
  config_ = config;
  config_.particles = particles;
  config_.seed = seed;
}

void PeopleTracker::reset() {
  pf_.reset();
  for (Track& t : tracks_) t = {};
  followed_ = -1;
  person_known_ = false;
  person_code_read_ = false;
  person_onset_ns_ = 0;
  published_ = {};
  sightings_count_ = sightings_next_ = 0;
  hidden_held_ = false;
  last_seen_ = {};
}

void PeopleTracker::note_sighting(TimeNs t_ns, const Eigen::Vector2d& at) {
  sightings_[sightings_next_] = {t_ns, at};
  sightings_next_ = (sightings_next_ + 1) % kSightings;
  sightings_count_ = std::min(sightings_count_ + 1, kSightings);
}

bool PeopleTracker::walked_velocity(Eigen::Vector2d& v) const {
  if (sightings_count_ < 2) return false;
  const Sighting& newest = sightings_[(sightings_next_ + kSightings - 1) % kSightings];
  const Sighting* oldest = &newest;
  for (std::size_t back = 2; back <= sightings_count_; ++back) {
    const Sighting& s = sightings_[(sightings_next_ + kSightings - back) % kSightings];
    if (ns_to_s(newest.t_ns - s.t_ns) > kWalkedOverS) break;
    oldest = &s;
  }
  const double dt = ns_to_s(newest.t_ns - oldest->t_ns);
  if (dt < kWalkedOverS / 2) return false;
  v = (newest.at - oldest->at) / dt;
  return v.allFinite();
}

Eigen::Matrix2d PeopleTracker::observation_noise(const Eigen::Vector2d& z,
                                                 const Eigen::Vector2d& robot) const {
  const Eigen::Vector2d d = z - robot;
  const double r = d.norm();
  const double sr = std::max(kMinRangeSigmaM, config_.range_sigma_m * std::max(1.0, r));
  const double st = config_.bearing_sigma_rad * std::max(r, 0.3);
  const double b = std::atan2(d.y(), d.x()), c = std::cos(b), s = std::sin(b);
  Eigen::Matrix2d rot;
  rot << c, -s, s, c;
  return rot * Eigen::Vector2d(sr * sr, st * st).asDiagonal() * rot.transpose();
}

double PeopleTracker::cost(const Track& t, bool followed, const Eigen::Vector2d& c,
                           const Eigen::Vector2d& robot, double dt_back_s, double* nll) const {
  Eigen::Vector2d predicted = t.x.head<2>() - t.x.tail<2>() * dt_back_s;
  Eigen::Matrix2d pos = t.p.topLeftCorner<2, 2>();
  if (followed && hidden_held_) {
    // Held behind someone: the person comes out where they were walking to, at the pace they walked. (Their
    // own filter's spread grows fast while unseen: someone else's track beside them would fit their
    // reappearance as well, and take it.)
    double sigma = 0;
    predicted = coasted(now_ns_ - static_cast<TimeNs>(dt_back_s * 1e9), sigma);
    pos = Eigen::Matrix2d::Identity() * sigma * sigma;
  }
  const Eigen::Vector2d e = c - predicted;
  const Eigen::Matrix2d s = pos + observation_noise(c, robot);
  const double det = s.determinant();
  if (!(det > 0) || !e.allFinite()) return AssignmentProblem::kForbidden;
  const double d2 = e.dot(s.inverse() * e);
  const double tr = pos.trace(), det_pos = pos.determinant();
  const double sigma = std::sqrt(std::max(0.0, tr / 2 + std::sqrt(std::max(0.0, tr * tr / 4 - det_pos))));
  // The gate in metres too: however uncertain a track has grown, it does not reach across the room. The
  // person's is the single-target filter's: the gate and two sigmas while tracked, twice the gate once lost.
  double reach = config_.gate_m + 2.0 * std::min(sigma, kMaxGateSigmaM);
  // Someone else's track reaches no farther than they could have walked since it was last observed (and
  // the observations' noise): seen a frame ago, a track does not step 0.9 m to someone who has just come
  // into view (the assignment, placing as many observations as the gates allow, would move it there and
  // give its own observation to the person's held track).
  if (!followed && t.last_ns > 0) {
    const double unseen_s = std::max(0.0, ns_to_s(now_ns_ - t.last_ns) - dt_back_s);
    reach = std::min(reach, kStepSlackM + kStepMps * unseen_s);
  }
  if (followed) {
    const TrackEstimate& person = pf_.estimate();
    reach = person.state == TrackState::kTracking ? config_.gate_m + 2.0 * person.position_sigma_m
                                                  : kRelockGates * config_.gate_m;
    // Held behind someone, within two of its prediction's sigmas: someone unseen so far who steps out
    // beside the one hiding them is not the person coming out.
    if (hidden_held_) reach = kHeldReachSigmas * sigma;
  }
  // The person's own track is gated in metres alone, as the single-target filter was (its particles may be
  // more certain than the detector's errors at the fisheye's edge, and its filter still refuses what no
  // particle explains); someone else's must also fit the prediction.
  if ((!followed && !(d2 <= kGateChi2)) || !(e.norm() <= reach)) return AssignmentProblem::kForbidden;
  if (nll != nullptr) *nll = d2 + std::log(det);
  return d2;
}

void PeopleTracker::predict(TimeNs now_ns, const RobotPose& robot) {
  if (!std::isfinite(robot.x_m) || !std::isfinite(robot.y_m) || !std::isfinite(robot.yaw_rad)) return;
  if (now_ns_ != 0 && now_ns < now_ns_) return;
  const double dt = now_ns_ == 0 ? 0.0 : ns_to_s(now_ns - now_ns_);
  now_ns_ = now_ns;
  robot_ = robot;
  poses_.push(now_ns, robot);
  pf_.predict(now_ns, robot);
  const double q_pos = config_.position_noise_mps * config_.position_noise_mps * dt;
  const double q_vel = config_.velocity_noise_mps2 * config_.velocity_noise_mps2 * dt;
  for (std::size_t i = 0; i < kMaxTracks; ++i) {
    Track& t = tracks_[i];
    if (!t.used || static_cast<int>(i) == followed_ || dt <= 0) continue;
    if (ns_to_s(now_ns - t.last_ns) > kCoastAfterS) t.x.tail<2>() *= std::exp(-dt / kCoastDecayS);
    Eigen::Matrix4d f = Eigen::Matrix4d::Identity();
    f(0, 2) = f(1, 3) = dt;
    t.x = f * t.x;
    t.p = f * t.p * f.transpose();
    t.p.diagonal() += Eigen::Vector4d(q_pos, q_pos, q_vel, q_vel);
    t.at_ns = now_ns;
  }
  sync_followed();
  // The person unseen behind someone tracked, who stands in the line of sight: their going unseen is
  // explained, and the person's track holds on its prediction (as the lidar holds it on their body).
  const bool hidden =
      followed_ >= 0 && now_ns - tracks_[idx(followed_)].last_ns > kBesideNs / 2 && someone_hides_person();
  if (hidden) {
    // (Coasting at the pace they walked over the last second.)
    Eigen::Vector2d v;
    if (!hidden_held_) {
      if (walked_velocity(v)) {
        pf_.set_mean_velocity(v.x(), v.y());
      } else {
        v = person_v_;
      }
      coast_at_ = person_at_;
      coast_v_ = v;
      coast_seen_ns_ = person_seen_ns_;
    }
    pf_.hold_hidden(now_ns);
  }
  hidden_held_ = hidden;
  // Tracks end: an unconfirmed one soon, someone else's after a time that grows with how long they were
  // seen, the person's after tracker.hidden_hold_s.
  for (std::size_t i = 0; i < kMaxTracks; ++i) {
    Track& t = tracks_[i];
    if (!t.used) continue;
    const double unseen_s = ns_to_s(now_ns - t.last_ns);
    if (static_cast<int>(i) == followed_) {
      if (unseen_s > config_.hidden_hold_s) {
        person_ended_ns_ = now_ns;
        t.used = false;
        followed_ = -1;
      }
    } else if (!t.confirmed) {
      if (now_ns - t.last_ns > kTentativeStaleNs) t.used = false;
    } else {
      const double life_s = std::clamp(kMinLifeS + kLifePerSeenS * ns_to_s(t.last_ns - t.first_ns), kMinLifeS,
                                       std::max(kMinLifeS, config_.hidden_hold_s));
      if (unseen_s > life_s) t.used = false;
    }
  }
  choose_person();
  publish();
}

Eigen::Vector2d PeopleTracker::coasted(TimeNs t_ns, double& sigma_m) const {
  const double since = std::max(0.0, ns_to_s(t_ns - coast_seen_ns_));
  sigma_m = kCoastSigmaM + kCoastSigmaMps * since;
  return coast_at_ + coast_v_ * since;
}

bool PeopleTracker::stepped_across(const TargetObservation& obs, const Eigen::Vector2d& at,
                                   const Eigen::Vector2d& robot) const {
  const LastSeen& seen = last_seen_[camera_slot(obs.camera)];
  if (seen.t_ns == 0 || obs.stamp_ns < seen.t_ns || obs.stamp_ns - seen.t_ns > kAcrossWithinNs) return false;
  const Eigen::Vector2d sight = at - robot;
  const double r = sight.norm();
  if (!(r > 1e-3)) return false;
  const Eigen::Vector2d step = at - seen.at;
  const double across = std::abs(sight.x() * step.y() - sight.y() * step.x()) / r;
  const double slack = std::max(kAcrossSlackM, config_.bearing_sigma_rad * r);
  return across > slack + kAcrossMps * ns_to_s(obs.stamp_ns - seen.t_ns);
}

bool PeopleTracker::someone_hides_person() const {
  if (followed_ < 0) return false;
  const Eigen::Vector2d robot(robot_.x_m, robot_.y_m);
  const Eigen::Vector2d to_person = tracks_[idx(followed_)].x.head<2>() - robot;
  const double range = to_person.norm();
  if (!(range > kHidingNearerM)) return false;
  const Eigen::Vector2d axis = to_person / range;
  for (std::size_t i = 0; i < kMaxTracks; ++i) {
    const Track& t = tracks_[i];
    if (!t.used || !t.confirmed || static_cast<int>(i) == followed_ || now_ns_ - t.last_ns > kHidingSeenNs)
      continue;
    const Eigen::Vector2d d = t.x.head<2>() - robot;
    const double along = d.dot(axis), across = std::abs(axis.x() * d.y() - axis.y() * d.x());
    if (along > 0 && along < range - kHidingNearerM && across <= kShadowHalfWidthM) return true;
    // (Or beside them: the two overlap in view, and the tracks' positions are not certain to a few
    // decimetres. One who turns back in front of the person hides them at nearly their range.)
    if ((t.x.head<2>() - tracks_[idx(followed_)].x.head<2>()).norm() <= kOverlapM) return true;
  }
  return false;
}

void PeopleTracker::sync_followed() {
  if (followed_ < 0) return;
  Track& t = tracks_[idx(followed_)];
  const OdomState o = pf_.odom_state();
  const TrackEstimate& e = pf_.estimate();
  t.x << o.x_m, o.y_m, o.vx_mps, o.vy_mps;
  t.p.setZero();
  t.p(0, 0) = o.cov_xx;
  t.p(0, 1) = t.p(1, 0) = o.cov_xy;
  t.p(1, 1) = o.cov_yy;
  t.p(2, 2) = t.p(3, 3) = std::max(1e-4, e.velocity_sigma_mps * e.velocity_sigma_mps);
  t.at_ns = now_ns_;
}

void PeopleTracker::kf_update(Track& t, const Eigen::Vector2d& z, const Eigen::Vector2d& robot,
                              double dt_back_s) {
  // The observation is of the past (its capture time): compared with the prediction moved back, and the
  // correction applied to the present state.
  Eigen::Matrix<double, 2, 4> h = Eigen::Matrix<double, 2, 4>::Zero();
  h(0, 0) = h(1, 1) = 1.0;
  h(0, 2) = h(1, 3) = -dt_back_s;
  const Eigen::Matrix2d s = h * t.p * h.transpose() + observation_noise(z, robot);
  const Eigen::Matrix<double, 4, 2> k = t.p * h.transpose() * s.inverse();
  t.x += k * (z - h * t.x);
  t.p = (Eigen::Matrix4d::Identity() - k * h) * t.p;
}

int PeopleTracker::birth(const TargetObservation& obs, const Eigen::Vector2d& at) {
  // A free slot, else the stalest unconfirmed track's; someone confirmed is never pushed out.
  int slot = -1;
  for (std::size_t i = 0; i < kMaxTracks && slot < 0; ++i) {
    if (!tracks_[i].used) slot = static_cast<int>(i);
  }
  for (std::size_t i = 0; i < kMaxTracks && slot < 0; ++i) {
    if (!tracks_[i].confirmed) slot = static_cast<int>(i);
  }
  if (slot < 0) return -1;
  Track& t = tracks_[idx(slot)];
  t = {};
  t.used = true;
  t.id = next_id_++;
  if (next_id_ == 0) next_id_ = 1;
  t.hits = 1;
  t.confirmed = config_.confirm_observations <= 1;
  t.first_ns = t.last_ns = obs.stamp_ns;
  t.at_ns = now_ns_;
  t.identity = obs.identity;
  t.born_at = at;
  t.newest = obs;
  t.x << at.x(), at.y(), 0.0, 0.0;
  t.p = Eigen::Vector4d(kInitialPositionSigmaM * kInitialPositionSigmaM,
                        kInitialPositionSigmaM * kInitialPositionSigmaM,
                        kInitialVelocitySigmaMps * kInitialVelocitySigmaMps,
                        kInitialVelocitySigmaMps * kInitialVelocitySigmaMps)
            .asDiagonal();
  return slot;
}

void PeopleTracker::update_frame(const TargetObservation* frame, std::size_t count) {
  if (count == 0 || poses_.empty()) return;
  const std::size_t rows = std::min(count, AssignmentProblem::kCapacity);
  std::array<int, kMaxTracks> column_track{};
  std::size_t cols = 0;
  for (std::size_t i = 0; i < kMaxTracks; ++i) {
    if (tracks_[i].used) column_track[cols++] = static_cast<int>(i);
  }
  problem_.reset(rows, cols);
  std::array<bool, AssignmentProblem::kCapacity> valid{};
  std::array<std::array<Eigen::Vector2d, kMaxCandidates>, AssignmentProblem::kCapacity> odom{};
  std::array<Eigen::Vector2d, AssignmentProblem::kCapacity> robot_at{};
  std::array<double, AssignmentProblem::kCapacity> dt_back{};
  std::array<double, AssignmentProblem::kCapacity> person_d2;  // each observation's distance from the person
  person_d2.fill(AssignmentProblem::kForbidden);
  int person_col = -1;
  for (std::size_t r = 0; r < rows; ++r) {
    const TargetObservation& obs = frame[r];
    valid[r] = obs.count > 0 && obs.count <= kMaxCandidates && obs.stamp_ns > 0;
    for (std::size_t c = 0; valid[r] && c < obs.count; ++c) {
      valid[r] = std::isfinite(obs.candidates[c].x_m) && std::isfinite(obs.candidates[c].y_m);
    }
    if (!valid[r]) continue;
    const RobotPose at = poses_.at(obs.stamp_ns);
    const double cs = std::cos(at.yaw_rad), sn = std::sin(at.yaw_rad);
    robot_at[r] = {at.x_m, at.y_m};
    dt_back[r] = std::max(0.0, ns_to_s(now_ns_ - obs.stamp_ns));
    for (std::size_t c = 0; c < obs.count; ++c) {
      const double bx = obs.candidates[c].x_m, by = obs.candidates[c].y_m;
      odom[r][c] = {at.x_m + cs * bx - sn * by, at.y_m + sn * bx + cs * by};
    }
    for (std::size_t col = 0; col < cols; ++col) {
      const Track& t = tracks_[idx(column_track[col])];
      const bool followed = column_track[col] == followed_;
      // Another marker id is someone else: never the person's observation, nor another wearer's.
      if (obs.identity != kNoIdentity && t.identity != kNoIdentity && obs.identity != t.identity) continue;
      if (followed && person_identity_ != kNoIdentity && obs.identity != person_identity_) continue;
      // The cost of a pair is its negative log-likelihood: the squared distance and the log of the
      // innovation's determinant. On the squared distance alone, a track whose uncertainty has grown while
      // hidden (someone behind the person) would take the person's observation from their own certain track.
      double best = AssignmentProblem::kForbidden;
      for (std::size_t c = 0; c < obs.count; ++c) {
        if (followed && stepped_across(obs, odom[r][c], robot_at[r])) continue;
        double nll = 0;
        const double d2 = cost(t, followed, odom[r][c], robot_at[r], dt_back[r], &nll);
        if (d2 < AssignmentProblem::kForbidden && nll < best) {
          best = nll;
          best_candidate_[r][col] = static_cast<std::uint8_t>(c);
          nll_[r][col] = nll;
          if (followed) person_d2[r] = d2;
        }
      }
      problem_.set(r, col, best);
      if (followed) person_col = static_cast<int>(col);
    }
  }
  // The person's track is gated in metres alone (it relocks on an observation off its prediction), but where
  // an observation of this frame fits it, one that does not is never theirs: the assignment, placing as many
  // observations as the gates allow, would otherwise give the person's own to the one beside them and the
  // other's to the person (the group's split, coded: the person's track took the other's beacon).
  if (person_col >= 0 && std::any_of(person_d2.begin(), person_d2.begin() + static_cast<std::ptrdiff_t>(rows),
                                     [](double d2) { return d2 <= kGateChi2; })) {
    for (std::size_t r = 0; r < rows; ++r) {
      if (person_d2[r] > kGateChi2) problem_.set(r, idx(person_col), AssignmentProblem::kForbidden);
    }
  }
  (void)problem_.solve();
  std::array<bool, kMaxTracks> taken{};  // the tracks given an observation in this frame
  for (std::size_t r = 0; r < rows; ++r) {
    if (valid[r] && problem_.column_of(r) >= 0) taken[idx(problem_.column_of(r))] = true;
  }
  std::array<bool, AssignmentProblem::kCapacity> born{};
  for (std::size_t r = 0; r < rows; ++r) {
    if (!valid[r]) continue;
    const TargetObservation& obs = frame[r];
    const int col = problem_.column_of(r);
    if (col < 0) {
      born[r] = !obs.apex_dark;  // nobody's: someone new, once confirmed (and seen whole)
      continue;
    }
    const int ti = column_track[idx(col)];
    Track& t = tracks_[idx(ti)];
    if (ti == followed_) {
      // Nearly as likely someone else's who has no observation of their own in this frame, and whose
      // prediction lies within kOverlapM of it: the two overlap in view (one may hide the other), and the
      // observation could be either's. The person's track coasts rather than be pulled over. (A track
      // farther off is no rival however uncertain: a wearer glimpsed for a moment 0.6 m away left the
      // person's own beacon unused while they came out from behind someone, and then took it.)
      bool ambiguous = false;
      for (std::size_t other = 0; other < cols; ++other) {
        const Track& o = tracks_[idx(column_track[other])];
        if (static_cast<int>(other) == col || !o.confirmed || taken[other]) continue;
        const Eigen::Vector2d o_at = o.x.head<2>() - o.x.tail<2>() * dt_back[r];
        const bool overlaps = (o_at - odom[r][best_candidate_[r][idx(col)]]).norm() <= kOverlapM;
        if (overlaps && problem_.cost(r, other) < AssignmentProblem::kForbidden &&
            nll_[r][other] < nll_[r][idx(col)] + kAmbiguousNll)
          ambiguous = true;
      }
      if (ambiguous || !pf_.apply_assigned(obs)) continue;
      if (coded()) t.decoder.observe(obs.stamp_ns, obs.apex_dark, code_);
      t.last_ns = std::max(t.last_ns, obs.stamp_ns);
      ++t.hits;
      if (obs.identity != kNoIdentity) t.identity = obs.identity;
      sync_followed();
      person_seen_ns_ = t.last_ns;
      person_at_ = t.x.head<2>();
      person_v_ = t.x.tail<2>();
      note_sighting(t.last_ns, person_at_);
      LastSeen& seen = last_seen_[camera_slot(obs.camera)];
      if (obs.stamp_ns >= seen.t_ns) seen = {obs.stamp_ns, odom[r][best_candidate_[r][idx(col)]]};
    } else {
      kf_update(t, odom[r][best_candidate_[r][idx(col)]], robot_at[r], dt_back[r]);
      if (coded()) t.decoder.observe(obs.stamp_ns, obs.apex_dark, code_);
      t.last_ns = std::max(t.last_ns, obs.stamp_ns);
      if (!obs.apex_dark) t.newest = obs;  // the filter of a person starts on a beacon seen whole
      if (++t.hits >= config_.confirm_observations) t.confirmed = true;
      if (obs.identity != kNoIdentity) t.identity = obs.identity;
    }
  }
  for (std::size_t r = 0; r < rows; ++r) {
    if (!born[r]) continue;
    // The person's own marker seen away from where their lost track coasts: that is where they are. The
    // coasting track ends, and the new one becomes them once confirmed (as the single-target filter started
    // anew on it).
    if (followed_ >= 0 && person_identity_ != kNoIdentity && frame[r].identity == person_identity_ &&
        pf_.estimate().state != TrackState::kTracking) {
      person_ended_ns_ = now_ns_;
      tracks_[idx(followed_)].used = false;
      followed_ = -1;
    }
    (void)birth(frame[r], odom[r][0]);
  }
  // The person's track whose beacon shows another code, or none: someone else's beacon is being followed
  // (they crossed while the person was hidden). The track ends; the person is searched for by their code.
  if (followed_ >= 0 && coded() && tracks_[idx(followed_)].decoder.code() == BeaconCode::kOther) {
    person_ended_ns_ = now_ns_;
    tracks_[idx(followed_)].used = false;
    followed_ = -1;
  }
  if (followed_ >= 0 && coded() && tracks_[idx(followed_)].decoder.code() == BeaconCode::kPerson) {
    person_onset_ns_ = tracks_[idx(followed_)].decoder.last_onset_ns();
    person_code_read_ = true;
  }
  // Seen at the same time as the person: someone else, for as long as their track lives.
  if (followed_ >= 0) {
    const Track& person = tracks_[idx(followed_)];
    for (std::size_t i = 0; i < kMaxTracks; ++i) {
      Track& t = tracks_[i];
      if (!t.used || static_cast<int>(i) == followed_ || !t.confirmed) continue;
      if (t.first_ns < person.last_ns && std::abs(t.last_ns - person.last_ns) <= kBesideNs)
        t.beside_person = true;
    }
  }
  choose_person();
  publish();
}

bool PeopleTracker::in_phase(const Track& t) const {
  // Its two newest pulses on the person's phase (one could be the person's own, assigned to a stranger
  // beside them).
  if (!coded() || person_onset_ns_ == 0) return false;
  for (std::size_t back = 0; back < 2; ++back) {
    const TimeNs onset = t.decoder.onset_ns(back);
    if (onset == 0) return false;
    const double d = std::abs(ns_to_s(onset - person_onset_ns_));
    const double k = std::round(d / code_.period_s);
    if (std::abs(d - k * code_.period_s) > code_.tolerance_s) return false;
  }
  return true;
}

void PeopleTracker::choose_person() {
  if (followed_ >= 0 && now_ns_ - tracks_[idx(followed_)].last_ns < kReappearAfterNs) return;
  const bool fresh_start =
      !person_known_ || (followed_ < 0 && ns_to_s(now_ns_ - person_ended_ns_) > config_.forget_after_s);
  // Where the person's beacon carries a code, it decides: a track showing it is the person whoever it was
  // beside (tracks of two people who cross may trade beacons), one showing another code never is; nor is
  // one whose last two pulses came on the person's phase (the beacon's clock runs on), before the code is
  // read in full. At a fresh start the nearest one whose code is not read yet may be followed; it ends if its
  // code turns out another.
  auto eligible = [&](const Track& t) {
    if (!t.used || !t.confirmed) return false;
    if (coded()) {
      const BeaconCode c = t.decoder.code();
      if (c == BeaconCode::kPerson || (c == BeaconCode::kUnknown && in_phase(t))) return true;
      return fresh_start && c == BeaconCode::kUnknown && !t.beside_person;
    }
    if (t.beside_person) return false;
    return person_identity_ == kNoIdentity || t.identity == person_identity_;
  };
  int best = -1;
  double best_d = 0;
  if (fresh_start) {
    if (followed_ >= 0) return;
    // Nobody followed yet, or the person is long gone: whoever stands nearest the robot is the person now
    // (someone seen beside the one before too).
    for (Track& t : tracks_) t.beside_person = false;
    person_code_read_ = false;
    const Eigen::Vector2d robot(robot_.x_m, robot_.y_m);
    // A nearer track still being confirmed (the person's frames dropped while a farther source's came) is
    // waited for.
    bool nearest_confirmed = false;
    for (std::size_t i = 0; i < kMaxTracks; ++i) {
      const Track& t = tracks_[i];
      const bool waiting = t.used && !t.confirmed;
      if (!waiting && !eligible(t)) continue;
      const double d = (t.x.head<2>() - robot).norm();
      if (best < 0 || d < best_d) best = static_cast<int>(i), best_d = d, nearest_confirmed = !waiting;
    }
    // (Someone showing the person's code before anyone nearer whose code is not read.)
    for (std::size_t i = 0; coded() && i < kMaxTracks; ++i) {
      const Track& t = tracks_[i];
      if (!eligible(t) || t.decoder.code() != BeaconCode::kPerson) continue;
      const double d = (t.x.head<2>() - robot).norm();
      if (tracks_[idx(best)].decoder.code() != BeaconCode::kPerson || d < best_d)
        best = static_cast<int>(i), best_d = d, nearest_confirmed = true;
    }
    if (best >= 0 && nearest_confirmed) adopt(best, false);
    return;
  }
  // The person vanished a moment ago (hidden, or their track ended): a track becomes them only on
  // evidence. Their marker id; or a track first seen after they vanished, where they would have reappeared
  // by then (their last velocity decaying, the region growing with the time hidden).
  for (std::size_t i = 0; i < kMaxTracks; ++i) {
    const Track& t = tracks_[i];
    if (static_cast<int>(i) == followed_ || !eligible(t)) continue;
    double d = 0;
    // (Their beacon's code is evidence enough.)
    const bool code_read = coded() && (t.decoder.code() == BeaconCode::kPerson || in_phase(t));
    if (!code_read && (person_identity_ == kNoIdentity || t.identity != person_identity_)) {
      if (t.first_ns < person_seen_ns_) continue;
      const double hidden_s = ns_to_s(t.first_ns - person_seen_ns_);
      if (hidden_held_) {
        // Held behind someone: where they were walking to, at their pace, as their own track is judged
        // (someone who steps out beside the one hiding them is not the person coming out).
        double sigma = 0;
        d = (t.born_at - coasted(t.first_ns, sigma)).norm();
        if (d > kHeldReachSigmas * sigma) continue;
      } else {
        const Eigen::Vector2d predicted =
            person_at_ + person_v_ * kCoastDecayS * (1.0 - std::exp(-hidden_s / kCoastDecayS));
        d = (t.born_at - predicted).norm();
        if (d > config_.gate_m + std::min(kMaxReappearM, kReappearMps * hidden_s)) continue;
      }
    }
    if (best < 0 || d < best_d) best = static_cast<int>(i), best_d = d;
  }
  if (best >= 0) adopt(best, true);
}

void PeopleTracker::adopt(int i, bool keep_person_id) {
  Track& t = tracks_[idx(i)];
  if (keep_person_id && person_known_) {
    // The person, reappeared: the hidden track (if it still coasts) gives way, and the new one is theirs.
    if (followed_ >= 0 && followed_ != i) tracks_[idx(followed_)].used = false;
    t.id = person_id_;
  } else if (person_known_ && t.id != person_id_) {
    ++identity_switches_;
  }
  followed_ = i;
  person_known_ = true;
  person_id_ = t.id;
  t.beside_person = false;
  // The filter starts at the track's newest observation, standing, as the single-target filter started on
  // a confirmed target (a velocity from a few frames is mostly noise).
  pf_.start_at(t.newest);
  last_seen_ = {};
  sightings_count_ = sightings_next_ = 0;
  hidden_held_ = false;
  person_seen_ns_ = t.last_ns;
  person_at_ = t.x.head<2>();
  person_v_ = t.x.tail<2>();
  sync_followed();
}

void PeopleTracker::update_lidar(TimeNs stamp_ns, double range_m) {
  if (followed_ < 0 || !std::isfinite(range_m) || range_m <= 0) return;
  // Held behind someone: the beam meets whoever hides them, and would hold the person's track on that body
  // (stopping it where the other turns back).
  if (hidden_held_) return;
  // The return is someone else's when another person stands in the beam nearer that range than the person
  // (passing between them and the robot): it neither holds nor pulls the person's track.
  const TrackEstimate& person = pf_.estimate();
  const double cs = std::cos(robot_.yaw_rad), sn = std::sin(robot_.yaw_rad);
  for (std::size_t i = 0; i < kMaxTracks; ++i) {
    const Track& t = tracks_[i];
    if (!t.used || !t.confirmed || static_cast<int>(i) == followed_) continue;
    const double dx = t.x(0) - robot_.x_m, dy = t.x(1) - robot_.y_m;
    const double bx = cs * dx + sn * dy, by = -sn * dx + cs * dy;
    const double off_m = std::abs(bx - range_m);
    if (bx > 0 && std::abs(by) <= kLidarBeamHalfWidthM && off_m <= kLidarMatchM &&
        off_m < std::abs(person.range_m - range_m))
      return;
  }
  pf_.update_lidar(stamp_ns, range_m);
  sync_followed();
  publish();
}

bool PeopleTracker::reading_code() const {
  // Until the person's code is read on someone: the one followed (the nearest, at a fresh start) or any
  // other wearer in view whose code is not read yet (seen beside the one followed or not: where the code
  // decides, that is no evidence).
  if (!coded() || person_code_read_) return false;
  for (std::size_t i = 0; i < kMaxTracks; ++i) {
    const Track& t = tracks_[i];
    const bool candidate = static_cast<int>(i) == followed_ || t.confirmed;
    if (t.used && candidate && t.decoder.code() == BeaconCode::kUnknown &&
        now_ns_ - t.last_ns <= kReadingSeenNs)
      return true;
  }
  return false;
}

TrackEstimate PeopleTracker::estimate() const {
  TrackEstimate e = pf_.estimate();
  e.reading_code = reading_code();
  e.track_id = followed_id();
  if (followed_ < 0 && e.state == TrackState::kTracking) e.state = TrackState::kLost;
  if (followed_ < 0) e.confidence = 0;
  return e;
}

void PeopleTracker::publish() {
  published_.count = 0;
  published_.others = 0;
  const double cs = std::cos(robot_.yaw_rad), sn = std::sin(robot_.yaw_rad);
  for (std::size_t i = 0; i < kMaxTracks; ++i) {
    const Track& t = tracks_[i];
    const bool followed = static_cast<int>(i) == followed_;
    if (t.used && !followed) ++published_.others;
    if (!t.used || (!t.confirmed && !followed)) continue;
    PersonTrack& p = published_.tracks[published_.count++];
    const double dx = t.x(0) - robot_.x_m, dy = t.x(1) - robot_.y_m;
    p.id = t.id;
    p.x_m = static_cast<float>(cs * dx + sn * dy);
    p.y_m = static_cast<float>(-sn * dx + cs * dy);
    p.vx_mps = static_cast<float>(cs * t.x(2) + sn * t.x(3));
    p.vy_mps = static_cast<float>(-sn * t.x(2) + cs * t.x(3));
    p.sigma_m = static_cast<float>(std::sqrt(std::max(0.0, std::max(t.p(0, 0), t.p(1, 1)))));
    p.identity = t.identity;
    p.code = t.decoder.code();
    p.followed = followed;
  }
}

}  // namespace followd::tracking
