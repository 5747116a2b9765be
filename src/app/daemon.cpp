// SPDX-License-Identifier: Apache-2.0
// The daemon: builds the devices, starts and supervises the threads, reloads and stops.
#include "app/daemon.hpp"

#include <cmath>
#include <csignal>
#include <cstdio>
#include <sstream>

#include "app/config_load.hpp"
#include "app/signals.hpp"
#include "core/atomic_file.hpp"

namespace followd::app {
namespace {
constexpr TimeNs kSampleNs = 50 * kNsPerMs;
constexpr TimeNs kStatusPeriodNs = kNsPerSecond;
constexpr TimeNs kBaseWaitNs = 5 * kNsPerSecond;
}  // namespace

Daemon::Daemon(Config config, DaemonOptions options)
    : config_(std::move(config)), options_(std::move(options)) {
  if (!options_.status_file.empty()) config_.status_file = options_.status_file;
}

Daemon::~Daemon() {
  stop();
}

kobuki::Pose2d Daemon::truth() const {
  return base_sim_ ? base_sim_->truth().pose : driver_->latest().pose;
}

int Daemon::start() {
  stopped_ = false;
  (void)log_sink().set_levels(config_.log_level);
  const bool any_sim_camera =
      config_.camera(CameraId::kFront).device.is_sim() || config_.camera(CameraId::kRear).device.is_sim();
  if (any_sim_camera || config_.kobuki.device.is_sim()) {
    auto scenario =
        options_.world ? Result<sim::Scenario>(*options_.world) : sim::find_scenario(options_.scenario);
    if (!scenario) {
      std::fprintf(stderr, "followd: %s\n", scenario.error().message.c_str());
      return kExitNoInput;
    }
    if (any_sim_camera) {
      if (auto st = sim::check_detector(*scenario, config_.detector); !st) {
        std::fprintf(stderr, "followd: %s\n", st.error().message.c_str());
        return kExitConfig;
      }
    }
    world_ = std::make_unique<sim::Trajectory>(*scenario);
    log_.info("simulated world: scenario '%s'", scenario->name.c_str());
  }

  // The base: the simulated Kobuki on a pseudo-terminal, or the real one.
  std::string port = config_.kobuki.device.value;
  if (config_.kobuki.device.is_sim()) {
    sim::KobukiSimOptions o;
    o.seed = options_.seed;
    o.slip_fraction = 0.01;
    base_sim_ = std::make_unique<sim::KobukiSim>(o);
    if (auto st = base_sim_->open(); !st) {
      std::fprintf(stderr, "followd: simulated Kobuki: %s\n", st.error().message.c_str());
      return kExitIoErr;
    }
    base_sim_->start();
    port = base_sim_->path();
  }
  driver_ = std::make_unique<kobuki::KobukiDriver>(config_.kobuki, port, hal::make_libserial_link());
  driver_->start();
  (void)notifier_.notify("STATUS=waiting for the Kobuki base");
  const TimeNs until = monotonic_now_ns() + kBaseWaitNs;
  while (driver_->latest().link != kobuki::LinkState::kUp && monotonic_now_ns() < until) {
    const int sig = wait_for_termination_signal(10);
    if (sig == SIGINT || sig == SIGTERM) return kExitFailure;
  }
  if (driver_->latest().link != kobuki::LinkState::kUp) {
    // Not fatal: the driver keeps reconnecting and the safety supervisor holds the robot until the link is
    // up.
    log_.warn("the Kobuki base on %s is not up yet (%s); continuing, the robot stays stopped until it is",
              port.c_str(), kobuki::link_state_name(driver_->latest().link));
  }

  t0_ns_ = monotonic_now_ns();
  if (const int rc = start_i2c(); rc != kExitOk) return rc;
  loop_ = std::make_unique<runtime::ControlLoop>(config_, *driver_);
  if (config_.telemetry.enabled) {
    const runtime::TelemetryOptions t = runtime::telemetry_options(
        config_.telemetry,
        options_.telemetry_path.empty() ? config_.state_dir + "/telemetry.jsonl" : options_.telemetry_path);
    telemetry_ = std::make_unique<runtime::TelemetryLog>(t);
    if (auto st = telemetry_->open(t0_ns_); !st) {
      // The robot follows without it; the journal says why.
      log_.warn("%s; running without telemetry", st.error().message.c_str());
      telemetry_.reset();
    } else {
      telemetry_->start();
      loop_->attach_telemetry(telemetry_.get());
      log_.info("telemetry: %s (rotates at %.1f MiB, %lld files)", t.path.c_str(),
                config_.telemetry.max_file_mb, static_cast<long long>(config_.telemetry.files));
    }
  }
  if (imu_) loop_->attach_imu(&imu_->snapshot());
  if (lidar_) loop_->attach_lidar(&lidar_->snapshot());
  loop_->start();
  if (const int rc = start_cameras(); rc != kExitOk) return rc;
  for (auto& c : cameras_) c->start();
  for (auto& c : camera_threads_) c->start();
  last_frames_.assign(cameras_.size() + camera_threads_.size(), 0);
  if (auto st = notifier_.notify("READY=1\nSTATUS=" + status_line()); !st)
    log_.warn("%s", st.error().message.c_str());
  log_.info("running: control loop at %.0f Hz, %zu camera(s)", config_.control.rate_hz,
            cameras_.size() + camera_threads_.size());
  return kExitOk;
}

std::string Daemon::status_line() const {
  const runtime::TickRecord rec = loop_ ? loop_->records().load() : runtime::TickRecord{};
  const kobuki::KobukiSnapshot base = driver_ ? driver_->latest() : kobuki::KobukiSnapshot{};
  char line[256];
  std::snprintf(line, sizeof line, "%s; base %s, battery %.1f V; %s", control::follower_state_name(rec.state),
                kobuki::link_state_name(base.link), base.battery_v,
                rec.estimate.valid() ? "person tracked" : "no person tracked");
  return line;
}

bool Daemon::heartbeats_fresh() {
  bool fresh = true;
  const std::uint64_t ticks = loop_->stats().ticks;
  fresh &= ticks != last_ticks_;
  last_ticks_ = ticks;
  const std::uint64_t wakeups = driver_->wakeups();
  fresh &= wakeups != last_kobuki_wakeups_;
  last_kobuki_wakeups_ = wakeups;
  std::size_t k = 0;
  for (const auto& c : cameras_) {
    const std::uint64_t f = c->frames();
    fresh &= f != last_frames_[k];
    last_frames_[k++] = f;
  }
  for (const auto& c : camera_threads_) {
    const std::uint64_t f = c->frames();
    fresh &= f != last_frames_[k];
    last_frames_[k++] = f;
  }
  return fresh;
}

void Daemon::write_status(TimeNs now) {
  if (config_.status_file.empty()) return;
  const runtime::TickRecord rec = loop_->records().load();
  const kobuki::KobukiSnapshot base = driver_->latest();
  const runtime::LoopStats stats = loop_->stats();
  std::ostringstream o;
  o.precision(4);
  o << "{\"uptime_s\": " << ns_to_s(now - t0_ns_) << ", \"state\": \""
    << control::follower_state_name(rec.state)
    << "\", \"target\": {\"tracked\": " << (rec.estimate.valid() ? "true" : "false")
    << ", \"range_m\": " << rec.estimate.range_m << ", \"bearing_rad\": " << rec.estimate.bearing_rad
    << ", \"confidence\": " << rec.estimate.confidence << "}, \"command\": {\"v_mps\": " << rec.command.v_mps
    << ", \"w_radps\": " << rec.command.w_radps << "}, \"safety\": \""
    << control::safety_reason_text(rec.safety_reasons) << "\", \"kobuki\": {\"link\": \""
    << kobuki::link_state_name(base.link) << "\", \"battery_v\": " << base.battery_v
    << ", \"packets\": " << base.packets << ", \"checksum_errors\": " << base.checksum_errors
    << ", \"reconnects\": " << base.reconnects << "}, \"cameras\": [";
  const char* sep = "";
  auto name = [](CameraId id) { return id == CameraId::kFront ? "front" : "rear"; };
  for (const auto& c : cameras_) {
    o << sep << "{\"camera\": \"" << name(c->id()) << "\", \"frames\": " << c->frames() << "}";
    sep = ", ";
  }
  for (const auto& c : camera_threads_) {
    const runtime::CameraThreadStats cs = c->stats();
    o << sep << "{\"camera\": \"" << name(c->id()) << "\", \"frames\": " << cs.frames
      << ", \"detections\": " << cs.detections << ", \"tracked\": " << cs.tracked << ", \"idle\": " << cs.idle
      << ", \"skipped\": " << cs.skipped << ", \"corrupt\": " << cs.corrupt << ", \"stalls\": " << cs.stalls
      << ", \"reopens\": " << cs.reopens << "}";
    sep = ", ";
  }
  o << "], \"loop\": {\"ticks\": " << stats.ticks << ", \"missed_periods\": " << stats.missed_periods
    << ", \"max_tick_ms\": " << static_cast<double>(stats.max_tick_ns) / 1e6
    << ", \"jitter_p50_ms\": " << static_cast<double>(stats.jitter.percentile(0.5)) / 1e6
    << ", \"jitter_p99_ms\": " << static_cast<double>(stats.jitter.percentile(0.99)) / 1e6
    << ", \"jitter_max_ms\": " << static_cast<double>(stats.jitter.max()) / 1e6
    << ", \"tick_p99_ms\": " << static_cast<double>(stats.duration.percentile(0.99)) / 1e6
    << ", \"latency_p50_ms\": " << static_cast<double>(stats.latency.percentile(0.5)) / 1e6
    << ", \"latency_p99_ms\": " << static_cast<double>(stats.latency.percentile(0.99)) / 1e6
    << ", \"observations\": " << stats.observations
    << ", \"dropped_observations\": " << loop_->detections().dropped() << "}, \"telemetry\": ";
  if (telemetry_) {
    o << "{\"lines\": " << telemetry_->written_lines() << ", \"dropped\": " << telemetry_->dropped()
      << ", \"rotations\": " << telemetry_->rotations() << "}";
  } else {
    o << "null";
  }
  o << "}\n";
  if (auto st = write_file_atomically(config_.status_file, o.str()); !st) {
    log_.warn("status file: %s", st.error().message.c_str());
  }
}

Daemon::Bus* Daemon::bus_for(const DeviceChoice& device, int& rc) {
  auto [it, fresh] = buses_.try_emplace(device.value);
  Bus& bus = it->second;
  if (!fresh) return &bus;
  if (device.is_sim()) {
    bus.sim = std::make_unique<sim::SimI2cBus>([] { return monotonic_now_ns(); });
    bus.sim->set_logging(false);
  } else {
    auto real = hal::open_linux_i2c(device.value, s_to_ns(config_.lidar.timeout_s));
    if (!real) {
      std::fprintf(stderr, "followd: %s\n", real.error().message.c_str());
      rc = real.error().code == Errc::kNoDevice ? kExitUnavailable : kExitIoErr;
      buses_.erase(it);
      return nullptr;
    }
    bus.real = std::move(*real);
  }
  bus.thread = std::make_unique<runtime::I2cBusThread>(device.is_sim() ? "followd-i2c-sim" : "followd-i2c");
  return &bus;
}

int Daemon::start_cameras() {
  const bool rendered = config_.sim_cameras == SimCameras::kRendered;
  auto truth_fn = [this] { return truth(); };
  for (const CameraId id : {CameraId::kFront, CameraId::kRear}) {
    const CameraConfig& cam =
        id == CameraId::kFront ? config_.camera(CameraId::kFront) : config_.camera(CameraId::kRear);
    const char* key = id == CameraId::kFront ? "cameras.front" : "cameras.rear";
    if (cam.device.is_disabled()) continue;
    perception::Intrinsics intrinsics = perception::simulated_fisheye();
    if (!cam.camera_info.empty()) {
      auto loaded = perception::load_camera_info(cam.camera_info);
      if (!loaded) {
        std::fprintf(stderr, "followd: %s.camera_info: %s\n", key, loaded.error().message.c_str());
        return kExitConfig;
      }
      intrinsics = *loaded;
    } else if (cam.device.is_path()) {
      std::fprintf(
          stderr, "followd: %s.camera_info: a real camera needs its intrinsics (followd calibrate fisheye)\n",
          key);
      return kExitConfig;
    }
    if (cam.device.is_path()) {
      camera_threads_.push_back(std::make_unique<runtime::CameraThread>(
          id, config_, cam, intrinsics, hal::linux_video(), cam.device.value, *loop_));
    } else if (rendered) {
      // The simulated camera as an emulated V4L2 device showing rendered frames: the real capture and
      // detection.
      if (!emulated_) emulated_ = std::make_unique<sim::EmulatedV4l2>();
      const std::string path = std::string("/emulated/") + (id == CameraId::kFront ? "front" : "rear");
      auto scene = std::make_shared<sim::CameraScene>(config_, cam, intrinsics, *world_,
                                                      options_.seed + static_cast<std::uint32_t>(id));
      sim::EmulatedCameraOptions o;
      o.width = intrinsics.width;
      o.height = intrinsics.height;
      o.fps = cam.fps_hz;
      emulated_->add_device(path, o, [this, scene, truth_fn](TimeNs stamp, cv::Mat& gray) {
        scene->render(ns_to_s(stamp - t0_ns_), truth_fn(), gray);
      });
      camera_threads_.push_back(
          std::make_unique<runtime::CameraThread>(id, config_, cam, intrinsics, *emulated_, path, *loop_));
    } else {
      sim::SyntheticCameraOptions o;
      o.seed = options_.seed;
      cameras_.push_back(
          std::make_unique<sim::SyntheticCamera>(id, cam, *world_, truth_fn, t0_ns_, *loop_, o));
    }
  }
  return kExitOk;
}

int Daemon::start_i2c() {
  int rc = kExitOk;
  if (config_.imu.device.is_disabled()) {
    log_.info("imu disabled: the heading comes from the base's gyro and wheels only");
  } else if (Bus* bus = bus_for(config_.imu.device, rc)) {
    if (bus->sim) {
      auto model = std::make_shared<sim::Bno055Model>(
          [] { return monotonic_now_ns(); },
          [this] {
            const kobuki::Pose2d p = truth();
            return sim::ImuMotion{p.yaw_rad,
                                  base_sim_ ? base_sim_->truth().w_radps : driver_->latest().w_radps, 0.0};
          });
      bus->sim->attach(static_cast<std::uint8_t>(config_.imu.address), model);
    }
    imu_ = std::make_unique<bno055::Bno055>(bus->bus(), config_.imu,
                                            config_.state_dir + "/bno055-calibration.bin");
    bus->thread->add([this](TimeNs now) { return imu_->step(now); });
  } else {
    return rc;
  }
  if (config_.lidar.device.is_disabled()) {
    log_.info(
        "lidar disabled: no obstacle stop from the lidar and no lidar range for the tracker (bumpers "
        "remain)");
  } else if (Bus* bus = bus_for(config_.lidar.device, rc)) {
    if (bus->sim) {
      auto model = std::make_shared<sim::LidarLiteModel>([this] {
        constexpr double kNoWorldM = 8.0;
        if (!world_) return kNoWorldM;
        return sim::forward_lidar_range_m(*world_, ns_to_s(monotonic_now_ns() - t0_ns_), truth());
      });
      bus->sim->attach(static_cast<std::uint8_t>(config_.lidar.address), model);
    }
    lidar_ = std::make_unique<lidarlite::LidarLite>(bus->bus(), config_.lidar);
    bus->thread->add([this](TimeNs now) { return lidar_->step(now); });
  } else {
    return rc;
  }
  for (auto& [name, bus] : buses_) bus.thread->start();
  return kExitOk;
}

std::vector<std::uint64_t> Daemon::camera_frames() const {
  std::vector<std::uint64_t> out;
  for (const auto& c : cameras_) out.push_back(c->frames());
  for (const auto& c : camera_threads_) out.push_back(c->frames());
  return out;
}

void Daemon::reload() {
  (void)notifier_.notify("RELOADING=1\nMONOTONIC_USEC=" + std::to_string(monotonic_now_ns() / 1000));
  const ConfigLoader fresh = load_from_args(options_.common);
  if (!fresh.ok()) {
    for (const ConfigError& e : fresh.errors()) log_.error("reload rejected: %s", e.to_string().c_str());
    log_.error("the configuration was not reloaded; the running one stays");
  } else {
    apply_tunables(fresh.config(), config_);
    loop_->reload(config_);
    if (auto st = log_sink().set_levels(fresh.config().log_level); !st)
      log_.warn("%s", st.error().message.c_str());
    log_.info("configuration reloaded (gains, limits and thresholds)");
  }
  (void)notifier_.notify("READY=1\nSTATUS=" + status_line());
}

int Daemon::wait(double duration_s, const std::function<void(double)>& each_sample) {
  const TimeNs watchdog = notifier_.watchdog_ns();
  TimeNs next_status = monotonic_now_ns(), next_watchdog = monotonic_now_ns();
  for (;;) {
    const int sig = wait_for_termination_signal(static_cast<int>(kSampleNs / kNsPerMs));
    if (sig == SIGINT || sig == SIGTERM) {
      log_.info("stopping on signal %d", sig);
      return sig;
    }
    if (sig == SIGHUP) reload();
    const TimeNs now = monotonic_now_ns();
    const double t = ns_to_s(now - t0_ns_);
    if (duration_s >= 0 && t >= duration_s) return 0;
    if (each_sample) each_sample(t);
    if (now >= next_status) {
      next_status += kStatusPeriodNs;
      write_status(now);
      (void)notifier_.notify("STATUS=" + status_line());
      log_sink().flush_repeats(now);
    }
    if (watchdog > 0 && now >= next_watchdog) {
      next_watchdog = now + watchdog / 2;
      // Only a daemon whose threads all make progress keeps the watchdog quiet.
      if (heartbeats_fresh()) {
        (void)notifier_.notify("WATCHDOG=1");
      } else {
        log_.error("a thread stopped making progress: withholding the watchdog keep-alive");
      }
    }
  }
}

void Daemon::stop() {
  if (stopped_) return;
  stopped_ = true;
  (void)notifier_.notify("STOPPING=1");
  for (auto& c : cameras_) c->stop();
  for (auto& c : camera_threads_) c->stop();
  if (loop_) loop_->stop();
  if (telemetry_) telemetry_->stop();
  for (auto& [name, bus] : buses_) {
    if (bus.thread) bus.thread->stop();
  }
  if (driver_) driver_->stop();  // writes zero velocity, then closes the port
  if (base_sim_) base_sim_->stop();
}

}  // namespace followd::app
