// SPDX-License-Identifier: Apache-2.0
// The world's bodies and the rays through them.
#include "sim/world.hpp"

#include <algorithm>
#include <cmath>

namespace followd::sim {
namespace {

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Where the plane ray o + s·d (d not necessarily unit) crosses segment ab: s ≥ 0, or -1.
double ray_segment(const Eigen::Vector2d& o, const Eigen::Vector2d& d, const Eigen::Vector2d& a,
                   const Eigen::Vector2d& b) {
  const Eigen::Vector2d e = b - a;
  const double den = cross2(d, e);
  if (std::abs(den) < 1e-12) return -1;
  const Eigen::Vector2d ao = a - o;
  const double s = cross2(ao, e) / den;
  const double u = cross2(ao, d) / den;
  return s >= 0 && u >= 0 && u <= 1 ? s : -1;
}

// Where the plane ray o + s·d first enters circle (c, r): s ≥ 0 (0 when it starts inside), or -1.
double ray_circle(const Eigen::Vector2d& o, const Eigen::Vector2d& d, const Eigen::Vector2d& c, double r) {
  const Eigen::Vector2d f = o - c;
  const double a = d.squaredNorm();
  if (a < 1e-24) return f.squaredNorm() <= r * r ? 0 : -1;
  const double b = f.dot(d), cc = f.squaredNorm() - r * r;
  if (cc <= 0) return 0;
  const double disc = b * b - a * cc;
  if (disc < 0) return -1;
  const double s = (-b - std::sqrt(disc)) / a;
  return s >= 0 ? s : -1;
}

// The point of segment ab nearest to p.
Eigen::Vector2d nearest_on(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d e = b - a;
  const double l2 = e.squaredNorm();
  const double u = l2 > 0 ? std::clamp((p - a).dot(e) / l2, 0.0, 1.0) : 0.0;
  return a + u * e;
}

Eigen::Vector2d point(const std::pair<double, double>& p) {
  return {p.first, p.second};
}

}  // namespace

Eigen::Vector2d to_base(const Eigen::Vector2d& p, const kobuki::Pose2d& frame) {
  const double c = std::cos(frame.yaw_rad), s = std::sin(frame.yaw_rad);
  const double dx = p.x() - frame.x_m, dy = p.y() - frame.y_m;
  return {c * dx + s * dy, -s * dx + c * dy};
}

kobuki::Pose2d from_base(const kobuki::Pose2d& pose, const kobuki::Pose2d& frame) {
  const double c = std::cos(frame.yaw_rad), s = std::sin(frame.yaw_rad);
  return {frame.x_m + c * pose.x_m - s * pose.y_m, frame.y_m + s * pose.x_m + c * pose.y_m,
          pose.yaw_rad + frame.yaw_rad};
}

World::World(const Scenario& scenario) : scenario_(scenario) {
  people_.emplace_back(scenario);
  for (const Person& p : scenario.people) people_.emplace_back(p, scenario.duration_s);
  for (const Wall& w : scenario.walls) {
    for (std::size_t i = 1; i < w.points.size(); ++i)
      segments_.push_back({point(w.points[i - 1]), point(w.points[i])});
  }
  for (const Pillar& p : scenario.pillars) {
    if (p.radius_m > 0) {
      circles_.push_back({point(p.points.front()), p.radius_m, Hit::kWall});
      continue;
    }
    for (std::size_t i = 0; i < p.points.size(); ++i)
      segments_.push_back({point(p.points[i]), point(p.points[(i + 1) % p.points.size()])});
  }
}

Eigen::Vector2d World::chest(std::size_t i, double t_s) const {
  const Trajectory::Sample s = people_[i].at(t_s);
  return {s.x_m, s.y_m};
}

const std::string& World::wears(std::size_t i) const {
  return i == 0 ? scenario_.target : scenario_.people[i - 1].wears;
}

BlinkCode World::beacon_code(std::size_t i, const BeaconConfig& robot_beacon) const {
  BlinkCode c;
  c.dark_s = robot_beacon.blink_dark_s;
  const bool own = i == 0 && scenario_.target_blink_period_s >= 0;
  c.period_s = own      ? scenario_.target_blink_period_s
               : i == 0 ? robot_beacon.blink_period_s
                        : scenario_.people[i - 1].blink_period_s;
  const int phase = i == 0 ? scenario_.target_phase_index : scenario_.people[i - 1].phase_index;
  c.phase_s = c.period_s *
              std::fmod(0.37 * static_cast<double>(phase >= 0 ? static_cast<std::size_t>(phase) : i), 1.0);
  return c;
}

std::int64_t World::marker_id(std::size_t i, std::int64_t robot_marker_id, std::int64_t ids) const {
  const std::int64_t own = i == 0 ? scenario_.target_marker_id : scenario_.people[i - 1].marker_id;
  if (own >= 0) return own;
  if (i == 0) return robot_marker_id;
  const std::int64_t id = robot_marker_id + static_cast<std::int64_t>(i);
  return ids > 0 ? id % ids : id;
}

std::vector<Eigen::Vector2d> World::other_robots() const {
  if (fleet_ == nullptr) return {};
  std::vector<Eigen::Vector2d> out = fleet_->others(self_);
  for (Eigen::Vector2d& p : out) p = from_fleet(p);
  return out;
}

const std::string& World::name(std::size_t i) const {
  return i == 0 ? scenario_.target_name : scenario_.people[i - 1].name;
}

Eigen::Vector2d World::body_centre(std::size_t i, double t_s, const Eigen::Vector2d& robot_xy) const {
  const Eigen::Vector2d c = chest(i, t_s);
  const Eigen::Vector2d away = c - robot_xy;
  const double n = away.norm();
  return n > 1e-6 ? Eigen::Vector2d(c + away / n * (kTorsoRadiusM + kChestGapM)) : c;
}

World::Frame World::frame(double t_s, const Eigen::Vector2d& robot_xy) const {
  Frame f;
  f.world_ = this;
  f.bodies_.reserve(people_.size());
  f.fronts_.reserve(people_.size());
  for (std::size_t i = 0; i < people_.size(); ++i) {
    if (!present(i, t_s)) continue;
    const Eigen::Vector2d c = body_centre(i, t_s, robot_xy);
    f.bodies_.push_back({c, kTorsoRadiusM, static_cast<int>(i)});
    // The chest, broad and flat toward the robot, just behind what the person wears.
    const Eigen::Vector2d toward = robot_xy - c;
    const double n = toward.norm();
    const Eigen::Vector2d u = n > 1e-9 ? Eigen::Vector2d(toward / n) : Eigen::Vector2d(1, 0);
    const Eigen::Vector2d front = c + u * kTorsoRadiusM,
                          across(-u.y() * kTorsoRadiusM, u.x() * kTorsoRadiusM);
    f.fronts_.push_back({front - across, front + across});
  }
  for (const Eigen::Vector2d& r : other_robots()) f.robots_.push_back({r, kRobotRadiusM, Hit::kRobot});
  return f;
}

Hit World::Frame::cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_m,
                       int skip) const {
  Hit best;
  best.distance_m = max_m;
  const Eigen::Vector2d o = origin.head<2>(), d = dir.head<2>();
  // A crossing at plane parameter s is at 3D distance s (d is the unit ray's plane part); it counts when
  // the ray is then between the floor and the top of what it crosses.
  auto consider = [&](double s, double height, int what) {
    if (s < 0 || s >= best.distance_m) return;
    const double z = origin.z() + dir.z() * s;
    if (z < 0 || z > height) return;
    best.distance_m = s;
    best.what = what;
  };
  for (const Segment& g : world_->segments_) consider(ray_segment(o, d, g.a, g.b), kWallHeightM, Hit::kWall);
  for (const Circle& c : world_->circles_) consider(ray_circle(o, d, c.c, c.r), kWallHeightM, Hit::kWall);
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const Circle& c = bodies_[i];
    if (c.what == skip) continue;
    consider(ray_segment(o, d, fronts_[i].a, fronts_[i].b), kPersonHeightM, c.what);
    consider(ray_circle(o, d, c.c, c.r), kPersonHeightM, c.what);
  }
  for (const Circle& c : robots_) {
    if (c.what != skip) consider(ray_circle(o, d, c.c, c.r), kRobotHeightM, c.what);
  }
  if (best.what == Hit::kNothing) best.distance_m = std::numeric_limits<double>::infinity();
  return best;
}

