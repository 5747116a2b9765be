// SPDX-License-Identifier: Apache-2.0
// The lock-free detection queue against a mutex-and-deque queue: 2 producers, 1 consumer, throughput and the
// 99th percentile of the push-to-pop latency.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <deque>
#include <mutex>
#include <thread>
#include <vector>

#include "core/observation.hpp"
#include "runtime/bounded_queue.hpp"

namespace followd::runtime {
namespace {

class MutexQueue {
 public:
  bool push(const TargetObservation& o) {
    std::lock_guard lock(mutex_);
    if (q_.size() >= 64) return false;
    q_.push_back(o);
    return true;
  }
  bool pop(TargetObservation& o) {
    std::lock_guard lock(mutex_);
    if (q_.empty()) return false;
    o = q_.front();
    q_.pop_front();
    return true;
  }

 private:
  std::mutex mutex_;
  std::deque<TargetObservation> q_;
};

template <class Queue>
void two_producers_one_consumer(benchmark::State& state) {
  constexpr int kPerProducer = 100000;
  std::vector<TimeNs> latencies;
  latencies.reserve(2 * kPerProducer);
  double p99 = 0;
  std::uint64_t delivered = 0;
  for (auto _ : state) {
    Queue q;
    std::atomic<int> done{0};
    latencies.clear();
    auto produce = [&] {
      TargetObservation o;
      o.count = 1;
      for (int i = 0; i < kPerProducer; ++i) {
        o.stamp_ns = monotonic_now_ns();
        while (!q.push(o)) {  // a full queue: retry, so that both queues move the same items
        }
      }
      done.fetch_add(1);
    };
    std::thread a(produce), b(produce);
    TargetObservation o;
    for (;;) {
      const bool finished = done.load() == 2;
      if (q.pop(o)) {
        latencies.push_back(monotonic_now_ns() - o.stamp_ns);
      } else if (finished) {
        break;
      }
    }
    a.join();
    b.join();
    delivered += latencies.size();
    std::nth_element(latencies.begin(),
                     latencies.begin() + static_cast<std::ptrdiff_t>(latencies.size() * 99 / 100),
                     latencies.end());
    p99 = static_cast<double>(latencies[latencies.size() * 99 / 100]);
  }
  state.counters["items_per_s"] =
      benchmark::Counter(static_cast<double>(delivered), benchmark::Counter::kIsRate);
  state.counters["p99_latency_ns"] = p99;
}

void BM_QueueLockFree(benchmark::State& state) {
  two_producers_one_consumer<BoundedQueue<TargetObservation, 64>>(state);
}
void BM_QueueMutexDeque(benchmark::State& state) {
  two_producers_one_consumer<MutexQueue>(state);
}
BENCHMARK(BM_QueueLockFree)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);
BENCHMARK(BM_QueueMutexDeque)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

}  // namespace
}  // namespace followd::runtime
