// SPDX-License-Identifier: Apache-2.0
// Renders what an IR-filtered fisheye camera sees, through the same camera model the detector uses: a dark
// scene with sensor noise, the beacon's three LEDs as blurred, blooming blobs (dimmer when the puck turns
// away), their reflections in the floor, lamps and a second IR source. Reentrant.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "perception/beacon_pose.hpp"
#include "perception/camera_model.hpp"

namespace followd::sim {

struct IrScene {
  Eigen::Isometry3d beacon_in_base =
      Eigen::Isometry3d::Identity();  // beacon frame (x right, y up, z out) in base
  bool beacon_visible = true;
  bool floor_reflections = false;
  double floor_reflectance = 0.35;
  std::vector<Eigen::Vector3d> lamps;          // bright round sources (base frame)
  std::vector<Eigen::Vector3d> point_sources;  // LED-like distractors (base frame)
  double noise_sigma = 3.0;
  double background = 8.0;
  /// What stands between (partial occlusion): bit i hides LED i (apex, left, right), bit 3 + i its
  /// reflection in the floor.
  unsigned hidden = 0;
  /// How lit the beacon's apex LED is over the exposure (a coded beacon's pulse: 0 dark, 1 lit).
  double apex_level = 1.0;
  /// More beacons in view (other people wearing one), each with its own hidden bits and apex level.
  struct OtherBeacon {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    unsigned hidden = 0;
    double apex_level = 1.0;
  };
  std::vector<OtherBeacon> other_beacons;
  /// Bodies and walls in view: where non-zero, the level the scene shows instead of the background
  /// (8-bit, the camera's size); null: none.
  const cv::Mat* silhouettes = nullptr;
};

/// A beacon worn upright on a person's chest at (x, y, height) in the base frame, facing the robot's
/// direction of view rotated by `yaw_rad` (0 = facing the robot when it stands in front of it).
Eigen::Isometry3d beacon_facing(double x_m, double y_m, double z_m, double yaw_rad);

class IrRenderer {
 public:
  IrRenderer(const perception::CameraModel& camera, const perception::BeaconGeometry& geometry,
             std::uint32_t seed = 1);
  /// Draws the scene into `out` (8-bit grey, the camera's size).
  void render(const IrScene& scene, cv::Mat& out);
  /// The LEDs' true pixels (apex, left, right) for the last beacon rendered; false if not all visible.
  bool led_pixels(const IrScene& scene, std::array<Eigen::Vector2d, 3>& px) const;

 private:
  void beacon(const Eigen::Isometry3d& pose, unsigned hidden, double apex_level, bool reflections,
              double reflectance);
  void blob(cv::Mat& img, const Eigen::Vector3d& p_base, double radius_m, double intensity,
            double min_sigma_px) const;
  const perception::CameraModel& camera_;
  perception::BeaconGeometry geometry_;
  std::mt19937 rng_;
  cv::Mat noise_;
  cv::Mat accum_;
};

}  // namespace followd::sim
