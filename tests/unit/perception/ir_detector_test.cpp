// SPDX-License-Identifier: Apache-2.0
// The IR-beacon pipeline on rendered fisheye frames with known ground truth: range 0.5–6 m, bearings across
// the field of view, noise and distractors, the mirror ambiguity and edge-on poses.
#include "perception/ir_detector.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>

#include "perception/camera_model.hpp"
#include "sim/ir_renderer.hpp"

namespace followd::perception {
namespace {

constexpr double kChestM = 1.1;  // the beacon's height above the floor

struct Rig {
  Config config;
  CameraModel camera{simulated_fisheye(), config.camera(CameraId::kFront)};
  BeaconGeometry geometry{config.beacon.width_m, config.beacon.height_m};
  sim::IrRenderer renderer{camera, geometry, 7};
  IrBeaconDetector detector{config.beacon, camera};
  cv::Mat frame;
  std::vector<BeaconDetection> found;
  /// Renders the scene and detects; returns the best detection's centroid in the base frame.
  bool run(const sim::IrScene& scene, Eigen::Vector3d& best, const cv::Rect& roi = {}) {
    renderer.render(scene, frame);
    if (detector.detect(frame, roi, found) == 0) return false;
    best = camera.base_from_camera() * found[0].poses[0].translation;
    return true;
  }
};

TEST(CameraModel, ProjectAndUnprojectRoundTripAcrossTheFisheye) {
  const CameraModel cam(simulated_fisheye(), CameraConfig{});
  for (double a = 0; a < 95 * std::numbers::pi / 180; a += 0.1) {
    const Eigen::Vector3d ray(std::sin(a) * 0.6, std::sin(a) * 0.8, std::cos(a));
    Eigen::Vector2d px;
    ASSERT_TRUE(cam.project(ray * 3.0, px)) << a;
    EXPECT_LT((cam.unproject(px) - ray.normalized()).norm(), 1e-9) << a;
  }
  Eigen::Vector2d px;
  EXPECT_FALSE(cam.project(Eigen::Vector3d(0, 0, -1), px)) << "straight behind a 200° lens";
}

TEST(IrDetector, FindsTheBeaconAcrossRangeAndBearing) {
  Rig rig;
  double worst_bearing = 0, worst_range_rel = 0;
  int tested = 0, far_found = 0, far_tried = 0;
  for (double range : {0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0}) {
    for (double bearing_deg : {-75.0, -45.0, 0.0, 30.0, 60.0, 75.0}) {
      const double b = bearing_deg * std::numbers::pi / 180;
      sim::IrScene scene;
      // Chest height; at half a metre a chest-high puck would sit 60° above the lens, so it is held lower
      // there (at 0.75 m: above beacon.min_height_m, below which nothing is a beacon).
      const double height = range < 0.8 ? 0.75 : kChestM;
      scene.beacon_in_base = sim::beacon_facing(range * std::cos(b), range * std::sin(b), height, 0.0);
      Eigen::Vector3d est;
      const bool found = rig.run(scene, est);
      // At 6 m the 20 cm triangle spans 6 px and its LEDs' halos touch: all but one at most are found.
      if (range < 5.5) {
        ASSERT_TRUE(found) << "range " << range << " bearing " << bearing_deg;
      } else {
        far_found += found ? 1 : 0;
        ++far_tried;
        if (!found) continue;
      }
      const Eigen::Vector3d truth = scene.beacon_in_base.translation();
      const double bearing_err =
          std::abs(std::remainder(std::atan2(est.y(), est.x()) - std::atan2(truth.y(), truth.x()), 2 * M_PI));
      const double range_err =
          std::abs(est.head<2>().norm() - truth.head<2>().norm()) / truth.head<2>().norm();
      worst_bearing = std::max(worst_bearing, bearing_err);
      worst_range_rel = std::max(worst_range_rel, range_err);
      EXPECT_LT(bearing_err, 0.03) << range << " m, " << bearing_deg << "°";
      // Range comes from the triangle's size and shape, which shrink with distance: the bound grows with it
      // (13.8 % at worst before each LED's centre came from its own light only; 2.7 % since).
      EXPECT_LT(range_err, 0.03 + 0.005 * range) << range << " m, " << bearing_deg << "°";
      ++tested;
    }
  }
  std::printf(
      "[ ir sweep   ] %d poses 0.5-6 m, ±75°: worst bearing error %.4f rad, worst range error %.1f %%, "
      "found %d of %d at 6 m\n",
      tested, worst_bearing, 100 * worst_range_rel, far_found, far_tried);
  EXPECT_GE(far_found, far_tried - 1) << "at 6 m";
}

// An independent picture of the LEDs, not the simulator's Gaussian blobs: discs at their true sub-pixel
// places (each pixel's coverage from 8x8 samples), far brighter than the sensor's range, blurred by the
// optics, with noise, then clipped to 8 bits (the cores saturate, as a real sensor's do).
void draw_discs(const std::array<Eigen::Vector2d, 3>& px, double radius_px, std::mt19937& rng, cv::Mat& out) {
  cv::Mat img(480, 640, CV_32FC1, cv::Scalar(0));
  for (const Eigen::Vector2d& p : px) {
    const int reach = static_cast<int>(std::ceil(radius_px)) + 1;
    for (int y = static_cast<int>(p.y()) - reach; y <= static_cast<int>(p.y()) + reach; ++y) {
      for (int x = static_cast<int>(p.x()) - reach; x <= static_cast<int>(p.x()) + reach; ++x) {
        if (x < 0 || y < 0 || x >= img.cols || y >= img.rows) continue;
        int inside = 0;
        for (int sy = 0; sy < 8; ++sy) {
          for (int sx = 0; sx < 8; ++sx) {
            inside +=
                std::hypot(x + (sx + 0.5) / 8 - 0.5 - p.x(), y + (sy + 0.5) / 8 - 0.5 - p.y()) <= radius_px;
          }
        }
        img.at<float>(y, x) += 1000.0f * static_cast<float>(inside) / 64.0f;
      }
    }
  }
  std::normal_distribution<double> blur(0.8, 0.1);
  cv::GaussianBlur(img, img, cv::Size(0, 0), blur(rng));
  cv::Mat noise(480, 640, CV_32FC1);
  cv::randn(noise, 8, 3);
  img += noise;
  img.convertTo(out, CV_8UC1);
}

// Each LED's centre from the intensity inside its blob: against the true LED pixels over 0.8-3.5 m, bearings
// across the lens and turned pucks (triangles spanning 6 px and more), and the range that follows, on the
// simulator's frames and on independently drawn ones.
TEST(IrDetector, LedCentresAreSubPixelAndTheRangeFollows) {
  for (const bool independent : {false, true}) {
    Rig rig;
    std::vector<double> centre_err, range_err;
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0, 1);
    for (int i = 0; i < 300; ++i) {
      const double range = 0.8 + 2.7 * u(rng);
      const double b = (-70 + 140 * u(rng)) * std::numbers::pi / 180;
      const double yaw = (-35 + 70 * u(rng)) * std::numbers::pi / 180;
      sim::IrScene scene;
      scene.beacon_in_base = sim::beacon_facing(range * std::cos(b), range * std::sin(b), kChestM, yaw);
      std::array<Eigen::Vector2d, 3> truth_px;
      if (!rig.renderer.led_pixels(scene, truth_px)) continue;
      double span = 0;
      for (int a = 0; a < 3; ++a)
        span = std::max(
            span,
            (truth_px[static_cast<std::size_t>(a)] - truth_px[static_cast<std::size_t>((a + 1) % 3)]).norm());
      if (span < 6) continue;
      Eigen::Vector3d est;
      if (independent) {
        draw_discs(truth_px, std::max(1.0, rig.camera.focal_px() * 0.004 / range), rng, rig.frame);
        if (rig.detector.detect(rig.frame, {}, rig.found) == 0) continue;
        est = rig.camera.base_from_camera() * rig.found[0].poses[0].translation;
      } else if (!rig.run(scene, est)) {
        continue;
      }
      for (std::size_t k = 0; k < 3; ++k) {
        const cv::Point2f p = rig.found[0].points_px[k];
        double best = 1e9;
        for (const Eigen::Vector2d& t : truth_px) best = std::min(best, std::hypot(p.x - t.x(), p.y - t.y()));
        centre_err.push_back(best);
      }
      const Eigen::Vector3d truth = scene.beacon_in_base.translation();
      range_err.push_back(std::abs(est.head<2>().norm() - truth.head<2>().norm()) / truth.head<2>().norm());
    }
    ASSERT_GT(range_err.size(), 200u);
    auto quantile = [](std::vector<double> v, double q) {
      std::sort(v.begin(), v.end());
      return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
    };
    const double median_px = quantile(centre_err, 0.5), p90_px = quantile(centre_err, 0.9);
    const double p90_range = quantile(range_err, 0.9), worst_range = quantile(range_err, 1.0);
    const char* what = independent ? "drawn discs" : "simulator";
    std::printf(
        "[ ir centres ] %s, %zu beacons 0.8-3.5 m: LED centre error median %.3f px, p90 %.3f px; range error "
        "p90 %.1f %%, worst %.1f %%\n",
        what, range_err.size(), median_px, p90_px, 100 * p90_range, 100 * worst_range);
    // 0.04 px here; the enclosing circles' centres alone are 0.16-0.24 px off.
    EXPECT_LE(median_px, 0.1) << what;
    EXPECT_LE(p90_range, 0.05) << what;
  }
}

TEST(IrDetector, FloorReflectionsLampsAndASecondSourceDoNotWin) {
  Rig rig;
  sim::IrScene scene;
  scene.beacon_in_base = sim::beacon_facing(2.0, 0.3, kChestM, 0.0);
  scene.floor_reflections = true;
  scene.lamps = {Eigen::Vector3d(3.0, -1.5, 2.4)};
  scene.point_sources = {Eigen::Vector3d(2.5, -1.0, 1.0)};
  Eigen::Vector3d est;
  ASSERT_TRUE(rig.run(scene, est));
  EXPECT_NEAR(est.x(), 2.0, 0.1);
  EXPECT_NEAR(est.y(), 0.3, 0.05);
  EXPECT_NEAR(est.z(), kChestM, 0.1) << "the reflection below the floor must not be taken";
  for (const BeaconDetection& d : rig.found) {
    for (int i = 0; i < d.pose_count; ++i) {
      const PoseSolution& p = d.poses[static_cast<std::size_t>(i)];
      EXPECT_TRUE(is_upright(rig.camera, p));
      // Nor among the others: a tracking window that followed it would track the floor.
      EXPECT_GT((rig.camera.base_from_camera() * p.translation).z(), 0.0) << "a beacon below the floor";
    }
  }
}

TEST(IrDetector, AHiddenLedGivesNoDetectionRatherThanAWrongOne) {
  Rig rig;
  sim::IrScene scene;
  scene.beacon_in_base = sim::beacon_facing(1.5, 0.0, kChestM, 0.0);
  scene.hidden = (1u | 8u) << 1;  // the left LED and its reflection
  Eigen::Vector3d est;
  EXPECT_FALSE(rig.run(scene, est));
  scene.hidden = 0;
  scene.beacon_visible = false;
  EXPECT_FALSE(rig.run(scene, est));
  cv::Mat wrong(10, 10, CV_8UC3);
  EXPECT_EQ(rig.detector.detect(wrong, {}, rig.found), 0) << "a colour frame is refused, not misread";
  EXPECT_EQ(rig.detector.detect(cv::Mat(), {}, rig.found), 0);
}

TEST(IrDetector, TurnedPucksAndTheMirrorSolution) {
  // The puck turned 35° away: the detector returns every pose the triangle admits, the true one among them.
  Rig rig;
  for (double yaw : {-0.6, 0.6}) {
    sim::IrScene scene;
    scene.beacon_in_base = sim::beacon_facing(1.5, 0.2, kChestM, yaw);
    Eigen::Vector3d est;
    ASSERT_TRUE(rig.run(scene, est)) << yaw;
    const BeaconDetection& d = rig.found[0];
    const Eigen::Matrix3d truth =
        rig.camera.base_from_camera().linear().transpose() * scene.beacon_in_base.linear();
    double best_angle = 10;
    for (int i = 0; i < d.pose_count; ++i) {
      best_angle = std::min(
          best_angle,
          Eigen::AngleAxisd(truth.transpose() * d.poses[static_cast<std::size_t>(i)].rotation).angle());
    }
    std::printf(
        "[ turned     ] yaw %+.1f rad: %d solutions, nearest to the truth %.3f rad off, first is %.3f rad "
        "off\n",
        yaw, d.pose_count, best_angle, Eigen::AngleAxisd(truth.transpose() * d.poses[0].rotation).angle());
    EXPECT_GE(d.pose_count, 1);
    EXPECT_LT(best_angle, 0.1) << "the true pose is among the candidates";
    EXPECT_NEAR(est.head<2>().norm(), std::hypot(1.5, 0.2), 0.1);
  }
}

TEST(IrDetector, EdgeOnPuckIsNotReported) {
  Rig rig;
  sim::IrScene scene;
  scene.beacon_in_base = sim::beacon_facing(1.5, 0.0, kChestM, 1.5);  // nearly edge-on: the LEDs face away
  Eigen::Vector3d est;
  EXPECT_FALSE(rig.run(scene, est));
}

TEST(IrDetector, SearchesTheRegionOfInterestFirst) {
  Rig rig;
  sim::IrScene scene;
  scene.beacon_in_base = sim::beacon_facing(2.0, 0.0, kChestM, 0.0);
  std::array<Eigen::Vector2d, 3> px;
  ASSERT_TRUE(rig.renderer.led_pixels(scene, px));
  const cv::Rect roi(static_cast<int>(px[1].x()) - 30, static_cast<int>(px[0].y()) - 30, 80, 80);
  Eigen::Vector3d est;
  ASSERT_TRUE(rig.run(scene, est, roi));
  EXPECT_TRUE(rig.detector.stats().used_roi);
  // A window elsewhere falls back to the whole frame.
  ASSERT_TRUE(rig.run(scene, est, cv::Rect(0, 0, 40, 40)));
  EXPECT_FALSE(rig.detector.stats().used_roi);
  EXPECT_NEAR(est.x(), 2.0, 0.15);
}

TEST(PoseSolver, WarmStartConvergesInFewIterations) {
  const BeaconGeometry g{0.2, 0.14};
  const NewtonPoseSolver solver(g, 1e-10, 30);
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix() *
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d t(0.3, -0.2, 2.0);
  std::array<Eigen::Vector3d, 3> rays;
  const auto leds = g.leds();
  for (std::size_t i = 0; i < 3; ++i) rays[i] = (r * leds[i] + t).normalized();
  const PoseSolution warm =
      solver.solve(rays, Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()).toRotationMatrix() * r,
                   t + Eigen::Vector3d(0.02, 0, 0.05));
  EXPECT_TRUE(warm.converged);
  EXPECT_LE(warm.iterations, 6);
  EXPECT_LT((warm.translation - t).norm(), 1e-6);
  std::array<PoseSolution, kMaxPoseSolutions> cold;
  const int n = solver.solve_cold(rays, cold);
  ASSERT_GE(n, 1);
  double nearest = 1e9;
  for (int i = 0; i < n; ++i)
    nearest = std::min(nearest, (cold[static_cast<std::size_t>(i)].translation - t).norm());
  EXPECT_LT(nearest, 1e-6) << "the cold starts find the true pose among the solutions";
}

