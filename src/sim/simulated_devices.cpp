// SPDX-License-Identifier: Apache-2.0
// The simulated world's devices.
#include "sim/simulated_devices.hpp"

#include <unistd.h>

#include <atomic>
#include <filesystem>

#include "hal/serial_link.hpp"
#include "runtime/camera_thread.hpp"
#include "sim/rendered_camera.hpp"
#include "sim/synthetic_camera.hpp"

namespace followd::sim {
namespace {
constexpr double kWheelSlipFraction = 0.01;  // std-dev of the simulated base's per-sample wheel slip
}  // namespace

SimulatedDevices::SimulatedDevices(const Config& config, const Scenario& scenario, std::uint32_t seed,
                                   Stepping stepping, std::function<TimeNs()> clock)
    : world_(scenario), seed_(seed), stepping_(stepping), clock_(std::move(clock)), real_(config) {
  base_options_.seed = seed_;
  base_options_.slip_fraction = kWheelSlipFraction;
  // The base meets the world's bodies and walls: it stops against them and its bumpers press.
  base_options_.clearance = [this](const kobuki::Pose2d& pose, TimeNs now_ns, double& direction_rad) {
    const World::Clearance c = world_.clearance(pose, world_time_s(now_ns));
    direction_rad = c.direction_rad;
    return c.gap_m;
  };
  kobuki_config_ = config.kobuki;
  chip_address_ = {static_cast<std::uint8_t>(config.imu.address),
                   static_cast<std::uint8_t>(config.lidar.address)};
  for (const CameraId id : kCameraIds) camera_fps_[static_cast<std::size_t>(id)] = config.camera(id).fps_hz;
}

bool SimulatedDevices::set_fault(const FaultEvent& e, bool on) {
  const auto cam = static_cast<std::size_t>(e.camera);
  switch (e.kind) {
    case FaultKind::kKobukiUnplug:
      if (!base_) return false;
      if (on) {
        base_->unplug();
      } else if (auto st = base_->replug(); !st) {
        return false;
      }
      return true;
    case FaultKind::kKobukiSilence:
      if (!base_) return false;
      base_->set_silent(on);
      return true;
    case FaultKind::kKobukiCorrupt:
      if (!base_) return false;
      base_->set_byte_faults(on ? e.probability : 0.0, 0.0);
      return true;
    case FaultKind::kBumper:
      if (!base_) return false;
      base_->set_bumper(on ? 0x02 : 0x00);
      return true;
    case FaultKind::kBatteryLow:
    case FaultKind::kBatteryDangerous:
      if (!base_) return false;
      base_->set_battery_v(!on ? base_options_.battery_v
                               : (e.kind == FaultKind::kBatteryLow ? kobuki_config_.battery_low_v
                                                                   : kobuki_config_.battery_dangerous_v) -
                                     0.3);
      return true;
    case FaultKind::kI2cNak:
    case FaultKind::kI2cTimeout:
    case FaultKind::kI2cFlips:
    case FaultKind::kI2cGone: {
      I2cFaults f;
      if (on) {
        f.nak_probability = e.kind == FaultKind::kI2cNak ? e.probability : 0.0;
        f.flip_probability = e.kind == FaultKind::kI2cFlips ? e.probability : 0.0;
        f.timeout = e.kind == FaultKind::kI2cTimeout;
        f.gone = e.kind == FaultKind::kI2cGone;
      }
      i2c_bus().set_faults(chip_address_[e.chip == Chip::kImu ? 0 : 1], f);
      return true;
    }
    case FaultKind::kLidarStuck:
      set_lidar_stuck_busy(on);
      return true;
    case FaultKind::kCameraUnplug:
    case FaultKind::kCameraStall:
    case FaultKind::kCameraCorrupt: {
      const CameraFault f = !on                                  ? CameraFault::kNone
                            : e.kind == FaultKind::kCameraUnplug ? CameraFault::kUnplugged
                            : e.kind == FaultKind::kCameraStall  ? CameraFault::kStalled
                                                                 : CameraFault::kCorrupt;
      if (rendered_[cam]) {
        rendered_[cam]->set_fault(f);
      } else if (synthetic_[cam]) {
        synthetic_[cam]->set_fault(f);
      } else if (emulated_) {
        const std::string path = emulated_path(e.camera);
        if (e.kind == FaultKind::kCameraUnplug) {
          on ? emulated_->unplug(path) : emulated_->replug(path);
        } else if (e.kind == FaultKind::kCameraStall) {
          emulated_->stall(path, on);
        } else {
          emulated_->corrupt(path, on ? static_cast<int>(e.duration_s * camera_fps_[cam] + 1) : 0);
        }
      } else {
        return false;
      }
      return true;
    }
    case FaultKind::kSighup:
    case FaultKind::kSighupInvalid:
    case FaultKind::kOcclusion:
      return false;
  }
  return false;
}

SimI2cBus& SimulatedDevices::i2c_bus() {
  if (!bus_) {
    bus_ = std::make_unique<SimI2cBus>(clock_);
    bus_->set_logging(false);
  }
  return *bus_;
}

void SimulatedDevices::set_lidar_stuck_busy(bool stuck) {
  lidar_stuck_ = stuck;
  if (lidar_) lidar_->set_stuck_busy(stuck);
}

void SimulatedDevices::set_camera_formats(CameraId id, std::vector<std::uint32_t> fourccs) {
  camera_formats_[static_cast<std::size_t>(id)] = std::move(fourccs);
}

SimulatedDevices::~SimulatedDevices() {
  stop();
}

std::string SimulatedDevices::emulated_path(CameraId id) {
  return std::string("/emulated/") + camera_key_name(id);
}

kobuki::Pose2d SimulatedDevices::truth() const {
  if (base_) return base_->truth().pose;
  return base_snapshot_ ? base_snapshot_->load().pose : kobuki::Pose2d{};
}

Result<runtime::SerialPort> SimulatedDevices::kobuki(const KobukiConfig& config) {
  if (!config.device.is_sim()) return real_.kobuki(config);
  if (stepping_ == Stepping::kRealTime && base_options_.link.empty()) {
    // A name that stays when the cable is pulled and plugged back (udev's /dev/kobuki on the robot): the
    // pseudo-terminal behind it changes, and another process may get the old one.
    static std::atomic<unsigned> counter{0};
    base_options_.link = (std::filesystem::temp_directory_path() /
                          ("followd-kobuki-" + std::to_string(::getpid()) + "-" + std::to_string(counter++)))
                             .string();
  }
  base_ = std::make_unique<KobukiSim>(base_options_);
  if (stepping_ == Stepping::kLockstep) {
    // Bytes cross a socketpair at once, so no step waits on the kernel.
    int peer = -1;
    if (auto st = base_->open_lockstep(peer); !st) return st.error();
    return runtime::SerialPort{hal::make_fd_link(peer, [this] { return base_->take_peer(); }), "lockstep"};
  }
  if (auto st = base_->open(); !st) {
    return make_error(st.error().code, "simulated Kobuki: " + st.error().message);
  }
  base_->start();
  return runtime::SerialPort{hal::make_libserial_link(), base_->path()};
}

Result<hal::I2cBus*> SimulatedDevices::i2c(const DeviceChoice& device, runtime::I2cChip chip,
                                           std::uint8_t address) {
  if (!device.is_sim()) return real_.i2c(device, chip, address);
  SimI2cBus& bus = i2c_bus();
  if (chip == runtime::I2cChip::kBno055) {
    bus.attach(address, std::make_shared<Bno055Model>(clock_, [this] {
                 const double w =
                     base_ ? base_->truth().w_radps : (base_snapshot_ ? base_snapshot_->load().w_radps : 0.0);
                 return ImuMotion{truth().yaw_rad, w, 0.0};
               }));
  } else {
    lidar_ = std::make_shared<LidarLiteModel>(
        [this] { return forward_lidar_range_m(world_, world_time_s(clock_()), truth()); }, seed_);
    lidar_->set_stuck_busy(lidar_stuck_);
    bus.attach(address, lidar_);
  }
  return &bus;
}

Result<std::unique_ptr<runtime::CameraUnit>> SimulatedDevices::camera(
    CameraId id, const Config& config, const perception::Intrinsics& intrinsics, runtime::ControlLoop& loop) {
  const CameraConfig& cam = config.camera(id);
  if (!cam.device.is_sim()) {
    if (stepping_ == Stepping::kLockstep) {
      return make_error(Errc::kConfig, std::string("cameras.") + camera_key_name(id) +
                                           ".device: the lockstep simulation runs simulated cameras only");
    }
    return real_.camera(id, config, intrinsics, loop);
  }
  if (t0_ns_.load() == kNotBegun) {
    return make_error(Errc::kInvalidArgument,
                      std::string("cameras.") + camera_key_name(id) +
                          ": a simulated camera is asked for before the world begins");
  }
  const std::uint32_t seed = seed_ + static_cast<std::uint32_t>(id);
  // The two cameras run unsynchronised: the rear one starts half a frame later.
  const TimeNs first_frame =
      t0_ns_.load() + (id == CameraId::kRear ? static_cast<TimeNs>(0.5e9 / cam.fps_hz) : 0);
  auto truth = [this] { return this->truth(); };
  if (config.sim_cameras == SimCameras::kSynthetic) {
    SyntheticCameraOptions o;
    o.seed = seed;
    o.first_frame_ns = first_frame;
    o.detector = config.detector;
    o.marker_id = static_cast<std::int32_t>(config.aruco.marker_id);
    o.beacon = config.beacon;
    auto unit = std::make_unique<SyntheticCamera>(id, cam, world_, truth, t0_ns_.load(), loop, o, clock_);
    synthetic_[static_cast<std::size_t>(id)] = unit.get();
    return std::unique_ptr<runtime::CameraUnit>(std::move(unit));
  }
  if (stepping_ == Stepping::kLockstep) {
    auto scene = std::make_unique<CameraScene>(config, cam, intrinsics, world_, seed);
    auto unit = std::make_unique<RenderedCamera>(id, config, intrinsics, std::move(scene), truth,
                                                 t0_ns_.load(), first_frame, loop, clock_);
    rendered_[static_cast<std::size_t>(id)] = unit.get();
    return std::unique_ptr<runtime::CameraUnit>(std::move(unit));
  }
  // Real time: an emulated V4L2 device showing the rendered frames, so the real capture runs too.
  const runtime::VideoPort port = add_emulated(id, config, intrinsics);
  return std::unique_ptr<runtime::CameraUnit>(
      std::make_unique<runtime::CameraThread>(id, config, intrinsics, *port.video, port.path, loop));
}

runtime::VideoPort SimulatedDevices::add_emulated(CameraId id, const Config& config,
                                                  const perception::Intrinsics& intrinsics) {
  const CameraConfig& cam = config.camera(id);
  if (!emulated_) emulated_ = std::make_unique<EmulatedV4l2>();
  // The emulated device's frame source owns the scene.
  std::shared_ptr<CameraScene> scene =
      std::make_shared<CameraScene>(config, cam, intrinsics, world_, seed_ + static_cast<std::uint32_t>(id));
  EmulatedCameraOptions o;
  o.width = intrinsics.width;
  o.height = intrinsics.height;
  o.fps = cam.fps_hz;
  o.formats = camera_formats_[static_cast<std::size_t>(id)];
  o.jpeg_restart_mcus = static_cast<int>(cam.sim_restart_mcus);
  emulated_->add_device(emulated_path(id), o, [this, scene](TimeNs stamp, cv::Mat& gray) {
    scene->render(world_time_s(stamp), this->truth(), gray);
  });
  return {emulated_.get(), emulated_path(id),
          std::string("simulated: the rendered world through the emulated V4L2 device ") + emulated_path(id)};
}

Result<runtime::VideoPort> SimulatedDevices::video(CameraId id, const Config& config,
                                                   const perception::Intrinsics& intrinsics) {
  const CameraConfig& cam = config.camera(id);
  if (!cam.device.is_sim()) return real_.video(id, config, intrinsics);
  if (stepping_ == Stepping::kLockstep) {
    return make_error(Errc::kConfig, "a camera's V4L2 device is served in real time only");
  }
  return add_emulated(id, config, intrinsics);
}

void SimulatedDevices::begin(TimeNs t0_ns, const Mailbox<kobuki::KobukiSnapshot>& base) {
  t0_ns_.store(t0_ns);
  base_snapshot_ = &base;
}

void SimulatedDevices::service(TimeNs now_ns) {
  if (base_ && stepping_ == Stepping::kLockstep) base_->service(now_ns);
}

void SimulatedDevices::stop() {
  if (base_ && stepping_ == Stepping::kRealTime) base_->stop();
}

}  // namespace followd::sim
