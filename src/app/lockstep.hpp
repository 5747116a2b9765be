// SPDX-License-Identifier: Apache-2.0
// The lockstep simulation: the daemon's components stepped in one thread on simulated time, deterministic for
// a seed and as fast as the machine allows. The simulated Kobuki and the real Kobuki driver speak the real
// byte protocol over a socketpair (bytes cross at once, so no step waits on the kernel); the BNO055 and
// LIDAR-Lite drivers run against their register models; the control loop
// runs its ordinary tick. The cameras are the synthetic ones, or (sim_cameras: rendered) rendered frames
// handed to the capture threads' own frame processing (detector, tracking window, queue) without V4L2. Only
// the threads and the clock differ from real time.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "drivers/bno055/bno055.hpp"
#include "drivers/kobuki/driver.hpp"
#include "drivers/lidarlite/lidarlite.hpp"
#include "runtime/camera_thread.hpp"
#include "runtime/control_loop.hpp"
#include "runtime/telemetry.hpp"
#include "sim/camera_scene.hpp"
#include "sim/i2c_sim.hpp"
#include "sim/kobuki_sim.hpp"
#include "sim/scenario.hpp"
#include "sim/synthetic_camera.hpp"

namespace followd::app {

struct LockstepOptions {
  std::uint32_t seed = 1;
  std::string telemetry_path;  // empty: no telemetry log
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
  /// Runs `duration_s` of simulated time; `each_sample` every 50 ms of it. Ends with zero sent to the base.
  void run(double duration_s, const SampleFn& each_sample);
  runtime::ControlLoop& loop() { return *loop_; }
  const sim::Trajectory& world() const { return world_; }

 private:
  TimeNs now() const { return now_ns_; }
  Config config_;
  LockstepOptions options_;
  sim::Trajectory world_;
  TimeNs now_ns_ = 0, t0_ns_ = 0;
  std::unique_ptr<sim::KobukiSim> base_;
  std::unique_ptr<kobuki::KobukiDriver> driver_;
  std::unique_ptr<runtime::ControlLoop> loop_;
  std::unique_ptr<runtime::TelemetryLog> telemetry_;
  std::unique_ptr<sim::SimI2cBus> bus_;
  std::unique_ptr<bno055::Bno055> imu_;
  std::unique_ptr<lidarlite::LidarLite> lidar_;
  std::vector<std::unique_ptr<sim::SyntheticCamera>> cameras_;
  // sim_cameras: rendered: each camera's scene and its capture thread's frame processing (detection,
  // tracking window, queue), stepped without the thread.
  std::vector<std::unique_ptr<sim::CameraScene>> scenes_;
  std::vector<std::unique_ptr<runtime::CameraThread>> pipelines_;
  std::vector<CameraId> camera_ids_;
  std::vector<double> camera_fps_;
};

}  // namespace followd::app
