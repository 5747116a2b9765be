// SPDX-License-Identifier: Apache-2.0
// What a detector saw of the target: where, when, from which camera, and the candidate poses when the
// detector could not tell them apart (the IR beacon's mirror ambiguity). Passed through the detection queue
// by value.
#pragma once

#include <array>
#include <cstdint>

#include "core/time.hpp"

namespace followd {

enum class CameraId : std::uint8_t { kFront = 0, kRear = 1 };
enum class DetectorKind : std::uint8_t { kIrBeacon = 0, kAruco = 1 };

struct TargetCandidate {
  float x_m = 0;              // target in the base frame at stamp_ns, x forward
  float y_m = 0;              // y left
  float reprojection_px = 0;  // how well the pose explains the image
};

constexpr std::size_t kMaxCandidates = 4;
/// An observation whose source cannot be told from another of its kind (an IR beacon without a code).
constexpr std::int32_t kNoIdentity = -1;

struct TargetObservation {
  TimeNs stamp_ns = 0;  // the frame's capture time (monotonic)
  CameraId camera = CameraId::kFront;
  DetectorKind detector = DetectorKind::kIrBeacon;
  float quality = 1;       // 0..1, the detector's confidence
  std::uint8_t count = 0;  // candidates in use, best first
  std::array<TargetCandidate, kMaxCandidates> candidates{};
  std::uint64_t frame_seq = 0;
  // Who wears it, where the hardware says: the ArUco marker's id; kNoIdentity for the IR beacon.
  std::int32_t identity = kNoIdentity;
  // A coded beacon seen with its apex LED dark (its code's pulse): two base LEDs where the beacon stands,
  // placed as if the puck faced the camera. It moves its track as any observation does, but starts none.
  bool apex_dark = false;
};

}  // namespace followd
