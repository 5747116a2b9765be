// SPDX-License-Identifier: Apache-2.0
// A camera fault for the simulated cameras that run without V4L2 (synthetic, and rendered in lockstep): the
// frames they deliver behave as the daemon's capture would under it. Unplugged: the capture closes at once
// and, after the replug, reopens on the camera thread's backoff (200 ms doubling to 2 s); stalled: no frame,
// a stall counted per stall_timeout_s; corrupt: frames arrive with broken data. Rendered cameras in real time
// get the same faults from the emulated V4L2 device instead.
#pragma once

#include <atomic>
#include <cstdint>

#include "core/time.hpp"
#include "runtime/frame_processor.hpp"

namespace followd::sim {

enum class CameraFault : std::uint8_t { kNone, kUnplugged, kStalled, kCorrupt };

/// set() from any thread; on_frame() and the counters from the camera's owner (stats() reads are atomic).
class CameraFaultModel {
 public:
  explicit CameraFaultModel(double stall_timeout_s) : stall_ns_(s_to_ns(stall_timeout_s)) {}
  void set(CameraFault f) { fault_.store(f, std::memory_order_relaxed); }
  enum class Outcome { kDeliver, kCorrupt, kNone };
  /// At each frame time: whether the frame arrives, arrives corrupt, or not at all.
  Outcome on_frame(TimeNs now_ns);
  /// Adds the capture's counters (stalls, closes, reopens) to a camera's statistics.
  void add_to(runtime::CameraStats& s) const;

 private:
  std::atomic<CameraFault> fault_{CameraFault::kNone};
  TimeNs stall_ns_;
  TimeNs last_frame_ns_ = 0, last_stall_ns_ = 0, next_open_ns_ = 0, backoff_ns_ = 0;
  bool closed_ = false;
  std::atomic<std::uint64_t> stalls_{0}, closes_{0}, reopens_{0};
};

}  // namespace followd::sim
