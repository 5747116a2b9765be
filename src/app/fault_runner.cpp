// SPDX-License-Identifier: Apache-2.0
// The fault runner.
#include "app/fault_runner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace followd::app {
namespace {

using sim::FaultKind;
constexpr double kFeedbackPeriodS = 0.02;  // the base streams at 50 Hz (hardware.md 1.1)
constexpr double kObservationGapS = 0.1;   // three frames without the person: an occlusion is noticed
constexpr std::uint32_t kStopping = control::kBumper | control::kCliff | control::kWheelDrop |
                                    control::kContactLatched | control::kLinkDown | control::kImuLost |
                                    control::kCameraLost | control::kBatteryLow;

std::uint64_t base_errors(const kobuki::KobukiSnapshot& b) {
  return b.checksum_errors + b.malformed + b.resyncs;
}

}  // namespace

bool FaultRecord::noticed_in_time() const {
  if (notice_bound_s < 0) return true;
  return noticed_s >= 0 && notice_delay_s() <= notice_bound_s + 1e-9;
}

bool FaultRecord::recovered_in_time() const {
  return recovered_s >= 0 && recover_delay_s() <= recover_bound_s + 1e-9;
}

FaultRunner::FaultRunner(std::vector<sim::FaultEvent> plan, const Config& config, double resolution_s)
    : config_(config), resolution_s_(resolution_s) {
  const double frame_s = 1.0 / config.camera(CameraId::kFront).fps_hz;
  for (const sim::FaultEvent& e : plan) {
    FaultRecord r;
    r.event = e;
    const double cam_frame_s = 1.0 / config.camera(e.camera).fps_hz;
    // The bounds, each from what the daemon documents for it (README: faults and their bounds).
    switch (e.kind) {
      case FaultKind::kKobukiUnplug:
        r.notice_bound_s = config.kobuki.link_timeout_s + kFeedbackPeriodS;
        r.recover_bound_s = config.kobuki.reconnect_backoff_max_s + 1.5;
        break;
      case FaultKind::kKobukiSilence:
        r.notice_bound_s = config.kobuki.link_timeout_s + kFeedbackPeriodS;
        r.recover_bound_s = 1.0;
        break;
      case FaultKind::kKobukiCorrupt:
        r.notice_bound_s = 0.5;
        r.recover_bound_s = 1.5;
        break;
      case FaultKind::kBumper:
        r.notice_bound_s = kFeedbackPeriodS;  // the next feedback packet carries it
        r.recover_bound_s = config.safety.contact_hold_s + 1.5;
        break;
      case FaultKind::kBatteryLow:
        r.notice_bound_s = 2 * kFeedbackPeriodS;
        r.recover_bound_s = 0.5;
        break;
      case FaultKind::kBatteryDangerous:
        r.notice_bound_s = 2 * kFeedbackPeriodS + 1.0 / config.control.rate_hz;
        r.recover_bound_s = 1.5;
        break;
      case FaultKind::kI2cNak:
      case FaultKind::kI2cTimeout:
      case FaultKind::kI2cGone:
        r.notice_bound_s = 0.1;
        r.recover_bound_s = e.chip == sim::Chip::kImu ? 3.0 : 2.0;  // the BNO055's reset takes 650 ms
        break;
      case FaultKind::kI2cFlips:
        r.notice_bound_s = -1;  // a flipped bit is a valid byte on the bus: nothing need notice it
        r.recover_bound_s = 3.0;
        break;
      case FaultKind::kLidarStuck:
        r.notice_bound_s = config.lidar.timeout_s + 0.05;
        r.recover_bound_s = 1.0;
        break;
      case FaultKind::kCameraUnplug:
        r.notice_bound_s = 2 * cam_frame_s + 0.05;
        r.recover_bound_s = 2.0 + 1.0;  // the camera thread's longest reopen backoff, then following
        break;
      case FaultKind::kCameraStall:
        r.notice_bound_s = config.camera(e.camera).stall_timeout_s + 2 * cam_frame_s + 0.05;
        r.recover_bound_s = 1.0;
        break;
      case FaultKind::kCameraCorrupt:
        // An idle camera decodes every idle_detect_every-th frame only.
        r.notice_bound_s =
            static_cast<double>(config.camera(e.camera).idle_detect_every + 1) * cam_frame_s + 0.05;
        r.recover_bound_s = 1.0;
        break;
      case FaultKind::kSighup:
      case FaultKind::kSighupInvalid:
        r.notice_bound_s = 0.1;
        r.recover_bound_s = 0.1;
        break;
      case FaultKind::kOcclusion:
        r.notice_bound_s = kObservationGapS + 2 * frame_s;
        r.recover_bound_s = 1.0;
        break;
    }
    if (r.notice_bound_s >= 0) r.notice_bound_s += resolution_s;
    r.recover_bound_s += resolution_s;
    records_.push_back(r);
  }
  baselines_.resize(records_.size());
  phase_.assign(records_.size(), 0);
}

