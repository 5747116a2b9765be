// SPDX-License-Identifier: Apache-2.0
// The simulated Kobuki base.
#include "sim/kobuki_sim.hpp"

#include <poll.h>
#include <pthread.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <numbers>

namespace followd::sim {

using namespace kobuki;

namespace {
constexpr TimeNs kFeedbackPeriodNs = 20 * kNsPerMs;  // hardware.md 1.1: 50 Hz
constexpr double kMetersPerTick = kTickToRad * kWheelRadiusM;
constexpr double kGyroDigitDegps = 0.00875;  // hardware.md 1.4 raw gyro scale
constexpr std::uint16_t kCliffFloorAdc = 2000;
}  // namespace

KobukiSim::KobukiSim(KobukiSimOptions options)
    : options_(std::move(options)), rng_(options_.seed), battery_v_(options_.battery_v) {}

KobukiSim::~KobukiSim() {
  stop();
  if (peer_ >= 0) ::close(peer_);
}

Status KobukiSim::open() {
  std::lock_guard lock(mutex_);
  return pty_.open(options_.link);
}

void KobukiSim::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] {
    pthread_setname_np(pthread_self(), "followd-kobsim");
    while (running_.load()) {
      int fd = -1;
      TimeNs wait_ns = kFeedbackPeriodNs;
      {
        std::lock_guard lock(mutex_);
        fd = pty_.master_fd();
        wait_ns = std::max<TimeNs>(0, next_feedback_ns_ - monotonic_now_ns());
      }
      pollfd pfd{fd, POLLIN, 0};
      const int timeout_ms = static_cast<int>(std::min<TimeNs>(wait_ns, kFeedbackPeriodNs) / kNsPerMs) + 1;
      if (fd >= 0) {
        (void)::poll(&pfd, 1, timeout_ms);
      } else {
        ::usleep(static_cast<useconds_t>(timeout_ms * 1000));
      }
      service(monotonic_now_ns());
    }
  });
}

void KobukiSim::stop() {
  if (!running_.exchange(false)) return;
  thread_.join();
}

void KobukiSim::service(TimeNs now_ns) {
  std::lock_guard lock(mutex_);
  if (now_ns_ == 0) {
    now_ns_ = start_ns_ = now_ns;
    next_feedback_ns_ = now_ns;
  }
  read_commands();
  while (now_ns_ < now_ns) {
    const TimeNs step = std::min<TimeNs>(now_ns - now_ns_, std::max<TimeNs>(next_feedback_ns_ - now_ns_, 1));
    integrate(ns_to_s(step));
    now_ns_ += step;
    if (now_ns_ >= next_feedback_ns_) {
      emit_feedback();
      next_feedback_ns_ += kFeedbackPeriodNs;
      if (next_feedback_ns_ <= now_ns_) next_feedback_ns_ = now_ns_ + kFeedbackPeriodNs;  // no catch-up burst
    }
  }
}

void KobukiSim::read_commands() {
  if (!pty_.is_open()) return;
  std::uint8_t buf[512];
  for (;;) {
    const ssize_t n = ::read(pty_.master_fd(), buf, sizeof buf);
    if (n <= 0) break;  // EAGAIN: nothing more
    for (std::size_t off = 0; off < static_cast<std::size_t>(n);) {
      off += parser_.feed({buf + off, static_cast<std::size_t>(n) - off});
      std::span<const std::uint8_t> payload;
      while (parser_.poll_payload(payload)) {
        parser_.for_each_sub_payload(payload, [this](std::uint8_t id, std::span<const std::uint8_t> data) {
          handle_command(id, data);
        });
      }
    }
  }
}

