// SPDX-License-Identifier: Apache-2.0
// The flight recorder.
#include "runtime/recorder.hpp"

#include <pthread.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "control/safety.hpp"
#include "core/json.hpp"
#include "record/foxglove.hpp"
#include "runtime/record_json.hpp"
#include "runtime/telemetry.hpp"

namespace followd::runtime {
namespace {

constexpr TimeNs kStaticTfEveryNs = kNsPerSecond;  // the cameras' mounts, again each second
constexpr auto kIdleWait = std::chrono::milliseconds(5);
constexpr auto kFullWait = std::chrono::microseconds(200);

const char* const kFollowedSchema = R"({"title":"followd.Tick","type":"object"})";
const char* const kObservationSchema = R"({"title":"followd.Observation","type":"object"})";
const char* const kKobukiSchema = R"({"title":"followd.KobukiFeedback","type":"object"})";
const char* const kImuSchema = R"({"title":"followd.Imu","type":"object"})";
const char* const kLidarSchema = R"({"title":"followd.Lidar","type":"object"})";
const char* const kReplayTickSchema = R"({"title":"followd.ReplayTick","type":"object"})";
const char* const kReplayFrameSchema = R"({"title":"followd.ReplayFrame","type":"object"})";

record::LogLevel foxglove_level(LogLevel l) {
  switch (l) {
    case LogLevel::kError:
      return record::LogLevel::kError;
    case LogLevel::kWarn:
      return record::LogLevel::kWarning;
    case LogLevel::kInfo:
      return record::LogLevel::kInfo;
    case LogLevel::kDebug:
    case LogLevel::kTrace:
      return record::LogLevel::kDebug;
  }
  return record::LogLevel::kInfo;
}

void copy_text(char* out, std::size_t capacity, std::string_view text) {
  const std::size_t n = std::min(capacity - 1, text.size());
  std::memcpy(out, text.data(), n);
  out[n] = '\0';
}

}  // namespace

Recorder::Recorder(RecorderOptions options) : options_(std::move(options)) {
  options_.frame_slots = std::clamp<std::size_t>(options_.frame_slots, 1, 32);
  options_.frame_every = std::max<std::uint32_t>(1, options_.frame_every);
  slots_.resize(options_.frame_slots);
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    slots_[i].resize(options_.frame_bytes);
    (void)free_slots_.push(static_cast<std::uint32_t>(i));
  }
}

Recorder::~Recorder() {
  (void)stop();
}

int Recorder::add_channel(const std::string& topic, const std::string& schema_name,
                          const std::string& schema_json) {
  if (added_.size() >= kMaxAdded) return -1;
  added_.push_back({topic, schema_name, schema_json});
  return static_cast<int>(added_.size()) - 1;
}

Status Recorder::open() {
  if (options_.output == RecordOutput::kWhole) {
    std::error_code ec;
    const std::filesystem::path dir = std::filesystem::path(options_.path).parent_path();
    if (!dir.empty()) std::filesystem::create_directories(dir, ec);
    return open_file(options_.path);
  }
  std::error_code ec;
  std::filesystem::create_directories(options_.dir, ec);
  if (ec || ::access(options_.dir.c_str(), W_OK) != 0) {
    return Error{Errc::kIo, options_.dir + ": the recordings' directory cannot be written" +
                                (ec ? ": " + ec.message() : std::string())};
  }
  if (options_.output == RecordOutput::kContinuous) {
    prune_disk();
    return open_file((std::filesystem::path(options_.dir) / file_name("recording")).string());
  }
  return {};
}

