// SPDX-License-Identifier: Apache-2.0
// Where the flight recorder takes its records from: the control loop hands over each tick (what it decided,
// and the devices' readings it decided on) and each observation, the camera threads each frame exactly as
// the frame processing was given it. Every call returns at once without allocating: a record that does not
// fit is dropped and counted (a lockstep run may ask the recorder to wait instead, so that it keeps all).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "core/observation.hpp"
#include "drivers/bno055/bno055.hpp"
#include "drivers/kobuki/driver.hpp"
#include "drivers/lidarlite/lidarlite.hpp"
#include "runtime/follow_pipeline.hpp"

namespace followd::runtime {

/// What one control tick read: its clock and the devices' newest readings. With the observations it applied
/// and the tunables it ran with, it is all the tick decided on: a replay runs the tick again from it.
struct TickReadings {
  TimeNs now_ns = 0, period_ns = 0;
  std::int64_t missed = 0;      // control periods missed just before this tick
  TimeNs start_ns = 0;          // the loop's start (the start-up graces count from it)
  TimeNs newest_frame_ns = 0;   // the newest frame any camera reported
  kobuki::KobukiSnapshot base;  // the base's newest feedback (the odometry pose the tick used)
  bool has_imu = false, has_lidar = false;
  bno055::ImuSnapshot imu;
  lidarlite::LidarSnapshot lidar;
};

/// A frame whose observations a tick applied.
struct AppliedFrame {
  CameraId camera = CameraId::kFront;
  std::uint64_t frame_seq = 0;
};

struct TickSnapshot {
  TickRecord tick;
  TickReadings in;
  static constexpr std::size_t kMaxApplied = 16;
  std::array<AppliedFrame, kMaxApplied> applied{};  // one per observation applied, in the order applied
  std::uint8_t applied_count = 0;
};

/// How a recorded frame's bytes are laid out.
enum class FrameBytes : std::uint8_t {
  kJpeg = 0,  // as captured (MJPEG)
  kGray = 1,  // 8-bit grey pixels, width x height, rows packed (a rendered frame); stored losslessly (PNG)
};

/// What the detectors found in one frame, in its pixels, for the recording's image annotations.
struct FrameDetections {
  struct Shape {
    std::array<float, 8>
        xy{};  // up to four image points (x, y): the beacon's LEDs (apex first), a marker's corners
    std::uint8_t points = 0;
    bool apex_dark = false;  // a coded beacon in its pulse (its apex where it would be)
    float range_m = 0, bearing_rad = 0;
  };
  std::array<Shape, 4> shapes{};
  std::uint8_t count = 0;
  std::uint64_t sequence = 0;    // the frame's
  std::uint64_t after_tick = 0;  // the control tick whose record the frame processing read (TickRecord::seq)
};

class RecordSink {
 public:
  virtual ~RecordSink() = default;
  /// The control thread, once per tick.
  virtual void tick(const TickSnapshot& s) = 0;
  /// The control thread, each observation it applied.
  virtual void observation(const TargetObservation& obs) = 0;
  /// A camera thread, each frame it processes.
  virtual void frame(CameraId camera, TimeNs stamp_ns, std::uint64_t sequence, FrameBytes layout, int width,
                     int height, const std::uint8_t* data, std::size_t size) = 0;
  /// A camera thread, after detection: what it found in that frame (nothing found: count 0).
  virtual void detections(CameraId camera, TimeNs stamp_ns, const FrameDetections& found) = 0;
};

}  // namespace followd::runtime
