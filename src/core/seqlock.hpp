// SPDX-License-Identifier: Apache-2.0
// Latest-value mailbox for one writer and many readers (a seqlock): readers never block the writer and never
// see a torn value. The payload is copied as atomic words with release stores and acquire loads instead of
// fences, so the protocol is data-race free in the C++ model and ThreadSanitizer can check it.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace followd {

/// Thread-safe for one writer thread and any number of reader threads.
template <class T>
class Mailbox {
  static_assert(std::is_trivially_copyable_v<T>, "Mailbox payloads must be trivially copyable");
  static constexpr std::size_t kWords = (sizeof(T) + sizeof(std::uint64_t) - 1) / sizeof(std::uint64_t);

 public:
  Mailbox() {
    store(T{});
    version_.store(0, std::memory_order_relaxed);
  }

  void store(const T& value) {
    std::uint64_t words[kWords] = {};
    std::memcpy(words, &value, sizeof(T));
    const std::uint64_t seq = seq_.load(std::memory_order_relaxed);
    seq_.store(seq + 1, std::memory_order_relaxed);
    // Each word's release store orders the odd sequence number before it: a reader that sees a new word also
    // sees the write in progress when it re-reads the sequence number.
    for (std::size_t i = 0; i < kWords; ++i) data_[i].store(words[i], std::memory_order_release);
    seq_.store(seq + 2, std::memory_order_release);
    version_.fetch_add(1, std::memory_order_release);
  }

  /// Copies the latest value; retries while a write is in progress (the writer never waits).
  T load() const {
    std::uint64_t words[kWords];
    for (;;) {
      const std::uint64_t before = seq_.load(std::memory_order_acquire);
      if (before & 1u) continue;
      for (std::size_t i = 0; i < kWords; ++i) words[i] = data_[i].load(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) == before) break;
    }
    T value;
    std::memcpy(&value, words, sizeof(T));
    return value;
  }

  /// Number of stores so far; a reader can tell whether anything new arrived.
  std::uint64_t version() const { return version_.load(std::memory_order_acquire); }

 private:
  std::atomic<std::uint64_t> seq_{0};
  std::atomic<std::uint64_t> version_{0};
  std::atomic<std::uint64_t> data_[kWords];
};

}  // namespace followd
