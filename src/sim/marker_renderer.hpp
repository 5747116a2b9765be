// SPDX-License-Identifier: Apache-2.0
// Renders a grey scene with an ArUco marker (OpenCV's own drawing of it, with a white border) warped into
// place through the camera model, by tracing every pixel's ray to the marker's plane. Reentrant.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core.hpp>
#include <utility>
#include <vector>

#include "perception/camera_model.hpp"

namespace followd::sim {

struct MarkerScene {
  int dictionary = 0;  // cv::aruco::PREDEFINED_DICTIONARY_NAME
  int id = 0;
  double length_m = 0.15;                                            // the black square's side
  Eigen::Isometry3d marker_in_base = Eigen::Isometry3d::Identity();  // x right, y up, z out of the marker
  double noise_sigma = 2.0;
  /// More markers of the same dictionary and side in the scene: id and pose (a distractor wears another id).
  std::vector<std::pair<int, Eigen::Isometry3d>> others;
  /// Ceiling lights or a window in view (base frame): saturated glare with a halo.
  std::vector<Eigen::Vector3d> lamps;
  /// Bodies and walls in view: each pixel's distance to them (CV_32F, infinity where none) and the grey
  /// they show (CV_8U); a sheet or lamp behind them is hidden. Null: none.
  const cv::Mat* occluder_depth = nullptr;
  const cv::Mat* occluder_shade = nullptr;
};

/// A flat printed sheet in the scene: `width_m` × `height_m`, centred on its pose (x right, y up, z out).
struct Sheet {
  const cv::Mat* texture = nullptr;  // 8-bit grey
  double width_m = 0, height_m = 0;
  Eigen::Isometry3d pose_in_base = Eigen::Isometry3d::Identity();
};

/// The unit ray of every pixel of `camera`, row by row: unprojecting through the fisheye is the costly part
/// of rendering, and it never changes for a camera.
std::vector<Eigen::Vector3f> pixel_rays(const perception::CameraModel& camera);
/// pixel_rays(camera), one table for every camera of the process with the same lens (a robot's two cameras,
/// a fleet's robots): 3.7 MB each at 640x480, and rendering reads all of it every frame. Thread-safe.
std::shared_ptr<const std::vector<Eigen::Vector3f>> shared_pixel_rays(const perception::CameraModel& camera);

/// `rays`: pixel_rays(camera), to render many frames of one camera quickly (null: computed per pixel).
void render_marker(const perception::CameraModel& camera, const MarkerScene& scene, cv::Mat& out,
                   const std::vector<Eigen::Vector3f>* rays = nullptr);

/// A flat texture of `width_m` × `height_m` (centred on its pose, x right, y up) seen through the camera over
/// a uniform `background`, with sensor noise.
void render_texture(const perception::CameraModel& camera, const cv::Mat& texture, double width_m,
                    double height_m, const Eigen::Isometry3d& pose_in_base, double background,
                    double noise_sigma, cv::Mat& out, const std::vector<Eigen::Vector3f>* rays = nullptr);

/// Several sheets over a uniform `background`: each pixel shows the nearest sheet its ray meets.
/// `depth`, when given, receives each pixel's distance to what it shows (CV_32F; infinity for the
/// background). `occluder_depth` and `occluder_shade`, when given: surfaces in front of the background
/// (MarkerScene's), nearer ones hiding the sheets.
void render_sheets(const perception::CameraModel& camera, const std::vector<Sheet>& sheets, double background,
                   double noise_sigma, cv::Mat& out, const std::vector<Eigen::Vector3f>* rays = nullptr,
                   cv::Mat* depth = nullptr, const cv::Mat* occluder_depth = nullptr,
                   const cv::Mat* occluder_shade = nullptr);

}  // namespace followd::sim
