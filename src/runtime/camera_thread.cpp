// SPDX-License-Identifier: Apache-2.0
// The camera thread.
#include "runtime/camera_thread.hpp"

#include <pthread.h>

#include <algorithm>
#include <chrono>

namespace followd::runtime {
namespace {
constexpr TimeNs kFirstBackoffNs = 200 * kNsPerMs;
constexpr TimeNs kMaxBackoffNs = 2 * kNsPerSecond;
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
  CameraThreadStats stats;
  std::vector<perception::BeaconDetection> beacons;
  std::vector<perception::MarkerDetection> markers;
  const int timeout_ms = static_cast<int>(camera_config_.stall_timeout_s * 1000);
  const bool ir = config_.detector == "ir";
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
    loop_.note_frame(id_, f.stamp_ns);
    TargetObservation obs;
    bool found = false;
    if (ir) {
      found = ir_.detect(f.gray, {}, beacons) > 0 && builder_.from_beacon(beacons[0], f.stamp_ns, obs);
    } else {
      found = aruco_.detect(f.gray, {}, markers) > 0 && builder_.from_marker(markers[0], f.stamp_ns, obs);
    }
    if (found) {
      obs.frame_seq = f.sequence;
      (void)loop_.detections().push(obs);
      ++stats.detections;
    }
    ++stats.frames;
    stats.skipped = capture_.stats().skipped;
    frames_.fetch_add(1, std::memory_order_relaxed);
    stats_.store(stats);
  }
}

}  // namespace followd::runtime
