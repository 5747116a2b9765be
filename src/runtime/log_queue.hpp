// SPDX-License-Identifier: Apache-2.0
// Log lines from a thread that must never block: formatted into a fixed-size record and pushed into a bounded
// lock-free queue, written to the process's log sink by another thread. A full queue drops the line and
// counts it; nothing here allocates or takes a lock on the pushing side.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

#include "core/log.hpp"
#include "runtime/bounded_queue.hpp"

namespace followd::runtime {

struct LogRecord {
  TimeNs stamp_ns = 0;
  LogLevel level = LogLevel::kInfo;
  std::array<char, 16> component{};
  std::array<char, 168> text{};
};

/// Thread-safe: any thread may push; one thread at a time drains.
class LogQueue {
 public:
  static constexpr std::size_t kCapacity = 64;
  /// Formats and queues one line (truncated to the record's size); false, and counted, when the queue is
  /// full.
  bool push(LogLevel level, const char* component, TimeNs stamp_ns, const char* fmt, ...)
      __attribute__((format(printf, 5, 6)));
  /// Hands the queued lines to the log sink, in order; returns how many. Called by the writer thread.
  std::size_t drain();
  std::uint64_t dropped() const { return queue_.dropped(); }

 private:
  BoundedQueue<LogRecord, kCapacity> queue_;
};

}  // namespace followd::runtime
