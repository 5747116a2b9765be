// SPDX-License-Identifier: Apache-2.0
// One V4L2 camera: capture (reopening with backoff after an unplug, reporting a stalled camera) and the
// frame processing on the frame just captured. Frames never queue up behind a slow detector: one frame
// behind is caught up, more and the capture hands out the newest and counts the rest as skipped.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "core/log.hpp"
#include "core/seqlock.hpp"
#include "drivers/v4l2/capture.hpp"
#include "runtime/camera_unit.hpp"
#include "runtime/frame_processor.hpp"

namespace followd::runtime {

class CameraThread final : public CameraUnit {
 public:
  CameraThread(CameraId id, const Config& config, const perception::Intrinsics& intrinsics,
               hal::VideoDevice& video, std::string path, ControlLoop& loop);
  ~CameraThread() override;
  CameraId id() const override { return processor_.id(); }
  void attach_recorder(runtime::RecordSink* recorder) override { processor_.attach_recorder(recorder); }
  void start() override;
  void stop() override;
  /// One round of the thread's loop without waiting: opens the device if it is closed, takes a frame if one
  /// is ready.
  void service(TimeNs now_ns) override;
  std::uint64_t frames() const override { return frames_.load(std::memory_order_relaxed); }
  std::uint64_t heartbeats() const override { return turns_.load(std::memory_order_relaxed); }
  CameraStats stats() const override { return stats_.load(); }

 private:
  void run();
  /// Opens, or takes and processes one frame waiting up to `timeout_ms`; returns false to back off.
  bool round(int timeout_ms);
  void publish();
  FrameProcessor processor_;
  v4l2::V4l2Capture capture_;
  std::string path_;
  double stall_timeout_s_;
  Logger log_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> frames_{0};
  std::atomic<std::uint64_t> turns_{0};  // rounds and backoff waits: the heartbeat
  Mailbox<CameraStats> stats_;
  // Owned by whoever runs the camera (its thread, or the lockstep caller).
  std::uint64_t skipped_ = 0, corrupt_ = 0, stalls_ = 0, reopens_ = 0, closes_ = 0;
  bool was_open_ = false;
  TimeNs backoff_ns_;
  std::thread thread_;
};

}  // namespace followd::runtime
