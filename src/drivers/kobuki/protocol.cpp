// SPDX-License-Identifier: Apache-2.0
// Encoders of command frames and decoders of feedback sub-payloads of the Kobuki protocol.
#include "drivers/kobuki/protocol.hpp"

#include <cmath>

namespace followd::kobuki {

CommandFrame::CommandFrame() {
  bytes_[0] = kHeader0;
  bytes_[1] = kHeader1;
  bytes_[2] = 0;  // length
  bytes_[3] = 0;  // checksum of an empty payload
  size_ = 4;
}

bool CommandFrame::append(std::uint8_t id, std::span<const std::uint8_t> data) {
  const std::size_t payload = bytes_[2];
  if (payload + 2 + data.size() > kMaxPayload) return false;
  std::size_t at = 3 + payload;
  bytes_[at++] = id;
  bytes_[at++] = static_cast<std::uint8_t>(data.size());
  for (std::uint8_t b : data) bytes_[at++] = b;
  bytes_[2] = static_cast<std::uint8_t>(at - 3);
  std::uint8_t checksum = 0;
  for (std::size_t i = 2; i < at; ++i) checksum ^= bytes_[i];
  bytes_[at] = checksum;
  size_ = at + 1;
  return true;
}

namespace {
CommandFrame single(CommandId id, std::span<const std::uint8_t> data) {
  CommandFrame f;
  f.append(static_cast<std::uint8_t>(id), data);
  return f;
}
}  // namespace

CommandFrame frame_base_control(std::int16_t speed_mmps, std::int16_t radius_mm) {
  std::uint8_t d[4];
  put_u16(d, static_cast<std::uint16_t>(speed_mmps));
  put_u16(d + 2, static_cast<std::uint16_t>(radius_mm));
  return single(CommandId::kBaseControl, d);
}

CommandFrame frame_sound(std::uint16_t note, std::uint8_t duration_ms) {
  std::uint8_t d[3];
  put_u16(d, note);
  d[2] = duration_ms;
  return single(CommandId::kSound, d);
}

CommandFrame frame_sound_sequence(SoundSequence sequence) {
  const std::uint8_t d[1] = {static_cast<std::uint8_t>(sequence)};
  return single(CommandId::kSoundSequence, d);
}

CommandFrame frame_request_extra(std::uint16_t flags) {
  std::uint8_t d[2];
  put_u16(d, flags);
  return single(CommandId::kRequestExtra, d);
}

CommandFrame frame_general_purpose_output(std::uint16_t flags) {
  std::uint8_t d[2];
  put_u16(d, flags);
  return single(CommandId::kGeneralPurposeOutput, d);
}

CommandFrame frame_set_controller_gain(std::uint8_t type, std::uint32_t kp_x1000, std::uint32_t ki_x1000,
                                       std::uint32_t kd_x1000) {
  std::uint8_t d[13];
  d[0] = type;
  put_u32(d + 1, kp_x1000);
  put_u32(d + 5, ki_x1000);
  put_u32(d + 9, kd_x1000);
  return single(CommandId::kSetControllerGain, d);
}

CommandFrame frame_get_controller_gain() {
  const std::uint8_t d[1] = {0};
  return single(CommandId::kGetControllerGain, d);
}

std::uint16_t sound_note_for(double frequency_hz) {
  if (!(frequency_hz > 0)) return 0;
  const double note = 1.0 / (frequency_hz * kSoundNoteFactor);
  return note >= 65535.0 ? 65535 : static_cast<std::uint16_t>(std::lround(note));
}

Version legacy_version(std::uint16_t value) {
  if (value == 123) return {1, 0, 0};  // kobuki_core's mapping of an early firmware tag
  if (value >= 10000) {
    return {static_cast<std::uint8_t>(value / 10000), static_cast<std::uint8_t>((value / 100) % 100),
            static_cast<std::uint8_t>(value % 100)};
  }
  return {static_cast<std::uint8_t>(value / 100), static_cast<std::uint8_t>((value / 10) % 10),
          static_cast<std::uint8_t>(value % 10)};
}

DecodeStatus decode_sub_payload(std::uint8_t id, std::span<const std::uint8_t> data, Feedback& out) {
  const std::uint8_t* p = data.data();
  const std::size_t n = data.size();
  const auto fid = static_cast<FeedbackId>(id);
  switch (fid) {
    case FeedbackId::kBasicSensorData: {
      if (n != 15) return DecodeStatus::kMalformed;
      BasicSensorData& b = out.basic;
      b.timestamp_ms = get_u16(p);
      b.bumper = p[2];
      b.wheel_drop = p[3];
      b.cliff = p[4];
      b.left_encoder = get_u16(p + 5);
      b.right_encoder = get_u16(p + 7);
      b.left_pwm = static_cast<std::int8_t>(p[9]);
      b.right_pwm = static_cast<std::int8_t>(p[10]);
      b.buttons = p[11];
      b.charger = p[12];
      b.battery_dv = p[13];
      b.over_current = p[14];
      break;
    }
    case FeedbackId::kDockingIr:
      if (n != 3) return DecodeStatus::kMalformed;
      out.docking = {p[0], p[1], p[2]};
      break;
    case FeedbackId::kInertial:
      if (n != 7) return DecodeStatus::kMalformed;
      out.inertial.angle_cdeg = static_cast<std::int16_t>(get_u16(p));
      out.inertial.angle_rate_cdegps = static_cast<std::int16_t>(get_u16(p + 2));
      break;
    case FeedbackId::kCliff:
      if (n != 6) return DecodeStatus::kMalformed;
      out.cliff = {get_u16(p), get_u16(p + 2), get_u16(p + 4)};
      break;
    case FeedbackId::kCurrent:
      if (n != 2) return DecodeStatus::kMalformed;
      out.current = {p[0], p[1]};
      break;
    case FeedbackId::kHardwareVersion:
    case FeedbackId::kFirmwareVersion: {
      Version v;
      if (n == 4) {
        v = {p[2], p[1], p[0]};
      } else if (n == 2) {
        v = legacy_version(get_u16(p));
      } else {
        return DecodeStatus::kMalformed;
      }
      (fid == FeedbackId::kHardwareVersion ? out.hardware : out.firmware) = v;
      break;
    }
    case FeedbackId::kRawGyro: {
      if (n < 2 || (n - 2) % 6 != 0) return DecodeStatus::kMalformed;
      const std::size_t samples = (n - 2) / 6;
      if (p[1] != samples * 3 || samples > kMaxGyroSamples) return DecodeStatus::kMalformed;
      out.gyro.frame_id = p[0];
      out.gyro.count = static_cast<std::uint8_t>(samples);
      for (std::size_t s = 0; s < samples; ++s) {
        for (std::size_t a = 0; a < 3; ++a) out.gyro.samples[s][a] = get_u16(p + 2 + 6 * s + 2 * a);
      }
      break;
    }
    case FeedbackId::kGeneralPurposeInput:
      if (n != 16) return DecodeStatus::kMalformed;
      out.gpi.digital = get_u16(p);
      for (std::size_t i = 0; i < 4; ++i) out.gpi.analog[i] = get_u16(p + 2 + 2 * i);
      break;
    case FeedbackId::kUdid:
      if (n != 12) return DecodeStatus::kMalformed;
      for (std::size_t i = 0; i < 3; ++i) out.udid.words[i] = get_u32(p + 4 * i);
      break;
    case FeedbackId::kControllerInfo:
      if (n != 13) return DecodeStatus::kMalformed;
      out.controller = {p[0], get_u32(p + 1), get_u32(p + 5), get_u32(p + 9)};
      break;
    default:
      return DecodeStatus::kUnknownId;
  }
  out.mark(fid);
  return DecodeStatus::kOk;
}

}  // namespace followd::kobuki
