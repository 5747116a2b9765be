// SPDX-License-Identifier: Apache-2.0
// A control loop for component tests: stepped on a test clock, with a Kobuki driver that is never started.
#pragma once

#include <gtest/gtest.h>

#include "hal/serial_link.hpp"
#include "runtime/control_loop.hpp"

namespace followd::test {

// The control loop on a test clock, with a base driver that is never started.
struct LoopRig {
  explicit LoopRig(const Config& config)
      : base(config.kobuki, "/nonexistent", hal::make_libserial_link()),
        loop(config, base, [this] { return now; }) {
    loop.begin(now);
  }
  void tick() {
    now += 20 * kNsPerMs;
    loop.step({now, 20 * kNsPerMs, 0});
  }
  void see_person() {
    TargetObservation obs;
    obs.stamp_ns = now;
    obs.camera = CameraId::kFront;
    obs.count = 1;
    obs.candidates[0] = {2.0f, 0.0f, 0.5f};
    ASSERT_TRUE(loop.detections().push(obs));
    loop.note_frame(CameraId::kFront, now);
  }
  TimeNs now = kNsPerSecond;
  kobuki::KobukiDriver base;
  runtime::ControlLoop loop;
};

}  // namespace followd::test
