// SPDX-License-Identifier: Apache-2.0
// A simulated camera-and-detector that turns the world's ground truth into observations: the camera's field
// of view and range, detection noise growing with range, dropped detections, processing latency, distractors.
// It stands in for capture + detection (sim_cameras: synthetic) and feeds the same queue the real cameras do:
// each frame's observations leave the camera its latency after the capture. One object, run on its own thread
// in real time or stepped by the lockstep simulation.
#pragma once

#include <array>
#include <atomic>
#include <deque>
#include <functional>
#include <random>
#include <thread>

#include "core/config.hpp"
#include "core/observation.hpp"
#include "drivers/kobuki/odometry.hpp"
#include "runtime/camera_unit.hpp"
#include "runtime/control_loop.hpp"
#include "sim/camera_fault.hpp"
#include "sim/world.hpp"

namespace followd::sim {

struct SyntheticCameraOptions {
  double half_fov_rad = 1.75;  // about 200° fisheye
  double max_range_m = 6.0;
  double range_noise = 0.03;  // fraction of range (1 sigma)
  double bearing_noise_rad = 0.01;
  double drop_probability = 0.03;
  TimeNs latency_ns = 30 * kNsPerMs;
  std::uint32_t seed = 1;
  TimeNs first_frame_ns = 0;          // the capture time of the first frame
  Detector detector = Detector::kIr;  // what it detects on the scenario's other people
  // The person's marker id (aruco): everyone else's marker has another id, as CameraScene draws them. The
  // IR beacon carries no identity.
  std::int32_t marker_id = 7;
  // The robot's beacon config: the target's code (everyone else's is their scenario's), and whether the
  // detector reports a coded beacon in its pulse (apex dark) or, with no code configured, nothing.
  BeaconConfig beacon;
};

class SyntheticCamera final : public runtime::CameraUnit {
 public:
  using TruthFn = std::function<kobuki::Pose2d()>;  // the robot's true pose in the world
  /// `clock`: the time its thread runs on (CLOCK_MONOTONIC in real time).
  SyntheticCamera(CameraId id, const CameraConfig& camera, const World& world, TruthFn truth, TimeNs t0_ns,
                  runtime::ControlLoop& loop, SyntheticCameraOptions options = {},
                  std::function<TimeNs()> clock = {});
  ~SyntheticCamera() override;
  CameraId id() const override { return id_; }
  void start() override;
  void stop() override;
  /// Captures the frame due at `now_ns` and delivers the observations whose latency has passed.
  void service(TimeNs now_ns) override;
  std::uint64_t frames() const override { return frames_.load(std::memory_order_relaxed); }
  runtime::CameraStats stats() const override;
  static constexpr int kMaxFrameObservations = 4;
  /// The observations of the frame captured at `stamp` (the person and any distractors in view).
  int capture(TimeNs stamp, std::uint64_t seq, std::array<TargetObservation, kMaxFrameObservations>& obs);
  TimeNs latency_ns() const { return options_.latency_ns; }
  /// Thread-safe: the camera's frames behave as under `f` from its next frame on.
  void set_fault(CameraFault f) { fault_.set(f); }

 private:
  struct Delivery {
    TimeNs due_ns = 0, stamp_ns = 0;
    int count = 0;
    std::array<TargetObservation, kMaxFrameObservations> obs;
  };
  void run();
  bool observe(double x_world, double y_world, const kobuki::Pose2d& robot, TimeNs stamp,
               TargetObservation& out, const World::Frame& frame, int wearer, std::int32_t identity,
               double apex_lit = 1.0);
  CameraId id_;
  CameraConfig camera_;
  const World& world_;
  TruthFn truth_;
  TimeNs t0_ns_;
  runtime::ControlLoop& loop_;
  SyntheticCameraOptions options_;
  std::function<TimeNs()> clock_;
  std::mt19937 rng_;
  // Owned by whoever runs the camera (its thread, or the lockstep caller).
  TimeNs period_ns_, next_frame_ns_;
  std::uint64_t seq_ = 0;
  std::deque<Delivery> deliveries_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> frames_{0}, detections_{0}, corrupt_{0};
  CameraFaultModel fault_;
  std::thread thread_;
};

}  // namespace followd::sim
