// SPDX-License-Identifier: Apache-2.0
// The lockstep simulation.
#include "app/lockstep.hpp"

namespace followd::app {
namespace {
constexpr TimeNs kStepNs = kNsPerMs;              // the resolution of simulated time
constexpr TimeNs kStartNs = 1000 * kNsPerSecond;  // simulated time starts here (stamps stay positive)
constexpr TimeNs kSampleNs = 50 * kNsPerMs;
constexpr TimeNs kBaseWaitNs = 5 * kNsPerSecond;
}  // namespace

Lockstep::Lockstep(Config config, const sim::Scenario& scenario, LockstepOptions options)
    : now_ns_(kStartNs),
      devices_(config, scenario, options.seed, sim::Stepping::kLockstep, [this] { return now_ns_; }),
      robot_(std::move(config), devices_,
             runtime::RobotOptions{[this] { return now_ns_; }, options.telemetry_path, options.record_path,
                                   true, options.record_channels}) {}

Lockstep::~Lockstep() = default;

Status Lockstep::start() {
  if (auto st = robot_.open_base(); !st) return st;
  // The handshake, on simulated time: versions, UDID and gains asked and answered.
  const TimeNs until = now_ns_ + kBaseWaitNs;
  while (!robot_.base_up() && now_ns_ < until) {
    robot_.service_base(now_ns_);
    now_ns_ += kStepNs;
  }
  if (!robot_.base_up())
    return make_error(Errc::kTimeout, "the simulated Kobuki did not come up in lockstep");
  // The world's clock starts with the control loop, as in the daemon.
  return robot_.build(now_ns_);
}

void Lockstep::run(double duration_s, const SampleFn& each_sample,
                   const std::function<void(TimeNs)>& each_step) {
  begin(duration_s);
  while (step(each_sample, each_step)) {
  }
  end();
}

void Lockstep::begin(double duration_s) {
  end_ns_ = robot_.t0_ns() + s_to_ns(duration_s);
  robot_.begin_stepping(now_ns_);
  next_sample_ns_ = now_ns_;
}

bool Lockstep::step(const SampleFn& each_sample, const std::function<void(TimeNs)>& each_step) {
  if (now_ns_ > end_ns_) return false;
  robot_.step(now_ns_);
  if (each_step) each_step(now_ns_);
  if (now_ns_ >= next_sample_ns_) {
    next_sample_ns_ += kSampleNs;
    if (each_sample)
      each_sample(ns_to_s(now_ns_ - robot_.t0_ns()), devices_.truth(), robot_.loop().records().load());
  }
  now_ns_ += kStepNs;
  return true;
}

void Lockstep::end() {
  robot_.finish(now_ns_);
}

}  // namespace followd::app
