// SPDX-License-Identifier: Apache-2.0
// The assembly of the robot.
#include "runtime/robot.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>

#include "core/json.hpp"

namespace followd::runtime {
namespace {
constexpr TimeNs kTelemetryFlushNs = 200 * kNsPerMs;  // lockstep: how often the telemetry is written out
}  // namespace

Robot::Robot(Config config, DeviceFactory& devices, RobotOptions options)
    : config_(std::move(config)),
      devices_(devices),
      options_(std::move(options)),
      clock_(options_.clock ? options_.clock : std::function<TimeNs()>(monotonic_now_ns)) {}

Robot::~Robot() {
  stop();
}

Status Robot::open_base() {
  auto port = devices_.kobuki(config_.kobuki);
  if (!port) return port.error();
  port_ = port->name;
  driver_ = std::make_unique<kobuki::KobukiDriver>(config_.kobuki, port_, std::move(port->link), clock_);
  return {};
}

Status Robot::build(TimeNs t0_ns) {
  t0_ns_ = t0_ns;
  devices_.begin(t0_ns, driver_->snapshot());
  loop_ = std::make_unique<ControlLoop>(config_, *driver_, clock_);
  if (auto st = build_i2c(); !st) return st;
  if (imu_) loop_->attach_imu(&imu_->snapshot());
  if (lidar_) loop_->attach_lidar(&lidar_->snapshot());
  open_telemetry();
  if (auto st = build_cameras(); !st) return st;
  last_camera_heartbeats_.assign(cameras_.size(), 0);
  if (auto st = open_recorder(); !st) return st;
  return {};
}

Status Robot::open_recorder() {
  const RecorderConfig& rc = config_.recorder;
  if (options_.record_path.empty() && rc.mode == RecorderMode::kOff) return {};
  RecorderOptions o;
  if (!options_.record_path.empty()) {
    o.path = options_.record_path;  // the whole run, every frame
  } else {
    o.output = rc.mode == RecorderMode::kEvents ? RecordOutput::kEvents : RecordOutput::kContinuous;
    o.dir = rc.dir.empty() ? config_.state_dir + "/recordings" : rc.dir;
    o.pre_s = rc.pre_s;
    o.post_s = rc.post_s;
    o.ring_bytes = static_cast<std::uint64_t>(rc.ring_mb * 1024 * 1024);
    o.max_file_bytes = static_cast<std::uint64_t>(rc.max_file_mb * 1024 * 1024);
    o.max_disk_bytes = static_cast<std::uint64_t>(rc.max_disk_mb * 1024 * 1024);
    // One frame in fps / frame_rate_hz per camera (the front camera's rate; 0: no frames).
    const double fps = config_.camera(CameraId::kFront).fps_hz;
    o.frame_every =
        rc.frame_rate_hz <= 0
            ? 0
            : static_cast<std::uint32_t>(std::max(1.0, std::round(fps / std::min(rc.frame_rate_hz, fps))));
  }
  o.wait_when_full = options_.record_wait;
  o.clock = clock_;
  o.camera_known = camera_known_;
  o.intrinsics = intrinsics_;
  o.base_from_camera = base_from_camera_;
  for (const KeySpec& k : config_schema()) o.config[k.path] = key_value_text(k, config_);
  recorder_ = std::make_unique<Recorder>(std::move(o));
  for (const RobotOptions::Channel& c : options_.record_channels)
    (void)recorder_->add_channel(c.topic, c.schema_name, c.schema);
  if (auto st = recorder_->open(); !st) {
    recorder_.reset();
    return st;
  }
  loop_->attach_recorder(recorder_.get());
  for (auto& c : cameras_) c->attach_recorder(recorder_.get());
  recorder_->start();
  recorder_->tap_log();
  if (!options_.record_path.empty()) {
    log_.info("recording to %s", options_.record_path.c_str());
  } else {
    log_.info("recorder: %s in %s (%.0f s before and %.0f s after each event, frames at %.1f Hz per camera)",
              rc.mode == RecorderMode::kEvents ? "events" : "continuous",
              (rc.dir.empty() ? config_.state_dir + "/recordings" : rc.dir).c_str(), rc.pre_s, rc.post_s,
              rc.frame_rate_hz);
  }
  return {};
}

void Robot::stop_recorder() {
  if (!recorder_) return;
  if (auto st = recorder_->stop(); !st) log_.error("%s", st.error().message.c_str());
  const RecorderStats s = recorder_->stats();
  log_.info(
      "recorder: %llu messages (%llu frames), %.1f MiB, %llu events, %llu files; dropped %llu ticks, "
      "%llu frames, %llu observations, %llu log lines",
      static_cast<unsigned long long>(s.messages), static_cast<unsigned long long>(s.frames),
      static_cast<double>(s.bytes) / (1024.0 * 1024.0), static_cast<unsigned long long>(s.events),
      static_cast<unsigned long long>(s.files), static_cast<unsigned long long>(s.dropped_ticks),
      static_cast<unsigned long long>(s.dropped_frames),
      static_cast<unsigned long long>(s.dropped_observations),
      static_cast<unsigned long long>(s.dropped_logs));
  recorder_.reset();
}

I2cBusThread& Robot::schedule_for(const DeviceChoice& device) {
  auto& s = schedules_[device.value];
  if (!s) s = std::make_unique<I2cBusThread>(device.is_sim() ? "followd-i2c-sim" : "followd-i2c");
  return *s;
}

Status Robot::build_i2c() {
  if (config_.imu.device.is_disabled()) {
    log_.info("imu disabled: the heading comes from the base's gyro and wheels only");
  } else {
    auto bus =
        devices_.i2c(config_.imu.device, I2cChip::kBno055, static_cast<std::uint8_t>(config_.imu.address));
    if (!bus) return bus.error();
    imu_ =
        std::make_unique<bno055::Bno055>(**bus, config_.imu, config_.state_dir + "/bno055-calibration.bin");
    schedule_for(config_.imu.device).add([this](TimeNs now) { return imu_->step(now); });
  }
  if (config_.lidar.device.is_disabled()) {
    log_.info(
        "lidar disabled: no obstacle stop from the lidar and no lidar range for the tracker (bumpers "
        "remain)");
  } else {
    auto bus = devices_.i2c(config_.lidar.device, I2cChip::kLidarLite,
                            static_cast<std::uint8_t>(config_.lidar.address));
    if (!bus) return bus.error();
    lidar_ = std::make_unique<lidarlite::LidarLite>(**bus, config_.lidar);
    schedule_for(config_.lidar.device).add([this](TimeNs now) { return lidar_->step(now); });
  }
  return {};
}

Status Robot::build_cameras() {
  for (const CameraId id : kCameraIds) {
    const CameraConfig& cam = config_.camera(id);
    if (cam.device.is_disabled()) continue;
    auto intrinsics = camera_intrinsics(id, cam);
    if (!intrinsics) return intrinsics.error();
    // Where it sits on the base, for the recorder's transforms.
    camera_known_[static_cast<std::size_t>(id)] = true;
    intrinsics_[static_cast<std::size_t>(id)] = *intrinsics;
    base_from_camera_[static_cast<std::size_t>(id)] =
        perception::CameraModel(*intrinsics, cam).base_from_camera();
    auto unit = devices_.camera(id, config_, *intrinsics, *loop_);
    if (!unit) return unit.error();
    cameras_.push_back(std::move(*unit));
  }
  return {};
}

void Robot::open_telemetry() {
  if (!config_.telemetry.enabled) return;
  const TelemetryOptions t = telemetry_options(config_.telemetry, options_.telemetry_path.empty()
                                                                      ? config_.state_dir + "/telemetry.jsonl"
                                                                      : options_.telemetry_path);
  telemetry_ = std::make_unique<TelemetryLog>(t);
  if (auto st = telemetry_->open(t0_ns_); !st) {
    // The robot follows without it; the journal says why.
    log_.warn("%s; running without telemetry", st.error().message.c_str());
    telemetry_.reset();
    return;
  }
  loop_->attach_telemetry(telemetry_.get());
  log_.info("telemetry: %s (rotates at %.1f MiB, %lld files)", t.path.c_str(), config_.telemetry.max_file_mb,
            static_cast<long long>(config_.telemetry.files));
}

void Robot::start() {
  for (auto& [name, schedule] : schedules_) schedule->start();
  if (telemetry_) telemetry_->start();
  loop_->start();
  for (auto& c : cameras_) c->start();
}

void Robot::stop() {
  if (stopped_) return;
  stopped_ = true;
  for (auto& c : cameras_) c->stop();
  if (loop_) {
    loop_->stop();
    loop_->drain_log();
  }
  if (telemetry_) telemetry_->stop();
  for (auto& [name, schedule] : schedules_) schedule->stop();
  if (driver_) driver_->stop();  // writes zero velocity, then closes the port
  stop_recorder();
  devices_.stop();
}

void Robot::service_base(TimeNs now_ns) {
  devices_.service(now_ns);
  driver_->service(0);
  devices_.service(now_ns);
}

void Robot::begin_stepping(TimeNs now_ns) {
  period_ns_ = static_cast<TimeNs>(1e9 / config_.control.rate_hz);
  loop_->begin(now_ns);
  next_tick_ns_ = now_ns + period_ns_;
  last_tick_ns_ = now_ns;
  next_flush_ns_ = now_ns + kTelemetryFlushNs;
}

void Robot::step(TimeNs now_ns) {
  devices_.service(now_ns);
  driver_->service(0);
  for (auto& [name, schedule] : schedules_) schedule->service(now_ns);
  for (auto& c : cameras_) c->service(now_ns);
  if (now_ns >= next_tick_ns_) {
    loop_->step({now_ns, now_ns - last_tick_ns_, 0});
    last_tick_ns_ = now_ns;
    next_tick_ns_ += period_ns_;
    driver_->service(0);       // the command goes out...
    devices_.service(now_ns);  // ...and the base has it before it moves on
  }
  if (now_ns >= next_flush_ns_) {
    next_flush_ns_ += kTelemetryFlushNs;
    if (telemetry_) telemetry_->flush();
    loop_->drain_log();
  }
}

void Robot::finish(TimeNs now_ns) {
  driver_->close();  // zero velocity on the wire
  devices_.service(now_ns);
  loop_->drain_log();
  if (telemetry_) telemetry_->stop();
  stop_recorder();
}

ReloadOutcome Robot::reload(const Config& fresh) {
  ReloadOutcome out;
  out.restart_keys = restart_keys_changed(config_, fresh);
  apply_tunables(fresh, config_);
  out.revision = ++revision_;
  loop_->publish(tunables_of(config_, revision_));
  restart_pending_ = out.restart_keys;
  return out;
}

bool Robot::heartbeats_fresh() {
  bool fresh = true;
  const std::uint64_t ticks = loop_->stats().ticks;
  fresh &= ticks != last_ticks_;
  last_ticks_ = ticks;
  const std::uint64_t wakeups = driver_->wakeups();
  fresh &= wakeups != last_kobuki_wakeups_;
  last_kobuki_wakeups_ = wakeups;
  for (std::size_t k = 0; k < cameras_.size(); ++k) {
    const std::uint64_t f = cameras_[k]->heartbeats();
    fresh &= f != last_camera_heartbeats_[k];
    last_camera_heartbeats_[k] = f;
  }
  return fresh;
}

std::string Robot::status_json(TimeNs now_ns) const {
  const TickRecord rec = loop_->records().load();
  const kobuki::KobukiSnapshot base = driver_->latest();
  const LoopStats stats = loop_->stats();
  auto ms = [](TimeNs ns) { return static_cast<double>(ns) / 1e6; };
  JsonWriter j(4);
  j.begin_object()
      .field("uptime_s", ns_to_s(now_ns - t0_ns_))
      .field("state", control::follower_state_name(rec.state));
  j.key("target")
      .begin_object()
      .field("tracked", rec.estimate.valid())
      .field("range_m", rec.estimate.range_m);
  j.field("bearing_rad", rec.estimate.bearing_rad).field("confidence", rec.estimate.confidence).end_object();
  j.key("command").begin_object().field("v_mps", rec.command.v_mps).field("w_radps", rec.command.w_radps);
  j.end_object().field("safety", control::safety_reason_text(rec.safety_reasons));
  j.key("config")
      .begin_object()
      .field("revision", revision_)
      .field("applied_revision", loop_->applied_revision());
  j.key("restart_pending").begin_array();
  for (const std::string& k : restart_pending_) j.value(k + " changed: takes effect at restart");
  j.end_array().end_object();
  j.key("kobuki")
      .begin_object()
      .field("link", kobuki::link_state_name(base.link))
      .field("battery_v", base.battery_v);
  j.field("packets", base.packets).field("checksum_errors", base.checksum_errors);
  j.field("reconnects", base.reconnects).end_object();
  j.key("cameras").begin_array();
  for (const auto& c : cameras_) {
    const CameraStats cs = c->stats();
    j.begin_object().field("camera", camera_key_name(c->id())).field("frames", c->frames());
    j.field("detections", cs.detections).field("tracked", cs.tracked).field("idle", cs.idle);
    j.field("skipped", cs.skipped).field("corrupt", cs.corrupt).field("stalls", cs.stalls);
    j.field("reopens", cs.reopens).end_object();
  }
  j.end_array();
  j.key("loop").begin_object().field("ticks", stats.ticks).field("missed_periods", stats.missed_periods);
  j.field("max_tick_ms", ms(stats.max_tick_ns)).field("jitter_p50_ms", ms(stats.jitter.percentile(0.5)));
  j.field("jitter_p99_ms", ms(stats.jitter.percentile(0.99))).field("jitter_max_ms", ms(stats.jitter.max()));
  j.field("tick_p99_ms", ms(stats.duration.percentile(0.99)));
  j.field("latency_p50_ms", ms(stats.latency.percentile(0.5)));
  j.field("latency_p99_ms", ms(stats.latency.percentile(0.99))).field("observations", stats.observations);
  j.field("dropped_observations", loop_->detections().dropped());
  j.field("dropped_log_lines", loop_->dropped_log_lines()).end_object();
  j.field("pid", static_cast<std::int64_t>(::getpid()));
  j.key("recorder");
  if (recorder_) {
    const RecorderStats r = recorder_->stats();
    j.begin_object()
        .field("mode", options_.record_path.empty()
                           ? recorder_mode_names()[static_cast<std::size_t>(config_.recorder.mode)]
                           : std::string("whole run"))
        .field("file", recorder_->current_file())
        .field("messages", r.messages)
        .field("events", r.events)
        .field("files", r.files)
        .field("ring_bytes", r.ring_bytes)
        .field("dropped_ticks", r.dropped_ticks)
        .field("dropped_frames", r.dropped_frames)
        .field("dropped_observations", r.dropped_observations)
        .field("dropped_logs", r.dropped_logs)
        .end_object();
  } else {
    j.null();
  }
  j.key("telemetry");
  if (telemetry_) {
    j.begin_object().field("lines", telemetry_->written_lines()).field("dropped", telemetry_->dropped());
    j.field("rotations", telemetry_->rotations()).end_object();
  } else {
    j.null();
  }
  j.end_object();
  return j.take() + "\n";
}

namespace {
// One series: its help and type once, then its samples.
class Prom {
 public:
  void family(const char* name, const char* type, const char* help) {
    out_ += "# HELP followd_";
    out_ += name;
    out_ += ' ';
    out_ += help;
    out_ += "\n# TYPE followd_";
    out_ += name;
    out_ += ' ';
    out_ += type;
    out_ += '\n';
  }
  void sample(const char* name, double v, const std::string& labels = {}) {
    char num[48];
    std::snprintf(num, sizeof num, "%.9g", std::isfinite(v) ? v : 0.0);
    out_ += "followd_";
    out_ += name;
    if (!labels.empty()) out_ += "{" + labels + "}";
    out_ += ' ';
    out_ += num;
    out_ += '\n';
  }
  void one(const char* name, const char* type, const char* help, double v) {
    family(name, type, help);
    sample(name, v);
  }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

std::string label(const char* key, const std::string& value) {
  return std::string(key) + "=\"" + value + "\"";
}
}  // namespace

std::string Robot::metrics_text(TimeNs now_ns) const {
  const TickRecord rec = loop_->records().load();
  const kobuki::KobukiSnapshot base = driver_->latest();
  const LoopStats stats = loop_->stats();
  Prom p;
  p.one("up", "gauge", "1 while the daemon runs", 1);
  p.one("uptime_seconds", "gauge", "since the robot was built", ns_to_s(now_ns - t0_ns_));
  p.family("state", "gauge", "the follower's state, 1 for the current one");
  for (int i = 0; i <= static_cast<int>(control::FollowerState::kSafetyStop); ++i) {
    const auto st = static_cast<control::FollowerState>(i);
    p.sample("state", st == rec.state ? 1 : 0, label("state", control::follower_state_name(st)));
  }
  p.one("tracked", "gauge", "1 while the person is tracked", rec.estimate.valid() ? 1 : 0);
  p.one("target_range_meters", "gauge", "the person's range (0 when not tracked)",
        rec.estimate.valid() ? rec.estimate.range_m : 0);
  p.one("tracks", "gauge", "people tracked, the person among them", rec.tracks.count);
  p.one("identity_switches_total", "counter", "times the followed track changed",
        static_cast<double>(rec.identity_switches));
  p.family("safety_stop", "gauge", "1 for each safety reason holding the robot now");
  for (std::uint32_t bit = 1; bit != 0 && bit <= control::kContactSide; bit <<= 1) {
    p.sample("safety_stop", (rec.safety_reasons & bit) ? 1 : 0,
             label("reason", control::safety_reason_text(bit)));
  }
  p.one("config_revision", "gauge", "the config's revision (one more per accepted reload)",
        static_cast<double>(revision_));
  p.one("kobuki_link_up", "gauge", "1 while the base's link is up",
        base.link == kobuki::LinkState::kUp ? 1 : 0);
  p.one("battery_volts", "gauge", "the base's battery", base.battery_v);
  p.one("battery_percent", "gauge", "the base's battery, as kobuki_core computes it", base.battery_percent);
  p.family("device_faults_total", "counter", "faults each device's driver met");
  p.sample("device_faults_total", static_cast<double>(base.checksum_errors),
           label("device", "kobuki") + ",kind=\"checksum\"");
  p.sample("device_faults_total", static_cast<double>(base.malformed),
           label("device", "kobuki") + ",kind=\"malformed\"");
  p.sample("device_faults_total", static_cast<double>(base.reconnects),
           label("device", "kobuki") + ",kind=\"reconnect\"");
  if (imu_) {
    const bno055::ImuSnapshot imu = imu_->snapshot().load();
    p.sample("device_faults_total", static_cast<double>(imu.failures),
             label("device", "imu") + ",kind=\"failure\"");
    p.sample("device_faults_total", static_cast<double>(imu.reinits),
             label("device", "imu") + ",kind=\"reinit\"");
  }
  if (lidar_) {
    const lidarlite::LidarSnapshot l = lidar_->snapshot().load();
    p.sample("device_faults_total", static_cast<double>(l.failures),
             label("device", "lidar") + ",kind=\"failure\"");
    p.sample("device_faults_total", static_cast<double>(l.timeouts),
             label("device", "lidar") + ",kind=\"timeout\"");
  }
  p.family("camera_frames_total", "counter", "frames each camera delivered");
  for (const auto& c : cameras_)
    p.sample("camera_frames_total", static_cast<double>(c->frames()),
             label("camera", camera_key_name(c->id())));
  p.family("camera_faults_total", "counter", "corrupt frames, stalls and reopens of each camera");
  for (const auto& c : cameras_) {
    const CameraStats cs = c->stats();
    const std::string cam = label("camera", camera_key_name(c->id()));
    p.sample("camera_faults_total", static_cast<double>(cs.corrupt), cam + ",kind=\"corrupt\"");
    p.sample("camera_faults_total", static_cast<double>(cs.stalls), cam + ",kind=\"stall\"");
    p.sample("camera_faults_total", static_cast<double>(cs.reopens), cam + ",kind=\"reopen\"");
  }
  p.family("dropped_total", "counter", "records dropped where a queue was full");
  p.sample("dropped_total", static_cast<double>(loop_->detections().dropped()), label("queue", "detections"));
  p.sample("dropped_total", static_cast<double>(loop_->dropped_log_lines()), label("queue", "log"));
  if (telemetry_)
    p.sample("dropped_total", static_cast<double>(telemetry_->dropped()), label("queue", "telemetry"));
  p.one("loop_ticks_total", "counter", "control ticks", static_cast<double>(stats.ticks));
  p.one("loop_missed_periods_total", "counter", "control periods missed",
        static_cast<double>(stats.missed_periods));
  p.family("loop_jitter_seconds", "gauge", "the control loop's period jitter");
  p.sample("loop_jitter_seconds", ns_to_s(stats.jitter.percentile(0.5)), "quantile=\"0.5\"");
  p.sample("loop_jitter_seconds", ns_to_s(stats.jitter.percentile(0.99)), "quantile=\"0.99\"");
  p.sample("loop_jitter_seconds", ns_to_s(stats.jitter.max()), "quantile=\"1\"");
  p.one("loop_max_tick_seconds", "gauge", "the longest control tick", ns_to_s(stats.max_tick_ns));
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  p.one("cpu_seconds_total", "counter", "the process's CPU time",
        static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
            static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) / 1e6);
  long pages = 0, resident = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  p.one("resident_memory_bytes", "gauge", "the process's resident memory",
        static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE)));
  p.family("recorder_mode", "gauge", "the flight recorder's mode, 1 for the current one");
  const auto mode = recorder_ ? config_.recorder.mode : RecorderMode::kOff;
  for (std::size_t i = 0; i < recorder_mode_names().size(); ++i) {
    p.sample("recorder_mode", static_cast<std::size_t>(mode) == i ? 1 : 0,
             label("mode", recorder_mode_names()[i]));
  }
  if (recorder_) {
    const RecorderStats r = recorder_->stats();
    p.one("recorder_messages_total", "counter", "messages recorded", static_cast<double>(r.messages));
    p.one("recorder_events_total", "counter", "events the recorder saw", static_cast<double>(r.events));
    p.one("recorder_files_total", "counter", "recording files closed", static_cast<double>(r.files));
    p.family("recorder_dropped_total", "counter", "records the recorder had no room for");
    p.sample("recorder_dropped_total", static_cast<double>(r.dropped_ticks), label("what", "ticks"));
    p.sample("recorder_dropped_total", static_cast<double>(r.dropped_frames), label("what", "frames"));
    p.sample("recorder_dropped_total", static_cast<double>(r.dropped_observations),
             label("what", "observations"));
    p.sample("recorder_dropped_total", static_cast<double>(r.dropped_logs), label("what", "log"));
  }
  return p.take();
}

}  // namespace followd::runtime
