// SPDX-License-Identifier: Apache-2.0
// The log queue of the hot threads.
#include "runtime/log_queue.hpp"

#include <cstdarg>
#include <cstdio>
#include <cstring>

namespace followd::runtime {

bool LogQueue::push(LogLevel level, const char* component, TimeNs stamp_ns, const char* fmt, ...) {
  LogRecord r;
  r.stamp_ns = stamp_ns;
  r.level = level;
  std::strncpy(r.component.data(), component, r.component.size() - 1);
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(r.text.data(), r.text.size(), fmt, args);
  va_end(args);
  return queue_.push(r);
}

std::size_t LogQueue::drain() {
  std::size_t n = 0;
  LogRecord r;
  while (queue_.pop(r)) {
    // The levels apply here, on the thread that may block: the hot thread pushed without asking.
    if (log_sink().enabled(r.component.data(), r.level)) {
      log_sink().write(r.component.data(), r.level, r.text.data(), r.stamp_ns);
    }
    ++n;
  }
  return n;
}

}  // namespace followd::runtime
