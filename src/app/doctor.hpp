// SPDX-License-Identifier: Apache-2.0
// `followd doctor`: probes every device the config names without driving the base, one check per line with
// ok / warn / fail and a hint for what to do. The checks use the daemon's own drivers through the device
// factory, so they run the same against a robot's devices and against the simulated world.
#pragma once

#include <string>
#include <vector>

#include "core/config.hpp"
#include "runtime/devices.hpp"

namespace followd::app {

enum class CheckStatus : std::uint8_t { kOk, kWarn, kFail };
const char* check_status_name(CheckStatus s);
/// A V4L2 fourcc as v4l2-ctl prints it ("MJPG", "Y16-BE"; a byte that is not printable as \xNN).
std::string fourcc_name(std::uint32_t fourcc);

struct Check {
  std::string name;  // "kobuki.battery", "cameras.front.modes"
  CheckStatus status = CheckStatus::kOk;
  std::string message;
  std::string hint;  // what to do; empty when there is nothing to do
};

struct DoctorOptions {
  double sample_s = 1.0;     // how long each device is listened to
  double handshake_s = 3.0;  // how long the Kobuki and the IMU get to come up
  std::string group_file = "/etc/group";
};

struct DoctorReport {
  std::vector<Check> checks;
  int count(CheckStatus s) const;
  bool ok() const { return count(CheckStatus::kFail) == 0; }
  /// The check named `name`, or null.
  const Check* find(const std::string& name) const;
  /// One line per check (and an indented hint line), then a summary line.
  std::string text() const;
  std::string json() const;
};

/// Runs every check. `config_files`: the files the config came from (empty: the built-in defaults).
/// Stops what it started in `devices` before it returns.
DoctorReport run_doctor(const Config& config, const std::vector<std::string>& config_files,
                        runtime::DeviceFactory& devices, const DoctorOptions& options);

}  // namespace followd::app
