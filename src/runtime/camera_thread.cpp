// SPDX-License-Identifier: Apache-2.0
// The camera thread.
#include "runtime/camera_thread.hpp"

#include <pthread.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace followd::runtime {
namespace {
constexpr TimeNs kFirstBackoffNs = 200 * kNsPerMs;
constexpr TimeNs kMaxBackoffNs = 2 * kNsPerSecond;
// A detection older than this no longer predicts where the target is: the next frame is searched whole.
constexpr TimeNs kTrackWindowNs = 200 * kNsPerMs;

// The window around the last detection's image points, widened by the configured margin.
template <std::size_t N>
cv::Rect tracking_window(const std::array<cv::Point2f, N>& points, double margin_px) {
  float x0 = points[0].x, x1 = points[0].x, y0 = points[0].y, y1 = points[0].y;
  for (const cv::Point2f& p : points) {
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  }
  const auto m = static_cast<float>(margin_px);
  return cv::Rect(
      cv::Point(static_cast<int>(std::floor(x0 - m)), static_cast<int>(std::floor(y0 - m))),
      cv::Point(static_cast<int>(std::ceil(x1 + m)) + 1, static_cast<int>(std::ceil(y1 + m)) + 1));
}
}  // namespace

CameraThread::CameraThread(CameraId id, const Config& config, const CameraConfig& camera,
                           const perception::Intrinsics& intrinsics, hal::VideoDevice& video,
                           std::string path, ControlLoop& loop)
    : id_(id),
      config_(config),
      camera_config_(camera),
      camera_(intrinsics, camera),
      capture_(video, path, camera),
      path_(std::move(path)),
      loop_(loop),
      ir_(config.beacon, camera_),
      aruco_(config.aruco, camera_),
      builder_(camera_, camera, id),
      log_(id == CameraId::kFront ? "camera-front" : "camera-rear") {}

CameraThread::~CameraThread() {
  stop();
}

void CameraThread::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] {
    pthread_setname_np(pthread_self(), id_ == CameraId::kFront ? "followd-front" : "followd-rear");
    run();
  });
}

void CameraThread::stop() {
  if (!running_.exchange(false)) return;
  thread_.join();
  capture_.close();
}

void CameraThread::run() {
  TimeNs backoff = kFirstBackoffNs;
  CameraThreadStats& stats = stats_local_;
  const int timeout_ms = static_cast<int>(camera_config_.stall_timeout_s * 1000);
  bool was_open = false;
  while (running_.load(std::memory_order_acquire)) {
    if (!capture_.is_open()) {
      if (auto st = capture_.open(); !st) {
        log_.warn("%s; retrying", st.error().message.c_str());
        const TimeNs until = monotonic_now_ns() + backoff;
        while (running_.load() && monotonic_now_ns() < until)
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
        backoff = std::min(backoff * 2, kMaxBackoffNs);
        continue;
      }
      if (was_open) ++stats.reopens;
      was_open = true;
      backoff = kFirstBackoffNs;
      const v4l2::CaptureStats& cs = capture_.stats();
      log_.info("%s streaming %dx%d with %d buffers", path_.c_str(), cs.width, cs.height, cs.buffers);
    }
    auto frame = capture_.next(timeout_ms);
    if (!frame) {
      const Error& e = frame.error();
      if (e.code == Errc::kTimeout) {
        ++stats.stalls;
        log_.warn("%s: stalled, no frame for %.1f s", path_.c_str(), camera_config_.stall_timeout_s);
      } else if (e.code == Errc::kProtocol) {
        ++stats.corrupt;
        log_.warn("%s", e.message.c_str());
      } else {
        log_.warn("%s: closing, will reopen", e.message.c_str());
        capture_.close();
      }
      stats_.store(stats);
      continue;
    }
    const v4l2::Frame& f = **frame;
    stats_local_.skipped = capture_.stats().skipped;
    process(f.gray, f.stamp_ns, f.sequence);
  }
}

bool CameraThread::process(const cv::Mat& gray, TimeNs stamp_ns, std::uint64_t sequence) {
  CameraThreadStats& stats = stats_local_;
  loop_.note_frame(id_, stamp_ns);
  TargetObservation obs;
  bool found = false;
  // Tracking: search a window around the last detection first (the detectors fall back to the whole frame),
  // and warm-start the beacon's pose from the last one.
  const bool tracking = last_found_ns_ > 0 && stamp_ns - last_found_ns_ <= kTrackWindowNs;
  // Idle: the person is tracked through the other camera and this one has not seen them lately. It looks at
  // one frame in cameras.*.idle_detect_every, enough to notice them coming round.
  bool idle = false;
  if (!tracking && camera_config_.idle_detect_every > 1) {
    const tracking::TrackEstimate est = loop_.records().load().estimate;
    const bool elsewhere =
        est.valid() && est.last_camera != id_ && stamp_ns - est.last_update_ns <= kTrackWindowNs;
    idle = elsewhere && idle_frames_++ % static_cast<std::uint64_t>(camera_config_.idle_detect_every) != 0;
    if (!elsewhere) idle_frames_ = 0;
  }
  if (idle) {
    ++stats.idle;
  } else if (config_.detector == Detector::kIr) {
    ir_.set_prior(tracking ? &last_pose_ : nullptr);
    found = ir_.detect(gray, tracking ? window_ : cv::Rect(), beacons_) > 0 &&
            builder_.from_beacon(beacons_[0], stamp_ns, obs);
    if (found) {
      if (ir_.stats().used_roi) ++stats.tracked;
      window_ = tracking_window(beacons_[0].points_px, config_.beacon.roi_margin_px);
      last_pose_ = beacons_[0].poses[0];
    }
  } else {
    found = aruco_.detect(gray, tracking ? window_ : cv::Rect(), markers_) > 0 &&
            builder_.from_marker(markers_[0], stamp_ns, obs);
    if (found) {
      if (aruco_.used_roi()) ++stats.tracked;
      window_ = tracking_window(markers_[0].corners_px, config_.aruco.roi_margin_px);
    }
  }
  if (found) {
    last_found_ns_ = stamp_ns;
    obs.frame_seq = sequence;
    (void)loop_.detections().push(obs);
    ++stats.detections;
  }
  ++stats.frames;
  frames_.fetch_add(1, std::memory_order_relaxed);
  stats_.store(stats);
  return found;
}

}  // namespace followd::runtime
