// SPDX-License-Identifier: Apache-2.0
// Parses the command line and dispatches to the subcommands.
#include "app/cli.hpp"

#include <cstdio>
#include <cstring>
#include <opencv2/core.hpp>
#include <string_view>

#include "core/log.hpp"

namespace followd::app {
namespace {

struct Command {
  const char* name;
  int (*run)(const Args&);
  const char* summary;
  const char* usage;
};

constexpr const char* kCommonHelp =
    "Options for every command:\n"
    "  --config FILE        config file (default /etc/followd/followd.yaml; drop-ins in FILE.d/*.yaml)\n"
    "  --set KEY=VALUE      override one key (repeatable), e.g. --set follower.standoff_m=1.2\n"
    "  --log-level SPEC     e.g. kobuki=debug,*=info\n"
    "  --help               this text\n";

const Command kCommands[] = {
    {"run", cmd_run, "run the daemon (the default command)",
     "followd run [--config FILE] [--set KEY=VALUE]... [--status-file FILE]\n"
     "  Runs the daemon: cameras, detectors, tracker, follower, safety and the Kobuki, IMU and lidar "
     "drivers.\n"},
    {"check-config", cmd_check_config, "check a config file and its drop-ins",
     "followd check-config [FILE] [--set KEY=VALUE]... [--root DIR]\n"
     "  Exits 0 when the configuration is valid and the files it names that the daemon reads at start-up\n"
     "  (the cameras' camera_info) load, 78 with one line per error otherwise.\n"
     "  --root DIR judges a config installed in the staging root DIR: its absolute file paths under DIR.\n"},
    {"print-config", cmd_print_config, "print the effective configuration as YAML",
     "followd print-config [--config FILE | --defaults] [--set KEY=VALUE]... [--annotated]\n"
     "  Prints the configuration after layering defaults < FILE < FILE.d/*.yaml < --set.\n"
     "  --defaults ignores every file; --annotated adds each key's doc, unit and range\n"
     "  (`followd print-config --defaults --annotated` is config/followd.sample.yaml).\n"},
    {"sim", cmd_sim, "run the daemon against the simulated world and report how well it followed",
     "followd sim [--scenario NAME|FILE] [--duration S] [--report DIR] [--seed N] [--lockstep] "
     "[--check-bars] [--faults FILE]\n"
     "            [--record FILE.mcap] [--config FILE] [--set K=V]...\n"
     "  Runs the Kobuki simulator, the real Kobuki driver, the control loop, the tracker, the follower and "
     "the\n"
     "  safety supervisor in real time against a person walking the scenario (config/scenarios/NAME.yaml).\n"
     "  Detections are simulated from ground truth with each camera's field of view, noise and latency.\n"
     "  With sim_cameras=rendered, frames are rendered and go through the real capture and detectors.\n"
     "  --lockstep steps the same components in one thread on simulated time: deterministic for a seed, and\n"
     "  as fast as the machine allows.\n"
     "  Writes DIR/report.json, DIR/trajectory.png and DIR/telemetry.jsonl (default DIR: "
     "followd-sim-report).\n"
     "  --record FILE.mcap records the run as the daemon's flight recorder does (frames, detections, "
     "tracks,\n"
     "  decisions, devices, log), with the world's ground truth on /sim/world: Foxglove and Lichtblick open "
     "it.\n"
     "  The report says which of the scenario's bars the run met; --check-bars exits 1 when one is "
     "missed.\n"
     "  --faults FILE injects a fault plan's device faults and reloads at their times (as a scenario's "
     "faults:\n"
     "  do); the report says when each was noticed and recovered from, against its bound.\n"},
    {"detect", cmd_detect, "run a detector on images and print JSON",
     "followd detect [--camera CAMERA_INFO.yaml] --detector ir|aruco [--config FILE]\n"
     "               [--beacon-width-m W --beacon-height-m H] [--dictionary DICT --marker-id ID "
     "--marker-length-m L]\n"
     "               IMAGE...\n"
     "  Prints one JSON object per image: the time taken and the detections, best first, each with t_cam_m "
     "(the\n"
     "  beacon's centroid or the marker's centre in the OpenCV camera frame), range_m, bearing_rad "
     "(atan2(-x, z)),\n"
     "  reprojection_px, points_px (apex first, or the marker's corners) and marker_id. Without --camera "
     "the\n"
     "  simulated lens is used; without --marker-id every marker is reported. No mount is known, so the\n"
     "  floor-reflection rule of the daemon is not applied: beacons below the camera's axis are reported.\n"},
    {"plot", cmd_plot, "draw the picture of a run from its telemetry log",
     "followd plot [--output PNG] [--csv CSV] [--standoff-m M] [--scenario NAME|FILE] TELEMETRY...\n"
     "  Reads telemetry logs (STATE_DIR/telemetry.jsonl and its rotated predecessors, oldest first), or\n"
     "  flight recordings (FILE.mcap: their /follow ticks), and\n"
     "  draws the robot's path in its odometry frame, the person as tracked, the search and lost segments\n"
     "  and the tracked distance over time (default PNG: the last file's name + .png). Torn or foreign "
     "lines\n"
     "  are reported and skipped. --csv writes the tick records as one flat CSV instead (a column per "
     "field,\n"
     "  nested ones joined with '.', units in the headers: PlotJuggler and spreadsheets open it as it "
     "is).\n"
     "  --scenario draws that simulated world beneath a simulated run (its walls, pillars and the other\n"
     "  people's paths; the run's odometry frame is the world's).\n"},
    {"replay", cmd_replay, "put a flight recording through the detectors, tracker and follower again",
     "followd replay FILE.mcap [--config FILE] [--set KEY=VALUE]... [--record OUT.mcap] [--report "
     "FILE.json]\n"
     "               [--reload-at S] [--max-lines N]\n"
     "  Runs the recorded frames through each camera's frame processing and the recorded ticks (odometry,\n"
     "  IMU, lidar, frame times) through the tracker, follower and safety supervisor, open loop: the "
     "robot's\n"
     "  recorded motion is what happened. The config is the recording's own (its metadata) with --set on\n"
     "  top, or --config FILE instead; --reload-at S starts with the recording's and takes the changed\n"
     "  tunables at S seconds of the robot's run, as a SIGHUP reload would.\n"
     "  Prints each frame whose detections and each tick whose command or state differ from the\n"
     "  recording's (at most N of each, default 20), then the figures per camera, for the commands, and the\n"
     "  run's measures on the robot's ticks beside the replay's. --record writes the replayed ticks "
     "(/follow)\n"
     "  and detections beside the recorded ones (/recorded/...) and /replay/diff, for Foxglove or\n"
     "  PlotJuggler; --report writes the figures as JSON. Where the recording lacks a frame (frames kept at\n"
     "  recorder.frame_rate_hz), its recorded observations stand in (counted); a file that starts mid-run\n"
     "  starts the tracker afresh at its first tick.\n"},
    {"mark", cmd_mark, "mark the running daemon's flight recording: the seconds around now are kept",
     "followd mark [--pid PID] [--config FILE]\n"
     "  Sends SIGUSR1 to the running daemon (found by the pid in the config's status_file, or --pid): with\n"
     "  recorder.mode events, a recording of recorder.pre_s before to recorder.post_s after now is written;\n"
     "  with continuous, the current file notes the mark. `kill -USR1` does the same.\n"},
    {"doctor", cmd_doctor, "probe every device the config names and say what is wrong",
     "followd doctor [--config FILE] [--set KEY=VALUE]... [--seconds S] [--json] [--scenario NAME]\n"
     "  Checks, without driving the base: the config; this process's groups against each device node's;\n"
     "  the Kobuki (handshake, versions, UDID, battery, bumpers, cliffs, wheel drops, feedback rate); the\n"
     "  BNO055 (chip id, self test, fusion, calibration, the saved profile); the LIDAR-Lite (a burst of\n"
     "  readings, their spread and signal); each camera (the modes it offers against the configured one, S\n"
     "  seconds of frames: rate, brightness, pixels above beacon.threshold; its camera_info's size). One "
     "line\n"
     "  per check, ok / warn / fail, with a hint for what to do. Exits 0 when nothing fails, 1 otherwise.\n"
     "  Devices the config marks sim are the simulated world's (scenario NAME, default patrol). Stop\n"
     "  followd.service first: two processes cannot hold one camera or serial port.\n"},
    {"view", cmd_view, "serve both cameras and what the detector sees in them to a browser",
     "followd view [--config FILE] [--set KEY=VALUE]... [--bind HOST:PORT] [--duration S] [--scenario NAME]\n"
     "  Runs the cameras and the configured detector as the daemon does and serves a read-only page on\n"
     "  http://127.0.0.1:8080/ (--bind another address or port; port 0 picks a free one): both cameras "
     "live,\n"
     "  annotated with the blobs, the candidate triangles and the constraint that rejected each, the chosen\n"
     "  pose's axes with range and bearing (or the marker's outline and id), the detection time, and the\n"
     "  detector's config keys. An address other than loopback is logged as a warning. Stop\n"
     "  followd.service first: two processes cannot stream one camera.\n"},
    {"calibrate", cmd_calibrate, "calibrate a sensor and save its profile",
     "followd calibrate imu [--config FILE] [--state-dir DIR] [--timeout S]\n"
     "followd calibrate fisheye [--board 9x6] [--square-m 0.025] [--output camera_info.yaml] IMAGE...\n"
     "followd calibrate fit-mapping SAMPLES.csv\n"
     "  Shows the BNO055's calibration status per sensor until it is fully calibrated, then saves the\n"
     "  calibration profile to DIR/bno055-calibration.bin (default DIR: state_dir, /var/lib/followd);\n"
     "  the daemon restores it at every start.\n"
     "  fisheye: calibrates the intrinsics from checkerboard images with cv::fisheye (a line per image) and\n"
     "  writes a ROS camera_info YAML with the reprojection RMS.\n"
     "  fit-mapping: fits the paper's quadratic fisheye-to-Euclidean map from rows of measured_bearing_rad,\n"
     "  measured_range_m, true_bearing_rad, true_range_m; prints the coefficients and residual RMS and "
     "max.\n"},
    {"kobuki-sim", cmd_kobuki_sim, "run the Kobuki simulator on a pseudo-terminal",
     "followd kobuki-sim --link PATH [--rate-hz HZ]\n"
     "  Creates a pseudo-terminal that speaks the Kobuki protocol, links PATH to it, prints PATH and runs\n"
     "  until SIGINT or SIGTERM.\n"},
};

void print_help() {
  std::printf(
      "followd: a person-following robot daemon\n\nUsage: followd [COMMAND] [OPTIONS]\n\nCommands:\n");
  for (const Command& c : kCommands) std::printf("  %-14s %s\n", c.name, c.summary);
  std::printf("\n%s  --version            print version and build facts\n", kCommonHelp);
}

const Command* find_command(std::string_view name) {
  for (const Command& c : kCommands) {
    if (name == c.name) return &c;
  }
  return nullptr;
}

}  // namespace

int run_main(int argc, char** argv) {
  // followd's threads are its cameras, the control loop and the drivers; OpenCV's own worker pool would
  // compete with them, so every OpenCV call runs on the thread that makes it.
  cv::setNumThreads(0);
  Args args;
  std::vector<std::string> words(argv + 1, argv + argc);
  std::size_t i = 0;
  if (!words.empty() && !words[0].starts_with("-")) {
    args.command = words[0];
    i = 1;
  }
  bool help = false;
  for (; i < words.size(); ++i) {
    const std::string& w = words[i];
    auto take_value = [&](const char* option, std::string& out) -> bool {
      if (w.starts_with(std::string(option) + "=")) {
        out = w.substr(std::strlen(option) + 1);
        return true;
      }
      if (i + 1 >= words.size()) {
        std::fprintf(stderr, "followd: %s needs a value\n", option);
        return false;
      }
      out = words[++i];
      return true;
    };
    if (w == "--version") {
      print_version();
      return kExitOk;
    } else if (w == "--help" || w == "-h") {
      help = true;
    } else if (w == "--config" || w.starts_with("--config=")) {
      if (!take_value("--config", args.common.config_path)) return kExitUsage;
      args.common.config_given = true;
    } else if (w == "--set" || w.starts_with("--set=")) {
      std::string v;
      if (!take_value("--set", v)) return kExitUsage;
      args.common.overrides.push_back(v);
    } else if (w == "--log-level" || w.starts_with("--log-level=")) {
      if (!take_value("--log-level", args.common.log_level)) return kExitUsage;
    } else {
      args.rest.push_back(w);
    }
  }
  if (args.command.empty()) {
    if (help) {
      print_help();
      return kExitOk;
    }
    args.command = "run";
  }
  const Command* command = find_command(args.command);
  if (command == nullptr) {
    std::fprintf(stderr, "followd: unknown command '%s' (try followd --help)\n", args.command.c_str());
    return kExitUsage;
  }
  if (help) {
    std::printf("%s\n%s", command->usage, kCommonHelp);
    return kExitOk;
  }
  if (!args.common.log_level.empty()) {
    if (auto st = log_sink().set_levels(args.common.log_level); !st) {
      std::fprintf(stderr, "followd: %s\n", st.error().message.c_str());
      return kExitUsage;
    }
  }
  return command->run(args);
}

}  // namespace followd::app