bool World::Frame::blocked(const Eigen::Vector3d& from, const Eigen::Vector3d& to, int skip) const {
  const Eigen::Vector3d d = to - from;
  const double length = d.norm();
  if (length < 1e-9) return false;
  return cast(from, d / length, length, skip).what != Hit::kNothing;
}

Hit World::cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_s,
                const Eigen::Vector2d& robot_xy, double max_m, int skip) const {
  return frame(t_s, robot_xy).cast(origin, dir, max_m, skip);
}

bool World::blocked(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double t_s,
                    const Eigen::Vector2d& robot_xy, int skip) const {
  return frame(t_s, robot_xy).blocked(from, to, skip);
}

World::Clearance World::clearance(const kobuki::Pose2d& robot, double t_s) const {
  const Eigen::Vector2d p(robot.x_m, robot.y_m);
  Clearance best;
  auto consider = [&](const Eigen::Vector2d& nearest, double surface_offset, int what) {
    const Eigen::Vector2d to = nearest - p;
    const double gap = to.norm() - surface_offset - kRobotRadiusM;
    if (gap >= best.gap_m) return;
    best.gap_m = gap;
    best.direction_rad = std::atan2(to.y(), to.x());
    best.what = what;
  };
  for (const Segment& g : segments_) consider(nearest_on(p, g.a, g.b), 0, Hit::kWall);
  for (const Circle& c : circles_) consider(c.c, c.r, Hit::kWall);
  for (std::size_t i = 0; i < people_.size(); ++i) {
    if (!present(i, t_s)) continue;
    consider(body_centre(i, t_s, p), kTorsoRadiusM, static_cast<int>(i));
  }
  for (const Eigen::Vector2d& r : other_robots()) consider(r, kRobotRadiusM, Hit::kRobot);
  return best;
}

double forward_lidar_range_m(const World& world, double t_s, const kobuki::Pose2d& robot) {
  constexpr double kHalfSpreadRad = 0.004;
  const Eigen::Vector2d xy(robot.x_m, robot.y_m);
  const World::Frame frame = world.frame(t_s, xy);  // the bodies placed once for the beam's three rays
  double nearest = kLidarOpenRangeM;
  for (const double a : {-kHalfSpreadRad, 0.0, kHalfSpreadRad}) {
    const Eigen::Vector3d dir(std::cos(robot.yaw_rad + a), std::sin(robot.yaw_rad + a), 0);
    nearest =
        std::min(nearest, frame.cast({xy.x(), xy.y(), kLidarHeightM}, dir, kLidarOpenRangeM).distance_m);
  }
  return nearest;
}

}  // namespace followd::sim
