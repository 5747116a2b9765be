// SPDX-License-Identifier: Apache-2.0
// The simulated I2C bus and the BNO055 and LIDAR-Lite register models.
#include "sim/i2c_sim.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

#include "drivers/bno055/bno055_registers.hpp"
#include "drivers/lidarlite/lidarlite_registers.hpp"

namespace followd::sim {

SimI2cBus::SimI2cBus(Clock clock, TimeNs timeout_ns, std::uint32_t seed)
    : clock_(std::move(clock)), timeout_ns_(timeout_ns), rng_(seed) {}

void SimI2cBus::attach(std::uint8_t address, std::shared_ptr<I2cDeviceModel> device) {
  std::lock_guard lock(mutex_);
  devices_[address] = std::move(device);
}

void SimI2cBus::set_faults(std::uint8_t address, const I2cFaults& faults) {
  std::lock_guard lock(mutex_);
  faults_[address] = faults;
}

std::vector<I2cTransaction> SimI2cBus::log() const {
  std::lock_guard lock(mutex_);
  return log_;
}

void SimI2cBus::clear_log() {
  std::lock_guard lock(mutex_);
  log_.clear();
}

void SimI2cBus::set_logging(bool on) {
  std::lock_guard lock(mutex_);
  logging_ = on;
}

Status SimI2cBus::transfer(std::uint8_t address, std::span<const std::uint8_t> tx,
                           std::span<std::uint8_t> rx) {
  std::shared_ptr<I2cDeviceModel> dev;
  I2cFaults faults;
  bool nak = false;
  {
    std::lock_guard lock(mutex_);
    if (auto it = devices_.find(address); it != devices_.end()) dev = it->second;
    if (auto it = faults_.find(address); it != faults_.end()) faults = it->second;
    nak = faults.nak_probability > 0 &&
          std::uniform_real_distribution<double>(0, 1)(rng_) < faults.nak_probability;
  }
  const TimeNs now = clock_();
  bool ok = false;
  Status result;
  if (faults.timeout) {
    // The adapter gives up after its timeout, as i2c-rk3x does when a slave holds SCL.
    std::this_thread::sleep_for(std::chrono::nanoseconds(timeout_ns_));
    result = hal::i2c_error(ETIMEDOUT, "sim i2c");
  } else if (!dev || faults.gone || nak) {
    result = hal::i2c_error(ENXIO, "sim i2c");
  } else if (!dev->transfer(tx, rx, now)) {
    result = hal::i2c_error(ENXIO, "sim i2c");
  } else {
    ok = true;
    if (faults.flip_probability > 0) {
      std::lock_guard lock(mutex_);
      std::uniform_real_distribution<double> u(0, 1);
      for (std::uint8_t& b : rx) {
        if (u(rng_) < faults.flip_probability)
          b ^= static_cast<std::uint8_t>(1u << std::uniform_int_distribution<int>(0, 7)(rng_));
      }
    }
  }
  std::lock_guard lock(mutex_);
  if (logging_) log_.push_back({now, address, {tx.begin(), tx.end()}, rx.size(), ok});
  return result;
}

// ---- BNO055 ----

namespace {
using namespace bno055;
constexpr TimeNs kSimBootNs = 650 * kNsPerMs;  // the model NAKs this long after power-on or reset
constexpr TimeNs kStillForGyroNs = 1 * kNsPerSecond;
constexpr double kCalibLevelS = 1.5;  // seconds of fusion per calibration level of acc and mag
void put16(std::uint8_t* p, double v) {
  const auto i = static_cast<std::int16_t>(std::clamp(std::lround(v), -32768L, 32767L));
  p[0] = static_cast<std::uint8_t>(i & 0xFF);
  p[1] = static_cast<std::uint8_t>((i >> 8) & 0xFF);
}
bool is_fusion(std::uint8_t mode) {
  return mode >= 0x08 && mode <= 0x0C;
}
}  // namespace

Bno055Model::Bno055Model(Clock clock, std::function<ImuMotion()> motion) : motion_(std::move(motion)) {
  reset(clock());
}

void Bno055Model::power_cycle(TimeNs now) {
  std::lock_guard lock(mutex_);
  reset(now);
}

void Bno055Model::reset(TimeNs now) {
  regs_.fill(0);
  regs_[kChipId] = kChipIdValue;
  regs_[0x01] = 0xFB;  // accelerometer id
  regs_[0x02] = 0x32;  // magnetometer id
  regs_[0x03] = 0x0F;  // gyroscope id
  regs_[kAxisMapConfig] = 0x24;
  regs_[kUnitSel] = 0x80;
  regs_[0x36] = 0x0F;  // self-test passed
  boot_until_ns_ = now + kSimBootNs;
  mode_ready_ns_ = 0;
  fusion_since_ns_ = 0;
  still_since_ns_ = now;
  offsets_written_ = false;
}

std::uint8_t Bno055Model::reg(std::uint8_t r) const {
  std::lock_guard lock(mutex_);
  return regs_[r & 0x7F];
}

std::uint64_t Bno055Model::refused_writes() const {
  std::lock_guard lock(mutex_);
  return refused_;
}

void Bno055Model::update(TimeNs now) {
  const std::uint8_t mode = regs_[kOprMode] & 0x0F;
  std::fill(regs_.begin() + 0x08, regs_.begin() + 0x35, 0);  // outputs are zero unless fusion runs
  if (!is_fusion(mode) || now < mode_ready_ns_) {
    regs_[kSysStatus] = 0;
    return;
  }
  if (fusion_since_ns_ == 0) fusion_since_ns_ = now;
  const ImuMotion m = motion_ ? motion_() : ImuMotion{};
  if (std::abs(m.yaw_rate_radps) > 0.05 || std::abs(m.accel_x_mps2) > 0.2) still_since_ns_ = now;
  put16(&regs_[kGyrData + 4], m.yaw_rate_radps * kGyroLsbPerRadps);
  put16(&regs_[kLiaData], m.accel_x_mps2 * kAccelLsbPerMps2);
  put16(&regs_[kGrvData + 4], 9.81 * kAccelLsbPerMps2);
  put16(&regs_[kQuaData], std::cos(m.yaw_rad / 2) * kQuaternionLsb);
  put16(&regs_[kQuaData + 6], std::sin(m.yaw_rad / 2) * kQuaternionLsb);
  put16(&regs_[kEulData], m.yaw_rad * 900.0);
  regs_[kTemp] = 25;
  // Calibration: the gyro once the robot stood still for a while, accelerometer and magnetometer as fusion
  // runs (on the robot: as it is moved through orientations); a restored profile starts them calibrated.
  const double fused_s = ns_to_s(now - fusion_since_ns_);
  const int gyr = now - still_since_ns_ >= kStillForGyroNs || offsets_written_ ? 3 : 1;
  const int acc = offsets_written_ ? 3 : std::min(3, static_cast<int>(fused_s / kCalibLevelS));
  const int mag =
      mode == kModeNdof ? (offsets_written_ ? 3 : std::min(3, static_cast<int>(fused_s / kCalibLevelS))) : 0;
  const int sys = std::min({gyr, acc, mode == kModeNdof ? mag : 3});
  regs_[kCalibStat] = static_cast<std::uint8_t>((sys << 6) | (gyr << 4) | (acc << 2) | mag);
  regs_[kSysStatus] = kSysStatusFusionRunning;
  if (sys == 3 && !offsets_written_) {
    // What a calibrated chip reports: offsets and radii of its own.
    static constexpr std::uint8_t kLearned[22] = {0xF6, 0xFF, 0x0C, 0x00, 0xE2, 0xFF, 0x3A, 0x01,
                                                  0x1F, 0xFF, 0x90, 0x00, 0xFE, 0xFF, 0x01, 0x00,
                                                  0x00, 0x00, 0xE8, 0x03, 0x4B, 0x02};
    std::copy(std::begin(kLearned), std::end(kLearned), regs_.begin() + kOffsets);
  }
}

bool Bno055Model::transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx, TimeNs now) {
  std::lock_guard lock(mutex_);
  if (now < boot_until_ns_) return false;  // booting: NAK
  update(now);
  if (!tx.empty()) {
    ptr_ = tx[0] & 0x7F;
    const std::uint8_t mode = regs_[kOprMode] & 0x0F;
    for (std::size_t i = 1; i < tx.size(); ++i) {
      const std::uint8_t r = static_cast<std::uint8_t>((ptr_ + i - 1) & 0x7F);
      const std::uint8_t v = tx[i];
      if (r == kOprMode) {
        const bool to_config = (v & 0x0F) == kModeConfig;
        mode_ready_ns_ = now + (to_config ? 19 * kNsPerMs : 7 * kNsPerMs);
        if (!to_config) fusion_since_ns_ = 0;
        regs_[r] = v & 0x0F;
      } else if (r == kSysTrigger) {
        if (v & kTriggerReset) {
          reset(now);
          return true;
        }
        regs_[r] = v & 0xC1;
      } else if (r == kPageId) {
        regs_[r] = v & 1;
      } else if (mode != kModeConfig) {
        ++refused_;  // the datasheet: most registers are writable in CONFIG mode only
      } else if (r == kChipId || (r >= 0x08 && r <= 0x3A)) {
        ++refused_;  // read-only
      } else {
        regs_[r] = v;
        if (r == kOffsets + kOffsetsLength - 1)
          offsets_written_ = regs_[kOffsets + 18] != 0 || regs_[kOffsets + 19] != 0;
      }
    }
  }
  for (std::size_t i = 0; i < rx.size(); ++i) rx[i] = regs_[(ptr_ + i) & 0x7F];
  return true;
}

