// SPDX-License-Identifier: Apache-2.0
// A camera as the robot runs it: frames captured and processed, or (simulated) detections made from the
// world's ground truth, all ending in the control loop's detection queue. In real time each camera runs its
// own thread; the lockstep simulation steps the same object on simulated time with service().
#pragma once

#include <cstdint>

#include "core/observation.hpp"
#include "core/time.hpp"
#include "runtime/frame_processor.hpp"

namespace followd::runtime {

/// start/stop and service are thread-bound to the owner; frames() and stats() are thread-safe.
class CameraUnit {
 public:
  virtual ~CameraUnit() = default;
  virtual CameraId id() const = 0;
  /// Runs the camera on its own thread ("followd-front", "followd-rear") until stop().
  virtual void start() = 0;
  virtual void stop() = 0;
  /// Without the thread: does what is due at `now_ns` on the caller's clock, without waiting.
  virtual void service(TimeNs now_ns) = 0;
  /// Frames seen so far.
  virtual std::uint64_t frames() const = 0;
  /// The watchdog's heartbeat: moves while the camera's thread goes round, also while its device is away and
  /// being reopened (a camera without frames is the camera's fault, reported as such; a thread stuck in a
  /// driver call is the daemon's). By default the frames.
  virtual std::uint64_t heartbeats() const { return frames(); }
  virtual CameraStats stats() const = 0;
  /// The flight recorder, given each frame as it is processed (before start()); a camera that has no frames
  /// (detections simulated from ground truth) records none.
  virtual void attach_recorder(RecordSink* recorder) { (void)recorder; }
};

/// The thread name of a camera (Linux keeps 15 characters).
inline const char* camera_thread_name(CameraId id) {
  return id == CameraId::kFront ? "followd-front" : "followd-rear";
}

}  // namespace followd::runtime
