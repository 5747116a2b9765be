// SPDX-License-Identifier: Apache-2.0
// ArUco markers through the fisheye camera model.
#include "perception/aruco_detector.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace followd::perception {

cv::aruco::PREDEFINED_DICTIONARY_NAME to_opencv(ArucoDictionary d) {
  static_assert(static_cast<int>(ArucoDictionary::k4x4_50) == cv::aruco::DICT_4X4_50);
  static_assert(static_cast<int>(ArucoDictionary::k6x6_250) == cv::aruco::DICT_6X6_250);
  static_assert(static_cast<int>(ArucoDictionary::k7x7_1000) == cv::aruco::DICT_7X7_1000);
  static_assert(static_cast<int>(ArucoDictionary::kOriginal) == cv::aruco::DICT_ARUCO_ORIGINAL);
  return static_cast<cv::aruco::PREDEFINED_DICTIONARY_NAME>(d);
}

ArucoDetector::ArucoDetector(const ArucoConfig& config, const CameraModel& camera, bool any_id)
    : camera_(camera), any_id_(any_id) {
  // Detection runs in its camera's thread; OpenCV's own worker pool would compete with the other camera and
  // the control loop on a four-core board, and makes the per-frame cost unpredictable.
  cv::setNumThreads(0);
  set_config(config);
}

void ArucoDetector::set_config(const ArucoConfig& config) {
  // The same dictionary and marker: OpenCV's detector stays as it is, and so does the last marker's size.
  const bool same = dictionary_ && config.dictionary == config_.dictionary &&
                    config.marker_id == config_.marker_id &&
                    config.marker_length_m == config_.marker_length_m && config.aruco3 == config_.aruco3;
  config_ = config;
  if (same) return;
  dictionary_ = cv::aruco::getPredefinedDictionary(to_opencv(config.dictionary));
  params_ = cv::aruco::DetectorParameters::create();
  params_->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  if (config.aruco3) {
    // ArUco3 loses small markers at 640x480 with its default canonical size; keep it small.
    params_->useAruco3Detection = true;
    params_->minSideLengthCanonicalImg = 16;
  }
  sized_params_ = cv::makePtr<cv::aruco::DetectorParameters>(*params_);
  one_params_ = cv::makePtr<cv::aruco::DetectorParameters>(*params_);
  // The marker's corners in its own frame, in OpenCV's order (for the pose of each one found).
  const auto half = static_cast<float>(config.marker_length_m / 2);
  object_ = {cv::Point3f(-half, half, 0), cv::Point3f(half, half, 0), cv::Point3f(half, -half, 0),
             cv::Point3f(-half, -half, 0)};
  // The coarse look finds squares, read at full resolution: small ones too (a marker's side from 2 % of the
  // half frame's width, against 3 %, and its outline approximated to 6 % of it, against 3 %), at the two
  // smaller of OpenCV's three thresholds, and unrefined (the full-resolution read refines what it reads).
  // Measured on rendered markers at 1-5 m and -60 to 45 degrees, it then finds every marker the whole
  // frame's search finds (tests/unit/perception/aruco_test.cpp).
  coarse_params_ = cv::makePtr<cv::aruco::DetectorParameters>(*params_);
  coarse_params_->cornerRefinementMethod = cv::aruco::CORNER_REFINE_NONE;
  coarse_params_->minMarkerPerimeterRate = 0.02;
  coarse_params_->polygonalApproxAccuracyRate = 0.06;
  coarse_params_->adaptiveThreshWinSizeMax = 13;
  module_px_ = 0;
}

void ArucoDetector::note_found(const std::vector<MarkerDetection>& out) {
  module_px_ = 0;
  if (out.empty()) return;
  // The window's threshold is sized on the configured marker where it is among those found.
  const MarkerDetection* m = &out[0];
  for (const MarkerDetection& d : out) {
    if (d.id == config_.marker_id) {
      m = &d;
      break;
    }
  }
  module_px_ = module_px_of(*m);
}

double ArucoDetector::module_px_of(const MarkerDetection& m) const {
  double side = 0;
  for (std::size_t c = 0; c < 4; ++c) side += cv::norm(m.corners_px[c] - m.corners_px[(c + 1) % 4]);
  return side / 4 / (dictionary_->markerSize + 2);
}

