// SPDX-License-Identifier: Apache-2.0
// The flight recorder.
#include "runtime/recorder.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "control/safety.hpp"
#include "core/json.hpp"
#include "record/foxglove.hpp"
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
  added_.push_back({topic, schema_name, schema_json, 0});
  return static_cast<int>(added_.size()) - 1;
}

Status Recorder::open() {
  const std::string part = options_.path + ".part";
  std::error_code ec;
  const std::filesystem::path dir = std::filesystem::path(options_.path).parent_path();
  if (!dir.empty()) std::filesystem::create_directories(dir, ec);
  if (auto st = file_.open(part, options_.chunk_bytes); !st) return st;
  const std::uint16_t tf = file_.add_schema("foxglove.FrameTransforms", record::schema::kFrameTransforms);
  const std::uint16_t image = file_.add_schema("foxglove.CompressedImage", record::schema::kCompressedImage);
  const std::uint16_t scene = file_.add_schema("foxglove.SceneUpdate", record::schema::kSceneUpdate);
  const std::uint16_t log = file_.add_schema("foxglove.Log", record::schema::kLog);
  ch_.tf = file_.add_channel("/tf", tf);
  ch_.camera[0] = file_.add_channel("/camera/front", image);
  ch_.camera[1] = file_.add_channel("/camera/rear", image);
  ch_.tracks = file_.add_channel("/tracks", scene);
  ch_.log = file_.add_channel("/log", log);
  ch_.follow = file_.add_channel("/follow", file_.add_schema("followd.Tick", kFollowedSchema));
  ch_.detections =
      file_.add_channel("/detections", file_.add_schema("followd.Observation", kObservationSchema));
  ch_.kobuki = file_.add_channel("/kobuki", file_.add_schema("followd.KobukiFeedback", kKobukiSchema));
  ch_.imu = file_.add_channel("/imu", file_.add_schema("followd.Imu", kImuSchema));
  ch_.lidar = file_.add_channel("/lidar", file_.add_schema("followd.Lidar", kLidarSchema));
  for (Added& a : added_) a.id = file_.add_channel(a.topic, file_.add_schema(a.schema_name, a.schema));
  if (!options_.config.empty()) {
    if (auto st = file_.metadata("config", options_.config); !st) return st;
  }
  return {};
}

void Recorder::start() {
  if (!file_.is_open() || running_.exchange(true)) return;
  thread_ = std::thread([this] { run(); });
}

void Recorder::tap_log() {
  if (tapped_.exchange(true)) return;
  log_sink().set_tap(&Recorder::on_log, this);
}

Status Recorder::stop() {
  if (tapped_.exchange(false)) log_sink().set_tap(nullptr, nullptr);
  if (running_.exchange(false)) thread_.join();
  if (!file_.is_open()) return failed_;
  while (drain()) {
  }
  Status st = file_.close();
  if (failed_) failed_ = st;  // the first error stands
  if (failed_) {
    std::error_code ec;
    std::filesystem::rename(options_.path + ".part", options_.path, ec);
    if (ec)
      failed_ = Error{Errc::kIo, options_.path + ": cannot rename the recording into place: " + ec.message()};
  }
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
  if (c >= frame_count_.size() || frame_count_[c]++ % options_.frame_every != 0) return;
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
  return s;
}

void Recorder::run() {
  while (running_.load(std::memory_order_relaxed)) {
    if (!drain()) std::this_thread::sleep_for(kIdleWait);
  }
}

bool Recorder::drain() {
  bool any = false;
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
    write(added_[static_cast<std::size_t>(e.channel)].id, e.stamp_ns, e.json);
    any = true;
  }
  return any;
}

void Recorder::write(std::uint16_t channel, TimeNs stamp_ns, const std::string& json) {
  if (!failed_ || !file_.is_open()) return;  // after an error, nothing more
  if (auto st = file_.write(channel, stamp_ns, json); !st) {
    failed_ = st;
    return;
  }
  messages_.fetch_add(1, std::memory_order_relaxed);
  bytes_.fetch_add(json.size(), std::memory_order_relaxed);
}