void FaultRunner::apply(const RobotState& now, const DeviceFn& device,
                        const std::function<void(bool)>& reload) {
  const double t_s = now.t_s;
  for (std::size_t i = 0; i < records_.size(); ++i) {
    FaultRecord& r = records_[i];
    const FaultKind k = r.event.kind;
    if (phase_[i] == 0 && t_s >= r.event.start_s) {
      phase_[i] = 1;
      r.started_s = t_s;
      baselines_[i].at_start = now;
      if (k == FaultKind::kSighup || k == FaultKind::kSighupInvalid) {
        reload(k == FaultKind::kSighup);
        r.applied = true;
      } else if (k == FaultKind::kOcclusion) {
        r.applied = true;  // the world hides the person itself (merged into the scenario's occlusions)
      } else {
        r.applied = device(r.event, true);
      }
    }
    if (phase_[i] == 1 && t_s >= r.event.end_s()) {
      phase_[i] = 2;
      r.ended_s = t_s;
      baselines_[i].at_end = now;
      if (k != FaultKind::kSighup && k != FaultKind::kSighupInvalid && k != FaultKind::kOcclusion) {
        (void)device(r.event, false);
      }
    }
  }
}

bool FaultRunner::following(const RobotState& s) const {
  const bool state_ok =
      s.rec.state == control::FollowerState::kFollow || s.rec.state == control::FollowerState::kHold;
  const bool fresh = s.rec.estimate.valid() && ns_to_s(s.rec.now_ns - s.rec.estimate.last_update_ns) <=
                                                   config_.follower.target_timeout_s;
  return state_ok && fresh && (s.rec.safety_reasons & kStopping) == 0;
}

bool FaultRunner::noticed(const FaultRecord& r, const RobotState& s, std::string& by) const {
  const std::size_t i = static_cast<std::size_t>(&r - records_.data());
  const RobotState& b = baselines_[i].at_start;
  const std::size_t cam = static_cast<std::size_t>(r.event.camera);
  const bool imu = r.event.chip == sim::Chip::kImu;
  switch (r.event.kind) {
    case FaultKind::kKobukiUnplug:
    case FaultKind::kKobukiSilence:
      by = std::string("base link ") + kobuki::link_state_name(s.base.link);
      return s.base.link != kobuki::LinkState::kUp;
    case FaultKind::kKobukiCorrupt:
      by = "bad packets counted";
      return base_errors(s.base) > base_errors(b.base) || s.base.link != kobuki::LinkState::kUp;
    case FaultKind::kBumper:
      by = "bumper in the base's feedback";
      return s.base.bumper != 0;
    case FaultKind::kBatteryLow:
      by = "battery level low";
      return s.base.battery != kobuki::BatteryLevel::kOk;
    case FaultKind::kBatteryDangerous:
      by = "safety: battery low";
      return (s.rec.safety_reasons & control::kBatteryLow) != 0;
    case FaultKind::kI2cNak:
    case FaultKind::kI2cTimeout:
    case FaultKind::kI2cGone:
    case FaultKind::kI2cFlips:
      if (imu) {
        by = std::string("IMU ") + bno055::health_name(s.imu.health);
        return s.imu.failures > b.imu.failures || s.imu.reinits > b.imu.reinits ||
               s.imu.health != bno055::Health::kOk;
      }
      by = std::string("lidar ") + bno055::health_name(s.lidar.health);
      return s.lidar.failures > b.lidar.failures || s.lidar.timeouts > b.lidar.timeouts ||
             s.lidar.reinits > b.lidar.reinits || s.lidar.health != bno055::Health::kOk;
    case FaultKind::kLidarStuck:
      by = "lidar measurement timed out";
      return s.lidar.timeouts > b.lidar.timeouts;
    case FaultKind::kCameraUnplug:
      by = "camera capture closed";
      return s.cameras[cam].closes > b.cameras[cam].closes;
    case FaultKind::kCameraStall:
      by = "camera stall counted";
      return s.cameras[cam].stalls > b.cameras[cam].stalls;
    case FaultKind::kCameraCorrupt:
      by = "corrupt frame counted";
      return s.cameras[cam].corrupt > b.cameras[cam].corrupt;
    case FaultKind::kSighup:
      by = "configuration revision " + std::to_string(s.revision);
      return s.revision > b.revision;
    case FaultKind::kSighupInvalid:
      by = "reload rejected, revision " + std::to_string(s.revision) + " kept";
      return s.rejected_reloads > b.rejected_reloads && s.revision == b.revision;
    case FaultKind::kOcclusion:
      by = "no observation of the person";
      return last_observation_s_ >= 0 && s.t_s - last_observation_s_ >= kObservationGapS &&
             last_observation_s_ >= r.event.start_s - kObservationGapS;
  }
  return false;
}

