// SPDX-License-Identifier: Apache-2.0
// The telemetry log: one JSON line per control tick (decimated by config) and one per event (state and safety
// changes), written by its own thread into a bounded set of rotating files in the state directory. The
// control thread only pushes into a lock-free queue; when the writer falls behind, records are dropped and
// counted.
//
// Files: DIR/telemetry.jsonl is the newest; on reaching max bytes it becomes telemetry.jsonl.1, the older
// ones shift up and the oldest beyond the configured count is deleted. Every write is whole lines, so a
// reader sees complete records except, after a power cut, possibly a torn last line (which `followd plot`
// skips).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>

#include "core/config.hpp"
#include "core/log.hpp"
#include "core/result.hpp"
#include "runtime/bounded_queue.hpp"
#include "runtime/follow_pipeline.hpp"

namespace followd::runtime {

struct TelemetryRecord {
  TickRecord tick;
  double robot_x_m = 0, robot_y_m = 0, robot_yaw_rad = 0;  // odometry pose at the tick
};

/// The telemetry lines' format: every line carries it as "format". 2: unit-suffixed names (t_s, x_m, v_mps);
/// 1 (lines without "format"): t, x, y, yaw, range, v, w.
inline constexpr int kTelemetryFormat = 2;

/// Formats one tick as a JSON line (no newline). `t0_ns` is the time the log counts from.
std::string telemetry_line(const TelemetryRecord& r, TimeNs t0_ns);

struct TelemetryOptions {
  std::string path;                              // the newest file; rotated ones get .1, .2, ...
  std::uint64_t max_bytes = 8ull * 1024 * 1024;  // per file
  std::uint32_t files = 4;                       // including the newest
  std::uint32_t every_ticks = 1;                 // 1 = every tick
};

/// The options of the configured log at `path`.
TelemetryOptions telemetry_options(const TelemetryConfig& config, std::string path);

/// push() is for one producer (the control thread); open/start/stop belong to the owner.
class TelemetryLog {
 public:
  explicit TelemetryLog(TelemetryOptions options);
  ~TelemetryLog();
  /// Opens (appends to) the newest file, creating its directory; an error names the path.
  [[nodiscard]] Status open(TimeNs t0_ns);
  void start();
  /// Writes out what is queued, then closes the file.
  void stop();
  /// Lock-free; decimates ticks and records state and safety changes as events.
  void push(const TelemetryRecord& r);
  /// Without the writer thread (lockstep): writes out what is queued, on the caller's thread.
  void flush() { drain(); }
  std::uint64_t dropped() const { return queue_.dropped(); }
  std::uint64_t written_lines() const { return lines_.load(std::memory_order_relaxed); }
  std::uint64_t rotations() const { return rotations_.load(std::memory_order_relaxed); }

 private:
  struct Entry {
    TelemetryRecord record;
    bool is_tick = false;  // else an event built from the record and the previous one
    control::FollowerState from_state = control::FollowerState::kIdle;
    std::uint32_t from_reasons = 0;
  };
  void run();
  void drain();
  void write_out(const std::string& lines);
  bool write_all(std::string_view bytes);
  Status rotate();
  TelemetryOptions options_;
  Logger log_{"telemetry"};
  BoundedQueue<Entry, 1024> queue_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
  TimeNs t0_ns_ = 0;
  std::uint64_t ticks_seen_ = 0;  // producer side
  bool have_prev_ = false;
  control::FollowerState prev_state_ = control::FollowerState::kIdle;
  std::uint32_t prev_reasons_ = 0;
  std::atomic<std::uint64_t> lines_{0}, rotations_{0};
  std::atomic<bool> running_{false};
  std::mutex wake_mutex_;
  std::condition_variable wake_;
  std::thread thread_;
  bool write_failed_ = false;
};

}  // namespace followd::runtime
