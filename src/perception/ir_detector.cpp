// SPDX-License-Identifier: Apache-2.0
// The IR-beacon detector.
#include "perception/ir_detector.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace followd::perception {
namespace {

constexpr double kApproxEpsilonPx = 1.0;  // polygon approximation tolerance
constexpr std::size_t kMaxBlobs = 24;     // the brightest candidates kept; the rest is glare
constexpr std::size_t kMaxTrianglesSolved = 4;
constexpr double kMinUprightCos = 0.6;   // the puck's up axis within 53 degrees of upright, as a puck is worn
constexpr std::size_t kMaxDarkApex = 3;  // pairs of base LEDs reported per search
static_assert(2 * kMaxTrianglesSolved + kMaxDarkApex <= IrBeaconDetector::kMaxDetections);
// While tracking, a beacon whose pose lies this near the tracked one's (a person's stride in a frame or
// two, and the pose's own noise) is that beacon.
constexpr double kPriorAgreeM = 0.3;
constexpr double kLevelOfBase = 0.25;  // the base LEDs' elevations differ by at most this part of their angle
constexpr double kLevelSlackRad = 0.01;
constexpr double kApexClearOfBase = 0.25;  // no blob this near (in base lengths) the dark apex's place

double dist(cv::Point2f a, cv::Point2f b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

}  // namespace

bool is_upright(const CameraModel& camera, const PoseSolution& pose) {
  const Eigen::Vector3d up = camera.base_from_camera().linear() * pose.rotation.col(1);
  return up.z() > kMinUprightCos;
}

bool is_worn_height(const CameraModel& camera, const PoseSolution& pose, const BeaconConfig& config) {
  const double z = (camera.base_from_camera() * pose.translation).z();  // the base frame's z = 0: the floor
  return z >= config.min_height_m && z <= config.max_height_m;
}

cv::Rect worn_rows(const CameraModel& camera, const BeaconConfig& config, int margin_px) {
  // An LED lies within the triangle's size of the pose's centre, and upright within the tilt is_upright
  // allows: at most that far above or below the worn heights.
  const double led_m = std::hypot(0.5 * config.width_m, config.height_m);
  return camera.rows_between(config.min_height_m - led_m, config.max_height_m + led_m, kNearestWornM,
                             margin_px);
}

bool shares_blob(const BeaconDetection& a, const BeaconDetection& b) {
  constexpr float kSamePx = 0.5f;
  for (const cv::Point2f& p : a.points_px) {
    for (const cv::Point2f& q : b.points_px) {
      if (std::abs(p.x - q.x) <= kSamePx && std::abs(p.y - q.y) <= kSamePx) return true;
    }
  }
  return false;
}

std::size_t drop_ghosts(std::vector<BeaconDetection>& found, std::size_t from, const PoseSolution* prior) {
  // The beacon's own first: with a prior, those whose pose agrees with it, nearest first (a triangle of its
  // LEDs and another light can score better than the beacon itself, but lies nearer the lens, elsewhere);
  // then the best.
  auto off_prior = [&](const BeaconDetection& d) {
    double nearest = std::numeric_limits<double>::infinity();
    if (prior == nullptr) return nearest;
    for (int i = 0; i < d.pose_count; ++i) {
      nearest =
          std::min(nearest, (d.poses[static_cast<std::size_t>(i)].translation - prior->translation).norm());
    }
    return nearest <= kPriorAgreeM ? nearest : std::numeric_limits<double>::infinity();
  };
  const auto begin = found.begin() + static_cast<std::ptrdiff_t>(from);
  std::sort(begin, found.end(), [&](const BeaconDetection& a, const BeaconDetection& b) {
    const double oa = off_prior(a), ob = off_prior(b);
    return oa != ob ? oa < ob : a.quality > b.quality;
  });
  // Each blob is one beacon's LED: a triangle that borrows one from a beacon kept before it is a ghost.
  std::size_t kept = from;
  for (std::size_t i = from; i < found.size(); ++i) {
    const bool ghost = std::any_of(found.begin(), found.begin() + static_cast<std::ptrdiff_t>(kept),
                                   [&](const BeaconDetection& k) { return shares_blob(found[i], k); });
    if (ghost) continue;
    if (kept != i) found[kept] = found[i];
    ++kept;
  }
  const std::size_t dropped = found.size() - kept;
  found.resize(kept);
  std::sort(begin, found.end(),
            [](const BeaconDetection& a, const BeaconDetection& b) { return a.quality > b.quality; });
  return dropped;
}

IrBeaconDetector::IrBeaconDetector(const BeaconConfig& config, const CameraModel& camera)
    : config_(config),
      camera_(camera),
      solver_({config.width_m, config.height_m}, config.newton_tolerance,
              static_cast<int>(config.newton_max_iterations)) {
  cv::setNumThreads(0);  // detection runs in its camera's thread, without OpenCV's worker pool
  blobs_.reserve(256);
  refined_.reserve(kMaxBlobs);
  triangles_.reserve(1024);
  polygon_.reserve(64);
  in_beacon_.reserve(kMaxBlobs);
  pairs_.reserve(kMaxBlobs * (kMaxBlobs - 1) / 2);
}

void IrBeaconDetector::set_config(const BeaconConfig& config) {
  config_ = config;
  solver_ = NewtonPoseSolver({config.width_m, config.height_m}, config.newton_tolerance,
                             static_cast<int>(config.newton_max_iterations));
}

void IrBeaconDetector::set_prior(const PoseSolution* prior, bool warm_start) {
  have_prior_ = prior != nullptr;
  warm_start_ = have_prior_ && warm_start;
  if (prior) prior_ = *prior;
}

bool IrBeaconDetector::pixel_test(const cv::Mat& gray, cv::Point2f p, std::int64_t threshold) const {
  const int x = std::clamp(static_cast<int>(std::lround(p.x)), 0, gray.cols - 1);
  const int y = std::clamp(static_cast<int>(std::lround(p.y)), 0, gray.rows - 1);
  const int v = gray.at<std::uint8_t>(y, x);
  return config_.pixel_test == PixelTest::kBelow ? v <= threshold : v >= threshold;
}

cv::Point2f IrBeaconDetector::refine(const cv::Mat& gray, std::size_t index) const {
  // The enclosing circle's centre is quantised to the blob's outline; the intensity-weighted centroid of the
  // blob's light is sub-pixel. Its light only: a pixel nearer another blob's centre is that blob's (at a few
  // metres the LEDs' halos touch, and a neighbour's core would pull the centre towards it).
  const Blob& blob = blobs_[index];
  const cv::Point2f centre = blob.centre;
  const int reach = static_cast<int>(std::ceil(blob.radius)) + 2;
  const int cx = static_cast<int>(std::lround(centre.x)), cy = static_cast<int>(std::lround(centre.y));
  const double floor = 0.5 * static_cast<double>(config_.threshold);
  const float near = 2.0f * static_cast<float>(reach) + 1.0f;
  std::array<cv::Point2f, kMaxBlobs> others;
  std::size_t n_others = 0;
  for (std::size_t j = 0; j < blobs_.size() && n_others < others.size(); ++j) {
    if (j != index && std::abs(blobs_[j].centre.x - centre.x) < near &&
        std::abs(blobs_[j].centre.y - centre.y) < near) {
      others[n_others++] = blobs_[j].centre;
    }
  }
  double sw = 0, sx = 0, sy = 0;
  for (int y = std::max(0, cy - reach); y <= std::min(gray.rows - 1, cy + reach); ++y) {
    const std::uint8_t* row = gray.ptr<std::uint8_t>(y);
    for (int x = std::max(0, cx - reach); x <= std::min(gray.cols - 1, cx + reach); ++x) {
      const double w = row[x] - floor;
      if (w <= 0) continue;
      const cv::Point2f p(static_cast<float>(x), static_cast<float>(y));
      const float own = (p.x - centre.x) * (p.x - centre.x) + (p.y - centre.y) * (p.y - centre.y);
      bool theirs = false;
      for (std::size_t j = 0; j < n_others && !theirs; ++j) {
        theirs = (p.x - others[j].x) * (p.x - others[j].x) + (p.y - others[j].y) * (p.y - others[j].y) < own;
      }
      if (theirs) continue;
      sw += w, sx += w * x, sy += w * y;
    }
  }
  return sw > 0 ? cv::Point2f(static_cast<float>(sx / sw), static_cast<float>(sy / sw)) : centre;
}

const char* triangle_verdict_name(TriangleVerdict v) {
  switch (v) {
    case TriangleVerdict::kSideDifference:
      return "legs differ";
    case TriangleVerdict::kSideLength:
      return "side length";
    case TriangleVerdict::kPixelTest:
      return "pixel test";
    case TriangleVerdict::kNoPose:
      return "no pose";
    case TriangleVerdict::kNotSolved:
      return "not solved";
    case TriangleVerdict::kDetected:
      return "beacon";
  }
  return "?";
}

void IrBeaconDetector::note(int a, int j, int k, TriangleVerdict v) {
  if (debug_->triangles.size() >= debug_->max_triangles) return;
  debug_->triangles.push_back(
      {{blobs_[static_cast<std::size_t>(a)].centre, blobs_[static_cast<std::size_t>(j)].centre,
        blobs_[static_cast<std::size_t>(k)].centre},
       v});
}

int IrBeaconDetector::detect(const cv::Mat& gray, const cv::Rect& roi, std::vector<BeaconDetection>& out,
                             bool fallback) {
  out.clear();
  stats_ = {};
  if (debug_) debug_->clear();
  if (gray.empty() || gray.type() != CV_8UC1) return 0;
  const cv::Rect frame(0, 0, gray.cols, gray.rows);
  const cv::Rect area = roi & frame;
  if (area.area() > 0) {
    stats_.used_roi = true;
    if (detect_in(gray, area, out) > 0 || !fallback) return static_cast<int>(out.size());
  }
  stats_.used_roi = false;
  const cv::Rect whole = search_area_ & frame;
  return detect_in(gray, whole.area() > 0 ? whole : frame, out);
}

int IrBeaconDetector::detect_in(const cv::Mat& gray, const cv::Rect& area,
                                std::vector<BeaconDetection>& out) {
  const cv::Mat view = gray(area);
  cv::threshold(view, binary_, static_cast<double>(config_.threshold), 255, cv::THRESH_BINARY);
  cv::findContours(binary_, contours_, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  blobs_.clear();
  const cv::Point2f offset(static_cast<float>(area.x), static_cast<float>(area.y));
  for (const auto& c : contours_) {
    cv::approxPolyDP(c, polygon_, kApproxEpsilonPx, true);
    cv::Point2f centre;
    float radius = 0;
    cv::minEnclosingCircle(polygon_, centre, radius);
    if (radius > config_.max_blob_radius_px) {  // the paper's second constraint: small blobs only
      if (debug_) debug_->rejected_blobs.push_back({centre + offset, radius});
      continue;
    }
    blobs_.push_back({centre + offset, std::max(radius, 0.5f)});
  }
  stats_.blobs = static_cast<int>(blobs_.size());
  if (blobs_.size() > kMaxBlobs) {
    // Keep the largest: LEDs bloom, specks of noise do not.
    std::partial_sort(blobs_.begin(), blobs_.begin() + kMaxBlobs, blobs_.end(),
                      [](const Blob& a, const Blob& b) { return a.radius > b.radius; });
    blobs_.resize(kMaxBlobs);
  }
  // Sub-pixel centres, each from its own blob's light (the enclosing centres decide whose light is whose).
  refined_.resize(blobs_.size());
  for (std::size_t i = 0; i < blobs_.size(); ++i) refined_[i] = refine(gray, i);
  for (std::size_t i = 0; i < blobs_.size(); ++i) blobs_[i].centre = refined_[i];
  triangles_.clear();
  const int n = static_cast<int>(blobs_.size());
  for (int a = 0; a < n; ++a) {
    for (int j = 0; j < n; ++j) {
      if (j == a) continue;
      for (int k = j + 1; k < n; ++k) {
        if (k == a) continue;
        ++stats_.triangles_tested;
        const cv::Point2f pa = blobs_[static_cast<std::size_t>(a)].centre,
                          pj = blobs_[static_cast<std::size_t>(j)].centre,
                          pk = blobs_[static_cast<std::size_t>(k)].centre;
        const double sj = dist(pa, pj), sk = dist(pa, pk), base = dist(pj, pk);
        // 1: the two sides from the apex are equal within a tolerance.
        // (In pixels, or 30 % of the shorter leg when that is more: a near, oblique beacon is foreshortened.)
        const double side_difference = std::abs(sj - sk);
        if (side_difference > std::max(config_.max_side_difference_px, 0.3 * std::min(sj, sk))) {
          if (debug_) note(a, j, k, TriangleVerdict::kSideDifference);
          continue;
        }
        // 3: side lengths within their limits.
        const double longest = std::max({sj, sk, base}), shortest = std::min({sj, sk, base});
        if (longest > config_.max_side_px || shortest < config_.min_side_px) {
          if (debug_) note(a, j, k, TriangleVerdict::kSideLength);
          continue;
        }
        // 4 and 5: the pixels midway along the sides and at the centre (the black puck).
        if (!pixel_test(gray, (pa + pj) * 0.5f, config_.side_midpoint_threshold) ||
            !pixel_test(gray, (pa + pk) * 0.5f, config_.side_midpoint_threshold) ||
            !pixel_test(gray, (pj + pk) * 0.5f, config_.side_midpoint_threshold) ||
            !pixel_test(gray, (pa + pj + pk) * (1.0f / 3.0f), config_.centre_threshold)) {
          if (debug_) note(a, j, k, TriangleVerdict::kPixelTest);
          continue;
        }
        // Left and right as the camera sees a puck facing it with the apex up.
        const double cross = (pj.x - pa.x) * (pk.y - pa.y) - (pj.y - pa.y) * (pk.x - pa.x);
        const int left = cross < 0 ? j : k, right = cross < 0 ? k : j;
        // Score: equal legs, similar blob sizes, and the shape of the configured triangle (legs vs base).
        const double legs = 0.5 * (sj + sk);
        const double want = std::hypot(config_.width_m / 2, config_.height_m) / config_.width_m;
        const double shape = std::abs(legs / std::max(base, 1e-6) - want);
        const float ra = blobs_[static_cast<std::size_t>(a)].radius,
                    rj = blobs_[static_cast<std::size_t>(j)].radius,
                    rk = blobs_[static_cast<std::size_t>(k)].radius;
        const double sizes = (std::max({ra, rj, rk}) - std::min({ra, rj, rk})) / std::max({ra, rj, rk});
        triangles_.push_back({a, left, right, side_difference / legs + 2.0 * shape + sizes});
        ++stats_.triangles_passed;
      }
    }
  }
  std::sort(triangles_.begin(), triangles_.end(),
            [](const Triangle& x, const Triangle& y) { return x.score < y.score; });
  const double f = camera_.focal_px();
  std::size_t solved = 0, accepted = 0;
  std::array<std::array<int, 3>, kMaxTrianglesSolved> seen{};
  if (debug_) {
    for (std::size_t t = 2 * kMaxTrianglesSolved; t < triangles_.size(); ++t) {
      note(triangles_[t].apex, triangles_[t].left, triangles_[t].right, TriangleVerdict::kNotSolved);
    }
  }
  for (std::size_t t = 0; t < triangles_.size() && solved < 2 * kMaxTrianglesSolved; ++t) {
    const Triangle& tri = triangles_[t];
    // The same three blobs with another apex are the same beacon: the first assignment that solves wins.
    std::array<int, 3> key = {tri.apex, tri.left, tri.right};
    std::sort(key.begin(), key.end());
    if (std::find(seen.begin(), seen.begin() + static_cast<std::ptrdiff_t>(accepted), key) !=
        seen.begin() + static_cast<std::ptrdiff_t>(accepted)) {
      continue;
    }
    ++solved;
    BeaconDetection d;
    d.points_px = {blobs_[static_cast<std::size_t>(tri.apex)].centre,
                   blobs_[static_cast<std::size_t>(tri.left)].centre,
                   blobs_[static_cast<std::size_t>(tri.right)].centre};
    std::array<Eigen::Vector3d, 3> rays;
    for (std::size_t i = 0; i < 3; ++i) rays[i] = camera_.unproject({d.points_px[i].x, d.points_px[i].y});
    std::array<PoseSolution, kMaxPoseSolutions> poses;
    int count = 0;
    // Tracking: the warm solve and its mirror twin, nearest the prior first; the tracker's prior decides.
    if (warm_start_) count = solver_.solve_tracked(rays, prior_.rotation, prior_.translation, poses);
    if (count == 0) count = solver_.solve_cold(rays, poses);
    for (int i = 0; i < count; ++i) {
      const PoseSolution& p = poses[static_cast<std::size_t>(i)];
      if (p.error_rad * f > config_.max_reprojection_px) continue;
      if (config_.upright_only && !is_upright(camera_, p)) continue;
      if (floor_known_ && !is_worn_height(camera_, p, config_)) continue;  // a ghost, or a reflection
      d.poses[static_cast<std::size_t>(d.pose_count++)] = p;
    }
    if (debug_)
      note(tri.apex, tri.left, tri.right,
           d.pose_count ? TriangleVerdict::kDetected : TriangleVerdict::kNoPose);
    if (d.pose_count == 0) continue;
    if (accepted < kMaxTrianglesSolved) seen[accepted++] = key;
    d.reprojection_px = d.poses[0].error_rad * f;
    d.quality = std::exp(-tri.score) * std::exp(-d.reprojection_px / config_.max_reprojection_px);
    out.push_back(d);
  }
  // A coded beacon in its pulse shows its base alone, and its two LEDs with a third light make a triangle
  // that solves elsewhere: the pairs compete with the triangles for their blobs, under the one rule.
  if (config_.blink_period_s > 0) find_dark_apex(gray, area, out);
  (void)drop_ghosts(out, 0, have_prior_ ? &prior_ : nullptr);
  return static_cast<int>(out.size());
}

void IrBeaconDetector::find_dark_apex(const cv::Mat& gray, const cv::Rect& area,
                                      std::vector<BeaconDetection>& out) {
  // A coded beacon in its pulse shows two LEDs: the base, level (the puck is worn upright), as far apart
  // as the beacon's width at the range their angle gives, with the puck dark between them and nothing lit
  // where the apex stands above them (so never a lit beacon's base). A blob is in one pair at most, the most
  // level pair first: taken in the blobs' order, a pulsing beacon's base LED went to a pair with another
  // beacon's LED a few pixels off level, and the beacon's own pair was never reported (wearers standing
  // close, each with a code). A triangle that shares a blob with a pair is settled by drop_ghosts.
  const Eigen::Matrix3d base_rot = camera_.base_from_camera().linear();
  const Eigen::Vector3d up_cam = base_rot.transpose() * Eigen::Vector3d::UnitZ();
  const double w = config_.width_m, h = config_.height_m;
  const double f = camera_.focal_px();
  const std::size_t n = blobs_.size();
  pairs_.clear();
  for (std::size_t j = 0; j < n; ++j) {
    for (std::size_t k = j + 1; k < n; ++k) {
      const Blob& bj = blobs_[j];
      const Blob& bk = blobs_[k];
      const double base_px = dist(bj.centre, bk.centre);
      if (base_px > config_.max_side_px || base_px < config_.min_side_px) continue;
      const float rmax = std::max(bj.radius, bk.radius);
      if ((rmax - std::min(bj.radius, bk.radius)) / rmax > 0.5f) continue;
      const Eigen::Vector3d rj = camera_.unproject({bj.centre.x, bj.centre.y});
      const Eigen::Vector3d rk = camera_.unproject({bk.centre.x, bk.centre.y});
      if (!rj.allFinite() || !rk.allFinite()) continue;
      const double angle = std::acos(std::clamp(rj.dot(rk), -1.0, 1.0));
      if (!(angle > 1e-4)) continue;
      const double ej = std::asin(std::clamp(up_cam.dot(rj), -1.0, 1.0));
      const double ek = std::asin(std::clamp(up_cam.dot(rk), -1.0, 1.0));
      if (std::abs(ej - ek) > kLevelOfBase * angle + kLevelSlackRad) continue;
      // Each LED half the width off the base's midpoint, at the range their angle gives.
      const double led_range = 0.5 * w / std::sin(0.5 * angle);
      Eigen::Vector3d left = rj * led_range, right = rk * led_range;
      const Eigen::Vector3d mid = 0.5 * (left + right);
      Eigen::Vector3d x_axis = (right - left).normalized();
      Eigen::Vector3d y_axis = (up_cam - up_cam.dot(x_axis) * x_axis);
      if (y_axis.norm() < 0.5) continue;  // a base standing on end is no base
      y_axis.normalize();
      Eigen::Vector3d z_axis = x_axis.cross(y_axis);
      if (z_axis.dot(-mid) < 0) {  // the puck faces the camera: left and right as it sees them
        std::swap(left, right);
        x_axis = -x_axis;
        z_axis = -z_axis;
      }
      PoseSolution pose;
      pose.rotation.col(0) = x_axis;
      pose.rotation.col(1) = y_axis;
      pose.rotation.col(2) = z_axis;
      pose.translation = mid + y_axis * (h / 3.0);
      pose.converged = true;
      // The base's reflection in the floor, or two reflections of different beacons (whose angle puts
      // them near the lens and low).
      if (floor_known_ && !is_worn_height(camera_, pose, config_)) continue;
      Eigen::Vector2d apex_px, mid_px, centre_px;
      if (!camera_.project(mid + y_axis * h, apex_px) || !camera_.project(mid, mid_px) ||
          !camera_.project(pose.translation, centre_px))
        continue;
      // (Inside the searched area, which also keeps the casts below in range.)
      if (!(apex_px.x() >= area.x && apex_px.x() < area.x + area.width && apex_px.y() >= area.y &&
            apex_px.y() < area.y + area.height))
        continue;
      const cv::Point2f apex(static_cast<float>(apex_px.x()), static_cast<float>(apex_px.y()));
      // Where the apex stands: dark, and no blob near it (a lit apex would have made a triangle).
      bool dark = true;
      const int ax = static_cast<int>(std::lround(apex.x)), ay = static_cast<int>(std::lround(apex.y));
      for (int y = std::max(0, ay - 2); y <= std::min(gray.rows - 1, ay + 2) && dark; ++y) {
        for (int x = std::max(0, ax - 2); x <= std::min(gray.cols - 1, ax + 2) && dark; ++x) {
          dark = gray.at<std::uint8_t>(y, x) < config_.threshold;
        }
      }
      for (std::size_t b = 0; b < n && dark; ++b) {
        dark = dist(blobs_[b].centre, apex) > kApexClearOfBase * base_px;
      }
      if (!dark) continue;
      const cv::Point2f m(static_cast<float>(mid_px.x()), static_cast<float>(mid_px.y()));
      const cv::Point2f c(static_cast<float>(centre_px.x()), static_cast<float>(centre_px.y()));
      if (!pixel_test(gray, m, config_.side_midpoint_threshold) ||
          !pixel_test(gray, c, config_.centre_threshold))
        continue;
      BeaconDetection d;
      d.apex_lit = false;
      Eigen::Vector2d lp, rp;
      (void)camera_.project(left, lp);
      (void)camera_.project(right, rp);
      d.points_px = {apex, cv::Point2f(static_cast<float>(lp.x()), static_cast<float>(lp.y())),
                     cv::Point2f(static_cast<float>(rp.x()), static_cast<float>(rp.y()))};
      d.poses[0] = pose;
      d.pose_count = 1;
      d.reprojection_px = 0;
      d.quality = 0.5 * std::exp(-static_cast<double>(std::abs(ej - ek)) * f / std::max(base_px, 1.0));
      pairs_.push_back({d, static_cast<std::uint8_t>(j), static_cast<std::uint8_t>(k)});
    }
  }
  std::sort(pairs_.begin(), pairs_.end(),
            [](const DarkPair& a, const DarkPair& b) { return a.d.quality > b.d.quality; });
  in_beacon_.assign(n, 0);
  std::size_t found = 0;
  for (const DarkPair& p : pairs_) {
    if (found == kMaxDarkApex) break;
    if (in_beacon_[p.j] || in_beacon_[p.k]) continue;
    in_beacon_[p.j] = in_beacon_[p.k] = 1;
    out.push_back(p.d);
    ++found;
  }
}

}  // namespace followd::perception
