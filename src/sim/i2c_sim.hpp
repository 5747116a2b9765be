// SPDX-License-Identifier: Apache-2.0
// Simulated I2C: a bus that answers real transactions from register models of the chips, with fault injection
// (NAK, timeout, bit flips, a device gone) and a log of every transaction for tests. Thread-safe.
#pragma once

#include <array>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <vector>

#include "hal/i2c_bus.hpp"

namespace followd::sim {

using Clock = std::function<TimeNs()>;

/// A chip on the simulated bus: it sees exactly what an i2c-dev transfer puts on the wire.
class I2cDeviceModel {
 public:
  virtual ~I2cDeviceModel() = default;
  /// Returns false to NAK the transaction.
  virtual bool transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx, TimeNs now) = 0;
};

struct I2cTransaction {
  TimeNs at_ns;
  std::uint8_t address;
  std::vector<std::uint8_t> tx;
  std::size_t rx_len;
  bool ok;
};

struct I2cFaults {
  double nak_probability = 0;   // per transaction
  double flip_probability = 0;  // per byte read
  bool timeout = false;         // transactions hang until the adapter's timeout, then fail
  bool gone = false;            // the device is unplugged: every transaction NAKs
};

class SimI2cBus final : public hal::I2cBus {
 public:
  explicit SimI2cBus(Clock clock, TimeNs timeout_ns = 20 * kNsPerMs, std::uint32_t seed = 1);
  void attach(std::uint8_t address, std::shared_ptr<I2cDeviceModel> device);
  void set_faults(std::uint8_t address, const I2cFaults& faults);
  Status transfer(std::uint8_t address, std::span<const std::uint8_t> tx,
                  std::span<std::uint8_t> rx) override;
  std::vector<I2cTransaction> log() const;
  void clear_log();
  void set_logging(bool on);

 private:
  Clock clock_;
  TimeNs timeout_ns_;
  mutable std::mutex mutex_;
  std::map<std::uint8_t, std::shared_ptr<I2cDeviceModel>> devices_;
  std::map<std::uint8_t, I2cFaults> faults_;
  std::mt19937 rng_;
  std::vector<I2cTransaction> log_;
  bool logging_ = true;
};

/// What the simulated world tells the chips.
struct ImuMotion {
  double yaw_rad = 0;
  double yaw_rate_radps = 0;
  double accel_x_mps2 = 0;
};

/// BNO055 register model: page and mode rules (outputs zero in CONFIG, configuration writes refused outside
/// CONFIG, switch and reset times, NAKs while booting), calibration status that rises with time in fusion
/// (the gyro once the robot stands still), offset registers, fusion outputs from the world's motion.
class Bno055Model final : public I2cDeviceModel {
 public:
  Bno055Model(Clock clock, std::function<ImuMotion()> motion);
  bool transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx, TimeNs now) override;
  std::uint8_t reg(std::uint8_t r) const;
  std::uint64_t refused_writes() const;
  void power_cycle(TimeNs now);

 private:
  void reset(TimeNs now);
  void update(TimeNs now);
  std::function<ImuMotion()> motion_;
  mutable std::mutex mutex_;
  std::array<std::uint8_t, 128> regs_{};
  std::uint8_t ptr_ = 0;
  TimeNs boot_until_ns_ = 0, mode_ready_ns_ = 0, fusion_since_ns_ = 0, still_since_ns_ = 0;
  std::uint64_t refused_ = 0;
  bool offsets_written_ = false;
};

/// LIDAR-Lite v3HP register model: a measurement is busy for its acquisition time, then the distance
/// registers hold the range the world reports; a stuck busy flag can be injected.
class LidarLiteModel final : public I2cDeviceModel {
 public:
  explicit LidarLiteModel(std::function<double()> range_m, std::uint32_t seed = 1);
  bool transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx, TimeNs now) override;
  void set_stuck_busy(bool stuck);
  std::uint8_t reg(std::uint8_t r) const;
  std::uint64_t measurements() const;

 private:
  std::function<double()> range_m_;
  mutable std::mutex mutex_;
  std::array<std::uint8_t, 256> regs_{};
  std::uint8_t ptr_ = 0;
  TimeNs busy_until_ns_ = 0;
  bool stuck_ = false;
  bool pending_ = false;
  std::uint64_t measurements_ = 0;
  std::mt19937 rng_;
};

}  // namespace followd::sim
