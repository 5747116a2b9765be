// SPDX-License-Identifier: Apache-2.0
// The BNO055 driver: a state machine (probe → reset → wait → configure → run) that never sleeps; the bus
// thread calls step() and sleeps until the time it returns. Counts failures and re-initialises after N in a
// row, re-checks the operating mode while running, saves the calibration profile once the chip is fully
// calibrated and restores it in CONFIG mode before fusion starts. Thread-bound (the bus thread); the snapshot
// is lock-free.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "core/config.hpp"
#include "core/log.hpp"
#include "core/seqlock.hpp"
#include "hal/i2c_bus.hpp"

namespace followd::bno055 {

enum class Health : std::uint8_t { kInitializing, kOk, kDegraded, kFailed };
const char* health_name(Health h);

struct ImuSnapshot {
  TimeNs stamp_ns = 0;
  Health health = Health::kInitializing;
  double qw = 1, qx = 0, qy = 0, qz = 0;
  double yaw_rad = 0;  // heading from the quaternion, positive left
  std::array<double, 3> gyro_radps{};
  std::array<double, 3> linear_accel_mps2{};
  std::uint8_t calib_sys = 0, calib_gyr = 0, calib_acc = 0, calib_mag = 0;
  std::uint8_t sys_status = 0, sys_err = 0;
  bool profile_restored = false;
  bool profile_saved = false;
  std::uint64_t reads = 0, failures = 0, reinits = 0;
};

/// The 22 offset/radius bytes with a checked file format.
struct CalibrationProfile {
  std::array<std::uint8_t, 22> bytes{};
};
/// Encodes a profile file (magic, version, the 22 bytes, CRC-32).
std::string encode_profile(const CalibrationProfile& p);
/// Decodes and checks one; an error names what is wrong with it.
[[nodiscard]] Result<CalibrationProfile> decode_profile(const std::string& data);
std::uint32_t crc32(const std::uint8_t* data, std::size_t n);

class Bno055 {
 public:
  /// `profile_path`: where the calibration profile lives (empty: no saving or restoring).
  Bno055(hal::I2cBus& bus, const ImuConfig& config, std::string profile_path);
  /// Does the next piece of work; returns when it wants to be called again.
  TimeNs step(TimeNs now);
  const Mailbox<ImuSnapshot>& snapshot() const { return snapshot_; }
  ImuSnapshot latest() const { return snapshot_.load(); }

 private:
  enum class State { kProbe, kReset, kWaitReset, kConfigure, kRun, kSaveProfile };
  [[nodiscard]] Status write(std::uint8_t reg, std::uint8_t value);
  [[nodiscard]] Status read(std::uint8_t reg, std::uint8_t* out, std::size_t n);
  TimeNs fail(TimeNs now, const Error& e);
  TimeNs configure(TimeNs now);
  TimeNs run(TimeNs now);
  TimeNs save_profile(TimeNs now);
  void enter(State s);

  hal::I2cBus& bus_;
  ImuConfig config_;
  std::string profile_path_;
  std::uint8_t address_;
  std::uint8_t mode_;
  Logger log_{"imu"};
  State state_ = State::kProbe;
  int step_ = 0;  // position in the configure / save sequences
  TimeNs state_since_ns_ = 0, boot_ns_ = 0;
  int failures_in_row_ = 0;
  std::uint64_t cycle_ = 0;
  TimeNs period_ns_;
  std::optional<CalibrationProfile> restore_;
  CalibrationProfile read_back_;
  ImuSnapshot snap_;
  Mailbox<ImuSnapshot> snapshot_;
};

}  // namespace followd::bno055
