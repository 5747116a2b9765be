// SPDX-License-Identifier: Apache-2.0
// Where a robot's devices come from: the one seam between the assembly and the hardware. The Linux factory
// opens the real devices the config names (the Kobuki's serial port, i2c-dev buses, V4L2 cameras); the
// simulated world (sim/) answers the same calls with its models and hands the real ones on to this factory.
#pragma once

#include <map>
#include <memory>
#include <string>

#include "core/config.hpp"
#include "core/result.hpp"
#include "core/seqlock.hpp"
#include "drivers/kobuki/driver.hpp"
#include "hal/i2c_bus.hpp"
#include "hal/serial_link.hpp"
#include "hal/video_device.hpp"
#include "perception/camera_model.hpp"
#include "runtime/camera_unit.hpp"
#include "runtime/control_loop.hpp"

namespace followd::runtime {

/// The Kobuki's serial link and the name it goes by in log lines (its device path).
struct SerialPort {
  std::unique_ptr<hal::SerialLink> link;
  std::string name;
};

enum class I2cChip : std::uint8_t { kBno055, kLidarLite };

/// A camera's V4L2 device and node, for the tools that talk to it directly (followd doctor, followd view).
struct VideoPort {
  hal::VideoDevice* video = nullptr;
  std::string path;
  std::string description;  // what stands behind it, for a person
};

/// A camera's intrinsics: its camera_info file, else the simulated lens (a real camera must have its file).
[[nodiscard]] Result<perception::Intrinsics> camera_intrinsics(CameraId id, const CameraConfig& cam);

/// Thread-bound: the assembly asks for each device once while it builds the robot.
class DeviceFactory {
 public:
  virtual ~DeviceFactory() = default;
  [[nodiscard]] virtual Result<SerialPort> kobuki(const KobukiConfig& config) = 0;
  /// The bus `device` names, with `chip` at `address` on it. The factory owns the bus; one bus serves every
  /// chip that names it.
  [[nodiscard]] virtual Result<hal::I2cBus*> i2c(const DeviceChoice& device, I2cChip chip,
                                                 std::uint8_t address) = 0;
  /// The camera `id`, delivering into `loop`.
  [[nodiscard]] virtual Result<std::unique_ptr<CameraUnit>> camera(CameraId id, const Config& config,
                                                                   const perception::Intrinsics& intrinsics,
                                                                   ControlLoop& loop) = 0;
  /// The camera `id` as a V4L2 device, streaming nothing until a caller opens it (real time only). A
  /// simulated camera is the rendered world behind an emulated V4L2 device, whatever `sim_cameras` says.
  [[nodiscard]] virtual Result<VideoPort> video(CameraId id, const Config& config,
                                                const perception::Intrinsics& intrinsics) = 0;
  /// The robot's clock starts at `t0_ns` with the base up; `base` is its driver's snapshot.
  virtual void begin(TimeNs /*t0_ns*/, const Mailbox<kobuki::KobukiSnapshot>& /*base*/) {}
  /// Lockstep: moves what the factory simulates on to `now_ns`.
  virtual void service(TimeNs /*now_ns*/) {}
  /// After the robot has stopped: stops what the factory runs itself.
  virtual void stop() {}
};

/// The real devices, as the config names them.
class LinuxDevices final : public DeviceFactory {
 public:
  explicit LinuxDevices(const Config& config);
  Result<SerialPort> kobuki(const KobukiConfig& config) override;
  Result<hal::I2cBus*> i2c(const DeviceChoice& device, I2cChip chip, std::uint8_t address) override;
  Result<std::unique_ptr<CameraUnit>> camera(CameraId id, const Config& config,
                                             const perception::Intrinsics& intrinsics,
                                             ControlLoop& loop) override;
  Result<VideoPort> video(CameraId id, const Config& config,
                          const perception::Intrinsics& intrinsics) override;

 private:
  TimeNs i2c_timeout_ns_;
  std::map<std::string, std::unique_ptr<hal::I2cBus>> buses_;
};

}  // namespace followd::runtime