void Recorder::write_tick(const TickSnapshot& s) {
  const TimeNs t = s.tick.now_ns;
  // Where the robot is (odometry), and where its cameras are on it.
  JsonWriter w(9, 0, true);
  w.begin_object().key("transforms").begin_array();
  const double yaw = s.base.pose.yaw_rad;
  record::write_transform(w, t, "odom", "base_link", s.base.pose.x_m, s.base.pose.y_m, 0, 0, 0,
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
  write(ch_.tf, t, w.str());
  // The tick as the telemetry has it.
  const TelemetryRecord rec{s.tick, s.base.pose.x_m, s.base.pose.y_m, s.base.pose.yaw_rad};
  write(ch_.follow, t, telemetry_line(rec, 0));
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
      e.text(p.x_m, p.y_m, 1.5, "#" + std::to_string(p.id) + (p.followed ? " followed" : ""), 14, colour);
    }
    e.close();
  }
  scene.end_array().end_object();
  write(ch_.tracks, t, scene.str());
  // The devices' readings, each once.
  if (s.base.stamp_ns != last_base_ns_) {
    last_base_ns_ = s.base.stamp_ns;
    JsonWriter k(6, 0, true);
    k.begin_object().key("timestamp");
    record::write_time(k, s.base.stamp_ns);
    k.field("link", kobuki::link_state_name(s.base.link))
        .field("x_m", s.base.pose.x_m)
        .field("y_m", s.base.pose.y_m)
        .field("yaw_rad", s.base.pose.yaw_rad)
        .field("v_mps", s.base.v_mps)
        .field("w_radps", s.base.w_radps)
        .field("bumper", static_cast<int>(s.base.bumper))
        .field("cliff", static_cast<int>(s.base.cliff))
        .field("wheel_drop", static_cast<int>(s.base.wheel_drop))
        .field("battery_v", s.base.battery_v)
        .field("battery_percent", s.base.battery_percent)
        .field("packets", s.base.packets)
        .field("checksum_errors", s.base.checksum_errors)
        .end_object();
    write(ch_.kobuki, s.base.stamp_ns, k.str());
  }
  if (s.has_imu && s.imu.stamp_ns != last_imu_ns_) {
    last_imu_ns_ = s.imu.stamp_ns;
    JsonWriter m(6, 0, true);
    m.begin_object().key("timestamp");
    record::write_time(m, s.imu.stamp_ns);
    m.field("health", bno055::health_name(s.imu.health)).field("yaw_rad", s.imu.yaw_rad);
    m.key("orientation").begin_object().field("w", s.imu.qw).field("x", s.imu.qx).field("y", s.imu.qy);
    m.field("z", s.imu.qz).end_object();
    m.key("gyro_radps").begin_array();
    for (const double g : s.imu.gyro_radps) m.value(g);
    m.end_array().field("calib_sys", static_cast<int>(s.imu.calib_sys)).end_object();
    write(ch_.imu, s.imu.stamp_ns, m.str());
  }
  if (s.has_lidar && s.lidar.stamp_ns != last_lidar_ns_) {
    last_lidar_ns_ = s.lidar.stamp_ns;
    JsonWriter l(6, 0, true);
    l.begin_object().key("timestamp");
    record::write_time(l, s.lidar.stamp_ns);
    l.field("health", bno055::health_name(s.lidar.health))
        .field("valid", s.lidar.valid)
        .field("range_m", s.lidar.range_m)
        .field("signal", static_cast<int>(s.lidar.signal))
        .end_object();
    write(ch_.lidar, s.lidar.stamp_ns, l.str());
  }
}

void Recorder::write_observation(const TargetObservation& o) {
  JsonWriter w(6, 0, true);
  w.begin_object().key("timestamp");
  record::write_time(w, o.stamp_ns);
  w.field("camera", camera_key_name(o.camera))
      .field("detector", o.detector == DetectorKind::kAruco ? "aruco" : "ir")
      .field("frame_seq", o.frame_seq)
      .field("quality", static_cast<double>(o.quality));
  if (o.identity != kNoIdentity) w.field("identity", static_cast<std::int64_t>(o.identity));
  if (o.apex_dark) w.field("apex_dark", true);
  w.key("candidates").begin_array();
  for (std::size_t i = 0; i < o.count && i < kMaxCandidates; ++i) {
    const TargetCandidate& c = o.candidates[i];
    w.begin_object()
        .field("x_m", static_cast<double>(c.x_m))
        .field("y_m", static_cast<double>(c.y_m))
        .field("reprojection_px", static_cast<double>(c.reprojection_px))
        .end_object();
  }
  w.end_array().end_object();
  write(ch_.detections, o.stamp_ns, w.str());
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
  write(ch_.camera[static_cast<std::size_t>(f.camera)], f.stamp_ns, payload_);
  frames_written_.fetch_add(1, std::memory_order_relaxed);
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
  write(ch_.log, l.stamp_ns, w.str());
}

}  // namespace followd::runtime
