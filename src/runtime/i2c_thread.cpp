// SPDX-License-Identifier: Apache-2.0
// The I2C bus thread.
#include "runtime/i2c_thread.hpp"

#include <pthread.h>

#include <algorithm>
#include <cerrno>
#include <ctime>

namespace followd::runtime {
namespace {
constexpr TimeNs kMaxSleepNs = 20 * kNsPerMs;  // wake at least this often so stop() is prompt
}

void I2cBusThread::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] {
    pthread_setname_np(pthread_self(), name_.substr(0, 15).c_str());
    run();
  });
}

void I2cBusThread::stop() {
  if (!running_.exchange(false)) return;
  thread_.join();
}

void I2cBusThread::service(TimeNs now_ns) {
  for (Device& d : steps_) {
    if (d.due_ns <= now_ns) d.due_ns = d.step(now_ns);
  }
}

void I2cBusThread::run() {
  while (running_.load(std::memory_order_acquire)) {
    TimeNs now = monotonic_now_ns();
    TimeNs next = now + kMaxSleepNs;
    for (Device& d : steps_) {
      if (d.due_ns <= now) {
        d.due_ns = d.step(now);
        now = monotonic_now_ns();
      }
      next = std::min(next, d.due_ns);
    }
    cycles_.fetch_add(1, std::memory_order_relaxed);
    if (next > now) {
      timespec ts{static_cast<time_t>(next / kNsPerSecond), static_cast<long>(next % kNsPerSecond)};
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
      }
    }
  }
}

}  // namespace followd::runtime
