// SPDX-License-Identifier: Apache-2.0
// The App that owns everything: it builds each device from the config (real or simulated), starts the threads
// in order (devices → control loop → cameras → ready), supervises them (sd_notify status and watchdog, status
// file, telemetry), reloads on SIGHUP and stops on SIGTERM/SIGINT with zero velocity written to the base.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "core/config.hpp"
#include "core/log.hpp"
#include "drivers/kobuki/driver.hpp"
#include "runtime/camera_thread.hpp"
#include "runtime/control_loop.hpp"
#include "runtime/i2c_thread.hpp"
#include "runtime/sd_notify.hpp"
#include "sim/camera_scene.hpp"
#include "sim/emulated_v4l2.hpp"
#include "sim/i2c_sim.hpp"
#include "sim/ir_renderer.hpp"
#include "sim/kobuki_sim.hpp"
#include "sim/scenario.hpp"
#include "sim/synthetic_camera.hpp"

namespace followd::app {

struct DaemonOptions {
  CommonOptions common;                // how to reload the config on SIGHUP
  std::string status_file;             // overrides the config's status_file when not empty
  std::string scenario = "patrol";     // the simulated world's scenario, when any device is simulated...
  std::optional<sim::Scenario> world;  // ...or this one, already loaded
  std::uint32_t seed = 1;
  std::string telemetry_path;  // overrides STATE_DIR/telemetry.jsonl when not empty
};

/// Thread-bound: create, start, wait and stop it on one thread, with the termination signals blocked.
class Daemon {
 public:
  Daemon(Config config, DaemonOptions options);
  ~Daemon();

  /// Builds and starts everything; returns a sysexits code, 0 when running.
  int start();
  /// Runs until a termination signal or `duration_s` (< 0: forever); `each_sample` runs every 50 ms.
  /// Returns the signal that stopped it, or 0.
  int wait(double duration_s, const std::function<void(double t_s)>& each_sample = {});
  /// Stops the cameras and the loop, then the driver, which writes zero velocity before it closes the port.
  void stop();

  const Config& config() const { return config_; }
  runtime::ControlLoop& loop() { return *loop_; }
  kobuki::KobukiDriver& kobuki() { return *driver_; }
  /// The robot's true pose in the simulated world (from the simulated base, else the real base's odometry).
  kobuki::Pose2d truth() const;
  const sim::Trajectory* world() const { return world_.get(); }
  TimeNs started_ns() const { return t0_ns_; }
  /// The emulated V4L2 devices of `sim_cameras: rendered` ("/emulated/front", "/emulated/rear"), or null.
  sim::EmulatedV4l2* emulated_cameras() { return emulated_.get(); }
  /// Frames captured so far by each camera thread (front first), for supervision and tests.
  std::vector<std::uint64_t> camera_frames() const;
  /// The telemetry log, or null when disabled or not writable.
  const runtime::TelemetryLog* telemetry() const { return telemetry_.get(); }

 private:
  void reload();
  void write_status(TimeNs now);
  bool heartbeats_fresh();
  std::string status_line() const;

  Config config_;
  DaemonOptions options_;
  Logger log_{"daemon"};
  runtime::Notifier notifier_;
  std::unique_ptr<sim::KobukiSim> base_sim_;
  std::unique_ptr<kobuki::KobukiDriver> driver_;
  std::unique_ptr<runtime::TelemetryLog> telemetry_;
  std::unique_ptr<runtime::ControlLoop> loop_;
  std::unique_ptr<sim::Trajectory> world_;
  std::vector<std::unique_ptr<sim::SyntheticCamera>> cameras_;
  // The I2C sensors: one bus (real or simulated) per device name, each run by its own thread.
  struct Bus {
    std::unique_ptr<hal::I2cBus> real;
    std::unique_ptr<sim::SimI2cBus> sim;
    std::unique_ptr<runtime::I2cBusThread> thread;
    hal::I2cBus& bus() { return real ? *real : static_cast<hal::I2cBus&>(*sim); }
  };
  std::map<std::string, Bus> buses_;
  std::unique_ptr<bno055::Bno055> imu_;
  std::unique_ptr<lidarlite::LidarLite> lidar_;
  int start_i2c();
  int start_cameras();
  std::unique_ptr<sim::EmulatedV4l2> emulated_;
  std::vector<std::unique_ptr<runtime::CameraThread>> camera_threads_;
  Bus* bus_for(const DeviceChoice& device, int& rc);
  TimeNs t0_ns_ = 0;
  bool stopped_ = true;
  // Heartbeats seen at the previous watchdog check.
  std::uint64_t last_ticks_ = 0, last_kobuki_wakeups_ = 0;
  std::vector<std::uint64_t> last_frames_;
};

}  // namespace followd::app
