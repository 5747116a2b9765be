// SPDX-License-Identifier: Apache-2.0
// The rotating JSON-lines telemetry log.
#include "runtime/telemetry.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/json.hpp"

namespace followd::runtime {
namespace {
constexpr auto kFlushPeriod = std::chrono::milliseconds(200);

// Positions and speeds to 0.1 mm (m/s), angles to 0.1 mrad.
constexpr int kDecimals = 4;
void fixed(JsonWriter& j, const char* key, double v, int decimals = kDecimals) {
  j.key(key).fixed(v, decimals);
}
}  // namespace

void write_telemetry_line(JsonWriter& j, const TelemetryRecord& r, TimeNs t0_ns) {
  const TickRecord& k = r.tick;
  j.begin_object().field("format", kTelemetryFormat);
  fixed(j, "t_s", ns_to_s(k.now_ns - t0_ns), 3);
  j.field("seq", k.seq).field("state", control::follower_state_name(k.state)).field("trail", k.trailing);
  fixed(j, "x_m", r.robot_x_m);
  fixed(j, "y_m", r.robot_y_m);
  fixed(j, "yaw_rad", r.robot_yaw_rad);
  j.key("target");
  if (k.estimate.valid()) {
    j.begin_object();
    fixed(j, "x_m", k.estimate.x_m);
    fixed(j, "y_m", k.estimate.y_m);
    fixed(j, "range_m", k.estimate.range_m);
    fixed(j, "bearing_rad", k.estimate.bearing_rad);
    fixed(j, "vx_mps", k.estimate.vx_mps);
    fixed(j, "vy_mps", k.estimate.vy_mps);
    fixed(j, "sigma_m", k.estimate.position_sigma_m);
    fixed(j, "velocity_sigma_mps", k.estimate.velocity_sigma_mps);
    fixed(j, "confidence", k.estimate.confidence, 3);
    j.field("track_id", static_cast<std::uint64_t>(k.estimate.track_id));
    j.field("camera", camera_key_name(k.estimate.last_camera)).end_object();
  } else {
    j.null();
  }
  fixed(j, "v_mps", k.command.v_mps);
  fixed(j, "w_radps", k.command.w_radps);
  fixed(j, "v_wanted_mps", k.wanted.v_mps);
  fixed(j, "w_wanted_radps", k.wanted.w_radps);
  j.field("safety", control::safety_reason_text(k.safety_reasons)).field("observations", k.observations);
  // Everyone tracked, in the base frame, the followed person marked; and the tracker's identity switches.
  j.key("tracks").begin_array();
  for (std::size_t i = 0; i < k.tracks.count; ++i) {
    const tracking::PersonTrack& t = k.tracks.tracks[i];
    j.begin_object().field("id", static_cast<std::uint64_t>(t.id));
    fixed(j, "x_m", t.x_m);
    fixed(j, "y_m", t.y_m);
    fixed(j, "vx_mps", t.vx_mps);
    fixed(j, "vy_mps", t.vy_mps);
    fixed(j, "sigma_m", t.sigma_m);
    if (t.identity != kNoIdentity) j.field("identity", static_cast<std::int64_t>(t.identity));
    if (t.code != tracking::BeaconCode::kUnknown) j.field("code", tracking::beacon_code_name(t.code));
    j.field("followed", t.followed).end_object();
  }
  j.end_array();
  j.field("identity_switches", k.identity_switches);
  j.end_object();
}

std::string telemetry_line(const TelemetryRecord& r, TimeNs t0_ns) {
  JsonWriter j(6, 0, true);
  write_telemetry_line(j, r, t0_ns);
  return j.take();
}

TelemetryOptions telemetry_options(const TelemetryConfig& config, std::string path) {
  TelemetryOptions t;
  t.path = std::move(path);
  t.max_bytes = static_cast<std::uint64_t>(config.max_file_mb * 1024 * 1024);
  t.files = static_cast<std::uint32_t>(config.files);
  t.every_ticks = static_cast<std::uint32_t>(config.every_ticks);
  return t;
}

TelemetryLog::TelemetryLog(TelemetryOptions options) : options_(std::move(options)) {
  if (options_.files == 0) options_.files = 1;
  if (options_.every_ticks == 0) options_.every_ticks = 1;
}

TelemetryLog::~TelemetryLog() {
  stop();
  if (fd_ >= 0) ::close(fd_);
}

Status TelemetryLog::open(TimeNs t0_ns) {
  t0_ns_ = t0_ns;
  const std::filesystem::path path(options_.path);
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  fd_ = ::open(options_.path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    return Error{Errc::kIo, "telemetry log " + options_.path + ": " + std::strerror(errno)};
  }
  const off_t end = ::lseek(fd_, 0, SEEK_END);
  size_ = end > 0 ? static_cast<std::uint64_t>(end) : 0;
  char wall[64];
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  std::strftime(wall, sizeof wall, "%Y-%m-%dT%H:%M:%SZ", &tm);
  JsonWriter j(6, 0, true);
  j.begin_object().field("format", kTelemetryFormat).key("t_s").fixed(0, 3).field("event", "start");
  j.field("wall", wall).end_object();
  write_out(j.take() + "\n");
  return {};
}

void TelemetryLog::start() {
  if (fd_ < 0 || running_.exchange(true)) return;
  thread_ = std::thread([this] {
    pthread_setname_np(pthread_self(), "followd-telem");
    run();
  });
}

void TelemetryLog::stop() {
  if (running_.exchange(false)) {
    { std::lock_guard lock(wake_mutex_); }
    wake_.notify_all();
    thread_.join();
  }
  if (fd_ >= 0) {
    drain();
    ::close(fd_);
    fd_ = -1;
  }
}

void TelemetryLog::push(const TelemetryRecord& r) {
  const TickRecord& k = r.tick;
  if (have_prev_ && (k.state != prev_state_ || k.safety_reasons != prev_reasons_)) {
    Entry e;
    e.record = r;
    e.from_state = prev_state_;
    e.from_reasons = prev_reasons_;
    (void)queue_.push(e);
  }
  have_prev_ = true;
  prev_state_ = k.state;
  prev_reasons_ = k.safety_reasons;
  if (ticks_seen_++ % options_.every_ticks != 0) return;
  Entry e;
  e.record = r;
  e.is_tick = true;
  (void)queue_.push(e);
}

void TelemetryLog::run() {
  while (running_.load(std::memory_order_acquire)) {
    {
      std::unique_lock lock(wake_mutex_);
      wake_.wait_for(lock, kFlushPeriod, [this] { return !running_.load(std::memory_order_acquire); });
    }
    drain();
  }
}

void TelemetryLog::drain() {
  std::string lines;
  JsonWriter j(6, 0, true);
  Entry e;
  std::uint64_t n = 0;
  while (queue_.pop(e)) {
    j.clear();
    if (e.is_tick) {
      write_telemetry_line(j, e.record, t0_ns_);
    } else {
      const TickRecord& k = e.record.tick;
      j.begin_object().field("format", kTelemetryFormat).key("t_s").fixed(ns_to_s(k.now_ns - t0_ns_), 3);
      if (k.state != e.from_state) {
        j.field("event", "state").field("from", control::follower_state_name(e.from_state));
        j.field("to", control::follower_state_name(k.state));
      } else {
        j.field("event", "safety").field("from", control::safety_reason_text(e.from_reasons));
        j.field("to", control::safety_reason_text(k.safety_reasons));
      }
      j.end_object();
    }
    lines += j.str();
    lines += '\n';
    ++n;
    if (lines.size() >= 64 * 1024) {
      write_out(lines);
      lines.clear();
    }
  }
  if (!lines.empty()) write_out(lines);
  lines_.fetch_add(n, std::memory_order_relaxed);
}

void TelemetryLog::write_out(const std::string& lines) {
  std::string_view rest(lines);
  while (!rest.empty() && fd_ >= 0) {
    // The longest run of whole lines that fits in the current file; a file never grows past its bound
    // unless a single line is longer than the bound.
    const std::uint64_t room = size_ < options_.max_bytes ? options_.max_bytes - size_ : 0;
    std::size_t take = 0;
    for (std::size_t nl = rest.find('\n'); nl != std::string_view::npos; nl = rest.find('\n', nl + 1)) {
      if (nl + 1 > room) break;
      take = nl + 1;
    }
    if (take == 0) {
      if (size_ > 0) {
        if (auto st = rotate(); !st) {
          if (!write_failed_) log_.error("%s; telemetry stops", st.error().message.c_str());
          write_failed_ = true;
          return;
        }
        continue;
      }
      const std::size_t nl = rest.find('\n');
      take = nl == std::string_view::npos ? rest.size() : nl + 1;
    }
    if (!write_all(rest.substr(0, take))) return;
    rest.remove_prefix(take);
  }
}

bool TelemetryLog::write_all(std::string_view bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (!write_failed_) {
        log_.error("telemetry log %s: write failed (%s); telemetry stops", options_.path.c_str(),
                   n < 0 ? std::strerror(errno) : "no progress");
      }
      write_failed_ = true;
      ::close(fd_);
      fd_ = -1;
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  size_ += bytes.size();
  return true;
}

Status TelemetryLog::rotate() {
  ::close(fd_);
  fd_ = -1;
  const std::string& p = options_.path;
  std::error_code ec;
  std::filesystem::remove(p + "." + std::to_string(options_.files - 1), ec);
  for (std::uint32_t k = options_.files - 1; k >= 2; --k) {
    std::filesystem::rename(p + "." + std::to_string(k - 1), p + "." + std::to_string(k), ec);
  }
  if (options_.files > 1) {
    std::filesystem::rename(p, p + ".1", ec);
    if (ec) return Error{Errc::kIo, "telemetry log " + p + ": cannot rotate: " + ec.message()};
  } else {
    std::filesystem::remove(p, ec);
  }
  fd_ = ::open(p.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) return Error{Errc::kIo, "telemetry log " + p + ": " + std::strerror(errno)};
  size_ = 0;
  rotations_.fetch_add(1, std::memory_order_relaxed);
  return {};
}

}  // namespace followd::runtime
