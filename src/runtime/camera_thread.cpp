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

CameraThread::CameraThread(CameraId id, const Config& config, const perception::Intrinsics& intrinsics,
                           hal::VideoDevice& video, std::string path, ControlLoop& loop)
    : processor_(id, config, intrinsics, loop),
      capture_(video, path, config.camera(id)),
      path_(std::move(path)),
      stall_timeout_s_(config.camera(id).stall_timeout_s),
      log_(id == CameraId::kFront ? "camera-front" : "camera-rear"),
      backoff_ns_(kFirstBackoffNs) {}

CameraThread::~CameraThread() {
  stop();
}

void CameraThread::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] {
    pthread_setname_np(pthread_self(), camera_thread_name(id()));
    run();
  });
}

void CameraThread::stop() {
  if (running_.exchange(false)) thread_.join();
  capture_.close();
}

void CameraThread::run() {
  const int timeout_ms = static_cast<int>(stall_timeout_s_ * 1000);
  while (running_.load(std::memory_order_acquire)) {
    if (round(timeout_ms)) continue;
    const TimeNs until = monotonic_now_ns() + backoff_ns_;
    while (running_.load() && monotonic_now_ns() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      turns_.fetch_add(1, std::memory_order_relaxed);
    }
    backoff_ns_ = std::min(backoff_ns_ * 2, kMaxBackoffNs);
  }
}

void CameraThread::service(TimeNs /*now_ns*/) {
  (void)round(0);
}

bool CameraThread::round(int timeout_ms) {
  turns_.fetch_add(1, std::memory_order_relaxed);
  if (!capture_.is_open()) {
    if (auto st = capture_.open(); !st) {
      log_.warn("%s; retrying", st.error().message.c_str());
      return false;
    }
    if (was_open_) ++reopens_;
    was_open_ = true;
    backoff_ns_ = kFirstBackoffNs;
    const v4l2::CaptureStats& cs = capture_.stats();
    log_.info("%s streaming %dx%d with %d buffers", path_.c_str(), cs.width, cs.height, cs.buffers);
  }
  auto frame = capture_.next(timeout_ms);
  if (!frame) {
    const Error& e = frame.error();
    if (e.code == Errc::kTimeout) {
      if (timeout_ms > 0) {
        ++stalls_;
        log_.warn("%s: stalled, no frame for %.1f s", path_.c_str(), stall_timeout_s_);
      }
    } else if (e.code == Errc::kProtocol) {
      ++corrupt_;
      log_.warn("%s", e.message.c_str());
    } else {
      log_.warn("%s: closing, will reopen", e.message.c_str());
      capture_.close();
      ++closes_;
    }
    publish();
    return true;
  }
  v4l2::Frame& f = **frame;
  skipped_ = capture_.stats().skipped;
  const std::uint64_t corrupt_before = processor_.stats().corrupt;
  processor_.process(f.pixels, f.stamp_ns, f.sequence);
  if (processor_.stats().corrupt != corrupt_before) {
    log_.warn("%s: a corrupt frame (%zu bytes) was dropped", path_.c_str(), f.pixels.size());
  }
  frames_.fetch_add(1, std::memory_order_relaxed);
  publish();
  return true;
}

void CameraThread::publish() {
  CameraStats s = processor_.stats();
  s.skipped = skipped_;
  s.corrupt += corrupt_;  // the processor's (corrupt data) and the capture's (broken containers)
  s.stalls = stalls_;
  s.reopens = reopens_;
  s.closes = closes_;
  stats_.store(s);
}

}  // namespace followd::runtime