int ArucoDetector::search(const cv::Mat& gray, const cv::Rect& area, double module_px,
                          std::vector<MarkerDetection>& out) {
  if (gray.empty() || gray.type() != CV_8UC1) return 0;
  const cv::Rect a = area & cv::Rect(0, 0, gray.cols, gray.rows);
  if (a.area() <= 0) return 0;
  bool sized = false;
  const int n = detect_window(gray, a, module_px, more_, sized);
  out.insert(out.end(), more_.begin(), more_.end());
  return n;
}

int ArucoDetector::detect_window(const cv::Mat& gray, const cv::Rect& area, double module_px,
                                 std::vector<MarkerDetection>& out, bool& sized) {
  sized = false;
  if (module_px > 0) {
    // An odd window about one module wide: the border and the bits stand out of the mean around them.
    const int w = std::clamp(2 * static_cast<int>(std::lround(module_px / 2)) + 1, 3, 23);
    sized_params_->adaptiveThreshWinSizeMin = sized_params_->adaptiveThreshWinSizeMax = w;
    const int n = detect_in(gray, area, sized_params_, out);
    if (n > 0) return sized = true, n;
  }
  // Then OpenCV's three thresholds in the window.
  return detect_in(gray, area, params_, out);
}

int ArucoDetector::detect(const cv::Mat& gray, const cv::Rect& roi, std::vector<MarkerDetection>& out,
                          bool fallback) {
  out.clear();
  used_roi_ = used_sized_ = false;
  if (gray.empty() || gray.type() != CV_8UC1) return 0;
  const cv::Rect frame(0, 0, gray.cols, gray.rows);
  const cv::Rect area = roi & frame;
  if (area.area() > 0) {
    used_roi_ = true;
    // When the window holds none either, the whole frame.
    if (detect_window(gray, area, module_px_, out, used_sized_) == 0 && fallback) used_roi_ = false;
  }
  if (!used_roi_) {
    const cv::Rect whole = search_area_ & frame;
    detect_in(gray, whole.area() > 0 ? whole : frame, params_, out);
  }
  note_found(out);
  return static_cast<int>(out.size());
}

int ArucoDetector::detect_in(const cv::Mat& gray, const cv::Rect& area,
                             const cv::Ptr<cv::aruco::DetectorParameters>& params,
                             std::vector<MarkerDetection>& out) {
  out.clear();
  cv::aruco::detectMarkers(gray(area), dictionary_, corners_, ids_, params, rejected_);
  rejected_origin_ = cv::Point2f(static_cast<float>(area.x), static_cast<float>(area.y));
  for (std::size_t m = 0; m < ids_.size(); ++m) {
    if (!any_id_ && ids_[m] != config_.marker_id) continue;  // another marker is never the person
    std::array<cv::Point2f, 4> corners;
    for (std::size_t c = 0; c < 4; ++c)
      corners[c] = corners_[m][c] + cv::Point2f(static_cast<float>(area.x), static_cast<float>(area.y));
    MarkerDetection d;
    if (solve(ids_[m], corners, d)) out.push_back(d);
  }
  return static_cast<int>(out.size());
}

std::size_t ArucoDetector::threshold_count() const {
  const int span = params_->adaptiveThreshWinSizeMax - params_->adaptiveThreshWinSizeMin;
  return static_cast<std::size_t>(std::max(0, span) / std::max(1, params_->adaptiveThreshWinSizeStep)) + 1;
}

int ArucoDetector::search_threshold(const cv::Mat& gray, const cv::Rect& area, std::size_t k,
                                    std::vector<MarkerDetection>& out) {
  if (gray.empty() || gray.type() != CV_8UC1) return 0;
  const cv::Rect a = area & cv::Rect(0, 0, gray.cols, gray.rows);
  if (a.area() <= 0) return 0;
  const int w = params_->adaptiveThreshWinSizeMin +
                static_cast<int>(k % threshold_count()) * params_->adaptiveThreshWinSizeStep;
  one_params_->adaptiveThreshWinSizeMin = one_params_->adaptiveThreshWinSizeMax = w;
  const int n = detect_in(gray, a, one_params_, more_);
  out.insert(out.end(), more_.begin(), more_.end());
  return n;
}

