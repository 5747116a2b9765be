// SPDX-License-Identifier: Apache-2.0
// The camera model shared by detection and rendering: intrinsics from a ROS camera_info YAML (equidistant,
// i.e. Kannala-Brandt as in cv::fisheye, or plumb_bob), rays beyond 90° for 200° lenses, and the camera's
// pose on the robot (REP-103 base frame: x forward, y left, z up; OpenCV optical frame: x right, y down, z
// forward). Immutable after construction: thread-safe.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <map>
#include <opencv2/core.hpp>
#include <string>

#include "core/config.hpp"
#include "core/result.hpp"

namespace followd::perception {

enum class Distortion { kEquidistant, kPlumbBob };

struct Intrinsics {
  int width = 640, height = 480;
  double fx = 183, fy = 183, cx = 320, cy = 240;
  Distortion model = Distortion::kEquidistant;
  std::array<double, 5> d{};  // equidistant: k1..k4; plumb_bob: k1, k2, p1, p2, k3
};

/// A lens as key-value text (`PREFIX.fx` and so on, every number to 17 digits: it reads back exactly), for
/// a recording's metadata; and back, with an error naming the key that is missing or wrong.
void intrinsics_to_entries(const Intrinsics& k, const std::string& prefix,
                           std::map<std::string, std::string>& out);
[[nodiscard]] Result<Intrinsics> intrinsics_from_entries(const std::map<std::string, std::string>& in,
                                                         const std::string& prefix);
/// The lens of the simulated cameras: 640x480 equidistant fisheye with about 200° across the width.
Intrinsics simulated_fisheye();
/// Loads a ROS camera_info YAML; errors name the file and the key.
[[nodiscard]] Result<Intrinsics> load_camera_info(const std::string& path);
/// Writes one (as `followd calibrate fisheye` does).
std::string camera_info_yaml(const Intrinsics& k, const std::string& name, double rms_px);

class CameraModel {
 public:
  CameraModel(const Intrinsics& k, const CameraConfig& mount);
  /// Pixel of a point in the optical frame; false when the lens cannot see it.
  bool project(const Eigen::Vector3d& p_cam, Eigen::Vector2d& px) const;
  /// Unit ray in the optical frame through a pixel.
  Eigen::Vector3d unproject(const Eigen::Vector2d& px) const;
  const Intrinsics& intrinsics() const { return k_; }
  /// Optical frame → base frame.
  const Eigen::Isometry3d& base_from_camera() const { return base_from_cam_; }
  /// The focal length in pixels, to turn angles into pixels.
  double focal_px() const { return 0.5 * (k_.fx + k_.fy); }
  double max_angle_rad() const { return max_theta_; }
  /// The rows of the image where the lens sees points between `low_m` and `high_m` above the floor (the base
  /// frame's z = 0), at any bearing and any range along the floor from `nearest_m` on, widened by
  /// `margin_px`; the image's whole width. Empty when it sees none of them.
  cv::Rect rows_between(double low_m, double high_m, double nearest_m, int margin_px) const;

 private:
  double distort_theta(double theta) const;
  Intrinsics k_;
  Eigen::Isometry3d base_from_cam_;
  double max_theta_;
};

/// The rotation from the optical frame to a camera body frame that looks along its own x axis.
Eigen::Matrix3d body_from_optical();

}  // namespace followd::perception
