// SPDX-License-Identifier: Apache-2.0
// The simulated world's devices.
#include "sim/simulated_devices.hpp"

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
    : world_(scenario), seed_(seed), stepping_(stepping), clock_(std::move(clock)), real_(config) {}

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
  KobukiSimOptions o;
  o.seed = seed_;
  o.slip_fraction = kWheelSlipFraction;
  base_ = std::make_unique<KobukiSim>(o);
  if (stepping_ == Stepping::kLockstep) {
    // Bytes cross a socketpair at once, so no step waits on the kernel.
    int peer = -1;
    if (auto st = base_->open_lockstep(peer); !st) return st.error();
    return runtime::SerialPort{hal::make_fd_link(peer), "lockstep"};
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
  if (!bus_) {
    bus_ = std::make_unique<SimI2cBus>(clock_);
    bus_->set_logging(false);
  }
  if (chip == runtime::I2cChip::kBno055) {
    bus_->attach(address, std::make_shared<Bno055Model>(clock_, [this] {
                   const double w = base_ ? base_->truth().w_radps
                                          : (base_snapshot_ ? base_snapshot_->load().w_radps : 0.0);
                   return ImuMotion{truth().yaw_rad, w, 0.0};
                 }));
  } else {
    bus_->attach(
        address,
        std::make_shared<LidarLiteModel>(
            [this] { return forward_lidar_range_m(world_, world_time_s(clock_()), truth()); }, seed_));
  }
  return bus_.get();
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
  const std::uint32_t seed = seed_ + static_cast<std::uint32_t>(id);
  // The two cameras run unsynchronised: the rear one starts half a frame later.
  const TimeNs first_frame = t0_ns_ + (id == CameraId::kRear ? static_cast<TimeNs>(0.5e9 / cam.fps_hz) : 0);
  auto truth = [this] { return this->truth(); };
  if (config.sim_cameras == SimCameras::kSynthetic) {
    SyntheticCameraOptions o;
    o.seed = seed;
    o.first_frame_ns = first_frame;
    return std::unique_ptr<runtime::CameraUnit>(
        std::make_unique<SyntheticCamera>(id, cam, world_, truth, t0_ns_, loop, o, clock_));
  }
  auto scene = std::make_unique<CameraScene>(config, cam, intrinsics, world_, seed);
  if (stepping_ == Stepping::kLockstep) {
    return std::unique_ptr<runtime::CameraUnit>(std::make_unique<RenderedCamera>(
        id, config, intrinsics, std::move(scene), truth, t0_ns_, first_frame, loop, clock_));
  }
  // Real time: an emulated V4L2 device showing the rendered frames, so the real capture runs too.
  if (!emulated_) emulated_ = std::make_unique<EmulatedV4l2>();
  // The emulated device's frame source owns the scene.
  std::shared_ptr<CameraScene> shared = std::move(scene);
  EmulatedCameraOptions o;
  o.width = intrinsics.width;
  o.height = intrinsics.height;
  o.fps = cam.fps_hz;
  emulated_->add_device(emulated_path(id), o, [this, shared](TimeNs stamp, cv::Mat& gray) {
    shared->render(world_time_s(stamp), this->truth(), gray);
  });
  return std::unique_ptr<runtime::CameraUnit>(
      std::make_unique<runtime::CameraThread>(id, config, intrinsics, *emulated_, emulated_path(id), loop));
}

void SimulatedDevices::begin(TimeNs t0_ns, const Mailbox<kobuki::KobukiSnapshot>& base) {
  t0_ns_ = t0_ns;
  base_snapshot_ = &base;
}

void SimulatedDevices::service(TimeNs now_ns) {
  if (base_ && stepping_ == Stepping::kLockstep) base_->service(now_ns);
}

void SimulatedDevices::stop() {
  if (base_ && stepping_ == Stepping::kRealTime) base_->stop();
}

}  // namespace followd::sim