Status Recorder::open_file(const std::string& path) {
  if (auto st = file_.open(path + ".part", options_.chunk_bytes); !st) return st;
  const std::uint16_t tf = file_.add_schema("foxglove.FrameTransforms", record::schema::kFrameTransforms);
  const std::uint16_t image = file_.add_schema("foxglove.CompressedImage", record::schema::kCompressedImage);
  const std::uint16_t scene = file_.add_schema("foxglove.SceneUpdate", record::schema::kSceneUpdate);
  const std::uint16_t log = file_.add_schema("foxglove.Log", record::schema::kLog);
  // The records name their channels by followd's own numbers (ch_), each file by its own ids: the ring's
  // records were made before the file they go to.
  auto add = [&](std::uint16_t logical, const char* topic, std::uint16_t schema) {
    file_channel_[logical] = file_.add_channel(topic, schema);
  };
  add(ch_.tf, "/tf", tf);
  add(ch_.camera[0], "/camera/front", image);
  add(ch_.camera[1], "/camera/rear", image);
  add(ch_.tracks, "/tracks", scene);
  add(ch_.log, "/log", log);
  add(ch_.follow, "/follow", file_.add_schema("followd.Tick", kFollowedSchema));
  add(ch_.detections, "/detections", file_.add_schema("followd.Observation", kObservationSchema));
  add(ch_.kobuki, "/kobuki", file_.add_schema("followd.KobukiFeedback", kKobukiSchema));
  add(ch_.imu, "/imu", file_.add_schema("followd.Imu", kImuSchema));
  add(ch_.lidar, "/lidar", file_.add_schema("followd.Lidar", kLidarSchema));
  const std::uint16_t annotations =
      file_.add_schema("foxglove.ImageAnnotations", record::schema::kImageAnnotations);
  add(ch_.annotations[0], "/camera/front/annotations", annotations);
  add(ch_.annotations[1], "/camera/rear/annotations", annotations);
  add(ch_.replay_tick, "/replay/tick", file_.add_schema("followd.ReplayTick", kReplayTickSchema));
  add(ch_.replay_frame, "/replay/frame", file_.add_schema("followd.ReplayFrame", kReplayFrameSchema));
  for (std::size_t i = 0; i < added_.size(); ++i) {
    const Added& a = added_[i];
    file_channel_[kFirstAdded + i] = file_.add_channel(a.topic, file_.add_schema(a.schema_name, a.schema));
  }
  if (!options_.config.empty()) {
    if (auto st = file_.metadata("config", options_.config); !st) return st;
  }
  std::map<std::string, std::string> lenses;
  for (const CameraId id : kCameraIds) {
    const auto c = static_cast<std::size_t>(id);
    if (options_.camera_known[c])
      perception::intrinsics_to_entries(options_.intrinsics[c], camera_key_name(id), lenses);
  }
  if (!lenses.empty()) {
    if (auto st = file_.metadata("intrinsics", lenses); !st) return st;
  }
  std::lock_guard lock(file_mutex_);
  current_file_ = path;
  return {};
}

void Recorder::close_file() {
  if (!file_.is_open()) return;
  const std::string path = current_file();
  Status st = file_.close();
  if (st) {
    std::error_code ec;
    std::filesystem::rename(path + ".part", path, ec);
    if (ec) st = Error{Errc::kIo, path + ": cannot rename the recording into place: " + ec.message()};
  }
  if (failed_) failed_ = st;  // the first error stands
  if (st) files_.fetch_add(1, std::memory_order_relaxed);
  // Around events and in turns, the next file starts afresh after an error (a full disk may have room again).
  if (options_.output != RecordOutput::kWhole) failed_ = {};
  std::lock_guard lock(file_mutex_);
  current_file_.clear();
}

std::string Recorder::current_file() const {
  std::lock_guard lock(file_mutex_);
  return current_file_;
}

std::string Recorder::file_name(const std::string& kind) const {
  // UTC wall time, and a count so that two files of one second differ.
  static std::atomic<unsigned> serial{0};
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char name[96];
  std::snprintf(name, sizeof name, "%s-%04d%02d%02dT%02d%02d%02dZ-%03u.mcap", kind.c_str(), tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, serial++ % 1000);
  return name;
}

void Recorder::prune_disk() {
  // The closed recordings stay under the budget less one file, so that the one being written fits too.
  namespace fs = std::filesystem;
  std::error_code ec;
  std::vector<std::pair<fs::file_time_type, fs::path>> files;
  std::uint64_t total = 0;
  const std::string open = current_file();
  for (const auto& e : fs::directory_iterator(options_.dir, ec)) {
    const std::string name = e.path().filename().string();
    if (!e.is_regular_file(ec) || !(name.ends_with(".mcap") || name.ends_with(".mcap.part"))) continue;
    if (!open.empty() && (e.path() == fs::path(open + ".part") || e.path() == fs::path(open))) continue;
    total += e.file_size(ec);
    files.emplace_back(e.last_write_time(ec), e.path());
  }
  std::sort(files.begin(), files.end());
  const std::uint64_t budget = options_.max_disk_bytes > options_.max_file_bytes
                                   ? options_.max_disk_bytes - options_.max_file_bytes
                                   : 0;
  for (const auto& [when, path] : files) {
    if (total <= budget) break;
    const std::uint64_t size = fs::file_size(path, ec);
    if (fs::remove(path, ec)) total -= std::min(total, size);
  }
}

