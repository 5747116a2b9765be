// SPDX-License-Identifier: Apache-2.0
// Faults on a schedule: a plan of device faults by time or period (a YAML file given to `followd sim
// --faults`, or a scenario's `faults:` key), expanded into the list of fault events of a run. Each kind acts
// on the simulated device behind the real seam (the Kobuki simulator's bytes, the I2C bus, the cameras'
// frames) or on the daemon (a reload), never on the code under test.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/observation.hpp"
#include "core/result.hpp"

namespace YAML {
class Node;
}

namespace followd::sim {

enum class FaultKind : std::uint8_t {
  kKobukiUnplug,      // the USB cable pulled, plugged back at the end
  kKobukiSilence,     // the base stops streaming, the port stays open
  kKobukiCorrupt,     // bytes on the way to the host get a bit flipped (probability per byte)
  kBumper,            // the centre bumper pressed
  kBatteryLow,        // the battery below kobuki.battery_low_v
  kBatteryDangerous,  // the battery below kobuki.battery_dangerous_v
  kI2cNak,            // a NAK storm on a chip (probability per transaction)
  kI2cTimeout,        // a chip's transactions hang until the adapter's timeout
  kI2cFlips,          // bits of the bytes read from a chip flipped (probability per byte)
  kI2cGone,           // a chip gone from the bus
  kLidarStuck,        // the LIDAR-Lite's busy flag stuck
  kCameraUnplug,      // a camera unplugged (ENODEV), plugged back at the end
  kCameraStall,       // a camera streams no frames, its node stays
  kCameraCorrupt,     // a camera's frames arrive corrupt
  kSighup,            // a reload with a valid config
  kSighupInvalid,     // a reload with an invalid config (rejected; the running one stays)
  kOcclusion,         // the person hidden from every camera (the lidar still sees them)
};
inline constexpr int kFaultKinds = 17;
const char* fault_kind_name(FaultKind k);
/// Whether the kind acts on a chip (`device: imu|lidar`) or a camera (`camera: front|rear`).
bool fault_needs_chip(FaultKind k);
bool fault_needs_camera(FaultKind k);

enum class Chip : std::uint8_t { kImu, kLidar };

struct FaultEvent {
  FaultKind kind = FaultKind::kBumper;
  double start_s = 0;     // world time
  double duration_s = 0;  // 0: an instant (a reload)
  Chip chip = Chip::kImu;
  CameraId camera = CameraId::kFront;
  double probability = 1.0;  // kKobukiCorrupt, kI2cNak, kI2cFlips
  double end_s() const { return start_s + duration_s; }
  /// "bumper", "i2c_nak imu", "camera_stall front".
  std::string label() const;
};

/// Expands a plan's YAML (`version: 1`, a list `faults:` of entries with `at_s` or `every_s`, and an optional
/// `cycle:` that runs its list of faults one per `every_s`) into events sorted by start, up to `until_s`.
/// Errors name FILE:LINE:COLUMN and the key; unknown kinds and keys, non-finite and out-of-range numbers and
/// overlapping faults of one device are errors.
/// `in_scenario`: the plan is a scenario's `faults:` (a mapping without version, or just the list).
[[nodiscard]] Result<std::vector<FaultEvent>> parse_fault_plan(const YAML::Node& root,
                                                               const std::string& file, double until_s,
                                                               bool in_scenario = false);
[[nodiscard]] Result<std::vector<FaultEvent>> load_fault_plan(const std::string& path, double until_s);

}  // namespace followd::sim
