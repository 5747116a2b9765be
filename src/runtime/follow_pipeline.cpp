// SPDX-License-Identifier: Apache-2.0
// One control tick: tracker, follower, safety.
#include "runtime/follow_pipeline.hpp"

#include <cmath>

namespace followd::runtime {

FollowPipeline::FollowPipeline(const Config& config)
    : tracker_(config.tracker), follower_(config.follower), safety_(config.safety, config.follower) {}

void FollowPipeline::reconfigure(const Tunables& tunables) {
  tracker_.set_config(tunables.tracker);
  follower_.set_config(tunables.follower);
  safety_.set_config(tunables.safety, tunables.follower);
}

void FollowPipeline::begin_tick(const TickInputs& in) {
  tracker_.predict(in.now_ns, in.robot);
  record_.observations = 0;
}

void FollowPipeline::observe(const TargetObservation& obs) {
  tracker_.update(obs);
  ++record_.observations;
}

const TickRecord& FollowPipeline::end_tick(const TickInputs& in) {
  if (in.lidar_valid) tracker_.update_lidar(in.lidar_stamp_ns, in.lidar_range_m);
  const tracking::TrackEstimate est = tracker_.estimate();
  const double age_s = ns_to_s(in.now_ns - est.supported_ns);
  const control::FollowerOutput f = follower_.update({.valid = est.valid(),
                                                      .age_s = age_s,
                                                      .range_m = est.range_m,
                                                      .bearing_rad = est.bearing_rad,
                                                      .vx_mps = est.vx_mps,
                                                      .vy_mps = est.vy_mps,
                                                      .position_sigma_m = est.position_sigma_m},
                                                     in.dt_s, stopping_);
  if (f.changed) {
    const auto follow_or_hold = [](control::FollowerState s) {
      return s == control::FollowerState::kFollow || s == control::FollowerState::kHold;
    };
    if (follow_or_hold(f.state) && follow_or_hold(record_.state)) ++record_.follow_hold_changes;
    (void)log_.push(LogLevel::kInfo, "control", in.now_ns, "%s: %s", control::follower_state_name(f.state),
                    f.reason);
  }
  control::SafetyInputs s = in.safety;
  s.now_ns = in.now_ns;
  s.last_detection_ns = est.supported_ns;
  s.searching = f.state == control::FollowerState::kSearch;
  const control::SafetyOutput out = safety_.apply(f.command, s, in.dt_s);
  // The follower gives up its state only for a real stop, not for a stale detection, which it handles itself.
  const std::uint32_t stop_reasons = out.reasons & ~static_cast<std::uint32_t>(control::kStaleDetection);
  stopping_ = control::SafetyOutput{out.command, stop_reasons}.stopping();
  if (out.reasons != last_reasons_) {
    const std::uint32_t added = out.reasons & ~last_reasons_;
    if (added != 0)
      (void)log_.push(LogLevel::kWarn, "control", in.now_ns, "safety: %s",
                      control::safety_reason_text(added));
    if ((last_reasons_ & ~out.reasons) != 0)
      (void)log_.push(LogLevel::kInfo, "control", in.now_ns, "safety cleared: %s",
                      control::safety_reason_text(last_reasons_ & ~out.reasons));
    last_reasons_ = out.reasons;
  }
  record_.now_ns = in.now_ns;
  ++record_.seq;
  record_.estimate = est;
  record_.state = f.state;
  record_.wanted = f.command;
  record_.command = out.command;
  record_.safety_reasons = out.reasons;
  return record_;
}

}  // namespace followd::runtime
