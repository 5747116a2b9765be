// SPDX-License-Identifier: Apache-2.0
// The IR scene renderer.
#include "sim/ir_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace followd::sim {
namespace {
constexpr double kLedRadiusM = 0.003;
constexpr double kLedPeak = 900.0;  // well above 255: the core blooms to saturation
constexpr double kLampRadiusM = 0.06;
constexpr double kEmissionCos = 0.25;  // LEDs emit into about ±75°
}  // namespace

Eigen::Isometry3d beacon_facing(double x_m, double y_m, double z_m, double yaw_rad) {
  // Facing the robot: the beacon's z axis points back along the line to the base's origin, its y axis up.
  const double toward = std::atan2(-y_m, -x_m) + yaw_rad;
  Eigen::Matrix3d r;
  const Eigen::Vector3d z(std::cos(toward), std::sin(toward), 0);
  const Eigen::Vector3d y(0, 0, 1);
  r.col(0) = y.cross(z);
  r.col(1) = y;
  r.col(2) = z;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() = Eigen::Vector3d(x_m, y_m, z_m);
  return t;
}

IrRenderer::IrRenderer(const perception::CameraModel& camera, const perception::BeaconGeometry& geometry,
                       std::uint32_t seed)
    : camera_(camera), geometry_(geometry), rng_(seed) {}

void IrRenderer::blob(cv::Mat& img, const Eigen::Vector3d& p_base, double radius_m, double intensity,
                      double min_sigma_px) const {
  const Eigen::Vector3d p_cam = camera_.base_from_camera().inverse() * p_base;
  Eigen::Vector2d c;
  if (!camera_.project(p_cam, c)) return;
  const double range = p_cam.norm();
  // Apparent size: the source's own size plus optical blur, never below the lens's spot.
  const double sigma = std::max(min_sigma_px, camera_.focal_px() * radius_m / range);
  const int reach = static_cast<int>(std::ceil(4 * sigma + 2));
  const int x0 = std::max(0, static_cast<int>(c.x()) - reach),
            x1 = std::min(img.cols - 1, static_cast<int>(c.x()) + reach);
  const int y0 = std::max(0, static_cast<int>(c.y()) - reach),
            y1 = std::min(img.rows - 1, static_cast<int>(c.y()) + reach);
  for (int y = y0; y <= y1; ++y) {
    float* row = img.ptr<float>(y);
    for (int x = x0; x <= x1; ++x) {
      const double dx = x - c.x(), dy = y - c.y();
      row[x] += static_cast<float>(intensity * std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma)));
    }
  }
}

bool IrRenderer::led_pixels(const IrScene& scene, std::array<Eigen::Vector2d, 3>& px) const {
  const auto leds = geometry_.leds();
  for (std::size_t i = 0; i < 3; ++i) {
    const Eigen::Vector3d p_cam = camera_.base_from_camera().inverse() * (scene.beacon_in_base * leds[i]);
    if (!camera_.project(p_cam, px[i])) return false;
  }
  return true;
}

void IrRenderer::beacon(const Eigen::Isometry3d& pose, unsigned hidden, double apex_level, bool reflections,
                        double reflectance) {
  const auto leds = geometry_.leds();
  const Eigen::Vector3d normal = pose.linear().col(2);
  for (std::size_t i = 0; i < 3; ++i) {
    const Eigen::Vector3d p = pose * leds[i];
    const Eigen::Vector3d to_camera = (camera_.base_from_camera().translation() - p).normalized();
    const double facing = normal.dot(to_camera);
    if (facing < kEmissionCos) continue;
    const double level = i == 0 ? std::clamp(apex_level, 0.0, 1.0) : 1.0;
    if (level <= 0) continue;
    if ((hidden & (1u << i)) == 0) blob(accum_, p, kLedRadiusM, kLedPeak * facing * level, 1.0);
    if (reflections && (hidden & (8u << i)) == 0) {
      const Eigen::Vector3d mirror(p.x(), p.y(), -p.z());  // the floor is the plane z = 0
      blob(accum_, mirror, 2 * kLedRadiusM, kLedPeak * facing * level * reflectance, 1.5);
    }
  }
}

void IrRenderer::render(const IrScene& scene, cv::Mat& out) {
  const perception::Intrinsics& k = camera_.intrinsics();
  accum_.create(k.height, k.width, CV_32FC1);
  accum_.setTo(scene.background);
  if (scene.silhouettes != nullptr && !scene.silhouettes->empty()) {
    cv::Mat level;
    scene.silhouettes->convertTo(level, CV_32F);
    level.copyTo(accum_, *scene.silhouettes);
  }
  if (scene.beacon_visible) {
    beacon(scene.beacon_in_base, scene.hidden, scene.apex_level, scene.floor_reflections,
           scene.floor_reflectance);
  }
  for (const IrScene::OtherBeacon& o : scene.other_beacons)
    beacon(o.pose, o.hidden, o.apex_level, scene.floor_reflections, scene.floor_reflectance);
  for (const Eigen::Vector3d& lamp : scene.lamps) blob(accum_, lamp, kLampRadiusM, 2000.0, 3.0);
  for (const Eigen::Vector3d& src : scene.point_sources) blob(accum_, src, kLedRadiusM, kLedPeak, 1.0);
  if (scene.noise_sigma > 0) {
    noise_.create(k.height, k.width, CV_32FC1);
    cv::randn(noise_, 0.0, scene.noise_sigma);
    accum_ += noise_;
  }
  accum_.convertTo(out, CV_8UC1);  // saturates: blooming LEDs clip at 255
}

}  // namespace followd::sim
