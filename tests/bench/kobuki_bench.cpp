// SPDX-License-Identifier: Apache-2.0
// Kobuki parser throughput (chunked as the driver reads, against byte-at-a-time as a state-machine parser is
// fed) and the driver thread's wake-ups per second against the simulated base.
#include <benchmark/benchmark.h>

#include <chrono>
#include <thread>
#include <vector>

#include "drivers/kobuki/driver.hpp"
#include "drivers/kobuki/parser.hpp"
#include "sim/kobuki_sim.hpp"

namespace followd::kobuki {
namespace {

std::vector<std::uint8_t> feedback_stream(int packets) {
  // One full feedback packet as the base streams it (Basic, Docking IR, Inertial, Cliff, Current, Raw Gyro,
  // GPI).
  CommandFrame f;
  std::uint8_t basic[15] = {0x34, 0x12, 0, 0, 0, 0xFA, 0xFF, 12, 0, 5, 0xFB, 0, 0, 162, 0};
  std::uint8_t dock[3] = {};
  std::uint8_t inertial[7] = {0x28, 0xDC, 120, 0, 0, 0, 0};
  std::uint8_t cliff[6] = {0xD0, 0x07, 0xD0, 0x07, 0xD0, 0x07};
  std::uint8_t current[2] = {10, 12};
  std::uint8_t gyro[14] = {7, 6, 1, 0, 2, 0, 3, 0, 4, 0, 5, 0, 6, 0};
  std::uint8_t gpi[16] = {};
  f.append(1, basic);
  f.append(3, dock);
  f.append(4, inertial);
  f.append(5, cliff);
  f.append(6, current);
  f.append(13, gyro);
  f.append(16, gpi);
  std::vector<std::uint8_t> out;
  for (int i = 0; i < packets; ++i) out.insert(out.end(), f.bytes().begin(), f.bytes().end());
  return out;
}

void parse(benchmark::State& state, std::size_t chunk) {
  const std::vector<std::uint8_t> stream = feedback_stream(1000);
  std::uint64_t packets = 0;
  for (auto _ : state) {
    PacketParser p;
    Feedback fb;
    for (std::size_t at = 0; at < stream.size();) {
      const std::size_t n = std::min(chunk, stream.size() - at);
      for (std::size_t taken = 0; taken < n;) {
        taken += p.feed({stream.data() + at + taken, n - taken});
        while (p.poll(fb)) ++packets;
      }
      at += n;
    }
    benchmark::DoNotOptimize(fb);
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(stream.size()));
  state.counters["ns_per_packet"] = benchmark::Counter(
      static_cast<double>(packets), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_ParserChunked(benchmark::State& state) {
  parse(state, 512);
}
void BM_ParserByteAtATime(benchmark::State& state) {
  parse(state, 1);
}
BENCHMARK(BM_ParserChunked);
BENCHMARK(BM_ParserByteAtATime);

// The driver against the simulated base over a real pty for 3 s, commanded at 50 Hz like the control loop.
void BM_DriverWakeups(benchmark::State& state) {
  for (auto _ : state) {
    sim::KobukiSim base;
    if (!base.open()) {
      state.SkipWithError("no pseudo-terminal");
      return;
    }
    base.start();
    KobukiDriver driver(KobukiConfig{}, base.path(), hal::make_libserial_link());
    driver.start();
    for (int i = 0; i < 100 && driver.latest().link != LinkState::kUp; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    const std::uint64_t w0 = driver.wakeups();
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < 150; ++i) {
      driver.command(0.2, 0.1, static_cast<std::uint64_t>(i));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    state.counters["wakeups_per_s"] = static_cast<double>(driver.wakeups() - w0) / s;
    driver.stop();
    base.stop();
  }
}
BENCHMARK(BM_DriverWakeups)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
}  // namespace followd::kobuki
