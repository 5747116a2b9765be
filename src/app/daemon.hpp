// SPDX-License-Identifier: Apache-2.0
// The daemon: the robot's assembly (runtime/robot.hpp) run on threads and the wall clock. It picks the device
// factory (the simulated world when any device is `sim`), starts the parts in order (base → buses → control
// loop → cameras → ready), supervises them (sd_notify status and watchdog, status file, the control loop's
// log lines), reloads on SIGHUP and stops on SIGTERM/SIGINT with zero velocity written to the base.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "core/config.hpp"
#include "core/log.hpp"
#include "runtime/robot.hpp"
#include "runtime/sd_notify.hpp"
#include "sim/simulated_devices.hpp"
#include "sim/world.hpp"

namespace followd::app {

struct DaemonOptions {
  CommonOptions common;                // how to reload the config on SIGHUP
  std::string status_file;             // overrides the config's status_file when not empty
  std::string scenario = "patrol";     // the simulated world's scenario, when any device is simulated...
  std::optional<sim::Scenario> world;  // ...or this one, already loaded
  std::uint32_t seed = 1;
  std::string telemetry_path;  // overrides STATE_DIR/telemetry.jsonl when not empty
  std::string record_path;     // a flight recording of the whole run (MCAP); empty: none
  std::vector<runtime::RobotOptions::Channel> record_channels;
};

/// The sysexits code for an error met while building the robot.
int exit_code_for(const Error& e);

/// Whether any device of `config` is simulated (then the robot runs in a simulated world).
bool uses_simulated_world(const Config& config);
/// The devices a bring-up tool (doctor, view) runs against, in real time: the simulated world's (scenario
/// `scenario_name`) when the config marks any device sim, else the real ones. An error names the scenario.
[[nodiscard]] Result<std::unique_ptr<runtime::DeviceFactory>> tool_devices(const Config& config,
                                                                           const std::string& scenario_name);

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
  runtime::Robot& robot() { return *robot_; }
  runtime::ControlLoop& loop() { return robot_->loop(); }
  kobuki::KobukiDriver& kobuki() { return robot_->kobuki(); }
  /// The robot's true pose in the simulated world (from the simulated base, else the real base's odometry).
  kobuki::Pose2d truth() const;
  const sim::World* world() const { return world_ ? &world_->world() : nullptr; }
  TimeNs started_ns() const { return robot_ ? robot_->t0_ns() : 0; }
  /// The emulated V4L2 devices of `sim_cameras: rendered` ("/emulated/front", "/emulated/rear"), or null.
  sim::EmulatedV4l2* emulated_cameras() { return world_ ? world_->emulated_cameras() : nullptr; }
  /// Frames captured so far by each camera (front first), for supervision and tests.
  std::vector<std::uint64_t> camera_frames() const;
  /// The telemetry log, or null when disabled or not writable.
  const runtime::TelemetryLog* telemetry() const { return robot_ ? robot_->telemetry() : nullptr; }
  /// The simulated world's devices, or null with real ones.
  sim::SimulatedDevices* simulated() { return world_; }
  /// Overrides the next reload (SIGHUP) adds to the command line's (a fault plan's invalid config).
  void set_reload_overrides(std::vector<std::string> overrides) { reload_overrides_ = std::move(overrides); }
  /// Reloads refused because the new config was invalid (the running one stayed).
  std::uint64_t rejected_reloads() const { return rejected_reloads_; }

 private:
  void reload();
  void write_status(TimeNs now);
  void write_metrics(TimeNs now);
  std::string status_line() const;

  Config config_;
  DaemonOptions options_;
  Logger log_{"daemon"};
  runtime::Notifier notifier_;
  std::unique_ptr<runtime::DeviceFactory> devices_;
  sim::SimulatedDevices* world_ = nullptr;  // devices_, when the world is simulated
  std::unique_ptr<runtime::Robot> robot_;
  bool stopped_ = true;
  std::vector<std::string> reload_overrides_;
  std::uint64_t rejected_reloads_ = 0;
};

}  // namespace followd::app