void KobukiSim::handle_command(std::uint8_t id, std::span<const std::uint8_t> data) {
  switch (static_cast<CommandId>(id)) {
    case CommandId::kBaseControl: {
      if (data.size() != 4) return parser_.count_malformed();
      const BaseControl c{static_cast<std::int16_t>(get_u16(data.data())),
                          static_cast<std::int16_t>(get_u16(data.data() + 2))};
      const Twist t = from_base_control(c);
      const double half = kWheelbaseM / 2.0;
      target_left_mps_ = std::clamp(t.v_mps - t.w_radps * half, -kMaxSpeedMps, kMaxSpeedMps);
      target_right_mps_ = std::clamp(t.v_mps + t.w_radps * half, -kMaxSpeedMps, kMaxSpeedMps);
      truth_.last_command = c;
      ++truth_.commands;
      truth_.last_command_ns = now_ns_;
      break;
    }
    case CommandId::kRequestExtra:
      if (data.size() != 2) return parser_.count_malformed();
      pending_extra_ |= get_u16(data.data());
      break;
    case CommandId::kGetControllerGain:
      if (data.size() != 1) return parser_.count_malformed();
      pending_gain_ = true;
      break;
    case CommandId::kSound:
    case CommandId::kSoundSequence:
    case CommandId::kGeneralPurposeOutput:
    case CommandId::kSetControllerGain:
      break;  // accepted; no effect on motion
    default:
      parser_.count_unknown();
      break;
  }
}

void KobukiSim::integrate(double dt_s) {
  if (dt_s <= 0) return;
  const double alpha = 1.0 - std::exp(-dt_s / options_.motor_time_constant_s);
  const double max_dv = options_.wheel_accel_limit_mps2 * dt_s;
  auto approach = [&](double actual, double target) {
    const double lagged = actual + alpha * (target - actual);
    return std::clamp(lagged, actual - max_dv, actual + max_dv);
  };
  const bool dropped = wheel_drop_ != 0;  // lifted wheels do not move the robot
  double left = dropped ? 0.0 : approach(truth_.left_mps, target_left_mps_);
  double right = dropped ? 0.0 : approach(truth_.right_mps, target_right_mps_);
  truth_.left_mps = left;
  truth_.right_mps = right;
  // Encoders count wheel rotation; slip makes the ground motion differ from it.
  left_ticks_ += left * dt_s / kMetersPerTick;
  right_ticks_ += right * dt_s / kMetersPerTick;
  if (options_.slip_fraction > 0) {
    std::normal_distribution<double> slip(1.0, options_.slip_fraction);
    left *= slip(rng_);
    right *= slip(rng_);
  }
  const double v = (left + right) / 2.0;
  const double w = (right - left) / kWheelbaseM;
  kobuki::Pose2d& p = truth_.pose;
  const kobuki::Pose2d before = p;
  const double mid = p.yaw_rad + w * dt_s / 2.0;
  p.x_m += v * std::cos(mid) * dt_s;
  p.y_m += v * std::sin(mid) * dt_s;
  p.yaw_rad = kobuki::wrap_angle(p.yaw_rad + w * dt_s);
  heading_rad_ += w * dt_s;
  truth_.v_mps = v;
  truth_.w_radps = w;
  if (options_.clearance) {
    double toward = 0, toward_before = 0;
    const TimeNs at = now_ns_ + static_cast<TimeNs>(dt_s * 1e9);
    double gap = options_.clearance(p, at, toward);
    if (gap < 0 && gap < options_.clearance(before, at, toward_before)) {
      // Pushing into a wall or a person: the wheels slip (the encoders count on), the base stays.
      p.x_m = before.x_m, p.y_m = before.y_m;
      truth_.v_mps = 0;
      gap = options_.clearance(p, at, toward);
    }
    // The bumper ring covers the front half: right, centre, left (0x01, 0x02, 0x04).
    constexpr double kTouchM = 0.005, kCentreRad = 0.5, kSideRad = 1.7;
    const double a = kobuki::wrap_angle(toward - p.yaw_rad);
    contact_ = gap > kTouchM || std::abs(a) > kSideRad ? 0
               : std::abs(a) <= kCentreRad             ? 0x02
               : a > 0                                 ? 0x04
                                                       : 0x01;
  }
}

