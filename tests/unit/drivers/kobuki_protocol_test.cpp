// SPDX-License-Identifier: Apache-2.0
// Command frames and feedback sub-payloads, byte for byte against frames computed by hand from the tables.
#include <gtest/gtest.h>

#include <vector>

#include "drivers/kobuki/protocol.hpp"

namespace followd::kobuki {
namespace {

std::vector<std::uint8_t> bytes(const CommandFrame& f) {
  return {f.bytes().begin(), f.bytes().end()};
}
using B = std::vector<std::uint8_t>;

TEST(KobukiCommand, BaseControl) {
  // speed 100 mm/s = 0x0064, radius 0; checksum 06^01^04^64 = 0x67
  EXPECT_EQ(bytes(frame_base_control(100, 0)),
            (B{0xAA, 0x55, 0x06, 0x01, 0x04, 0x64, 0x00, 0x00, 0x00, 0x67}));
  // speed -1 = 0xFFFF, radius 1: 06^01^04^FF^FF^01^00 = 0x02
  EXPECT_EQ(bytes(frame_base_control(-1, 1)),
            (B{0xAA, 0x55, 0x06, 0x01, 0x04, 0xFF, 0xFF, 0x01, 0x00, 0x02}));
}

TEST(KobukiCommand, Sound) {
  EXPECT_EQ(sound_note_for(1000.0), 364);  // 1 / (1000 Hz · 0.00000275)
  EXPECT_EQ(bytes(frame_sound(364, 100)), (B{0xAA, 0x55, 0x05, 0x03, 0x03, 0x6C, 0x01, 0x64, 0x0C}));
  EXPECT_EQ(bytes(frame_sound_sequence(SoundSequence::kButton)),
            (B{0xAA, 0x55, 0x03, 0x04, 0x01, 0x03, 0x05}));
}

TEST(KobukiCommand, RequestExtraGpoAndGains) {
  EXPECT_EQ(bytes(frame_request_extra(0x0B)), (B{0xAA, 0x55, 0x04, 0x09, 0x02, 0x0B, 0x00, 0x04}));
  EXPECT_EQ(bytes(frame_general_purpose_output(kGpoDefault)),
            (B{0xAA, 0x55, 0x04, 0x0C, 0x02, 0xF0, 0x00, 0xFA}));
  EXPECT_EQ(bytes(frame_set_controller_gain(1, 100000, 100, 2000)),
            (B{0xAA, 0x55, 0x0F, 0x0D, 0x0D, 0x01, 0xA0, 0x86, 0x01, 0x00, 0x64, 0x00, 0x00, 0x00, 0xD0, 0x07,
               0x00, 0x00, 0x9A}));
  EXPECT_EQ(bytes(frame_get_controller_gain()), (B{0xAA, 0x55, 0x03, 0x0E, 0x01, 0x00, 0x0C}));
}

TEST(KobukiCommand, AppendRefusesOverflow) {
  CommandFrame f;
  std::uint8_t data[200] = {};
  EXPECT_TRUE(f.append(1, {data, 200}));
  EXPECT_FALSE(f.append(1, {data, 60}));  // 202 + 62 > 255
  EXPECT_EQ(f.size(), 3u + 202u + 1u);
}

TEST(KobukiFeedback, BasicSensorData) {
  const B d{0x34, 0x12, 0x02, 0x01, 0x04, 0xFE, 0xFF, 0x03, 0x00, 0xF6, 0x0A, 0x01, 0x16, 0xA5, 0x02};
  Feedback fb;
  ASSERT_EQ(decode_sub_payload(1, d, fb), DecodeStatus::kOk);
  EXPECT_TRUE(fb.has(FeedbackId::kBasicSensorData));
  EXPECT_EQ(fb.basic.timestamp_ms, 0x1234);
  EXPECT_EQ(fb.basic.bumper, kBumperCentre);
  EXPECT_EQ(fb.basic.wheel_drop, kWheelDropRight);
  EXPECT_EQ(fb.basic.cliff, kCliffLeft);
  EXPECT_EQ(fb.basic.left_encoder, 0xFFFE);
  EXPECT_EQ(fb.basic.right_encoder, 3);
  EXPECT_EQ(fb.basic.left_pwm, -10);
  EXPECT_EQ(fb.basic.right_pwm, 10);
  EXPECT_EQ(fb.basic.buttons, 1);
  EXPECT_EQ(fb.basic.charger & kChargerStateMask, kChargerCharging);
  EXPECT_TRUE(fb.basic.charger & kChargerAdapter);
  EXPECT_EQ(fb.basic.battery_dv, 165);
  EXPECT_EQ(fb.basic.over_current, 2);
  EXPECT_EQ(decode_sub_payload(1, B(14, 0), fb), DecodeStatus::kMalformed);
}

TEST(KobukiFeedback, SmallPayloads) {
  Feedback fb;
  ASSERT_EQ(decode_sub_payload(3, B{1, 2, 3}, fb), DecodeStatus::kOk);
  EXPECT_EQ(fb.docking.right, 1);
  EXPECT_EQ(fb.docking.left, 3);
  // angle -9000 cdeg = 0xDCD8, rate 100 cdeg/s
  ASSERT_EQ(decode_sub_payload(4, B{0xD8, 0xDC, 0x64, 0x00, 0, 0, 0}, fb), DecodeStatus::kOk);
  EXPECT_EQ(fb.inertial.angle_cdeg, -9000);
  EXPECT_EQ(fb.inertial.angle_rate_cdegps, 100);
  ASSERT_EQ(decode_sub_payload(5, B{0x01, 0x00, 0xFF, 0x0F, 0x00, 0x08}, fb), DecodeStatus::kOk);
  EXPECT_EQ(fb.cliff.right, 1);
  EXPECT_EQ(fb.cliff.central, 4095);
  EXPECT_EQ(fb.cliff.left, 2048);
  ASSERT_EQ(decode_sub_payload(6, B{12, 34}, fb), DecodeStatus::kOk);
  EXPECT_EQ(fb.current.left_10ma, 12);
  EXPECT_EQ(fb.current.right_10ma, 34);
  EXPECT_EQ(decode_sub_payload(6, B{12, 34, 0, 0}, fb),
            DecodeStatus::kMalformed);  // the doc's "size 2 each" erratum
}

TEST(KobukiFeedback, Versions) {
  Feedback fb;
  ASSERT_EQ(decode_sub_payload(10, B{0x04, 0x00, 0x01, 0x00}, fb), DecodeStatus::kOk);  // 1.0.4
  EXPECT_EQ(fb.hardware, (Version{1, 0, 4}));
  ASSERT_EQ(decode_sub_payload(11, B{0x00, 0x02, 0x01, 0x00}, fb), DecodeStatus::kOk);  // 1.2.0
  EXPECT_EQ(fb.firmware, (Version{1, 2, 0}));
  ASSERT_EQ(decode_sub_payload(11, B{104, 0}, fb), DecodeStatus::kOk);  // legacy 104
  EXPECT_EQ(fb.firmware, (Version{1, 0, 4}));
  ASSERT_EQ(decode_sub_payload(11, B{0x74, 0x27}, fb), DecodeStatus::kOk);  // legacy 10100
  EXPECT_EQ(fb.firmware, (Version{1, 1, 0}));
  EXPECT_EQ(legacy_version(123), (Version{1, 0, 0}));
  EXPECT_EQ(legacy_version(110), (Version{1, 1, 0}));
  EXPECT_EQ(legacy_version(111), (Version{1, 1, 1}));
  EXPECT_EQ(legacy_version(10101), (Version{1, 1, 1}));
  EXPECT_EQ(decode_sub_payload(11, B{1, 2, 3}, fb), DecodeStatus::kMalformed);
}

TEST(KobukiFeedback, RawGyroGpiUdidControllerInfo) {
  Feedback fb;
  // frame 7, 2 samples (6 words)
  const B gyro{7, 6, 1, 0, 2, 0, 3, 0, 4, 0, 5, 0, 6, 0};
  ASSERT_EQ(decode_sub_payload(13, gyro, fb), DecodeStatus::kOk);
  EXPECT_EQ(fb.gyro.frame_id, 7);
  EXPECT_EQ(fb.gyro.count, 2);
  EXPECT_EQ(fb.gyro.samples[1][2], 6);
  EXPECT_EQ(decode_sub_payload(13, B{7, 9, 1, 0, 2, 0, 3, 0, 4, 0, 5, 0, 6, 0}, fb),
            DecodeStatus::kMalformed);
  EXPECT_EQ(decode_sub_payload(13, B{7, 3, 1, 0, 2}, fb), DecodeStatus::kMalformed);

  B gpi(16, 0);
  gpi[0] = 0x05;
  gpi[2] = 0xFF;
  gpi[3] = 0x0F;
  ASSERT_EQ(decode_sub_payload(16, gpi, fb), DecodeStatus::kOk);
  EXPECT_EQ(fb.gpi.digital, 5);
  EXPECT_EQ(fb.gpi.analog[0], 4095);

  ASSERT_EQ(decode_sub_payload(19, B{1, 0, 0, 0, 2, 0, 0, 0, 0x78, 0x56, 0x34, 0x12}, fb), DecodeStatus::kOk);
  EXPECT_EQ(fb.udid.words[2], 0x12345678u);

  ASSERT_EQ(decode_sub_payload(21, B{1, 0xA0, 0x86, 0x01, 0, 0x64, 0, 0, 0, 0xD0, 0x07, 0, 0}, fb),
            DecodeStatus::kOk);
  EXPECT_EQ(fb.controller.type, 1);
  EXPECT_EQ(fb.controller.p_x1000, 100000u);
  EXPECT_EQ(fb.controller.i_x1000, 100u);
  EXPECT_EQ(fb.controller.d_x1000, 2000u);

  EXPECT_EQ(decode_sub_payload(99, B{1, 2}, fb), DecodeStatus::kUnknownId);
}

}  // namespace
}  // namespace followd::kobuki
