// SPDX-License-Identifier: Apache-2.0
// The recording's messages that `followd replay` runs on, written and read back in one place: an applied
// observation (/detections), a tick's readings and decisions (/replay/tick) and a recorded frame's place
// among the ticks (/replay/frame). Numbers are written with the digits that read them back exactly (9 for
// a float, 17 for a double). A reader's error names the field that is missing or wrong.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/observation.hpp"
#include "core/result.hpp"
#include "runtime/record_sink.hpp"

namespace followd::runtime {

std::string observation_json(const TargetObservation& o);
[[nodiscard]] Result<TargetObservation> observation_from_json(std::string_view json);

/// A tick as the recording has it: what it read, the frames whose observations it applied, what it decided.
struct RecordedTick {
  std::uint64_t seq = 0;
  TickReadings in;
  std::vector<AppliedFrame> applied;
  control::FollowerState state = control::FollowerState::kIdle;
  std::uint32_t safety_reasons = 0;
  control::VelocityCommand wanted, command;
  bool tracked = false;                   // the estimate valid
  std::uint32_t follow_hold_changes = 0;  // since the start, as the tick record counts them
  std::uint64_t identity_switches = 0;
};

std::string replay_tick_json(const TickSnapshot& s);
[[nodiscard]] Result<RecordedTick> replay_tick_from_json(std::string_view json);

/// A recorded frame's place: its camera and sequence number, its capture time, the tick whose record the
/// frame processing read (TickRecord::seq), and how many shapes it found.
struct RecordedFrame {
  CameraId camera = CameraId::kFront;
  TimeNs stamp_ns = 0;
  std::uint64_t seq = 0, after_tick = 0;
  int found = 0;
};

std::string replay_frame_json(CameraId camera, TimeNs stamp_ns, const FrameDetections& d);
[[nodiscard]] Result<RecordedFrame> replay_frame_from_json(std::string_view json);

}  // namespace followd::runtime
