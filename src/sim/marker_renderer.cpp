// SPDX-License-Identifier: Apache-2.0
// Planar marker rendering through the fisheye model.
#include "sim/marker_renderer.hpp"

#include <opencv2/aruco.hpp>

namespace followd::sim {

void render_marker(const perception::CameraModel& camera, const MarkerScene& scene, cv::Mat& out) {
  const perception::Intrinsics& k = camera.intrinsics();
  cv::Mat marker;
  constexpr int kMarkerPx = 240;
  cv::aruco::drawMarker(cv::aruco::getPredefinedDictionary(scene.dictionary), scene.id, kMarkerPx, marker, 1);
  // The printed sheet: the marker with a white border of a quarter of its side.
  const double border = 0.25 * scene.length_m;
  const Eigen::Isometry3d cam_from_marker = camera.base_from_camera().inverse() * scene.marker_in_base;
  const Eigen::Vector3d normal = cam_from_marker.linear().col(2);
  const Eigen::Vector3d origin = cam_from_marker.translation();
  out.create(k.height, k.width, CV_8UC1);
  cv::Mat noise(k.height, k.width, CV_32FC1);
  cv::randn(noise, 0.0, scene.noise_sigma);
  for (int y = 0; y < k.height; ++y) {
    std::uint8_t* row = out.ptr<std::uint8_t>(y);
    const float* n = noise.ptr<float>(y);
    for (int x = 0; x < k.width; ++x) {
      double v = 150.0;  // a grey room
      const Eigen::Vector3d ray = camera.unproject({x + 0.5, y + 0.5});
      const double denom = ray.dot(normal);
      if (std::abs(denom) > 1e-9) {
        const double s = origin.dot(normal) / denom;
        if (s > 0) {
          const Eigen::Vector3d local = cam_from_marker.inverse() * (ray * s);
          const double half = scene.length_m / 2;
          if (std::abs(local.x()) <= half + border && std::abs(local.y()) <= half + border) {
            v = 235.0;  // the white sheet
            if (std::abs(local.x()) < half && std::abs(local.y()) < half) {
              const int mx = std::clamp(static_cast<int>((local.x() + half) / scene.length_m * kMarkerPx), 0,
                                        kMarkerPx - 1);
              const int my = std::clamp(static_cast<int>((half - local.y()) / scene.length_m * kMarkerPx), 0,
                                        kMarkerPx - 1);
              v = marker.at<std::uint8_t>(my, mx) > 127 ? 235.0 : 20.0;
            }
          }
        }
      }
      row[x] = cv::saturate_cast<std::uint8_t>(v + n[x]);
    }
  }
}

}  // namespace followd::sim
