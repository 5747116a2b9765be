// SPDX-License-Identifier: Apache-2.0
// Streaming parser of the Kobuki feedback byte stream.
#include "drivers/kobuki/parser.hpp"

#include <algorithm>
#include <cstring>

namespace followd::kobuki {

std::size_t PacketParser::feed(std::span<const std::uint8_t> data) {
  if (begin_ > 0 && kCapacity - end_ < data.size()) {  // compact
    std::memmove(buf_.data(), buf_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  const std::size_t n = std::min(data.size(), kCapacity - end_);
  std::memcpy(buf_.data() + end_, data.data(), n);
  end_ += n;
  stats_.bytes += n;
  return n;
}

void PacketParser::reset() {
  begin_ = end_ = 0;
  hunting_ = false;
}

void PacketParser::discard(std::size_t n) {
  if (n == 0) return;
  if (!hunting_) {
    ++stats_.resyncs;
    hunting_ = true;
  }
  stats_.discarded_bytes += n;
  begin_ += n;
}

bool PacketParser::poll_payload(std::span<const std::uint8_t>& payload) {
  for (;;) {
    const std::uint8_t* base = buf_.data() + begin_;
    const std::size_t avail = end_ - begin_;
    // Hunt for the two header bytes.
    std::size_t i = 0;
    while (i + 1 < avail && !(base[i] == kHeader0 && base[i + 1] == kHeader1)) ++i;
    if (i + 1 >= avail) {
      // Keep a trailing 0xAA: it may be the first header byte of the next packet.
      const std::size_t keep = (avail > 0 && base[avail - 1] == kHeader0) ? 1 : 0;
      discard(avail - keep);
      return false;
    }
    discard(i);
    base = buf_.data() + begin_;
    const std::size_t left = end_ - begin_;
    if (left < 3) return false;
    const std::size_t length = base[2];
    if (left < 3 + length + 1) return false;  // wait for the rest of the frame
    std::uint8_t x = 0;
    for (std::size_t k = 2; k < 3 + length + 1; ++k) x ^= base[k];
    if (x != 0) {
      ++stats_.checksum_errors;
      // Skip only the first header byte: a packet may start inside what looked like this one.
      hunting_ = false;
      discard(1);
      continue;
    }
    hunting_ = false;
    begin_ += 3 + length + 1;
    if (length < kMinPayload) {
      ++stats_.malformed;
      continue;
    }
    payload = {base + 3, length};
    ++stats_.good_packets;
    return true;
  }
}

bool PacketParser::poll(Feedback& out) {
  std::span<const std::uint8_t> payload;
  if (!poll_payload(payload)) return false;
  out.present = 0;
  for_each_sub_payload(payload, [&](std::uint8_t id, std::span<const std::uint8_t> data) {
    switch (decode_sub_payload(id, data, out)) {
      case DecodeStatus::kOk:
        break;
      case DecodeStatus::kUnknownId:
        ++stats_.unknown_ids;
        break;
      case DecodeStatus::kMalformed:
        ++stats_.malformed;
        break;
    }
  });
  return true;
}

}  // namespace followd::kobuki
