// SPDX-License-Identifier: Apache-2.0
// `followd detect`: runs a detector on image files and prints one JSON object per image.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "app/cli.hpp"
#include "app/config_load.hpp"
#include "perception/aruco_detector.hpp"
#include "perception/ir_detector.hpp"

namespace followd::app {
namespace {

std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      o += b;
      continue;
    }
    o += c;
  }
  return o;
}

void vec3(std::ostringstream& o, const Eigen::Vector3d& v) {
  o << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
}

}  // namespace

int cmd_detect(const Args& args) {
  std::string camera_info, detector = "ir";
  std::vector<std::string> images;
  CommonOptions common = args.common;
  bool any_marker = true;
  for (std::size_t i = 0; i < args.rest.size(); ++i) {
    const std::string& w = args.rest[i];
    const bool v = i + 1 < args.rest.size();
    if (w == "--camera" && v) {
      camera_info = args.rest[++i];
    } else if (w == "--detector" && v) {
      detector = args.rest[++i];
    } else if (w == "--beacon-width-m" && v) {
      common.overrides.push_back("beacon.width_m=" + args.rest[++i]);
    } else if (w == "--beacon-height-m" && v) {
      common.overrides.push_back("beacon.height_m=" + args.rest[++i]);
    } else if (w == "--dictionary" && v) {
      common.overrides.push_back("aruco.dictionary=" + args.rest[++i]);
    } else if (w == "--marker-id" && v) {
      common.overrides.push_back("aruco.marker_id=" + args.rest[++i]);
      any_marker = false;
    } else if (w == "--marker-length-m" && v) {
      common.overrides.push_back("aruco.marker_length_m=" + args.rest[++i]);
    } else if (w.starts_with("--")) {
      std::fprintf(stderr, "followd detect: unknown option '%s' (see followd detect --help)\n", w.c_str());
      return kExitUsage;
    } else {
      images.push_back(w);
    }
  }
  if (detector != "ir" && detector != "aruco") {
    std::fprintf(stderr, "followd detect: --detector must be ir or aruco, not '%s'\n", detector.c_str());
    return kExitUsage;
  }
  if (images.empty()) {
    std::fprintf(stderr, "followd detect: no images given\n");
    return kExitUsage;
  }
  const ConfigLoader loader =
      common.config_given ? load_from_args(common) : load_config("", common.overrides, true);
  if (!report_config_errors(loader)) return kExitConfig;
  const Config& config = loader.config();
  perception::Intrinsics k = perception::simulated_fisheye();
  if (!camera_info.empty()) {
    auto loaded = perception::load_camera_info(camera_info);
    if (!loaded) {
      std::fprintf(stderr, "followd detect: %s\n", loaded.error().message.c_str());
      return kExitConfig;
    }
    k = *loaded;
  }
  // Positions are reported in the camera's own optical frame.
  const perception::CameraModel camera(k, CameraConfig{});
  perception::IrBeaconDetector ir(config.beacon, camera);
  // No mount is given with an image (the camera stands at the optical frame's origin), so there is no floor
  // to tell a reflection by: every beacon the pose solver accepts is reported, below the axis too.
  ir.set_floor_known(false);
  perception::ArucoDetector aruco(config.aruco, camera, any_marker);
  std::vector<perception::BeaconDetection> beacons;
  std::vector<perception::MarkerDetection> markers;
  int failures = 0;
  cv::utils::logging::setLogLevel(
      cv::utils::logging::LOG_LEVEL_ERROR);  // unreadable images get a JSON line instead
  for (const std::string& path : images) {
    cv::Mat gray = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (gray.empty()) {
      std::printf("{\"image\": \"%s\", \"error\": \"cannot read the image\"}\n", json_escape(path).c_str());
      ++failures;
      continue;
    }
    if (gray.cols != k.width || gray.rows != k.height) {
      std::printf("{\"image\": \"%s\", \"error\": \"image is %dx%d, the camera model %dx%d\"}\n",
                  json_escape(path).c_str(), gray.cols, gray.rows, k.width, k.height);
      ++failures;
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    std::ostringstream o;
    o.precision(6);
    if (detector == "ir") {
      ir.detect(gray, {}, beacons);
    } else {
      aruco.detect(gray, {}, markers);
    }
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    o << "{\"image\": \"" << json_escape(path) << "\", \"time_ms\": " << ms << ", \"detections\": [";
    bool first = true;
    auto emit = [&](const Eigen::Vector3d& t, double reproj, const auto& points, int id) {
      o << (first ? "" : ", ") << "{\"t_cam_m\": ";
      vec3(o, t);
      o << ", \"range_m\": " << t.norm() << ", \"bearing_rad\": " << std::atan2(-t.x(), t.z())
        << ", \"reprojection_px\": " << reproj << ", \"points_px\": [";
      for (std::size_t i = 0; i < points.size(); ++i)
        o << (i ? ", " : "") << "[" << points[i].x << ", " << points[i].y << "]";
      o << "]";
      if (id >= 0) o << ", \"marker_id\": " << id;
      o << "}";
      first = false;
    };
    if (detector == "ir") {
      for (const auto& b : beacons) emit(b.poses[0].translation, b.reprojection_px, b.points_px, -1);
    } else {
      for (const auto& m : markers) emit(m.t_cam, m.reprojection_px, m.corners_px, m.id);
    }
    o << "]}";
    std::printf("%s\n", o.str().c_str());
  }
  return failures == static_cast<int>(images.size()) ? kExitNoInput : kExitOk;
}

}  // namespace followd::app
