// SPDX-License-Identifier: Apache-2.0
// What one simulated camera shows of the world: the person's IR beacon (with floor reflections, and the
// scenario's distractors as second IR sources) or ArUco marker, worn on the chest and rendered through the
// camera's own model. Shared by the emulated V4L2 cameras (real time) and the lockstep simulation.
// Thread-bound.
#pragma once

#include <array>
#include <memory>
#include <opencv2/core.hpp>

#include "core/config.hpp"
#include "drivers/kobuki/odometry.hpp"
#include "perception/camera_model.hpp"
#include "sim/ir_renderer.hpp"
#include "sim/marker_renderer.hpp"
#include "sim/world.hpp"

namespace followd::sim {

class CameraScene {
 public:
  CameraScene(const Config& config, const CameraConfig& camera, const perception::Intrinsics& intrinsics,
              const World& world, std::uint32_t seed);
  /// Renders the frame at world time `t_s` with the robot at `robot` (world frame) into `gray`.
  void render(double t_s, const kobuki::Pose2d& robot, cv::Mat& gray);
  const perception::CameraModel& model() const { return model_; }

 private:
  // The bodies and walls in view, drawn as upright panels far to near: the shade each pixel shows (IR:
  // darker than the dark scene; grey frames: greys; 0 where none) in occluder_shade_, and its distance in
  // occluder_depth_ (grey frames, for what stands in front of a marker).
  void draw_occluders(const World::Frame& frame, const kobuki::Pose2d& robot);
  // The camera's centre in the world.
  Eigen::Vector3d camera_in_world(const kobuki::Pose2d& robot) const;
  // Which of a beacon's LEDs (and reflections) something hides: IrScene::hidden's bits.
  unsigned hidden_leds(const World::Frame& frame, const Eigen::Isometry3d& beacon_in_base,
                       const kobuki::Pose2d& robot, int wearer) const;
  cv::Mat occluder_depth_, occluder_shade_;
  struct Panel {
    std::array<Eigen::Vector3d, 4> corners;  // base frame
    double distance_m;
    std::uint8_t shade;
  };
  std::vector<Panel> panels_;
  perception::CameraModel model_;
  const World& world_;
  bool aruco_;
  bool shows_target_;  // the person wears what this camera looks for
  ArucoConfig aruco_config_;
  BeaconConfig beacon_config_;
  int dictionary_ = 0;
  int distractor_id_ = 0;  // the id a distractor's marker wears: the next after the person's
  int marker_ids_ = 1;     // the dictionary's ids: wearer i's marker is the person's id + i, modulo these
  perception::BeaconGeometry ir_geometry_;
  IrRenderer ir_;
  std::shared_ptr<const std::vector<Eigen::Vector3f>>
      rays_;  // for the marker, on first use (shared_pixel_rays)
};

}  // namespace followd::sim
