// SPDX-License-Identifier: Apache-2.0
// What the rendered cameras show of a world with bodies: a person or a wall between hides the beacon and the
// marker (and only the LEDs behind it), and bodies and walls appear as silhouettes.
#include "sim/camera_scene.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/imgcodecs.hpp>

#include "perception/aruco_detector.hpp"
#include "perception/ir_detector.hpp"
#include "world_fixtures.hpp"

namespace followd::sim {
namespace {

using test::standing;
using test::stranger;

// Saves the frame for a look when FOLLOWD_SAVE_FRAMES names a directory.
void save(const cv::Mat& frame, const std::string& name) {
  if (const char* dir = std::getenv("FOLLOWD_SAVE_FRAMES"))
    cv::imwrite(std::string(dir) + "/" + name + ".png", frame);
}

// What the front camera's detector finds at t = 1 s with the robot at the origin: beacons or markers.
int detections(const Scenario& s, Detector detector, const std::string& name) {
  Config config;
  config.detector = detector;
  const World world(s);
  CameraScene front(config, config.camera(CameraId::kFront), perception::simulated_fisheye(), world, 1);
  cv::Mat frame;
  front.render(1.0, {}, frame);
  save(frame, name);
  if (detector == Detector::kAruco) {
    perception::ArucoDetector aruco(config.aruco, front.model());
    std::vector<perception::MarkerDetection> found;
    return aruco.detect(frame, {}, found);
  }
  perception::IrBeaconDetector ir(config.beacon, front.model());
  std::vector<perception::BeaconDetection> found;
  return ir.detect(frame, {}, found);
}

// Every camera with one lens renders from one table of pixel rays (a fleet's four cameras held four, 3.7 MB
// each); another lens has its own, and a table no camera holds any more is made again.
TEST(MarkerRenderer, CamerasWithOneLensShareTheirPixelRays) {
  const Config config;
  const perception::CameraModel front(perception::simulated_fisheye(), config.camera(CameraId::kFront));
  const perception::CameraModel rear(perception::simulated_fisheye(), config.camera(CameraId::kRear));
  perception::Intrinsics other = perception::simulated_fisheye();
  other.fx = other.fy = 200;
  const perception::CameraModel wide(other, config.camera(CameraId::kFront));
  const auto a = shared_pixel_rays(front), b = shared_pixel_rays(rear), c = shared_pixel_rays(wide);
  EXPECT_EQ(a.get(), b.get());
  EXPECT_NE(a.get(), c.get());
  EXPECT_EQ(*a, pixel_rays(front));
  EXPECT_EQ(*c, pixel_rays(wide));
}

TEST(CameraScene, APersonInBetweenHidesTheBeaconAndTheMarker) {
  Scenario s = standing(2.5, 0.0);
  EXPECT_GE(detections(s, Detector::kIr, "ir-open"), 1);
  EXPECT_EQ(detections(s, Detector::kAruco, "aruco-open"), 1);
  s.people.push_back(stranger(1.3, 0.0));
  EXPECT_EQ(detections(s, Detector::kIr, "ir-crosser"), 0);
  EXPECT_EQ(detections(s, Detector::kAruco, "aruco-crosser"), 0);
}

TEST(CameraScene, ADoorFrameCutsTheMarkerAndHidesSomeLeds) {
  Scenario s = standing(2.5, 0.0);
  // A wall edge 1.5 m ahead, reaching to just left of the line of sight to the chest.
  s.walls.push_back({{{1.5, -2.0}, {1.5, 0.0}}});
  const World world(s);
  Config config;
  CameraScene front(config, config.camera(CameraId::kFront), perception::simulated_fisheye(), world, 1);
  cv::Mat frame;
  front.render(1.0, {}, frame);
  save(frame, "ir-door-frame");
  // The beacon's right LED (seen from the robot: to its right, -y) is behind the wall, the others are not.
  const perception::CameraModel& m = front.model();
  const Eigen::Isometry3d beacon = beacon_facing(2.5, 0.0, kChestHeightM, 0.0);
  const auto leds = perception::BeaconGeometry{config.beacon.width_m, config.beacon.height_m}.leds();
  int lit = 0, dark = 0;
  for (const Eigen::Vector3d& led : leds) {
    Eigen::Vector2d px;
    ASSERT_TRUE(m.project(m.base_from_camera().inverse() * (beacon * led), px));
    const bool behind = world.blocked(m.base_from_camera().translation(), beacon * led, 1.0, {0, 0}, 0);
    const int v =
        frame.at<std::uint8_t>(static_cast<int>(std::lround(px.y())), static_cast<int>(std::lround(px.x())));
    (behind ? dark : lit) += 1;
    if (behind) {
      EXPECT_LT(v, 100) << "an LED behind the wall shows";
    } else {
      EXPECT_GT(v, 200) << "an LED in view is dark";
    }
  }
  EXPECT_GE(lit, 1);
  EXPECT_GE(dark, 1);
  EXPECT_EQ(detections(s, Detector::kAruco, "aruco-door-frame"),
            0);  // a marker cut by the frame loses corners
}

TEST(CameraScene, BodiesAndWallsAreDrawn) {
  Scenario s = standing(2.0, 0.0);
  s.walls.push_back({{{4.0, -3.0}, {4.0, 3.0}}});
  Config config;
  config.detector = Detector::kAruco;
  const World world(s);
  CameraScene front(config, config.camera(CameraId::kFront), perception::simulated_fisheye(), world, 1);
  cv::Mat frame;
  front.render(1.0, {}, frame);
  save(frame, "aruco-wall");
  // The background is 150 with noise: the person's dark clothes below the marker (about 70), and the wall
  // (about 110) take a good share of the frame.
  cv::Mat person = frame < 90, wall = (frame > 95) & (frame < 125);
  EXPECT_GT(cv::countNonZero(person), 2000);
  EXPECT_GT(cv::countNonZero(wall), 20000);
}

}  // namespace
}  // namespace followd::sim
