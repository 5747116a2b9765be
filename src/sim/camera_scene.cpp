// SPDX-License-Identifier: Apache-2.0
// The rendered view of one simulated camera.
#include "sim/camera_scene.hpp"

#include <cmath>
#include <opencv2/aruco.hpp>
#include <utility>
#include <vector>

#include "perception/aruco_detector.hpp"

namespace followd::sim {
namespace {
// World point → base frame of the robot at `r`.
Eigen::Vector2d to_base(double x, double y, const kobuki::Pose2d& r) {
  const double dx = x - r.x_m, dy = y - r.y_m;
  return {std::cos(r.yaw_rad) * dx + std::sin(r.yaw_rad) * dy,
          -std::sin(r.yaw_rad) * dx + std::cos(r.yaw_rad) * dy};
}
constexpr double kHiddenLengthM = 1e-6;  // a marker this small renders to nothing
}  // namespace

double forward_lidar_range_m(const Trajectory& world, double t_s, const kobuki::Pose2d& robot) {
  constexpr double kWallM = 8.0, kTorsoHalfWidthM = 0.2;
  const Trajectory::Sample p = world.at(t_s);
  const Eigen::Vector2d b = to_base(p.x_m, p.y_m, robot);
  return b.x() > 0 && std::abs(b.y()) < kTorsoHalfWidthM && !world.gone(t_s) ? b.x() : kWallM;
}

CameraScene::CameraScene(const Config& config, const CameraConfig& camera,
                         const perception::Intrinsics& intrinsics, const Trajectory& world,
                         std::uint32_t seed)
    : model_(intrinsics, camera),
      world_(world),
      aruco_(config.detector == Detector::kAruco),
      shows_target_(world.scenario().wears(config.detector)),
      aruco_config_(config.aruco),
      ir_(model_, perception::BeaconGeometry{config.beacon.width_m, config.beacon.height_m}, seed) {
  dictionary_ = perception::to_opencv(config.aruco.dictionary);
  if (aruco_) {
    const int ids = cv::aruco::getPredefinedDictionary(dictionary_)->bytesList.rows;
    distractor_id_ = ids > 1 ? static_cast<int>((config.aruco.marker_id + 1) % ids) : 0;
  }
}

void CameraScene::render(double t_s, const kobuki::Pose2d& robot, cv::Mat& gray) {
  const Trajectory::Sample p = world_.at(t_s);
  const Eigen::Vector2d b = to_base(p.x_m, p.y_m, robot);
  // An IR camera sees the beacon, a grey one the marker: each only when the person wears it.
  const bool visible = world_.visible(t_s) && shows_target_;
  // The scenario's distractors (chest high) and lamps, in the base frame: both kinds of frame show them.
  std::vector<Eigen::Vector3d> distractors, lamps;
  for (const auto& [dx, dy] : world_.scenario().distractors) {
    const Eigen::Vector2d d = to_base(dx, dy, robot);
    distractors.emplace_back(d.x(), d.y(), kChestHeightM);
  }
  for (const Lamp& lamp : world_.scenario().lamps) {
    const Eigen::Vector2d l = to_base(lamp.x_m, lamp.y_m, robot);
    lamps.emplace_back(l.x(), l.y(), lamp.height_m);
  }
  if (aruco_) {
    MarkerScene scene;
    scene.dictionary = dictionary_;
    scene.id = static_cast<int>(aruco_config_.marker_id);
    scene.length_m = visible ? aruco_config_.marker_length_m : kHiddenLengthM;
    scene.marker_in_base = beacon_facing(b.x(), b.y(), kChestHeightM, 0.0);
    // A distractor wears a marker of the same dictionary and size with another id.
    for (const Eigen::Vector3d& d : distractors)
      scene.others.emplace_back(distractor_id_, beacon_facing(d.x(), d.y(), d.z(), 0.0));
    scene.lamps = std::move(lamps);
    if (rays_.empty()) rays_ = pixel_rays(model_);
    render_marker(model_, scene, gray, &rays_);
    return;
  }
  IrScene scene;
  scene.beacon_in_base = beacon_facing(b.x(), b.y(), kChestHeightM, 0.0);
  scene.beacon_visible = visible;
  scene.floor_reflections = true;
  scene.point_sources = std::move(distractors);
  scene.lamps = std::move(lamps);
  ir_.render(scene, gray);
}

}  // namespace followd::sim
