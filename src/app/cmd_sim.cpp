// SPDX-License-Identifier: Apache-2.0
// `followd sim`: the whole daemon against the simulated world, in real time, with a report and a picture.
#include <malloc.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "app/cli.hpp"
#include "app/config_load.hpp"
#include "app/daemon.hpp"
#include "app/fault_runner.hpp"
#include "app/lockstep.hpp"
#include "app/run_report.hpp"
#include "app/signals.hpp"
#include "app/trajectory_plot.hpp"
#include "core/atomic_file.hpp"
#include "core/json.hpp"
#include "core/log.hpp"
#include "core/thread_cpu.hpp"
#include "record/foxglove.hpp"
#include "runtime/control_loop.hpp"
#include "sim/kobuki_sim.hpp"
#include "sim/synthetic_camera.hpp"
#include "sim/world.hpp"
#include "sim/world_scene.hpp"

namespace followd::app {
namespace {

using Sample = RunSample;
using Report = RunReport;

constexpr double kMaxDurationS = 7 * 24 * 3600.0;  // the measures' memory is bounded: any length will do
const char* const kInvalidReload = "follower.standoff_m=99";  // out of range: the loader refuses it

std::vector<Report::CameraFigures> camera_figures(const runtime::Robot& robot) {
  std::vector<Report::CameraFigures> out;
  for (const auto& camera : robot.cameras()) {
    const runtime::CameraStats st = camera->stats();
    out.push_back(
        {runtime::camera_thread_name(camera->id()), st.frames, st.skipped, st.corrupt, st.tracked, st.idle});
  }
  return out;
}

double rss_kb() {
  std::ifstream in("/proc/self/statm");
  long pages = 0, resident = 0;
  in >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE)) / 1024.0;
}

RobotState robot_state(runtime::Robot& robot, double t_s, const kobuki::Pose2d& truth,
                       std::uint64_t rejected_reloads) {
  RobotState s;
  s.t_s = t_s;
  s.base = robot.kobuki().latest();
  if (robot.imu()) s.imu = robot.imu()->latest();
  if (robot.lidar()) s.lidar = robot.lidar()->latest();
  for (const auto& c : robot.cameras()) s.cameras[static_cast<std::size_t>(c->id())] = c->stats();
  s.rec = robot.loop().records().load();
  s.revision = robot.revision();
  s.rejected_reloads = rejected_reloads;
  s.truth = truth;
  return s;
}

// The simulated world's ground truth in a recording: its own channel, a SceneUpdate every 0.1 s (the walls
// and pillars in the first).
runtime::RobotOptions::Channel world_channel() {
  return {"/sim/world", "foxglove.SceneUpdate", record::schema::kSceneUpdate};
}

void record_world(runtime::Recorder* recorder, const sim::World& world, double t, TimeNs stamp_ns,
                  const kobuki::Pose2d& robot, double& next_s) {
  if (recorder == nullptr || t + 1e-9 < next_s) return;
  const bool first = next_s == 0;
  next_s = t + 0.1;
  recorder->publish(0, stamp_ns, sim::world_scene_json(world, t, stamp_ns, robot, first));
}

// The tracker's tracks in the world, seen from the robot's true pose.
void add_tracks(PlotTracks& tracks, const runtime::TickRecord& rec, const kobuki::Pose2d& robot) {
  for (std::size_t i = 0; i < rec.tracks.count; ++i) {
    const tracking::PersonTrack& p = rec.tracks.tracks[i];
    tracks.add(p.id, p.followed, p.x_m, p.y_m, robot.x_m, robot.y_m, robot.yaw_rad);
  }
}

// The control loop's figures of a run.
void add_loop_figures(Report& r, const runtime::LoopStats& stats) {
  r.max_tick_ms = static_cast<double>(stats.max_tick_ns) / 1e6;
  r.jitter_p50_ms = static_cast<double>(stats.jitter.percentile(0.5)) / 1e6;
  r.jitter_p99_ms = static_cast<double>(stats.jitter.percentile(0.99)) / 1e6;
  r.jitter_max_ms = static_cast<double>(stats.jitter.max()) / 1e6;
  r.tick_p99_ms = static_cast<double>(stats.duration.percentile(0.99)) / 1e6;
  r.latency_p50_ms = static_cast<double>(stats.latency.percentile(0.5)) / 1e6;
  r.latency_p99_ms = static_cast<double>(stats.latency.percentile(0.99)) / 1e6;
  r.missed_periods = stats.missed_periods;
  r.ticks = stats.ticks;
  r.observations = stats.observations;
}

double process_cpu_s() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) / 1e6;
}

// One robot's picture, bars and report.json in `dir`.
struct Written {
  std::vector<Bar> bars;
  std::string json_path, picture;
};

