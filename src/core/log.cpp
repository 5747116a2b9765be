// SPDX-License-Identifier: Apache-2.0
// Logging to stderr with per-component levels, journald priority prefixes and burst aggregation.
#include "core/log.hpp"

#include <cstdio>
#include <cstdlib>

namespace followd {
namespace {

constexpr std::size_t kMaxBursts = 256;  // bounds the aggregation table

bool parse_level(std::string_view text, LogLevel& out) {
  static constexpr std::pair<std::string_view, LogLevel> kNames[] = {
      {"error", LogLevel::kError}, {"warn", LogLevel::kWarn},   {"warning", LogLevel::kWarn},
      {"info", LogLevel::kInfo},   {"debug", LogLevel::kDebug}, {"trace", LogLevel::kTrace}};
  for (const auto& [name, level] : kNames) {
    if (text == name) {
      out = level;
      return true;
    }
  }
  return false;
}

int journal_priority(LogLevel level) {
  switch (level) {
    case LogLevel::kError:
      return 3;
    case LogLevel::kWarn:
      return 4;
    case LogLevel::kInfo:
      return 6;
    case LogLevel::kDebug:
    case LogLevel::kTrace:
      return 7;
  }
  return 6;
}

}  // namespace

const char* log_level_name(LogLevel level) {
  switch (level) {
    case LogLevel::kError:
      return "error";
    case LogLevel::kWarn:
      return "warn";
    case LogLevel::kInfo:
      return "info";
    case LogLevel::kDebug:
      return "debug";
    case LogLevel::kTrace:
      return "trace";
  }
  return "?";
}

Status LogSink::set_levels(std::string_view spec) {
  std::map<std::string, LogLevel, std::less<>> levels;
  LogLevel fallback = default_level_;
  while (!spec.empty()) {
    const auto comma = spec.find(',');
    const std::string_view item = spec.substr(0, comma);
    spec = comma == std::string_view::npos ? std::string_view{} : spec.substr(comma + 1);
    if (item.empty()) continue;
    const auto eq = item.find('=');
    const std::string_view component = eq == std::string_view::npos ? "*" : item.substr(0, eq);
    const std::string_view level_text = eq == std::string_view::npos ? item : item.substr(eq + 1);
    LogLevel level{};
    if (!parse_level(level_text, level)) {
      return make_error(Errc::kInvalidArgument, "--log-level: unknown level '" + std::string(level_text) +
                                                    "' (expected error, warn, info, debug or trace)");
    }
    if (component.empty()) {
      return make_error(Errc::kInvalidArgument,
                        "--log-level: empty component name in '" + std::string(item) + "'");
    }
    if (component == "*") {
      fallback = level;
    } else {
      levels[std::string(component)] = level;
    }
  }
  std::lock_guard lock(mutex_);
  levels_ = std::move(levels);
  default_level_ = fallback;
  return {};
}

LogLevel LogSink::level_for(std::string_view component) const {
  std::lock_guard lock(mutex_);
  const auto it = levels_.find(component);
  return it == levels_.end() ? default_level_ : it->second;
}

void LogSink::set_journal_prefix(bool on) {
  std::lock_guard lock(mutex_);
  journal_ = on;
  journal_checked_ = true;
}

void LogSink::set_writer(Writer writer) {
  std::lock_guard lock(mutex_);
  writer_ = std::move(writer);
}

void LogSink::set_aggregation_window_ns(TimeNs window) {
  std::lock_guard lock(mutex_);
  window_ns_ = window;
}

void LogSink::set_tap(Tap tap, void* context) {
  std::lock_guard lock(mutex_);
  tap_ = tap;
  tap_context_ = context;
}

void LogSink::emit(std::string_view component, LogLevel level, std::string_view text) {
  if (tap_ != nullptr) tap_(tap_context_, component, level, text, emit_ns_);
  if (!journal_checked_) {
    journal_ = std::getenv("JOURNAL_STREAM") != nullptr;
    journal_checked_ = true;
  }
  std::string line;
  line.reserve(text.size() + component.size() + 16);
  if (journal_) {
    line += '<';
    line += static_cast<char>('0' + journal_priority(level));
    line += '>';
  }
  line += log_level_name(level);
  line += ' ';
  line += component;
  line += ": ";
  line += text;
  line += '\n';
  if (writer_) {
    writer_(line);
  } else {
    std::fwrite(line.data(), 1, line.size(), stderr);
  }
}

void LogSink::write(std::string_view component, LogLevel level, std::string_view text, TimeNs now_ns) {
  std::lock_guard lock(mutex_);
  emit_ns_ = now_ns;
  std::string key;
  key.reserve(component.size() + 1 + text.size());
  key.append(component).push_back('\0');
  key.append(text);
  auto it = bursts_.find(key);
  if (it != bursts_.end()) {
    Burst& burst = it->second;
    if (now_ns - burst.first_ns < window_ns_ && now_ns >= burst.first_ns) {
      ++burst.suppressed;
      return;
    }
    if (burst.suppressed > 0) {
      emit(component, burst.level,
           std::string(text) + " ... repeated " + std::to_string(burst.suppressed) + " times in " +
               std::to_string(static_cast<long long>(ns_to_s(window_ns_))) + " s");
    }
    burst = Burst{now_ns, 0, level};
    emit(component, level, text);
    return;
  }
  if (bursts_.size() >= kMaxBursts) {
    for (auto b = bursts_.begin(); b != bursts_.end();) {
      if (b->second.suppressed == 0) {
        b = bursts_.erase(b);
      } else {
        ++b;
      }
    }
    if (bursts_.size() >= kMaxBursts) bursts_.erase(bursts_.begin());
  }
  bursts_.emplace(std::move(key), Burst{now_ns, 0, level});
  emit(component, level, text);
}

void LogSink::flush_repeats(TimeNs now_ns) {
  std::lock_guard lock(mutex_);
  emit_ns_ = now_ns;
  for (auto it = bursts_.begin(); it != bursts_.end();) {
    const Burst& burst = it->second;
    if (now_ns - burst.first_ns < window_ns_) {
      ++it;
      continue;
    }
    if (burst.suppressed > 0) {
      const auto sep = it->first.find('\0');
      const std::string_view component(it->first.data(), sep);
      const std::string_view text = std::string_view(it->first).substr(sep + 1);
      emit(component, burst.level,
           std::string(text) + " ... repeated " + std::to_string(burst.suppressed) + " times in " +
               std::to_string(static_cast<long long>(ns_to_s(window_ns_))) + " s");
    }
    it = bursts_.erase(it);
  }
}

LogSink& log_sink() {
  static LogSink sink;
  return sink;
}

namespace {
thread_local std::string t_log_tag;  // set_thread_log_tag's
}  // namespace

void set_thread_log_tag(std::string_view tag) {
  t_log_tag.assign(tag);
}

void Logger::vlog(LogLevel level, const char* fmt, va_list args) const {
  LogSink& sink = log_sink();
  if (!sink.enabled(component_, level)) return;
  char buffer[1024];
  std::vsnprintf(buffer, sizeof buffer, fmt, args);
  if (t_log_tag.empty()) {
    sink.write(component_, level, buffer, monotonic_now_ns());
  } else {
    sink.write(t_log_tag + "/" + component_, level, buffer, monotonic_now_ns());
  }
}

#define FOLLOWD_LOG_BODY(level) \
  va_list args;                 \
  va_start(args, fmt);          \
  vlog(level, fmt, args);       \
  va_end(args)

void Logger::error(const char* fmt, ...) const {
  FOLLOWD_LOG_BODY(LogLevel::kError);
}
void Logger::warn(const char* fmt, ...) const {
  FOLLOWD_LOG_BODY(LogLevel::kWarn);
}
void Logger::info(const char* fmt, ...) const {
  FOLLOWD_LOG_BODY(LogLevel::kInfo);
}
void Logger::debug(const char* fmt, ...) const {
  FOLLOWD_LOG_BODY(LogLevel::kDebug);
}
void Logger::log(LogLevel level, const char* fmt, ...) const {
  FOLLOWD_LOG_BODY(level);
}

#undef FOLLOWD_LOG_BODY

}  // namespace followd
