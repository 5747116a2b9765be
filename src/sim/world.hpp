// SPDX-License-Identifier: Apache-2.0
// The simulated world's bodies: every person as a torso-sized cylinder walking their own path (the target
// first), and the scenario's walls and pillars, with the questions the simulated sensors ask of them: what a
// ray meets first (the lidar, a camera pixel), whether a line of sight is blocked (an LED, a marker, a
// lamp), and what the robot's round body touches (the bumpers). Positions are in the world frame (the robot
// starts at the origin facing +x), heights above the floor. Immutable after construction: thread-safe.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <mutex>
#include <vector>

#include "core/config.hpp"
#include "drivers/kobuki/odometry.hpp"
#include "sim/beacon_code.hpp"
#include "sim/scenario.hpp"

namespace followd::sim {

constexpr double kChestHeightM = 1.1;     // where a person wears the beacon or the marker
constexpr double kTorsoRadiusM = 0.2;     // a person's body, seen from above
constexpr double kPersonHeightM = 1.8;    // ...and how tall it stands
constexpr double kChestGapM = 0.0;        // the beacon or marker stands this far in front of the chest
constexpr double kWallHeightM = 2.5;      // walls and pillars reach this high
constexpr double kRobotRadiusM = 0.176;   // the Kobuki's round body
constexpr double kLidarHeightM = 0.3;     // the forward lidar's beam over the floor
constexpr double kLidarOpenRangeM = 8.0;  // what the lidar reads when its beam meets nothing nearer

constexpr double kRobotHeightM = 0.5;  // ...and how tall it stands, with its camera mast

/// A point of the plane into the frame of a pose (`frame`: a robot's pose, for its base frame), and a pose
/// out of that frame into the one `frame` is given in.
Eigen::Vector2d to_base(const Eigen::Vector2d& p, const kobuki::Pose2d& frame);
kobuki::Pose2d from_base(const kobuki::Pose2d& pose, const kobuki::Pose2d& frame);

/// What a ray met: the distance along it, and what (kNothing, kWall, kRobot: another robot of a fleet, or a
/// person's index: 0 the target).
struct Hit {
  static constexpr int kRobot = -3, kNothing = -2, kWall = -1;
  double distance_m = std::numeric_limits<double>::infinity();
  int what = kNothing;
};

/// The robots of a fleet as bodies to each other: each one's true pose in the fleet's frame (the scenario's),
/// set as the fleet steps. Thread-safe.
class FleetBodies {
 public:
  explicit FleetBodies(std::size_t robots) : poses_(robots), placed_(robots, false) {}
  void set(std::size_t robot, const kobuki::Pose2d& pose_in_fleet) {
    const std::lock_guard<std::mutex> lock(mutex_);
    poses_.at(robot) = pose_in_fleet;
    placed_.at(robot) = true;
  }
  /// Every robot's position but `self`'s (those placed yet), in the fleet's frame.
  std::vector<Eigen::Vector2d> others(std::size_t self) const {
    const std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Eigen::Vector2d> out;
    for (std::size_t i = 0; i < poses_.size(); ++i) {
      if (i != self && placed_[i]) out.emplace_back(poses_[i].x_m, poses_[i].y_m);
    }
    return out;
  }
  std::size_t size() const { return poses_.size(); }

 private:
  mutable std::mutex mutex_;
  std::vector<kobuki::Pose2d> poses_;
  std::vector<bool> placed_;
};

class World {
 public:
  struct Segment {
    Eigen::Vector2d a, b;
  };
  struct Circle {
    Eigen::Vector2d c;
    double r;
    int what;
  };

  explicit World(const Scenario& scenario);

  // The target, as the rest of the simulation has always asked for it.
  Trajectory::Sample at(double t_s) const { return people_[0].at(t_s); }
  double speed_at(double t_s) const { return people_[0].speed_at(t_s); }
  bool visible(double t_s) const { return people_[0].visible(t_s); }  // no occlusion interval, not gone
  bool gone(double t_s) const { return people_[0].gone(t_s); }
  const Scenario& scenario() const { return scenario_; }

  /// Everyone: 0 is the target, 1.. the scenario's people in order.
  std::size_t people() const { return people_.size(); }
  /// Whether person `i` is in the world at `t_s` (the target leaves when gone).
  bool present(std::size_t i, double t_s) const { return i != 0 || !gone(t_s); }
  /// Where person `i` wears the beacon or marker (the point the report measures to), in the plane.
  Eigen::Vector2d chest(std::size_t i, double t_s) const;
  /// What person `i` wears: ir, aruco, both or none; and whether it is what `detector` looks for.
  const std::string& wears(std::size_t i) const;
  bool wears(std::size_t i, Detector detector) const {
    const std::string& w = wears(i);
    return w == "both" || w == detector_name(detector);
  }
  const std::string& name(std::size_t i) const;
  /// Person `i`'s IR beacon code: the target wears the beacon the robot is configured for (a fleet's view:
  /// their own), everyone else their scenario's (each on a phase of their own).
  BlinkCode beacon_code(std::size_t i, const BeaconConfig& robot_beacon) const;
  /// Person `i`'s ArUco marker id: the target's is the robot's (a fleet's view: their own), anyone else's
  /// their scenario's, else the robot's + i (modulo the dictionary's `ids`, when > 0).
  std::int64_t marker_id(std::size_t i, std::int64_t robot_marker_id, std::int64_t ids = 0) const;

