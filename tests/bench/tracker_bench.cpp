// SPDX-License-Identifier: Apache-2.0
// The tracker's cost per control tick: a track for each of six people in view (the people tracker, the
// person's particle filter among them) beside today's single-target particle filter given the same frames,
// and the people tracker with twelve in view (a crowd, or a fleet's people).
#include <benchmark/benchmark.h>

#include <cmath>

#include "tracking/people_tracker.hpp"

namespace followd::tracking {
namespace {

constexpr TimeNs kTick = 20 * kNsPerMs;

// One frame at 30 fps per tick and a half: N people walking slowly in front of a standing robot.
template <std::size_t N>
void frame_at(int tick, std::array<TargetObservation, N>& frame) {
  const double ts = 0.02 * tick;
  for (int k = 0; k < static_cast<int>(N); ++k) {
    TargetObservation& o = frame[static_cast<std::size_t>(k)];
    o = {};
    o.stamp_ns = kNsPerSecond + tick * kTick;
    o.count = 2;  // the beacon's mirror alternative too
    o.frame_seq = static_cast<std::uint64_t>(tick);
    const auto x = static_cast<float>(1.5 + 0.6 * k + 0.2 * std::sin(ts + k));
    const auto y = static_cast<float>(-1.5 + 0.6 * k + 0.3 * std::sin(0.5 * ts * (k + 1)));
    o.candidates[0] = {x, y, 0.3f};
    o.candidates[1] = {x * 1.05f, y * 1.05f, 0.5f};
  }
}

template <std::size_t N = 6, class Tracker>
void run(benchmark::State& state, Tracker& t) {
  std::array<TargetObservation, N> frame;
  int tick = 0;
  for (auto _ : state) {
    const TimeNs now = kNsPerSecond + tick * kTick;
    t.predict(now, {});
    if (tick % 3 != 2) {  // 30 fps against 50 Hz ticks: two frames in three ticks
      frame_at(tick, frame);
      t.update_frame(frame.data(), frame.size());
    }
    benchmark::DoNotOptimize(t.estimate());
    ++tick;
  }
  state.counters["us_per_tick"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 1e-6,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

TrackerConfig config() {
  TrackerConfig c;
  c.seed = 3;
  return c;
}

void BM_PeopleTrackerSixInView(benchmark::State& state) {
  PeopleTracker t(config(), kNoIdentity);
  run(state, t);
  state.counters["tracks"] = t.tracks().count;
}
BENCHMARK(BM_PeopleTrackerSixInView)->Unit(benchmark::kMicrosecond);

void BM_PeopleTrackerTwelveInView(benchmark::State& state) {
  PeopleTracker t(config(), kNoIdentity);
  run<12>(state, t);
  state.counters["tracks"] = t.tracks().count;
}
BENCHMARK(BM_PeopleTrackerTwelveInView)->Unit(benchmark::kMicrosecond);

void BM_SingleTargetSixInView(benchmark::State& state) {
  TargetTracker t(config());
  run(state, t);
  state.counters["tracks"] = 1;
}
BENCHMARK(BM_SingleTargetSixInView)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace followd::tracking
