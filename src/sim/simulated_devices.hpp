// SPDX-License-Identifier: Apache-2.0
// The simulated world as the robot's device factory: the scenario's person walking, and each device the
// config marks `sim` answering with its model behind the real seam: the Kobuki simulator speaking the byte
// protocol (on a pseudo-terminal in real time, a socketpair in lockstep), the BNO055 and LIDAR-Lite register
// models on a simulated I2C bus, and cameras that are synthetic (detections from ground truth) or rendered
// (frames through an emulated V4L2 device in real time, straight into the frame processing in lockstep). A
// device the config names by path is opened by the Linux factory, so a real base can drive through a
// simulated world. Every seed and wiring constant of the simulated robot is here, once.
#pragma once

#include <array>
#include <atomic>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "runtime/devices.hpp"
#include "sim/camera_scene.hpp"
#include "sim/emulated_v4l2.hpp"
#include "sim/fault_plan.hpp"
#include "sim/i2c_sim.hpp"
#include "sim/kobuki_sim.hpp"
#include "sim/world.hpp"

namespace followd::sim {

class RenderedCamera;
class SyntheticCamera;

enum class Stepping : std::uint8_t { kRealTime, kLockstep };

class SimulatedDevices final : public runtime::DeviceFactory {
 public:
  /// `clock`: the robot's clock (CLOCK_MONOTONIC in real time, simulated time in lockstep).
  SimulatedDevices(const Config& config, const Scenario& scenario, std::uint32_t seed, Stepping stepping,
                   std::function<TimeNs()> clock);
  ~SimulatedDevices() override;

  Result<runtime::SerialPort> kobuki(const KobukiConfig& config) override;
  Result<hal::I2cBus*> i2c(const DeviceChoice& device, runtime::I2cChip chip, std::uint8_t address) override;
  Result<std::unique_ptr<runtime::CameraUnit>> camera(CameraId id, const Config& config,
                                                      const perception::Intrinsics& intrinsics,
                                                      runtime::ControlLoop& loop) override;
  Result<runtime::VideoPort> video(CameraId id, const Config& config,
                                   const perception::Intrinsics& intrinsics) override;
  void begin(TimeNs t0_ns, const Mailbox<kobuki::KobukiSnapshot>& base) override;
  void service(TimeNs now_ns) override;
  void stop() override;

  const World& world() const { return world_; }
  /// A fleet's robot: the others are bodies in this robot's world (World::join_fleet). Before begin().
  void join_fleet(const FleetBodies* bodies, std::size_t self) { world_.join_fleet(bodies, self); }
  /// The robot's true pose in the world: the simulated base's, else the real base's odometry.
  kobuki::Pose2d truth() const;
  /// World time at `now_ns` on the robot's clock. Before begin() the world has not started: the people stand
  /// where the scenario starts them (the base is opened, and its sensors read, before the robot's t0).
  double world_time_s(TimeNs now_ns) const {
    const TimeNs t0 = t0_ns_.load(std::memory_order_relaxed);
    return t0 == kNotBegun ? 0.0 : ns_to_s(now_ns - t0);
  }
  /// The simulated base (null with a real one), for tests and fault injection.
  KobukiSim* base() { return base_.get(); }
  /// The emulated V4L2 devices of rendered cameras in real time ("/emulated/front", "/emulated/rear"), or
  /// null.
  EmulatedV4l2* emulated_cameras() { return emulated_.get(); }
  static std::string emulated_path(CameraId id);

  // Faults a device has from the start (for the tools' tests); set before the device is asked for.
  /// The simulated base's options (its versions, battery) as kobuki() will build it.
  KobukiSimOptions& base_options() { return base_options_; }
  /// The simulated I2C bus the chips sit on (faults per address).
  SimI2cBus& i2c_bus();
  /// The LIDAR-Lite's busy flag stays set from now on (or from its creation).
  void set_lidar_stuck_busy(bool stuck);
  /// The pixel formats a rendered camera's emulated V4L2 device offers (empty: MJPEG, YUYV, GREY).
  void set_camera_formats(CameraId id, std::vector<std::uint32_t> fourccs);
  /// Starts (`on`) or ends a device fault of a fault plan on the device that suffers it: the base's bytes,
  /// the I2C bus, a camera's frames. Reloads and occlusions are not device faults (false: nothing done).
  /// Thread-safe against the devices' own threads; call from one thread.
  bool set_fault(const FaultEvent& e, bool on);

 private:
  World world_;
  std::uint32_t seed_;
  Stepping stepping_;
  std::function<TimeNs()> clock_;
  runtime::LinuxDevices real_;
  runtime::VideoPort add_emulated(CameraId id, const Config& config,
                                  const perception::Intrinsics& intrinsics);
  KobukiSimOptions base_options_;
  std::unique_ptr<KobukiSim> base_;
  std::unique_ptr<SimI2cBus> bus_;
  std::shared_ptr<LidarLiteModel> lidar_;
  bool lidar_stuck_ = false;
  std::array<std::vector<std::uint32_t>, 2> camera_formats_;
  KobukiConfig kobuki_config_;
  std::array<std::uint8_t, 2> chip_address_{};  // imu, lidar
  std::array<double, 2> camera_fps_{};
  // The cameras this factory made, for their faults (the robot owns them and outlives the faults).
  std::array<RenderedCamera*, 2> rendered_{};
  std::array<SyntheticCamera*, 2> synthetic_{};
  std::unique_ptr<EmulatedV4l2> emulated_;
  const Mailbox<kobuki::KobukiSnapshot>* base_snapshot_ = nullptr;
  static constexpr TimeNs kNotBegun = std::numeric_limits<TimeNs>::min();
  std::atomic<TimeNs> t0_ns_{kNotBegun};  // read by the simulated base's thread
};

}  // namespace followd::sim
