// SPDX-License-Identifier: Apache-2.0
// The control tick (tracker predict/update, follower, safety, Kobuki command encoding) allocates nothing, and
// the whole chain driven with random, non-finite and backwards-in-time inputs never yields a command beyond a
// limit.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>

#include "control/follower.hpp"
#include "control/safety.hpp"
#include "drivers/kobuki/diff_drive.hpp"
#include "drivers/kobuki/protocol.hpp"
#include "tracking/particle_filter.hpp"

namespace {
std::atomic<std::uint64_t> g_allocations{0};
}

// The replacements below pair malloc with free on purpose; GCC cannot see that they replace each other.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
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

struct Chain {
  Config config;
  tracking::TargetTracker tracker{config.tracker};
  control::Follower follower{config.follower};
  control::SafetySupervisor safety{config.safety, config.follower};
  control::SafetyOutput last;

  control::VelocityCommand tick(TimeNs now, const tracking::RobotPose& robot, const TargetObservation* obs,
                                double dt) {
    tracker.predict(now, robot);
    if (obs) tracker.update(*obs);
    const tracking::TrackEstimate e = tracker.estimate();
    const auto f =
        follower.update({e.valid(), e.range_m, e.bearing_rad, e.vx_mps, e.vy_mps}, dt, last.stopping());
    control::SafetyInputs in;
    in.now_ns = now;
    in.base_link_up = true;
    in.last_detection_ns = e.last_update_ns;
    in.searching = f.state == control::FollowerState::kSearch;
    last = safety.apply(f.command, in, dt);
    const kobuki::BaseControl bc = kobuki::to_base_control(last.command.v_mps, last.command.w_radps);
    const kobuki::CommandFrame frame = kobuki::frame_base_control(bc.speed_mmps, bc.radius_mm);
    (void)frame;
    return last.command;
  }
};

TEST(NoAllocation, ControlTickDoesNotAllocate) {
  Chain chain;
  TimeNs now = kNsPerSecond;
  TargetObservation obs;
  obs.count = 1;
  auto tick = [&](int i) {
    now += 20 * kNsPerMs;
    obs.stamp_ns = now;
    obs.candidates[0] = {2.0f + 0.01f * static_cast<float>(i % 50), 0.2f, 0.3f};
    chain.tick(now, {0.001 * i, 0, 0}, (i / 100) % 2 == 0 ? &obs : nullptr, 0.02);
  };
  for (int i = 0; i < 100; ++i) tick(i);  // warm up: start-up may allocate
  const std::uint64_t before = g_allocations.load();
  for (int i = 100; i < 5100; ++i) tick(i);
  EXPECT_EQ(g_allocations.load() - before, 0u);
}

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
