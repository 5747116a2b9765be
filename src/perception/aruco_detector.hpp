// SPDX-License-Identifier: Apache-2.0
// The ArUco detector: OpenCV's contrib cv::aruco with the configured dictionary; the pose of each marker from
// its corners undistorted through the camera model (IPPE for squares), so the fisheye's edges do not bend it.
// Follows only the configured id unless asked for every marker. Thread-bound (one per camera thread).
#pragma once

#include <array>
#include <opencv2/aruco.hpp>
#include <vector>

#include "core/config.hpp"
#include "perception/camera_model.hpp"

namespace followd::perception {

struct MarkerDetection {
  int id = -1;
  std::array<cv::Point2f, 4> corners_px;  // OpenCV's order: top-left, top-right, bottom-right, bottom-left
  Eigen::Vector3d t_cam = Eigen::Vector3d::Zero();  // marker centre in the optical frame
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  double reprojection_px = 0;
};

/// OpenCV's dictionary of the config's choice.
cv::aruco::PREDEFINED_DICTIONARY_NAME to_opencv(ArucoDictionary d);

/// The same marker found twice (in two windows of one frame): its id, and its first corner within 2 px.
bool same_marker(const MarkerDetection& a, const MarkerDetection& b);
/// The marker's centre is where a marker is worn: between aruco.min_height_m and max_height_m above the
/// floor (the base frame's z = 0).
bool is_worn_height(const CameraModel& camera, const MarkerDetection& m, const ArucoConfig& config);
/// The nearest a worn marker comes to the camera, along the floor, and still lies whole in view.
inline constexpr double kNearestMarkerM = 0.3;
/// The rows of the image where a marker worn between aruco.min_height_m and max_height_m can be seen (its
/// corners, turned any way, at any range from kNearestMarkerM on), widened by `margin_px`.
cv::Rect worn_rows(const CameraModel& camera, const ArucoConfig& config, int margin_px);

class ArucoDetector {
 public:
  /// `any_id`: report every marker, not only config.marker_id.
  ArucoDetector(const ArucoConfig& config, const CameraModel& camera, bool any_id = false);
  ArucoDetector(const ArucoConfig&, CameraModel&&, bool = false) = delete;  // it keeps a reference
  /// Detects in an 8-bit grey frame; `roi` (if not empty) is searched first, and the whole frame (its search
  /// area, where set) when it holds none (unless `fallback` is false: only the roi's pixels need be valid).
  int detect(const cv::Mat& gray, const cv::Rect& roi, std::vector<MarkerDetection>& out,
             bool fallback = true);
  bool used_roi() const { return used_roi_; }
  /// Searches `area` alone and appends what it finds to `out`, leaving the tracking state (the last marker's
  /// size, used_roi) as it was: a band of the frame or another wearer's window on a tracked frame. With
  /// `module_px` > 0 (the marker's side over its modules, as module_px_of gives) one adaptive threshold
  /// sized to it first, OpenCV's three when that finds none.
  int search(const cv::Mat& gray, const cv::Rect& area, double module_px, std::vector<MarkerDetection>& out);
  /// The whole frame searched coarsely: OpenCV's detector looks at it at half resolution (the pixels averaged
  /// two by two: a quarter of them to threshold, at two thresholds rather than three), and every square that
  /// look finds, read as a marker or not, is read at full resolution in a window of its own (more than
  /// kCoarseWindows of them: in one window that holds them all). Leaves the tracking state as it was.
  static constexpr std::size_t kCoarseWindows = 2;
  int search_coarse(const cv::Mat& gray, std::vector<MarkerDetection>& out);
  /// Searches `area` at one of OpenCV's adaptive thresholds alone (the `k`th of threshold_count(), from the
  /// smallest window) and appends what it finds to `out`, leaving the tracking state as it was: one part of
  /// a whole search spread over frames.
  int search_threshold(const cv::Mat& gray, const cv::Rect& area, std::size_t k,
                       std::vector<MarkerDetection>& out);
  /// How many adaptive thresholds OpenCV's detector uses (adaptiveThreshWinSizeMin to Max by Step).
  std::size_t threshold_count() const;
  /// The part of the frame a whole search looks at (empty, the default: all of it).
  void set_search_area(const cv::Rect& area) { search_area_ = area; }
  /// A detection's side over its modules (bits and border) in this dictionary.
  double module_px_of(const MarkerDetection& m) const;
  /// The last detection came from the window's one threshold sized to the marker found before.
  bool used_sized() const { return used_sized_; }
  /// Takes a reloaded config (a new dictionary or marker allocates: dictionary and parameters are rebuilt,
  /// between frames only).
  void set_config(const ArucoConfig& config);
  const ArucoConfig& config() const { return config_; }
  /// The last search's candidate squares that decoded to no marker (OpenCV's rejected candidates), in the
  /// searched area's pixels: add rejected_origin() for the frame's.
  const std::vector<std::vector<cv::Point2f>>& rejected() const { return rejected_; }
  cv::Point2f rejected_origin() const { return rejected_origin_; }

 private:
  int detect_in(const cv::Mat& gray, const cv::Rect& area,
                const cv::Ptr<cv::aruco::DetectorParameters>& params, std::vector<MarkerDetection>& out);
  void note_found(const std::vector<MarkerDetection>& out);
  // A marker's pose from its corners in the frame (false: no pose for them).
  bool solve(int id, const std::array<cv::Point2f, 4>& corners, MarkerDetection& d) const;
  // A window: one adaptive threshold sized to `module_px` first (when > 0; `sized` says it found some), then
  // OpenCV's three.
  int detect_window(const cv::Mat& gray, const cv::Rect& area, double module_px,
                    std::vector<MarkerDetection>& out, bool& sized);
  ArucoConfig config_;
  const CameraModel& camera_;
  bool any_id_;
  cv::Ptr<cv::aruco::Dictionary> dictionary_;
  cv::Ptr<cv::aruco::DetectorParameters> params_;
  // A window around a marker found in the frame before: one adaptive threshold sized to that marker's modules
  // instead of OpenCV's three (3, 13 and 23 px, for a marker of any size), the three when it finds none.
  cv::Ptr<cv::aruco::DetectorParameters> sized_params_;
  cv::Ptr<cv::aruco::DetectorParameters> one_params_;     // search_threshold()'s one window size
  cv::Ptr<cv::aruco::DetectorParameters> coarse_params_;  // search_coarse()'s look at half resolution
  double module_px_ = 0;  // the last marker's side over its modules (bits and border); 0: none found
  std::vector<std::vector<cv::Point2f>> corners_, rejected_;
  std::vector<int> ids_;
  cv::Rect search_area_;
  std::vector<MarkerDetection> more_;  // search()'s, before they are appended
  cv::Mat half_;                       // search_coarse()'s frame at half resolution
  std::vector<cv::Rect> boxes_;        // ...the windows it searches at full resolution
  std::array<cv::Point3f, 4> object_;  // the marker's corners in its own frame (marker_length_m)
  cv::Point2f rejected_origin_;
  bool used_roi_ = false, used_sized_ = false;
};

}  // namespace followd::perception
