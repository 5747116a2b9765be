// SPDX-License-Identifier: Apache-2.0
// The paper's particle filter for the person: position and velocity in the robot's odometry frame, moved by
// the target's velocity (x ← x + v·dt + noise); observations from any camera are taken into the same frame
// with the robot's pose at their capture time, so the robot's own motion (the paper's u(t)) and late frames
// are both accounted for. Candidate poses (the beacon's mirror ambiguity) are weighed by the track's prior.
// Thread-bound; no allocation after construction.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "core/config.hpp"
#include "core/observation.hpp"
#include "core/time.hpp"

namespace followd::tracking {

/// A robot pose in its odometry frame (relative: where the base started), x forward, yaw positive left.
struct RobotPose {
  double x_m = 0, y_m = 0, yaw_rad = 0;
};

/// The robot's recent poses, to look up where it was when a frame was taken.
class PoseHistory {
 public:
  void push(TimeNs stamp_ns, const RobotPose& pose);
  /// The pose at `stamp_ns`, interpolated; clamped to the oldest/newest known pose.
  RobotPose at(TimeNs stamp_ns) const;
  bool empty() const { return size_ == 0; }
  void clear() { size_ = 0; }

 private:
  static constexpr std::size_t kCapacity = 512;  // 10 s at 50 Hz
  struct Entry {
    TimeNs stamp_ns;
    RobotPose pose;
  };
  std::array<Entry, kCapacity> entries_{};
  std::size_t head_ = 0, size_ = 0;  // head_ = index of the newest
};

enum class TrackState : std::uint8_t { kNone, kTentative, kTracking, kLost };
const char* track_state_name(TrackState s);

struct TrackEstimate {
  TrackState state = TrackState::kNone;
  bool valid() const { return state == TrackState::kTracking; }
  TimeNs stamp_ns = 0;        // the time the estimate is for
  TimeNs last_update_ns = 0;  // capture time of the newest observation that supported the track
  // The newest support of any kind: a camera observation, or the forward lidar seeing the person at the
  // predicted range within tracker.lidar_hold_s of the last camera observation.
  TimeNs supported_ns = 0;
  double x_m = 0, y_m = 0;  // in the base frame at stamp_ns
  double range_m = 0, bearing_rad = 0;
  double vx_mps = 0, vy_mps = 0;  // target velocity over ground, expressed in the base frame
  double position_sigma_m = 0;    // sqrt of the largest eigenvalue of the position covariance
  double velocity_sigma_mps = 0;  // RMS spread of the particles' velocities about the mean
  double cov_xx = 0, cov_xy = 0, cov_yy = 0;
  double confidence = 0;  // 0..1
  CameraId last_camera = CameraId::kFront;
  std::uint64_t updates = 0, rejected = 0, replaced = 0;
  std::uint32_t track_id = 0;  // the followed person's track (PeopleTracker); 0: none
  // The person's beacon carries a code not read yet on anyone in view (PeopleTracker): the track followed,
  // if any, may be someone else's, and the robot holds still until it is read rather than drive or search.
  bool reading_code = false;
};

/// The filter's state in the odometry frame: the mean and the position covariance.
struct OdomState {
  double x_m = 0, y_m = 0, vx_mps = 0, vy_mps = 0;
  double cov_xx = 0, cov_xy = 0, cov_yy = 0;
};

class TargetTracker {
 public:
  explicit TargetTracker(const TrackerConfig& config);
  /// Applies reloaded tunables (noise, gates, timeouts); the particle count stays.
  void set_config(const TrackerConfig& config);

  /// Advances the filter to `now_ns` with the robot's current odometry pose.
  void predict(TimeNs now_ns, const RobotPose& robot);
  /// Applies a detector's observation at its capture time.
  void update(const TargetObservation& observation);
  /// Applies the observations of one camera frame (two beacons, or a beacon and a lamp, in view): they are
  /// alternatives, so only one of them is applied, the one the track's state favours (nearest the track, or
  /// nearest the robot while there is none to speak of). Applying each in turn would pull the track between
  /// two people walking side by side.
  void update_frame(const TargetObservation* frame, std::size_t count);
  /// Applies an observation that the association has already given to this person (PeopleTracker): no
  /// acquisition and no challenger, only the candidate the track's prior favours. A filter that is not
  /// tracking starts at that candidate, moving at (vx, vy) in the odometry frame. Returns whether it applied.
  bool apply_assigned(const TargetObservation& observation, double vx_mps = 0, double vy_mps = 0);
  /// Starts tracking on an observation the association made the person's (PeopleTracker): as a confirmed
  /// target starts, at its first candidate, standing.
  void start_at(const TargetObservation& observation);
  /// The mean and covariance in the odometry frame (valid while tracking or lost).
  OdomState odom_state() const;
  /// Applies the forward lidar's range when the track lies in its beam.
  void update_lidar(TimeNs stamp_ns, double range_m);
  /// Someone else the association tracks stands between the robot and where the person is predicted
  /// (PeopleTracker): the person's going unseen is explained, and the track holds on its prediction as the
  /// lidar holds it, for up to tracker.lidar_hold_s after the last camera observation.
  void hold_hidden(TimeNs now_ns);
  /// Moves the particles' mean velocity (odometry frame) to (vx, vy), their spread about it kept: the pace
  /// the person walked over the last second, for a prediction that coasts while they are hidden.
  void set_mean_velocity(double vx_mps, double vy_mps);
  /// The estimate in the base frame at the last predict time.
  const TrackEstimate& estimate() const { return estimate_; }
  void reset();

 private:
  struct Particle {
    float x, y, vx, vy;
  };
  struct Point {
    double x, y;
  };
  void initialise(const Point& at_odom, double spread_m, double vx_mps = 0, double vy_mps = 0);
  enum class Weighed : std::uint8_t { kApplied, kInconsistent, kDegenerate };
  Weighed weigh(const Point& candidate, const TargetObservation& obs, double dt_back_s, double max_sigmas);
  void normalise_and_resample();
  void refresh_estimate();
  Point mean_position() const;
  Point to_odom(const TargetCandidate& c, const RobotPose& robot) const;

  TrackerConfig config_;
  std::mt19937 rng_;
  std::normal_distribution<float> normal_{0.0f, 1.0f};
  std::vector<Particle> particles_, scratch_;
  std::vector<double> weights_;
  std::vector<double> errors_;  // weigh()'s squared normalised errors, one per particle
  PoseHistory poses_;
  RobotPose robot_;
  TimeNs now_ns_ = 0;
  TrackState state_ = TrackState::kNone;
  TimeNs last_update_ns_ = 0;
  int tentative_hits_ = 0;
  Point tentative_{0, 0};
  TimeNs tentative_ns_ = 0;
  TimeNs lidar_support_ns_ = 0;  // the newest observation that supported the tentative track
  TimeNs hidden_hold_ns_ = 0;    // the newest tick the person was hidden behind someone tracked
  // Since when the forward lidar has seen past the track while it lies in the beam (0: it has not): with no
  // camera observation either, the person has gone from where the track says.
  TimeNs lidar_refuted_ns_ = 0;
  // An observation stream away from the track: it replaces the track only once confirmed while the track
  // itself goes unsupported, so a reflection or a second marker never captures it.
  Point challenger_{0, 0};
  int challenger_hits_ = 0;
  TimeNs challenger_first_ns_ = 0;
  TrackEstimate estimate_;
};

}  // namespace followd::tracking
