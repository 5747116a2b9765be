// SPDX-License-Identifier: Apache-2.0
// A fault plan run against the simulated robot: each fault started and ended on its device at its time, and
// the robot watched for when it noticed (the device's state in its driver, the safety supervisor's reason, a
// reload's outcome), when it recovered (the device back and the robot following again), and what it did
// meanwhile (its largest command and the distance it drove). Each kind has a documented bound for both.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/json.hpp"
#include "drivers/bno055/bno055.hpp"
#include "drivers/kobuki/driver.hpp"
#include "drivers/lidarlite/lidarlite.hpp"
#include "runtime/follow_pipeline.hpp"
#include "runtime/frame_processor.hpp"
#include "sim/fault_plan.hpp"

namespace followd::app {

/// What the robot shows at one moment, from its drivers' and cameras' lock-free snapshots.
struct RobotState {
  double t_s = 0;  // world time
  kobuki::KobukiSnapshot base;
  bno055::ImuSnapshot imu;
  lidarlite::LidarSnapshot lidar;
  std::array<runtime::CameraStats, 2> cameras{};
  runtime::TickRecord rec;
  std::uint64_t revision = 0, rejected_reloads = 0;
  kobuki::Pose2d truth;
};

struct FaultRecord {
  sim::FaultEvent event;
  bool applied = false;                   // the device took it (false: nothing simulated to fault)
  double started_s = -1, ended_s = -1;    // world time it was started and ended (the plan's, to a step)
  double noticed_s = -1;                  // world time; -1: never
  std::string noticed_by;                 // what showed it
  double recovered_s = -1;                // world time; -1: not (yet)
  double notice_bound_s = 0;              // after the start; < 0: no bound (a fault the bus cannot see)
  double recover_bound_s = 0;             // after the end
  double max_v_mps = 0, max_w_radps = 0;  // the largest command from the start until recovered
  double driven_m = 0;                    // the robot's path meanwhile
  bool noticed_in_time() const;
  bool recovered_in_time() const;
  double notice_delay_s() const { return noticed_s < 0 ? -1 : noticed_s - started_s; }
  double recover_delay_s() const { return recovered_s < 0 ? -1 : recovered_s - ended_s; }
};

class FaultRunner {
 public:
  /// `resolution_s`: how often observe() runs (the bounds allow one period of it).
  FaultRunner(std::vector<sim::FaultEvent> plan, const Config& config, double resolution_s);
  /// Starts (true) or ends a device fault; returns whether a device took it (SimulatedDevices::set_fault).
  using DeviceFn = std::function<bool(const sim::FaultEvent&, bool on)>;
  /// Starts and ends what is due by `now.t_s` (the robot as it is before): device faults through `device`,
  /// reloads through `reload` (true: a valid config).
  void apply(const RobotState& now, const DeviceFn& device, const std::function<void(bool valid)>& reload);
  void observe(const RobotState& s);
  const std::vector<FaultRecord>& records() const { return records_; }
  /// Whether `t_s` falls in a fault's window: from its start until it was recovered from (or its bound ran
  /// out), plus `settle_s`.
  bool faulted(double t_s, double settle_s) const;
  bool all_noticed() const;
  bool all_recovered() const;
  void write_json(JsonWriter& j) const;
  /// One line per kind: count, worst time to notice and to recover, largest command while faulted.
  std::string table() const;

 private:
  bool noticed(const FaultRecord& r, const RobotState& s, std::string& by) const;
  bool recovered(const FaultRecord& r, const RobotState& s) const;
  bool following(const RobotState& s) const;
  struct Baseline {
    RobotState at_start, at_end;
    // A camera's corrupt count as last seen, and its frame count then: frames still on their way when the
    // fault ends may be corrupt too; a good frame after the last corrupt one is the recovery.
    std::uint64_t corrupt_seen = 0, frames_then = 0;
  };
  Config config_;
  double resolution_s_;
  std::vector<FaultRecord> records_;
  std::vector<Baseline> baselines_;
  std::vector<int> phase_;          // 0 pending, 1 running, 2 ended, 3 done
  double last_observation_s_ = -1;  // the newest tick that applied an observation of the person
  kobuki::Pose2d last_truth_;
  bool have_truth_ = false;
};

}  // namespace followd::app
