// SPDX-License-Identifier: Apache-2.0
// Per-component levels, journald prefixes and aggregation of repeated lines.
#include "core/log.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace followd {
namespace {

struct Capture {
  LogSink sink;
  std::vector<std::string> lines;
  Capture() {
    sink.set_writer([this](std::string_view l) { lines.emplace_back(l); });
    sink.set_journal_prefix(false);
  }
};

TEST(Log, LevelsPerComponent) {
  Capture c;
  ASSERT_TRUE(c.sink.set_levels("kobuki=debug,*=warn"));
  EXPECT_TRUE(c.sink.enabled("kobuki", LogLevel::kDebug));
  EXPECT_FALSE(c.sink.enabled("imu", LogLevel::kInfo));
  EXPECT_TRUE(c.sink.enabled("imu", LogLevel::kWarn));
  EXPECT_FALSE(c.sink.set_levels("kobuki=loud"));
  EXPECT_FALSE(c.sink.set_levels("=debug"));
  ASSERT_TRUE(c.sink.set_levels("debug"));
  EXPECT_TRUE(c.sink.enabled("anything", LogLevel::kDebug));
}

TEST(Log, JournalPrefix) {
  Capture c;
  c.sink.set_journal_prefix(true);
  c.sink.write("kobuki", LogLevel::kWarn, "link down", 0);
  c.sink.write("kobuki", LogLevel::kError, "bad", 0);
  ASSERT_EQ(c.lines.size(), 2u);
  EXPECT_EQ(c.lines[0], "<4>warn kobuki: link down\n");
  EXPECT_EQ(c.lines[1], "<3>error kobuki: bad\n");
}

TEST(Log, RepeatedLinesAreAggregated) {
  Capture c;
  for (int i = 0; i < 313; ++i) c.sink.write("kobuki", LogLevel::kWarn, "checksum error", i * kNsPerMs);
  c.sink.write("kobuki", LogLevel::kInfo, "other", 400 * kNsPerMs);
  ASSERT_EQ(c.lines.size(), 2u);
  c.sink.flush_repeats(6 * kNsPerSecond);
  ASSERT_EQ(c.lines.size(), 3u);
  EXPECT_EQ(c.lines[2], "warn kobuki: checksum error ... repeated 312 times in 5 s\n");
  c.sink.write("kobuki", LogLevel::kWarn, "checksum error", 7 * kNsPerSecond);  // a new window prints again
  EXPECT_EQ(c.lines.size(), 4u);
}

// A fleet's robots log from one thread in turn: each line says whose it is, and one robot's repeated line is
// not counted as another's.
TEST(Log, AThreadsTagNamesWhoseLineItIs) {
  std::vector<std::string> lines;
  log_sink().set_writer([&](std::string_view l) { lines.emplace_back(l); });
  log_sink().set_journal_prefix(false);
  const Logger control("control");
  set_thread_log_tag("east");
  control.info("hold");
  set_thread_log_tag("west");
  control.info("hold");
  set_thread_log_tag("");
  control.info("follow");
  log_sink().set_writer({});
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], "info east/control: hold\n");
  EXPECT_EQ(lines[1], "info west/control: hold\n");
  EXPECT_EQ(lines[2], "info control: follow\n");
}

}  // namespace
}  // namespace followd
