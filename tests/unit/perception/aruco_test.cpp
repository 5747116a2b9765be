// SPDX-License-Identifier: Apache-2.0
// ArUco through the fisheye: rendered markers at known poses, only the configured id followed, ROI first.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "perception/aruco_detector.hpp"
#include "sim/camera_scene.hpp"
#include "sim/ir_renderer.hpp"
#include "sim/marker_renderer.hpp"

namespace followd::perception {
namespace {

/// The config's marker, facing the robot at chest height, `range` ahead at `bearing_deg`.
sim::MarkerScene marker_at(const Config& config, double range, double bearing_deg) {
  const double b = bearing_deg * std::numbers::pi / 180;
  sim::MarkerScene scene;
  scene.id = static_cast<int>(config.aruco.marker_id);
  scene.length_m = config.aruco.marker_length_m;
  scene.marker_in_base = sim::beacon_facing(range * std::cos(b), range * std::sin(b), 0.6, 0.0);
  return scene;
}

TEST(Aruco, FindsTheMarkerAcrossRangeAndBearing) {
  Config config;
  const CameraModel camera(simulated_fisheye(), config.camera(CameraId::kFront));
  ArucoDetector detector(config.aruco, camera);
  cv::Mat frame;
  std::vector<MarkerDetection> found;
  double worst_bearing = 0, worst_range = 0;
  for (double range : {0.8, 1.4, 2.0}) {
    for (double bearing_deg : {-60.0, 0.0, 45.0}) {
      const double b = bearing_deg * std::numbers::pi / 180;
      const sim::MarkerScene scene = marker_at(config, range, bearing_deg);
      sim::render_marker(camera, scene, frame);
      ASSERT_EQ(detector.detect(frame, {}, found), 1) << range << " m, " << bearing_deg << "°";
      const Eigen::Vector3d est = camera.base_from_camera() * found[0].t_cam;
      const Eigen::Vector3d truth = scene.marker_in_base.translation();
      const double eb = std::abs(std::remainder(std::atan2(est.y(), est.x()) - b, 2 * M_PI));
      const double er = std::abs(est.head<2>().norm() - truth.head<2>().norm()) / truth.head<2>().norm();
      worst_bearing = std::max(worst_bearing, eb);
      worst_range = std::max(worst_range, er);
      EXPECT_LT(eb, 0.03);
      // The marker spans 40 px at 1 m on this lens: range comes from a few pixels, its bound grows with
      // range.
      EXPECT_LT(er, 0.04 + 0.04 * range)
          << range << " m, " << bearing_deg << "° est " << est.transpose() << " truth " << truth.transpose();
    }
  }
  std::printf(
      "[ aruco sweep ] 0.8-2.0 m, -60..45°: worst bearing error %.4f rad, worst range error %.1f %%\n",
      worst_bearing, 100 * worst_range);
}

// The front camera with a detector that follows the configured id and one that reports every marker.
struct TwoDetectors {
  Config config;
  const CameraModel camera{simulated_fisheye(), config.camera(CameraId::kFront)};
  ArucoDetector target_only{config.aruco, camera};
  ArucoDetector any{config.aruco, camera, true};
};

TEST(Aruco, AnotherMarkerIsNeverTheTarget) {
  TwoDetectors rig;
  sim::MarkerScene scene;
  scene.id = static_cast<int>(rig.config.aruco.marker_id) + 1;
  scene.marker_in_base = sim::beacon_facing(1.5, 0.0, 0.6, 0.0);
  cv::Mat frame;
  sim::render_marker(rig.camera, scene, frame);
  std::vector<MarkerDetection> found;
  EXPECT_EQ(rig.target_only.detect(frame, {}, found), 0);
  ASSERT_EQ(rig.any.detect(frame, {}, found), 1);
  EXPECT_EQ(found[0].id, scene.id);
}

// A second marker beside the person's in the same frame (the distractor scenario): the target alone is
// followed, where it stands, and the other is seen with its own id.
TEST(Aruco, TheTargetBesideAnotherMarkerInOneFrame) {
  TwoDetectors rig;
  sim::MarkerScene scene;
  scene.id = static_cast<int>(rig.config.aruco.marker_id);
  scene.length_m = rig.config.aruco.marker_length_m;
  scene.marker_in_base = sim::beacon_facing(1.6, 0.5, 0.6, 0.0);
  const int other = scene.id + 1;
  scene.others.emplace_back(other, sim::beacon_facing(1.2, -0.4, 0.6, 0.0));  // nearer, on the other side
  cv::Mat frame;
  sim::render_marker(rig.camera, scene, frame);
  std::vector<MarkerDetection> found;
  ASSERT_EQ(rig.target_only.detect(frame, {}, found), 1);
  EXPECT_EQ(found[0].id, scene.id);
  const Eigen::Vector3d est = rig.camera.base_from_camera() * found[0].t_cam;
  EXPECT_NEAR(est.x(), 1.6, 0.1);
  EXPECT_NEAR(est.y(), 0.5, 0.1);
  ASSERT_EQ(rig.any.detect(frame, {}, found), 2);
  std::vector<int> ids = {found[0].id, found[1].id};
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, (std::vector<int>{scene.id, other}));
}

// The distractor scenario as the ArUco cameras see it: beside the person stands a marker with another id.
TEST(Aruco, TheDistractorScenarioShowsASecondMarker) {
  auto scenario = sim::load_scenario(std::string(FOLLOWD_SOURCE_DIR) + "/config/scenarios/distractor.yaml");
  ASSERT_TRUE(scenario.ok()) << scenario.error().message;
  const sim::World world(*scenario);
  Config config;
  config.detector = Detector::kAruco;
  sim::CameraScene front(config, config.camera(CameraId::kFront), simulated_fisheye(), world, 1);
  ArucoDetector target_only(config.aruco, front.model());
  ArucoDetector any(config.aruco, front.model(), true);
  const double t = 8.0;  // the person walks past the first distractor, the robot a metre behind
  const sim::Trajectory::Sample p = world.at(t);
  cv::Mat frame;
  front.render(t, {p.x_m - 1.0, p.y_m, 0.0}, frame);
  std::vector<MarkerDetection> found;
  ASSERT_EQ(any.detect(frame, {}, found), 2);
  EXPECT_NE(found[0].id, found[1].id);
  ASSERT_EQ(target_only.detect(frame, {}, found), 1);
  EXPECT_EQ(found[0].id, config.aruco.marker_id);
  const Eigen::Vector3d est = front.model().base_from_camera() * found[0].t_cam;
  EXPECT_NEAR(est.head<2>().norm(), 1.0, 0.1);
}

// A person who wears only the IR beacon shows no marker to a grey camera.
TEST(Aruco, APersonWithoutAMarkerShowsNone) {
  auto scenario = sim::load_scenario(std::string(FOLLOWD_SOURCE_DIR) + "/config/scenarios/straight.yaml");
  ASSERT_TRUE(scenario.ok()) << scenario.error().message;
  Config config;
  config.detector = Detector::kAruco;
  const CameraModel camera(simulated_fisheye(),
                           config.camera(CameraId::kFront));  // the detector keeps a reference
  ArucoDetector any(config.aruco, camera, true);
  std::vector<MarkerDetection> found;
  cv::Mat frame;
  for (const char* target : {"both", "ir"}) {
    scenario->target = target;
    const sim::World world(*scenario);
    sim::CameraScene front(config, config.camera(CameraId::kFront), simulated_fisheye(), world, 1);
    front.render(1.0, {0.0, 0.0, 0.0}, frame);
    EXPECT_EQ(any.detect(frame, {}, found), std::string(target) == "both" ? 1 : 0) << target;
  }
}

// A lamp in a grey camera's view: saturated glare beside the marker leaves it found; a lamp behind the marker
// is hidden by it.
TEST(Aruco, LampGlareBesideTheMarkerAndBehindIt) {
  Config config;
  const CameraModel camera(simulated_fisheye(), config.camera(CameraId::kFront));
  ArucoDetector detector(config.aruco, camera);
  sim::MarkerScene scene;
  scene.id = static_cast<int>(config.aruco.marker_id);
  scene.length_m = config.aruco.marker_length_m;
  scene.marker_in_base = sim::beacon_facing(1.2, 0.0, 0.6, 0.0);
  const Eigen::Isometry3d cam_from_base = camera.base_from_camera().inverse();
  auto pixel_of = [&](const Eigen::Vector3d& base) {
    Eigen::Vector2d px;
    EXPECT_TRUE(camera.project(cam_from_base * base, px));
    return cv::Point(static_cast<int>(px.x()), static_cast<int>(px.y()));
  };
  const Eigen::Vector3d beside(1.6, 0.6, 1.2), behind(3.0, 0.0, 0.6);
  scene.lamps = {beside, behind};
  cv::Mat frame;
  sim::render_marker(camera, scene, frame);
  std::vector<MarkerDetection> found;
  EXPECT_EQ(detector.detect(frame, {}, found), 1);
  EXPECT_EQ(frame.at<std::uint8_t>(pixel_of(beside)), 255) << "the lamp beside shines";
  EXPECT_LT(frame.at<std::uint8_t>(pixel_of(behind)), 200) << "the marker hides the lamp behind it";
}

// OpenCV 4.6's ArUco3 mode at its default minSideLengthCanonicalImg (32) finds only three of the six markers
// of OpenCV's own tutorial photo at 640x480. followd's defaults (ArUco3 off) and its ArUco3 setting keep all.
TEST(Aruco, TheTutorialPhotoKeepsItsSmallMarkers) {
  const cv::Mat photo = cv::imread(
      std::string(FOLLOWD_SOURCE_DIR) + "/tests/data/aruco/singlemarkersoriginal.jpg", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(photo.empty());
  ASSERT_EQ(photo.cols, 640);
  const std::vector<int> all = {23, 40, 62, 98, 124, 203};
  auto ids_found = [&](const ArucoConfig& aruco) {
    Config config;
    const CameraModel camera(simulated_fisheye(), config.camera(CameraId::kFront));
    ArucoDetector detector(aruco, camera, /*any_id=*/true);
    std::vector<MarkerDetection> found;
    detector.detect(photo, {}, found);
    std::vector<int> ids;
    for (const auto& m : found) ids.push_back(m.id);
    std::sort(ids.begin(), ids.end());
    return ids;
  };
  ArucoConfig defaults;  // every detector setting at its default; only the dictionary is the photo's
  ASSERT_FALSE(defaults.aruco3) << "ArUco3 is off by default";
  defaults.dictionary = ArucoDictionary::k6x6_250;
  EXPECT_EQ(ids_found(defaults), all);
  ArucoConfig aruco3 = defaults;
  aruco3.aruco3 = true;
  EXPECT_EQ(ids_found(aruco3), all);
  {
    // The coarse search too, in the one window that holds the photo's many squares.
    Config config;
    const CameraModel camera(simulated_fisheye(), config.camera(CameraId::kFront));
    ArucoDetector detector(defaults, camera, /*any_id=*/true);
    std::vector<MarkerDetection> found;
    detector.search_coarse(photo, found);
    std::vector<int> ids;
    for (const auto& m : found) ids.push_back(m.id);
    std::sort(ids.begin(), ids.end());
    EXPECT_EQ(ids, all) << "coarse";
  }

  // What the setting guards against: OpenCV's own ArUco3 defaults on the same photo.
  auto params = cv::aruco::DetectorParameters::create();
  params->useAruco3Detection = true;
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(photo, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_6X6_250), corners, ids,
                           params);
  EXPECT_LT(ids.size(), all.size()) << "OpenCV's ArUco3 defaults no longer lose markers here";
}

// A window around the marker found in the frame before is searched with one adaptive threshold sized to the
// marker's modules; it finds the same marker, with the same corners, as OpenCV's three thresholds do.
TEST(Aruco, AWindowAfterAFindUsesOneThresholdSizedToTheMarker) {
  Config config;
  const CameraModel camera(simulated_fisheye(), config.camera(CameraId::kFront));
  ArucoDetector detector(config.aruco, camera);
  cv::Mat frame;
  std::vector<MarkerDetection> whole, windowed;
  auto window = [](const MarkerDetection& m) {
    std::vector<cv::Point2f> corners(m.corners_px.begin(), m.corners_px.end());
    cv::Rect r = cv::boundingRect(corners);
    return cv::Rect(r.x - 40, r.y - 40, r.width + 80, r.height + 80);
  };
  auto check = [&](const cv::Mat& image, const std::string& what) {
    ASSERT_GE(detector.detect(image, {}, whole), 1) << what;
    EXPECT_FALSE(detector.used_sized()) << what;
    const cv::Rect roi = window(whole[0]);
    ASSERT_GE(detector.detect(image, roi, windowed), 1) << what;
    EXPECT_TRUE(detector.used_roi()) << what;
    EXPECT_TRUE(detector.used_sized()) << what << ": the window needed OpenCV's three thresholds";
    EXPECT_EQ(windowed[0].id, whole[0].id) << what;
    for (std::size_t c = 0; c < 4; ++c) {
      EXPECT_LT(cv::norm(windowed[0].corners_px[c] - whole[0].corners_px[c]), 0.1) << what << " corner " << c;
    }
  };
  for (double range : {0.6, 1.0, 1.5, 2.5, 3.5}) {
    for (double bearing_deg : {0.0, 50.0}) {
      sim::render_marker(camera, marker_at(config, range, bearing_deg), frame);
      check(frame, std::to_string(range) + " m, " + std::to_string(bearing_deg) + "°");
    }
  }
  // The tutorial photo's marker 23 (6x6), with its real blur and lighting.
  const cv::Mat photo = cv::imread(
      std::string(FOLLOWD_SOURCE_DIR) + "/tests/data/aruco/singlemarkersoriginal.jpg", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(photo.empty());
  ArucoConfig aruco = config.aruco;
  aruco.dictionary = ArucoDictionary::k6x6_250;
  aruco.marker_id = 23;
  detector.set_config(aruco);
  check(photo, "the photo's marker 23");
  // Nothing in the window: the three thresholds are tried there before the whole frame.
  detector.detect(photo, {}, whole);
  ASSERT_EQ(detector.detect(photo, cv::Rect(0, 0, 40, 40), windowed), 1);
  EXPECT_FALSE(detector.used_roi());
  EXPECT_FALSE(detector.used_sized());
}

TEST(Aruco, DictionaryChoicesAreOpenCvsDictionaries) {
  ASSERT_EQ(aruco_dictionary_names().size(), 17u);
  EXPECT_STREQ(aruco_dictionary_name(ArucoDictionary::k6x6_250), "DICT_6X6_250");
  const auto ours = cv::aruco::getPredefinedDictionary(to_opencv(ArucoDictionary::k6x6_250));
  const auto theirs = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_6X6_250);
  EXPECT_EQ(ours->markerSize, theirs->markerSize);
  EXPECT_EQ(cv::norm(ours->bytesList, theirs->bytesList, cv::NORM_INF), 0);
}

// The coarse search (half resolution, then full resolution in the windows of the squares it finds) finds
// every marker the whole frame's search finds, out to where neither does, with the same corners: at half
// resolution alone a marker beyond 1.75 m (and at -60 degrees, beyond none) is too small to read.
TEST(Aruco, TheCoarseSearchFindsWhatTheWholeFramesSearchFinds) {
  Config config;
  const CameraModel camera(simulated_fisheye(), config.camera(CameraId::kFront));
  ArucoDetector detector(config.aruco, camera);
  cv::Mat frame;
  std::vector<MarkerDetection> whole, coarse;
  int found = 0;
  double farthest = 0;
  for (double bearing_deg : {0.0, 45.0, -60.0}) {
    for (double range = 1.0; range <= 5.0; range += 0.25) {
      sim::render_marker(camera, marker_at(config, range, bearing_deg), frame);
      ASSERT_EQ(detector.search_coarse(frame, coarse), detector.detect(frame, {}, whole))
          << range << " m, " << bearing_deg << "°";
      for (std::size_t m = 0; m < whole.size(); ++m) {
        EXPECT_EQ(coarse[m].id, whole[m].id);
        for (std::size_t c = 0; c < 4; ++c)
          EXPECT_LT(cv::norm(coarse[m].corners_px[c] - whole[m].corners_px[c]), 0.05);
        ++found;
        farthest = std::max(farthest, range);
      }
    }
  }
  EXPECT_GE(found, 35);
  EXPECT_GE(farthest, 4.0);
}

// A whole search spread over frames, one adaptive threshold at a time in the rows where a marker is worn:
// every marker the three thresholds find together in the whole frame (0.5-5 m, -60 to 45 degrees, at the
// heights a marker is worn, 0.5-1.6 m) each of them finds alone there, at the same corners (on rendered
// markers; at least two would still find each within four of the six parts), and so does the whole search of
// those rows alone.
TEST(Aruco, EachThresholdAloneInTheWornRowsFindsWhatTheWholeSearchFinds) {
  Config config;
  const CameraModel camera(simulated_fisheye(), config.camera(CameraId::kFront));
  ArucoDetector detector(config.aruco, camera);
  ArucoDetector in_rows(config.aruco, camera);
  const cv::Rect rows = worn_rows(camera, config.aruco, 6);
  ASSERT_GT(rows.y + rows.height, 240) << "below the horizon: a marker worn lower than the lens";
  ASSERT_LT(rows.y + rows.height, 0.75 * 480);
  in_rows.set_search_area(rows);
  ASSERT_EQ(detector.threshold_count(), 3u);
  cv::Mat frame;
  std::vector<MarkerDetection> whole, banded, one;
  int found = 0;
  for (double height : {0.5, 0.6, 1.1, 1.6}) {
    for (double bearing_deg : {0.0, 45.0, -60.0}) {
      for (double range = 0.5; range <= 5.0; range += 0.5) {
        sim::MarkerScene scene = marker_at(config, range, bearing_deg);
        scene.marker_in_base.translation().z() = height;
        sim::render_marker(camera, scene, frame);
        if (detector.detect(frame, {}, whole) == 0) continue;
        ++found;
        const std::string at = std::to_string(range) + " m, " + std::to_string(bearing_deg) + " deg, " +
                               std::to_string(height) + " m high";
        ASSERT_EQ(in_rows.detect(frame, {}, banded), 1) << at;
        EXPECT_TRUE(same_marker(banded[0], whole[0])) << at;
        for (std::size_t k = 0; k < detector.threshold_count(); ++k) {
          one.clear();
          detector.search_threshold(frame, rows, k, one);
          EXPECT_TRUE(std::any_of(one.begin(), one.end(),
                                  [&](const MarkerDetection& m) { return same_marker(m, whole[0]); }))
              << at << ", threshold " << k;
        }
      }
    }
  }
  EXPECT_GE(found, 55);
}

// The coarse search finds the person's marker and another's in one frame, and leaves the tracking state (the
// window's last find) as it was.
TEST(Aruco, ACoarseSearchFindsThePersonAndAnotherBesideThem) {
  Config config;
  const CameraModel camera(simulated_fisheye(), config.camera(CameraId::kFront));
  ArucoDetector detector(config.aruco, camera, /*any_id=*/true);
  sim::MarkerScene scene = marker_at(config, 1.5, 10);
  scene.others.emplace_back(static_cast<int>(config.aruco.marker_id) + 1,
                            sim::beacon_facing(2.6, -1.4, 0.6, 0.0));
  cv::Mat frame;
  sim::render_marker(camera, scene, frame);
  std::vector<MarkerDetection> found;
  // Tracking: the person's marker found in a window around it.
  ASSERT_EQ(detector.detect(frame, {}, found), 2);
  const auto theirs = std::find_if(found.begin(), found.end(),
                                   [&](const MarkerDetection& m) { return m.id == config.aruco.marker_id; });
  ASSERT_NE(theirs, found.end());
  const cv::Rect window =
      cv::boundingRect(std::vector<cv::Point2f>(theirs->corners_px.begin(), theirs->corners_px.end())) +
      cv::Size(40, 40) - cv::Point(20, 20);
  ASSERT_GE(detector.detect(frame, window, found, false), 1);
  ASSERT_TRUE(detector.used_roi());
  ASSERT_EQ(detector.search_coarse(frame, found), 2);
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  EXPECT_EQ(found[0].id, config.aruco.marker_id);
  EXPECT_EQ(found[1].id, config.aruco.marker_id + 1);
  // The tracking state is still the window's.
  EXPECT_TRUE(detector.used_roi());
}

}  // namespace
}  // namespace followd::perception
