// SPDX-License-Identifier: Apache-2.0
// Planar marker rendering through the fisheye model.
#include "sim/marker_renderer.hpp"

#include <opencv2/aruco.hpp>

namespace followd::sim {

void render_texture(const perception::CameraModel& camera, const cv::Mat& texture, double width_m,
                    double height_m, const Eigen::Isometry3d& pose_in_base, double background,
                    double noise_sigma, cv::Mat& out, const std::vector<Eigen::Vector3f>* rays) {
  const perception::Intrinsics& k = camera.intrinsics();
  const Eigen::Isometry3d cam_from_plane = camera.base_from_camera().inverse() * pose_in_base;
  const Eigen::Isometry3d plane_from_cam = cam_from_plane.inverse();
  const Eigen::Vector3d normal = cam_from_plane.linear().col(2);
  const Eigen::Vector3d origin = cam_from_plane.translation();
  out.create(k.height, k.width, CV_8UC1);
  cv::Mat noise(k.height, k.width, CV_32FC1);
  cv::randn(noise, 0.0, noise_sigma);
  for (int y = 0; y < k.height; ++y) {
    std::uint8_t* row = out.ptr<std::uint8_t>(y);
    const float* n = noise.ptr<float>(y);
    for (int x = 0; x < k.width; ++x) {
      double v = background;
      const Eigen::Vector3d ray =
          rays != nullptr ? Eigen::Vector3d((*rays)[static_cast<std::size_t>(y * k.width + x)].cast<double>())
                          : camera.unproject({x, y});
      const double denom = ray.dot(normal);
      if (std::abs(denom) > 1e-9) {
        const double s = origin.dot(normal) / denom;
        if (s > 0) {
          const Eigen::Vector3d local = plane_from_cam * (ray * s);
          const double u = (local.x() / width_m + 0.5) * texture.cols,
                       w = (0.5 - local.y() / height_m) * texture.rows;
          if (u >= 0 && w >= 0 && u < texture.cols && w < texture.rows) {
            v = texture.at<std::uint8_t>(static_cast<int>(w), static_cast<int>(u));
          }
        }
      }
      row[x] = cv::saturate_cast<std::uint8_t>(v + n[x]);
    }
  }
}

std::vector<Eigen::Vector3f> pixel_rays(const perception::CameraModel& camera) {
  const perception::Intrinsics& k = camera.intrinsics();
  std::vector<Eigen::Vector3f> rays(static_cast<std::size_t>(k.width) * static_cast<std::size_t>(k.height));
  for (int y = 0; y < k.height; ++y) {
    for (int x = 0; x < k.width; ++x) {
      rays[static_cast<std::size_t>(y * k.width + x)] = camera.unproject({x, y}).cast<float>();
    }
  }
  return rays;
}

void render_marker(const perception::CameraModel& camera, const MarkerScene& scene, cv::Mat& out,
                   const std::vector<Eigen::Vector3f>* rays) {
  // The printed sheet: the marker (OpenCV's drawing, black on white) with a white border a quarter of its
  // side.
  constexpr int kMarkerPx = 240, kBorderPx = kMarkerPx / 4;
  cv::Mat marker;
  cv::aruco::drawMarker(cv::aruco::getPredefinedDictionary(scene.dictionary), scene.id, kMarkerPx, marker, 1);
  cv::Mat sheet(kMarkerPx + 2 * kBorderPx, kMarkerPx + 2 * kBorderPx, CV_8UC1, cv::Scalar(235));
  cv::Mat dark = marker * (215.0 / 255.0) + 20.0;  // black ink is not perfectly black
  dark.copyTo(sheet(cv::Rect(kBorderPx, kBorderPx, kMarkerPx, kMarkerPx)));
  const double side = scene.length_m * 1.5;
  render_texture(camera, sheet, side, side, scene.marker_in_base, 150.0, scene.noise_sigma, out, rays);
}

}  // namespace followd::sim
