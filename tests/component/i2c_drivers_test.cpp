// SPDX-License-Identifier: Apache-2.0
// The real BNO055 and LIDAR-Lite drivers against the register models on the simulated bus, on a simulated
// clock: start-up order (asserted on the recorded traffic), calibration round trip, faults, recovery, bounded
// waits.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>

#include "core/atomic_file.hpp"
#include "drivers/bno055/bno055.hpp"
#include "drivers/bno055/bno055_registers.hpp"
#include "drivers/lidarlite/lidarlite.hpp"
#include "drivers/lidarlite/lidarlite_registers.hpp"
#include "sim/i2c_sim.hpp"

namespace followd {
namespace {

namespace fs = std::filesystem;

/// A clock the test advances: each step() runs at the time the driver asked for.
struct SimTime {
  TimeNs now = 10 * kNsPerSecond;
  sim::Clock clock() {
    return [this] { return now; };
  }
};

template <class Driver>
void run_for(Driver& d, SimTime& t, double seconds, TimeNs* next = nullptr) {
  const TimeNs end = t.now + s_to_ns(seconds);
  TimeNs due = next ? *next : t.now;
  while (due <= end) {
    t.now = std::max(t.now, due);
    due = d.step(t.now);
  }
  t.now = end;
  if (next) *next = due;
}

class Bno055Test : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("followd-bno-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    profile_ = (dir_ / "bno055-calibration.bin").string();
    bus_ = std::make_unique<sim::SimI2cBus>(time_.clock());
    model_ = std::make_shared<sim::Bno055Model>(time_.clock(), [this] { return motion_; });
    bus_->attach(0x28, model_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  std::string profile_;
  SimTime time_;
  sim::ImuMotion motion_;
  std::unique_ptr<sim::SimI2cBus> bus_;
  std::shared_ptr<sim::Bno055Model> model_;
};

std::vector<sim::I2cTransaction> writes_of(const std::vector<sim::I2cTransaction>& log, std::uint8_t reg) {
  std::vector<sim::I2cTransaction> out;
  for (const auto& t : log) {
    if (t.ok && t.tx.size() >= 2 && t.tx[0] == reg) out.push_back(t);
  }
  return out;
}

TEST_F(Bno055Test, StartUpFollowsTheDatasheetOrder) {
  using namespace bno055;
  ImuConfig cfg;
  cfg.placement = "P3";
  Bno055 imu(*bus_, cfg, profile_);
  TimeNs next = time_.now;
  run_for(imu, time_, 2.0, &next);
  ASSERT_EQ(imu.latest().health, Health::kOk);
  const auto log = bus_->log();
  // The sequence of successful writes, register and value.
  std::vector<std::pair<std::uint8_t, std::uint8_t>> writes;
  std::vector<TimeNs> at;
  for (const auto& t : log) {
    if (t.ok && t.tx.size() == 2) {
      writes.emplace_back(t.tx[0], t.tx[1]);
      at.push_back(t.at_ns);
    }
  }
  const std::vector<std::pair<std::uint8_t, std::uint8_t>> expected = {
      {kSysTrigger, kTriggerReset}, {kOprMode, kModeConfig}, {kPageId, 0},
      {kPwrMode, kPowerNormal},     {kSysTrigger, 0x00},     {kUnitSel, 0x86},
      {kAxisMapConfig, 0x21},       {kAxisMapSign, 0x02},    {kOprMode, kModeImu}};
  ASSERT_GE(writes.size(), expected.size());
  EXPECT_EQ(std::vector(writes.begin(), writes.begin() + static_cast<std::ptrdiff_t>(expected.size())),
            expected);
  // Waits: 650 ms after the reset, the switch times after each OPR_MODE write.
  auto first_after = [&](TimeNs t0) {
    for (const auto& t : log) {
      if (t.at_ns > t0) return t.at_ns;
    }
    return TimeNs{0};
  };
  EXPECT_GE(first_after(at[0]) - at[0], 650 * kNsPerMs);
  EXPECT_GE(first_after(at[1]) - at[1], 19 * kNsPerMs);
  EXPECT_GE(first_after(at[8]) - at[8], 7 * kNsPerMs);
  EXPECT_EQ(model_->refused_writes(), 0u) << "a configuration register was written outside CONFIG mode";
  // The probe retried while the chip booted (NAKs), then read 0xA0.
  EXPECT_FALSE(log.front().ok);
  // Running: burst reads of the data block at 100 Hz.
  const std::uint64_t reads = imu.latest().reads;
  run_for(imu, time_, 1.0, &next);
  EXPECT_NEAR(static_cast<double>(imu.latest().reads - reads), 100.0, 3.0);
}

TEST_F(Bno055Test, FusionOutputsFollowTheWorld) {
  bno055::Bno055 imu(*bus_, ImuConfig{}, "");
  TimeNs next = time_.now;
  motion_ = {0.7, 0.3, 0.0};
  run_for(imu, time_, 2.0, &next);
  const auto s = imu.latest();
  EXPECT_NEAR(s.yaw_rad, 0.7, 1e-3);
  EXPECT_NEAR(s.gyro_radps[2], 0.3, 2e-3);
  EXPECT_EQ(s.sys_status, 5);
}

TEST_F(Bno055Test, CalibrationRoundTripsThroughTheProfileFile) {
  {
    bno055::Bno055 imu(*bus_, ImuConfig{}, profile_);
    TimeNs next = time_.now;
    run_for(imu, time_, 8.0, &next);  // standing still: the model calibrates
    ASSERT_TRUE(imu.latest().profile_saved);
  }
  auto saved = read_file(profile_);
  ASSERT_TRUE(saved);
  auto profile = bno055::decode_profile(*saved);
  ASSERT_TRUE(profile) << profile.error().message;
  // A fresh chip after a power cycle gets the profile back in CONFIG mode, before fusion starts.
  model_->power_cycle(time_.now);
  bus_->clear_log();
  bno055::Bno055 imu(*bus_, ImuConfig{}, profile_);
  TimeNs next = time_.now;
  run_for(imu, time_, 2.0, &next);
  EXPECT_TRUE(imu.latest().profile_restored);
  const auto log = bus_->log();
  const auto offsets = std::find_if(log.begin(), log.end(), [](const auto& t) {
    return t.ok && t.tx.size() == 23 && t.tx[0] == bno055::kOffsets;
  });
  ASSERT_NE(offsets, log.end());
  const auto fusion = std::find_if(log.begin(), log.end(), [](const auto& t) {
    return t.ok && t.tx.size() == 2 && t.tx[0] == bno055::kOprMode && t.tx[1] == bno055::kModeImu;
  });
  ASSERT_NE(fusion, log.end());
  EXPECT_LT(offsets - log.begin(), fusion - log.begin()) << "offsets must be written before fusion starts";
  for (std::size_t i = 0; i < 22; ++i) {
    EXPECT_EQ(model_->reg(static_cast<std::uint8_t>(bno055::kOffsets + i)), profile->bytes[i]);
  }
  EXPECT_EQ(model_->refused_writes(), 0u);
}

TEST_F(Bno055Test, CorruptOrShortProfilesAreReportedAndNeverApplied) {
  bno055::CalibrationProfile p;
  p.bytes[18] = 0xE8;
  std::string good = bno055::encode_profile(p);
  std::string flipped = good;
  flipped[12] ^= 0x01;
  for (const std::string& bad : {good.substr(0, 20), flipped, std::string("garbage"), std::string()}) {
    ASSERT_TRUE(write_file_atomically(profile_, bad));
    EXPECT_FALSE(bno055::decode_profile(bad));
    model_->power_cycle(time_.now);
    bus_->clear_log();
    bno055::Bno055 imu(*bus_, ImuConfig{}, profile_);
    TimeNs next = time_.now;
    run_for(imu, time_, 2.0, &next);
    EXPECT_FALSE(imu.latest().profile_restored);
    EXPECT_TRUE(writes_of(bus_->log(), bno055::kOffsets).empty());
    EXPECT_EQ(imu.latest().health, bno055::Health::kOk);
  }
  EXPECT_TRUE(bno055::decode_profile(good));
}

TEST_F(Bno055Test, NakStormDegradesThenRecovers) {
  ImuConfig cfg;
  cfg.max_failures = 5;
  bno055::Bno055 imu(*bus_, cfg, "");
  TimeNs next = time_.now;
  run_for(imu, time_, 2.0, &next);
  ASSERT_EQ(imu.latest().health, bno055::Health::kOk);
  bus_->set_faults(0x28, {1.0, 0, false, false});
  run_for(imu, time_, 0.03, &next);
  EXPECT_EQ(imu.latest().health, bno055::Health::kDegraded);
  run_for(imu, time_, 2.0, &next);
  EXPECT_EQ(imu.latest().health, bno055::Health::kFailed);
  EXPECT_GE(imu.latest().reinits, 1u);
  bus_->set_faults(0x28, {});
  run_for(imu, time_, 4.0, &next);
  EXPECT_EQ(imu.latest().health, bno055::Health::kOk);
}

TEST_F(Bno055Test, AChipThatResetItselfIsReinitialised) {
  bno055::Bno055 imu(*bus_, ImuConfig{}, "");
  TimeNs next = time_.now;
  run_for(imu, time_, 2.0, &next);
  model_->power_cycle(time_.now);  // brown-out: back in CONFIG mode after its boot
  run_for(imu, time_, 4.0, &next);
  EXPECT_EQ(imu.latest().health, bno055::Health::kOk);
  EXPECT_GE(imu.latest().reinits, 1u);
  EXPECT_EQ(model_->reg(bno055::kOprMode), bno055::kModeImu);
}

class LidarTest : public ::testing::Test {
 protected:
  void SetUp() override {
    bus_ = std::make_unique<sim::SimI2cBus>(time_.clock());
    model_ = std::make_shared<sim::LidarLiteModel>([this] { return range_; });
    bus_->attach(0x62, model_);
  }
  SimTime time_;
  double range_ = 3.2;
  std::unique_ptr<sim::SimI2cBus> bus_;
  std::shared_ptr<sim::LidarLiteModel> model_;
};

TEST_F(LidarTest, ConfiguresThePresetResetsTheReferenceFilterAndMeasures) {
  using namespace lidarlite;
  LidarConfig cfg;
  cfg.preset = 4;
  LidarLite lidar(*bus_, cfg);
  TimeNs next = time_.now;
  run_for(lidar, time_, 1.0, &next);
  EXPECT_EQ(model_->reg(kSigCountVal), 0x80);
  EXPECT_EQ(model_->reg(kAcqConfig), 0x08);
  EXPECT_EQ(model_->reg(kRefCountVal), 0x05);
  EXPECT_EQ(model_->reg(kThresholdBypass), 0x80);
  // The reference filter reset: filter off and reference count 0xFF around one measurement, then restored.
  std::vector<std::pair<std::uint8_t, std::uint8_t>> writes;
  for (const auto& t : bus_->log()) {
    if (t.ok && t.tx.size() == 2) writes.emplace_back(t.tx[0], t.tx[1]);
  }
  const std::vector<std::pair<std::uint8_t, std::uint8_t>> expected = {
      {kSigCountVal, 0x80}, {kAcqConfig, 0x08},     {kRefCountVal, 0x05}, {kThresholdBypass, 0x80},
      {kAcqConfig, 0x18},   {kRefCountVal, 0xFF},   {kAcqCommand, 0x01},  {kAcqConfig, 0x08},
      {kRefCountVal, 0x05}, {kAcqCommand, kMeasure}};
  ASSERT_GE(writes.size(), expected.size());
  EXPECT_EQ(std::vector(writes.begin(), writes.begin() + static_cast<std::ptrdiff_t>(expected.size())),
            expected);
  const auto s = lidar.latest();
  EXPECT_TRUE(s.valid);
  EXPECT_NEAR(s.range_m, 3.2, 0.06);
  EXPECT_EQ(s.health, Health::kOk);
  // At least 100 Hz.
  const auto before = s.readings;
  run_for(lidar, time_, 1.0, &next);
  EXPECT_GE(lidar.latest().readings - before, 99u);
}

TEST_F(LidarTest, NoReturnIsFlaggedInvalid) {
  range_ = 60.0;  // beyond its range
  lidarlite::LidarLite lidar(*bus_, LidarConfig{});
  TimeNs next = time_.now;
  run_for(lidar, time_, 0.5, &next);
  EXPECT_FALSE(lidar.latest().valid);
  EXPECT_GT(lidar.latest().invalid, 10u);
}

TEST_F(LidarTest, BiasCorrectionCadence) {
  LidarConfig cfg;
  cfg.bias_correction_interval = 10;
  lidarlite::LidarLite lidar(*bus_, cfg);
  TimeNs next = time_.now;
  run_for(lidar, time_, 1.0, &next);
  int biased = 0, plain = 0;
  for (const auto& t : bus_->log()) {
    if (t.ok && t.tx.size() == 2 && t.tx[0] == lidarlite::kAcqCommand) (t.tx[1] == 0x04 ? biased : plain)++;
  }
  EXPECT_NEAR(static_cast<double>(biased) / (biased + plain), 0.1, 0.02);
}

TEST_F(LidarTest, StuckBusyNeverBlocksBeyondTheTimeoutAndRecovers) {
  LidarConfig cfg;
  cfg.timeout_s = 0.02;
  lidarlite::LidarLite lidar(*bus_, cfg);
  TimeNs next = time_.now;
  run_for(lidar, time_, 0.5, &next);
  model_->set_stuck_busy(true);
  // Every step returns at once (the driver never sleeps); the timeout is in simulated time.
  const auto wall0 = std::chrono::steady_clock::now();
  run_for(lidar, time_, 2.0, &next);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count(), 1.0);
  EXPECT_GT(lidar.latest().timeouts, 2u);
  EXPECT_FALSE(lidar.latest().valid);
  model_->set_stuck_busy(false);
  run_for(lidar, time_, 2.0, &next);
  EXPECT_TRUE(lidar.latest().valid);
  EXPECT_EQ(lidar.latest().health, lidarlite::Health::kOk);
}

TEST_F(LidarTest, ADeviceThatGoesAwayIsReportedFailedAndComesBack) {
  lidarlite::LidarLite lidar(*bus_, LidarConfig{});
  TimeNs next = time_.now;
  run_for(lidar, time_, 0.5, &next);
  bus_->set_faults(0x62, {0, 0, false, true});
  run_for(lidar, time_, 1.0, &next);
  EXPECT_EQ(lidar.latest().health, lidarlite::Health::kFailed);
  bus_->set_faults(0x62, {});
  run_for(lidar, time_, 3.0, &next);
  EXPECT_EQ(lidar.latest().health, lidarlite::Health::kOk);
  EXPECT_TRUE(lidar.latest().valid);
}

TEST(LinuxI2c, OpeningSomethingThatIsNotAnAdapterIsAClearError) {
  auto missing = hal::open_linux_i2c("/dev/i2c-does-not-exist", 20 * kNsPerMs);
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, Errc::kNoDevice);
  EXPECT_NE(missing.error().message.find("/dev/i2c-does-not-exist"), std::string::npos);
  auto null_dev = hal::open_linux_i2c("/dev/null", 20 * kNsPerMs);
  ASSERT_FALSE(null_dev);
  EXPECT_NE(null_dev.error().message.find("is not an I2C adapter"), std::string::npos);
  EXPECT_EQ(hal::i2c_error(ENXIO, "x").code, Errc::kNoAck);
  EXPECT_EQ(hal::i2c_error(EREMOTEIO, "x").code, Errc::kNoAck);
  EXPECT_EQ(hal::i2c_error(ETIMEDOUT, "x").code, Errc::kTimeout);
  EXPECT_EQ(hal::i2c_error(EAGAIN, "x").code, Errc::kBusy);
}

}  // namespace
}  // namespace followd
