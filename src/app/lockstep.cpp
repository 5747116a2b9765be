// SPDX-License-Identifier: Apache-2.0
// The lockstep simulation.
#include "app/lockstep.hpp"

#include <algorithm>
#include <cmath>
#include <deque>

#include "hal/serial_link.hpp"

namespace followd::app {
namespace {
constexpr TimeNs kStepNs = kNsPerMs;              // the resolution of simulated time
constexpr TimeNs kStartNs = 1000 * kNsPerSecond;  // simulated time starts here (stamps stay positive)
constexpr TimeNs kSampleNs = 50 * kNsPerMs;
constexpr TimeNs kTelemetryFlushNs = 200 * kNsPerMs;
constexpr TimeNs kBaseWaitNs = 5 * kNsPerSecond;
// Capture to detection result: an assumed processing time (real time measured frame → command p50 16 ms,
// which includes up to a control period of waiting).
constexpr TimeNs kDetectorLatencyNs = 12 * kNsPerMs;
}  // namespace

Lockstep::Lockstep(Config config, const sim::Scenario& scenario, LockstepOptions options)
    : config_(std::move(config)), options_(std::move(options)), world_(scenario) {}

Lockstep::~Lockstep() = default;

Status Lockstep::start() {
  now_ns_ = t0_ns_ = kStartNs;
  auto clock = [this] { return now(); };
  sim::KobukiSimOptions o;
  o.seed = options_.seed;
  o.slip_fraction = 0.01;
  base_ = std::make_unique<sim::KobukiSim>(o);
  int peer = -1;
  if (auto st = base_->open_lockstep(peer); !st) return st;
  driver_ =
      std::make_unique<kobuki::KobukiDriver>(config_.kobuki, "lockstep", hal::make_fd_link(peer), clock);
  loop_ = std::make_unique<runtime::ControlLoop>(config_, *driver_, clock);

  auto truth = [this] { return base_->truth().pose; };
  if (!config_.imu.device.is_disabled() || !config_.lidar.device.is_disabled()) {
    bus_ = std::make_unique<sim::SimI2cBus>(clock);
    bus_->set_logging(false);
  }
  if (!config_.imu.device.is_disabled()) {
    bus_->attach(static_cast<std::uint8_t>(config_.imu.address),
                 std::make_shared<sim::Bno055Model>(clock, [this] {
                   const sim::KobukiTruth t = base_->truth();
                   return sim::ImuMotion{t.pose.yaw_rad, t.w_radps, 0.0};
                 }));
    imu_ =
        std::make_unique<bno055::Bno055>(*bus_, config_.imu, config_.state_dir + "/bno055-calibration.bin");
    loop_->attach_imu(&imu_->snapshot());
  }
  if (!config_.lidar.device.is_disabled()) {
    bus_->attach(static_cast<std::uint8_t>(config_.lidar.address), std::make_shared<sim::LidarLiteModel>(
                                                                       [this] {
                                                                         return sim::forward_lidar_range_m(
                                                                             world_, ns_to_s(now() - t0_ns_),
                                                                             base_->truth().pose);
                                                                       },
                                                                       options_.seed));
    lidar_ = std::make_unique<lidarlite::LidarLite>(*bus_, config_.lidar);
    loop_->attach_lidar(&lidar_->snapshot());
  }
  for (const CameraId id : {CameraId::kFront, CameraId::kRear}) {
    const CameraConfig& cam =
        id == CameraId::kFront ? config_.camera(CameraId::kFront) : config_.camera(CameraId::kRear);
    if (cam.device.is_disabled()) continue;
    if (!cam.device.is_sim()) {
      return make_error(Errc::kInvalidArgument,
                        std::string(id == CameraId::kFront ? "cameras.front" : "cameras.rear") +
                            ".device: the lockstep simulation runs simulated cameras only");
    }
    if (config_.sim_cameras == SimCameras::kRendered) {
      perception::Intrinsics intrinsics = perception::simulated_fisheye();
      if (!cam.camera_info.empty()) {
        auto loaded = perception::load_camera_info(cam.camera_info);
        if (!loaded) return loaded.error();
        intrinsics = *loaded;
      }
      scenes_.push_back(std::make_unique<sim::CameraScene>(config_, cam, intrinsics, world_,
                                                           options_.seed + static_cast<std::uint32_t>(id)));
      pipelines_.push_back(std::make_unique<runtime::CameraThread>(id, config_, cam, intrinsics,
                                                                   hal::linux_video(), "lockstep", *loop_));
    } else {
      sim::SyntheticCameraOptions co;
      co.seed = options_.seed + static_cast<std::uint32_t>(id);
      cameras_.push_back(std::make_unique<sim::SyntheticCamera>(id, cam, world_, truth, t0_ns_, *loop_, co));
    }
    camera_ids_.push_back(id);
    camera_fps_.push_back(cam.fps_hz);
  }
  if (!options_.telemetry_path.empty()) {
    telemetry_ = std::make_unique<runtime::TelemetryLog>(
        runtime::telemetry_options(config_.telemetry, options_.telemetry_path));
    if (auto st = telemetry_->open(t0_ns_); !st) return st;
    loop_->attach_telemetry(telemetry_.get());
  }

  // The handshake, on simulated time: versions, UDID and gains asked and answered.
  const TimeNs until = now_ns_ + kBaseWaitNs;
  while (driver_->latest().link != kobuki::LinkState::kUp && now_ns_ < until) {
    base_->service(now_ns_);
    driver_->service(0);
    base_->service(now_ns_);
    now_ns_ += kStepNs;
  }
  if (driver_->latest().link != kobuki::LinkState::kUp) {
    return make_error(Errc::kTimeout, "the simulated Kobuki did not come up in lockstep");
  }
  // The world's clock starts with the control loop, as in the daemon.
  t0_ns_ = now_ns_;
  return {};
}

void Lockstep::run(double duration_s, const SampleFn& each_sample) {
  const TimeNs period = static_cast<TimeNs>(1e9 / config_.control.rate_hz);
  const TimeNs end = t0_ns_ + s_to_ns(duration_s);
  loop_->begin(now_ns_);
  struct Delivery {
    TimeNs due_ns, stamp_ns;
    CameraId camera;
    int count;
    std::array<TargetObservation, sim::SyntheticCamera::kMaxFrameObservations> obs;
  };
  std::deque<Delivery> deliveries;
  struct RenderedFrame {
    TimeNs due_ns, stamp_ns;
    std::size_t camera;
    std::uint64_t seq;
    cv::Mat gray;
  };
  std::deque<RenderedFrame> frames;
  std::vector<TimeNs> next_frame;
  std::vector<std::uint64_t> frame_seq(camera_ids_.size(), 0);
  for (std::size_t c = 0; c < camera_ids_.size(); ++c) {
    // The two cameras run unsynchronised: the second starts half a frame later.
    next_frame.push_back(now_ns_ + static_cast<TimeNs>(static_cast<double>(c) * 0.5e9 / camera_fps_[c]));
  }
  TimeNs next_tick = now_ns_ + period, next_sample = now_ns_, next_flush = now_ns_ + kTelemetryFlushNs;
  TimeNs imu_due = now_ns_, lidar_due = now_ns_, last_tick = now_ns_;
  while (now_ns_ <= end) {
    base_->service(now_ns_);
    driver_->service(0);
    if (imu_ && now_ns_ >= imu_due) imu_due = imu_->step(now_ns_);
    if (lidar_ && now_ns_ >= lidar_due) lidar_due = lidar_->step(now_ns_);
    for (std::size_t c = 0; c < camera_ids_.size(); ++c) {
      if (now_ns_ < next_frame[c]) continue;
      next_frame[c] += static_cast<TimeNs>(1e9 / camera_fps_[c]);
      if (!scenes_.empty()) {
        // The frame shows the world at its capture; the detector has it after its processing time.
        RenderedFrame f{now_ns_ + kDetectorLatencyNs, now_ns_, c, frame_seq[c]++, {}};
        scenes_[c]->render(ns_to_s(now_ns_ - t0_ns_), base_->truth().pose, f.gray);
        frames.push_back(std::move(f));
        continue;
      }
      Delivery d{};
      d.stamp_ns = now_ns_;
      d.due_ns = now_ns_ + cameras_[c]->latency_ns();
      d.camera = camera_ids_[c];
      d.count = cameras_[c]->capture(now_ns_, frame_seq[c]++, d.obs);
      deliveries.push_back(d);
    }
    while (!frames.empty() && frames.front().due_ns <= now_ns_) {
      const RenderedFrame& f = frames.front();
      (void)pipelines_[f.camera]->process(f.gray, f.stamp_ns, f.seq);
      frames.pop_front();
    }
    while (!deliveries.empty() && deliveries.front().due_ns <= now_ns_) {
      const Delivery& d = deliveries.front();
      for (int i = 0; i < d.count; ++i) (void)loop_->detections().push(d.obs[static_cast<std::size_t>(i)]);
      loop_->note_frame(d.camera, d.stamp_ns);
      deliveries.pop_front();
    }
    if (now_ns_ >= next_tick) {
      loop_->step({now_ns_, now_ns_ - last_tick, 0});
      last_tick = now_ns_;
      next_tick += period;
      driver_->service(0);      // the command goes out...
      base_->service(now_ns_);  // ...and the base has it before it moves on
    }
    if (now_ns_ >= next_sample) {
      next_sample += kSampleNs;
      if (each_sample) each_sample(ns_to_s(now_ns_ - t0_ns_), base_->truth().pose, loop_->records().load());
    }
    if (telemetry_ && now_ns_ >= next_flush) {
      next_flush += kTelemetryFlushNs;
      telemetry_->flush();
    }
    now_ns_ += kStepNs;
  }
  driver_->close();  // zero velocity on the wire
  base_->service(now_ns_);
  if (telemetry_) telemetry_->stop();
}

}  // namespace followd::app
