// SPDX-License-Identifier: Apache-2.0
// Atomic replacement: a writer killed midway leaves the old file intact.
#include "core/atomic_file.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace followd {
namespace {

namespace fs = std::filesystem;

TEST(AtomicFile, WritesAndReads) {
  const std::string path = fs::temp_directory_path() / ("followd-atomic-" + std::to_string(::getpid()));
  ASSERT_TRUE(write_file_atomically(path, "hello"));
  auto got = read_file(path);
  ASSERT_TRUE(got);
  EXPECT_EQ(*got, "hello");
  ASSERT_TRUE(write_file_atomically(path, "world!"));
  EXPECT_EQ(*read_file(path), "world!");
  fs::remove(path);
  EXPECT_FALSE(read_file(path));
  EXPECT_FALSE(write_file_atomically("/nonexistent-dir/x", "y"));
}

TEST(AtomicFile, KilledWriterLeavesTheOldContent) {
  const fs::path dir = fs::temp_directory_path() / ("followd-atomic-kill-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "profile.bin").string();
  const std::string old_content(22, 'A');
  ASSERT_TRUE(write_file_atomically(path, old_content));
  for (int round = 0; round < 5; ++round) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      const std::string big(64 * 1024 * 1024, 'B');  // long enough to be killed while writing
      for (;;) (void)write_file_atomically(path + ".other", big), (void)write_file_atomically(path, big);
    }
    ::usleep(static_cast<useconds_t>(20000 + round * 15000));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    auto got = read_file(path, 128 * 1024 * 1024);
    ASSERT_TRUE(got);
    // Either the old file or a complete new one, never a torn mix.
    EXPECT_TRUE(*got == old_content || *got == std::string(64 * 1024 * 1024, 'B')) << "size " << got->size();
    ASSERT_TRUE(write_file_atomically(path, old_content));
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace followd