void Recorder::start() {
  // (Around events no file is open until the first event.)
  if ((!file_.is_open() && options_.output == RecordOutput::kWhole) || running_.exchange(true)) return;
  thread_ = std::thread([this] {
    pthread_setname_np(pthread_self(), "followd-record");
    run();
  });
}

void Recorder::tap_log() {
  if (tapped_.exchange(true)) return;
  log_sink().set_tap(&Recorder::on_log, this);
}

Status Recorder::stop() {
  if (tapped_.exchange(false)) log_sink().set_tap(nullptr, nullptr);
  if (running_.exchange(false)) thread_.join();
  while (drain()) {
  }
  close_file();
  return failed_;
}

template <class Q, class T>
bool Recorder::put(Q& queue, const T& item) {
  if (!running_.load(std::memory_order_relaxed)) return false;
  while (!queue.push(item)) {
    if (!options_.wait_when_full || !running_.load(std::memory_order_relaxed)) return false;
    std::this_thread::sleep_for(kFullWait);
  }
  return true;
}

void Recorder::tick(const TickSnapshot& s) {
  if (!put(ticks_, s)) dropped_ticks_.fetch_add(1, std::memory_order_relaxed);
}

void Recorder::observation(const TargetObservation& obs) {
  if (!put(observations_, obs)) dropped_obs_.fetch_add(1, std::memory_order_relaxed);
}

