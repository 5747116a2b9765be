// SPDX-License-Identifier: Apache-2.0
// The paper's IR-beacon detector: threshold → contours → polygon approximation → minimum enclosing circles →
// triples of circles that pass its five constraints → Newton pose per candidate triangle. Candidates are
// scored; the best pass with a quality, each with every pose solution the triangle admits. A region of
// interest around a predicted beacon is searched first when given. Thread-bound (one per camera thread);
// buffers are reused.
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "core/config.hpp"
#include "perception/beacon_pose.hpp"
#include "perception/camera_model.hpp"

namespace followd::perception {

struct Blob {
  cv::Point2f centre;
  float radius;
};

struct BeaconDetection {
  std::array<cv::Point2f, 3> points_px;  // apex, base left, base right
  std::array<PoseSolution, kMaxPoseSolutions> poses;
  int pose_count = 0;
  double reprojection_px = 0;  // of the best pose
  double quality = 0;          // 0..1
  // False: a coded beacon with its apex LED dark (beacon.blink_period_s > 0): its two base LEDs, level and
  // as far apart as the beacon's width makes them at some range, the apex's place above them dark. One
  // pose (the puck upright, facing the camera), points_px[0] where the apex would be.
  bool apex_lit = true;
};

struct IrStats {
  int blobs = 0;
  int triangles_tested = 0;
  int triangles_passed = 0;
  bool used_roi = false;
};

/// What became of a triple of blobs: the constraint that rejected it, in the order they are tested, or the
/// pose stage's verdict.
enum class TriangleVerdict : std::uint8_t {
  kSideDifference,  // 1: the legs from the apex differ
  kSideLength,      // 3: a side longer than max_side_px or shorter than min_side_px
  kPixelTest,       // 4, 5: a side's midpoint or the centre fails the pixel test
  kNoPose,          // no pose within max_reprojection_px (or none upright)
  kNotSolved,       // passed, but more candidates than the solver is given
  kDetected,        // a beacon
};
const char* triangle_verdict_name(TriangleVerdict v);

struct TriangleCandidate {
  std::array<cv::Point2f, 3> points_px;  // apex, and the two others
  TriangleVerdict verdict;
};

/// What the detector looked at in one frame, for a person tuning it (followd view). Filled only when set.
struct IrDebug {
  std::vector<Blob> rejected_blobs;  // 2: larger than max_blob_radius_px
  std::vector<TriangleCandidate> triangles;
  std::size_t max_triangles = 256;  // the rest are counted in stats, not kept
  void clear() {
    rejected_blobs.clear();
    triangles.clear();
  }
};

class IrBeaconDetector {
 public:
  /// The most detections one search returns (triangles solved, and a coded beacon's pairs).
  static constexpr std::size_t kMaxDetections = 11;
  IrBeaconDetector(const BeaconConfig& config, const CameraModel& camera);
  IrBeaconDetector(const BeaconConfig&, CameraModel&&) = delete;  // it keeps a reference
  void set_config(const BeaconConfig& config);
  /// Detects beacons in an 8-bit grey frame; `roi` (if not empty) is searched first, and the whole frame (its
  /// search area, where set) when it holds none (unless `fallback` is false: only the roi's pixels need be
  /// valid). Results best first.
  int detect(const cv::Mat& gray, const cv::Rect& roi, std::vector<BeaconDetection>& out,
             bool fallback = true);
  /// With a prior pose (the tracked beacon, optical frame): warm-started solves (the prior's solution and its
  /// mirror twin) instead of the cold starts (`warm_start` false: cold starts still), and of the triangles
  /// that share a blob the one that agrees with it is the beacon (drop_ghosts).
  void set_prior(const PoseSolution* prior, bool warm_start = true);
  /// The part of the frame a whole search looks at (empty, the default: all of it).
  void set_search_area(const cv::Rect& area) { search_area_ = area; }
  const IrStats& stats() const { return stats_; }
  const std::vector<Blob>& blobs() const { return blobs_; }
  /// Whether the camera's mount is known, so that a beacon solved outside the heights it is worn at is taken
  /// for a ghost or the LEDs' reflection in the floor, and dropped (default). Without a mount (`followd
  /// detect` on an image) the floor is nowhere in particular, and nothing is dropped for it.
  void set_floor_known(bool known) { floor_known_ = known; }
  /// Records what each frame's search looked at into `debug` (null: nothing recorded, the default).
  void set_debug(IrDebug* debug) { debug_ = debug; }

