// SPDX-License-Identifier: Apache-2.0
// Simulated camera-and-detector from ground truth.
#include "sim/synthetic_camera.hpp"

#include <pthread.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace followd::sim {

SyntheticCamera::SyntheticCamera(CameraId id, const CameraConfig& camera, const World& world, TruthFn truth,
                                 TimeNs t0_ns, runtime::ControlLoop& loop, SyntheticCameraOptions options,
                                 std::function<TimeNs()> clock)
    : id_(id),
      camera_(camera),
      world_(world),
      truth_(std::move(truth)),
      t0_ns_(t0_ns),
      loop_(loop),
      options_(options),
      clock_(clock ? std::move(clock) : std::function<TimeNs()>(monotonic_now_ns)),
      rng_(options.seed),
      period_ns_(static_cast<TimeNs>(1e9 / camera.fps_hz)),
      next_frame_ns_(options.first_frame_ns),
      fault_(camera.stall_timeout_s) {}

SyntheticCamera::~SyntheticCamera() {
  stop();
}

void SyntheticCamera::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] {
    pthread_setname_np(pthread_self(), runtime::camera_thread_name(id_));
    run();
  });
}

void SyntheticCamera::stop() {
  if (!running_.exchange(false)) return;
  thread_.join();
}

runtime::CameraStats SyntheticCamera::stats() const {
  runtime::CameraStats s;
  s.frames = frames();
  s.detections = detections_.load(std::memory_order_relaxed);
  s.corrupt = corrupt_.load(std::memory_order_relaxed);
  fault_.add_to(s);
  return s;
}

void SyntheticCamera::run() {
  while (running_.load()) {
    const TimeNs now = clock_();
    service(now);
    TimeNs next = next_frame_ns_;
    if (!deliveries_.empty()) next = std::min(next, deliveries_.front().due_ns);
    if (next > now) std::this_thread::sleep_for(std::chrono::nanoseconds(next - now));
  }
}

void SyntheticCamera::service(TimeNs now_ns) {
  if (now_ns >= next_frame_ns_) {
    const CameraFaultModel::Outcome outcome = fault_.on_frame(now_ns);
    if (outcome != CameraFaultModel::Outcome::kDeliver) {
      // No frame, or one whose data is broken: nothing reaches the detector.
      if (outcome == CameraFaultModel::Outcome::kCorrupt) corrupt_.fetch_add(1, std::memory_order_relaxed);
      while (next_frame_ns_ <= now_ns) next_frame_ns_ += period_ns_;
    }
  }
  if (now_ns >= next_frame_ns_) {
    // The frame shows the world at its capture; the detector has it after its processing time.
    Delivery d;
    d.stamp_ns = now_ns;
    d.due_ns = now_ns + options_.latency_ns;
    d.count = capture(now_ns, seq_++, d.obs);
    deliveries_.push_back(d);
    // A late thread does not capture a burst of frames to catch up.
    while (next_frame_ns_ <= now_ns) next_frame_ns_ += period_ns_;
  }
  while (!deliveries_.empty() && deliveries_.front().due_ns <= now_ns) {
    const Delivery& d = deliveries_.front();
    for (int i = 0; i < d.count; ++i) (void)loop_.detections().push(d.obs[static_cast<std::size_t>(i)]);
    loop_.note_frame(id_, d.stamp_ns);
    detections_.fetch_add(d.count > 0 ? 1 : 0, std::memory_order_relaxed);
    deliveries_.pop_front();
  }
}

bool SyntheticCamera::observe(double xw, double yw, const kobuki::Pose2d& robot, TimeNs stamp,
                              TargetObservation& out, const World::Frame& frame, int wearer,
                              std::int32_t identity, double apex_lit) {
  const double c = std::cos(robot.yaw_rad), s = std::sin(robot.yaw_rad);
  const double dx = xw - robot.x_m, dy = yw - robot.y_m;
  const double bx = c * dx + s * dy, by = -s * dx + c * dy;  // in the base frame
  // Seen from the camera's body: its position and yaw on the base.
  const double cx = bx - camera_.x_m, cy = by - camera_.y_m;
  const double cam_bearing = std::remainder(std::atan2(cy, cx) - camera_.yaw_rad, 2 * M_PI);
  const double range = std::hypot(cx, cy);
  if (std::abs(cam_bearing) > options_.half_fov_rad || range > options_.max_range_m || range < 0.2)
    return false;
  // Nothing may stand between the lens and what is worn on the chest.
  const Eigen::Vector3d lens(robot.x_m + c * camera_.x_m - s * camera_.y_m,
                             robot.y_m + s * camera_.x_m + c * camera_.y_m, camera_.z_m);
  if (frame.blocked(lens, {xw, yw, kChestHeightM}, wearer)) return false;
  // A coded beacon in its pulse: two LEDs, which only a detector looking for the code reports.
  const bool dark = options_.detector == Detector::kIr && apex_lit < kApexSeenFraction;
  if (dark && options_.beacon.blink_period_s <= 0) return false;
  out.apex_dark = dark;
  std::normal_distribution<double> n01(0, 1);
  const double r = range * (1 + options_.range_noise * n01(rng_));
  const double b = cam_bearing + camera_.yaw_rad + options_.bearing_noise_rad * n01(rng_);
  out.stamp_ns = stamp;
  out.camera = id_;
  out.quality = 0.9f;
  out.count = 1;
  out.identity = options_.detector == Detector::kAruco ? identity : kNoIdentity;
  out.candidates[0] = {static_cast<float>(camera_.x_m + r * std::cos(b)),
                       static_cast<float>(camera_.y_m + r * std::sin(b)), 0.3f};
  return true;
}

int SyntheticCamera::capture(TimeNs stamp, std::uint64_t seq,
                             std::array<TargetObservation, kMaxFrameObservations>& obs) {
  std::uniform_real_distribution<double> u(0, 1);
  const double t = ns_to_s(stamp - t0_ns_);
  const kobuki::Pose2d robot = truth_();
  int n = 0;
  const Trajectory::Sample p = world_.at(t);
  const World::Frame frame = world_.frame(t, {robot.x_m, robot.y_m});
  if (world_.visible(t) && u(rng_) >= options_.drop_probability &&
      observe(p.x_m, p.y_m, robot, stamp, obs[0], frame, 0,
              static_cast<std::int32_t>(world_.marker_id(0, options_.marker_id)),
              world_.beacon_code(0, options_.beacon).lit_fraction(t, kExposureS)))
    ++n;
  for (const auto& [dx, dy] : world_.scenario().distractors) {
    if (n < kMaxFrameObservations && observe(dx, dy, robot, stamp, obs[static_cast<std::size_t>(n)], frame,
                                             Hit::kNothing, options_.marker_id + 1))
      ++n;
  }
  // Anyone else wearing what the detector looks for is detected as the target would be.
  for (std::size_t i = 1; i < world_.people() && n < kMaxFrameObservations; ++i) {
    if (!world_.wears(i, options_.detector)) continue;
    const Eigen::Vector2d c = world_.chest(i, t);
    if (observe(c.x(), c.y(), robot, stamp, obs[static_cast<std::size_t>(n)], frame, static_cast<int>(i),
                static_cast<std::int32_t>(world_.marker_id(i, options_.marker_id)),
                world_.beacon_code(i, options_.beacon).lit_fraction(t, kExposureS)))
      ++n;
  }
  for (int i = 0; i < n; ++i) obs[static_cast<std::size_t>(i)].frame_seq = seq;
  frames_.fetch_add(1);
  return n;
}

}  // namespace followd::sim
