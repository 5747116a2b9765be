// SPDX-License-Identifier: Apache-2.0
// Monotonic time: every message in followd carries a CLOCK_MONOTONIC timestamp in nanoseconds.
#pragma once

#include <cstdint>
#include <ctime>

namespace followd {

using TimeNs = std::int64_t;  // nanoseconds on CLOCK_MONOTONIC

constexpr TimeNs kNsPerSecond = 1'000'000'000;
constexpr TimeNs kNsPerMs = 1'000'000;

inline TimeNs monotonic_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

constexpr double ns_to_s(TimeNs ns) {
  return static_cast<double>(ns) / static_cast<double>(kNsPerSecond);
}
constexpr TimeNs s_to_ns(double s) {
  return static_cast<TimeNs>(s * static_cast<double>(kNsPerSecond));
}

}  // namespace followd
