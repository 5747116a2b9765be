// SPDX-License-Identifier: Apache-2.0
// The Kobuki serial protocol: framing constants, command frames and feedback sub-payloads
// (../shared/hardware.md section 1; ids and layouts from kobuki_core, with the errata noted there).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace followd::kobuki {

constexpr std::uint8_t kHeader0 = 0xAA;
constexpr std::uint8_t kHeader1 = 0x55;
constexpr std::size_t kMaxPayload = 255;                // the length field is one byte
constexpr std::size_t kMaxFrame = 3 + kMaxPayload + 1;  // headers, length, payload, checksum
constexpr std::size_t kMinPayload = 3;                  // one sub-payload: id, len, one data byte

/// Command sub-payload ids (host → robot).
enum class CommandId : std::uint8_t {
  kBaseControl = 1,
  kSound = 3,
  kSoundSequence = 4,
  kRequestExtra = 9,
  kGeneralPurposeOutput = 12,
  kSetControllerGain = 13,
  kGetControllerGain = 14,
};

/// Feedback sub-payload ids (robot → host).
enum class FeedbackId : std::uint8_t {
  kBasicSensorData = 1,
  kDockingIr = 3,
  kInertial = 4,
  kCliff = 5,
  kCurrent = 6,
  kHardwareVersion = 10,
  kFirmwareVersion = 11,
  kRawGyro = 13,
  kGeneralPurposeInput = 16,
  kUdid = 19,
  kControllerInfo = 21,
};

// Request Extra flags.
constexpr std::uint16_t kRequestHardwareVersion = 0x01;
constexpr std::uint16_t kRequestFirmwareVersion = 0x02;
constexpr std::uint16_t kRequestUdid = 0x08;

enum class SoundSequence : std::uint8_t {
  kOn = 0,
  kOff,
  kRecharge,
  kButton,
  kError,
  kCleaningStart,
  kCleaningEnd
};

// General Purpose Output bits.
constexpr std::uint16_t kGpoPower3v3 = 0x0010;
constexpr std::uint16_t kGpoPower5v = 0x0020;
constexpr std::uint16_t kGpoPower12v5a = 0x0040;
constexpr std::uint16_t kGpoPower12v1a5 = 0x0080;
constexpr std::uint16_t kGpoLed1Red = 0x0100;
constexpr std::uint16_t kGpoLed1Green = 0x0200;
constexpr std::uint16_t kGpoLed2Red = 0x0400;
constexpr std::uint16_t kGpoLed2Green = 0x0800;
constexpr std::uint16_t kGpoDefault = 0x00F0;  // all external power rails on

// Basic Sensor Data flags.
constexpr std::uint8_t kBumperRight = 0x01, kBumperCentre = 0x02, kBumperLeft = 0x04;
constexpr std::uint8_t kWheelDropRight = 0x01, kWheelDropLeft = 0x02;
constexpr std::uint8_t kCliffRight = 0x01, kCliffCentre = 0x02, kCliffLeft = 0x04;
constexpr std::uint8_t kChargerStateMask = 0x0F, kChargerAdapter = 0x10;
constexpr std::uint8_t kChargerDischarging = 0, kChargerCharged = 2, kChargerCharging = 6;
constexpr double kSoundNoteFactor = 0.00000275;  // note = 1 / (f · a)

/// One complete command packet: AA 55 LEN payload CHECKSUM. Built without allocation.
class CommandFrame {
 public:
  CommandFrame();
  /// Appends a sub-payload (id, len, data). Returns false if it would not fit.
  bool append(std::uint8_t id, std::span<const std::uint8_t> data);
  std::span<const std::uint8_t> bytes() const { return {bytes_.data(), size_}; }
  std::size_t size() const { return size_; }

 private:
  std::array<std::uint8_t, kMaxFrame> bytes_{};
  std::size_t size_ = 0;
};

