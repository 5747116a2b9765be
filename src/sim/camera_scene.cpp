// SPDX-License-Identifier: Apache-2.0
// The rendered view of one simulated camera.
#include "sim/camera_scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>
#include <vector>

#include "perception/aruco_detector.hpp"

namespace followd::sim {
namespace {
constexpr double kHiddenLengthM = 1e-6;  // a marker this small renders to nothing
}  // namespace

CameraScene::CameraScene(const Config& config, const CameraConfig& camera,
                         const perception::Intrinsics& intrinsics, const World& world, std::uint32_t seed)
    : model_(intrinsics, camera),
      world_(world),
      aruco_(config.detector == Detector::kAruco),
      shows_target_(world.scenario().wears(config.detector)),
      aruco_config_(config.aruco),
      beacon_config_(config.beacon),
      ir_geometry_{config.beacon.width_m, config.beacon.height_m},
      ir_(model_, ir_geometry_, seed) {
  dictionary_ = perception::to_opencv(config.aruco.dictionary);
  if (aruco_) {
    const int ids = cv::aruco::getPredefinedDictionary(dictionary_)->bytesList.rows;
    marker_ids_ = std::max(1, ids);
    distractor_id_ = ids > 1 ? static_cast<int>((config.aruco.marker_id + 1) % ids) : 0;
  }
}

namespace {
// Base frame → world frame.
Eigen::Vector3d to_world(const Eigen::Vector3d& p, const kobuki::Pose2d& r) {
  const double cs = std::cos(r.yaw_rad), sn = std::sin(r.yaw_rad);
  return {r.x_m + cs * p.x() - sn * p.y(), r.y_m + sn * p.x() + cs * p.y(), p.z()};
}
}  // namespace

Eigen::Vector3d CameraScene::camera_in_world(const kobuki::Pose2d& robot) const {
  return to_world(model_.base_from_camera().translation(), robot);
}

void CameraScene::draw_occluders(const World::Frame& frame, const kobuki::Pose2d& robot) {
  const perception::Intrinsics& k = model_.intrinsics();
  occluder_shade_.create(k.height, k.width, CV_8UC1);
  occluder_shade_.setTo(0);
  if (aruco_) {
    occluder_depth_.create(k.height, k.width, CV_32FC1);
    occluder_depth_.setTo(std::numeric_limits<float>::infinity());
  }
  // IR: bodies and walls are darker than the dark floor; grey frames: a person in dark clothes, a pale wall.
  const std::uint8_t body = aruco_ ? 70 : 2, wall = aruco_ ? 110 : 4;
  const Eigen::Vector3d cam = model_.base_from_camera().translation();
  const Eigen::Vector2d cam_xy = cam.head<2>();
  panels_.clear();
  // An upright panel from a to b (base frame), floor to `height`, in `rows` stacked pieces.
  // `front_m`: how far (in the plane) the camera is from the front of what the panel stands for; each piece
  // counts as far as its farthest corner, so that a body never hides what is worn on its front.
  auto panel = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b, double height, int rows,
                   std::uint8_t shade, double front_m) {
    for (int i = 0; i < rows; ++i) {
      const double z0 = height * i / rows, z1 = height * (i + 1) / rows;
      Panel p{{Eigen::Vector3d(a.x(), a.y(), z0), Eigen::Vector3d(b.x(), b.y(), z0),
               Eigen::Vector3d(b.x(), b.y(), z1), Eigen::Vector3d(a.x(), a.y(), z1)},
              std::hypot(front_m, std::max(std::abs(z0 - cam.z()), std::abs(z1 - cam.z()))),
              shade};
      panels_.push_back(p);
    }
  };
  // A round body: its outline as the camera sees it, a panel across it facing the lens.
  auto round = [&](const Eigen::Vector2d& centre_world, double r, double height, std::uint8_t shade) {
    const Eigen::Vector2d c = to_base(centre_world, robot);
    const Eigen::Vector2d to = c - cam_xy;
    const double d = to.norm();
    if (d <= r + 0.05) return;  // the lens is inside or against it
    const Eigen::Vector2d across = Eigen::Vector2d(-to.y(), to.x()) / d * r;
    panel(c - across, c + across, height, 4, shade, d - r);
  };
  for (const World::Circle& b : frame.bodies()) round(b.c, b.r, kPersonHeightM, body);
  for (const World::Circle& b : frame.robots()) round(b.c, b.r, kRobotHeightM, body);
  for (const World::Circle& p : frame.round_pillars()) round(p.c, p.r, kWallHeightM, wall);
  constexpr double kPieceM = 0.25;
  for (const World::Segment& g : frame.segments()) {
    const Eigen::Vector2d a = to_base(g.a, robot), b = to_base(g.b, robot);
    const int pieces = std::max(1, static_cast<int>(std::ceil((b - a).norm() / kPieceM)));
    for (int i = 0; i < pieces; ++i) {
      const Eigen::Vector2d p0 = a + (b - a) * i / pieces, p1 = a + (b - a) * (i + 1) / pieces;
      panel(p0, p1, kWallHeightM, 2, wall, (0.5 * (p0 + p1) - cam_xy).norm());
    }
  }
  // Far to near, so that the nearer hides the farther.
  std::sort(panels_.begin(), panels_.end(),
            [](const Panel& x, const Panel& y) { return x.distance_m > y.distance_m; });
  const Eigen::Isometry3d cam_from_base = model_.base_from_camera().inverse();
  for (const Panel& p : panels_) {
    std::array<cv::Point, 4> px;
    bool seen = true;
    for (std::size_t i = 0; i < 4 && seen; ++i) {
      Eigen::Vector2d uv;
      seen = model_.project(cam_from_base * p.corners[i], uv) && std::abs(uv.x()) < 1e5 &&
             std::abs(uv.y()) < 1e5;
      px[i] = cv::Point(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())));
    }
    if (!seen) continue;  // a piece partly outside the lens's view: the next ones cover the rest
    cv::fillConvexPoly(occluder_shade_, px.data(), 4, cv::Scalar(p.shade));
    if (aruco_) cv::fillConvexPoly(occluder_depth_, px.data(), 4, cv::Scalar(p.distance_m));
  }
}

