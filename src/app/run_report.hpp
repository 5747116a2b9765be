// SPDX-License-Identifier: Apache-2.0
// The measures of a simulated run, one home for them: the samples taken from the robot's tick records and
// the world's ground truth (make_sample), the figures computed from them (distance error, tracking,
// reacquisition, contacts, whom the track sat on, calm following, stops, the command after the person is
// gone), the scenario's bars and the fault plan's, and the report's JSON. Shared by `followd sim` and the
// scenario suite (which reads the JSON).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "app/fault_runner.hpp"
#include "app/trajectory_plot.hpp"
#include "core/config.hpp"
#include "drivers/kobuki/odometry.hpp"
#include "runtime/follow_pipeline.hpp"
#include "sim/scenario.hpp"
#include "sim/world.hpp"

namespace followd::app {

using RunSample = TrajectorySample;

constexpr double kSampleS = 0.05;      // the samples' spacing in simulated time
constexpr double kFaultSettleS = 2.0;  // after a fault is recovered from, the following is judged again

struct RunReport {
  double distance_error_rms_m = 0;
  double min_distance_m = 1e9;
  double tracked_fraction = 0;
  double max_reacquire_s = 0;
  int collisions = 0;
  int contacts = 0;  // the robot's body touching anything: a person, a wall, a pillar
  std::vector<std::string> contact_with;
  std::uint64_t identity_switches = 0;  // the tracker's: times the followed track id changed
  double followed_other_s = 0;          // the robot following someone else than the target
  double hidden_s = 0;                  // the person out of every camera's sight behind a body or a wall
  struct Followed {
    double from_s = 0, to_s = 0;
    int who = -2;
  };
  std::vector<Followed> followed;  // whom the track sat on, interval by interval
  double time_lost_s = 0;
  double stopped_after_gone_s = -1;
  double commanded_stop_after_gone_s = -1;                // when the command to the base reached zero speed
  double max_command_v_mps = 0, max_command_w_radps = 0;  // largest |v| and |ω| sent to the base
  double cpu_s = 0;
  double max_tick_ms = 0;
  double jitter_p50_ms = 0, jitter_p99_ms = 0, jitter_max_ms = 0, tick_p99_ms = 0;
  double latency_p50_ms = 0, latency_p99_ms = 0;
  std::map<std::string, double> thread_cpu_s;  // seconds of CPU per thread name
  // Calm following: the follower's switches between follow and hold, and each stop of the person.
  std::uint32_t follow_hold_changes = 0;
  struct Stop {
    double t_s = 0, duration_s = 0;
    double driven_m = 0, turned_rad = 0;  // the robot's motion after the settling time
    double closest_m = 0;                 // the closest approach while the person stands
    bool after_walking = false;           // a stop of a walker (not the stand at the start)
  };
  std::vector<Stop> stops;
  double max_standing_driven_m = 0, max_standing_turned_rad = 0;
  double min_closest_after_stop_m = -1;  // -1: the person never stopped
  double mean_walking_distance_m = 0;
  std::int64_t missed_periods = 0;
  std::uint64_t ticks = 0, observations = 0, dropped_observations = 0;
  // Under a fault plan: the samples in a fault's window are left out of the following figures above.
  std::size_t faulted_samples = 0;
  std::uint32_t stops_after_faults = 0;  // stops not judged: the robot was catching up after a fault
  // Resident memory after the first simulated minute and at the end, and how much of the growth is this
  // report's own samples (kept for the picture and the figures, not the robot's).
  double rss_first_minute_kb = -1, rss_end_kb = -1, samples_kb = 0;
  std::uint64_t telemetry_dropped = 0;
};

struct Bar {
  std::string name;
  bool met = false;
  std::string what;
};

/// One sample at world time `t`: the person's truth, the robot's, the tick's estimate and decisions, whom the
/// track sits on, what the robot touches.
RunSample make_sample(double t, const kobuki::Pose2d& robot, const runtime::TickRecord& rec,
                      const sim::World& world, const Config& config);
/// The figures of a run's samples (the fault-free ones where a fault plan ran).
RunReport compute(const std::vector<RunSample>& samples, const sim::World& world,
                  const FollowerConfig& follower, double latency_s);
/// The scenario's bars, each met or not with what was measured.
std::vector<Bar> scenario_bars(const RunReport& r, const sim::Scenario& sc, const FollowerConfig& f);
/// The fault plan's bars: each fault noticed and recovered from within its bound, memory not growing.
void add_fault_bars(const RunReport& r, const FaultRunner& runner, double ran_s, std::vector<Bar>& bars);
/// report.json.
std::string report_json(const RunReport& r, const std::vector<Bar>& bars, const sim::Scenario& sc,
                        double duration_s, const std::string& picture, const std::string& cameras,
                        bool lockstep, double wall_s, const FaultRunner* faults);

}  // namespace followd::app
