// SPDX-License-Identifier: Apache-2.0
// `followd calibrate imu`: the BNO055's live calibration status until it is fully calibrated, then the
// profile saved in the state directory (restored at every start).
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>

#include "app/cli.hpp"
#include "app/config_load.hpp"
#include "app/signals.hpp"
#include "drivers/bno055/bno055.hpp"
#include "sim/i2c_sim.hpp"

namespace followd::app {
namespace {

int calibrate_imu(const Args& args) {
  std::string state_dir;
  double timeout_s = 600;
  for (std::size_t i = 1; i < args.rest.size(); ++i) {
    const std::string& w = args.rest[i];
    if (w == "--state-dir" && i + 1 < args.rest.size()) {
      state_dir = args.rest[++i];
    } else if (w == "--timeout" && i + 1 < args.rest.size()) {
      timeout_s = std::strtod(args.rest[++i].c_str(), nullptr);
    } else {
      std::fprintf(stderr, "followd calibrate imu: unexpected argument '%s'\n", w.c_str());
      return kExitUsage;
    }
  }
  const ConfigLoader loader = load_from_args(args.common);
  if (!report_config_errors(loader)) return kExitConfig;
  Config config = loader.config();
  if (state_dir.empty()) state_dir = config.state_dir;
  if (config.imu.device.is_disabled()) {
    std::fprintf(stderr, "followd calibrate imu: imu.device is disabled in the configuration\n");
    return kExitConfig;
  }
  std::error_code ec;
  std::filesystem::create_directories(state_dir, ec);
  if (ec) {
    std::fprintf(stderr, "followd calibrate imu: cannot create %s: %s\n", state_dir.c_str(),
                 ec.message().c_str());
    return kExitIoErr;
  }
  const std::string profile = state_dir + "/bno055-calibration.bin";
  std::unique_ptr<hal::I2cBus> bus;
  if (config.imu.device.is_sim()) {
    auto sim_bus = std::make_unique<sim::SimI2cBus>([] { return monotonic_now_ns(); });
    sim_bus->set_logging(false);
    sim_bus->attach(static_cast<std::uint8_t>(config.imu.address),
                    std::make_shared<sim::Bno055Model>([] { return monotonic_now_ns(); },
                                                       [] { return sim::ImuMotion{}; }));
    bus = std::move(sim_bus);
  } else {
    auto real = hal::open_linux_i2c(config.imu.device.value, 20 * kNsPerMs);
    if (!real) {
      std::fprintf(stderr, "followd calibrate imu: %s\n", real.error().message.c_str());
      return kExitUnavailable;
    }
    bus = std::move(*real);
  }
  // A previous profile would be restored and make the chip look calibrated: calibrate from scratch.
  std::filesystem::remove(profile, ec);
  block_termination_signals();
  bno055::Bno055 imu(*bus, config.imu, profile);
  std::printf(
      "calibrating the BNO055 on %s: keep the robot still for the gyroscope, then move it through a few\n"
      "orientations for the accelerometer%s. Ctrl-C stops.\n",
      config.imu.device.value.c_str(),
      config.imu.mode == "ndof" ? " and in a figure eight for the magnetometer" : "");
  const TimeNs end = monotonic_now_ns() + s_to_ns(timeout_s);
  std::string last;
  TimeNs due = monotonic_now_ns();
  while (monotonic_now_ns() < end) {
    const TimeNs now = monotonic_now_ns();
    if (now >= due) due = imu.step(now);
    const bno055::ImuSnapshot s = imu.latest();
    char line[160];
    std::snprintf(line, sizeof line, "%-12s system %u/3  gyroscope %u/3  accelerometer %u/3  magnetometer %s",
                  bno055::health_name(s.health), s.calib_sys, s.calib_gyr, s.calib_acc,
                  config.imu.mode == "ndof" ? (std::to_string(s.calib_mag) + "/3").c_str() : "unused");
    if (line != last) {
      std::printf("%s\n", line);
      std::fflush(stdout);
      last = line;
    }
    if (s.profile_saved) {
      if (std::filesystem::exists(profile)) {
        std::printf("fully calibrated: profile saved to %s\n", profile.c_str());
        return kExitOk;
      }
      std::fprintf(stderr,
                   "followd calibrate imu: fully calibrated but the profile could not be saved in %s\n",
                   state_dir.c_str());
      return kExitIoErr;
    }
    const TimeNs wait_ns = std::min<TimeNs>(std::max<TimeNs>(due - monotonic_now_ns(), 0), 50 * kNsPerMs);
    const int sig = wait_for_termination_signal(static_cast<int>(wait_ns / kNsPerMs));
    if (sig == SIGINT || sig == SIGTERM) {
      std::fprintf(stderr, "followd calibrate imu: stopped before the BNO055 was fully calibrated\n");
      return kExitFailure;
    }
  }
  std::fprintf(stderr, "followd calibrate imu: not fully calibrated after %.0f s\n", timeout_s);
  return kExitFailure;
}

}  // namespace

int cmd_calibrate(const Args& args) {
  if (args.rest.empty() || args.rest[0] != "imu") {
    std::fprintf(stderr, "followd calibrate: expected a target: imu\n");
    return kExitUsage;
  }
  return calibrate_imu(args);
}

}  // namespace followd::app
