// SPDX-License-Identifier: Apache-2.0
// The fixed-rate control thread.
#include "runtime/control_loop.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <algorithm>
#include <cstring>

namespace followd::runtime {
namespace {
constexpr TimeNs kLidarFreshNs = 100 * kNsPerMs;    // a lidar reading older than this is not used
constexpr TimeNs kImuStartupNs = 3 * kNsPerSecond;  // probe, reset (650 ms) and configure
}  // namespace

ControlLoop::ControlLoop(const Config& config, kobuki::KobukiDriver& kobuki, std::function<TimeNs()> clock)
    : control_(config.control),
      link_timeout_ns_(s_to_ns(config.kobuki.link_timeout_s)),
      kobuki_(&kobuki),
      pipeline_(config),
      clock_(clock ? std::move(clock) : std::function<TimeNs()>(monotonic_now_ns)) {
  tunables_.store(tunables_of(config));
}

ControlLoop::ControlLoop(const Config& config, std::function<TimeNs()> clock)
    : control_(config.control),
      link_timeout_ns_(s_to_ns(config.kobuki.link_timeout_s)),
      kobuki_(nullptr),
      pipeline_(config),
      clock_(clock ? std::move(clock) : std::function<TimeNs()>(monotonic_now_ns)) {
  tunables_.store(tunables_of(config));
}

ControlLoop::~ControlLoop() {
  stop();
}

void ControlLoop::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] {
    pthread_setname_np(pthread_self(), "followd-ctl");
    run();
  });
}

void ControlLoop::stop() {
  if (!running_.exchange(false)) return;
  thread_.join();
}

void ControlLoop::note_frame(CameraId camera, TimeNs stamp_ns) {
  last_frame_ns_[static_cast<std::size_t>(camera)].store(stamp_ns, std::memory_order_relaxed);
}

void ControlLoop::run() {
  Logger log("control");
  if (control_.realtime_priority > 0) {
    sched_param sp{};
    sp.sched_priority = static_cast<int>(control_.realtime_priority);
    if (const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp); e != 0) {
      log.warn("SCHED_FIFO priority %d not granted (%s): running with normal scheduling", sp.sched_priority,
               std::strerror(e));
    }
  }
  if (control_.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<std::size_t>(control_.cpu), &set);
    if (const int e = pthread_setaffinity_np(pthread_self(), sizeof set, &set); e != 0) {
      log.warn("cannot pin the control thread to CPU %lld (%s)", static_cast<long long>(control_.cpu),
               std::strerror(e));
    }
  }
  if (control_.mlockall && ::mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    log.warn("mlockall failed (%s): memory may be paged", std::strerror(errno));
  }

  RateTimer timer(control_.rate_hz);
  begin(clock_());
  while (running_.load(std::memory_order_acquire)) step(timer.wait());
}

void ControlLoop::begin(TimeNs start_ns) {
  start_ns_ = start_ns;
  local_stats_ = LoopStats{};
  overrun_run_ = 0;
  missed_total_ = 0;
}

TickInputs tick_inputs(const TickReadings& r, const Tunables& tun, TimeNs link_timeout_ns,
                       std::int64_t overrun_periods) {
  const TimeNs camera_timeout = s_to_ns(tun.safety.camera_timeout_s);
  const TimeNs imu_timeout = s_to_ns(tun.safety.imu_timeout_s);
  const kobuki::KobukiSnapshot& base = r.base;
  TickInputs in;
  in.now_ns = r.now_ns;
  in.dt_s = ns_to_s(r.period_ns);
  in.robot = {base.pose.x_m, base.pose.y_m, base.pose.yaw_rad};
  in.odometry_breaks = base.odometry_discontinuities;
  control::SafetyInputs& s = in.safety;
  s.base_link_up = base.link == kobuki::LinkState::kUp && r.now_ns - base.stamp_ns <= link_timeout_ns;
  s.bumper = base.bumper;
  s.cliff = base.cliff;
  s.wheel_drop = base.wheel_drop;
  s.battery_dangerous = base.battery == kobuki::BatteryLevel::kDangerous;
  s.overrun_periods = overrun_periods;
  // Cameras get a grace period at start-up to deliver their first frame.
  s.camera_healthy = r.now_ns - std::max(r.newest_frame_ns, r.start_ns) <= camera_timeout;
  if (r.has_lidar) {
    const lidarlite::LidarSnapshot& lidar = r.lidar;
    s.lidar_enabled = true;
    s.lidar_valid = lidar.valid && r.now_ns - lidar.stamp_ns <= kLidarFreshNs;
    s.lidar_range_m = lidar.range_m;
    in.lidar_valid = s.lidar_valid;
    in.lidar_range_m = lidar.range_m;
    in.lidar_stamp_ns = lidar.stamp_ns;
  }
  if (r.has_imu) {
    // The heading comes from the base's gyro, so a lost BNO055 stops the robot only when the config says
    // the IMU is required. Start-up grace: the chip boots and configures for about a second.
    const bno055::ImuSnapshot& imu = r.imu;
    s.imu_enabled = tun.safety.require_imu;
    const bool starting = r.now_ns < r.start_ns + kImuStartupNs;
    const bool fresh = r.now_ns - imu.stamp_ns <= imu_timeout;
    const bool working = imu.health == bno055::Health::kOk || imu.health == bno055::Health::kDegraded;
    s.imu_healthy = starting || (working && fresh);
  }
  return in;
}