long long missed(const std::vector<Bar>& bars) {
  return std::count_if(bars.begin(), bars.end(), [](const Bar& b) { return !b.met; });
}
Result<Written> write_run(const Report& r, const sim::Scenario& sc, const sim::World& world,
                          const Config& config, const PictureSamples& picture_samples,
                          const PlotTracks& tracks, double ran_s, const std::string& dir, bool lockstep,
                          double wall_s, const FaultRunner* runner, const std::string& title_name,
                          std::vector<PlotWorld::Walker> robots = {}) {
  Written w;
  w.picture = (std::filesystem::path(dir) / "trajectory.png").string();
  w.json_path = (std::filesystem::path(dir) / "report.json").string();
  char title[256];
  std::snprintf(title, sizeof title, "%s: distance error RMS %.3f m, min distance %.2f m, tracked %.1f %%",
                title_name.c_str(), r.distance_error_rms_m, r.min_distance_m, 100 * r.tracked_fraction);
  PlotWorld plotted = plot_world(world, 0, ran_s);
  plotted.robots = std::move(robots);
  if (auto st = draw_trajectory(picture_samples.samples(), config.follower.standoff_m, title,
                                "person (pale: hidden)", w.picture, plotted, tracks);
      !st) {
    std::fprintf(stderr, "followd sim: %s\n", st.error().message.c_str());
  }
  w.bars = scenario_bars(r, sc, config.follower);
  if (runner) add_fault_bars(r, *runner, ran_s, w.bars);
  if (auto st = write_file_atomically(
          w.json_path, report_json(r, w.bars, sc, ran_s, w.picture, sim_cameras_name(config.sim_cameras),
                                   lockstep, wall_s, runner));
      !st) {
    return st.error();
  }
  return w;
}

void print_missed(const std::vector<Bar>& bars, const char* indent) {
  const long long n = missed(bars);
  if (n == 0) {
    std::printf("%sbars                 all %zu met\n", indent, bars.size());
    return;
  }
  std::printf("%sbars                 %lld of %zu missed:\n", indent, n, bars.size());
  for (const Bar& b : bars) {
    if (!b.met) std::printf("%s  %-20s %s\n", indent, b.name.c_str(), b.what.c_str());
  }
}

int run_fleet(const CommonOptions& common, const sim::Scenario& fleet, const std::string& report_dir,
              std::uint32_t seed, bool check_bars);

}  // namespace

