// SPDX-License-Identifier: Apache-2.0
// The App that owns everything: the one assembly of the robot from its config. It takes each device from a
// DeviceFactory (real or simulated), builds the Kobuki driver, the I2C chip drivers and their bus schedules,
// the control loop with its queue and mailboxes, the cameras and the telemetry, publishes the tunables on a
// reload and reports the robot's status. The daemon runs it on threads and the wall clock; the lockstep
// simulation steps the very same objects on simulated time.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/log.hpp"
#include "drivers/bno055/bno055.hpp"
#include "drivers/kobuki/driver.hpp"
#include "drivers/lidarlite/lidarlite.hpp"
#include "runtime/camera_unit.hpp"
#include "runtime/control_loop.hpp"
#include "runtime/devices.hpp"
#include "runtime/i2c_thread.hpp"
#include "runtime/recorder.hpp"
#include "runtime/telemetry.hpp"

namespace followd::runtime {

struct RobotOptions {
  std::function<TimeNs()> clock;  // the robot's time; empty: CLOCK_MONOTONIC
  std::string telemetry_path;     // empty: STATE_DIR/telemetry.jsonl (written when telemetry.enabled)
  // A flight recording of the whole run to this file (MCAP); empty: none.
  std::string record_path;
  bool record_wait = false;  // the recorder waits for room rather than drop (lockstep)
  struct Channel {
    std::string topic, schema_name, schema;
  };
  std::vector<Channel> record_channels;  // more channels of the caller's (Robot::recorder()->publish)
};

/// What a reload did: the revision now running and the changed keys that wait for a restart.
struct ReloadOutcome {
  std::uint64_t revision = 0;
  std::vector<std::string> restart_keys;
};

/// Thread-bound: build, run, reload and stop it from one thread.
class Robot {
 public:
  Robot(Config config, DeviceFactory& devices, RobotOptions options = {});
  ~Robot();
  Robot(const Robot&) = delete;
  Robot& operator=(const Robot&) = delete;

  /// Opens the base's link and builds its driver (not yet running); an error names the device.
  [[nodiscard]] Status open_base();
  bool base_up() const { return driver_->latest().link == kobuki::LinkState::kUp; }
  /// Builds everything else with the robot's clock starting at `t0_ns` (the base up, or given up on).
  [[nodiscard]] Status build(TimeNs t0_ns);

  // Real time: each part on its own thread.
  /// The base's driver thread (before build(), so that the handshake runs while the caller waits).
  void start_base() { driver_->start(); }
  /// The I2C buses, the control loop, the telemetry writer and the cameras, in that order.
  void start();
  /// Cameras, loop, telemetry, buses, then the driver, which writes zero velocity before it closes the port.
  void stop();

  // Lockstep: the same objects stepped by the caller on simulated time.
  /// Before build(): one round of the base's link (the handshake).
  void service_base(TimeNs now_ns);
  /// After build(): the control loop's first tick is one period after `now_ns`.
  void begin_stepping(TimeNs now_ns);
  /// Everything due at `now_ns`: devices, buses, cameras, the control tick, the telemetry.
  void step(TimeNs now_ns);
  /// Zero velocity on the wire and the telemetry written out.
  void finish(TimeNs now_ns);

  /// Applies a reloaded config's tunable keys (published to the loop and the cameras) and names the others
  /// that changed; the running config keeps those until a restart.
  ReloadOutcome reload(const Config& fresh);
  std::uint64_t revision() const { return revision_; }
  const std::vector<std::string>& restart_pending() const { return restart_pending_; }

  /// The status file's JSON object.
  std::string status_json(TimeNs now_ns) const;
  /// The status as Prometheus series (text exposition format), for node_exporter's textfile collector.
  std::string metrics_text(TimeNs now_ns) const;
  /// Whether every thread made progress since the last call (the watchdog's test).
  bool heartbeats_fresh();

  const Config& config() const { return config_; }
  TimeNs t0_ns() const { return t0_ns_; }
  ControlLoop& loop() { return *loop_; }
  kobuki::KobukiDriver& kobuki() { return *driver_; }
  /// The chips' drivers (null when disabled); their snapshots are lock-free to read from any thread.
  const bno055::Bno055* imu() const { return imu_.get(); }
  const lidarlite::LidarLite* lidar() const { return lidar_.get(); }
  const TelemetryLog* telemetry() const { return telemetry_.get(); }
  /// The run's flight recorder (RobotOptions::record_path), or null.
  Recorder* recorder() { return recorder_.get(); }
  const std::vector<std::unique_ptr<CameraUnit>>& cameras() const { return cameras_; }
  const std::string& base_port() const { return port_; }

 private:
  [[nodiscard]] Status build_i2c();
  [[nodiscard]] Status build_cameras();
  void open_telemetry();
  I2cBusThread& schedule_for(const DeviceChoice& device);

  Config config_;
  DeviceFactory& devices_;
  RobotOptions options_;
  std::function<TimeNs()> clock_;
  Logger log_{"robot"};
  std::string port_;
  std::unique_ptr<kobuki::KobukiDriver> driver_;
  std::unique_ptr<ControlLoop> loop_;
  std::unique_ptr<TelemetryLog> telemetry_;
  std::unique_ptr<Recorder> recorder_;
  std::array<perception::Intrinsics, 2> intrinsics_{};
  std::array<bool, 2> camera_known_{};  // the cameras built, and where each sits on the base
  std::array<Eigen::Isometry3d, 2> base_from_camera_{Eigen::Isometry3d::Identity(),
                                                     Eigen::Isometry3d::Identity()};
  [[nodiscard]] Status open_recorder();
  void stop_recorder();
  // One schedule per I2C bus: its chips' steps, run by the bus's thread or stepped by lockstep.
  std::map<std::string, std::unique_ptr<I2cBusThread>> schedules_;
  std::unique_ptr<bno055::Bno055> imu_;
  std::unique_ptr<lidarlite::LidarLite> lidar_;
  std::vector<std::unique_ptr<CameraUnit>> cameras_;
  TimeNs t0_ns_ = 0;
  bool stopped_ = false;
  std::uint64_t revision_ = 0;
  std::vector<std::string> restart_pending_;
  // Lockstep schedule.
  TimeNs period_ns_ = 0, next_tick_ns_ = 0, last_tick_ns_ = 0, next_flush_ns_ = 0;
  // Heartbeats seen at the previous watchdog check.
  std::uint64_t last_ticks_ = 0, last_kobuki_wakeups_ = 0;
  std::vector<std::uint64_t> last_camera_heartbeats_;
};

}  // namespace followd::runtime
