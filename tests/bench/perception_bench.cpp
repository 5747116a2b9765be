// SPDX-License-Identifier: Apache-2.0
// The beacon pose solver against OpenCV's P3P solvers on the same 10 000 random poses with 0.5 px noise, and
// the per-frame cost of both detectors at 640x480, full frame and tracked (region of interest).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "perception/aruco_detector.hpp"
#include "perception/ir_detector.hpp"
#include "sim/ir_renderer.hpp"
#include "sim/marker_renderer.hpp"

namespace followd::perception {
namespace {

struct Case {
  std::array<Eigen::Vector3d, 3> rays;
  std::array<cv::Point2d, 3> normalised;
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
};

const BeaconGeometry kGeometry{0.20, 0.14};

const std::vector<Case>& cases() {
  static const std::vector<Case> all = [] {
    const CameraModel camera(simulated_fisheye(), CameraConfig{});
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1, 1);
    std::normal_distribution<double> px_noise(0, 0.5);
    std::vector<Case> out;
    const auto leds = kGeometry.leds();
    while (out.size() < 10000) {
      Case c;
      const double range = 1.0 + 1.5 * (u(rng) + 1);
      const double az = 0.9 * u(rng), el = 0.4 * u(rng);  // within ±50° where the pinhole solvers still work
      c.t = range * Eigen::Vector3d(std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el));
      // Facing the camera, then turned up to ±35° about each axis.
      const Eigen::Vector3d z = -c.t.normalized();
      const Eigen::Vector3d y = (Eigen::Vector3d(0, -1, 0) - z * z.y() * -1.0).normalized();
      Eigen::Matrix3d facing;
      facing.col(2) = z;
      facing.col(1) = (y - z * z.dot(y)).normalized();
      facing.col(0) = facing.col(1).cross(z);
      c.r = facing * Eigen::AngleAxisd(0.6 * u(rng), Eigen::Vector3d::UnitY()).toRotationMatrix() *
            Eigen::AngleAxisd(0.6 * u(rng), Eigen::Vector3d::UnitX()).toRotationMatrix();
      bool ok = true;
      for (std::size_t i = 0; i < 3; ++i) {
        Eigen::Vector2d px;
        if (!camera.project(c.r * leds[i] + c.t, px)) ok = false;
        px += Eigen::Vector2d(px_noise(rng), px_noise(rng));
        c.rays[i] = camera.unproject(px);
        c.normalised[i] = {c.rays[i].x() / c.rays[i].z(), c.rays[i].y() / c.rays[i].z()};
      }
      if (ok) out.push_back(c);
    }
    return out;
  }();
  return all;
}

void report(benchmark::State& state, std::vector<double>& errors) {
  std::sort(errors.begin(), errors.end());
  if (errors.empty()) return;
  state.counters["median_err_mm"] = 1000 * errors[errors.size() / 2];
  state.counters["p95_err_mm"] = 1000 * errors[errors.size() * 95 / 100];
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(cases().size()));
}

