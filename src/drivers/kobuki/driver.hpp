// SPDX-License-Identifier: Apache-2.0
// The Kobuki driver: one thread owns the serial link (handshake, feedback, odometry, link supervision,
// reconnect, command watchdog); the control loop hands it one (v, ω) per tick without blocking.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "core/config.hpp"
#include "core/log.hpp"
#include "core/seqlock.hpp"
#include "drivers/kobuki/diff_drive.hpp"
#include "drivers/kobuki/odometry.hpp"
#include "drivers/kobuki/parser.hpp"
#include "hal/serial_link.hpp"

namespace followd::kobuki {

enum class LinkState : std::uint8_t { kDisconnected, kHandshake, kUp, kIncompatible, kStale };
const char* link_state_name(LinkState s);

enum class BatteryLevel : std::uint8_t { kOk, kLow, kDangerous };

/// What the base last reported; published after every packet, read by other threads without locks.
struct KobukiSnapshot {
  TimeNs stamp_ns = 0;  // monotonic time the packet was parsed
  LinkState link = LinkState::kDisconnected;
  Pose2d pose;
  double v_mps = 0, w_radps = 0;
  std::uint8_t bumper = 0, cliff = 0, wheel_drop = 0, buttons = 0, charger = 0, over_current = 0;
  double battery_v = 0, battery_percent = 0;
  BatteryLevel battery = BatteryLevel::kOk;
  Version hardware, firmware;
  Udid udid;
  bool versions_known = false;
  std::uint64_t packets = 0, checksum_errors = 0, resyncs = 0, malformed = 0, reconnects = 0;
  std::uint64_t odometry_discontinuities = 0;  // reconnects whose gap's motion the odometry could not know
  std::uint64_t commands_written = 0, watchdog_zeros = 0;
  TimeNs last_command_written_ns = 0;  // when the newest Base Control left for the base
  std::uint64_t last_command_seq = 0;  // the control tick it carried
};

/// Battery percentage and level as kobuki_core computes them (hardware.md 1.4).
double battery_percent(double voltage_v, double capacity_v, double dangerous_v);

class KobukiDriver {
 public:
  /// `clock`: the time the driver runs on (default CLOCK_MONOTONIC; the lockstep simulation's clock).
  KobukiDriver(const KobukiConfig& config, std::string device, std::unique_ptr<hal::SerialLink> link,
               std::function<TimeNs()> clock = {});
  ~KobukiDriver();
  KobukiDriver(const KobukiDriver&) = delete;
  KobukiDriver& operator=(const KobukiDriver&) = delete;

  void start();
  /// Sends zero velocity, waits for it to be written, and joins the thread.
  void stop();
  /// Without the thread (lockstep): one round of the driver thread's loop, reading what has arrived (waiting
  /// up to `read_timeout_ns`), sending the pending command and supervising the link.
  void service(TimeNs read_timeout_ns);
  /// Without the thread: sends zero velocity and closes the port.
  void close();

  /// Thread-safe, never blocks: the command for this control tick. `seq` identifies the tick.
  void command(double v_mps, double w_radps, std::uint64_t seq = 0);
  const Mailbox<KobukiSnapshot>& snapshot() const { return snapshot_; }
  KobukiSnapshot latest() const { return snapshot_.load(); }
  /// Driver thread wake-ups so far (for the benchmark).
  std::uint64_t wakeups() const { return wakeups_.load(std::memory_order_relaxed); }

 private:
  struct PendingCommand {
    BaseControl control;
    std::uint64_t seq = 0;
    TimeNs stamp_ns = 0;
  };
  void run();
  bool connect(TimeNs now);
  void disconnect(const char* why, TimeNs now);
  void handle(const Feedback& fb, TimeNs now);
  void send(const CommandFrame& frame);
  void send_base_control(BaseControl c, std::uint64_t seq, TimeNs now);
  void publish();

  KobukiConfig config_;
  std::string device_;
  std::unique_ptr<hal::SerialLink> link_;
  std::function<TimeNs()> clock_;
  Logger log_{"kobuki"};
  std::thread thread_;
  std::atomic<bool> running_{false};
  Mailbox<PendingCommand> pending_;
  std::uint64_t pending_seen_ = 0;
  std::atomic<std::uint64_t> wakeups_{0};
  Mailbox<KobukiSnapshot> snapshot_;

  // Thread-bound state of the driver thread.
  PacketParser parser_;
  Odometry odometry_;
  KobukiSnapshot state_;
  TimeNs last_packet_ns_ = 0, connected_ns_ = 0, next_attempt_ns_ = 0, backoff_ns_ = 0;
  TimeNs last_sample_ns_ = 0;  // the newest encoder sample (a connection attempt without one is no sample)
  bool resuming_ = false;      // the first sample after a reconnect is still to come
  TimeNs last_command_ns_ = 0, last_watchdog_zero_ns_ = 0;
  BaseControl last_sent_;
};

}  // namespace followd::kobuki
