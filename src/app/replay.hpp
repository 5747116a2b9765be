// SPDX-License-Identifier: Apache-2.0
// `followd replay`: a flight recording put through the robot's own frame processing, tracker, follower and
// safety supervisor again, open loop (the robot's recorded motion is what happened), with a config that may
// differ from the recording's. Each recorded frame goes through its camera's FrameProcessor after the tick
// whose record the robot's frame processing read; each tick runs on its recorded readings with the
// observations of the frames the robot applied in it (a frame whose image the recording lacks: its recorded
// observations). It says, per camera and tick, where the replayed detections and commands differ from the
// recorded ones, and writes both to a recording of their own.
#pragma once

#include <array>
#include <cstdint>
#include <cstdio>
#include <map>
#include <optional>
#include <string>

#include "core/config.hpp"
#include "core/result.hpp"
#include "perception/camera_model.hpp"

namespace followd::app {

struct ReplayOptions {
  std::string path;            // the recording
  std::string out_path;        // --record OUT.mcap; empty: none
  std::size_t max_lines = 20;  // differing ticks and frames printed, each kind
  double tolerance = 1e-9;     // a command within this of the recorded one is the same
  std::array<std::optional<perception::Intrinsics>, 2> intrinsics;  // each camera's lens, as recorded
  // --reload-at S: the replay runs with the recording's config and takes these tunables at S seconds of the
  // robot's run (since its loop started), as a SIGHUP reload would.
  double reload_at_s = -1;
  std::optional<Tunables> reload;
};

struct ReplayCamera {
  std::uint64_t frames = 0;   // recorded frames put through the frame processing again
  std::uint64_t missing = 0;  // frames the recording placed without their image (their observations stood in)
  std::uint64_t detected = 0;  // frames with an observation, recorded or replayed
  std::uint64_t identical = 0, differ = 0, recorded_only = 0, replayed_only = 0;
};

/// A run's measures that need no ground truth (app/run_report's, on the ticks): the same for the robot's
/// ticks and the replay's.
struct ReplayMeasures {
  double tracked = 0;  // of the ticks, with an estimate
  double lost_s = 0;   // searching or lost
  std::uint32_t follow_hold_changes = 0;
  std::uint64_t identity_switches = 0;
  double max_v_mps = 0, max_w_radps = 0;
};

struct ReplayFigures {
  std::uint64_t ticks = 0;
  double from_s = 0, to_s = 0;  // the ticks' span, seconds since the loop started
  std::array<ReplayCamera, 2> cameras{};
  std::uint64_t recorded_observations = 0, replayed_observations = 0;  // applied by the ticks
  std::uint64_t stand_ins = 0;       // of the replay's: as recorded, their frame not in the recording
  std::uint64_t commands_equal = 0;  // within the tolerance
  double max_dv_mps = 0, max_dw_radps = 0;
  double first_difference_s = -1;  // the first tick whose command or state differs (-1: none)
  std::uint64_t states_differ = 0, reasons_differ = 0;
  std::map<std::string, std::uint64_t> recorded_states, replayed_states;  // ticks in each follower state
  std::uint64_t unapplied_frames = 0;  // replayed frames whose observations no tick took (the robot's did)
  double reloaded_at_s = -1;           // when the --reload-at tunables were taken (-1: not)
  std::string read_problem;            // a file cut short or damaged: replayed up to where it could be read
  ReplayMeasures recorded, replayed;   // app/run_report's measures on the robot's ticks and the replay's
};

/// Replays `options.path` with `config`; `out` gets the lines that say where replay and recording differ.
/// An error names the file and the message that was wrong.
[[nodiscard]] Result<ReplayFigures> replay_recording(const Config& config, const ReplayOptions& options,
                                                     std::FILE* out);

/// The figures as one JSON object.
std::string replay_json(const ReplayFigures& f, const ReplayOptions& o);

}  // namespace followd::app