// Tracking: the warm solve finds the solution the prior is near, its mirror twin is kept beside it, and the
// order follows the prior, so that a prior near the twin brings the twin first.
TEST(PoseSolver, TrackedSolveKeepsTheMirrorTwinAndFollowsThePrior) {
  const BeaconGeometry g{0.2, 0.14};
  const NewtonPoseSolver solver(g, 1e-10, 30);
  const Eigen::Vector3d t(0.2, 0.1, 2.5);
  const Eigen::Vector3d z = -t.normalized();
  Eigen::Matrix3d facing;
  facing.col(2) = z;
  facing.col(1) = (Eigen::Vector3d(0, -1, 0) - z * z.dot(Eigen::Vector3d(0, -1, 0))).normalized();
  facing.col(0) = facing.col(1).cross(z);
  const Eigen::Matrix3d r = facing * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()).toRotationMatrix();
  std::array<Eigen::Vector3d, 3> rays;
  const auto leds = g.leds();
  for (std::size_t i = 0; i < 3; ++i) rays[i] = (r * leds[i] + t).normalized();
  const Eigen::Matrix3d nudge = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()).toRotationMatrix();
  std::array<PoseSolution, kMaxPoseSolutions> out;
  const int n = solver.solve_tracked(rays, nudge * r, t + Eigen::Vector3d(0.02, 0, 0.03), out);
  ASSERT_EQ(n, 2) << "the warm solution and its twin";
  EXPECT_LT((out[0].translation - t).norm(), 1e-6);
  EXPECT_LT(Eigen::AngleAxisd(out[0].rotation.transpose() * r).angle(), 1e-6);
  // The twin is the puck turned the other way: it fits the rays as well.
  EXPECT_GT(Eigen::AngleAxisd(out[1].rotation.transpose() * r).angle(), 0.3);
  EXPECT_LT(out[1].error_rad, 1e-7);  // acos of a dot product near 1 resolves about 1e-8 rad
  // A prior near the twin: the same two solutions, the twin first.
  const PoseSolution twin = out[1];
  std::array<PoseSolution, kMaxPoseSolutions> again;
  ASSERT_EQ(solver.solve_tracked(rays, twin.rotation, twin.translation, again), 2);
  EXPECT_LT((again[0].translation - twin.translation).norm(), 1e-6);
  EXPECT_LT((again[1].translation - t).norm(), 1e-6);
}

}  // namespace
}  // namespace followd::perception

