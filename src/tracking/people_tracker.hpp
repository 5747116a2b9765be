// SPDX-License-Identifier: Apache-2.0
// A track for every person in view, and the followed identity kept through crossings. Each source the
// detectors accept (a beacon with its mirror alternatives, a marker, a lamp that passes) becomes a track with
// its own id, position, velocity and covariance in the odometry frame (a constant-velocity Kalman filter);
// each frame's observations are assigned to the tracks together (global nearest neighbour, the Hungarian
// method on each pair's negative log-likelihood, gated on the predicted position with the track's covariance
// and the observation's range-dependent noise, and no farther than someone could have walked since their
// track's last observation). The followed person's track is the paper's particle filter
// (TargetTracker), fed only what the assignment gives it. Hidden behind someone tracked (or beside them), it
// holds on its prediction, coasting at the pace they walked, and comes out on its own track where they were
// walking to (within two of that prediction's sigmas), not on a track beside them. An observation a step
// across the line of sight from the person's last one in the same camera a moment before is someone else's
// (a camera places a beacon or marker within millimetres across it). It is kept while hidden for
// tracker.hidden_hold_s and never handed to another track for going unseen; once it has ended, a track
// becomes the person only on evidence: the person's marker id, or a track that appeared where the person was
// predicted to reappear after they vanished. Someone seen at the same time as the person is never them. Where
// the person's IR beacon carries a blink code, a track is the person only while its beacon shows their code.
// Thread-bound; no allocation after construction.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "core/config.hpp"
#include "core/observation.hpp"
#include "core/time.hpp"
#include "tracking/assignment.hpp"
#include "tracking/blink_decoder.hpp"
#include "tracking/particle_filter.hpp"

namespace followd::tracking {

constexpr std::size_t kMaxTracks = 16;  // as many as the assignment takes
static_assert(kMaxTracks <= AssignmentProblem::kCapacity);

/// One person's track as published (telemetry, pictures); trivially copyable.
struct PersonTrack {
  std::uint32_t id = 0;
  float x_m = 0, y_m = 0;        // in the base frame at the estimate's time
  float vx_mps = 0, vy_mps = 0;  // over ground, in the base frame
  float sigma_m = 0;
  std::int32_t identity = kNoIdentity;
  BeaconCode code = BeaconCode::kUnknown;  // its beacon's code, where the person's beacon carries one
  bool followed = false;
};

struct TrackList {
  std::array<PersonTrack, kMaxTracks> tracks{};
  std::uint8_t count = 0;
  std::uint8_t others = 0;  // tracks besides the followed person's, confirmed or not
};

class PeopleTracker {
 public:
  /// `person_identity`: the identity the followed person's observations carry (the ArUco marker id), or
  /// kNoIdentity when the detector cannot tell wearers apart.
  PeopleTracker(const TrackerConfig& config, std::int32_t person_identity);
  void set_config(const TrackerConfig& config);
  /// A reloaded marker id: the person's observations carry this identity from now on.
  void set_person_identity(std::int32_t identity) { person_identity_ = identity; }
  /// The person's beacon code (beacon.blink_period_s > 0): a track becomes the person only once its beacon
  /// shows their code, and the person's track that shows another (or none) is someone else's and ends.
  void set_person_code(const BlinkParams& code) { code_ = code; }
  void predict(TimeNs now_ns, const RobotPose& robot);
  /// The observations of one camera frame: each is someone (or something) else, assigned together.
  void update_frame(const TargetObservation* frame, std::size_t count);
  /// The forward lidar, for the followed person only where its range is theirs, not a nearer body's.
  void update_lidar(TimeNs stamp_ns, double range_m);
  /// The followed person's estimate (the particle filter's), with its track id; 0 when nobody is followed.
  TrackEstimate estimate() const;
  /// The confirmed tracks, the followed one marked.
  const TrackList& tracks() const { return published_; }
  /// Times the followed track id changed from one person to another.
  std::uint64_t identity_switches() const { return identity_switches_; }
  std::uint32_t followed_id() const { return followed_ >= 0 ? tracks_[idx(followed_)].id : 0; }
  void reset();

