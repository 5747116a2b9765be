// SPDX-License-Identifier: Apache-2.0
// The control thread: at a fixed rate it takes the published tunables, drains the detection queue, runs the
// follow pipeline on the latest device snapshots and hands the command to the Kobuki driver. It never takes a
// lock, never allocates and never writes a file: its log lines go through a queue another thread drains.
#pragma once

#include <array>
#include <atomic>
#include <functional>
#include <thread>

#include "core/config.hpp"
#include "core/histogram.hpp"
#include "core/seqlock.hpp"
#include "drivers/bno055/bno055.hpp"
#include "drivers/kobuki/driver.hpp"
#include "drivers/lidarlite/lidarlite.hpp"
#include "runtime/bounded_queue.hpp"
#include "runtime/follow_pipeline.hpp"
#include "runtime/rate_timer.hpp"
#include "runtime/record_sink.hpp"
#include "runtime/telemetry.hpp"

namespace followd::runtime {

using DetectionQueue = BoundedQueue<TargetObservation, 64>;

struct LoopStats {
  std::uint64_t ticks = 0;
  std::int64_t missed_periods = 0;
  std::uint64_t observations = 0;
  TimeNs max_tick_ns = 0;
  DurationHistogram jitter;    // |measured period − nominal period|
  DurationHistogram duration;  // from the tick's wake-up to the command handed to the driver
  DurationHistogram latency;   // from the newest applied frame's capture to its command handed to the driver
};

/// A tick's inputs from what it read: the odometry pose and the safety supervisor's view of the devices,
/// judged with the tunables' timeouts. `overrun_periods`: the periods missed in a row up to this tick.
TickInputs tick_inputs(const TickReadings& r, const Tunables& tunables, TimeNs link_timeout_ns,
                       std::int64_t overrun_periods);

/// Thread-safe API; the loop itself runs on its own thread ("followd-ctl").
class ControlLoop {
 public:
  /// `clock`: the time the loop runs on (default CLOCK_MONOTONIC; the lockstep simulation's clock).
  ControlLoop(const Config& config, kobuki::KobukiDriver& kobuki, std::function<TimeNs()> clock = {});
  /// A replay's loop: no driver and no thread. Frames go through FrameProcessors into its queue as on the
  /// robot; replay() runs each tick on the readings a recording kept.
  ControlLoop(const Config& config, std::function<TimeNs()> clock);
  ~ControlLoop();
  void start();
  /// Stops the loop; the driver is left to the caller (its stop() sends zero).
  void stop();
  /// Without the thread (lockstep): begin() once, then one step() per tick on the caller's clock.
  void begin(TimeNs start_ns);
  void step(const Tick& tick);
  /// One tick on recorded readings (after begin(readings.start_ns)): the observations in the queue are
  /// applied, and the command goes nowhere.
  void replay(const TickReadings& readings) { run_tick(readings); }

  DetectionQueue& detections() { return queue_; }
  /// Camera threads report each frame (detected or not), for camera health.
  void note_frame(CameraId camera, TimeNs stamp_ns);
  /// The optional sensors' snapshots (before start(); absent = disabled).
  void attach_imu(const Mailbox<bno055::ImuSnapshot>* imu) { imu_ = imu; }
  void attach_lidar(const Mailbox<lidarlite::LidarSnapshot>* lidar) { lidar_ = lidar; }
  /// The telemetry log each tick is pushed to (before start(); null = none).
  void attach_telemetry(TelemetryLog* telemetry) { telemetry_ = telemetry; }
  /// The flight recorder: each tick with the readings it used, and each observation applied.
  void attach_recorder(RecordSink* recorder) { recorder_ = recorder; }
  const Mailbox<TickRecord>& records() const { return records_; }
  /// The part of each tick's record that the cameras read (CameraView), stored right after it.
  const Mailbox<CameraView>& camera_view() const { return camera_view_; }
  LoopStats stats() const { return stats_.load(); }
  /// Publishes a reloaded config's tunables: the next tick runs with them, and each camera's next frame.
  /// One thread publishes (the one that reloads).
  void publish(const Tunables& tunables) { tunables_.store(tunables); }
  const Mailbox<Tunables>& tunables() const { return tunables_; }
  /// The revision of the tunables the loop last ticked with.
  std::uint64_t applied_revision() const { return applied_revision_.load(std::memory_order_relaxed); }
  /// Writes the loop's queued log lines (state and safety changes) to the log sink; the thread that may
  /// block calls it (the daemon's supervisor, the lockstep runner).
  std::size_t drain_log() { return pipeline_.log_queue().drain(); }
  std::uint64_t dropped_log_lines() { return pipeline_.log_queue().dropped(); }

 private:
  void run();
  void run_tick(const TickReadings& r);
  ControlConfig control_;         // restart-only: the rate and the real-time set-up
  TimeNs link_timeout_ns_;        // restart-only: kobuki.link_timeout_s
  kobuki::KobukiDriver* kobuki_;  // null in a replay
  FollowPipeline pipeline_;
  DetectionQueue queue_;
  std::array<std::atomic<TimeNs>, 2> last_frame_ns_{};
  const Mailbox<bno055::ImuSnapshot>* imu_ = nullptr;
  const Mailbox<lidarlite::LidarSnapshot>* lidar_ = nullptr;
  TelemetryLog* telemetry_ = nullptr;
  RecordSink* recorder_ = nullptr;
  TickSnapshot snapshot_;  // the tick handed to the recorder, built in place (it is large)
  Mailbox<TickRecord> records_;
  Mailbox<CameraView> camera_view_;
  Mailbox<LoopStats> stats_;
  std::atomic<bool> running_{false};
  std::thread thread_;
  std::function<TimeNs()> clock_;
  // The loop's own state, owned by whoever steps it (its thread, or the lockstep caller).
  TimeNs start_ns_ = 0;
  LoopStats local_stats_;
  std::int64_t overrun_run_ = 0, missed_total_ = 0;
  Mailbox<Tunables> tunables_;
  Tunables tick_tunables_;           // the copy the ticks run with, owned by whoever steps the loop
  std::uint64_t tunables_seen_ = 0;  // the mailbox version it was copied at
  std::atomic<std::uint64_t> applied_revision_{0};
};

}  // namespace followd::runtime
