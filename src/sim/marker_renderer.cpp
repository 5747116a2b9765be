// SPDX-License-Identifier: Apache-2.0
// Planar marker rendering through the fisheye model.
#include "sim/marker_renderer.hpp"

#include <cmath>
#include <limits>
#include <mutex>
#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>

#include "sim/sensor_noise.hpp"

namespace followd::sim {

namespace {

// One sheet as the camera sees it, with the cone of rays that can meet it (the rest skip the intersection).
struct PlacedSheet {
  const cv::Mat* texture;
  double width_m, height_m;
  Eigen::Isometry3d plane_from_cam;
  Eigen::Vector3d normal, origin;
  Eigen::Vector3d direction;  // unit, camera to the sheet's centre
  double min_cos;             // rays farther than this from `direction` miss the sheet
};

}  // namespace

void render_sheets(const perception::CameraModel& camera, const std::vector<Sheet>& sheets, double background,
                   double noise_sigma, cv::Mat& out, const std::vector<Eigen::Vector3f>* rays, cv::Mat* depth,
                   const cv::Mat* occluder_depth, const cv::Mat* occluder_shade) {
  const bool occluders = occluder_depth != nullptr && occluder_shade != nullptr && !occluder_depth->empty();
  const perception::Intrinsics& k = camera.intrinsics();
  std::vector<PlacedSheet> placed;
  placed.reserve(sheets.size());
  const cv::Rect full(0, 0, k.width, k.height);
  cv::Rect region;  // where any sheet may show
  for (const Sheet& sheet : sheets) {
    if (sheet.texture == nullptr || sheet.texture->empty()) continue;
    const Eigen::Isometry3d cam_from_plane = camera.base_from_camera().inverse() * sheet.pose_in_base;
    const Eigen::Vector3d origin = cam_from_plane.translation();
    const double distance = origin.norm();
    const double radius = 0.5 * std::hypot(sheet.width_m, sheet.height_m);
    // Inside the sheet's bounding sphere every ray may meet it; outside, only those within its cone.
    const double min_cos =
        distance <= radius ? -1.0 : std::sqrt(1.0 - (radius * radius) / (distance * distance));
    placed.push_back({sheet.texture, sheet.width_m, sheet.height_m, cam_from_plane.inverse(),
                      cam_from_plane.linear().col(2), origin, distance > 0 ? origin / distance : origin,
                      min_cos});
    // The pixels it can cover: the box around its projected border (the whole frame when part of it lies
    // where the lens cannot see).
    constexpr int kEdgeSamples = 16;
    constexpr int kMarginPx = 3;
    cv::Rect box;
    bool bounded = true;
    int visible_samples = 0;
    for (int e = 0; e < 4; ++e) {
      for (int i = 0; i < kEdgeSamples; ++i) {
        const double f = static_cast<double>(i) / kEdgeSamples - 0.5;
        const double u = e == 0 ? f : e == 1 ? 0.5 : e == 2 ? -f : -0.5;
        const double v = e == 0 ? -0.5 : e == 1 ? f : e == 2 ? 0.5 : -f;
        Eigen::Vector2d px;
        if (!camera.project(cam_from_plane * Eigen::Vector3d(u * sheet.width_m, v * sheet.height_m, 0), px)) {
          bounded = false;
          continue;
        }
        ++visible_samples;
        const cv::Rect at(static_cast<int>(std::floor(px.x())) - kMarginPx,
                          static_cast<int>(std::floor(px.y())) - kMarginPx, 2 * kMarginPx + 1,
                          2 * kMarginPx + 1);
        box = box.empty() ? at : (box | at);
      }
    }
    // No border point in view: the sheet lies wholly outside the lens's cone (the complement of a cone wider
    // than a hemisphere is convex), so there is nothing to trace.
    if (visible_samples == 0) {
      placed.pop_back();
      continue;
    }
    region = bounded ? (region.empty() ? box : (region | box)) : full;
  }
  region &= full;
  // The background everywhere, then the sheets' pixels traced.
  out.create(k.height, k.width, CV_8UC1);
  const cv::Mat noise = noise_window(k.width, k.height, noise_sigma);
  noise.convertTo(out, CV_8U, 1.0, background);
  if (depth != nullptr) {
    depth->create(k.height, k.width, CV_32FC1);
    depth->setTo(std::numeric_limits<float>::infinity());
  }
  if (occluders) {
    // Bodies and walls over the background everywhere; inside the sheets' region the tracing below decides.
    cv::Mat shaded;
    cv::add(noise, *occluder_shade, shaded, cv::noArray(), CV_32F);
    cv::Mat mask = *occluder_shade > 0;
    cv::Mat shaded8;
    shaded.convertTo(shaded8, CV_8U);
    shaded8.copyTo(out, mask);
    if (depth != nullptr) occluder_depth->copyTo(*depth);
  }
  for (int y = region.y; y < region.y + region.height; ++y) {
    std::uint8_t* row = out.ptr<std::uint8_t>(y);
    const float* n = noise.ptr<float>(y);
    float* z = depth != nullptr ? depth->ptr<float>(y) : nullptr;
    const float* oz = occluders ? occluder_depth->ptr<float>(y) : nullptr;
    const std::uint8_t* os = occluders ? occluder_shade->ptr<std::uint8_t>(y) : nullptr;
    for (int x = region.x; x < region.x + region.width; ++x) {
      double v = background;
      const Eigen::Vector3d ray =
          rays != nullptr ? Eigen::Vector3d((*rays)[static_cast<std::size_t>(y * k.width + x)].cast<double>())
                          : camera.unproject({x, y});
      double nearest = std::numeric_limits<double>::infinity();
      if (oz != nullptr && os[x] > 0) nearest = oz[x], v = os[x];
      for (const PlacedSheet& p : placed) {
        if (ray.dot(p.direction) < p.min_cos) continue;
        const double denom = ray.dot(p.normal);
        if (std::abs(denom) <= 1e-9) continue;
        const double s = p.origin.dot(p.normal) / denom;
        if (s <= 0 || s >= nearest) continue;
        const Eigen::Vector3d local = p.plane_from_cam * (ray * s);
        const double u = (local.x() / p.width_m + 0.5) * p.texture->cols,
                     w = (0.5 - local.y() / p.height_m) * p.texture->rows;
        if (u >= 0 && w >= 0 && u < p.texture->cols && w < p.texture->rows) {
          v = p.texture->at<std::uint8_t>(static_cast<int>(w), static_cast<int>(u));
          nearest = s;
        }
      }
      row[x] = cv::saturate_cast<std::uint8_t>(v + n[x]);
      if (z != nullptr) z[x] = static_cast<float>(nearest);
    }
  }
}

void render_texture(const perception::CameraModel& camera, const cv::Mat& texture, double width_m,
                    double height_m, const Eigen::Isometry3d& pose_in_base, double background,
                    double noise_sigma, cv::Mat& out, const std::vector<Eigen::Vector3f>* rays) {
  render_sheets(camera, {Sheet{&texture, width_m, height_m, pose_in_base}}, background, noise_sigma, out,
                rays);
}

std::shared_ptr<const std::vector<Eigen::Vector3f>> shared_pixel_rays(const perception::CameraModel& camera) {
  static std::mutex mutex;
  static std::vector<std::pair<perception::Intrinsics, std::weak_ptr<const std::vector<Eigen::Vector3f>>>>
      tables;
  const perception::Intrinsics& k = camera.intrinsics();
  auto same = [&](const perception::Intrinsics& o) {
    return o.width == k.width && o.height == k.height && o.fx == k.fx && o.fy == k.fy && o.cx == k.cx &&
           o.cy == k.cy && o.model == k.model && o.d == k.d;
  };
  const std::lock_guard<std::mutex> lock(mutex);
  std::erase_if(tables, [](const auto& t) { return t.second.expired(); });
  for (const auto& [lens, table] : tables) {
    if (same(lens)) {
      if (auto shared = table.lock()) return shared;
    }
  }
  auto made = std::make_shared<const std::vector<Eigen::Vector3f>>(pixel_rays(camera));
  tables.emplace_back(k, made);
  return made;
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

namespace {

// The printed sheet: the marker (OpenCV's drawing, black on white) with a white border a quarter of its side.
cv::Mat printed_marker(const cv::Ptr<cv::aruco::Dictionary>& dictionary, int id) {
  constexpr int kMarkerPx = 240, kBorderPx = kMarkerPx / 4;
  cv::Mat marker;
  cv::aruco::drawMarker(dictionary, id, kMarkerPx, marker, 1);
  cv::Mat sheet(kMarkerPx + 2 * kBorderPx, kMarkerPx + 2 * kBorderPx, CV_8UC1, cv::Scalar(235));
  cv::Mat dark = marker * (215.0 / 255.0) + 20.0;  // black ink is not perfectly black
  dark.copyTo(sheet(cv::Rect(kBorderPx, kBorderPx, kMarkerPx, kMarkerPx)));
  return sheet;
}

}  // namespace

void render_marker(const perception::CameraModel& camera, const MarkerScene& scene, cv::Mat& out,
                   const std::vector<Eigen::Vector3f>* rays) {
  const cv::Ptr<cv::aruco::Dictionary> dictionary = cv::aruco::getPredefinedDictionary(scene.dictionary);
  const double side = scene.length_m * 1.5;
  std::vector<cv::Mat> prints;
  prints.reserve(1 + scene.others.size());
  std::vector<Sheet> sheets;
  prints.push_back(printed_marker(dictionary, scene.id));
  sheets.push_back({&prints.back(), side, side, scene.marker_in_base});
  for (const auto& [id, pose] : scene.others) {
    prints.push_back(printed_marker(dictionary, id));
    sheets.push_back({&prints.back(), side, side, pose});
  }
  cv::Mat depth;
  render_sheets(camera, sheets, 150.0, scene.noise_sigma, out, rays, scene.lamps.empty() ? nullptr : &depth,
                scene.occluder_depth, scene.occluder_shade);
  // Lamps: a saturated disc the size of the lamp's shade, blurred into a halo twice as wide, hidden where a
  // nearer sheet stands in front of it.
  constexpr double kShadeRadiusM = 0.12;
  const Eigen::Isometry3d cam_from_base = camera.base_from_camera().inverse();
  for (const Eigen::Vector3d& lamp : scene.lamps) {
    const Eigen::Vector3d p = cam_from_base * lamp;
    Eigen::Vector2d px;
    if (p.norm() < kShadeRadiusM || !camera.project(p, px)) continue;
    const double r = std::max(1.5, camera.focal_px() * kShadeRadiusM / p.norm());
    const int halo = static_cast<int>(std::ceil(3 * r)) + 2;
    const cv::Rect box = cv::Rect(static_cast<int>(px.x()) - halo, static_cast<int>(px.y()) - halo,
                                  2 * halo + 1, 2 * halo + 1) &
                         cv::Rect(0, 0, out.cols, out.rows);
    if (box.empty()) continue;
    cv::Mat glare(box.size(), CV_8UC1, cv::Scalar(0));
    cv::circle(glare, cv::Point(static_cast<int>(px.x()) - box.x, static_cast<int>(px.y()) - box.y),
               static_cast<int>(std::lround(r)), cv::Scalar(255), cv::FILLED, cv::LINE_AA);
    cv::GaussianBlur(glare, glare, cv::Size(), std::max(1.0, r / 2));
    cv::circle(glare, cv::Point(static_cast<int>(px.x()) - box.x, static_cast<int>(px.y()) - box.y),
               static_cast<int>(std::lround(0.8 * r)), cv::Scalar(255), cv::FILLED, cv::LINE_AA);
    const cv::Mat nearer = depth(box) < static_cast<float>(p.norm());
    glare.setTo(0, nearer);
    cv::Mat roi = out(box);
    cv::max(roi, glare, roi);
  }
}

}  // namespace followd::sim
