// SPDX-License-Identifier: Apache-2.0
// The person's recent path in the odometry frame, as the tracker saw them walk it, and the way along it for a
// robot whose straight line to the person is blocked (a pillar, a door frame) or who lost them round a
// corner: driving where the person walked passes where they passed. Pure logic; thread-bound; no allocation.
#pragma once

#include <array>
#include <cstddef>

namespace followd::control {

struct TrailPoint {
  double x_m = 0, y_m = 0;
};

class Trail {
 public:
  static constexpr std::size_t kCapacity = 256;
  static constexpr double kSpacingM = 0.15;  // a point every this far the person walked
  static constexpr double kReachedM = 0.3;   // the robot has reached a point this near

  void clear() { count_ = 0; }
  bool empty() const { return count_ == 0; }
  std::size_t size() const { return count_; }
  /// The person seen at (x, y): a new point once they are kSpacingM from the newest (the oldest goes when
  /// full).
  void add(double x_m, double y_m);
  /// Drops the points the robot at (x, y) has passed: those before the nearest of the next few, and those
  /// within kReachedM. Returns how many of them it reached (came within kReachedM of).
  std::size_t advance(double x_m, double y_m);
  /// The next point to drive to, and the newest (where the person was last seen). Not empty.
  TrailPoint next() const { return at(0); }
  TrailPoint newest() const { return at(count_ - 1); }
  TrailPoint at(std::size_t i) const { return points_[(head_ + i) % kCapacity]; }
  /// The way from (x, y) to the next point and on along the trail to the newest.
  double length_from(double x_m, double y_m) const;
  /// The first point at least `ahead_m` along the trail from (x, y) (the newest if the trail is shorter):
  /// where to steer, so that the robot does not weave from point to point. Not empty.
  TrailPoint ahead(double x_m, double y_m, double ahead_m) const;
  /// How far the trail ahead bends: the largest distance of a point from the chord between the next point
  /// and (x, y), where the person is. A robot beside a straight trail (having cut the corner the person
  /// turned) has nothing ahead of it to walk round, however far it is from the trail's next point.
  double bend_to(double x_m, double y_m) const;

 private:
  void pop();
  std::array<TrailPoint, kCapacity> points_{};
  std::size_t head_ = 0, count_ = 0;
};

/// Where the forward lidar met something besides the person lately (odometry frame): whether the robot is in
/// the open or among walls and bodies. Pure logic; thread-bound; no allocation.
class ObstacleMemory {
 public:
  static constexpr std::size_t kCapacity = 64;
  static constexpr double kSpacingM = 0.1;
  void clear() { count_ = 0; }
  /// Something at (x, y) at `now_s` (seconds on any steady clock).
  void add(double x_m, double y_m, double now_s);
  /// Whether something was seen within `radius_m` of (x, y) in the last `max_age_s`.
  bool any_within(double x_m, double y_m, double radius_m, double now_s, double max_age_s) const;

 private:
  struct Seen {
    double x_m, y_m, t_s;
  };
  std::array<Seen, kCapacity> seen_{};
  std::size_t next_ = 0, count_ = 0;
};

}  // namespace followd::control