// The prior a tracker has one frame later: a few degrees and centimetres off the truth.
const Eigen::Matrix3d kPriorNudge =
    Eigen::AngleAxisd(0.05, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
const Eigen::Vector3d kPriorOffsetM(0.03, -0.02, 0.04);

void BM_PoseNewtonWarm(benchmark::State& state) {
  const NewtonPoseSolver solver(kGeometry, 1e-10, 30);
  std::array<PoseSolution, kMaxPoseSolutions> sols;
  std::vector<double> errors;
  for (auto _ : state) {
    errors.clear();
    for (const Case& c : cases()) {
      // As the tracker does: of the warm solution and its mirror twin, the one nearest the prior.
      const int n = solver.solve_tracked(c.rays, kPriorNudge * c.r, c.t + kPriorOffsetM, sols);
      errors.push_back(n > 0 ? (sols[0].translation - c.t).norm() : 1e9);
    }
  }
  report(state, errors);
}

void BM_PoseNewtonCold(benchmark::State& state) {
  const NewtonPoseSolver solver(kGeometry, 1e-10, 30);
  std::vector<double> errors;
  std::array<PoseSolution, kMaxPoseSolutions> sols;
  double found = 0;
  for (auto _ : state) {
    errors.clear();
    found = 0;
    for (const Case& c : cases()) {
      const int n = solver.solve_cold(c.rays, sols);
      found += n;
      double best = 1e9;
      for (int i = 0; i < n; ++i)
        best = std::min(best, (sols[static_cast<std::size_t>(i)].translation - c.t).norm());
      errors.push_back(best);  // the solution a tracker's prior would pick
    }
  }
  report(state, errors);
  state.counters["solutions"] = found / static_cast<double>(cases().size());  // distinct, per solve
}

// `by_prior`: of the up to four solutions keep the one nearest the prior, as a tracker must (it has no
// truth); otherwise the one nearest the truth, the best any choice could do.
void opencv_p3p(benchmark::State& state, int flags, bool by_prior = false) {
  const auto leds = kGeometry.leds();
  const std::vector<cv::Point3d> object = {
      {leds[0].x(), leds[0].y(), 0}, {leds[1].x(), leds[1].y(), 0}, {leds[2].x(), leds[2].y(), 0}};
  const cv::Mat k = cv::Mat::eye(3, 3, CV_64F);
  std::vector<double> errors;
  std::vector<cv::Mat> rvecs, tvecs;
  std::vector<cv::Point2d> image(3);
  for (auto _ : state) {
    errors.clear();
    for (const Case& c : cases()) {
      for (std::size_t i = 0; i < 3; ++i) image[i] = c.normalised[i];
      const int n = cv::solveP3P(object, image, k, cv::noArray(), rvecs, tvecs, flags);
      double best = 1e9, nearest = 1e9;
      const Eigen::Vector3d prior = c.t + kPriorOffsetM;
      for (int i = 0; i < n; ++i) {
        const cv::Mat& t = tvecs[static_cast<std::size_t>(i)];
        const Eigen::Vector3d ti(t.at<double>(0), t.at<double>(1), t.at<double>(2));
        if (!by_prior) {
          best = std::min(best, (ti - c.t).norm());
        } else if ((ti - prior).norm() < nearest) {
          nearest = (ti - prior).norm();
          best = (ti - c.t).norm();
        }
      }
      errors.push_back(best);
    }
  }
  report(state, errors);
}

void BM_PoseOpenCvAp3p(benchmark::State& state) {
  opencv_p3p(state, cv::SOLVEPNP_AP3P);
}
void BM_PoseOpenCvAp3pNearestPrior(benchmark::State& state) {
  opencv_p3p(state, cv::SOLVEPNP_AP3P, true);
}
void BM_PoseOpenCvP3p(benchmark::State& state) {
  opencv_p3p(state, cv::SOLVEPNP_P3P);
}

void BM_PoseOpenCvSqpnp(benchmark::State& state) {
  const auto leds = kGeometry.leds();
  const std::vector<cv::Point3d> object = {
      {leds[0].x(), leds[0].y(), 0}, {leds[1].x(), leds[1].y(), 0}, {leds[2].x(), leds[2].y(), 0}};
  const cv::Mat k = cv::Mat::eye(3, 3, CV_64F);
  std::vector<double> errors;
  std::vector<cv::Point2d> image(3);
  cv::Mat rvec, tvec;
  for (auto _ : state) {
    errors.clear();
    for (const Case& c : cases()) {
      for (std::size_t i = 0; i < 3; ++i) image[i] = c.normalised[i];
      if (cv::solvePnP(object, image, k, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_SQPNP)) {
        errors.push_back(
            (Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)) - c.t).norm());
      }
    }
  }
  report(state, errors);
}

void BM_PoseOpenCvIterativeWarm(benchmark::State& state) {
  const auto leds = kGeometry.leds();
  const std::vector<cv::Point3d> object = {
      {leds[0].x(), leds[0].y(), 0}, {leds[1].x(), leds[1].y(), 0}, {leds[2].x(), leds[2].y(), 0}};
  const cv::Mat k = cv::Mat::eye(3, 3, CV_64F);
  std::vector<double> errors;
  std::vector<cv::Point2d> image(3);
  for (auto _ : state) {
    errors.clear();
    for (const Case& c : cases()) {
      for (std::size_t i = 0; i < 3; ++i) image[i] = c.normalised[i];
      cv::Mat r(3, 3, CV_64F), rvec,
          tvec = (cv::Mat_<double>(3, 1) << c.t.x() + 0.03, c.t.y() - 0.02, c.t.z() + 0.04);
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) r.at<double>(i, j) = c.r(i, j);
      }
      cv::Rodrigues(r, rvec);
      try {
        if (cv::solvePnP(object, image, k, cv::noArray(), rvec, tvec, true, cv::SOLVEPNP_ITERATIVE)) {
          errors.push_back(
              (Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)) - c.t).norm());
        }
      } catch (const cv::Exception&) {
        state.SkipWithError("SOLVEPNP_ITERATIVE refuses 3 points");
        return;
      }
    }
  }
  report(state, errors);
}

BENCHMARK(BM_PoseNewtonWarm)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PoseNewtonCold)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PoseOpenCvAp3p)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PoseOpenCvAp3pNearestPrior)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PoseOpenCvP3p)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PoseOpenCvSqpnp)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PoseOpenCvIterativeWarm)->Unit(benchmark::kMillisecond);