// ---- LIDAR-Lite v3HP ----

namespace {
using namespace lidarlite;
TimeNs acquisition_ns(std::uint8_t sig_count) {
  // More acquisitions take longer: about 0.5 ms at the short-range preset to 2 ms at maximum range.
  return 300'000 + static_cast<TimeNs>(sig_count) * 6'500;
}
}  // namespace

LidarLiteModel::LidarLiteModel(std::function<double()> range_m, std::uint32_t seed)
    : range_m_(std::move(range_m)), rng_(seed) {
  regs_[kSigCountVal] = 0x80;
  regs_[kAcqConfig] = 0x08;
  regs_[kRefCountVal] = 0x05;
  regs_[kUnitIdHigh] = 0x4C;
  regs_[kUnitIdHigh + 1] = 0x17;
}

void LidarLiteModel::set_stuck_busy(bool stuck) {
  std::lock_guard lock(mutex_);
  stuck_ = stuck;
}

std::uint8_t LidarLiteModel::reg(std::uint8_t r) const {
  std::lock_guard lock(mutex_);
  return regs_[r];
}

std::uint64_t LidarLiteModel::measurements() const {
  std::lock_guard lock(mutex_);
  return measurements_;
}

bool LidarLiteModel::transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx, TimeNs now) {
  std::lock_guard lock(mutex_);
  if (pending_ && now >= busy_until_ns_ && !stuck_) {
    // The measurement lands: distance in cm, big-endian, and a signal strength.
    pending_ = false;
    const double r = range_m_ ? range_m_() : 10.0;
    std::normal_distribution<double> noise(0.0, r < 2.0 ? 0.025 : 0.0125);
    const bool ret = r > 0 && r < kMaxRangeM;
    const auto cm =
        static_cast<std::uint16_t>(ret ? std::clamp(std::lround((r + noise(rng_)) * 100.0), 1L, 65535L) : 1);
    regs_[kFullDelayHigh] = static_cast<std::uint8_t>(cm >> 8);
    regs_[kFullDelayLow] = static_cast<std::uint8_t>(cm & 0xFF);
    regs_[kSignalStrength] = ret ? static_cast<std::uint8_t>(std::clamp(255.0 - 5.0 * r, 20.0, 255.0)) : 0;
    regs_[kStatus] = 0;
    ++measurements_;
  }
  if (!tx.empty()) {
    ptr_ = tx[0] &
           0x7F;  // bit 7 (auto-increment in the v3 manual) is accepted and ignored: v3HP always increments
    for (std::size_t i = 1; i < tx.size(); ++i) {
      const std::uint8_t r = static_cast<std::uint8_t>(ptr_ + i - 1);
      if (r == kAcqCommand && tx[i] != 0) {
        pending_ = true;
        busy_until_ns_ = now + acquisition_ns(regs_[kSigCountVal]);
        regs_[kStatus] = kStatusBusy;
      } else if (r != kStatus && r != kFullDelayHigh && r != kFullDelayLow && r != kSignalStrength) {
        regs_[r] = tx[i];
      }
    }
  }
  if (stuck_) regs_[kStatus] |= kStatusBusy;
  for (std::size_t i = 0; i < rx.size(); ++i) rx[i] = regs_[static_cast<std::uint8_t>(ptr_ + i)];
  return true;
}

}  // namespace followd::sim
