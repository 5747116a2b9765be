// SPDX-License-Identifier: Apache-2.0
// The measures of a simulated run, one home for them: the samples taken from the robot's tick records and
// the world's ground truth (make_sample), the figures computed from them (distance error, tracking,
// reacquisition, contacts, whom the track sat on, calm following, stops, the command after the person is
// gone), the scenario's bars and the fault plan's, and the report's JSON. Shared by `followd sim` and the
// scenario suite (which reads the JSON).
#pragma once

#include <cstdint>
#include <deque>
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

constexpr double kSampleS = 0.05;         // the samples' spacing in simulated time
constexpr double kFaultSettleS = 2.0;     // after a fault is recovered from, the following is judged again
constexpr std::size_t kMaxListed = 1000;  // a report lists this many stops, contacts and followed intervals

struct RunReport {
  double distance_error_rms_m = 0;
  double min_distance_m = 1e9;
  double tracked_fraction = 0;
  double max_reacquire_s = 0;
  int collisions = 0;
  int contacts = 0;                       // the robot's body touching anything: a person, a wall, a pillar
  std::vector<std::string> contact_with;  // the first kMaxListed contacts
  // Judged on the truth (CLEAR-MOT's identity switches, from the followed track's side): the times the
  // person the followed track sits on changes from one person to another while the robot follows it, so
  // that a track that slides onto someone else counts.
  std::uint64_t identity_switches = 0;
  std::uint64_t followed_track_changes = 0;  // the tracker's own: times the followed track's id changed
  double followed_other_s = 0;               // the robot following someone else than the target
  double hidden_s = 0;                       // the person out of every camera's sight behind a body or a wall
  struct Followed {
    double from_s = 0, to_s = 0;
    int who = -2;
  };
  std::vector<Followed> followed;      // whom the track sat on, interval by interval (the first kMaxListed)
  std::uint64_t followed_changes = 0;  // the intervals, listed or not
  double time_lost_s = 0;
  double stopped_after_gone_s = -1;
  double commanded_stop_after_gone_s = -1;                // when the command to the base reached zero speed
  double max_command_v_mps = 0, max_command_w_radps = 0;  // largest |v| and |ω| sent to the base
  double cpu_s = 0;
  double max_tick_ms = 0;
  double jitter_p50_ms = 0, jitter_p99_ms = 0, jitter_max_ms = 0, tick_p99_ms = 0;
  double latency_p50_ms = 0, latency_p99_ms = 0;
  std::map<std::string, double> thread_cpu_s;  // seconds of CPU per thread name
  // Each camera's frames: processed, and skipped by the capture (a newer frame was waiting: dropped).
  struct CameraFigures {
    std::string name;
    std::uint64_t frames = 0, skipped = 0, corrupt = 0, tracked = 0, idle = 0;
  };
  std::vector<CameraFigures> cameras;
  // Calm following: the follower's switches between follow and hold, and each stop of the person.
  std::uint32_t follow_hold_changes = 0;
  struct Stop {
    double t_s = 0, duration_s = 0;
    double driven_m = 0, turned_rad = 0;  // the robot's motion after the settling time
    double closest_m = 0;                 // the closest approach while the person stands
    bool after_walking = false;           // a stop of a walker (not the stand at the start)
  };
  std::vector<Stop> stops;  // the first kMaxListed; the figures below are over every stop
  std::uint32_t stop_count = 0;
  std::uint32_t stops_after_walking = 0;
  double max_after_walking_driven_m = 0, max_after_walking_turned_rad = 0;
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
  std::vector<double> rss_hourly_kb;  // at every simulated hour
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
/// The figures of a run, taken sample by sample as the run goes: its memory is a few counters and the
/// report's bounded lists, however long the run. The samples come in time order, each with `faulted` set.
class RunMeasures {
 public:
  RunMeasures(const sim::World& world, const FollowerConfig& follower);
  void add(const RunSample& s);
  /// The figures so far. `latency_s`: the run's frame-to-command latency, which the follower's speed-aware
  /// standoff plans for (known at the end of the run; the distance error is kept as sums that take it then).
  RunReport report(double latency_s) const;
  std::size_t samples() const { return count_; }

 private:
  void end_stop();

  const sim::Scenario& sc_;
  FollowerConfig follower_;
  std::vector<std::string> names_;  // the people's
  RunReport r_;
  std::size_t count_ = 0;
  RunSample prev_{};
  // The distance error while walking: e = d - aim(0), aim(L) = aim(0) + v·L (v the aim's speed term).
  double sum_e2_ = 0, sum_ev_ = 0, sum_v2_ = 0, sum_standoff2_ = 0, walking_sum_ = 0;
  std::uint64_t walking_n_ = 0, seen_ = 0, tracked_ = 0;
  bool in_collision_ = false;
  int last_wearer_ = -1;  // whom the followed track last sat on while followed (-1: nobody yet)
  std::vector<bool> occlusion_done_;
  double hidden_back_s_ = -1;  // the earliest return into view not yet tracked again (-1: none)
  bool walked_ = false;
  double last_faulted_s_ = -1e18;
  bool in_stop_ = false;
  RunReport::Stop stop_{};
  double stop_last_s_ = 0;
  bool stop_after_fault_ = false;
  bool past_gone_ = false;  // a sample at or after the person was gone was seen
};

/// The figures of a run's samples (the fault-free ones where a fault plan ran): RunMeasures over them.
RunReport compute(const std::vector<RunSample>& samples, const sim::World& world,
                  const FollowerConfig& follower, double latency_s);

/// The samples a run's picture draws, at most `capacity`: when full, every other one goes and from then on
/// only one in twice as many is kept, so that a day's run is drawn from as much memory as a short one.
class PictureSamples {
 public:
  explicit PictureSamples(std::size_t capacity = 1 << 15) : capacity_(capacity) {}
  void add(const RunSample& s);
  const std::vector<RunSample>& samples() const { return kept_; }
  /// The memory the kept samples have filled (its high-water mark).
  std::size_t bytes() const { return most_ * sizeof(RunSample); }

 private:
  std::size_t capacity_;
  std::size_t stride_ = 1, seen_ = 0, most_ = 0;
  std::vector<RunSample> kept_;
};

/// A run's samples on their way to its measures and its picture. Under a fault plan each is held until every
/// fault that began before it has ended and had its time to recover, so that whether it lies in a fault's
/// window (FaultRunner::faulted) is known when the measures take it: a few seconds of samples, not the run.
class SampleFlow {
 public:
  SampleFlow(RunMeasures& measures, PictureSamples& picture, const FaultRunner* runner);
  void add(const RunSample& s);
  void finish();  // every held sample on its way
  double last_s() const { return last_s_; }

 private:
  void release();

  RunMeasures& measures_;
  PictureSamples& picture_;
  const FaultRunner* runner_;
  double horizon_s_ = 0;
  double last_s_ = 0;
  std::deque<RunSample> held_;
};
/// The scenario's bars, each met or not with what was measured.
std::vector<Bar> scenario_bars(const RunReport& r, const sim::Scenario& sc, const FollowerConfig& f);
/// The fault plan's bars: each fault noticed and recovered from within its bound, memory not growing.
void add_fault_bars(const RunReport& r, const FaultRunner& runner, double ran_s, std::vector<Bar>& bars);
/// report.json.
std::string report_json(const RunReport& r, const std::vector<Bar>& bars, const sim::Scenario& sc,
                        double duration_s, const std::string& picture, const std::string& cameras,
                        bool lockstep, double wall_s, const FaultRunner* faults);

}  // namespace followd::app
