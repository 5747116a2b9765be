// SPDX-License-Identifier: Apache-2.0
// The daemon: the robot on threads, supervised, reloaded and stopped.
#include "app/daemon.hpp"

#include <csignal>
#include <cstdio>

#include "app/config_load.hpp"
#include "app/signals.hpp"
#include "core/atomic_file.hpp"

namespace followd::app {
namespace {
constexpr TimeNs kSampleNs = 50 * kNsPerMs;
constexpr TimeNs kStatusPeriodNs = kNsPerSecond;
constexpr TimeNs kBaseWaitNs = 5 * kNsPerSecond;
}  // namespace

int exit_code_for(const Error& e) {
  switch (e.code) {
    case Errc::kConfig:
    case Errc::kInvalidArgument:
      return kExitConfig;
    case Errc::kNoDevice:
      return kExitUnavailable;
    default:
      return kExitIoErr;
  }
}

bool uses_simulated_world(const Config& config) {
  bool any = config.kobuki.device.is_sim() || config.imu.device.is_sim() || config.lidar.device.is_sim();
  for (const CameraId id : kCameraIds) any |= config.camera(id).device.is_sim();
  return any;
}

Result<std::unique_ptr<runtime::DeviceFactory>> tool_devices(const Config& config,
                                                             const std::string& scenario_name) {
  if (!uses_simulated_world(config)) {
    return std::unique_ptr<runtime::DeviceFactory>(std::make_unique<runtime::LinuxDevices>(config));
  }
  auto scenario = sim::find_scenario(scenario_name);
  if (!scenario) return scenario.error();
  return std::unique_ptr<runtime::DeviceFactory>(std::make_unique<sim::SimulatedDevices>(
      config, *scenario, 1, sim::Stepping::kRealTime, monotonic_now_ns));
}

Daemon::Daemon(Config config, DaemonOptions options)
    : config_(std::move(config)), options_(std::move(options)) {
  if (!options_.status_file.empty()) config_.status_file = options_.status_file;
}

Daemon::~Daemon() {
  stop();
}

kobuki::Pose2d Daemon::truth() const {
  return world_ ? world_->truth() : robot_->kobuki().latest().pose;
}

int Daemon::start() {
  stopped_ = false;
  (void)log_sink().set_levels(config_.log_level);
  if (uses_simulated_world(config_)) {
    auto scenario =
        options_.world ? Result<sim::Scenario>(*options_.world) : sim::find_scenario(options_.scenario);
    if (!scenario) {
      std::fprintf(stderr, "followd: %s\n", scenario.error().message.c_str());
      return kExitNoInput;
    }
    const bool any_sim_camera =
        config_.camera(CameraId::kFront).device.is_sim() || config_.camera(CameraId::kRear).device.is_sim();
    if (any_sim_camera) {
      if (auto st = sim::check_detector(*scenario, config_.detector); !st) {
        std::fprintf(stderr, "followd: %s\n", st.error().message.c_str());
        return kExitConfig;
      }
    }
    auto world = std::make_unique<sim::SimulatedDevices>(config_, *scenario, options_.seed,
                                                         sim::Stepping::kRealTime, monotonic_now_ns);
    world_ = world.get();
    devices_ = std::move(world);
    log_.info("simulated world: scenario '%s'", scenario->name.c_str());
  } else {
    devices_ = std::make_unique<runtime::LinuxDevices>(config_);
  }
  robot_ = std::make_unique<runtime::Robot>(
      config_, *devices_,
      runtime::RobotOptions{
          {}, options_.telemetry_path, options_.record_path, false, options_.record_channels});

  if (auto st = robot_->open_base(); !st) {
    std::fprintf(stderr, "followd: %s\n", st.error().message.c_str());
    return exit_code_for(st.error());
  }
  robot_->start_base();
  (void)notifier_.notify("STATUS=waiting for the Kobuki base");
  const TimeNs until = monotonic_now_ns() + kBaseWaitNs;
  while (!robot_->base_up() && monotonic_now_ns() < until) {
    const int sig = wait_for_termination_signal(10);
    if (sig == SIGINT || sig == SIGTERM) return kExitFailure;
  }
  if (!robot_->base_up()) {
    // Not fatal: the driver keeps reconnecting and the safety supervisor holds the robot until the link is
    // up.
    log_.warn("the Kobuki base on %s is not up yet (%s); continuing, the robot stays stopped until it is",
              robot_->base_port().c_str(), kobuki::link_state_name(robot_->kobuki().latest().link));
  }
  if (auto st = robot_->build(monotonic_now_ns()); !st) {
    std::fprintf(stderr, "followd: %s\n", st.error().message.c_str());
    return exit_code_for(st.error());
  }
  robot_->start();
  if (auto st = notifier_.notify("READY=1\nSTATUS=" + status_line()); !st)
    log_.warn("%s", st.error().message.c_str());
  log_.info("running: control loop at %.0f Hz, %zu camera(s)", config_.control.rate_hz,
            robot_->cameras().size());
  return kExitOk;
}

std::string Daemon::status_line() const {
  const runtime::TickRecord rec = robot_->loop().records().load();
  const kobuki::KobukiSnapshot base = robot_->kobuki().latest();
  char line[256];
  std::snprintf(line, sizeof line, "%s; base %s, battery %.1f V; %s", control::follower_state_name(rec.state),
                kobuki::link_state_name(base.link), base.battery_v,
                rec.estimate.valid() ? "person tracked" : "no person tracked");
  return line;
}

void Daemon::write_metrics(TimeNs now) {
  if (config_.metrics_textfile.empty()) return;
  if (auto st = write_file_atomically(config_.metrics_textfile, robot_->metrics_text(now)); !st) {
    log_.warn("metrics file: %s", st.error().message.c_str());
  }
}

void Daemon::write_status(TimeNs now) {
  if (config_.status_file.empty()) return;
  if (auto st = write_file_atomically(config_.status_file, robot_->status_json(now)); !st) {
    log_.warn("status file: %s", st.error().message.c_str());
  }
}

std::vector<std::uint64_t> Daemon::camera_frames() const {
  std::vector<std::uint64_t> out;
  if (robot_) {
    for (const auto& c : robot_->cameras()) out.push_back(c->frames());
  }
  return out;
}

void Daemon::reload() {
  (void)notifier_.notify("RELOADING=1\nMONOTONIC_USEC=" + std::to_string(monotonic_now_ns() / 1000));
  CommonOptions common = options_.common;
  common.overrides.insert(common.overrides.end(), reload_overrides_.begin(), reload_overrides_.end());
  reload_overrides_.clear();
  const ConfigLoader fresh = load_from_args(common);
  if (!fresh.ok()) {
    ++rejected_reloads_;
    for (const ConfigError& e : fresh.errors()) log_.error("reload rejected: %s", e.to_string().c_str());
    log_.error("the configuration was not reloaded; the running one stays (revision %llu)",
               static_cast<unsigned long long>(robot_->revision()));
  } else {
    Config reloaded = fresh.config();
    if (!options_.status_file.empty()) reloaded.status_file = options_.status_file;
    const runtime::ReloadOutcome out = robot_->reload(reloaded);
    if (auto st = log_sink().set_levels(reloaded.log_level); !st) log_.warn("%s", st.error().message.c_str());
    std::string pending;
    for (const std::string& k : out.restart_keys) pending += "; " + k + " changed: takes effect at restart";
    log_.info("configuration reloaded (revision %llu): tunables applied%s",
              static_cast<unsigned long long>(out.revision), pending.c_str());
  }
  (void)notifier_.notify("READY=1\nSTATUS=" + status_line());
}

int Daemon::wait(double duration_s, const std::function<void(double)>& each_sample) {
  const TimeNs watchdog = notifier_.watchdog_ns();
  // The first keep-alive half a period after READY (systemd's timer starts there), judged on what the threads
  // did since start-up: right at READY a camera may not have gone round yet.
  TimeNs next_status = monotonic_now_ns(), next_watchdog = monotonic_now_ns() + watchdog / 2,
         next_metrics = monotonic_now_ns();
  for (;;) {
    const int sig = wait_for_termination_signal(static_cast<int>(kSampleNs / kNsPerMs));
    robot_->loop().drain_log();
    if (sig == SIGINT || sig == SIGTERM) {
      log_.info("stopping on signal %d", sig);
      return sig;
    }
    if (sig == SIGHUP) reload();
    if (sig == SIGUSR1) {
      if (runtime::Recorder* r = robot_->recorder()) {
        r->mark();
        log_.info("a mark from the operator: the recorder keeps the seconds around now");
      } else {
        log_.warn("SIGUSR1: a mark, but no recorder runs (recorder.mode is off)");
      }
    }
    const TimeNs now = monotonic_now_ns();
    const double t = ns_to_s(now - robot_->t0_ns());
    if (duration_s >= 0 && t >= duration_s) return 0;
    if (each_sample) each_sample(t);
    if (now >= next_metrics) {
      next_metrics = now + s_to_ns(config_.metrics_every_s);
      write_metrics(now);
    }
    if (now >= next_status) {
      next_status += kStatusPeriodNs;
      write_status(now);
      (void)notifier_.notify("STATUS=" + status_line());
      log_sink().flush_repeats(now);
    }
    if (watchdog > 0 && now >= next_watchdog) {
      next_watchdog = now + watchdog / 2;
      // Only a daemon whose threads all make progress keeps the watchdog quiet.
      if (robot_->heartbeats_fresh()) {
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
  if (robot_) robot_->stop();
  if (devices_) devices_->stop();
}

}  // namespace followd::app