bool FaultRunner::recovered(const FaultRecord& r, const RobotState& s) const {
  const std::size_t i = static_cast<std::size_t>(&r - records_.data());
  const RobotState& e = baselines_[i].at_end;
  const std::size_t cam = static_cast<std::size_t>(r.event.camera);
  const bool imu = r.event.chip == sim::Chip::kImu;
  const bool follow = following(s);
  switch (r.event.kind) {
    case FaultKind::kKobukiUnplug:
    case FaultKind::kKobukiSilence:
    case FaultKind::kKobukiCorrupt:
      return s.base.link == kobuki::LinkState::kUp && follow;
    case FaultKind::kBumper:
      return s.base.bumper == 0 && follow;
    case FaultKind::kBatteryLow:
      return s.base.battery == kobuki::BatteryLevel::kOk;
    case FaultKind::kBatteryDangerous:
      return follow;
    case FaultKind::kI2cNak:
    case FaultKind::kI2cTimeout:
    case FaultKind::kI2cGone:
    case FaultKind::kI2cFlips:
      if (imu) return s.imu.health == bno055::Health::kOk && s.imu.reads > e.imu.reads && follow;
      return s.lidar.health == bno055::Health::kOk && s.lidar.readings > e.lidar.readings && follow;
    case FaultKind::kLidarStuck:
      return s.lidar.readings > e.lidar.readings && s.lidar.health == bno055::Health::kOk && follow;
    case FaultKind::kCameraUnplug:
    case FaultKind::kCameraStall:
    case FaultKind::kCameraCorrupt: {
      const Baseline& b = baselines_[i];
      return s.cameras[cam].frames > std::max(e.cameras[cam].frames, b.frames_then) &&
             s.cameras[cam].corrupt == b.corrupt_seen && follow;
    }
    case FaultKind::kSighup:
    case FaultKind::kSighupInvalid:
      return true;
    case FaultKind::kOcclusion:
      return last_observation_s_ >= r.event.end_s() && follow;
  }
  return false;
}

