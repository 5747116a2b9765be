// SPDX-License-Identifier: Apache-2.0
// The lockstep simulation: the robot's assembly (runtime/robot.hpp) stepped in one thread on simulated time,
// deterministic for a seed and as fast as the machine allows. The simulated Kobuki and the real Kobuki driver
// speak the real byte protocol over a socketpair; the BNO055 and LIDAR-Lite drivers run against their
// register models on the bus schedule the daemon's bus thread runs; the control loop runs its ordinary tick.
// The cameras are the synthetic ones, or (sim_cameras: rendered) rendered frames handed to the cameras' own
// frame processing (detector, tracking window, queue) without V4L2. Only the threads and the clock differ
// from real time.
#pragma once

#include <functional>
#include <string>

#include "core/config.hpp"
#include "runtime/robot.hpp"
#include "sim/simulated_devices.hpp"
#include "sim/world.hpp"

namespace followd::app {

struct LockstepOptions {
  std::uint32_t seed = 1;
  std::string telemetry_path;  // empty: STATE_DIR/telemetry.jsonl, when telemetry.enabled
  std::string record_path;     // a flight recording of the run (MCAP), nothing lost; empty: none
  std::vector<runtime::RobotOptions::Channel> record_channels;
};

/// Thread-bound.
class Lockstep {
 public:
  Lockstep(Config config, const sim::Scenario& scenario, LockstepOptions options);
  ~Lockstep();
  /// Builds everything; an error names what failed.
  [[nodiscard]] Status start();
  using SampleFn =
      std::function<void(double t_s, const kobuki::Pose2d& truth, const runtime::TickRecord& rec)>;
  /// Runs `duration_s` of simulated time; `each_sample` every 50 ms of it, `each_step` (if given) after every
  /// step of 1 ms. Ends with zero sent to the base.
  void run(double duration_s, const SampleFn& each_sample, const std::function<void(TimeNs)>& each_step = {});
  // run() in its parts, for a fleet that steps its robots in turn: begin, step until it says the time is
  // over, end.
  void begin(double duration_s);
  /// One step of 1 ms; false (and nothing done) once `duration_s` of simulated time has run.
  bool step(const SampleFn& each_sample, const std::function<void(TimeNs)>& each_step = {});
  /// Zero sent to the base, the robot stopped.
  void end();
  runtime::Robot& robot() { return robot_; }
  runtime::ControlLoop& loop() { return robot_.loop(); }
  const sim::World& world() const { return devices_.world(); }
  runtime::Recorder* recorder() { return robot_.recorder(); }
  sim::SimulatedDevices& devices() { return devices_; }

 private:
  TimeNs now_ns_;
  TimeNs end_ns_ = 0, next_sample_ns_ = 0;
  sim::SimulatedDevices devices_;
  runtime::Robot robot_;
};

}  // namespace followd::app
