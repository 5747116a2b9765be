// SPDX-License-Identifier: Apache-2.0
// Logging to stderr with per-component levels, journald priority prefixes and burst aggregation.
#pragma once

#include <cstdarg>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <string_view>

#include "core/result.hpp"
#include "core/time.hpp"

namespace followd {

enum class LogLevel : int { kError = 0, kWarn = 1, kInfo = 2, kDebug = 3, kTrace = 4 };

const char* log_level_name(LogLevel level);

/// The process's log sink. Thread-safe: any thread may log. Identical lines from one component within the
/// aggregation window are counted and reported once as "... repeated N times in T s", never printed per
/// packet.
class LogSink {
 public:
  using Writer = std::function<void(std::string_view line)>;

  /// Parses "kobuki=debug,*=info" (or a bare level for every component).
  [[nodiscard]] Status set_levels(std::string_view spec);
  LogLevel level_for(std::string_view component) const;
  bool enabled(std::string_view component, LogLevel level) const { return level <= level_for(component); }

  /// journald keeps levels when each line starts with "<N>"; on by default when JOURNAL_STREAM is set.
  void set_journal_prefix(bool on);
  void set_writer(Writer writer);  // for tests; default writes to stderr
  void set_aggregation_window_ns(TimeNs window);
  /// Every line written out is also handed to `tap` (the flight recorder), under the sink's lock: it must
  /// return at once. One tap at a time; nullptr removes it.
  using Tap = void (*)(void* context, std::string_view component, LogLevel level, std::string_view text,
                       TimeNs now_ns);
  void set_tap(Tap tap, void* context);

  void write(std::string_view component, LogLevel level, std::string_view text, TimeNs now_ns);
  /// Emits the pending "repeated" summaries whose window has ended.
  void flush_repeats(TimeNs now_ns);

 private:
  struct Burst {
    TimeNs first_ns = 0;
    std::uint64_t suppressed = 0;
    LogLevel level = LogLevel::kInfo;
  };
  void emit(std::string_view component, LogLevel level, std::string_view text);

  mutable std::mutex mutex_;
  std::map<std::string, LogLevel, std::less<>> levels_;
  LogLevel default_level_ = LogLevel::kInfo;
  bool journal_ = false;
  bool journal_checked_ = false;
  Writer writer_;
  Tap tap_ = nullptr;
  void* tap_context_ = nullptr;
  TimeNs emit_ns_ = 0;  // the time of the line being written out
  TimeNs window_ns_ = 5 * kNsPerSecond;
  std::map<std::string, Burst, std::less<>> bursts_;  // key: component + '\0' + text
};

LogSink& log_sink();

/// A name put before the component of every line this thread logs from now on ("east/control": a fleet's
/// robot, its robots stepped in turn in one thread). Empty: none.
void set_thread_log_tag(std::string_view tag);

/// A component's handle on the sink.
class Logger {
 public:
  explicit Logger(std::string component) : component_(std::move(component)) {}
  const std::string& component() const { return component_; }

  void error(const char* fmt, ...) const __attribute__((format(printf, 2, 3)));
  void warn(const char* fmt, ...) const __attribute__((format(printf, 2, 3)));
  void info(const char* fmt, ...) const __attribute__((format(printf, 2, 3)));
  void debug(const char* fmt, ...) const __attribute__((format(printf, 2, 3)));
  void log(LogLevel level, const char* fmt, ...) const __attribute__((format(printf, 3, 4)));

 private:
  void vlog(LogLevel level, const char* fmt, va_list args) const;
  std::string component_;
};

}  // namespace followd