namespace followd::perception {
namespace {

// A coded beacon in its pulse (apex dark): its two base LEDs are reported where it stands, across range and
// bearing, with the floor's reflections in view; with its apex lit, a triangle and no pair.
TEST(IrDetector, CodedBeaconWithItsApexDarkIsPlacedByItsBase) {
  Rig rig;
  rig.config.beacon.blink_period_s = 0.5;
  rig.detector.set_config(rig.config.beacon);
  int tested = 0;
  double worst_rel = 0, worst_bearing = 0;
  for (double range : {0.8, 1.5, 3.0, 4.5}) {
    for (double bearing_deg : {-60.0, -20.0, 0.0, 35.0, 70.0}) {
      const double b = bearing_deg * std::numbers::pi / 180;
      sim::IrScene scene;
      scene.beacon_in_base = sim::beacon_facing(range * std::cos(b), range * std::sin(b), kChestM, 0.0);
      scene.floor_reflections = true;
      scene.apex_level = 0.0;
      Eigen::Vector3d best;
      ASSERT_TRUE(rig.run(scene, best)) << range << " m at " << bearing_deg << "°";
      ASSERT_FALSE(rig.found[0].apex_lit) << range << " m at " << bearing_deg << "°";
      EXPECT_EQ(std::count_if(rig.found.begin(), rig.found.end(),
                              [](const BeaconDetection& d) { return !d.apex_lit; }),
                1)
          << "one pair, not the reflections' " << range << " m at " << bearing_deg << "°";
      for (const BeaconDetection& d : rig.found) {
        EXPECT_FALSE(d.apex_lit) << "no triangle of the base and its reflections at " << range << " m, "
                                 << bearing_deg << "°";
      }
      const Eigen::Vector3d truth = scene.beacon_in_base.translation();
      worst_rel = std::max(worst_rel, std::abs(best.head<2>().norm() - range) / range);
      worst_bearing = std::max(worst_bearing, std::abs(std::atan2(best.y(), best.x()) - b));
      EXPECT_NEAR(best.z(), truth.z(), 0.1 * range);
      ++tested;
      scene.apex_level = 1.0;
      ASSERT_TRUE(rig.run(scene, best));
      for (const BeaconDetection& d : rig.found) EXPECT_TRUE(d.apex_lit) << range << " m, " << bearing_deg;
    }
  }
  EXPECT_EQ(tested, 20);
  EXPECT_LT(worst_rel, 0.05);
  EXPECT_LT(worst_bearing, 0.02);
  std::printf("dark apex: worst range error %.1f %%, worst bearing error %.4f rad\n", 100 * worst_rel,
              worst_bearing);
}

// Without a code configured, a beacon whose apex is dark is no beacon (the detector as the paper has it).
TEST(IrDetector, SteadyBeaconConfigReportsNoPairs) {
  Rig rig;
  sim::IrScene scene;
  scene.beacon_in_base = sim::beacon_facing(1.5, 0.2, kChestM, 0.0);
  scene.apex_level = 0.0;
  Eigen::Vector3d best;
  EXPECT_FALSE(rig.run(scene, best));
}

// A pair is reported only where the apex's place is dark. A lit beacon whose triangle is refused (here its
// legs are shorter than min_side_px, its base is not) leaves its base LEDs free: they are still no pair,
// since the apex shines where a dark beacon's apex would be.
TEST(IrDetector, PairsNeedTheApexPlaceDark) {
  Rig rig;
  rig.config.beacon.blink_period_s = 0.5;
  rig.detector.set_config(rig.config.beacon);
  sim::IrScene scene;
  scene.beacon_in_base = sim::beacon_facing(2.0, 0.0, kChestM, 0.0);
  Eigen::Vector3d best;
  ASSERT_TRUE(rig.run(scene, best));
  ASSERT_TRUE(rig.found[0].apex_lit);
  const auto& px = rig.found[0].points_px;
  const double leg = cv::norm(px[0] - px[1]), base = cv::norm(px[1] - px[2]);
  ASSERT_LT(leg + 2, base);
  rig.config.beacon.min_side_px = 0.5 * (leg + base);
  rig.detector.set_config(rig.config.beacon);
  scene.apex_level = 0.0;
  ASSERT_TRUE(rig.run(scene, best)) << "the dark-apex beacon is reported by its base";
  ASSERT_FALSE(rig.found[0].apex_lit);
  scene.apex_level = 1.0;
  EXPECT_FALSE(rig.run(scene, best)) << rig.found.size() << " found: a lit apex where the pair's would be";
}

// A coded beacon in its pulse, tracked, with another light below and beside it (another wearer's LED showing
// past the person): the dark base and that light make a triangle that solves nearer, elsewhere. The pair
// agrees with the tracked beacon and is kept; the triangle, which shares its blobs, is not.
TEST(IrDetector, ADarkApexBaseAndAnotherLightAreNoTriangleWhileTheBeaconIsTracked) {
  Rig rig;
  rig.config.beacon.blink_period_s = 0.5;
  rig.detector.set_config(rig.config.beacon);
  IrDebug debug;
  int ghosts_solved = 0, tested = 0;
  for (const double range : {1.1, 1.6}) {
    sim::IrScene scene;
    scene.beacon_in_base = sim::beacon_facing(range, -0.1, kChestM, 0.0);
    Eigen::Vector3d lit;
    ASSERT_TRUE(rig.run(scene, lit));
    const PoseSolution prior = rig.found[0].poses[0];
    scene.apex_level = 0.0;
    // The beacon's right LED (as the robot sees it) in the base frame; the light below it and to the right.
    const Eigen::Vector3d right_led =
        scene.beacon_in_base *
        Eigen::Vector3d(-0.5 * rig.config.beacon.width_m, -rig.config.beacon.height_m / 3, 0);
    for (const double dx : {0.0, 0.2}) {
      for (double dy = 0.05; dy <= 0.301; dy += 0.05) {
        for (double dz = 0.05; dz <= 0.251; dz += 0.05) {
          scene.point_sources = {right_led + Eigen::Vector3d(dx, -dy, -dz)};
          rig.detector.set_prior(&prior);
          rig.detector.set_debug(&debug);
          debug.clear();
          Eigen::Vector3d best;
          const bool any = rig.run(scene, best);
          rig.detector.set_debug(nullptr);
          const bool ghost = std::any_of(debug.triangles.begin(), debug.triangles.end(), [](const auto& t) {
            return t.verdict == TriangleVerdict::kDetected;
          });
          if (!ghost) continue;  // no triangle of the base and the light solved here: nothing to settle
          ++ghosts_solved;
          const std::string where = std::to_string(range) + " m, light +" + std::to_string(dx) + " -" +
                                    std::to_string(dy) + " -" + std::to_string(dz);
          ASSERT_TRUE(any) << where;
          ASSERT_EQ(rig.found.size(), 1u) << where << ": the pair only";
          EXPECT_FALSE(rig.found[0].apex_lit) << where;
          EXPECT_LT((best - lit).norm(), 0.1) << where;
          ++tested;
        }
      }
    }
  }
  EXPECT_GT(ghosts_solved, 3) << "the lights must make triangles with the base for the test to test anything";
  std::printf("dark apex beside another light: %d placings made a triangle with the base\n", ghosts_solved);
}

// A coded beacon in its pulse, and behind it and to its right another wearer's beacon, one of its base LEDs
// hidden (a crowd walking close): that beacon's apex, lower in the image for standing farther, is nearly
// level with the pulsing beacon's far base LED, and the two make a pair of their own. Each blob is in one
// pair, the most level first: the pulsing beacon's own base is reported, where it stands.
TEST(IrDetector, APulsingBeaconsBaseIsReportedBesideAnotherWearersLeds) {
  Rig rig;
  rig.config.beacon.blink_period_s = 0.5;
  rig.detector.set_config(rig.config.beacon);
  int placings = 0;
  std::ptrdiff_t rival_pairs = 0;
  for (const double range : {1.0, 1.2}) {
    sim::IrScene scene;
    scene.beacon_in_base = sim::beacon_facing(range, 0.0, kChestM, 0.0);
    Eigen::Vector3d lit;
    ASSERT_TRUE(rig.run(scene, lit));
    const PoseSolution prior = rig.found[0].poses[0];  // tracked
    rig.detector.set_prior(&prior);
    scene.apex_level = 0.0;
    for (const double behind : {0.4, 0.5, 0.6}) {
      for (double right = 0.3; right <= 0.551; right += 0.05) {
        for (const unsigned hidden : {2u, 4u}) {  // the other's left or right base LED
          scene.other_beacons = {{sim::beacon_facing(range + behind, -right, kChestM, 0.0), hidden, 1.0}};
          Eigen::Vector3d best;
          const std::string where = std::to_string(range) + " m, the other " + std::to_string(behind) +
                                    " m behind, " + std::to_string(right) + " m right, hidden " +
                                    std::to_string(hidden);
          ASSERT_TRUE(rig.run(scene, best)) << where;
          ++placings;
          auto own = [&](const BeaconDetection& d) {
            return !d.apex_lit && (rig.camera.base_from_camera() * d.poses[0].translation - lit).norm() < 0.1;
          };
          EXPECT_TRUE(std::any_of(rig.found.begin(), rig.found.end(), own))
              << where << ": the beacon's own base is not reported (" << rig.found.size() << " found)";
          rival_pairs += std::count_if(rig.found.begin(), rig.found.end(),
                                       [&](const BeaconDetection& d) { return !d.apex_lit && !own(d); });
        }
      }
    }
    rig.detector.set_prior(nullptr);
  }
  std::printf("pulsing beacon beside another's: %d placings, %td other pairs reported beside its base\n",
              placings, rival_pairs);
}

// Two wearers side by side at 1.1 m, the one on the right a little nearer, their body hiding the other's
// base LEDs: the hidden beacon's apex and the other's apex and left base LED make a triangle 60-70 degrees
// off upright, which solves between the two. A worn puck is within 60 degrees of upright: that triangle is
// no beacon, and the one beacon seen whole is reported where it stands.
TEST(IrDetector, ATriangleOfTwoBeaconsLedsTiltedOffUprightIsNoBeacon) {
  Rig rig;
  int mixed = 0;
  for (const double right : {0.15, 0.17, 0.19}) {
    for (const double nearer : {0.03, 0.05, 0.08}) {
      sim::IrScene scene;
      scene.beacon_in_base = sim::beacon_facing(1.16, 0.0, kChestM, 0.0);
      scene.hidden = 2u | 4u;  // its base LEDs, behind the other's body
      const Eigen::Isometry3d other = sim::beacon_facing(1.16 - nearer, -right, kChestM, 0.0);
      scene.other_beacons = {{other, 4u, 1.0}};  // its right base LED out of view
      Eigen::Vector3d best;
      (void)rig.run(scene, best);
      for (const BeaconDetection& d : rig.found) {
        const Eigen::Vector3d at = rig.camera.base_from_camera() * d.poses[0].translation;
        const double to_hidden = (at - scene.beacon_in_base.translation()).norm();
        const double to_other = (at - other.translation()).norm();
        if (to_hidden > 0.03 && to_other > 0.03) ++mixed;
        EXPECT_FALSE(to_hidden > 0.03 && to_other > 0.03)
            << right << " m right, " << nearer << " m nearer: a triangle of both beacons' LEDs at "
            << at.transpose() << " (quality " << d.quality << ")";
      }
    }
  }
  std::printf("two beacons side by side, one's base hidden: %d triangles of both beacons' LEDs\n", mixed);
}

}  // namespace
// One rule for triangles that share LEDs (a beacon's LEDs and another light make a triangle too): of those
// that share a blob only one is kept, the one that agrees with the tracked beacon when there is one, else the
// best; a beacon that shares nothing is kept whatever its quality.
TEST(IrDetector, OfTrianglesThatShareABlobTheTrackedBeaconsIsKept) {
  auto detection = [](std::array<cv::Point2f, 3> px, double z_m, double quality) {
    BeaconDetection d;
    d.points_px = px;
    d.poses[0].translation = Eigen::Vector3d(0, 0, z_m);
    d.pose_count = 1;
    d.quality = quality;
    return d;
  };
  const BeaconDetection beacon = detection({{{100, 80}, {90, 100}, {110, 100}}}, 1.2, 0.6);
  const BeaconDetection ghost = detection({{{100, 80}, {90, 100}, {140, 110}}}, 0.4, 0.8);  // its apex
  const BeaconDetection other = detection({{{300, 80}, {290, 100}, {310, 100}}}, 3.0, 0.3);
  std::vector<BeaconDetection> found = {beacon, ghost, other};
  EXPECT_EQ(drop_ghosts(found, 0, nullptr), 1u);
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[0].quality, 0.8) << "no prior: the better of the two that share a blob";
  EXPECT_EQ(found[1].quality, 0.3) << "the beacon that shares nothing is kept";
  PoseSolution prior;
  prior.translation = Eigen::Vector3d(0, 0.05, 1.25);  // the beacon, tracked a frame ago
  found = {ghost, beacon, other};
  EXPECT_EQ(drop_ghosts(found, 0, &prior), 1u);
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[0].quality, 0.6) << "the tracked beacon, not the better-shaped ghost";
  EXPECT_EQ(found[1].quality, 0.3);
  // Found[0..from) are kept already (the person's window): a later one that shares their blob goes.
  found = {beacon, ghost, other};
  EXPECT_EQ(drop_ghosts(found, 1, nullptr), 1u);
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[0].quality, 0.6);
}