void Recorder::frame(CameraId camera, TimeNs stamp_ns, std::uint64_t sequence, FrameBytes layout, int width,
                     int height, const std::uint8_t* data, std::size_t size) {
  const auto c = static_cast<std::size_t>(camera);
  if (options_.frame_every == 0 || c >= frame_count_.size() || frame_count_[c]++ % options_.frame_every != 0)
    return;
  if (!running_.load(std::memory_order_relaxed) || data == nullptr || size == 0 ||
      size > options_.frame_bytes) {
    dropped_frames_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  std::uint32_t slot = 0;
  while (!free_slots_.pop(slot)) {
    if (!options_.wait_when_full || !running_.load(std::memory_order_relaxed)) {
      dropped_frames_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    std::this_thread::sleep_for(kFullWait);
  }
  std::memcpy(slots_[slot].data(), data, size);
  const FrameRef ref{slot, camera, layout, stamp_ns, sequence, width, height, size};
  if (!put(frames_, ref)) {
    (void)free_slots_.push(slot);
    dropped_frames_.fetch_add(1, std::memory_order_relaxed);
  }
}

void Recorder::detections(CameraId camera, TimeNs stamp_ns, const FrameDetections& found) {
  // With the frames it goes with (one in frame_every; the frame() call before counted it).
  const auto c = static_cast<std::size_t>(camera);
  if (options_.frame_every == 0 || c >= frame_count_.size() ||
      (frame_count_[c] - 1) % options_.frame_every != 0)
    return;
  if (!put(found_, Found{camera, stamp_ns, found})) dropped_obs_.fetch_add(1, std::memory_order_relaxed);
}

void Recorder::on_log(void* self, std::string_view component, LogLevel level, std::string_view text,
                      TimeNs now_ns) {
  auto* r = static_cast<Recorder*>(self);
  LogLine l{};
  // On the robot's clock, as every other record (a component may log on another).
  l.stamp_ns = r->options_.clock ? r->options_.clock() : now_ns;
  l.level = static_cast<std::uint8_t>(foxglove_level(level));
  copy_text(l.component, sizeof l.component, component);
  copy_text(l.text, sizeof l.text, text);
  // Never waits: a line logged while the recorder waits for room would wait on itself.
  if (!r->running_.load(std::memory_order_relaxed) || !r->logs_.push(l))
    r->dropped_logs_.fetch_add(1, std::memory_order_relaxed);
}

void Recorder::publish(int channel, TimeNs stamp_ns, std::string json) {
  if (channel < 0 || static_cast<std::size_t>(channel) >= added_.size()) return;
  std::lock_guard lock(extra_mutex_);
  extra_.push_back({channel, stamp_ns, std::move(json)});
}

RecorderStats Recorder::stats() const {
  RecorderStats s;
  s.messages = messages_.load(std::memory_order_relaxed);
  s.frames = frames_written_.load(std::memory_order_relaxed);
  s.bytes = bytes_.load(std::memory_order_relaxed);
  s.dropped_ticks = dropped_ticks_.load(std::memory_order_relaxed);
  s.dropped_frames = dropped_frames_.load(std::memory_order_relaxed);
  s.dropped_observations = dropped_obs_.load(std::memory_order_relaxed);
  s.dropped_logs = dropped_logs_.load(std::memory_order_relaxed);
  s.events = events_.load(std::memory_order_relaxed);
  s.files = files_.load(std::memory_order_relaxed);
  s.ring_bytes = ring_bytes_.load(std::memory_order_relaxed);
  return s;
}

void Recorder::run() {
  while (running_.load(std::memory_order_relaxed)) {
    if (!drain()) std::this_thread::sleep_for(kIdleWait);
  }
}

bool Recorder::drain() {
  bool any = false;
  if (mark_.exchange(false, std::memory_order_relaxed)) event(newest_ns_, "a mark from the operator");
  // Each queue in turn, a bounded batch from each, so that no channel starves another.
  for (int i = 0; i < 64; ++i) {
    TickSnapshot s;
    if (!ticks_.pop(s)) break;
    write_tick(s);
    any = true;
  }
  for (int i = 0; i < 256; ++i) {
    TargetObservation o;
    if (!observations_.pop(o)) break;
    write_observation(o);
    any = true;
  }
  for (int i = 0; i < 8; ++i) {
    FrameRef f;
    if (!frames_.pop(f)) break;
    write_frame(f);
    (void)free_slots_.push(f.slot);
    any = true;
  }
  for (int i = 0; i < 64; ++i) {
    Found f;
    if (!found_.pop(f)) break;
    write_detections(f);
    any = true;
  }
  for (int i = 0; i < 64; ++i) {
    LogLine l;
    if (!logs_.pop(l)) break;
    write_log(l);
    any = true;
  }
  std::deque<Extra> extra;
  {
    std::lock_guard lock(extra_mutex_);
    extra.swap(extra_);
  }
  for (const Extra& e : extra) {
    emit(static_cast<std::uint16_t>(kFirstAdded + static_cast<std::size_t>(e.channel)), e.stamp_ns, e.json);
    any = true;
  }
  return any;
}

void Recorder::write(std::uint16_t channel, TimeNs stamp_ns, const std::string& json) {
  if (!failed_ || !file_.is_open() || channel >= file_channel_.size())
    return;  // after an error, nothing more
  if (auto st = file_.write(file_channel_[channel], stamp_ns, json); !st) {
    failed_ = st;
    return;
  }
  messages_.fetch_add(1, std::memory_order_relaxed);
  bytes_.fetch_add(json.size(), std::memory_order_relaxed);
}

void Recorder::emit(std::uint16_t channel, TimeNs stamp_ns, std::string json) {
  newest_ns_ = std::max(newest_ns_, stamp_ns);
  switch (options_.output) {
    case RecordOutput::kWhole:
      write(channel, stamp_ns, json);
      return;
    case RecordOutput::kContinuous:
      if (!file_.is_open()) {
        if (auto st = open_file((std::filesystem::path(options_.dir) / file_name("recording")).string());
            !st) {
          failed_ = st;
          return;
        }
      }
      write(channel, stamp_ns, json);
      if (file_.bytes_written() >= options_.max_file_bytes) {
        close_file();
        prune_disk();
      }
      return;
    case RecordOutput::kEvents: {
      if (file_.is_open()) {
        write(channel, stamp_ns, json);
        if (newest_ns_ > event_until_ns_) close_file();
      }
      // The last pre_s seconds, within the ring's bytes.
      ring_held_ += json.size();
      ring_.push_back({channel, stamp_ns, std::move(json)});
      const TimeNs keep_ns = newest_ns_ - static_cast<TimeNs>(options_.pre_s * 1e9);
      while (!ring_.empty() && (ring_held_ > options_.ring_bytes || ring_.front().stamp_ns < keep_ns)) {
        ring_held_ -= ring_.front().json.size();
        ring_.pop_front();
      }
      ring_bytes_.store(ring_held_, std::memory_order_relaxed);
      return;
    }
  }
}

void Recorder::event(TimeNs stamp_ns, const std::string& what) {
  events_.fetch_add(1, std::memory_order_relaxed);
  const std::map<std::string, std::string> entry = {{"what", what}, {"t_ns", std::to_string(stamp_ns)}};
  if (options_.output == RecordOutput::kEvents) {
    event_until_ns_ = std::max(event_until_ns_, stamp_ns + static_cast<TimeNs>(options_.post_s * 1e9));
    if (!file_.is_open()) {
      const std::string path = (std::filesystem::path(options_.dir) / file_name("event")).string();
      if (auto st = open_file(path); !st) {
        log_.error("%s", st.error().message.c_str());
        return;
      }
      log_.info("recording %s: %s, from %.1f s before", path.c_str(), what.c_str(), options_.pre_s);
      // What the ring holds from pre_s before on.
      const TimeNs from_ns = stamp_ns - static_cast<TimeNs>(options_.pre_s * 1e9);
      for (const Held& h : ring_) {
        if (h.stamp_ns >= from_ns) write(h.channel, h.stamp_ns, h.json);
      }
    }
  }
  if (file_.is_open()) (void)file_.metadata("event", entry);
}

void Recorder::write_tick(const TickSnapshot& s) {
  const TimeNs t = s.tick.now_ns;
  // Events: the person lost, the search given up, a safety stop for anything but the person's absence.
  if (s.tick.state != last_state_) {
    if (s.tick.state == control::FollowerState::kSearch &&
        (last_state_ == control::FollowerState::kFollow || last_state_ == control::FollowerState::kHold))
      event(t, "the person was lost");
    if (s.tick.state == control::FollowerState::kLost) event(t, "the search was given up");
    last_state_ = s.tick.state;
  }
  constexpr std::uint32_t kEventReasons = control::kBumper | control::kCliff | control::kWheelDrop |
                                          control::kObstacle | control::kLinkDown | control::kImuLost |
                                          control::kCameraLost | control::kOverrun | control::kBatteryLow |
                                          control::kBadCommand;
  const std::uint32_t fresh = s.tick.safety_reasons & ~last_reasons_ & kEventReasons;
  if (fresh != 0) event(t, std::string("safety stop: ") + control::safety_reason_text(fresh));
  last_reasons_ = s.tick.safety_reasons;
  // Where the robot is (odometry), and where its cameras are on it.
  JsonWriter w(9, 0, true);
  w.begin_object().key("transforms").begin_array();
  const double yaw = s.in.base.pose.yaw_rad;
  record::write_transform(w, t, "odom", "base_link", s.in.base.pose.x_m, s.in.base.pose.y_m, 0, 0, 0,
                          std::sin(yaw / 2), std::cos(yaw / 2));
  if (last_static_tf_ns_ < 0 || t - last_static_tf_ns_ >= kStaticTfEveryNs) {
    last_static_tf_ns_ = t;
    for (std::size_t c = 0; c < 2; ++c) {
      if (!options_.camera_known[c]) continue;
      const Eigen::Isometry3d& m = options_.base_from_camera[c];
      const Eigen::Quaterniond q(m.linear());
      record::write_transform(w, t, "base_link", c == 0 ? "camera_front" : "camera_rear", m.translation().x(),
                              m.translation().y(), m.translation().z(), q.x(), q.y(), q.z(), q.w());
    }
  }
  w.end_array().end_object();
  emit(ch_.tf, t, w.str());
  // The tick as the telemetry has it.
  const TelemetryRecord rec{s.tick, s.in.base.pose.x_m, s.in.base.pose.y_m, s.in.base.pose.yaw_rad};
  emit(ch_.follow, t, telemetry_line(rec, 0));
  // Everyone tracked, where the robot sees them.
  JsonWriter scene(6, 0, true);
  scene.begin_object().key("deletions").begin_array().end_array().key("entities").begin_array();
  {
    record::SceneEntityWriter e(scene, t, "base_link", "tracks", 0.2);
    for (std::size_t i = 0; i < s.tick.tracks.count; ++i) {
      const tracking::PersonTrack& p = s.tick.tracks.tracks[i];
      const record::Rgba colour =
          p.followed ? record::Rgba{0.1, 0.45, 0.8, 0.9} : record::Rgba{0.5, 0.25, 0.5, 0.8};
      e.sphere(p.x_m, p.y_m, 1.1, std::max(0.1, 2.0 * static_cast<double>(p.sigma_m)), colour);
      char label[32];
      std::snprintf(label, sizeof label, "#%u%s", static_cast<unsigned>(p.id), p.followed ? " followed" : "");
      e.text(p.x_m, p.y_m, 1.5, label, 14, colour);
    }
    e.close();
  }
  scene.end_array().end_object();
  emit(ch_.tracks, t, scene.str());
  // The devices' readings, each once.
  if (s.in.base.stamp_ns != last_base_ns_) {
    last_base_ns_ = s.in.base.stamp_ns;
    JsonWriter k(6, 0, true);
    k.begin_object().key("timestamp");
    record::write_time(k, s.in.base.stamp_ns);
    k.field("link", kobuki::link_state_name(s.in.base.link))
        .field("x_m", s.in.base.pose.x_m)
        .field("y_m", s.in.base.pose.y_m)
        .field("yaw_rad", s.in.base.pose.yaw_rad)
        .field("v_mps", s.in.base.v_mps)
        .field("w_radps", s.in.base.w_radps)
        .field("bumper", static_cast<int>(s.in.base.bumper))
        .field("cliff", static_cast<int>(s.in.base.cliff))
        .field("wheel_drop", static_cast<int>(s.in.base.wheel_drop))
        .field("battery_v", s.in.base.battery_v)
        .field("battery_percent", s.in.base.battery_percent)
        .field("packets", s.in.base.packets)
        .field("checksum_errors", s.in.base.checksum_errors)
        .end_object();
    emit(ch_.kobuki, s.in.base.stamp_ns, k.str());
  }
  if (s.in.has_imu && s.in.imu.stamp_ns != last_imu_ns_) {
    last_imu_ns_ = s.in.imu.stamp_ns;
    JsonWriter m(6, 0, true);
    m.begin_object().key("timestamp");
    record::write_time(m, s.in.imu.stamp_ns);
    m.field("health", bno055::health_name(s.in.imu.health)).field("yaw_rad", s.in.imu.yaw_rad);
    m.key("orientation")
        .begin_object()
        .field("w", s.in.imu.qw)
        .field("x", s.in.imu.qx)
        .field("y", s.in.imu.qy);
    m.field("z", s.in.imu.qz).end_object();
    m.key("gyro_radps").begin_array();
    for (const double g : s.in.imu.gyro_radps) m.value(g);
    m.end_array().field("calib_sys", static_cast<int>(s.in.imu.calib_sys)).end_object();
    emit(ch_.imu, s.in.imu.stamp_ns, m.str());
  }
  write_replay_tick(s);
  if (s.in.has_lidar && s.in.lidar.stamp_ns != last_lidar_ns_) {
    last_lidar_ns_ = s.in.lidar.stamp_ns;
    JsonWriter l(6, 0, true);
    l.begin_object().key("timestamp");
    record::write_time(l, s.in.lidar.stamp_ns);
    l.field("health", bno055::health_name(s.in.lidar.health))
        .field("valid", s.in.lidar.valid)
        .field("range_m", s.in.lidar.range_m)
        .field("signal", static_cast<int>(s.in.lidar.signal))
        .end_object();
    emit(ch_.lidar, s.in.lidar.stamp_ns, l.str());
  }
}

// Exactly what the tick read and decided, for a replay.
void Recorder::write_replay_tick(const TickSnapshot& s) {
  emit(ch_.replay_tick, s.in.now_ns, replay_tick_json(s));
}

void Recorder::write_observation(const TargetObservation& o) {
  emit(ch_.detections, o.stamp_ns, observation_json(o));
}

void Recorder::write_frame(const FrameRef& f) {
  const std::uint8_t* bytes = slots_[f.slot].data();
  std::size_t size = f.size;
  const char* format = "jpeg";
  if (f.layout == FrameBytes::kGray) {
    if (f.width <= 0 || f.height <= 0 ||
        static_cast<std::size_t>(f.width) * static_cast<std::size_t>(f.height) != f.size)
      return;
    const cv::Mat gray(f.height, f.width, CV_8UC1, const_cast<std::uint8_t*>(bytes));
    // Lossless, and quick (level 1): the frame processing saw exactly these pixels.
    if (!cv::imencode(".png", gray, png_, {cv::IMWRITE_PNG_COMPRESSION, 1})) return;
    bytes = png_.data();
    size = png_.size();
    format = "png";
  }
  payload_.clear();
  payload_ += R"({"timestamp":{"sec":)";
  payload_ += std::to_string(std::max<TimeNs>(0, f.stamp_ns) / kNsPerSecond);
  payload_ += R"(,"nsec":)";
  payload_ += std::to_string(std::max<TimeNs>(0, f.stamp_ns) % kNsPerSecond);
  payload_ += R"(},"frame_id":")";
  payload_ += f.camera == CameraId::kFront ? "camera_front" : "camera_rear";
  payload_ += R"(","format":")";
  payload_ += format;
  payload_ += R"(","data":")";
  record::append_base64(bytes, size, payload_);
  payload_ += "\"}";
  emit(ch_.camera[static_cast<std::size_t>(f.camera)], f.stamp_ns, payload_);
  frames_written_.fetch_add(1, std::memory_order_relaxed);
}

void Recorder::write_detections(const Found& f) {
  emit(ch_.replay_frame, f.stamp_ns, replay_frame_json(f.camera, f.stamp_ns, f.d));
  // Each detection's outline (green; yellow for a coded beacon in its pulse, its apex where it would be) and
  // its range and bearing beside it.
  JsonWriter w(6, 0, true);
  w.begin_object().key("circles").begin_array().end_array().key("points").begin_array();
  for (std::size_t i = 0; i < f.d.count && i < f.d.shapes.size(); ++i) {
    const FrameDetections::Shape& s = f.d.shapes[i];
    w.begin_object().key("timestamp");
    record::write_time(w, f.stamp_ns);
    w.field("type", 2).key("points").begin_array();
    for (std::size_t k = 0; k < s.points && k < 4; ++k) {
      w.begin_object()
          .field("x", static_cast<double>(s.xy[2 * k]))
          .field("y", static_cast<double>(s.xy[2 * k + 1]));
      w.end_object();
    }
    const double g = s.apex_dark ? 0.8 : 0.9;
    w.end_array().key("outline_color").begin_object().field("r", s.apex_dark ? 0.95 : 0.1).field("g", g);
    w.field("b", 0.1).field("a", 1.0).end_object().key("outline_colors").begin_array().end_array();
    w.key("fill_color")
        .begin_object()
        .field("r", 0.0)
        .field("g", 0.0)
        .field("b", 0.0)
        .field("a", 0.0)
        .end_object();
    w.field("thickness", 2.0).end_object();
  }
  w.end_array().key("texts").begin_array();
  for (std::size_t i = 0; i < f.d.count && i < f.d.shapes.size(); ++i) {
    const FrameDetections::Shape& s = f.d.shapes[i];
    if (s.points == 0) continue;
    char text[64];
    std::snprintf(text, sizeof text, "%.2f m %+.1f deg", static_cast<double>(s.range_m),
                  static_cast<double>(s.bearing_rad) * 180.0 / M_PI);
    w.begin_object().key("timestamp");
    record::write_time(w, f.stamp_ns);
    w.key("position")
        .begin_object()
        .field("x", static_cast<double>(s.xy[0]) + 12)
        .field("y", static_cast<double>(s.xy[1]) - 12);
    w.end_object().field("text", text).field("font_size", 14.0);
    w.key("text_color")
        .begin_object()
        .field("r", 1.0)
        .field("g", 1.0)
        .field("b", 1.0)
        .field("a", 1.0)
        .end_object();
    w.key("background_color").begin_object().field("r", 0.0).field("g", 0.0).field("b", 0.0).field("a", 0.6);
    w.end_object().end_object();
  }
  w.end_array().end_object();
  emit(ch_.annotations[static_cast<std::size_t>(f.camera)], f.stamp_ns, w.str());
}

void Recorder::write_log(const LogLine& l) {
  JsonWriter w(6, 0, true);
  w.begin_object().key("timestamp");
  record::write_time(w, l.stamp_ns);
  w.field("level", static_cast<int>(l.level))
      .field("message", std::string_view(l.text))
      .field("name", std::string_view(l.component))
      .field("file", "")
      .field("line", 0)
      .end_object();
  emit(ch_.log, l.stamp_ns, w.str());
}

}  // namespace followd::runtime
