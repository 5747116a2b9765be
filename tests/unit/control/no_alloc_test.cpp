// SPDX-License-Identifier: Apache-2.0
// The control loop's tick (tunables, queue, tracker, follower, safety, the log queue, the command to the
// driver and its encoding) allocates nothing, and the follow pipeline driven with random, non-finite and
// backwards-in-time inputs never yields a command beyond a limit.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <random>
#include <thread>

#include "drivers/kobuki/diff_drive.hpp"
#include "drivers/kobuki/protocol.hpp"
#include "hal/serial_link.hpp"
#include "runtime/control_loop.hpp"
#include "runtime/follow_pipeline.hpp"
#include "runtime/recorder.hpp"
#include "sim/kobuki_sim.hpp"

namespace {
std::atomic<std::uint64_t> g_allocations{0};
// Count only inside the control tick, on its own thread (the flight recorder's writer allocates on its own).
thread_local bool g_counting = false;
}  // namespace

// The replacements below pair malloc with free on purpose; GCC cannot see that they replace each other.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t n) {
  if (g_counting) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace followd {
namespace {

// The control loop's own tick, stepped on a test clock: tunables, detection queue, the follow pipeline
// (tracker, follower, safety, the log queue), the command handed to the Kobuki driver, which talks to the
// simulated base over a socketpair between the ticks (the driver's thread, not the control thread).
struct Tick {
  Config config;
  TimeNs now = kNsPerSecond;
  sim::KobukiSim sim;
  std::unique_ptr<kobuki::KobukiDriver> base;
  std::unique_ptr<runtime::ControlLoop> loop;
  explicit Tick(double blink_period_s = 0) {
    config.beacon.blink_period_s = blink_period_s;
    int peer = -1;
    EXPECT_TRUE(sim.open_lockstep(peer));
    base = std::make_unique<kobuki::KobukiDriver>(config.kobuki, "lockstep", hal::make_fd_link(peer),
                                                  [this] { return now; });
    loop = std::make_unique<runtime::ControlLoop>(config, *base, [this] { return now; });
    for (int i = 0; i < 500 && base->latest().link != kobuki::LinkState::kUp; ++i) devices(kNsPerMs);
    EXPECT_EQ(base->latest().link, kobuki::LinkState::kUp);
    loop->begin(now);
  }
  void devices(TimeNs dt) {
    now += dt;
    sim.service(now);
    base->service(0);
    sim.service(now);
  }
  void step() {
    for (int k = 0; k < 20; ++k) devices(kNsPerMs);
    g_counting = true;
    loop->step({.now_ns = now, .period_ns = 20 * kNsPerMs, .missed = 0});
    const runtime::TickRecord rec = loop->records().load();
    const kobuki::BaseControl bc = kobuki::to_base_control(rec.command.v_mps, rec.command.w_radps);
    const kobuki::CommandFrame frame = kobuki::frame_base_control(bc.speed_mmps, bc.radius_mm);
    g_counting = false;
    (void)frame;
  }
};

TEST(NoAllocation, ControlTickDoesNotAllocate) {
  Tick t;
  TargetObservation obs;
  obs.count = 1;
  obs.camera = CameraId::kFront;
  std::uint64_t changes = 0;
  auto tick = [&](int i) {
    // The person seen for 2 s, then not for 2 s: the follower changes state and logs it.
    if ((i / 100) % 2 == 0) {
      obs.stamp_ns = t.now;
      obs.candidates[0] = {2.0f + 0.01f * static_cast<float>(i % 50), 0.2f, 0.3f};
      ASSERT_TRUE(t.loop->detections().push(obs));
      t.loop->note_frame(CameraId::kFront, t.now);
    }
    const control::FollowerState before = t.loop->records().load().state;
    t.step();
    if (t.loop->records().load().state != before) ++changes;
    if (i == 2500) {
      Config tuned = t.config;
      tuned.follower.standoff_m = 1.4;
      t.loop->publish(tunables_of(tuned, 1));  // a reload, taken by the next tick
    }
  };
  for (int i = 0; i < 100; ++i) tick(i);  // warm up: start-up may allocate
  g_allocations.store(0);
  for (int i = 100; i < 5100; ++i) tick(i);
  EXPECT_EQ(g_allocations.load(), 0u);
  EXPECT_GE(changes, 20u) << "the state changes (and their log lines) were part of the measured ticks";
  EXPECT_EQ(t.loop->applied_revision(), 1u);
}

// Six (or twelve) wearers of the same beacon in view, each a track of their own, who come and go (tracks
// born, confirmed and ended) and cross: the tick still allocates nothing.
void people_in_view(int people, double blink_period_s, bool recording) {
  Tick t(blink_period_s);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("followd-noalloc-" + std::to_string(::getpid()));
  std::unique_ptr<runtime::Recorder> recorder;
  if (recording) {
    runtime::RecorderOptions o;
    o.output = runtime::RecordOutput::kEvents;
    o.dir = dir.string();
    o.pre_s = 2;
    o.post_s = 1;
    // The ticks here run as fast as the machine goes, as in lockstep, not at 50 Hz: the control thread waits
    // for room (sleeping, which allocates nothing) rather than drop, so that no record is lost however slow
    // the writer thread is (under a sanitizer it is several times slower).
    o.wait_when_full = true;
    recorder = std::make_unique<runtime::Recorder>(o);
    ASSERT_TRUE(recorder->open());
    recorder->start();
    t.loop->attach_recorder(recorder.get());
  }
  std::uint64_t frame = 0;
  auto tick = [&](int i) {
    const double ts = 0.02 * i;
    for (int k = 0; k < people; ++k) {
      // One of them walks out of view for 1.5 s in every 4, so tracks end and are born again.
      if (k == (i / 200) % people && i % 200 < 75) continue;
      TargetObservation o;
      o.count = 1;
      o.camera = CameraId::kFront;
      o.stamp_ns = t.now;
      o.frame_seq = frame;
      // With a code: the person's pulses, and the others' at other periods (each track's decoder at work).
      o.apex_dark = blink_period_s > 0 && std::fmod(ts + 0.1 * k, blink_period_s * (1 + 0.6 * k)) < 0.1;
      o.candidates[0] = {static_cast<float>(1.5 + 0.6 * k + 0.2 * std::sin(ts + k)),
                         static_cast<float>(-1.5 + 0.6 * k + 0.4 * std::sin(0.5 * ts * (k + 1))), 0.3f};
      ASSERT_TRUE(t.loop->detections().push(o));
    }
    ++frame;
    t.loop->note_frame(CameraId::kFront, t.now);
    t.step();
  };
  for (int i = 0; i < 100; ++i) tick(i);
  g_allocations.store(0);
  std::size_t most = 0;
  for (int i = 100; i < 3100; ++i) {
    tick(i);
    most = std::max<std::size_t>(most, t.loop->records().load().tracks.count);
  }
  EXPECT_EQ(g_allocations.load(), 0u);
  EXPECT_GE(most, static_cast<std::size_t>(people))
      << people << " tracks at once were part of the measured ticks";
  if (recorder) {
    recorder->mark();  // an event: a file of the last seconds
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ASSERT_TRUE(recorder->stop());
    const runtime::RecorderStats s = recorder->stats();
    EXPECT_GE(s.messages, 100u);
    EXPECT_EQ(s.dropped_ticks, 0u);
    EXPECT_EQ(s.dropped_observations, 0u);
    EXPECT_GE(s.files, 1u);  // the people coming and going are events too, and the mark
    std::filesystem::remove_all(dir);
  }
}

TEST(NoAllocation, SixPeopleInViewDoNotAllocate) {
  people_in_view(6, 0.0, false);
}

// Twelve: a crowd, or the people of a fleet of robots, every one with a track.
TEST(NoAllocation, TwelvePeopleInViewDoNotAllocate) {
  people_in_view(12, 0.0, false);
}

// ...nor with the flight recorder taking every tick and observation (around events, so that its ring and
// files are at work; the writer thread allocates, the control thread does not).
TEST(NoAllocation, TheRecorderTakesTicksWithoutAllocating) {
  people_in_view(6, 0.0, true);
}

// The same with the person's beacon coded: every track reads its pulses.
TEST(NoAllocation, SixCodedBeaconsInViewDoNotAllocate) {
  people_in_view(6, 0.5, false);
}

// The follow pipeline alone, for inputs no device would send.
struct Chain {
  Config config;
  runtime::FollowPipeline pipeline{config};
  control::VelocityCommand tick(TimeNs now, const tracking::RobotPose& robot, const TargetObservation* obs,
                                double dt) {
    const runtime::TickInputs in{
        .now_ns = now, .dt_s = dt, .robot = robot, .safety = {.base_link_up = true, .camera_healthy = true}};
    pipeline.begin_tick(in);
    if (obs) pipeline.observe(*obs);
    const runtime::TickRecord& rec = pipeline.end_tick(in);
    return rec.command;
  }
};

TEST(WholeChainProperty, RandomInputsNeverExceedALimit) {
  Chain chain;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> k(0, 9);
  const double specials[] = {std::nan(""), INFINITY, -INFINITY, 1e30, -1e30};
  auto weird = [&](double scale) {
    return k(rng) == 0 ? specials[static_cast<std::size_t>(k(rng)) % 5] : scale * u(rng);
  };
  std::uniform_int_distribution<TimeNs> jump(-100 * kNsPerMs, 300 * kNsPerMs);
  TimeNs now = 1000 * kNsPerSecond;
  for (int i = 0; i < 50000; ++i) {
    now += jump(rng);
    TargetObservation obs;
    obs.stamp_ns = now - std::abs(jump(rng));
    obs.count = static_cast<std::uint8_t>(k(rng) % 5);
    for (auto& c : obs.candidates) c = {static_cast<float>(weird(8)), static_cast<float>(weird(8)), 1.0f};
    const auto cmd =
        chain.tick(now, {weird(10), weird(10), weird(4)}, k(rng) < 7 ? &obs : nullptr, weird(0.05));
    ASSERT_TRUE(std::isfinite(cmd.v_mps) && std::isfinite(cmd.w_radps)) << i;
    ASSERT_LE(std::abs(cmd.v_mps), chain.config.follower.max_speed_mps + 1e-12) << i;
    ASSERT_LE(std::abs(cmd.w_radps), chain.config.follower.max_yaw_rate_radps + 1e-12) << i;
    const kobuki::BaseControl bc = kobuki::to_base_control(cmd.v_mps, cmd.w_radps);
    const kobuki::Twist back = kobuki::from_base_control(bc);
    ASSERT_LE(std::abs(back.v_mps), kobuki::kMaxSpeedMps + 0.01) << i;
  }
}

}  // namespace
}  // namespace followd
