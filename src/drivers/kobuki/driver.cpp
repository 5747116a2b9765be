// SPDX-License-Identifier: Apache-2.0
// The Kobuki driver thread: handshake, feedback, odometry, supervision, reconnect and the command watchdog.
#include "drivers/kobuki/driver.hpp"

#include <pthread.h>

#include <algorithm>
#include <cmath>

namespace followd::kobuki {
namespace {

constexpr TimeNs kReadSliceNs = 20 * kNsPerMs;  // one feedback period
constexpr TimeNs kFirstBackoffNs = 100 * kNsPerMs;
constexpr TimeNs kHandshakeTimeoutNs = 1 * kNsPerSecond;  // no version answer: retry the connection
constexpr double kDeciVolt = 0.1;

}  // namespace

const char* link_state_name(LinkState s) {
  switch (s) {
    case LinkState::kDisconnected:
      return "disconnected";
    case LinkState::kHandshake:
      return "handshake";
    case LinkState::kUp:
      return "up";
    case LinkState::kIncompatible:
      return "incompatible firmware";
    case LinkState::kStale:
      return "stale";
  }
  return "?";
}

double battery_percent(double voltage_v, double capacity_v, double dangerous_v) {
  const double pct = 95.0 * (voltage_v - dangerous_v) / (capacity_v - dangerous_v) + 5.0;
  return std::clamp(pct, 0.0, 100.0);
}

KobukiDriver::KobukiDriver(const KobukiConfig& config, std::string device,
                           std::unique_ptr<hal::SerialLink> link, std::function<TimeNs()> clock)
    : config_(config),
      device_(std::move(device)),
      link_(std::move(link)),
      clock_(clock ? std::move(clock) : std::function<TimeNs()>(monotonic_now_ns)),
      odometry_(config.use_gyro_heading) {}

KobukiDriver::~KobukiDriver() {
  stop();
}

void KobukiDriver::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] {
    pthread_setname_np(pthread_self(), "followd-kobuki");
    run();
  });
}

void KobukiDriver::stop() {
  if (!running_.exchange(false)) return;
  link_->wake();
  thread_.join();
  close();
}

void KobukiDriver::close() {
  // No thread runs the driver now: this thread owns the link. Leave the base standing.
  if (link_->is_open()) {
    send_base_control({}, 0, clock_());
    link_->close();
  }
  publish();
}

void KobukiDriver::command(double v_mps, double w_radps, std::uint64_t seq) {
  pending_.store({to_base_control(v_mps, w_radps), seq, clock_()});
  link_->wake();
}

void KobukiDriver::send(const CommandFrame& frame) {
  if (auto st = link_->write_all(frame.bytes()); !st) {
    log_.warn("%s", st.error().message.c_str());
  }
}

void KobukiDriver::send_base_control(BaseControl c, std::uint64_t seq, TimeNs now) {
  send(frame_base_control(c.speed_mmps, c.radius_mm));
  last_sent_ = c;
  ++state_.commands_written;
  state_.last_command_written_ns = now;
  state_.last_command_seq = seq;
}

bool KobukiDriver::connect(TimeNs now) {
  if (now < next_attempt_ns_) return false;
  if (auto st = link_->open(device_); !st) {
    log_.debug("open failed: %s", st.error().message.c_str());
    backoff_ns_ = std::min<TimeNs>(backoff_ns_ == 0 ? kFirstBackoffNs : backoff_ns_ * 2,
                                   s_to_ns(config_.reconnect_backoff_max_s));
    next_attempt_ns_ = now + backoff_ns_;
    log_.warn("%s; retrying every %.1f s at most", st.error().message.c_str(),
              config_.reconnect_backoff_max_s);
    return false;
  }
  parser_.reset();
  resuming_ = true;
  connected_ns_ = now;
  last_packet_ns_ = now;
  state_.link = LinkState::kHandshake;
  state_.versions_known = false;
  send(frame_request_extra(kRequestHardwareVersion | kRequestFirmwareVersion | kRequestUdid));
  send(frame_get_controller_gain());
  log_.info("opened %s, waiting for the base's version", device_.c_str());
  return true;
}

void KobukiDriver::disconnect(const char* why, TimeNs now) {
  log_.warn("link to %s lost: %s", device_.c_str(), why);
  link_->close();
  state_.link = LinkState::kDisconnected;
  ++state_.reconnects;
  backoff_ns_ = kFirstBackoffNs;
  next_attempt_ns_ = now + backoff_ns_;
  publish();
}

void KobukiDriver::publish() {
  const ParserStats& ps = parser_.stats();
  state_.packets = ps.good_packets;
  state_.checksum_errors = ps.checksum_errors;
  state_.resyncs = ps.resyncs;
  state_.malformed = ps.malformed;
  snapshot_.store(state_);
}