CommandFrame frame_base_control(std::int16_t speed_mmps, std::int16_t radius_mm);
CommandFrame frame_sound(std::uint16_t note, std::uint8_t duration_ms);
CommandFrame frame_sound_sequence(SoundSequence sequence);
CommandFrame frame_request_extra(std::uint16_t flags);
CommandFrame frame_general_purpose_output(std::uint16_t flags);
CommandFrame frame_set_controller_gain(std::uint8_t type, std::uint32_t kp_x1000, std::uint32_t ki_x1000,
                                       std::uint32_t kd_x1000);
CommandFrame frame_get_controller_gain();
/// The note value for a tone of `frequency_hz`.
std::uint16_t sound_note_for(double frequency_hz);

struct BasicSensorData {
  std::uint16_t timestamp_ms = 0;
  std::uint8_t bumper = 0;
  std::uint8_t wheel_drop = 0;
  std::uint8_t cliff = 0;
  std::uint16_t left_encoder = 0;
  std::uint16_t right_encoder = 0;
  std::int8_t left_pwm = 0;
  std::int8_t right_pwm = 0;
  std::uint8_t buttons = 0;
  std::uint8_t charger = 0;
  std::uint8_t battery_dv = 0;  // 0.1 V
  std::uint8_t over_current = 0;
};

struct DockingIr {
  std::uint8_t right = 0, central = 0, left = 0;
};

struct Inertial {
  std::int16_t angle_cdeg = 0;         // hundredths of a degree
  std::int16_t angle_rate_cdegps = 0;  // hundredths of a degree per second
};

struct CliffAdc {
  std::uint16_t right = 0, central = 0, left = 0;
};

struct MotorCurrent {
  std::uint8_t left_10ma = 0, right_10ma = 0;
};

struct Version {
  std::uint8_t major = 0, minor = 0, patch = 0;
  bool operator==(const Version&) const = default;
};

constexpr std::size_t kMaxGyroSamples = (kMaxPayload - 4) / 6;
struct RawGyro {
  std::uint8_t frame_id = 0;
  std::uint8_t count = 0;
  std::array<std::array<std::uint16_t, 3>, kMaxGyroSamples> samples{};  // raw x, y, z
};

struct GeneralPurposeInput {
  std::uint16_t digital = 0;
  std::array<std::uint16_t, 4> analog{};
};

struct Udid {
  std::array<std::uint32_t, 3> words{};
};

struct ControllerInfo {
  std::uint8_t type = 0;
  std::uint32_t p_x1000 = 0, i_x1000 = 0, d_x1000 = 0;
};

/// Everything one feedback packet can carry; `present` has bit (1 << id) set for each decoded sub-payload.
struct Feedback {
  std::uint32_t present = 0;
  BasicSensorData basic;
  DockingIr docking;
  Inertial inertial;
  CliffAdc cliff;
  MotorCurrent current;
  Version hardware;
  Version firmware;
  RawGyro gyro;
  GeneralPurposeInput gpi;
  Udid udid;
  ControllerInfo controller;

  bool has(FeedbackId id) const { return (present & (1u << static_cast<unsigned>(id))) != 0; }
  void mark(FeedbackId id) { present |= 1u << static_cast<unsigned>(id); }
};

enum class DecodeStatus { kOk, kUnknownId, kMalformed };

/// Decodes one feedback sub-payload's data (without its id and len bytes) into `out`.
DecodeStatus decode_sub_payload(std::uint8_t id, std::span<const std::uint8_t> data, Feedback& out);

/// Maps the legacy 2-byte version forms (e.g. 104 → 1.0.4, 10100 → 1.1.0, 123 → 1.0.0).
Version legacy_version(std::uint16_t value);

// Little-endian helpers shared by the codec and the simulator.
inline std::uint16_t get_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
inline std::uint32_t get_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
inline void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v & 0xFF);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
inline void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
}

}  // namespace followd::kobuki
