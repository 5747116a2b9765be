// SPDX-License-Identifier: Apache-2.0
// The latest-value mailbox never hands out a torn value, with a writer and readers running concurrently.
#include "core/seqlock.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace followd {
namespace {

struct Wide {
  std::uint64_t a, b, c, d, e;
};

TEST(Mailbox, StoresAndLoads) {
  Mailbox<Wide> m;
  EXPECT_EQ(m.version(), 0u);
  m.store({1, 2, 3, 4, 5});
  EXPECT_EQ(m.load().e, 5u);
  EXPECT_EQ(m.version(), 1u);
}

TEST(Mailbox, ReadersNeverSeeTornValues) {
  Mailbox<Wide> m;
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> torn{0}, reads{0};
  std::thread writer([&] {
    // Keep writing until the readers have had a real chance to overlap with writes.
    for (std::uint64_t i = 1; i <= 200000 || reads.load() < 100000; ++i) m.store({i, i, i, i, i});
    stop = true;
  });
  std::thread readers[2];
  for (auto& r : readers) {
    r = std::thread([&] {
      while (!stop) {
        const Wide w = m.load();
        if (!(w.a == w.b && w.b == w.c && w.c == w.d && w.d == w.e)) ++torn;
        ++reads;
      }
    });
  }
  writer.join();
  for (auto& r : readers) r.join();
  EXPECT_EQ(torn.load(), 0u);
  EXPECT_GT(reads.load(), 0u);
}

}  // namespace
}  // namespace followd
