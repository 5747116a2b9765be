// SPDX-License-Identifier: Apache-2.0
// The flight recorder's budgets: continuous files rotate at max_file_bytes and the directory stays under
// max_disk_bytes (the oldest deleted), the events ring under ring_bytes; a full queue drops and counts
// rather than wait; and a mark writes the seconds before it.
#include "runtime/recorder.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <random>
#include <system_error>
#include <thread>
#include <vector>

namespace followd::runtime {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("followd-recorder-" + std::to_string(::getpid()));
  TempDir() {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  // (While the recorder runs it deletes its oldest files: one listed and gone before its size is read counts
  // nothing, rather than throw.)
  std::uint64_t bytes() const {
    std::uint64_t total = 0;
    for (const auto& e : fs::directory_iterator(path)) {
      std::error_code ec;
      const std::uintmax_t size = fs::file_size(e.path(), ec);
      if (!ec) total += size;
    }
    return total;
  }
  std::size_t files() const {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(path), fs::directory_iterator()));
  }
};

// A noisy grey frame: its PNG is as large as a frame gets (about 300 KiB, 400 KiB in base64).
std::vector<std::uint8_t> noise_frame(std::uint32_t seed) {
  std::vector<std::uint8_t> px(640 * 480);
  std::mt19937 rng(seed);
  for (auto& p : px) p = static_cast<std::uint8_t>(rng());
  return px;
}

void feed(Recorder& r, int frames, TimeNs t0 = kNsPerSecond) {
  const std::vector<std::uint8_t> px = noise_frame(7);
  for (int i = 0; i < frames; ++i) {
    const TimeNs t = t0 + i * 33 * kNsPerMs;
    TickSnapshot s;
    s.tick.now_ns = t;
    s.in.base.stamp_ns = t;
    r.tick(s);
    r.frame(CameraId::kFront, t, static_cast<std::uint64_t>(i), FrameBytes::kGray, 640, 480, px.data(),
            px.size());
  }
}

TEST(Recorder, ContinuousFilesRotateAndStayWithinTheDiskBudget) {
  TempDir dir;
  RecorderOptions o;
  o.output = RecordOutput::kContinuous;
  o.dir = dir.path.string();
  o.max_file_bytes = 1 << 20;
  o.max_disk_bytes = 3 << 20;
  o.wait_when_full = true;  // every frame, to produce far more than the budget
  Recorder r(o);
  ASSERT_TRUE(r.open());
  r.start();
  std::uint64_t most = 0;
  for (int round = 0; round < 8; ++round) {
    feed(r, 10, kNsPerSecond * (1 + round));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    most = std::max(most, dir.bytes());
  }
  ASSERT_TRUE(r.stop());
  const RecorderStats s = r.stats();
  EXPECT_EQ(s.frames, 80u);
  EXPECT_GT(s.bytes, 8ull * o.max_disk_bytes / 3) << "far more was written than the budget keeps";
  EXPECT_GE(s.files, 8u);
  // Over its budget never by more than one file (here: not at all, the closed ones keep a file's room).
  EXPECT_LE(most, o.max_disk_bytes + o.max_file_bytes);
  EXPECT_LE(dir.bytes(), o.max_disk_bytes + 500 * 1024);
  EXPECT_LT(dir.files(), s.files) << "the oldest were deleted";
  for (const auto& e : fs::directory_iterator(dir.path)) EXPECT_EQ(e.path().extension(), ".mcap") << e.path();
}

TEST(Recorder, TheEventsRingStaysWithinItsBytesAndAMarkWritesTheSecondsBefore) {
  TempDir dir;
  RecorderOptions o;
  o.output = RecordOutput::kEvents;
  o.dir = dir.path.string();
  o.ring_bytes = 2 << 20;
  o.pre_s = 60;  // the bytes bound first
  o.post_s = 0;
  o.wait_when_full = true;
  Recorder r(o);
  ASSERT_TRUE(r.open());
  r.start();
  feed(r, 30);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(dir.files(), 0u) << "nothing on disk before an event";
  const RecorderStats before = r.stats();
  EXPECT_GT(before.ring_bytes, 1u << 20);
  EXPECT_LE(before.ring_bytes, o.ring_bytes);
  r.mark();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  feed(r, 2, 10 * kNsPerSecond);  // after post_s: the file closes
  ASSERT_TRUE(r.stop());
  EXPECT_EQ(r.stats().events, 1u);
  EXPECT_EQ(r.stats().files, 1u);
  ASSERT_EQ(dir.files(), 1u);
  // The ring's 2 MiB of frames went into the file.
  EXPECT_GT(dir.bytes(), 1u << 20);
  EXPECT_LT(dir.bytes(), 4u << 20);
}

TEST(Recorder, AFullQueueDropsAndCountsWithoutWaiting) {
  TempDir dir;
  RecorderOptions o;
  o.output = RecordOutput::kEvents;
  o.dir = dir.path.string();
  o.frame_slots = 2;
  Recorder r(o);
  ASSERT_TRUE(r.open());
  r.start();
  // Faster than PNG encoding: slots run out, and each camera thread returns at once.
  const std::vector<std::uint8_t> px = noise_frame(3);
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 200; ++i) {
    r.frame(CameraId::kFront, kNsPerSecond + i, static_cast<std::uint64_t>(i), FrameBytes::kGray, 640, 480,
            px.data(), px.size());
  }
  const double took_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(r.stop());
  EXPECT_GT(r.stats().dropped_frames, 100u);
  // (Waiting for the writer would take a PNG encoding per frame: seconds.)
  EXPECT_LT(took_ms, 1000.0) << "200 frames handed over (copies of 300 KiB) without waiting for the writer";
}

TEST(Recorder, AnUnwritableDirectoryIsAClearError) {
  RecorderOptions o;
  o.output = RecordOutput::kContinuous;
  o.dir = "/proc/followd-recordings";
  Recorder r(o);
  const Status st = r.open();
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("/proc/followd-recordings"), std::string::npos) << st.error().message;
}

}  // namespace
}  // namespace followd::runtime
