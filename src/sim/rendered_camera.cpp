// SPDX-License-Identifier: Apache-2.0
// A rendered camera stepped on the caller's clock.
#include "sim/rendered_camera.hpp"

#include <linux/videodev2.h>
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
      clock_(std::move(clock)),
      fault_(config.camera(id).stall_timeout_s),
      width_(intrinsics.width),
      height_(intrinsics.height) {
  // Start and end markers, and nothing a decoder can use between them.
  garbage_.assign(4096, 0x5a);
  garbage_[0] = 0xFF;
  garbage_[1] = 0xD8;
  garbage_[garbage_.size() - 2] = 0xFF;
  garbage_[garbage_.size() - 1] = 0xD9;
}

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
    const CameraFaultModel::Outcome outcome = fault_.on_frame(now_ns);
    if (outcome == CameraFaultModel::Outcome::kNone) {
      publish();
    } else {
      // The frame shows the world at its capture; the detector has it after its processing time.
      Pending f{now_ns + kRenderedDetectorLatencyNs,
                now_ns,
                seq_++,
                {},
                outcome == CameraFaultModel::Outcome::kCorrupt};
      if (!f.corrupt) scene_->render(ns_to_s(now_ns - t0_ns_), truth_(), f.gray);
      pending_.push_back(std::move(f));
    }
    while (next_frame_ns_ <= now_ns) next_frame_ns_ += period_ns_;
  }
  while (!pending_.empty() && pending_.front().due_ns <= now_ns) {
    const Pending& f = pending_.front();
    if (f.corrupt) {
      // MJPEG broken inside, as a camera on a failing link sends it: the frame processing finds it out.
      v4l2::EncodedFrame encoded;
      if (encoded.reset(V4L2_PIX_FMT_MJPEG, width_, height_, 0, garbage_.data(), garbage_.size())) {
        (void)processor_.process(encoded, f.stamp_ns, f.seq);
      }
    } else {
      (void)processor_.process(f.gray, f.stamp_ns, f.seq);
    }
    frames_.fetch_add(1, std::memory_order_relaxed);
    publish();
    pending_.pop_front();
  }
}

void RenderedCamera::publish() {
  runtime::CameraStats s = processor_.stats();
  fault_.add_to(s);
  stats_.store(s);
}

}  // namespace followd::sim
