// SPDX-License-Identifier: Apache-2.0
// The LIDAR-Lite v3HP driver: probe, preset configuration, reference-filter reset, then pipelined measurement
// (trigger the next, read the previous) with busy polling bounded by time. Never sleeps; the bus thread calls
// step() and sleeps until the time it returns. Thread-bound; the snapshot is lock-free.
#pragma once

#include <cstdint>

#include "core/config.hpp"
#include "core/log.hpp"
#include "core/seqlock.hpp"
#include "drivers/bno055/bno055.hpp"
#include "hal/i2c_bus.hpp"

namespace followd::lidarlite {

using Health = bno055::Health;

struct LidarSnapshot {
  TimeNs stamp_ns = 0;
  Health health = Health::kInitializing;
  bool valid = false;  // false: no return, weak signal, out of range
  double range_m = 0;
  std::uint8_t signal = 0;
  std::uint64_t readings = 0, invalid = 0, failures = 0, timeouts = 0, reinits = 0;
};

class LidarLite {
 public:
  LidarLite(hal::I2cBus& bus, const LidarConfig& config);
  TimeNs step(TimeNs now);
  const Mailbox<LidarSnapshot>& snapshot() const { return snapshot_; }
  LidarSnapshot latest() const { return snapshot_.load(); }

 private:
  enum class State { kProbe, kConfigure, kRefFilter, kRun };
  [[nodiscard]] Status write(std::uint8_t reg, std::uint8_t value);
  [[nodiscard]] Status read(std::uint8_t reg, std::uint8_t* out, std::size_t n);
  TimeNs fail(TimeNs now, const Error& e);
  TimeNs poll_busy(TimeNs now, bool& busy);

  hal::I2cBus& bus_;
  LidarConfig config_;
  std::uint8_t address_;
  Logger log_{"lidar"};
  State state_ = State::kProbe;
  int step_ = 0;
  int failures_in_row_ = 0;
  std::uint8_t acq_config_ = 0, ref_count_ = 0;
  TimeNs busy_since_ns_ = 0;
  bool have_previous_ = false;
  std::uint64_t measurements_ = 0;
  TimeNs period_ns_, timeout_ns_;
  LidarSnapshot snap_;
  Mailbox<LidarSnapshot> snapshot_;
};

}  // namespace followd::lidarlite