void FaultRunner::observe(const RobotState& s) {
  double step_m = 0;
  if (have_truth_) step_m = std::hypot(s.truth.x_m - last_truth_.x_m, s.truth.y_m - last_truth_.y_m);
  last_truth_ = s.truth;
  have_truth_ = true;
  if (s.rec.observations > 0) last_observation_s_ = s.t_s;
  for (std::size_t i = 0; i < records_.size(); ++i) {
    FaultRecord& r = records_[i];
    if (phase_[i] == 0 || phase_[i] == 3) continue;
    if (sim::fault_needs_camera(r.event.kind)) {
      const runtime::CameraStats& c = s.cameras[static_cast<std::size_t>(r.event.camera)];
      if (c.corrupt != baselines_[i].corrupt_seen || baselines_[i].frames_then == 0) {
        baselines_[i].corrupt_seen = c.corrupt;
        baselines_[i].frames_then = c.frames;
      }
    }
    r.max_v_mps = std::max(r.max_v_mps, std::abs(s.rec.command.v_mps));
    r.max_w_radps = std::max(r.max_w_radps, std::abs(s.rec.command.w_radps));
    r.driven_m += step_m;
    std::string by;
    if (r.noticed_s < 0 && noticed(r, s, by)) {
      r.noticed_s = s.t_s;
      r.noticed_by = by;
    }
    if (phase_[i] == 2) {
      const bool may_recover = r.noticed_s >= 0 || r.notice_bound_s < 0;
      if (may_recover && r.recovered_s < 0 && recovered(r, s)) r.recovered_s = s.t_s;
      // Done once recovered, or when the bound ran out (and the grace of a second more).
      if (r.recovered_s >= 0 || s.t_s > r.ended_s + r.recover_bound_s + 1.0) phase_[i] = 3;
    }
  }
}

bool FaultRunner::faulted(double t_s, double settle_s) const {
  for (const FaultRecord& r : records_) {
    const double until = r.recovered_s >= 0 ? r.recovered_s
                         : r.ended_s >= 0   ? r.ended_s + r.recover_bound_s
                                            : r.event.end_s() + r.recover_bound_s;
    if (t_s >= r.event.start_s && t_s <= until + settle_s) return true;
  }
  return false;
}

bool FaultRunner::all_noticed() const {
  return std::all_of(records_.begin(), records_.end(),
                     [](const FaultRecord& r) { return !r.applied || r.noticed_in_time(); });
}

bool FaultRunner::all_recovered() const {
  return std::all_of(records_.begin(), records_.end(),
                     [](const FaultRecord& r) { return !r.applied || r.recovered_in_time(); });
}

void FaultRunner::write_json(JsonWriter& j) const {
  j.key("faults").begin_array();
  for (const FaultRecord& r : records_) {
    j.begin_object().field("fault", r.event.label()).field("start_s", r.event.start_s);
    j.field("duration_s", r.event.duration_s).field("applied", r.applied);
    j.field("noticed_after_s", r.notice_delay_s()).field("noticed_by", r.noticed_by);
    j.field("notice_bound_s", r.notice_bound_s).field("noticed_in_time", r.noticed_in_time());
    j.field("recovered_after_s", r.recover_delay_s()).field("recover_bound_s", r.recover_bound_s);
    j.field("recovered_in_time", r.recovered_in_time());
    j.field("max_command_v_mps", r.max_v_mps).field("max_command_w_radps", r.max_w_radps);
    j.field("driven_m", r.driven_m).end_object();
  }
  j.end_array();
}

std::string FaultRunner::table() const {
  struct Row {
    int count = 0, late = 0;
    double notice = 0, recover = 0, v = 0, w = 0;
  };
  std::map<std::string, Row> rows;
  for (const FaultRecord& r : records_) {
    if (!r.applied) continue;
    Row& row = rows[r.event.label()];
    ++row.count;
    row.late += (!r.noticed_in_time() || !r.recovered_in_time()) ? 1 : 0;
    row.notice = std::max(row.notice, r.notice_delay_s());
    row.recover = std::max(row.recover, r.recover_delay_s() < 0 ? 1e9 : r.recover_delay_s());
    row.v = std::max(row.v, r.max_v_mps);
    row.w = std::max(row.w, r.max_w_radps);
  }
  std::string out =
      "  fault                 count  worst notice  worst recovery  largest command (m/s, rad/s)  late\n";
  for (const auto& [name, row] : rows) {
    char line[200];
    char recover[32];
    if (row.recover >= 1e9) {
      std::snprintf(recover, sizeof recover, "%s", "never");
    } else {
      std::snprintf(recover, sizeof recover, "%.3f s", row.recover);
    }
    std::snprintf(line, sizeof line, "  %-21s %5d  %10.3f s  %14s  %12.3f, %.3f  %13d\n", name.c_str(),
                  row.count, row.notice, recover, row.v, row.w, row.late);
    out += line;
  }
  return out;
}

}  // namespace followd::app
