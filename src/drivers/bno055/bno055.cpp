// SPDX-License-Identifier: Apache-2.0
// The BNO055 state machine.
#include "drivers/bno055/bno055.hpp"

#include <cmath>
#include <cstring>

#include "core/atomic_file.hpp"
#include "drivers/bno055/bno055_registers.hpp"

namespace followd::bno055 {
namespace {

constexpr char kProfileMagic[8] = {'F', 'D', 'B', 'N', 'O', '0', '5', '5'};
constexpr std::uint8_t kProfileVersion = 1;
constexpr std::size_t kProfileSize = sizeof kProfileMagic + 1 + kOffsetsLength + 4;
constexpr std::uint64_t kModeCheckEvery = 50;  // cycles between re-reads of OPR_MODE (0.5 s at 100 Hz)
constexpr TimeNs kFailedBackoffNs = 1 * kNsPerSecond;

std::int16_t s16(const std::uint8_t* p) {
  return static_cast<std::int16_t>(p[0] | (p[1] << 8));
}

}  // namespace

const char* health_name(Health h) {
  switch (h) {
    case Health::kInitializing:
      return "initializing";
    case Health::kOk:
      return "ok";
    case Health::kDegraded:
      return "degraded";
    case Health::kFailed:
      return "failed";
  }
  return "?";
}

std::uint32_t crc32(const std::uint8_t* data, std::size_t n) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= data[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

std::string encode_profile(const CalibrationProfile& p) {
  std::string out(kProfileMagic, sizeof kProfileMagic);
  out.push_back(static_cast<char>(kProfileVersion));
  out.append(reinterpret_cast<const char*>(p.bytes.data()), p.bytes.size());
  const std::uint32_t crc = crc32(reinterpret_cast<const std::uint8_t*>(out.data()), out.size());
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((crc >> (8 * i)) & 0xFF));
  return out;
}

Result<CalibrationProfile> decode_profile(const std::string& data) {
  if (data.size() != kProfileSize) {
    return make_error(Errc::kInvalidArgument, "calibration profile has " + std::to_string(data.size()) +
                                                  " bytes, expected " + std::to_string(kProfileSize));
  }
  if (std::memcmp(data.data(), kProfileMagic, sizeof kProfileMagic) != 0) {
    return make_error(Errc::kInvalidArgument, "not a BNO055 calibration profile (bad magic)");
  }
  if (static_cast<std::uint8_t>(data[sizeof kProfileMagic]) != kProfileVersion) {
    return make_error(Errc::kInvalidArgument, "calibration profile version is not 1");
  }
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(data.data());
  std::uint32_t stored = 0;
  for (int i = 0; i < 4; ++i)
    stored |= static_cast<std::uint32_t>(bytes[kProfileSize - 4 + static_cast<std::size_t>(i)]) << (8 * i);
  if (crc32(bytes, kProfileSize - 4) != stored) {
    return make_error(Errc::kInvalidArgument, "calibration profile checksum mismatch (corrupt file)");
  }
  CalibrationProfile p;
  std::memcpy(p.bytes.data(), bytes + sizeof kProfileMagic + 1, kOffsetsLength);
  if (p.bytes[18] == 0 && p.bytes[19] == 0) {
    return make_error(Errc::kInvalidArgument, "calibration profile has a zero accelerometer radius");
  }
  return p;
}

Bno055::Bno055(hal::I2cBus& bus, const ImuConfig& config, std::string profile_path)
    : bus_(bus),
      config_(config),
      profile_path_(std::move(profile_path)),
      address_(static_cast<std::uint8_t>(config.address)),
      mode_(config.mode == "ndof" ? kModeNdof : kModeImu),
      period_ns_(static_cast<TimeNs>(1e9 / config.rate_hz)) {}

Status Bno055::write(std::uint8_t reg, std::uint8_t value) {
  const std::uint8_t tx[2] = {reg, value};
  return bus_.transfer(address_, tx, {});
}

Status Bno055::read(std::uint8_t reg, std::uint8_t* out, std::size_t n) {
  const std::uint8_t tx[1] = {reg};
  return bus_.transfer(address_, tx, {out, n});
}

void Bno055::enter(State s) {
  state_ = s;
  step_ = 0;
}

TimeNs Bno055::fail(TimeNs now, const Error& e) {
  ++snap_.failures;
  ++failures_in_row_;
  snap_.stamp_ns = now;
  if (failures_in_row_ >= config_.max_failures) {
    log_.warn("%s after %d failures in a row: re-initialising", e.message.c_str(), failures_in_row_);
    snap_.health = Health::kFailed;
    ++snap_.reinits;
    failures_in_row_ = 0;
    enter(State::kProbe);
    boot_ns_ = now;
    snapshot_.store(snap_);
    return now + kFailedBackoffNs;
  }
  if (snap_.health == Health::kOk) snap_.health = Health::kDegraded;
  snapshot_.store(snap_);
  return now + kRetryNs;
}

TimeNs Bno055::step(TimeNs now) {
  switch (state_) {
    case State::kProbe: {
      if (boot_ns_ == 0) boot_ns_ = now;
      std::uint8_t id = 0;
      const Status st = read(kChipId, &id, 1);
      if (st && id == kChipIdValue) {
        enter(State::kReset);
        return now;
      }
      // NAKs and a wrong id are normal while the chip boots; after the boot window they count as failures.
      if (now - boot_ns_ < kBootWindowNs) return now + kRetryNs;
      boot_ns_ = now;
      return fail(now,
                  st ? make_error(Errc::kProtocol, "chip id 0x" + std::to_string(id) + " is not a BNO055")
                     : st.error());
    }
    case State::kReset:
      if (auto st = write(kSysTrigger, kTriggerReset); !st) return fail(now, st.error());
      enter(State::kWaitReset);
      state_since_ns_ = now;
      return now + kResetWaitNs;
    case State::kWaitReset: {
      std::uint8_t id = 0;
      if (const Status st = read(kChipId, &id, 1); st && id == kChipIdValue) {
        enter(State::kConfigure);
        return now;
      }
      if (now - state_since_ns_ > kResetWaitNs + kBootWindowNs) {
        return fail(now, make_error(Errc::kTimeout, "the BNO055 did not come back after its reset"));
      }
      return now + kRetryNs;
    }
    case State::kConfigure:
      return configure(now);
    case State::kRun:
      return run(now);
    case State::kSaveProfile:
      return save_profile(now);
  }
  return now + kRetryNs;
}

TimeNs Bno055::configure(TimeNs now) {
  Status st;
  const auto& placement = kPlacements[static_cast<std::size_t>(config_.placement[1] - '0')];
  switch (step_) {
    case 0:
      st = write(kOprMode, kModeConfig);
      if (st) return ++step_, now + kToConfigNs;
      break;
    case 1:
      st = write(kPageId, 0);
      break;
    case 2:
      st = write(kPwrMode, kPowerNormal);
      break;
    case 3:
      st = write(kSysTrigger, 0x00);
      break;  // internal oscillator
    case 4:
      st = write(kUnitSel, kUnitSelValue);
      break;
    case 5:
      st = write(kAxisMapConfig, config_.axis_map_config >= 0
                                     ? static_cast<std::uint8_t>(config_.axis_map_config)
                                     : placement[0]);
      break;
    case 6:
      st = write(kAxisMapSign, config_.axis_map_sign >= 0 ? static_cast<std::uint8_t>(config_.axis_map_sign)
                                                          : placement[1]);
      break;
    case 7: {
      restore_.reset();
      if (!profile_path_.empty()) {
        if (auto data = read_file(profile_path_, 4096); data) {
          if (auto p = decode_profile(*data); p) {
            restore_ = *p;
          } else {
            log_.warn("%s: %s; ignored, the chip calibrates from scratch", profile_path_.c_str(),
                      p.error().message.c_str());
          }
        }
      }
      if (restore_) {
        std::uint8_t tx[1 + kOffsetsLength];
        tx[0] = kOffsets;
        std::memcpy(tx + 1, restore_->bytes.data(), kOffsetsLength);
        st = bus_.transfer(address_, tx, {});
        if (st) {
          snap_.profile_restored = true;
          log_.info("calibration profile restored from %s", profile_path_.c_str());
        }
      }
      break;
    }
    case 8:
      st = write(kOprMode, mode_);
      if (st) return ++step_, now + kFromConfigNs;
      break;
    case 9: {
      std::uint8_t mode = 0;
      st = read(kOprMode, &mode, 1);
      if (st && (mode & 0x0F) != mode_) {
        return fail(now, make_error(Errc::kProtocol, "the BNO055 did not enter its fusion mode"));
      }
      if (st) {
        log_.info("BNO055 at 0x%02x running in %s mode", address_, mode_ == kModeNdof ? "NDOF" : "IMU");
        failures_in_row_ = 0;
        enter(State::kRun);
        return now;
      }
      break;
    }
    default:
      break;
  }
  if (!st) return fail(now, st.error());
  ++step_;
  return now;
}

TimeNs Bno055::run(TimeNs now) {
  // One burst from GYR_DATA to SYS_ERR: gyro, Euler, quaternion, linear and gravity acceleration,
  // temperature, calibration and system status.
  std::uint8_t b[kSysErr - kGyrData + 1];
  if (auto st = read(kGyrData, b, sizeof b); !st) return fail(now, st.error());
  const auto at = [&](std::uint8_t reg) { return b + (reg - kGyrData); };
  snap_.stamp_ns = now;
  for (int i = 0; i < 3; ++i) {
    snap_.gyro_radps[static_cast<std::size_t>(i)] = s16(at(kGyrData) + 2 * i) / kGyroLsbPerRadps;
    snap_.linear_accel_mps2[static_cast<std::size_t>(i)] = s16(at(kLiaData) + 2 * i) / kAccelLsbPerMps2;
  }
  snap_.qw = s16(at(kQuaData)) / kQuaternionLsb;
  snap_.qx = s16(at(kQuaData) + 2) / kQuaternionLsb;
  snap_.qy = s16(at(kQuaData) + 4) / kQuaternionLsb;
  snap_.qz = s16(at(kQuaData) + 6) / kQuaternionLsb;
  snap_.yaw_rad = std::atan2(2 * (snap_.qw * snap_.qz + snap_.qx * snap_.qy),
                             1 - 2 * (snap_.qy * snap_.qy + snap_.qz * snap_.qz));
  const std::uint8_t c = *at(kCalibStat);
  snap_.calib_sys = (c >> 6) & 3, snap_.calib_gyr = (c >> 4) & 3, snap_.calib_acc = (c >> 2) & 3,
  snap_.calib_mag = c & 3;
  snap_.sys_status = *at(kSysStatus);
  snap_.sys_err = *at(kSysErr);
  ++snap_.reads;
  failures_in_row_ = 0;
  snap_.health =
      snap_.sys_status == kSysStatusFusionRunning && snap_.sys_err == 0 ? Health::kOk : Health::kDegraded;
  snapshot_.store(snap_);

  // Re-check one configuration register now and then: a chip that reset itself is back in CONFIG mode.
  if (++cycle_ % kModeCheckEvery == 0) {
    std::uint8_t mode = 0;
    if (auto st = read(kOprMode, &mode, 1); !st) return fail(now, st.error());
    if ((mode & 0x0F) != mode_) {
      log_.warn("the BNO055 left its fusion mode (OPR_MODE 0x%02x): re-initialising", mode);
      ++snap_.reinits;
      enter(State::kProbe);
      return now;
    }
  }
  const bool calibrated = snap_.calib_sys == 3 && snap_.calib_gyr == 3 && snap_.calib_acc == 3 &&
                          (mode_ != kModeNdof || snap_.calib_mag == 3);
  if (calibrated && !snap_.profile_saved && !profile_path_.empty()) {
    enter(State::kSaveProfile);
    return now;
  }
  return now + period_ns_;
}

TimeNs Bno055::save_profile(TimeNs now) {
  Status st;
  switch (step_) {
    case 0:
      st = write(kOprMode, kModeConfig);  // the offsets are read in CONFIG mode
      if (st) return ++step_, now + kToConfigNs;
      break;
    case 1:
      st = read(kOffsets, read_back_.bytes.data(), kOffsetsLength);
      break;
    case 2:
      st = write(kOprMode, mode_);
      if (st) return ++step_, now + kFromConfigNs;
      break;
    case 3: {
      const Status saved = write_file_atomically(profile_path_, encode_profile(read_back_));
      if (saved) {
        log_.info("fully calibrated: profile saved to %s", profile_path_.c_str());
      } else {
        log_.warn("cannot save the calibration profile: %s", saved.error().message.c_str());
      }
      snap_.profile_saved = true;  // once per run either way: no retry storm on a read-only state directory
      snapshot_.store(snap_);
      enter(State::kRun);
      return now + period_ns_;
    }
    default:
      break;
  }
  if (!st) return fail(now, st.error());
  ++step_;
  return now;
}

}  // namespace followd::bno055