unsigned CameraScene::hidden_leds(const World::Frame& frame, const Eigen::Isometry3d& beacon_in_base,
                                  const kobuki::Pose2d& robot, int wearer) const {
  const Eigen::Vector3d cam = camera_in_world(robot);
  const auto leds = ir_geometry_.leds();
  unsigned hidden = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    const Eigen::Vector3d led = to_world(beacon_in_base * leds[i], robot);
    if (frame.blocked(cam, led, wearer)) hidden |= 1u << i;
    // The reflection's light comes down from the LED to the floor and up to the lens.
    const double f = cam.z() / (cam.z() + led.z());
    const Eigen::Vector3d floor = cam + f * (Eigen::Vector3d(led.x(), led.y(), -led.z()) - cam);
    const Eigen::Vector3d above(floor.x(), floor.y(), 1e-3);
    if (frame.blocked(cam, above, wearer) || frame.blocked(above, led, wearer)) hidden |= 8u << i;
  }
  return hidden;
}

void CameraScene::render(double t_s, const kobuki::Pose2d& robot, cv::Mat& gray) {
  const Trajectory::Sample p = world_.at(t_s);
  const Eigen::Vector2d b = to_base({p.x_m, p.y_m}, robot);
  const Eigen::Vector2d robot_xy(robot.x_m, robot.y_m);
  const World::Frame frame = world_.frame(t_s, robot_xy);
  const Eigen::Vector3d cam = camera_in_world(robot);
  draw_occluders(frame, robot);
  // An IR camera sees the beacon, a grey one the marker: each only when the person wears it.
  const bool visible = world_.visible(t_s) && shows_target_;
  // The scenario's distractors (chest high) and lamps, in the base frame, where nothing hides them: both
  // kinds of frame show them.
  std::vector<Eigen::Vector3d> distractors, lamps;
  for (const auto& [dx, dy] : world_.scenario().distractors) {
    if (frame.blocked(cam, {dx, dy, kChestHeightM})) continue;
    const Eigen::Vector2d d = to_base({dx, dy}, robot);
    distractors.emplace_back(d.x(), d.y(), kChestHeightM);
  }
  for (const Lamp& lamp : world_.scenario().lamps) {
    if (frame.blocked(cam, {lamp.x_m, lamp.y_m, lamp.height_m})) continue;
    const Eigen::Vector2d l = to_base({lamp.x_m, lamp.y_m}, robot);
    lamps.emplace_back(l.x(), l.y(), lamp.height_m);
  }
  // Everyone else who wears what this camera's detector looks for, facing the robot as the target does.
  std::vector<std::pair<int, Eigen::Isometry3d>> others;
  for (std::size_t i = 1; i < world_.people(); ++i) {
    if (!world_.wears(i, aruco_ ? Detector::kAruco : Detector::kIr)) continue;
    const Eigen::Vector2d c = world_.chest(i, t_s);
    const Eigen::Vector2d o = to_base(c, robot);
    others.emplace_back(static_cast<int>(i), beacon_facing(o.x(), o.y(), kChestHeightM, 0.0));
  }
  if (aruco_) {
    MarkerScene scene;
    scene.dictionary = dictionary_;
    scene.id = static_cast<int>(world_.marker_id(0, aruco_config_.marker_id, marker_ids_));
    scene.length_m = visible ? aruco_config_.marker_length_m : kHiddenLengthM;
    scene.marker_in_base = beacon_facing(b.x(), b.y(), kChestHeightM, 0.0);
    // A distractor wears a marker of the same dictionary and size with another id; so does anyone else
    // wearing one, each their own (World::marker_id, as the synthetic cameras give). Bodies and walls hide
    // them pixel by pixel (lamps too, by their depth).
    for (const Eigen::Vector3d& d : distractors)
      scene.others.emplace_back(distractor_id_, beacon_facing(d.x(), d.y(), d.z(), 0.0));
    for (const auto& [who, pose] : others)
      scene.others.emplace_back(static_cast<int>(world_.marker_id(static_cast<std::size_t>(who),
                                                                  aruco_config_.marker_id, marker_ids_)),
                                pose);
    scene.lamps = std::move(lamps);
    scene.occluder_depth = &occluder_depth_;
    scene.occluder_shade = &occluder_shade_;
    if (!rays_) rays_ = shared_pixel_rays(model_);
    render_marker(model_, scene, gray, rays_.get());
    return;
  }
  IrScene scene;
  scene.beacon_in_base = beacon_facing(b.x(), b.y(), kChestHeightM, 0.0);
  scene.beacon_visible = visible;
  if (visible) scene.hidden = hidden_leds(frame, scene.beacon_in_base, robot, 0);
  scene.apex_level = world_.beacon_code(0, beacon_config_).lit_fraction(t_s, kExposureS);
  for (const auto& [who, pose] : others) {
    const double apex =
        world_.beacon_code(static_cast<std::size_t>(who), beacon_config_).lit_fraction(t_s, kExposureS);
    scene.other_beacons.push_back({pose, hidden_leds(frame, pose, robot, who), apex});
  }
  scene.floor_reflections = true;
  scene.point_sources = std::move(distractors);
  scene.lamps = std::move(lamps);
  scene.silhouettes = &occluder_shade_;
  ir_.render(scene, gray);
}

}  // namespace followd::sim