// A triangle of the person's LEDs and another light solves nearer along the same rays, so lower: below the
// height a beacon is worn at (beacon.min_height_m) it is no beacon, nor is a puck held that low.
TEST(IrDetector, APuckBelowTheHeightItIsWornAtIsNotABeacon) {
  Rig rig;
  sim::IrScene scene;
  scene.beacon_in_base = sim::beacon_facing(1.2, 0.1, 0.45, 0.0);
  Eigen::Vector3d est;
  EXPECT_FALSE(rig.run(scene, est)) << "a puck at the lens's height, below beacon.min_height_m";
  rig.config.beacon.min_height_m = 0.3;
  rig.detector.set_config(rig.config.beacon);
  ASSERT_TRUE(rig.run(scene, est)) << "with the band lowered";
  EXPECT_NEAR(est.z(), 0.45, 0.05);
  rig.config.beacon.max_height_m = 0.4;
  rig.detector.set_config(rig.config.beacon);
  EXPECT_FALSE(rig.run(scene, est)) << "above beacon.max_height_m";
}

// The whole-frame search looks only at the rows where a worn beacon can be seen: every LED of a puck worn
// between beacon.min_height_m and max_height_m, near or far, at any bearing the lens sees, turned or tilted
// as far as a worn puck is, lies in them; the floor in front of the robot does not.
TEST(IrDetector, TheWornRowsHoldEveryWornBeaconAndNotTheFloor) {
  Rig rig;
  const cv::Rect rows = worn_rows(rig.camera, rig.config.beacon, 0);
  ASSERT_GT(rows.area(), 0);
  EXPECT_EQ(rows.width, 640);
  const Eigen::Isometry3d cam_from_base = rig.camera.base_from_camera().inverse();
  int seen = 0;
  for (double range : {0.3, 0.5, 1.0, 2.0, 4.0, 8.0, 20.0, 100.0}) {
    for (double bearing_deg = -100; bearing_deg <= 100; bearing_deg += 10) {
      for (double height : {rig.config.beacon.min_height_m, kChestM, rig.config.beacon.max_height_m}) {
        for (double tilt_deg : {-50.0, 0.0, 50.0}) {
          const double b = bearing_deg * std::numbers::pi / 180;
          const Eigen::Isometry3d pose =
              sim::beacon_facing(range * std::cos(b), range * std::sin(b), height, 0.0) *
              Eigen::AngleAxisd(tilt_deg * std::numbers::pi / 180, Eigen::Vector3d::UnitZ());
          for (const Eigen::Vector3d& led : rig.geometry.leds()) {
            Eigen::Vector2d px;
            if (!rig.camera.project(cam_from_base * (pose * led), px) || px.x() < 0 || px.x() >= 640 ||
                px.y() < 0 || px.y() >= 480) {
              continue;
            }
            ++seen;
            ASSERT_GE(px.y(), rows.y) << range << " m, " << bearing_deg << " deg, " << height << " m high";
            ASSERT_LT(px.y(), rows.y + rows.height)
                << range << " m, " << bearing_deg << " deg, " << height << " m high, tilted " << tilt_deg;
          }
        }
      }
    }
  }
  EXPECT_GT(seen, 1000);
  std::printf("[ worn rows ] %d to %d of 480\n", rows.y, rows.y + rows.height);
  // The floor 1-3 m ahead lies below them, and so does nearly half the frame.
  for (double ahead : {1.0, 2.0, 3.0}) {
    Eigen::Vector2d px;
    ASSERT_TRUE(rig.camera.project(cam_from_base * Eigen::Vector3d(ahead, 0, 0), px));
    EXPECT_GT(px.y(), rows.y + rows.height) << ahead << " m ahead";
  }
  EXPECT_LT(rows.y + rows.height, 0.6 * 480);
  // A lens mounted above the lowest worn height sees beacons below its horizon too.
  rig.config.camera(CameraId::kFront).z_m = 1.5;
  const CameraModel high(simulated_fisheye(), rig.config.camera(CameraId::kFront));
  EXPECT_GT(worn_rows(high, rig.config.beacon, 0).br().y, 0.75 * 480);
}

}  // namespace followd::perception
