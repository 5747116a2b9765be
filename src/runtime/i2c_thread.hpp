// SPDX-License-Identifier: Apache-2.0
// One thread owns an I2C bus and runs every device on it: it calls each driver's step() when due and sleeps
// to the earliest next due time, so devices never block each other or the control loop. Thread-safe
// start/stop.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "core/time.hpp"

namespace followd::runtime {

class I2cBusThread {
 public:
  using Step = std::function<TimeNs(TimeNs now)>;  // does some work, returns when it wants to run again
  explicit I2cBusThread(std::string name = "followd-i2c") : name_(std::move(name)) {}
  ~I2cBusThread() { stop(); }
  void add(Step step) { steps_.push_back({std::move(step), 0}); }
  void start();
  void stop();
  /// Without the thread (lockstep): runs the steps due at `now_ns` on the caller's clock.
  void service(TimeNs now_ns);
  std::uint64_t cycles() const { return cycles_.load(std::memory_order_relaxed); }

 private:
  struct Device {
    Step step;
    TimeNs due_ns;
  };
  void run();
  std::string name_;
  std::vector<Device> steps_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> cycles_{0};
  std::thread thread_;
};

}  // namespace followd::runtime
