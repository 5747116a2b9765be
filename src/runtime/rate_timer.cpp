// SPDX-License-Identifier: Apache-2.0
// Fixed-rate ticks on absolute deadlines.
#include "runtime/rate_timer.hpp"

#include <cerrno>
#include <ctime>

namespace followd::runtime {

RateTimer::RateTimer(double rate_hz) : period_ns_(static_cast<TimeNs>(1e9 / rate_hz)) {}

Tick RateTimer::wait() {
  if (next_ns_ == 0) {
    next_ns_ = monotonic_now_ns() + period_ns_;
    last_ns_ = next_ns_ - period_ns_;
  }
  timespec ts{static_cast<time_t>(next_ns_ / kNsPerSecond), static_cast<long>(next_ns_ % kNsPerSecond)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
  Tick tick;
  tick.now_ns = monotonic_now_ns();
  tick.period_ns = tick.now_ns - last_ns_;
  last_ns_ = tick.now_ns;
  next_ns_ += period_ns_;
  if (tick.now_ns >= next_ns_) {  // overran: skip the periods already gone, no burst of catch-up ticks
    tick.missed = (tick.now_ns - next_ns_) / period_ns_ + 1;
    next_ns_ += tick.missed * period_ns_;
    missed_total_ += tick.missed;
  }
  return tick;
}

}  // namespace followd::runtime
