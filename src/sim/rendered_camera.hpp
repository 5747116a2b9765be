// SPDX-License-Identifier: Apache-2.0
// A rendered camera without V4L2: at the camera's frame rate its scene renders the world as the lens sees it,
// and the frame goes through the camera's own frame processing (detector, tracking window, queue) an assumed
// processing time later. The lockstep simulation steps it; in real time the rendered frames go through an
// emulated V4L2 device and the real capture instead (sim/emulated_v4l2.hpp).
#pragma once

#include <atomic>
#include <deque>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <thread>

#include "runtime/camera_unit.hpp"
#include "runtime/frame_processor.hpp"
#include "sim/camera_fault.hpp"
#include "sim/camera_scene.hpp"

namespace followd::sim {

/// Capture to detection result in lockstep: an assumed processing time (real time measured frame → command
/// p50 16 ms, which includes up to a control period of waiting).
inline constexpr TimeNs kRenderedDetectorLatencyNs = 12 * kNsPerMs;

class RenderedCamera final : public runtime::CameraUnit {
 public:
  using TruthFn = std::function<kobuki::Pose2d()>;
  RenderedCamera(CameraId id, const Config& config, const perception::Intrinsics& intrinsics,
                 std::unique_ptr<CameraScene> scene, TruthFn truth, TimeNs t0_ns, TimeNs first_frame_ns,
                 runtime::ControlLoop& loop, std::function<TimeNs()> clock);
  ~RenderedCamera() override;
  CameraId id() const override { return processor_.id(); }
  void attach_recorder(runtime::RecordSink* recorder) override { processor_.attach_recorder(recorder); }
  /// Renders on its own thread in real time (without V4L2).
  void start() override;
  void stop() override;
  /// Renders the frame due at `now_ns` and processes the frames whose processing time has passed.
  void service(TimeNs now_ns) override;
  std::uint64_t frames() const override { return frames_.load(std::memory_order_relaxed); }
  runtime::CameraStats stats() const override { return stats_.load(); }
  /// Thread-safe: the camera's frames behave as under `f` from its next frame on.
  void set_fault(CameraFault f) { fault_.set(f); }

 private:
  struct Pending {
    TimeNs due_ns, stamp_ns;
    std::uint64_t seq;
    cv::Mat gray;
    bool corrupt = false;
  };
  void publish();
  runtime::FrameProcessor processor_;
  std::unique_ptr<CameraScene> scene_;
  TruthFn truth_;
  TimeNs t0_ns_, period_ns_, next_frame_ns_;
  std::function<TimeNs()> clock_;
  std::uint64_t seq_ = 0;
  std::deque<Pending> pending_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> frames_{0};
  Mailbox<runtime::CameraStats> stats_;
  CameraFaultModel fault_;
  std::vector<std::uint8_t> garbage_;  // a corrupt frame's bytes: a JPEG broken inside
  int width_, height_;
  std::thread thread_;
};

}  // namespace followd::sim
