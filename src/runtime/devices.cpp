// SPDX-License-Identifier: Apache-2.0
// The real devices.
#include "runtime/devices.hpp"

#include "hal/video_device.hpp"
#include "runtime/camera_thread.hpp"

namespace followd::runtime {

Result<perception::Intrinsics> camera_intrinsics(CameraId id, const CameraConfig& cam) {
  const std::string key = std::string("cameras.") + camera_key_name(id) + ".camera_info";
  if (!cam.camera_info.empty()) {
    auto loaded = perception::load_camera_info(cam.camera_info);
    if (!loaded) return make_error(Errc::kConfig, key + ": " + loaded.error().message);
    return *loaded;
  }
  if (cam.device.is_path()) {
    return make_error(Errc::kConfig,
                      key + ": a real camera needs its intrinsics (followd calibrate fisheye)");
  }
  return perception::simulated_fisheye();
}

LinuxDevices::LinuxDevices(const Config& config) : i2c_timeout_ns_(s_to_ns(config.lidar.timeout_s)) {}

Result<SerialPort> LinuxDevices::kobuki(const KobukiConfig& config) {
  if (!config.device.is_path()) {
    return make_error(Errc::kConfig, "kobuki.device: '" + config.device.value + "' is not a device path");
  }
  return SerialPort{hal::make_libserial_link(), config.device.value};
}

Result<hal::I2cBus*> LinuxDevices::i2c(const DeviceChoice& device, I2cChip /*chip*/,
                                       std::uint8_t /*address*/) {
  if (auto it = buses_.find(device.value); it != buses_.end()) return it->second.get();
  auto bus = hal::open_linux_i2c(device.value, i2c_timeout_ns_);
  if (!bus) return bus.error();
  hal::I2cBus* raw = bus->get();
  buses_.emplace(device.value, std::move(*bus));
  return raw;
}

Result<std::unique_ptr<CameraUnit>> LinuxDevices::camera(CameraId id, const Config& config,
                                                         const perception::Intrinsics& intrinsics,
                                                         ControlLoop& loop) {
  const CameraConfig& cam = config.camera(id);
  if (!cam.device.is_path()) {
    return make_error(Errc::kConfig, std::string("cameras.") + camera_key_name(id) + ".device: '" +
                                         cam.device.value + "' is not a device path");
  }
  return std::unique_ptr<CameraUnit>(
      std::make_unique<CameraThread>(id, config, intrinsics, hal::linux_video(), cam.device.value, loop));
}

Result<VideoPort> LinuxDevices::video(CameraId id, const Config& config,
                                      const perception::Intrinsics& /*intrinsics*/) {
  const CameraConfig& cam = config.camera(id);
  if (!cam.device.is_path()) {
    return make_error(Errc::kConfig, std::string("cameras.") + camera_key_name(id) + ".device: '" +
                                         cam.device.value + "' is not a device path");
  }
  return VideoPort{&hal::linux_video(), cam.device.value, cam.device.value};
}

}  // namespace followd::runtime
