// SPDX-License-Identifier: Apache-2.0
// `followd calibrate imu`: the BNO055's live calibration status until it is fully calibrated, then the
// profile saved in the state directory (restored at every start).
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "app/cli.hpp"
#include "app/config_load.hpp"
#include "app/signals.hpp"
#include "core/atomic_file.hpp"
#include "drivers/bno055/bno055.hpp"
#include "perception/camera_model.hpp"
#include "perception/fisheye_mapping.hpp"
#include "sim/i2c_sim.hpp"

namespace followd::app {
namespace {

int calibrate_imu(const Args& args) {
  std::string state_dir;
  double timeout_s = 600;
  for (std::size_t i = 1; i < args.rest.size(); ++i) {
    const std::string& w = args.rest[i];
    if (w == "--state-dir" && i + 1 < args.rest.size()) {
      state_dir = args.rest[++i];
    } else if (w == "--timeout" && i + 1 < args.rest.size()) {
      timeout_s = std::strtod(args.rest[++i].c_str(), nullptr);
    } else {
      std::fprintf(stderr, "followd calibrate imu: unexpected argument '%s'\n", w.c_str());
      return kExitUsage;
    }
  }
  const ConfigLoader loader = load_from_args(args.common);
  if (!report_config_errors(loader)) return kExitConfig;
  Config config = loader.config();
  if (state_dir.empty()) state_dir = config.state_dir;
  if (config.imu.device.is_disabled()) {
    std::fprintf(stderr, "followd calibrate imu: imu.device is disabled in the configuration\n");
    return kExitConfig;
  }
  std::error_code ec;
  std::filesystem::create_directories(state_dir, ec);
  if (ec) {
    std::fprintf(stderr, "followd calibrate imu: cannot create %s: %s\n", state_dir.c_str(),
                 ec.message().c_str());
    return kExitIoErr;
  }
  const std::string profile = state_dir + "/bno055-calibration.bin";
  std::unique_ptr<hal::I2cBus> bus;
  if (config.imu.device.is_sim()) {
    auto sim_bus = std::make_unique<sim::SimI2cBus>([] { return monotonic_now_ns(); });
    sim_bus->set_logging(false);
    sim_bus->attach(static_cast<std::uint8_t>(config.imu.address),
                    std::make_shared<sim::Bno055Model>([] { return monotonic_now_ns(); },
                                                       [] { return sim::ImuMotion{}; }));
    bus = std::move(sim_bus);
  } else {
    auto real = hal::open_linux_i2c(config.imu.device.value, 20 * kNsPerMs);
    if (!real) {
      std::fprintf(stderr, "followd calibrate imu: %s\n", real.error().message.c_str());
      return kExitUnavailable;
    }
    bus = std::move(*real);
  }
  // A previous profile would be restored and make the chip look calibrated: calibrate from scratch.
  std::filesystem::remove(profile, ec);
  block_termination_signals();
  bno055::Bno055 imu(*bus, config.imu, profile);
  std::printf(
      "calibrating the BNO055 on %s: keep the robot still for the gyroscope, then move it through a few\n"
      "orientations for the accelerometer%s. Ctrl-C stops.\n",
      config.imu.device.value.c_str(),
      config.imu.mode == "ndof" ? " and in a figure eight for the magnetometer" : "");
  const TimeNs end = monotonic_now_ns() + s_to_ns(timeout_s);
  std::string last;
  TimeNs due = monotonic_now_ns();
  while (monotonic_now_ns() < end) {
    const TimeNs now = monotonic_now_ns();
    if (now >= due) due = imu.step(now);
    const bno055::ImuSnapshot s = imu.latest();
    char line[160];
    std::snprintf(line, sizeof line, "%-12s system %u/3  gyroscope %u/3  accelerometer %u/3  magnetometer %s",
                  bno055::health_name(s.health), s.calib_sys, s.calib_gyr, s.calib_acc,
                  config.imu.mode == "ndof" ? (std::to_string(s.calib_mag) + "/3").c_str() : "unused");
    if (line != last) {
      std::printf("%s\n", line);
      std::fflush(stdout);
      last = line;
    }
    if (s.profile_saved) {
      if (std::filesystem::exists(profile)) {
        std::printf("fully calibrated: profile saved to %s\n", profile.c_str());
        return kExitOk;
      }
      std::fprintf(stderr,
                   "followd calibrate imu: fully calibrated but the profile could not be saved in %s\n",
                   state_dir.c_str());
      return kExitIoErr;
    }
    const TimeNs wait_ns = std::min<TimeNs>(std::max<TimeNs>(due - monotonic_now_ns(), 0), 50 * kNsPerMs);
    const int sig = wait_for_termination_signal(static_cast<int>(wait_ns / kNsPerMs));
    if (sig == SIGINT || sig == SIGTERM) {
      std::fprintf(stderr, "followd calibrate imu: stopped before the BNO055 was fully calibrated\n");
      return kExitFailure;
    }
  }
  std::fprintf(stderr, "followd calibrate imu: not fully calibrated after %.0f s\n", timeout_s);
  return kExitFailure;
}

int fit_mapping(const Args& args) {
  if (args.rest.size() != 2) {
    std::fprintf(stderr, "followd calibrate fit-mapping: expected one SAMPLES.csv\n");
    return kExitUsage;
  }
  auto samples = perception::read_mapping_samples(args.rest[1]);
  if (!samples) {
    std::fprintf(stderr, "followd calibrate fit-mapping: %s\n", samples.error().message.c_str());
    return kExitDataErr;
  }
  auto fit = perception::fit_mapping(*samples);
  if (!fit) {
    std::fprintf(stderr, "followd calibrate fit-mapping: %s\n", fit.error().message.c_str());
    return kExitDataErr;
  }
  const perception::QuadraticMap& m = fit->map;
  std::printf("%zu samples\n", fit->samples);
  std::printf("bearing: residual RMS %.4f rad, max %.4f rad\nrange:   residual RMS %.4f m, max %.4f m\n",
              fit->bearing_rms_rad, fit->bearing_max_rad, fit->range_rms_m, fit->range_max_m);
  std::printf(
      "# for cameras.<front|rear> in the configuration:\nmapping:\n  enabled: true\n"
      "  bearing: [%.9g, %.9g, %.9g]\n  range: [%.9g, %.9g, %.9g]\n",
      m.bearing[0], m.bearing[1], m.bearing[2], m.range[0], m.range[1], m.range[2]);
  return kExitOk;
}

int calibrate_fisheye(const Args& args) {
  int cols = 9, rows = 6;
  double square_m = 0.025;
  std::string output = "camera_info.yaml", name = "fisheye";
  std::vector<std::string> images;
  for (std::size_t i = 1; i < args.rest.size(); ++i) {
    const std::string& w = args.rest[i];
    const bool v = i + 1 < args.rest.size();
    if (w == "--board" && v) {
      if (std::sscanf(args.rest[++i].c_str(), "%dx%d", &cols, &rows) != 2 || cols < 3 || rows < 3) {
        std::fprintf(stderr,
                     "followd calibrate fisheye: --board expects COLSxROWS inner corners, e.g. 9x6\n");
        return kExitUsage;
      }
    } else if (w == "--square-m" && v) {
      square_m = std::strtod(args.rest[++i].c_str(), nullptr);
      if (!(square_m > 0)) {
        std::fprintf(stderr, "followd calibrate fisheye: --square-m must be positive\n");
        return kExitUsage;
      }
    } else if (w == "--output" && v) {
      output = args.rest[++i];
    } else if (w == "--name" && v) {
      name = args.rest[++i];
    } else if (w.starts_with("--")) {
      std::fprintf(stderr, "followd calibrate fisheye: unknown option '%s'\n", w.c_str());
      return kExitUsage;
    } else {
      images.push_back(w);
    }
  }
  if (images.empty()) {
    std::fprintf(stderr, "followd calibrate fisheye: no images given\n");
    return kExitUsage;
  }
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  std::vector<cv::Point3d> board;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) board.emplace_back(c * square_m, r * square_m, 0.0);
  }
  std::vector<std::vector<cv::Point3d>> object_points;
  std::vector<std::vector<cv::Point2d>> image_points;
  cv::Size size;
  for (std::size_t i = 0; i < images.size(); ++i) {
    const cv::Mat gray = cv::imread(images[i], cv::IMREAD_GRAYSCALE);
    if (gray.empty()) {
      std::printf("[%zu/%zu] %s: cannot read the image, skipped\n", i + 1, images.size(), images[i].c_str());
      continue;
    }
    if (size.width == 0) size = gray.size();
    if (gray.size() != size) {
      std::printf("[%zu/%zu] %s: %dx%d, not %dx%d like the first image, skipped\n", i + 1, images.size(),
                  images[i].c_str(), gray.cols, gray.rows, size.width, size.height);
      continue;
    }
    std::vector<cv::Point2f> corners;
    if (!cv::findChessboardCorners(gray, {cols, rows}, corners,
                                   cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
      std::printf("[%zu/%zu] %s: no %dx%d board found, skipped\n", i + 1, images.size(), images[i].c_str(),
                  cols, rows);
      continue;
    }
    cv::cornerSubPix(gray, corners, {5, 5}, {-1, -1},
                     {cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01});
    object_points.push_back(board);
    image_points.emplace_back(corners.begin(), corners.end());
    std::printf("[%zu/%zu] %s: board found\n", i + 1, images.size(), images[i].c_str());
    std::fflush(stdout);
  }
  if (image_points.size() < 3) {
    std::fprintf(stderr, "followd calibrate fisheye: boards found in %zu images; at least 3 are needed\n",
                 image_points.size());
    return kExitDataErr;
  }
  cv::Matx33d k;
  cv::Vec4d d;
  std::vector<cv::Vec3d> rvecs, tvecs;
  double rms = 0;
  try {
    rms = cv::fisheye::calibrate(object_points, image_points, size, k, d, rvecs, tvecs,
                                 cv::fisheye::CALIB_RECOMPUTE_EXTRINSIC | cv::fisheye::CALIB_FIX_SKEW,
                                 {cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-9});
  } catch (const cv::Exception& e) {
    std::fprintf(stderr, "followd calibrate fisheye: the calibration failed: %s\n", e.what());
    return kExitDataErr;
  }
  perception::Intrinsics intr;
  intr.width = size.width, intr.height = size.height;
  intr.fx = k(0, 0), intr.fy = k(1, 1), intr.cx = k(0, 2), intr.cy = k(1, 2);
  intr.model = perception::Distortion::kEquidistant;
  for (int i = 0; i < 4; ++i) intr.d[static_cast<std::size_t>(i)] = d[i];
  if (auto st = write_file_atomically(output, perception::camera_info_yaml(intr, name, rms)); !st) {
    std::fprintf(stderr, "followd calibrate fisheye: %s\n", st.error().message.c_str());
    return kExitIoErr;
  }
  std::printf(
      "%zu images used, reprojection RMS %.3f px\nfx %.2f fy %.2f cx %.2f cy %.2f, k1..k4 %.5f %.5f %.5f "
      "%.5f\n"
      "written to %s\n",
      image_points.size(), rms, intr.fx, intr.fy, intr.cx, intr.cy, d[0], d[1], d[2], d[3], output.c_str());
  return kExitOk;
}

}  // namespace

int cmd_calibrate(const Args& args) {
  const std::string what = args.rest.empty() ? "" : args.rest[0];
  if (what == "imu") return calibrate_imu(args);
  if (what == "fit-mapping") return fit_mapping(args);
  if (what == "fisheye") return calibrate_fisheye(args);
  std::fprintf(stderr, "followd calibrate: expected imu, fisheye or fit-mapping\n");
  return kExitUsage;
}

}  // namespace followd::app
