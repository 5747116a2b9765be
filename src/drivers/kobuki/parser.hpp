// SPDX-License-Identifier: Apache-2.0
// Streaming parser of the Kobuki feedback byte stream: hunts AA 55, checks length and XOR checksum,
// resynchronises after garbage and decodes sub-payloads. Reentrant; one instance per stream; no allocation.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "drivers/kobuki/protocol.hpp"

namespace followd::kobuki {

struct ParserStats {
  std::uint64_t bytes = 0;
  std::uint64_t good_packets = 0;
  std::uint64_t checksum_errors = 0;
  std::uint64_t resyncs = 0;  // times bytes had to be skipped to find a header
  std::uint64_t discarded_bytes = 0;
  std::uint64_t unknown_ids = 0;  // sub-payloads skipped because their id is unknown
  std::uint64_t malformed = 0;    // sub-payloads or packets whose lengths do not fit
};

class PacketParser {
 public:
  /// Takes as many bytes as fit in the internal buffer and returns how many it took; call `poll` until
  /// it returns false before feeding more. At least kMaxFrame bytes fit after `poll` returned false.
  std::size_t feed(std::span<const std::uint8_t> data);
  /// Extracts the next valid packet's payload, if a complete one is buffered. The view stays valid until the
  /// next call of feed, poll or poll_payload. Sub-payloads are not looked at.
  bool poll_payload(std::span<const std::uint8_t>& payload);
  /// Extracts and decodes the next valid feedback packet.
  bool poll(Feedback& out);
  /// Walks the sub-payloads of `payload`, calls `visit(id, data)` for each, counts malformed ones.
  template <class Visit>
  void for_each_sub_payload(std::span<const std::uint8_t> payload, Visit&& visit);
  void count_unknown() { ++stats_.unknown_ids; }
  void count_malformed() { ++stats_.malformed; }
  /// Forgets buffered bytes (after a reconnect) but keeps the counters.
  void reset();
  const ParserStats& stats() const { return stats_; }

 private:
  void discard(std::size_t n);

  static constexpr std::size_t kCapacity = 4 * kMaxFrame;
  std::array<std::uint8_t, kCapacity> buf_{};
  std::size_t begin_ = 0, end_ = 0;
  bool hunting_ = false;  // bytes were skipped since the last good header
  ParserStats stats_;
};

template <class Visit>
void PacketParser::for_each_sub_payload(std::span<const std::uint8_t> payload, Visit&& visit) {
  std::size_t at = 0;
  while (at < payload.size()) {
    if (payload.size() - at < 2) {
      ++stats_.malformed;
      return;
    }
    const std::uint8_t id = payload[at];
    const std::size_t len = payload[at + 1];
    if (len > payload.size() - at - 2) {
      ++stats_.malformed;
      return;
    }
    visit(id, payload.subspan(at + 2, len));
    at += 2 + len;
  }
}

}  // namespace followd::kobuki
