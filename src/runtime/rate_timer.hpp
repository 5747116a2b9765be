// SPDX-License-Identifier: Apache-2.0
// A fixed-rate tick: sleeps to absolute deadlines on CLOCK_MONOTONIC (next += period), hands the measured
// period to the caller, and skips whole missed periods, counting them, instead of bursting to catch up.
// Thread-bound.
#pragma once

#include <cstdint>

#include "core/time.hpp"

namespace followd::runtime {

struct Tick {
  TimeNs now_ns = 0;        // when the tick started
  TimeNs period_ns = 0;     // measured since the previous tick
  std::int64_t missed = 0;  // whole periods skipped before this tick
};

class RateTimer {
 public:
  explicit RateTimer(double rate_hz);
  /// Sleeps until the next deadline and returns the tick.
  Tick wait();
  std::int64_t missed_total() const { return missed_total_; }
  TimeNs period_ns() const { return period_ns_; }

 private:
  TimeNs period_ns_;
  TimeNs next_ns_ = 0, last_ns_ = 0;
  std::int64_t missed_total_ = 0;
};

}  // namespace followd::runtime