void KobukiSim::write_frame(const CommandFrame& frame) {
  if (!pty_.is_open()) return;
  std::uint8_t out[kMaxFrame];
  std::size_t n = 0;
  bool corrupted = false;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::uint8_t b : frame.bytes()) {
    if (drop_p_ > 0 && u(rng_) < drop_p_) {
      corrupted = true;
      continue;
    }
    if (corrupt_p_ > 0 && u(rng_) < corrupt_p_) {
      b ^= static_cast<std::uint8_t>(1u << std::uniform_int_distribution<int>(0, 7)(rng_));
      corrupted = true;
    }
    out[n++] = b;
  }
  if (corrupted) corrupted_packets_.fetch_add(1);
  const ssize_t w = ::write(pty_.master_fd(), out, n);
  (void)w;  // a full buffer (nobody reading) drops the packet, as a real link would
}

void KobukiSim::emit_feedback() {
  if (silent_ || !pty_.is_open()) return;
  CommandFrame f;  // the framing is the same in both directions
  std::uint8_t basic[15] = {};
  const auto ms = static_cast<std::uint16_t>(((now_ns_ - start_ns_) / kNsPerMs) & 0xFFFF);
  put_u16(basic, ms);
  basic[2] = bumper_ | contact_;
  basic[3] = wheel_drop_;
  basic[4] = cliff_;
  put_u16(basic + 5, static_cast<std::uint16_t>(static_cast<std::int64_t>(std::floor(left_ticks_)) & 0xFFFF));
  put_u16(basic + 7,
          static_cast<std::uint16_t>(static_cast<std::int64_t>(std::floor(right_ticks_)) & 0xFFFF));
  auto pwm = [](double wheel_mps) {
    return static_cast<std::uint8_t>(
        static_cast<std::int8_t>(std::clamp(wheel_mps / kMaxSpeedMps * 100.0, -100.0, 100.0)));
  };
  basic[9] = pwm(truth_.left_mps);
  basic[10] = pwm(truth_.right_mps);
  basic[11] = 0;
  basic[12] = kChargerDischarging;
  basic[13] = static_cast<std::uint8_t>(std::clamp(std::lround(battery_v_ * 10.0), 0L, 255L));
  basic[14] = 0;
  f.append(static_cast<std::uint8_t>(FeedbackId::kBasicSensorData), basic);

  const std::uint8_t docking[3] = {0, 0, 0};
  f.append(static_cast<std::uint8_t>(FeedbackId::kDockingIr), docking);

  std::uint8_t inertial[7] = {};
  const double heading_cdeg = kobuki::wrap_angle(heading_rad_) * 180.0 / std::numbers::pi * 100.0;
  put_u16(inertial, static_cast<std::uint16_t>(static_cast<std::int16_t>(std::lround(heading_cdeg))));
  put_u16(inertial + 2, static_cast<std::uint16_t>(static_cast<std::int16_t>(std::lround(std::clamp(
                            truth_.w_radps * 180.0 / std::numbers::pi * 100.0, -32768.0, 32767.0)))));
  f.append(static_cast<std::uint8_t>(FeedbackId::kInertial), inertial);

  std::uint8_t cliff[6];
  put_u16(cliff, (cliff_ & kCliffRight) ? 0 : kCliffFloorAdc);
  put_u16(cliff + 2, (cliff_ & kCliffCentre) ? 0 : kCliffFloorAdc);
  put_u16(cliff + 4, (cliff_ & kCliffLeft) ? 0 : kCliffFloorAdc);
  f.append(static_cast<std::uint8_t>(FeedbackId::kCliff), cliff);

  const auto amps = [](double wheel_mps) {
    return static_cast<std::uint8_t>(std::min(255.0, 5.0 + 40.0 * std::abs(wheel_mps)));
  };
  const std::uint8_t current[2] = {amps(truth_.left_mps), amps(truth_.right_mps)};
  f.append(static_cast<std::uint8_t>(FeedbackId::kCurrent), current);

  std::uint8_t gyro[2 + 6 * 2];
  gyro[0] = gyro_frame_++;
  gyro[1] = 6;  // two samples of three axes
  const double rate_digits = truth_.w_radps * 180.0 / std::numbers::pi / kGyroDigitDegps;
  for (int s = 0; s < 2; ++s) {
    put_u16(gyro + 2 + 6 * s, 0);
    put_u16(gyro + 4 + 6 * s, 0);
    put_u16(gyro + 6 + 6 * s, static_cast<std::uint16_t>(
                                  static_cast<std::int16_t>(std::clamp(rate_digits, -32768.0, 32767.0))));
  }
  f.append(static_cast<std::uint8_t>(FeedbackId::kRawGyro), gyro);

  std::uint8_t gpi[16] = {};
  f.append(static_cast<std::uint8_t>(FeedbackId::kGeneralPurposeInput), gpi);
  write_frame(f);
  feedback_packets_.fetch_add(1);

  if (pending_extra_ != 0 || pending_gain_) {
    CommandFrame extra;
    auto version = [](const Version& v) {
      std::array<std::uint8_t, 4> d{v.patch, v.minor, v.major, 0};
      return d;
    };
    if (pending_extra_ & kRequestHardwareVersion) {
      extra.append(static_cast<std::uint8_t>(FeedbackId::kHardwareVersion), version(options_.hardware));
    }
    if (pending_extra_ & kRequestFirmwareVersion) {
      extra.append(static_cast<std::uint8_t>(FeedbackId::kFirmwareVersion), version(options_.firmware));
    }
    if (pending_extra_ & kRequestUdid) {
      std::uint8_t udid[12];
      put_u32(udid, 0x12345678);
      put_u32(udid + 4, 0x9abcdef0);
      put_u32(udid + 8, 0x0badf00d);
      extra.append(static_cast<std::uint8_t>(FeedbackId::kUdid), udid);
    }
    if (pending_gain_) {
      std::uint8_t info[13];
      info[0] = 0;
      put_u32(info + 1, 100000);
      put_u32(info + 5, 100);
      put_u32(info + 9, 2000);
      extra.append(static_cast<std::uint8_t>(FeedbackId::kControllerInfo), info);
    }
    write_frame(extra);
    pending_extra_ = 0;
    pending_gain_ = false;
  }
}