 private:
  struct Track {
    bool used = false, confirmed = false;
    std::uint32_t id = 0;
    int hits = 0;
    TimeNs first_ns = 0, last_ns = 0;  // first and newest observation's capture time
    TimeNs at_ns = 0;                  // the time of x
    std::int32_t identity = kNoIdentity;
    // Observed while the followed person was observed too: someone else, whatever comes later.
    bool beside_person = false;
    Eigen::Vector2d born_at{0, 0};  // where it was first seen (odometry frame)
    TargetObservation newest;       // its newest observation, for the person's filter when it becomes them
    BlinkDecoder decoder;           // its beacon's code
    Eigen::Vector4d x = Eigen::Vector4d::Zero();  // x, y, vx, vy in the odometry frame
    Eigen::Matrix4d p = Eigen::Matrix4d::Identity();
  };
  static std::size_t idx(int i) { return static_cast<std::size_t>(i); }
  // The squared Mahalanobis distance of candidate `c` from the track's prediction at its capture time, or
  // AssignmentProblem::kForbidden outside the gate.
  double cost(const Track& t, bool followed, const Eigen::Vector2d& c, const Eigen::Vector2d& robot,
              double dt_back_s, double* nll = nullptr) const;
  void sync_followed();
  // Whether someone seen lately stands between the robot and the person's prediction (and so may hide them).
  bool someone_hides_person() const;
  // Whether an observation at `at` (odometry frame) lies too far across the line of sight from the person's
  // last one in the same camera a moment before to be theirs.
  bool stepped_across(const TargetObservation& obs, const Eigen::Vector2d& at,
                      const Eigen::Vector2d& robot) const;
  void kf_update(Track& t, const Eigen::Vector2d& z, const Eigen::Vector2d& robot, double dt_back_s);
  int birth(const TargetObservation& obs, const Eigen::Vector2d& at);
  void adopt(int i, bool keep_person_id);
  void choose_person();
  void publish();
  Eigen::Matrix2d observation_noise(const Eigen::Vector2d& z, const Eigen::Vector2d& robot) const;

  TrackerConfig config_;
  std::int32_t person_identity_;
  BlinkParams code_;
  bool coded() const { return code_.period_s > 0; }
  TargetTracker pf_;
  PoseHistory poses_;
  RobotPose robot_;
  TimeNs now_ns_ = 0;
  std::array<Track, kMaxTracks> tracks_{};
  std::uint32_t next_id_ = 1;
  int followed_ = -1;
  // The person whose track ended: where and when last seen, how fast, so that a new track near where they
  // would reappear can be them.
  bool person_known_ = false;
  std::uint32_t person_id_ = 0;
  TimeNs person_seen_ns_ = 0, person_ended_ns_ = 0;
  Eigen::Vector2d person_at_{0, 0}, person_v_{0, 0};
  std::uint64_t identity_switches_ = 0;
  // The person's code read on their track since the person became known (a fresh start forgets it).
  bool person_code_read_ = false;
  bool reading_code() const;
  // The person's track's positions at their newest sightings (odometry frame): the pace they walked over the
  // last second, which the hidden person's prediction coasts at (the filter's own velocity is a few frames').
  struct Sighting {
    TimeNs t_ns = 0;
    Eigen::Vector2d at{0, 0};
  };
  static constexpr std::size_t kSightings = 64;
  std::array<Sighting, kSightings> sightings_{};
  std::size_t sightings_count_ = 0, sightings_next_ = 0;
  // The person's newest observation in each camera (front, rear): its capture time and where (odometry).
  struct LastSeen {
    TimeNs t_ns = 0;
    Eigen::Vector2d at{0, 0};
  };
  std::array<LastSeen, 2> last_seen_{};
  static std::size_t camera_slot(CameraId c) { return c == CameraId::kRear ? 1 : 0; }
  bool hidden_held_ = false;  // the person's track held behind someone, since the tick it began
  // Where the held person is walking to: from their last sighting, at the pace they walked.
  Eigen::Vector2d coast_at_{0, 0}, coast_v_{0, 0};
  TimeNs coast_seen_ns_ = 0;
  // The held person's prediction at `t_ns`, and its sigma.
  Eigen::Vector2d coasted(TimeNs t_ns, double& sigma_m) const;
  void note_sighting(TimeNs t_ns, const Eigen::Vector2d& at);
  bool walked_velocity(Eigen::Vector2d& v) const;
  // The newest pulse of the person's coded beacon: its phase, for a new track's first pulse to match.
  TimeNs person_onset_ns_ = 0;
  bool in_phase(const Track& t) const;
  AssignmentProblem problem_;
  std::array<std::array<std::uint8_t, kMaxTracks>, AssignmentProblem::kCapacity> best_candidate_{};
  // Each pair's negative log-likelihood (the squared distance and the log of the innovation's determinant).
  std::array<std::array<double, kMaxTracks>, AssignmentProblem::kCapacity> nll_{};
  TrackList published_;
};

}  // namespace followd::tracking
