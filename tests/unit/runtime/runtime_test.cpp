// SPDX-License-Identifier: Apache-2.0
// The lock-free detection queue, the fixed-rate timer and sd_notify.
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <cstddef>
#include <cstring>
#include <set>
#include <thread>
#include <vector>

#include "runtime/bounded_queue.hpp"
#include "runtime/log_queue.hpp"
#include "runtime/rate_timer.hpp"
#include "runtime/sd_notify.hpp"

namespace followd::runtime {
namespace {

struct Item {
  std::uint32_t producer;
  std::uint32_t seq;
};

TEST(BoundedQueue, FifoAndDropNewestWhenFull) {
  BoundedQueue<Item, 4> q;
  for (std::uint32_t i = 0; i < 4; ++i) EXPECT_TRUE(q.push({0, i}));
  EXPECT_FALSE(q.push({0, 99}));
  EXPECT_EQ(q.dropped(), 1u);
  Item it{};
  for (std::uint32_t i = 0; i < 4; ++i) {
    ASSERT_TRUE(q.pop(it));
    EXPECT_EQ(it.seq, i);
  }
  EXPECT_FALSE(q.pop(it));
  EXPECT_TRUE(q.push({0, 5}));  // wraps around
  ASSERT_TRUE(q.pop(it));
  EXPECT_EQ(it.seq, 5u);
}

// Two producers, one consumer: every item arrives once, in order per producer, or is counted as dropped.
TEST(BoundedQueue, ConcurrentProducersLoseNothingUncounted) {
  BoundedQueue<Item, 64> q;
  constexpr std::uint32_t kPerProducer = 200000;
  std::atomic<int> done{0};
  std::vector<std::thread> producers;
  for (std::uint32_t p = 0; p < 2; ++p) {
    producers.emplace_back([&, p] {
      for (std::uint32_t i = 0; i < kPerProducer; ++i) (void)q.push({p, i});
      done.fetch_add(1);
    });
  }
  std::uint64_t received = 0;
  std::int64_t last[2] = {-1, -1};
  bool ordered = true;
  Item it{};
  for (;;) {
    const bool finished = done.load() == 2;  // read before popping: nothing is pushed after it turned 2
    if (!q.pop(it)) {
      if (finished) break;
      continue;
    }
    ++received;
    if (static_cast<std::int64_t>(it.seq) <= last[it.producer]) ordered = false;
    last[it.producer] = it.seq;
  }
  for (auto& t : producers) t.join();
  EXPECT_TRUE(ordered);
  EXPECT_EQ(received + q.dropped(), 2u * kPerProducer);
  EXPECT_EQ(q.pushed(), received);
}

TEST(LogQueue, LinesReachTheSinkInOrderAndAFullQueueDropsAndCounts) {
  std::vector<std::string> lines;
  log_sink().set_writer([&](std::string_view l) { lines.emplace_back(l); });
  LogQueue q;
  for (std::size_t i = 0; i < LogQueue::kCapacity + 5; ++i) {
    EXPECT_EQ(
        q.push(LogLevel::kWarn, "control", static_cast<TimeNs>(i + 1) * kNsPerSecond * 10, "line %zu", i),
        i < LogQueue::kCapacity);
  }
  EXPECT_EQ(q.dropped(), 5u);
  EXPECT_TRUE(lines.empty()) << "nothing is written until the queue is drained";
  EXPECT_EQ(q.drain(), LogQueue::kCapacity);
  log_sink().set_writer({});
  ASSERT_EQ(lines.size(), LogQueue::kCapacity);
  EXPECT_NE(lines.front().find("control: line 0"), std::string::npos) << lines.front();
  EXPECT_NE(lines.back().find("line 63"), std::string::npos) << lines.back();
  // A line longer than a record is cut, not overflowed.
  EXPECT_TRUE(q.push(LogLevel::kInfo, "a-component-name-too-long", 0, "%s", std::string(500, 'x').c_str()));
  std::vector<std::string> more;
  log_sink().set_writer([&](std::string_view l) { more.emplace_back(l); });
  EXPECT_EQ(q.drain(), 1u);
  log_sink().set_writer({});
  ASSERT_EQ(more.size(), 1u);
  EXPECT_LT(more[0].size(), 250u);
}

// The configured levels hold for the hot threads' lines too: they are filtered where the queue is drained.
TEST(LogQueue, TheConfiguredLevelsHoldForQueuedLines) {
  std::vector<std::string> lines;
  log_sink().set_writer([&](std::string_view l) { lines.emplace_back(l); });
  ASSERT_TRUE(log_sink().set_levels("control=warn,*=info"));
  LogQueue q;
  EXPECT_TRUE(q.push(LogLevel::kInfo, "control", 1, "follow: the person is in view"));
  EXPECT_TRUE(q.push(LogLevel::kWarn, "control", 2, "safety: stale detection"));
  EXPECT_TRUE(q.push(LogLevel::kInfo, "camera", 3, "front: streaming"));
  EXPECT_EQ(q.drain(), 3u);
  ASSERT_TRUE(log_sink().set_levels("*=info"));
  log_sink().set_writer({});
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NE(lines[0].find("stale detection"), std::string::npos) << lines[0];
  EXPECT_NE(lines[1].find("streaming"), std::string::npos) << lines[1];
}

TEST(RateTimer, KeepsTheRateAndSkipsMissedPeriods) {
  RateTimer timer(200.0);  // 5 ms
  Tick t = timer.wait();
  const TimeNs start = t.now_ns;
  for (int i = 0; i < 20; ++i) t = timer.wait();
  EXPECT_NEAR(ns_to_s(t.now_ns - start), 20 * 0.005, 0.02);
  std::this_thread::sleep_for(std::chrono::milliseconds(23));  // an overrun of four and a bit periods
  t = timer.wait();
  EXPECT_GE(t.missed, 3);
  EXPECT_LE(t.missed, 5);
  // Deadlines stay on the absolute grid: the tick after an overrun comes at the next grid point (sooner than
  // a period, however late the overrun woke), then the rate is back, with no burst of catch-up ticks.
  const Tick next = timer.wait();
  EXPECT_EQ(next.missed, 0) << "no burst of catch-up ticks";
  EXPECT_GT(next.period_ns, 0);
  EXPECT_LE(ns_to_s(next.period_ns), 0.005 + 0.004);
  const Tick after = timer.wait();
  EXPECT_EQ(after.missed, 0);
  EXPECT_NEAR(ns_to_s(after.period_ns), 0.005, 0.004);
}

class NotifyTest : public ::testing::TestWithParam<bool> {};

TEST_P(NotifyTest, SendsOneDatagramToPathAndAbstractSockets) {
  const bool abstract = GetParam();
  const std::string name = "/tmp/followd-notify-unit-" + std::to_string(::getpid());
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, name.data(), name.size());
  if (abstract) addr.sun_path[0] = '\0';
  ::unlink(name.c_str());
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr),
                   static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + name.size())),
            0);
  Notifier n;
  std::string socket = name;
  if (abstract) socket[0] = '@';  // the same name in the abstract namespace
  n.set_socket(socket);
  ASSERT_TRUE(n.enabled());
  ASSERT_TRUE(n.notify("READY=1\nSTATUS=ok"));
  pollfd p{fd, POLLIN, 0};
  ASSERT_EQ(::poll(&p, 1, 1000), 1);
  char buf[128] = {};
  const ssize_t got = ::recv(fd, buf, sizeof buf - 1, 0);
  EXPECT_EQ(std::string(buf, static_cast<std::size_t>(got)), "READY=1\nSTATUS=ok");
  ::close(fd);
  ::unlink(name.c_str());
}

INSTANTIATE_TEST_SUITE_P(Sockets, NotifyTest, ::testing::Values(false, true),
                         [](const auto& p) { return p.param ? "Abstract" : "Path"; });

TEST(Notify, WithoutASocketItIsANoOpAndBadAddressesAreErrors) {
  Notifier n;
  n.set_socket("");
  EXPECT_FALSE(n.enabled());
  EXPECT_TRUE(n.notify("READY=1"));
  n.set_socket("vsock:2:1234");
  EXPECT_FALSE(n.notify("READY=1"));
  n.set_socket("/tmp/" + std::string(200, 'x'));
  EXPECT_FALSE(n.notify("READY=1"));
  n.set_socket("/tmp/followd-no-such-socket");
  EXPECT_FALSE(n.notify("READY=1"));
  EXPECT_FALSE(n.notify(""));
}

}  // namespace
}  // namespace followd::runtime