void ControlLoop::step(const Tick& tick) {
  TickReadings r;
  r.now_ns = tick.now_ns;
  r.period_ns = tick.period_ns;
  r.missed = tick.missed;
  r.start_ns = start_ns_;
  r.base = kobuki_->latest();
  for (const auto& f : last_frame_ns_)
    r.newest_frame_ns = std::max(r.newest_frame_ns, f.load(std::memory_order_relaxed));
  r.has_lidar = lidar_ != nullptr;
  if (lidar_ != nullptr) r.lidar = lidar_->load();
  r.has_imu = imu_ != nullptr;
  if (imu_ != nullptr) r.imu = imu_->load();
  run_tick(r);
}

void ControlLoop::run_tick(const TickReadings& r) {
  // The tunables as published: a reload takes effect on the tick after it. The snapshot is copied only when a
  // new one was published.
  if (const std::uint64_t v = tunables_.version(); v != tunables_seen_) {
    tunables_seen_ = v;
    tick_tunables_ = tunables_.load();
    if (tick_tunables_.revision != applied_revision_.load(std::memory_order_relaxed)) {
      pipeline_.reconfigure(tick_tunables_);
      applied_revision_.store(tick_tunables_.revision, std::memory_order_relaxed);
    }
  }
  const TimeNs nominal_period_ns = static_cast<TimeNs>(1e9 / control_.rate_hz);
  missed_total_ += r.missed;
  overrun_run_ = r.missed > 0 ? overrun_run_ + r.missed : 0;
  const TickInputs in = tick_inputs(r, tick_tunables_, link_timeout_ns_, overrun_run_);

  pipeline_.begin_tick(in);
  TargetObservation obs;
  TimeNs newest_capture = 0;
  TickSnapshot* snap = recorder_ != nullptr ? &snapshot_ : nullptr;
  if (snap != nullptr) snap->applied_count = 0;
  while (queue_.pop(obs)) {
    pipeline_.observe(obs);
    if (snap != nullptr) {
      recorder_->observation(obs);
      if (snap->applied_count < TickSnapshot::kMaxApplied)
        snap->applied[snap->applied_count++] = {obs.camera, obs.frame_seq};
    }
    newest_capture = std::max(newest_capture, obs.stamp_ns);
  }
  const TickRecord& rec = pipeline_.end_tick(in);
  if (kobuki_ != nullptr) kobuki_->command(rec.command.v_mps, rec.command.w_radps, rec.seq);
  records_.store(rec);
  camera_view_.store({rec.seq, rec.estimate, rec.tracks.others});
  if (telemetry_ != nullptr) {
    telemetry_->push({rec, r.base.pose.x_m, r.base.pose.y_m, r.base.pose.yaw_rad});
  }
  if (snap != nullptr) {
    snap->tick = rec;
    snap->in = r;
    recorder_->tick(*snap);
  }

  ++local_stats_.ticks;
  local_stats_.missed_periods = missed_total_;
  local_stats_.observations += rec.observations;
  const TimeNs handed = clock_();
  local_stats_.max_tick_ns = std::max(local_stats_.max_tick_ns, handed - r.now_ns);
  local_stats_.duration.add(handed - r.now_ns);
  if (local_stats_.ticks > 1) local_stats_.jitter.add(std::abs(r.period_ns - nominal_period_ns));
  if (newest_capture > 0) local_stats_.latency.add(handed - newest_capture);
  stats_.store(local_stats_);
}

}  // namespace followd::runtime
