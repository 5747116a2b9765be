// SPDX-License-Identifier: Apache-2.0
// What one simulated camera shows of the world: the person's IR beacon (with floor reflections, and the
// scenario's distractors as second IR sources) or ArUco marker, worn on the chest and rendered through the
// camera's own model. Shared by the emulated V4L2 cameras (real time) and the lockstep simulation.
// Thread-bound.
#pragma once

#include <opencv2/core.hpp>

#include "core/config.hpp"
#include "drivers/kobuki/odometry.hpp"
#include "perception/camera_model.hpp"
#include "sim/ir_renderer.hpp"
#include "sim/marker_renderer.hpp"
#include "sim/scenario.hpp"

namespace followd::sim {

constexpr double kChestHeightM = 1.1;  // where the simulated person wears the beacon or the marker

/// What the forward lidar's narrow beam hits at world time `t_s` with the robot at `robot`: the person when
/// they stand in it (within a torso's half-width), else a wall 8 m away.
double forward_lidar_range_m(const Trajectory& world, double t_s, const kobuki::Pose2d& robot);

class CameraScene {
 public:
  CameraScene(const Config& config, const CameraConfig& camera, const perception::Intrinsics& intrinsics,
              const Trajectory& world, std::uint32_t seed);
  /// Renders the frame at world time `t_s` with the robot at `robot` (world frame) into `gray`.
  void render(double t_s, const kobuki::Pose2d& robot, cv::Mat& gray);
  const perception::CameraModel& model() const { return model_; }

 private:
  perception::CameraModel model_;
  const Trajectory& world_;
  bool aruco_;
  bool shows_target_;  // the person wears what this camera looks for
  ArucoConfig aruco_config_;
  int dictionary_ = 0;
  int distractor_id_ = 0;  // the id a distractor's marker wears: the next after the person's
  IrRenderer ir_;
  std::vector<Eigen::Vector3f> rays_;  // for the marker, computed on first use
};

}  // namespace followd::sim
