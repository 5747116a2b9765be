// SPDX-License-Identifier: Apache-2.0
// A rendered camera stepped on the caller's clock.
#include "sim/rendered_camera.hpp"

#include <pthread.h>

#include <chrono>

namespace followd::sim {

RenderedCamera::RenderedCamera(CameraId id, const Config& config, const perception::Intrinsics& intrinsics,
                               std::unique_ptr<CameraScene> scene, TruthFn truth, TimeNs t0_ns,
                               TimeNs first_frame_ns, runtime::ControlLoop& loop,
                               std::function<TimeNs()> clock)
    : processor_(id, config, intrinsics, loop),
      scene_(std::move(scene)),
      truth_(std::move(truth)),
      t0_ns_(t0_ns),
      period_ns_(static_cast<TimeNs>(1e9 / config.camera(id).fps_hz)),
      next_frame_ns_(first_frame_ns),
      clock_(std::move(clock)) {}

RenderedCamera::~RenderedCamera() {
  stop();
}

void RenderedCamera::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] {
    pthread_setname_np(pthread_self(), runtime::camera_thread_name(id()));
    while (running_.load()) {
      service(clock_());
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
}

void RenderedCamera::stop() {
  if (running_.exchange(false)) thread_.join();
}

void RenderedCamera::service(TimeNs now_ns) {
  if (now_ns >= next_frame_ns_) {
    // The frame shows the world at its capture; the detector has it after its processing time.
    Pending f{now_ns + kRenderedDetectorLatencyNs, now_ns, seq_++, {}};
    scene_->render(ns_to_s(now_ns - t0_ns_), truth_(), f.gray);
    pending_.push_back(std::move(f));
    while (next_frame_ns_ <= now_ns) next_frame_ns_ += period_ns_;
  }
  while (!pending_.empty() && pending_.front().due_ns <= now_ns) {
    const Pending& f = pending_.front();
    (void)processor_.process(f.gray, f.stamp_ns, f.seq);
    frames_.fetch_add(1, std::memory_order_relaxed);
    stats_.store(processor_.stats());
    pending_.pop_front();
  }
}

}  // namespace followd::sim