int ArucoDetector::search_coarse(const cv::Mat& gray, std::vector<MarkerDetection>& out) {
  out.clear();
  if (gray.empty() || gray.type() != CV_8UC1) return 0;
  const cv::Rect frame(0, 0, gray.cols, gray.rows);
  cv::resize(gray, half_, cv::Size(gray.cols / 2, gray.rows / 2), 0, 0, cv::INTER_AREA);
  cv::aruco::detectMarkers(half_, dictionary_, corners_, ids_, coarse_params_, rejected_);
  // Every square the look found, read or not, is read again at full resolution in a window of its own: a
  // marker too small to read at half resolution is still a square there. A half-resolution pixel (i, j)
  // covers the frame's (2i, 2j) to (2i + 1, 2j + 1).
  boxes_.clear();
  auto add = [&](const std::vector<cv::Point2f>& quad) {
    const cv::Rect2f r = cv::boundingRect(quad);
    const float m = 4 + 0.25f * std::max(r.width, r.height);
    cv::Rect box(
        cv::Point(static_cast<int>(std::floor(2 * (r.x - m))), static_cast<int>(std::floor(2 * (r.y - m)))),
        cv::Point(static_cast<int>(std::ceil(2 * (r.x + r.width + m))) + 1,
                  static_cast<int>(std::ceil(2 * (r.y + r.height + m))) + 1));
    box &= frame;
    for (cv::Rect& b : boxes_) {
      if ((b & box).area() > 0) {
        b |= box;
        return;
      }
    }
    boxes_.push_back(box);
  };
  for (const auto& q : corners_) add(q);
  for (const auto& q : rejected_) add(q);
  // A busy scene's many squares: one search of the area that holds them all (each search has a cost of its
  // own beside its pixels').
  if (boxes_.size() > kCoarseWindows) {
    cv::Rect all = boxes_[0];
    for (const cv::Rect& b : boxes_) all |= b;
    boxes_.assign(1, all);
  }
  for (const cv::Rect& b : boxes_) {
    detect_in(gray, b, params_, more_);
    // (A window grown by a merge may overlap another: a marker in both is one.)
    for (const MarkerDetection& d : more_) {
      if (std::none_of(out.begin(), out.end(), [&](const MarkerDetection& e) { return same_marker(e, d); }))
        out.push_back(d);
    }
  }
  return static_cast<int>(out.size());
}

bool ArucoDetector::solve(int id, const std::array<cv::Point2f, 4>& corners, MarkerDetection& d) const {
  d.id = id;
  d.corners_px = corners;
  std::array<cv::Point2f, 4> normalised;
  for (std::size_t c = 0; c < 4; ++c) {
    const Eigen::Vector3d ray = camera_.unproject({corners[c].x, corners[c].y});
    if (ray.z() <= 0.05) return false;  // a corner beyond 87°: no pinhole pose for it
    normalised[c] = {static_cast<float>(ray.x() / ray.z()), static_cast<float>(ray.y() / ray.z())};
  }
  cv::Mat rvec, tvec;
  if (!cv::solvePnP(object_, normalised, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvec, tvec, false,
                    cv::SOLVEPNP_IPPE_SQUARE)) {
    return false;
  }
  cv::Mat r;
  cv::Rodrigues(rvec, r);
  for (int i = 0; i < 3; ++i) {
    d.t_cam(i) = tvec.at<double>(i);
    for (int k = 0; k < 3; ++k) d.rotation(i, k) = r.at<double>(i, k);
  }
  double sq = 0;
  for (std::size_t c = 0; c < 4; ++c) {
    const Eigen::Vector3d p = d.rotation * Eigen::Vector3d(object_[c].x, object_[c].y, 0) + d.t_cam;
    Eigen::Vector2d px;
    if (camera_.project(p, px)) sq += (px - Eigen::Vector2d(corners[c].x, corners[c].y)).squaredNorm();
  }
  d.reprojection_px = std::sqrt(sq / 4);
  return true;
}

bool same_marker(const MarkerDetection& a, const MarkerDetection& b) {
  return a.id == b.id && cv::norm(a.corners_px[0] - b.corners_px[0]) < 2;
}

bool is_worn_height(const CameraModel& camera, const MarkerDetection& m, const ArucoConfig& config) {
  const double z = (camera.base_from_camera() * m.t_cam).z();
  return z >= config.min_height_m && z <= config.max_height_m;
}

cv::Rect worn_rows(const CameraModel& camera, const ArucoConfig& config, int margin_px) {
  // A corner lies half the marker's diagonal from its centre.
  const double corner_m = config.marker_length_m / std::sqrt(2.0);
  return camera.rows_between(config.min_height_m - corner_m, config.max_height_m + corner_m, kNearestMarkerM,
                             margin_px);
}

}  // namespace followd::perception