int cmd_sim(const Args& args) {
  std::string scenario_name = "straight", report_dir = "followd-sim-report", faults_path, record_path;
  double duration_s = -1;
  std::uint32_t seed = 1;
  bool lockstep = false, check_bars = false;
  for (std::size_t i = 0; i < args.rest.size(); ++i) {
    const std::string& w = args.rest[i];
    auto value = [&](const char* name) -> const std::string* {
      if (i + 1 >= args.rest.size()) {
        std::fprintf(stderr, "followd sim: %s needs a value\n", name);
        return nullptr;
      }
      return &args.rest[++i];
    };
    if (w == "--scenario") {
      const auto* v = value("--scenario");
      if (!v) return kExitUsage;
      scenario_name = *v;
    } else if (w == "--duration") {
      const auto* v = value("--duration");
      if (!v) return kExitUsage;
      char* end = nullptr;
      duration_s = std::strtod(v->c_str(), &end);
      if (*end != '\0' || !(duration_s > 0 && duration_s <= kMaxDurationS)) {
        std::fprintf(stderr, "followd sim: --duration expects seconds in (0, %.0f] (a week), got '%s'\n",
                     kMaxDurationS, v->c_str());
        return kExitUsage;
      }
    } else if (w == "--report") {
      const auto* v = value("--report");
      if (!v) return kExitUsage;
      report_dir = *v;
    } else if (w == "--record") {
      const auto* v = value("--record");
      if (!v) return kExitUsage;
      if (v->empty() || v->back() == '/') {
        std::fprintf(stderr, "followd sim: --record expects a file name (FILE.mcap), got '%s'\n", v->c_str());
        return kExitUsage;
      }
      record_path = *v;
    } else if (w == "--faults") {
      const auto* v = value("--faults");
      if (!v) return kExitUsage;
      faults_path = *v;
    } else if (w == "--lockstep") {
      lockstep = true;
    } else if (w == "--check-bars") {
      check_bars = true;
    } else if (w == "--seed") {
      const auto* v = value("--seed");
      if (!v) return kExitUsage;
      char* end = nullptr;
      errno = 0;
      const unsigned long n = std::strtoul(v->c_str(), &end, 10);
      if (v->empty() || *end != '\0' || errno != 0 || n > 0xffffffffUL || (*v)[0] == '-') {
        std::fprintf(stderr, "followd sim: --seed expects a number in [0, 4294967295], got '%s'\n",
                     v->c_str());
        return kExitUsage;
      }
      seed = static_cast<std::uint32_t>(n);
    } else {
      std::fprintf(stderr, "followd sim: unexpected argument '%s'\n", w.c_str());
      return kExitUsage;
    }
  }
  CommonOptions common = args.common;
  ConfigLoader loader =
      common.config_given ? load_from_args(common) : load_config("", common.overrides, true);
  if (!report_config_errors(loader)) return kExitConfig;
  Config config = loader.config();
  if (config.tracker.seed == 0) config.tracker.seed = seed;
  // The simulated robot keeps its state (the IMU's calibration profile) with its report, never in the real
  // robot's state directory.
  config.state_dir = report_dir;
  auto scenario = sim::find_scenario(scenario_name);
  if (!scenario) {
    std::fprintf(stderr, "followd sim: %s\n", scenario.error().message.c_str());
    return kExitNoInput;
  }
  if (!scenario->robots.empty()) {
    // A fleet: every robot a whole robot of its own, stepped in turn in one world.
    const char* unsupported = !lockstep              ? "runs in lockstep only (add --lockstep)"
                              : !faults_path.empty() ? "takes no --faults"
                              : !record_path.empty() ? "takes no --record"
                                                     : nullptr;
    if (unsupported != nullptr) {
      std::fprintf(stderr, "followd sim: scenario '%s' is a fleet (robots:): it %s\n", scenario->name.c_str(),
                   unsupported);
      return kExitUsage;
    }
    if (duration_s > 0) scenario->duration_s = duration_s;
    return run_fleet(common, *scenario, report_dir, seed, check_bars);
  }
  if (auto st = sim::check_detector(*scenario, config.detector); !st) {
    std::fprintf(stderr, "followd sim: %s\n", st.error().message.c_str());
    return kExitConfig;
  }
  if (duration_s > 0) scenario->duration_s = duration_s;
  // The faults: the scenario's own and the plan's, those within the run.
  std::vector<sim::FaultEvent> plan = scenario->faults;
  if (!faults_path.empty()) {
    auto loaded = sim::load_fault_plan(faults_path, scenario->duration_s);
    if (!loaded) {
      std::fprintf(stderr, "followd sim: %s\n", loaded.error().message.c_str());
      return kExitConfig;
    }
    for (const sim::FaultEvent& e : *loaded) {
      plan.push_back(e);
      if (e.kind == sim::FaultKind::kOcclusion) scenario->occlusions.push_back({e.start_s, e.end_s()});
    }
  }
  std::erase_if(plan, [&](const sim::FaultEvent& e) { return e.start_s > scenario->duration_s; });
  std::erase_if(scenario->occlusions,
                [&](const sim::Interval& o) { return o.from_s > scenario->duration_s; });
  std::stable_sort(plan.begin(), plan.end(),
                   [](const sim::FaultEvent& a, const sim::FaultEvent& b) { return a.start_s < b.start_s; });
  std::unique_ptr<FaultRunner> runner;
  if (!plan.empty()) runner = std::make_unique<FaultRunner>(plan, config, lockstep ? 0.001 : kSampleS);
  double rss_first_minute_kb = -1;
  double rss_end_kb = -1;  // at the run's end, while the robot still runs (its shutdown frees its buffers)
  std::size_t picture_at_first_minute = 0;
  std::uint64_t telemetry_dropped = 0;
  std::error_code ec;
  std::filesystem::create_directories(report_dir, ec);
  if (ec) {
    std::fprintf(stderr, "followd sim: cannot create %s: %s\n", report_dir.c_str(), ec.message().c_str());
    return kExitIoErr;
  }

  const std::string telemetry_path = (std::filesystem::path(report_dir) / "telemetry.jsonl").string();
  std::filesystem::remove(telemetry_path, ec);  // each run's report has its own log
  // The run's measures, taken as it goes, and the samples its picture draws: bounded however long the run.
  const sim::World report_world(*scenario);
  RunMeasures measures(report_world, config.follower);
  PictureSamples picture_samples;
  SampleFlow samples(measures, picture_samples, runner.get());
  PlotTracks tracks;        // everyone the tracker followed or kept a track of, for the picture
  double next_world_s = 0;  // the recording's next ground truth
  double next_progress = 1.0;
  auto progress = [&](const Sample& s) {
    if (s.t_s < next_progress) return;
    next_progress += 1.0;
    std::fprintf(stderr, "t=%5.1f s  state=%-11s distance=%.2f m  %s\n", s.t_s,
                 control::follower_state_name(s.state), s.distance_m, s.tracked ? "tracked" : "not tracked");
  };
  // Resident memory after the first simulated minute (the bar's base) and at every simulated hour.
  std::vector<double> rss_hourly_kb;
  auto memory = [&](double t) {
    if (t >= 60 && rss_first_minute_kb < 0) {
      rss_first_minute_kb = rss_kb();
      picture_at_first_minute = picture_samples.bytes() + tracks.bytes();
    }
    if (t >= 3600.0 * static_cast<double>(rss_hourly_kb.size() + 1)) rss_hourly_kb.push_back(rss_kb());
  };
  runtime::LoopStats stats;
  std::map<std::string, double>
      per_thread;  // threads of one kind (e.g. the two camera threads) add up by name
  std::uint64_t dropped = 0;
  std::vector<Report::CameraFigures> cameras;
  int stop_signal = 0;
  const auto wall_start = std::chrono::steady_clock::now();
  if (lockstep) {
    LockstepOptions lo;
    lo.seed = seed;
    lo.telemetry_path = telemetry_path;
    lo.record_path = record_path;
    if (!record_path.empty()) lo.record_channels = {world_channel()};
    Lockstep sim(config, *scenario, lo);
    if (auto st = sim.start(); !st) {
      std::fprintf(stderr, "followd sim: %s\n", st.error().message.c_str());
      return kExitSoftware;
    }
    std::fprintf(stderr,
                 "followd sim: scenario '%s' (%s), %.0f s in lockstep on simulated time, seed %u; %s\n",
                 scenario->name.c_str(), scenario->description.c_str(), scenario->duration_s, seed,
                 config.sim_cameras == SimCameras::kRendered ? "rendered frames through the detectors"
                                                             : "detections simulated from ground truth");
    std::uint64_t rejected = 0;
    // A reload in lockstep: the config loaded again (with an invalid override for an invalid one), as the
    // daemon's SIGHUP does, and applied to the robot when valid.
    auto reload = [&](bool valid) {
      CommonOptions c = common;
      if (!valid) c.overrides.push_back(kInvalidReload);
      const ConfigLoader fresh = c.config_given ? load_from_args(c) : load_config("", c.overrides, true);
      if (!fresh.ok()) {
        ++rejected;
        for (const ConfigError& e : fresh.errors()) {
          std::fprintf(stderr, "followd sim: reload rejected: %s\n", e.to_string().c_str());
        }
        return;
      }
      Config next = fresh.config();
      next.state_dir = config.state_dir;
      next.tracker.seed = config.tracker.seed;
      (void)sim.robot().reload(next);
    };
    auto each_step = [&](TimeNs now) {
      if (!runner) return;
      const RobotState st =
          robot_state(sim.robot(), ns_to_s(now - sim.robot().t0_ns()), sim.devices().truth(), rejected);
      runner->apply(
          st, [&](const sim::FaultEvent& e, bool on) { return sim.devices().set_fault(e, on); }, reload);
      runner->observe(st);
    };
    sim.run(
        scenario->duration_s,
        [&](double t, const kobuki::Pose2d& robot, const runtime::TickRecord& rec) {
          const Sample smp = make_sample(t, robot, rec, sim.world(), config);
          samples.add(smp);
          add_tracks(tracks, rec, robot);
          record_world(sim.recorder(), sim.world(), t, rec.now_ns, robot, next_world_s);
          progress(smp);
          memory(t);
        },
        each_step);
    rss_end_kb = rss_kb();
    stats = sim.loop().stats();
    dropped = sim.loop().detections().dropped();
    if (sim.robot().telemetry()) telemetry_dropped = sim.robot().telemetry()->dropped();
    cameras = camera_figures(sim.robot());
    for (const ThreadCpu& t : thread_cpu_times()) per_thread[t.name] += t.cpu_s;
  } else {
    block_termination_signals();
    DaemonOptions options;
    options.common = common;
    options.world = *scenario;
    options.seed = seed;
    options.telemetry_path = telemetry_path;
    options.record_path = record_path;
    if (!record_path.empty()) options.record_channels = {world_channel()};
    Daemon daemon(config, options);
    if (const int rc = daemon.start(); rc != kExitOk) {
      daemon.stop();
      return rc;
    }
    const sim::World& world = *daemon.world();
    std::fprintf(stderr, "followd sim: scenario '%s' (%s), %.0f s in real time; %s\n", scenario->name.c_str(),
                 scenario->description.c_str(), scenario->duration_s,
                 config.sim_cameras == SimCameras::kRendered
                     ? "rendered frames through emulated V4L2 cameras and the IR detector"
                     : "detections simulated from ground truth");
    // A reload in real time is a SIGHUP to the daemon (with an invalid override for an invalid one).
    auto reload = [&](bool valid) {
      if (!valid) daemon.set_reload_overrides({kInvalidReload});
      ::kill(::getpid(), SIGHUP);
    };
    stop_signal = daemon.wait(scenario->duration_s, [&](double t) {
      const runtime::TickRecord rec = daemon.loop().records().load();
      const Sample smp = make_sample(t, daemon.truth(), rec, world, config);
      samples.add(smp);
      add_tracks(tracks, rec, daemon.truth());
      record_world(daemon.robot().recorder(), world, t, rec.now_ns, daemon.truth(), next_world_s);
      progress(smp);
      memory(t);
      if (runner && daemon.simulated()) {
        const RobotState st = robot_state(daemon.robot(), t, daemon.truth(), daemon.rejected_reloads());
        runner->apply(
            st, [&](const sim::FaultEvent& e, bool on) { return daemon.simulated()->set_fault(e, on); },
            reload);
        runner->observe(st);
      }
    });
    rss_end_kb = rss_kb();
    stats = daemon.loop().stats();
    if (daemon.telemetry()) telemetry_dropped = daemon.telemetry()->dropped();
    cameras = camera_figures(daemon.robot());
    for (const ThreadCpu& t : thread_cpu_times()) per_thread[t.name] += t.cpu_s;
    dropped = daemon.loop().detections().dropped();
    daemon.stop();
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  samples.finish();
  Report r = measures.report(static_cast<double>(stats.latency.percentile(0.5)) / 1e9);
  add_loop_figures(r, stats);
  r.rss_first_minute_kb = rss_first_minute_kb;
  r.rss_end_kb = rss_end_kb;
  r.rss_hourly_kb = rss_hourly_kb;
  if (rss_first_minute_kb > 0) {
    r.samples_kb =
        static_cast<double>(picture_samples.bytes() + tracks.bytes() - picture_at_first_minute) / 1024.0;
  }
  r.telemetry_dropped = telemetry_dropped;
  r.cpu_s = process_cpu_s();
  r.thread_cpu_s = per_thread;
  r.cameras = cameras;
  r.dropped_observations = dropped;
  const double ran_s = samples.last_s();
  auto written = write_run(r, *scenario, report_world, config, picture_samples, tracks, ran_s, report_dir,
                           lockstep, wall_s, runner.get(), scenario->name);
  if (!written) {
    std::fprintf(stderr, "followd sim: %s\n", written.error().message.c_str());
    return kExitIoErr;
  }
  const std::vector<Bar>& bars = written->bars;
  const std::string& json_path = written->json_path;
  const std::string& picture = written->picture;
  std::printf("scenario %s, %.1f s%s%s\n", scenario->name.c_str(), ran_s, lockstep ? " in lockstep" : "",
              stop_signal ? " (stopped early)" : "");
  if (lockstep) {
    std::printf("  simulated time       %.1f s in %.2f s of wall time (%.0fx real time)\n", ran_s, wall_s,
                ran_s / std::max(wall_s, 1e-9));
  }
  std::printf("  distance error RMS   %.3f m (to the aimed distance; standoff %.2f m, mean %.2f m walking)\n",
              r.distance_error_rms_m, config.follower.standoff_m, r.mean_walking_distance_m);
  std::printf(
      "  calm                 %u follow/hold changes, %u stops; standing: at most %.3f m driven, %.3f rad "
      "turned; closest after a stop %.2f m\n",
      r.follow_hold_changes, r.stop_count, r.max_standing_driven_m, r.max_standing_turned_rad,
      r.min_closest_after_stop_m);
  std::printf("  min distance         %.2f m, collisions %d\n", r.min_distance_m, r.collisions);
  std::printf(
      "  identity             followed someone else %.2f s, %llu identity switches (judged on the truth), "
      "%llu changes of the followed track (the tracker's)\n",
      r.followed_other_s, static_cast<unsigned long long>(r.identity_switches),
      static_cast<unsigned long long>(r.followed_track_changes));
  std::printf("  tracked fraction     %.3f, max reacquire %.2f s, time lost %.1f s\n", r.tracked_fraction,
              r.max_reacquire_s, r.time_lost_s);
  if (scenario->gone_at_s >= 0) {
    std::printf("  stopped after gone   %.2f s (commanded zero speed after %.2f s)\n", r.stopped_after_gone_s,
                r.commanded_stop_after_gone_s);
  }
  std::printf("  control loop         %llu ticks, %lld missed periods, max tick %.2f ms, CPU %.1f %%\n",
              static_cast<unsigned long long>(r.ticks), static_cast<long long>(r.missed_periods),
              r.max_tick_ms, 100 * r.cpu_s / std::max(ran_s, 1e-9));
  std::printf("  tick period jitter   p50 %.3f ms, p99 %.3f ms, max %.3f ms; tick duration p99 %.3f ms\n",
              r.jitter_p50_ms, r.jitter_p99_ms, r.jitter_max_ms, r.tick_p99_ms);
  std::printf("  frame to command     p50 %.1f ms, p99 %.1f ms\n", r.latency_p50_ms, r.latency_p99_ms);
  std::printf("  cameras              ");
  for (const Report::CameraFigures& c : r.cameras) {
    std::printf("%s %llu frames (%llu tracked, %llu idle), %llu skipped, %llu corrupt  ", c.name.c_str(),
                static_cast<unsigned long long>(c.frames), static_cast<unsigned long long>(c.tracked),
                static_cast<unsigned long long>(c.idle), static_cast<unsigned long long>(c.skipped),
                static_cast<unsigned long long>(c.corrupt));
  }
  std::printf("\n  CPU per thread       ");
  for (const auto& [name, cpu] : per_thread) {
    if (cpu >= 0.01) std::printf("%s %.2f s  ", name.c_str(), cpu);
  }
  if (runner) {
    std::printf(
        "\n  faults               %zu injected; following judged on %zu of %zu samples outside their "
        "windows\n%s",
        runner->records().size(), measures.samples() - r.faulted_samples, measures.samples(),
        runner->table().c_str());
    std::printf(
        "  memory               %.0f kB resident after the first minute, %.0f kB at the end (%.0f kB of it "
        "the "
        "report's samples); %llu telemetry records dropped",
        r.rss_first_minute_kb, r.rss_end_kb, r.samples_kb,
        static_cast<unsigned long long>(r.telemetry_dropped));
    if (!r.rss_hourly_kb.empty()) {
      std::printf("\n  memory by the hour    ");
      for (const double kb : r.rss_hourly_kb) std::printf(" %.0f", kb);
      std::printf(" kB");
    }
  }
  std::printf("\n");
  print_missed(bars, "  ");
  std::printf("  report %s\n  picture %s\n", json_path.c_str(), picture.c_str());
  if (config.telemetry.enabled)
    std::printf("  telemetry %s (followd plot draws it)\n", telemetry_path.c_str());
  if (check_bars && (missed(bars) > 0 || stop_signal)) return kExitFailure;
  return kExitOk;
}

namespace {

// One robot of a fleet: its view of the world, its config, its measures as it runs.
struct FleetMember {
  std::string name, follows, dir;
  Config config;
  sim::Scenario view;
  std::unique_ptr<sim::World> report_world;
  std::unique_ptr<RunMeasures> measures;
  PictureSamples picture;
  std::unique_ptr<SampleFlow> samples;
  PlotTracks tracks;
  std::unique_ptr<Lockstep> sim;
  double next_progress = 0;
  kobuki::Pose2d in_fleet;  // its true pose in the fleet's frame, after its last step
  // Where it drove, in the fleet's frame, for the others' pictures: a point every 0.1 s, or coarser over a
  // long run (at most kMaxPath points: past them every other one goes and the spacing doubles).
  std::vector<std::pair<double, double>> path;
  double path_step_s = 0.1, next_path_s = 0;
  static constexpr std::size_t kMaxPath = 20000;
  void add_path(double t) {
    if (t < next_path_s) return;
    next_path_s = t + path_step_s;
    path.emplace_back(in_fleet.x_m, in_fleet.y_m);
    if (path.size() < kMaxPath) return;
    for (std::size_t i = 0; 2 * i < path.size(); ++i) path[i] = path[2 * i];
    path.resize((path.size() + 1) / 2);
    path_step_s *= 2;
  }
};

// The other robots' paths in robot `k`'s frame.
std::vector<PlotWorld::Walker> other_robots(const std::vector<std::unique_ptr<FleetMember>>& robots,
                                            std::size_t k) {
  const sim::World& world = *robots[k]->report_world;
  std::vector<PlotWorld::Walker> out;
  for (std::size_t j = 0; j < robots.size(); ++j) {
    if (j == k) continue;
    PlotWorld::Walker w{robots[j]->name, {}};
    w.points.reserve(robots[j]->path.size());
    for (const auto& [x, y] : robots[j]->path) {
      const Eigen::Vector2d p = world.from_fleet({x, y});
      w.points.emplace_back(p.x(), p.y());
    }
    out.push_back(std::move(w));
  }
  return out;
}

int run_fleet(const CommonOptions& common, const sim::Scenario& fleet, const std::string& report_dir,
              std::uint32_t seed, bool check_bars) {
  const std::size_t n = fleet.robots.size();
  // The robots' frames interleave in one thread, and so do OpenCV's large buffers: freed at the heap's top,
  // glibc hands them back to the kernel and faults them in again on the next frame (two rendered ArUco
  // robots ran 3.6x one robot's time, a quarter of it in page faults). Keep what was freed, and serve the
  // frames' buffers from the heap.
  (void)::mallopt(M_TRIM_THRESHOLD, 512 << 20);
  (void)::mallopt(M_MMAP_THRESHOLD, 32 << 20);
  sim::FleetBodies bodies(n);
  std::vector<std::unique_ptr<FleetMember>> robots;
  std::error_code ec;
  for (std::size_t k = 0; k < n; ++k) {
    const sim::RobotSpec& spec = fleet.robots[k];
    auto m = std::make_unique<FleetMember>();
    m->name = spec.name;
    m->follows = spec.follows;
    m->dir = (std::filesystem::path(report_dir) / spec.name).string();
    CommonOptions c = common;
    for (std::string& o : sim::fleet_overrides(fleet, k)) c.overrides.push_back(std::move(o));
    const ConfigLoader loader = c.config_given ? load_from_args(c) : load_config("", c.overrides, true);
    if (!loader.ok()) {
      std::fprintf(stderr, "followd sim: robot '%s' (its config with the scenario's set: on top):\n",
                   spec.name.c_str());
      (void)report_config_errors(loader);
      return kExitConfig;
    }
    m->config = loader.config();
    // Each robot's noise and tracker draw from a seed of their own; the first robot's is the run's.
    const std::uint32_t robot_seed = seed + static_cast<std::uint32_t>(k);
    if (m->config.tracker.seed == 0) m->config.tracker.seed = robot_seed;
    m->config.state_dir = m->dir;
    m->view = sim::fleet_view(fleet, k);
    if (auto st = sim::check_detector(m->view, m->config.detector); !st) {
      std::fprintf(stderr, "followd sim: robot '%s': %s\n", spec.name.c_str(), st.error().message.c_str());
      return kExitConfig;
    }
    std::filesystem::create_directories(m->dir, ec);
    if (ec) {
      std::fprintf(stderr, "followd sim: cannot create %s: %s\n", m->dir.c_str(), ec.message().c_str());
      return kExitIoErr;
    }
    LockstepOptions lo;
    lo.seed = robot_seed;
    lo.telemetry_path = (std::filesystem::path(m->dir) / "telemetry.jsonl").string();
    std::filesystem::remove(lo.telemetry_path, ec);
    m->report_world = std::make_unique<sim::World>(m->view);
    m->report_world->join_fleet(&bodies, k);
    m->measures = std::make_unique<RunMeasures>(*m->report_world, m->config.follower);
    m->samples = std::make_unique<SampleFlow>(*m->measures, m->picture, nullptr);
    m->sim = std::make_unique<Lockstep>(m->config, m->view, lo);
    m->sim->devices().join_fleet(&bodies, k);
    m->in_fleet = m->report_world->to_fleet({});  // where it starts, before anyone moves
    bodies.set(k, m->in_fleet);
    robots.push_back(std::move(m));
  }
  for (const auto& m : robots) {
    set_thread_log_tag(m->name);  // each robot's log lines say whose they are
    if (auto st = m->sim->start(); !st) {
      set_thread_log_tag("");
      std::fprintf(stderr, "followd sim: robot '%s': %s\n", m->name.c_str(), st.error().message.c_str());
      return kExitSoftware;
    }
  }
  std::fprintf(stderr, "followd sim: fleet scenario '%s' (%s), %zu robots, %.0f s in lockstep, seed %u\n",
               fleet.name.c_str(), fleet.description.c_str(), n, fleet.duration_s, seed);
  const auto wall_start = std::chrono::steady_clock::now();
  for (const auto& m : robots) {
    set_thread_log_tag(m->name);
    m->sim->begin(fleet.duration_s);
  }
  double closest_gap_m = std::numeric_limits<double>::infinity();
  std::pair<std::size_t, std::size_t> closest_pair{0, 0};
  // Every robot steps its millisecond in turn; each one's true pose is a body in the others' worlds.
  for (bool running = true; running;) {
    running = false;
    for (std::size_t k = 0; k < n; ++k) {
      FleetMember& m = *robots[k];
      set_thread_log_tag(m.name);
      running |= m.sim->step([&](double t, const kobuki::Pose2d& robot, const runtime::TickRecord& rec) {
        const Sample smp = make_sample(t, robot, rec, m.sim->world(), m.config);
        m.samples->add(smp);
        add_tracks(m.tracks, rec, robot);
        m.add_path(t);
        if (t >= m.next_progress) {
          m.next_progress += 5.0;
          std::fprintf(stderr, "%-10s t=%5.1f s  state=%-11s distance=%.2f m  %s\n", m.name.c_str(), t,
                       control::follower_state_name(smp.state), smp.distance_m,
                       smp.tracked ? "tracked" : "not tracked");
        }
      });
      m.in_fleet = m.sim->world().to_fleet(m.sim->devices().truth());
      bodies.set(k, m.in_fleet);
    }
    // How near two robots came (between their round bodies: 0 is touching).
    for (std::size_t a = 0; a < n; ++a) {
      for (std::size_t b = a + 1; b < n; ++b) {
        const double gap = std::hypot(robots[a]->in_fleet.x_m - robots[b]->in_fleet.x_m,
                                      robots[a]->in_fleet.y_m - robots[b]->in_fleet.y_m) -
                           2 * sim::kRobotRadiusM;
        if (gap < closest_gap_m) closest_gap_m = gap, closest_pair = {a, b};
      }
    }
  }
  for (const auto& m : robots) {
    set_thread_log_tag(m->name);
    m->sim->end();
  }
  set_thread_log_tag("");
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const double cpu_s = process_cpu_s();

  std::printf("fleet scenario %s, %zu robots, %.1f s in lockstep in %.2f s of wall time\n",
              fleet.name.c_str(), n, fleet.duration_s, wall_s);
  JsonWriter j(4, 2);
  j.begin_object().field("scenario", fleet.name).field("duration_s", fleet.duration_s);
  j.field("mode", "lockstep").field("wall_s", wall_s).field("cpu_s", cpu_s);
  j.key("robots").begin_array();
  bool all_met = true;
  for (std::size_t k = 0; k < n; ++k) {
    const auto& m = robots[k];
    m->samples->finish();
    const runtime::LoopStats stats = m->sim->loop().stats();
    Report r = m->measures->report(static_cast<double>(stats.latency.percentile(0.5)) / 1e9);
    add_loop_figures(r, stats);
    r.cpu_s = cpu_s;  // the whole fleet's: its robots share one thread
    r.cameras = camera_figures(m->sim->robot());
    r.dropped_observations = m->sim->loop().detections().dropped();
    if (m->sim->robot().telemetry()) r.telemetry_dropped = m->sim->robot().telemetry()->dropped();
    const double ran_s = m->samples->last_s();
    auto written = write_run(r, m->view, *m->report_world, m->config, m->picture, m->tracks, ran_s, m->dir,
                             true, wall_s, nullptr, fleet.name + " " + m->name, other_robots(robots, k));
    if (!written) {
      std::fprintf(stderr, "followd sim: %s\n", written.error().message.c_str());
      return kExitIoErr;
    }
    all_met &= missed(written->bars) == 0;
    std::printf("  %s (follows %s)\n", m->name.c_str(), m->follows.c_str());
    std::printf(
        "    distance error RMS %.3f m, tracked %.3f, on someone else %.2f s, %llu identity switches, %d "
        "contacts%s\n",
        r.distance_error_rms_m, r.tracked_fraction, r.followed_other_s,
        static_cast<unsigned long long>(r.identity_switches), r.contacts, r.contacts > 0 ? ":" : "");
    for (const std::string& with : r.contact_with) std::printf("      %s\n", with.c_str());
    print_missed(written->bars, "    ");
    std::printf("    report %s\n", written->json_path.c_str());
    j.begin_object().field("name", m->name).field("follows", m->follows);
    j.field("report", (std::filesystem::path(m->name) / "report.json").string());
    j.field("picture", written->picture);
    j.field("distance_error_rms_m", r.distance_error_rms_m).field("tracked_fraction", r.tracked_fraction);
    j.field("followed_other_s", r.followed_other_s).field("identity_switches", r.identity_switches);
    j.field("min_distance_m", r.min_distance_m).field("contacts", r.contacts);
    j.key("contact_with").begin_array();
    for (const std::string& with : r.contact_with) j.value(with);
    j.end_array();
    j.key("bars").begin_array();
    for (const Bar& b : written->bars)
      j.begin_object().field("bar", b.name).field("met", b.met).field("what", b.what).end_object();
    j.end_array();
    j.field("bars_met", missed(written->bars) == 0).end_object();
  }
  j.end_array();
  j.field("closest_robots_m", closest_gap_m);
  j.key("closest_robots").begin_array().value(robots[closest_pair.first]->name);
  j.value(robots[closest_pair.second]->name).end_array();
  // One picture of the whole fleet, in the scenario's frame: the first robot and its person as in its own
  // picture, the other robots and everyone else beneath.
  {
    const FleetMember& first = *robots[0];
    sim::Scenario at_origin = fleet;
    at_origin.robots[0].x_m = at_origin.robots[0].y_m = at_origin.robots[0].yaw_rad = 0;
    const sim::World world(sim::fleet_view(at_origin, 0));
    std::vector<RunSample> samples = first.picture.samples();
    for (RunSample& smp : samples) {
      const kobuki::Pose2d robot = first.report_world->to_fleet({smp.robot_x, smp.robot_y, smp.robot_yaw});
      const kobuki::Pose2d person = first.report_world->to_fleet({smp.person_x, smp.person_y, 0});
      smp.robot_x = robot.x_m, smp.robot_y = robot.y_m, smp.robot_yaw = robot.yaw_rad;
      smp.person_x = person.x_m, smp.person_y = person.y_m;
    }
    PlotWorld plotted = plot_world(world, 0, fleet.duration_s);
    for (std::size_t k = 1; k < n; ++k) plotted.robots.push_back({robots[k]->name, robots[k]->path});
    plotted.frame = "the scenario's frame, where robots: start: [x, y, yaw] places each robot";
    char title[256];
    std::snprintf(title, sizeof title,
                  "%s: %zu robots (%s and its person in colour), closest two %.2f m apart",
                  fleet.name.c_str(), n, first.name.c_str(), closest_gap_m);
    const std::string picture = (std::filesystem::path(report_dir) / "trajectory.png").string();
    if (auto st = draw_trajectory(samples, first.config.follower.standoff_m, title, first.follows, picture,
                                  plotted, {});
        !st) {
      std::fprintf(stderr, "followd sim: %s\n", st.error().message.c_str());
    }
    j.field("picture", picture);
  }
  j.field("bars_met", all_met).end_object();
  const std::string json_path = (std::filesystem::path(report_dir) / "report.json").string();
  if (auto st = write_file_atomically(json_path, j.take() + "\n"); !st) {
    std::fprintf(stderr, "followd sim: %s\n", st.error().message.c_str());
    return kExitIoErr;
  }
  if (n > 1) {
    std::printf("  closest two robots   %s and %s, %.2f m apart (between their bodies)\n",
                robots[closest_pair.first]->name.c_str(), robots[closest_pair.second]->name.c_str(),
                closest_gap_m);
  }
  std::printf("  report %s\n", json_path.c_str());
  if (check_bars && !all_met) return kExitFailure;
  return kExitOk;
}

}  // namespace

}  // namespace followd::app
