// SPDX-License-Identifier: Apache-2.0
// The quadratic fisheye-to-Euclidean map: fitting, the samples file, and how observations use it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <random>

#include "perception/fisheye_mapping.hpp"
#include "perception/observation_builder.hpp"

namespace followd::perception {
namespace {

TEST(FisheyeMapping, RecoversAKnownQuadratic) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.002);
  std::vector<MappingSample> samples;
  for (double b = -1.5; b <= 1.5; b += 0.1) {
    for (double r = 0.5; r <= 5.0; r += 0.5) {
      // what a fisheye detector might measure for a true bearing and range
      const double tb = b, tr = r;
      const double mb = (tb - 0.01) / 1.05 + noise(rng);
      const double mr = 0.9 * tr + 0.02 * tr * tr + noise(rng);
      samples.push_back({mb, mr, tb, tr});
    }
  }
  const auto fit = fit_mapping(samples);
  ASSERT_TRUE(fit) << fit.error().message;
  EXPECT_LT(fit->bearing_rms_rad, 0.005);
  EXPECT_LT(fit->range_rms_m, 0.05);
  for (double b : {-1.0, 0.0, 0.7}) EXPECT_NEAR(fit->map.map_bearing((b - 0.01) / 1.05), b, 0.01);
  for (double r : {1.0, 3.0}) EXPECT_NEAR(fit->map.map_range(0.9 * r + 0.02 * r * r), r, 0.03);
}

TEST(FisheyeMapping, RefusesTooFewOrDegenerateSamples) {
  EXPECT_FALSE(fit_mapping({{0.1, 1, 0.1, 1}, {0.2, 2, 0.2, 2}}));
  EXPECT_FALSE(fit_mapping({{0.1, 1, 0.1, 1}, {0.1, 1, 0.1, 1}, {0.1, 1, 0.1, 1}, {0.1, 1, 0.1, 1}}));
}

TEST(FisheyeMapping, SamplesFileErrorsNameTheLine) {
  const std::string path = "/tmp/followd-mapping-" + std::to_string(::getpid()) + ".csv";
  std::ofstream(path)
      << "measured_bearing_rad,measured_range_m,true_bearing_rad,true_range_m\n0.1,1,0.1,1\n0.2,x,0.2,2\n";
  auto bad = read_mapping_samples(path);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find(path + ":3: column 2 is not a number"), std::string::npos)
      << bad.error().message;
  std::ofstream(path) << "0.1,1,0.1\n";
  bad = read_mapping_samples(path);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find(":1: expected 4 columns"), std::string::npos);
  std::ofstream(path) << "# comment\n0.1,1,0.1,1\n0.2,2,0.2,2\n";
  auto good = read_mapping_samples(path);
  ASSERT_TRUE(good);
  EXPECT_EQ(good->size(), 2u);
  ::unlink(path.c_str());
}

TEST(ObservationBuilder, AppliesTheConfiguredMapInTheCamerasView) {
  CameraConfig rear;
  rear.yaw_rad = M_PI;
  rear.mapping_enabled = true;
  rear.mapping_bearing = {0.0, 1.1, 0.0};  // the lens under-reports bearing by 10 %
  rear.mapping_range = {0.1, 1.0, 0.0};    // and range by 10 cm
  const CameraModel camera(simulated_fisheye(), rear);
  const ObservationBuilder with(camera, rear, CameraId::kRear);
  CameraConfig plain = rear;
  plain.mapping_enabled = false;
  const ObservationBuilder without(camera, plain, CameraId::kRear);
  // A point 2 m behind the robot, 0.2 rad to the left of the rear camera's axis.
  const Eigen::Vector3d base(-2.0 * std::cos(0.2), -2.0 * std::sin(0.2), 0.0);
  const Eigen::Vector3d cam = camera.base_from_camera().inverse() * base;
  const Eigen::Vector2d raw = without.to_base(cam), mapped = with.to_base(cam);
  EXPECT_NEAR(raw.norm(), 2.0, 1e-9);
  EXPECT_NEAR(mapped.norm(), 2.1, 1e-9);
  EXPECT_NEAR(std::remainder(std::atan2(mapped.y(), mapped.x()) - M_PI, 2 * M_PI),
              1.1 * std::remainder(std::atan2(raw.y(), raw.x()) - M_PI, 2 * M_PI), 1e-9);
}

}  // namespace
}  // namespace followd::perception