KobukiTruth KobukiSim::truth() const {
  std::lock_guard lock(mutex_);
  return truth_;
}

void KobukiSim::set_pose(const kobuki::Pose2d& pose) {
  std::lock_guard lock(mutex_);
  truth_.pose = pose;
}
void KobukiSim::set_bumper(std::uint8_t flags) {
  std::lock_guard lock(mutex_);
  bumper_ = flags;
}
void KobukiSim::set_cliff(std::uint8_t flags) {
  std::lock_guard lock(mutex_);
  cliff_ = flags;
}
void KobukiSim::set_wheel_drop(std::uint8_t flags) {
  std::lock_guard lock(mutex_);
  wheel_drop_ = flags;
}
void KobukiSim::set_battery_v(double volts) {
  std::lock_guard lock(mutex_);
  battery_v_ = volts;
}
void KobukiSim::set_silent(bool silent) {
  std::lock_guard lock(mutex_);
  silent_ = silent;
}
void KobukiSim::set_byte_faults(double corrupt_probability, double drop_probability) {
  std::lock_guard lock(mutex_);
  corrupt_p_ = corrupt_probability;
  drop_p_ = drop_probability;
}
void KobukiSim::unplug() {
  std::lock_guard lock(mutex_);
  pty_.close();  // the base keeps its last command: whether the firmware times out is unconfirmed
}
Status KobukiSim::replug() {
  std::lock_guard lock(mutex_);
  parser_.reset();
  if (lockstep_) {
    if (peer_ >= 0) ::close(peer_);
    peer_ = -1;
    return pty_.open_socketpair(peer_);
  }
  return pty_.open(options_.link);
}

int KobukiSim::take_peer() {
  std::lock_guard lock(mutex_);
  const int fd = peer_;
  peer_ = -1;
  return fd;
}

}  // namespace followd::sim