 private:
  int detect_in(const cv::Mat& gray, const cv::Rect& area, std::vector<BeaconDetection>& out);
  void find_dark_apex(const cv::Mat& gray, const cv::Rect& area, std::vector<BeaconDetection>& out);
  bool pixel_test(const cv::Mat& gray, cv::Point2f p, std::int64_t threshold) const;
  cv::Point2f refine(const cv::Mat& gray, std::size_t index) const;
  BeaconConfig config_;
  const CameraModel& camera_;
  bool floor_known_ = true;
  cv::Rect search_area_;
  NewtonPoseSolver solver_;
  cv::Mat binary_;
  std::vector<std::vector<cv::Point>> contours_;
  std::vector<cv::Point> polygon_;
  std::vector<Blob> blobs_;
  std::vector<cv::Point2f> refined_;
  struct Triangle {
    int apex, left, right;
    double score;
  };
  std::vector<Triangle> triangles_;
  std::vector<std::uint8_t> in_beacon_;  // per blob: in a pair reported already
  struct DarkPair {
    BeaconDetection d;
    std::uint8_t j, k;  // its blobs
  };
  std::vector<DarkPair> pairs_;  // the pairs that pass, before each blob is given to one
  void note(int a, int j, int k, TriangleVerdict v);
  IrDebug* debug_ = nullptr;
  bool have_prior_ = false, warm_start_ = false;
  PoseSolution prior_;
  IrStats stats_;
};

/// The beacon's up axis in the base frame is up (not a reflection in the floor).
bool is_upright(const CameraModel& camera, const PoseSolution& pose);
/// The pose's centre is where a beacon is worn: between beacon.min_height_m and max_height_m above the
/// floor (the base frame's z = 0). Below are the LEDs' mirror image in a shiny floor (which an upright
/// solution of its flipped triangle can still match), and the ghosts: a triangle of a beacon's LEDs and
/// another light is larger than the beacon's own, so it solves nearer along the same rays, and lower.
bool is_worn_height(const CameraModel& camera, const PoseSolution& pose, const BeaconConfig& config);
/// The rows of the image where a beacon worn between beacon.min_height_m and max_height_m can be seen: at any
/// range from kNearestWornM on, any bearing the lens sees, tilted as far as is_upright allows, widened by
/// `margin_px`; the whole frame's width. A beacon whose LEDs lie outside is not at a worn height
/// (is_worn_height), so the whole-frame search looks there only. Empty when the lens sees no such place.
cv::Rect worn_rows(const CameraModel& camera, const BeaconConfig& config, int margin_px);
/// The nearest a worn beacon comes to the camera, along the floor.
inline constexpr double kNearestWornM = 0.2;
/// Whether two detections have an image point (a blob) in common.
bool shares_blob(const BeaconDetection& a, const BeaconDetection& b);
/// The one rule for beacons that share LEDs, applied to found[from..]: each blob is one beacon's, so of the
/// detections that share one only the first is kept: one whose pose agrees with `prior` (the tracked
/// beacon's, when given), else the best. The rest (ghosts: a beacon's LEDs and another light's, or another
/// beacon's) are erased, and the kept are left best first. Returns how many were dropped. No allocation.
std::size_t drop_ghosts(std::vector<BeaconDetection>& found, std::size_t from, const PoseSolution* prior);

}  // namespace followd::perception
