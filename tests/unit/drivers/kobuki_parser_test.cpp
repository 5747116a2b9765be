// SPDX-License-Identifier: Apache-2.0
// The streaming parser: framing, checksum, resynchronisation, unknown and malformed sub-payloads.
#include <gtest/gtest.h>

#include <vector>

#include "drivers/kobuki/parser.hpp"

namespace followd::kobuki {
namespace {

using B = std::vector<std::uint8_t>;
// A Basic Sensor Data packet computed by hand (timestamp 0x1234, encoders 0xFFFE / 3, battery 16.5 V).
const B kBasic{0xAA, 0x55, 0x11, 0x01, 0x0F, 0x34, 0x12, 0x02, 0x01, 0x04, 0xFE,
               0xFF, 0x03, 0x00, 0xF6, 0x0A, 0x01, 0x16, 0xA5, 0x02, 0x70};

int parse_all(PacketParser& p, const B& data, std::vector<Feedback>* out = nullptr) {
  int n = 0;
  for (std::size_t off = 0; off < data.size();) {
    off += p.feed({data.data() + off, data.size() - off});
    Feedback fb;
    while (p.poll(fb)) {
      ++n;
      if (out) out->push_back(fb);
    }
  }
  return n;
}

B concat(std::initializer_list<B> parts) {
  B all;
  for (const B& p : parts) all.insert(all.end(), p.begin(), p.end());
  return all;
}

TEST(KobukiParser, ParsesOnePacket) {
  PacketParser p;
  std::vector<Feedback> got;
  EXPECT_EQ(parse_all(p, kBasic, &got), 1);
  EXPECT_EQ(got[0].basic.timestamp_ms, 0x1234);
  EXPECT_EQ(p.stats().good_packets, 1u);
  EXPECT_EQ(p.stats().resyncs, 0u);
}

TEST(KobukiParser, ByteByByte) {
  PacketParser p;
  int n = 0;
  for (std::uint8_t b : concat({kBasic, kBasic})) {
    p.feed({&b, 1});
    Feedback fb;
    while (p.poll(fb)) ++n;
  }
  EXPECT_EQ(n, 2);
}

TEST(KobukiParser, ResynchronisesAfterGarbage) {
  PacketParser p;
  EXPECT_EQ(parse_all(p, concat({B{0x00, 0xAA, 0x13, 0xAA, 0xAA}, kBasic, B{0x55, 0x55}, kBasic})), 2);
  EXPECT_EQ(p.stats().resyncs, 2u);
  EXPECT_EQ(p.stats().discarded_bytes, 5u + 2u);  // all of the garbage: its last 0xAA is not a header
}

TEST(KobukiParser, ChecksumErrorLosesOnlyThatPacket) {
  B bad = kBasic;
  bad[10] ^= 0x10;
  PacketParser p;
  EXPECT_EQ(parse_all(p, concat({kBasic, bad, kBasic})), 2);
  EXPECT_EQ(p.stats().checksum_errors, 1u);
}

TEST(KobukiParser, CorruptLengthDoesNotSwallowFollowingPackets) {
  B bad = kBasic;
  bad[2] = 0xFF;  // claims 255 payload bytes: the next packets are inside that span
  B stream = bad;
  for (int i = 0; i < 20; ++i) stream.insert(stream.end(), kBasic.begin(), kBasic.end());
  PacketParser p;
  EXPECT_EQ(parse_all(p, stream), 20);
  EXPECT_EQ(p.stats().checksum_errors, 1u);
}

TEST(KobukiParser, SkipsUnknownAndRejectsMalformedSubPayloads) {
  // unknown id 0x63 (2 bytes) then a Current payload: 05 63 02 AA BB 06 02 0C 22 -> checksum
  B pkt{0xAA, 0x55, 0x08, 0x63, 0x02, 0xAA, 0xBB, 0x06, 0x02, 0x0C, 0x22};
  std::uint8_t cs = 0;
  for (std::size_t i = 2; i < pkt.size(); ++i) cs ^= pkt[i];
  pkt.push_back(cs);
  PacketParser p;
  std::vector<Feedback> got;
  EXPECT_EQ(parse_all(p, pkt, &got), 1);
  EXPECT_EQ(p.stats().unknown_ids, 1u);
  EXPECT_TRUE(got[0].has(FeedbackId::kCurrent));
  EXPECT_EQ(got[0].current.right_10ma, 0x22);

  // a sub-payload whose length runs past the packet: 03 01 09 00 ... -> malformed, nothing decoded
  B bad{0xAA, 0x55, 0x03, 0x01, 0x09, 0x00};
  bad.push_back(static_cast<std::uint8_t>(0x03 ^ 0x01 ^ 0x09 ^ 0x00));
  got.clear();
  EXPECT_EQ(parse_all(p, bad, &got), 1);
  EXPECT_EQ(got[0].present, 0u);
  EXPECT_EQ(p.stats().malformed, 1u);
}

TEST(KobukiParser, TooShortPayloadIsMalformed) {
  const B tiny{0xAA, 0x55, 0x02, 0x01, 0x00, 0x03};
  PacketParser p;
  EXPECT_EQ(parse_all(p, concat({tiny, kBasic})), 1);
  EXPECT_EQ(p.stats().malformed, 1u);
}

TEST(KobukiParser, EmptyAndTrailingHeaderByte) {
  PacketParser p;
  EXPECT_EQ(parse_all(p, B{}), 0);
  B head(kBasic.begin(), kBasic.begin() + 1);
  B rest(kBasic.begin() + 1, kBasic.end());
  EXPECT_EQ(parse_all(p, head), 0);
  EXPECT_EQ(parse_all(p, rest), 1);
}

}  // namespace
}  // namespace followd::kobuki