  /// A fleet's view: the other robots are bodies in this world (`self` is this view's robot). Before the
  /// world is used; `bodies` outlives it.
  void join_fleet(const FleetBodies* bodies, std::size_t self) {
    fleet_ = bodies;
    self_ = self;
  }
  /// The other robots' positions in this world's frame (none outside a fleet).
  std::vector<Eigen::Vector2d> other_robots() const;
  /// A pose of this world's frame in the fleet's, and a point of the fleet's in this world's (the same frame
  /// outside a fleet).
  kobuki::Pose2d to_fleet(const kobuki::Pose2d& pose) const { return from_base(pose, frame()); }
  Eigen::Vector2d from_fleet(const Eigen::Vector2d& p) const { return to_base(p, frame()); }
  /// The centre of person `i`'s body: everyone faces the robot (at `robot_xy`), their beacon or marker on
  /// the chest toward it, the torso behind.
  Eigen::Vector2d body_centre(std::size_t i, double t_s, const Eigen::Vector2d& robot_xy) const;
  /// The walls' and polygon pillars' edges, and the round pillars.
  const std::vector<Segment>& segments() const { return segments_; }
  const std::vector<Circle>& round_pillars() const { return circles_; }
  /// Whether anything besides the target's own body is in the world (walls, pillars, other people).
  bool has_obstacles() const { return !segments_.empty() || !circles_.empty() || people_.size() > 1; }

  /// The first body or wall a ray from `origin` along unit `dir` meets, within `max_m` (3D: a ray may pass
  /// over a body or a wall, or under nothing). `skip`: a person's index whose body the ray ignores.
  Hit cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_s,
           const Eigen::Vector2d& robot_xy, double max_m, int skip = Hit::kNothing) const;
  /// Whether a body or a wall stands on the line from `from` to `to` (ignoring person `skip`).
  bool blocked(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double t_s,
               const Eigen::Vector2d& robot_xy, int skip = Hit::kNothing) const;

  /// The gap between the robot's round body at `robot` and the nearest body or wall (negative: overlapping),
  /// and the direction toward it (world frame, radians).
  struct Clearance {
    double gap_m = std::numeric_limits<double>::infinity();
    double direction_rad = 0;
    int what = Hit::kNothing;
  };
  Clearance clearance(const kobuki::Pose2d& robot, double t_s) const;

  /// The world at one moment, its bodies placed once, for many rays (a rendered frame's).
  class Frame {
   public:
    Hit cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_m,
             int skip = Hit::kNothing) const;
    bool blocked(const Eigen::Vector3d& from, const Eigen::Vector3d& to, int skip = Hit::kNothing) const;

    /// The people's bodies (what: their index) and the walls' and pillars' outlines, for drawing.
    const std::vector<Circle>& bodies() const { return bodies_; }
    /// The other robots of a fleet (what: Hit::kRobot), kRobotHeightM tall.
    const std::vector<Circle>& robots() const { return robots_; }
    const std::vector<Segment>& segments() const { return world_->segments_; }
    const std::vector<Circle>& round_pillars() const { return world_->circles_; }

   private:
    friend class World;
    const World* world_ = nullptr;
    std::vector<Circle> bodies_;
    std::vector<Segment> fronts_;  // each body's chest, flat toward the robot
    std::vector<Circle> robots_;
  };
  Frame frame(double t_s, const Eigen::Vector2d& robot_xy) const;

 private:
  Scenario scenario_;
  std::vector<Trajectory> people_;
  std::vector<Segment> segments_;  // walls' and polygon pillars' edges
  std::vector<Circle> circles_;    // round pillars
  const FleetBodies* fleet_ = nullptr;
  std::size_t self_ = 0;
  kobuki::Pose2d frame() const { return {scenario_.frame_x_m, scenario_.frame_y_m, scenario_.frame_yaw_rad}; }
};

/// What the forward lidar's narrow beam (three rays 4 mrad apart) meets first at world time `t_s` with the
/// robot at `robot`: the nearest body or wall, else kLidarOpenRangeM.
double forward_lidar_range_m(const World& world, double t_s, const kobuki::Pose2d& robot);

}  // namespace followd::sim
