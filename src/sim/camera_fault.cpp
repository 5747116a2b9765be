// SPDX-License-Identifier: Apache-2.0
// Camera faults without V4L2.
#include "sim/camera_fault.hpp"

#include <algorithm>

namespace followd::sim {
namespace {
// The camera thread's reopen backoff (runtime/camera_thread.cpp).
constexpr TimeNs kFirstBackoffNs = 200 * kNsPerMs;
constexpr TimeNs kMaxBackoffNs = 2 * kNsPerSecond;
}  // namespace

CameraFaultModel::Outcome CameraFaultModel::on_frame(TimeNs now_ns) {
  const CameraFault f = fault_.load(std::memory_order_relaxed);
  if (last_frame_ns_ == 0) last_frame_ns_ = now_ns;
  if (closed_) {
    if (now_ns < next_open_ns_) return Outcome::kNone;
    if (f == CameraFault::kUnplugged) {  // the reopen fails: try again later
      backoff_ns_ = std::min(backoff_ns_ * 2, kMaxBackoffNs);
      next_open_ns_ = now_ns + backoff_ns_;
      return Outcome::kNone;
    }
    closed_ = false;
    reopens_.fetch_add(1, std::memory_order_relaxed);
    last_frame_ns_ = now_ns;
  }
  switch (f) {
    case CameraFault::kUnplugged:
      closed_ = true;
      closes_.fetch_add(1, std::memory_order_relaxed);
      backoff_ns_ = kFirstBackoffNs;
      next_open_ns_ = now_ns + backoff_ns_;
      return Outcome::kNone;
    case CameraFault::kStalled:
      if (now_ns - std::max(last_frame_ns_, last_stall_ns_) >= stall_ns_) {
        stalls_.fetch_add(1, std::memory_order_relaxed);
        last_stall_ns_ = now_ns;
      }
      return Outcome::kNone;
    case CameraFault::kCorrupt:
      last_frame_ns_ = now_ns;
      return Outcome::kCorrupt;
    case CameraFault::kNone:
      break;
  }
  last_frame_ns_ = now_ns;
  return Outcome::kDeliver;
}

void CameraFaultModel::add_to(runtime::CameraStats& s) const {
  s.stalls += stalls_.load(std::memory_order_relaxed);
  s.closes += closes_.load(std::memory_order_relaxed);
  s.reopens += reopens_.load(std::memory_order_relaxed);
}

}  // namespace followd::sim