void KobukiDriver::handle(const Feedback& fb, TimeNs now) {
  last_packet_ns_ = now;
  state_.stamp_ns = now;
  if (fb.has(FeedbackId::kHardwareVersion)) state_.hardware = fb.hardware;
  if (fb.has(FeedbackId::kUdid)) state_.udid = fb.udid;
  if (fb.has(FeedbackId::kFirmwareVersion)) {
    state_.firmware = fb.firmware;
    if (!state_.versions_known) {
      state_.versions_known = true;
      if (fb.firmware.major != config_.firmware_major) {
        state_.link = LinkState::kIncompatible;
        log_.error("firmware %u.%u.%u is not compatible (major %lld required): the base will not be driven",
                   fb.firmware.major, fb.firmware.minor, fb.firmware.patch,
                   static_cast<long long>(config_.firmware_major));
      } else {
        state_.link = LinkState::kUp;
        log_.info("base up: hardware %u.%u.%u, firmware %u.%u.%u", state_.hardware.major,
                  state_.hardware.minor, state_.hardware.patch, fb.firmware.major, fb.firmware.minor,
                  fb.firmware.patch);
      }
    }
  }
  if (state_.link == LinkState::kStale)
    state_.link = state_.versions_known ? LinkState::kUp : LinkState::kHandshake;
  if (!state_.versions_known) {
    // Like kobuki_core: keep asking after each feedback packet until the base answers.
    send(frame_request_extra(kRequestHardwareVersion | kRequestFirmwareVersion | kRequestUdid));
  }
  if (fb.has(FeedbackId::kBasicSensorData)) {
    const BasicSensorData& b = fb.basic;
    if (resuming_) {
      // The first sample after a reconnect: the motion during the gap, when the counters can tell it.
      resuming_ = false;
      if (last_sample_ns_ > 0) {
        odometry_.resume(ns_to_s(now - last_sample_ns_));
      } else {
        odometry_.reseed();
      }
    }
    odometry_.update(b, fb.has(FeedbackId::kInertial) ? &fb.inertial : nullptr);
    last_sample_ns_ = now;
    state_.odometry_discontinuities = odometry_.discontinuities();
    const OdometryState& o = odometry_.state();
    state_.pose = o.pose;
    state_.v_mps = o.v_mps;
    state_.w_radps = o.w_radps;
    state_.bumper = b.bumper;
    state_.cliff = b.cliff;
    state_.wheel_drop = b.wheel_drop;
    state_.buttons = b.buttons;
    state_.charger = b.charger;
    state_.over_current = b.over_current;
    state_.battery_v = b.battery_dv * kDeciVolt;
    if ((b.charger & kChargerStateMask) == kChargerCharged) {
      config_.battery_capacity_v = std::max(config_.battery_capacity_v, state_.battery_v);
    }
    state_.battery_percent =
        battery_percent(state_.battery_v, config_.battery_capacity_v, config_.battery_dangerous_v);
    state_.battery = state_.battery_v <= config_.battery_dangerous_v ? BatteryLevel::kDangerous
                     : state_.battery_v <= config_.battery_low_v     ? BatteryLevel::kLow
                                                                     : BatteryLevel::kOk;
  }
  publish();
}

void KobukiDriver::run() {
  while (running_.load(std::memory_order_acquire)) service(kReadSliceNs);
}

void KobukiDriver::service(TimeNs read_timeout_ns) {
  std::uint8_t buf[512];
  const TimeNs link_timeout = s_to_ns(config_.link_timeout_s);
  const TimeNs command_timeout = s_to_ns(config_.command_timeout_s);
  TimeNs now = clock_();
  if (!link_->is_open()) {
    if (!connect(now)) {
      // Sleep until the next attempt, waking early for stop().
      (void)link_->read_some({buf, 0}, std::clamp<TimeNs>(next_attempt_ns_ - now, 0, read_timeout_ns));
      wakeups_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    publish();
  }
  // Everything that has arrived, then the rest of one service round.
  for (;;) {
    auto got = link_->read_some(buf, read_timeout_ns);
    wakeups_.fetch_add(1, std::memory_order_relaxed);
    now = clock_();
    if (!got) {
      disconnect(got.error().message.c_str(), now);
      return;
    }
    for (std::size_t off = 0; off < *got;) {
      off += parser_.feed({buf + off, *got - off});
      Feedback fb;
      while (parser_.poll(fb)) handle(fb, now);
    }
    if (*got < sizeof buf) break;
    read_timeout_ns = 0;
  }
  // Commands from the control loop.
  if (pending_.version() != pending_seen_) {
    pending_seen_ = pending_.version();
    const PendingCommand c = pending_.load();
    last_command_ns_ = c.stamp_ns;
    if (state_.link == LinkState::kUp) send_base_control(c.control, c.seq, now);
    publish();
  }
  // The base never runs on a stale command: without a fresh one, the driver itself sends zero.
  if (state_.link == LinkState::kUp && now - last_command_ns_ > command_timeout &&
      now - last_watchdog_zero_ns_ >= kReadSliceNs) {
    if (!(last_sent_ == BaseControl{}))
      log_.warn("no command for %.2f s: stopping the base", config_.command_timeout_s);
    send_base_control({}, 0, now);
    last_watchdog_zero_ns_ = now;
    ++state_.watchdog_zeros;
  }
  // Link supervision.
  if (now - last_packet_ns_ > link_timeout &&
      (state_.link == LinkState::kUp || state_.link == LinkState::kHandshake)) {
    if (state_.link == LinkState::kUp)
      log_.warn("no valid packet for %.0f ms: link down", config_.link_timeout_s * 1000);
    state_.link = state_.versions_known ? LinkState::kStale : LinkState::kHandshake;
    publish();
  }
  if (!state_.versions_known && now - connected_ns_ > kHandshakeTimeoutNs) {
    disconnect("the base did not answer the version request", now);
  }
}

}  // namespace followd::kobuki
