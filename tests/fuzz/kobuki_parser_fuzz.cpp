// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: arbitrary bytes, in arbitrary chunk sizes, through the Kobuki feedback parser and
// decoders.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "drivers/kobuki/parser.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace followd::kobuki;
  PacketParser parser;
  std::size_t at = 0;
  std::uint64_t packets = 0;
  // The first byte picks the chunk size, so that splits at every position get exercised.
  const std::size_t chunk = size > 0 ? 1 + data[0] % 64 : 1;
  while (at < size) {
    const std::size_t n = std::min(chunk, size - at);
    std::size_t taken = 0;
    while (taken < n) {
      taken += parser.feed({data + at + taken, n - taken});
      Feedback fb;
      while (parser.poll(fb)) {
        ++packets;
        if (fb.has(FeedbackId::kRawGyro) && fb.gyro.count > kMaxGyroSamples) std::abort();
      }
    }
    at += n;
  }
  const ParserStats& s = parser.stats();
  if (s.good_packets != packets || s.bytes != size) std::abort();
  // Every byte is either in a good packet, discarded, counted in a checksum error, or still buffered.
  if (s.discarded_bytes > size) std::abort();
  return 0;
}