// Per-frame cost of the detectors on rendered 640x480 frames.
struct Frames {
  Config config;
  CameraModel camera{simulated_fisheye(), config.camera(CameraId::kFront)};
  cv::Mat ir, marker;
  cv::Rect ir_roi, marker_roi;
  Frames() {
    sim::IrRenderer renderer(camera, {config.beacon.width_m, config.beacon.height_m});
    sim::IrScene scene;
    scene.beacon_in_base = sim::beacon_facing(2.0, 0.3, 1.1, 0.0);
    scene.floor_reflections = true;
    renderer.render(scene, ir);
    std::array<Eigen::Vector2d, 3> px;
    renderer.led_pixels(scene, px);
    ir_roi = cv::Rect(static_cast<int>(px[1].x()) - 40, static_cast<int>(px[0].y()) - 40, 100, 100);
    sim::MarkerScene ms;
    ms.id = static_cast<int>(config.aruco.marker_id);
    ms.length_m = config.aruco.marker_length_m;
    ms.marker_in_base = sim::beacon_facing(1.5, 0.2, 0.6, 0.0);
    sim::render_marker(camera, ms, marker);
    ArucoDetector full(config.aruco, camera);
    std::vector<MarkerDetection> found;
    full.detect(marker, {}, found);
    if (!found.empty()) {
      const cv::Rect box =
          cv::boundingRect(std::vector<cv::Point2f>(found[0].corners_px.begin(), found[0].corners_px.end()));
      marker_roi = cv::Rect(box.x - 30, box.y - 30, box.width + 60, box.height + 60);
    }
  }
};

Frames& frames() {
  static Frames f;
  return f;
}

void BM_DetectIrFullFrame(benchmark::State& state) {
  Frames& f = frames();
  IrBeaconDetector d(f.config.beacon, f.camera);
  std::vector<BeaconDetection> out;
  for (auto _ : state) benchmark::DoNotOptimize(d.detect(f.ir, {}, out));
  state.counters["found"] = static_cast<double>(out.size());
}
void BM_DetectIrTracked(benchmark::State& state) {
  Frames& f = frames();
  IrBeaconDetector d(f.config.beacon, f.camera);
  std::vector<BeaconDetection> out;
  // Tracking as the camera thread does it: the window around the last detection and its pose as the prior.
  d.detect(f.ir, {}, out);
  if (out.empty()) {
    state.SkipWithError("the full-frame detector did not find the beacon");
    return;
  }
  const PoseSolution prior = out[0].poses[0];
  d.set_prior(&prior);
  for (auto _ : state) benchmark::DoNotOptimize(d.detect(f.ir, f.ir_roi, out));
  state.counters["found"] = static_cast<double>(out.size());
}
void BM_DetectArucoFullFrame(benchmark::State& state) {
  Frames& f = frames();
  ArucoDetector d(f.config.aruco, f.camera);
  std::vector<MarkerDetection> out;
  for (auto _ : state) benchmark::DoNotOptimize(d.detect(f.marker, {}, out));
  state.counters["found"] = static_cast<double>(out.size());
}
void BM_DetectArucoTracked(benchmark::State& state) {
  Frames& f = frames();
  ArucoDetector d(f.config.aruco, f.camera);
  std::vector<MarkerDetection> out;
  for (auto _ : state) benchmark::DoNotOptimize(d.detect(f.marker, f.marker_roi, out));
  state.counters["found"] = static_cast<double>(out.size());
}
BENCHMARK(BM_DetectIrFullFrame)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DetectIrTracked)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DetectArucoFullFrame)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DetectArucoTracked)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace followd::perception

namespace followd::perception {
namespace {
// Fixed iteration counts, for instruction counts under callgrind: (cost of 120 calls − cost of 20) / 100 is
// the cost of one call without the one-time start-up.
BENCHMARK(BM_DetectIrFullFrame)->Name("Callgrind_IrFull/20")->Iterations(20);
BENCHMARK(BM_DetectIrFullFrame)->Name("Callgrind_IrFull/120")->Iterations(120);
BENCHMARK(BM_DetectIrTracked)->Name("Callgrind_IrTracked/20")->Iterations(20);
BENCHMARK(BM_DetectIrTracked)->Name("Callgrind_IrTracked/120")->Iterations(120);
BENCHMARK(BM_DetectArucoFullFrame)->Name("Callgrind_ArucoFull/20")->Iterations(20);
BENCHMARK(BM_DetectArucoFullFrame)->Name("Callgrind_ArucoFull/120")->Iterations(120);
BENCHMARK(BM_DetectArucoTracked)->Name("Callgrind_ArucoTracked/20")->Iterations(20);
BENCHMARK(BM_DetectArucoTracked)->Name("Callgrind_ArucoTracked/120")->Iterations(120);
}  // namespace
}  // namespace followd::perception
