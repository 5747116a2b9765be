// SPDX-License-Identifier: Apache-2.0
// A simulated Kobuki base on a pseudo-terminal: parses commands with the protocol's rules, integrates
// differential-drive motion with motor lag, acceleration limits, slip and encoder quantisation, and streams
// feedback at 50 Hz. Tests inject contact events, byte faults, silence, unplugging and a low battery.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <random>
#include <string>
#include <thread>

#include "core/time.hpp"
#include "drivers/kobuki/diff_drive.hpp"
#include "drivers/kobuki/odometry.hpp"
#include "drivers/kobuki/parser.hpp"
#include "sim/pty.hpp"

namespace followd::sim {

struct KobukiSimOptions {
  std::string link;  // symlink to create for the slave side; empty = none
  double motor_time_constant_s = 0.08;
  double wheel_accel_limit_mps2 = 1.5;
  double slip_fraction = 0.0;  // std-dev of the per-sample wheel slip (0.01 = 1 %)
  std::uint32_t seed = 1;
  kobuki::Version hardware{1, 0, 4};
  kobuki::Version firmware{1, 2, 0};
  double battery_v = 16.2;
  /// The world around the base: the gap from its round body at a pose (at the robot's clock's `now_ns`) to
  /// the nearest body or wall, negative when overlapping, and the direction toward it (world frame).
  /// The base does not move into what it touches, and its bumpers press. Null: an open floor.
  std::function<double(const kobuki::Pose2d&, TimeNs now_ns, double& direction_rad)> clearance;
};

struct KobukiTruth {
  kobuki::Pose2d pose;
  double v_mps = 0, w_radps = 0;       // actual motion of the centre
  double left_mps = 0, right_mps = 0;  // actual wheel speeds
  kobuki::BaseControl last_command;
  std::uint64_t commands = 0;  // Base Control commands received
  TimeNs last_command_ns = 0;
};

/// Thread-safe: the injection and truth calls may come from any thread while the simulator runs.
class KobukiSim {
 public:
  explicit KobukiSim(KobukiSimOptions options = {});
  ~KobukiSim();
  KobukiSim(const KobukiSim&) = delete;
  KobukiSim& operator=(const KobukiSim&) = delete;

  [[nodiscard]] Status open();
  /// Instead of a pseudo-terminal, one end of a socketpair for a lockstep caller; `peer` is the base's end of
  /// the cable (for hal::make_fd_link).
  [[nodiscard]] Status open_lockstep(int& peer) {
    lockstep_ = true;
    return pty_.open_socketpair(peer);
  }
  /// Lockstep: the base's end of a cable plugged back in by replug(), once (-1: none).
  int take_peer();
  /// Runs the simulator in real time in its own thread.
  void start();
  void stop();
  /// Advances the simulation to `now_ns` (reads commands, integrates, emits due feedback). Used by the
  /// thread, or directly by a lockstep caller.
  void service(TimeNs now_ns);
  const std::string& path() const { return pty_.path(); }

  KobukiTruth truth() const;
  void set_pose(const kobuki::Pose2d& pose);
  void set_bumper(std::uint8_t flags);
  void set_cliff(std::uint8_t flags);
  void set_wheel_drop(std::uint8_t flags);
  void set_battery_v(double volts);
  void set_silent(bool silent);  // stop streaming, keep the port
  /// Per-byte probabilities of flipping one bit and of dropping the byte on the way to the host.
  void set_byte_faults(double corrupt_probability, double drop_probability);
  /// Closes the pseudo-terminal, as if the USB cable were pulled; `replug` opens a new one at the same link.
  void unplug();
  [[nodiscard]] Status replug();
  std::uint64_t feedback_packets() const { return feedback_packets_.load(); }
  std::uint64_t corrupted_packets() const { return corrupted_packets_.load(); }

 private:
  void read_commands();
  void handle_command(std::uint8_t id, std::span<const std::uint8_t> data);
  void integrate(double dt_s);
  void emit_feedback();
  void emit_extra(std::uint16_t flags);
  void write_frame(const kobuki::CommandFrame& frame);

  KobukiSimOptions options_;
  mutable std::mutex mutex_;
  Pty pty_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  kobuki::PacketParser parser_;
  std::mt19937 rng_;
  KobukiTruth truth_;
  double target_left_mps_ = 0, target_right_mps_ = 0;
  double left_ticks_ = 0, right_ticks_ = 0;  // exact accumulated encoder position
  double heading_rad_ = 0;                   // for the gyro, unwrapped
  TimeNs now_ns_ = 0, next_feedback_ns_ = 0, start_ns_ = 0;
  std::uint8_t bumper_ = 0, cliff_ = 0, wheel_drop_ = 0, gyro_frame_ = 0;
  std::uint8_t contact_ = 0;  // the bumpers the world presses (bumper_: those pressed by hand)
  double battery_v_;
  bool silent_ = false;
  bool lockstep_ = false;
  int peer_ = -1;  // lockstep: the new cable's base end, until the driver takes it
  double corrupt_p_ = 0, drop_p_ = 0;
  std::uint16_t pending_extra_ = 0;
  bool pending_gain_ = false;
  std::atomic<std::uint64_t> feedback_packets_{0}, corrupted_packets_{0};
};

}  // namespace followd::sim
