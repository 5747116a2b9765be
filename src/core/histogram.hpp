// SPDX-License-Identifier: Apache-2.0
// A fixed-size histogram of durations with logarithmic buckets (about 4 % wide) from 1 µs to 10 s:
// percentiles without storing samples or allocating. Thread-compatible; trivially copyable so it can go
// through a mailbox.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include "core/time.hpp"

namespace followd {

class DurationHistogram {
 public:
  static constexpr int kBuckets = 400;
  void add(TimeNs d) {
    ++counts_[static_cast<std::size_t>(bucket(d))];
    ++total_;
    if (d > max_) max_ = d;
  }
  /// The duration below which a fraction `q` (0..1) of the samples lie (the bucket's upper edge).
  TimeNs percentile(double q) const {
    if (total_ == 0) return 0;
    const auto want = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(total_)));
    std::uint64_t seen = 0;
    for (int b = 0; b < kBuckets; ++b) {
      seen += counts_[static_cast<std::size_t>(b)];
      if (seen >= want) return std::min(edge(b + 1), max_);
    }
    return max_;
  }
  TimeNs max() const { return max_; }
  std::uint64_t count() const { return total_; }

 private:
  static constexpr double kMinNs = 1000.0;
  static constexpr double kGrowth = 1.04;
  static int bucket(TimeNs d) {
    if (d <= static_cast<TimeNs>(kMinNs)) return 0;
    const int b = 1 + static_cast<int>(std::log(static_cast<double>(d) / kMinNs) / std::log(kGrowth));
    return b < kBuckets ? b : kBuckets - 1;
  }
  static TimeNs edge(int b) { return static_cast<TimeNs>(kMinNs * std::pow(kGrowth, b - 1)); }
  std::array<std::uint32_t, kBuckets> counts_{};
  std::uint64_t total_ = 0;
  TimeNs max_ = 0;
};

}  // namespace followd
