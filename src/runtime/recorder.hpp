// SPDX-License-Identifier: Apache-2.0
// The flight recorder: an MCAP file that Foxglove, Lichtblick and PlotJuggler open with no plugin. The
// control loop, the camera threads and the log hand their records over through bounded queues and
// preallocated frame slots (never blocking, never allocating; what does not fit is dropped and counted),
// and one writer thread turns them into messages:
//   /tf                      foxglove.FrameTransforms  odom → base_link (each tick), base_link → each camera
//   /camera/{front,rear}     foxglove.CompressedImage  the frames as the frame processing had them (JPEG as
//                                                      captured, a rendered frame as lossless PNG)
//   /detections              followd.Observation       each observation the tracker was given
//   /follow                  followd.Tick              the tick: state, the person, every track, command,
//                                                      safety (the telemetry record's fields)
//   /tracks                  foxglove.SceneUpdate      every track in base_link, the person's marked
//   /kobuki /imu /lidar      followd.*                 each new reading of the devices
//   /log                     foxglove.Log              the daemon's log lines
// and the effective config as metadata. Times are the capture times the daemon uses. More channels (the
// simulated world's ground truth) can be added before open() and published from one thread.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/log.hpp"
#include "core/result.hpp"
#include "perception/camera_model.hpp"
#include "record/mcap_file.hpp"
#include "runtime/bounded_queue.hpp"
#include "runtime/record_sink.hpp"

namespace followd::runtime {

/// How the recorder writes: the whole run to one file; files only around events, from a memory ring of the
/// last pre_s seconds; or files one after the other within a disk budget.
enum class RecordOutput : std::uint8_t { kWhole, kEvents, kContinuous };

struct RecorderOptions {
  RecordOutput output = RecordOutput::kWhole;
  std::string path;  // kWhole: written as PATH.part, renamed to PATH when closed
  std::string dir;   // kEvents, kContinuous: where the files go (each NAME.part until closed)
  double pre_s = 20, post_s = 10;
  std::uint64_t ring_bytes = 96ull << 20;
  std::uint64_t max_file_bytes = 256ull << 20;
  std::uint64_t max_disk_bytes = 2048ull << 20;
  // A lockstep run waits for room rather than drop a record, so that the recording is whole.
  bool wait_when_full = false;
  std::uint32_t frame_every = 1;      // record one frame in this many, per camera (0: none)
  std::size_t frame_slots = 8;        // frames in flight to the writer
  std::size_t frame_bytes = 1 << 20;  // the largest frame a slot holds (640x480 grey is 300 KiB)
  std::array<bool, 2> camera_known{};
  std::array<Eigen::Isometry3d, 2> base_from_camera{Eigen::Isometry3d::Identity(),
                                                    Eigen::Isometry3d::Identity()};
  std::array<perception::Intrinsics, 2> intrinsics{};  // each known camera's lens (metadata "intrinsics")
  std::map<std::string, std::string> config;  // the effective config, key → value (metadata "config")
  std::uint64_t chunk_bytes = 1 << 20;
  std::function<TimeNs()> clock;  // the robot's time, for the log lines (empty: CLOCK_MONOTONIC)
};

/// followd's numbers for the recorder's channels.
struct RecordChannels {
  std::uint16_t tf = 0, follow = 1, tracks = 2, detections = 3, kobuki = 4, imu = 5, lidar = 6, log = 7;
  std::array<std::uint16_t, 2> camera{8, 9};
  std::array<std::uint16_t, 2> annotations{10, 11};
  // What `followd replay` runs on: each tick's readings, exactly, and each recorded frame's place.
  std::uint16_t replay_tick = 12, replay_frame = 13;
};

struct RecorderStats {
  std::uint64_t messages = 0, bytes = 0;
  std::uint64_t dropped_ticks = 0, dropped_frames = 0, dropped_observations = 0, dropped_logs = 0;
  std::uint64_t frames = 0;
  std::uint64_t events = 0, files = 0;  // events seen; files closed
  std::uint64_t ring_bytes = 0;         // events: what the memory ring holds
};

class Recorder final : public RecordSink {
 public:
  explicit Recorder(RecorderOptions options);
  ~Recorder() override;
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// A channel of its own (before open()): its id for publish().
  int add_channel(const std::string& topic, const std::string& schema_name, const std::string& schema_json);
  /// Creates the file and its channels; an error names the path.
  [[nodiscard]] Status open();
  void start();
  /// Writes out what is queued, closes the file (its summary and indexes) and renames it into place.
  [[nodiscard]] Status stop();

  void tick(const TickSnapshot& s) override;
  void observation(const TargetObservation& obs) override;
  void frame(CameraId camera, TimeNs stamp_ns, std::uint64_t sequence, FrameBytes layout, int width,
             int height, const std::uint8_t* data, std::size_t size) override;
  void detections(CameraId camera, TimeNs stamp_ns, const FrameDetections& found) override;
  /// A message on an added channel; from one thread (it allocates: not for the device threads).
  void publish(int channel, TimeNs stamp_ns, std::string json);
  /// Log lines go to /log while recording (the log sink's tap).
  void tap_log();
  /// An operator's mark (SIGUSR1, `followd mark`): an event. Async-signal-safe.
  void mark() { mark_.store(true, std::memory_order_relaxed); }
  /// The file being written, if any (for the status).
  std::string current_file() const;

  RecorderStats stats() const;
  const std::string& path() const { return options_.path; }

 private:
  struct FrameRef {
    std::uint32_t slot;
    CameraId camera;
    FrameBytes layout;
    TimeNs stamp_ns;
    std::uint64_t sequence;
    int width, height;
    std::size_t size;
  };
  struct Found {
    CameraId camera;
    TimeNs stamp_ns;
    FrameDetections d;
  };
  struct LogLine {
    TimeNs stamp_ns;
    std::uint8_t level;
    char component[24];
    char text[232];
  };
  struct Extra {
    int channel;
    TimeNs stamp_ns;
    std::string json;
  };
  static void on_log(void* self, std::string_view component, LogLevel level, std::string_view text,
                     TimeNs now_ns);
  void run();
  bool drain();  // writes what is queued; false when nothing was
  void write_tick(const TickSnapshot& s);
  void write_replay_tick(const TickSnapshot& s);
  void write_observation(const TargetObservation& o);
  void write_frame(const FrameRef& f);
  void write_log(const LogLine& l);
  void write_detections(const Found& f);
  void write(std::uint16_t channel, TimeNs stamp_ns, const std::string& json);
  void emit(std::uint16_t channel, TimeNs stamp_ns, std::string json);
  [[nodiscard]] Status open_file(const std::string& path);
  void close_file();
  void event(TimeNs stamp_ns, const std::string& what);
  void prune_disk();
  std::string file_name(const std::string& kind) const;
  template <class Q, class T>
  bool put(Q& queue, const T& item);

  RecorderOptions options_;
  record::McapFile file_;
  // followd's numbers for its channels, the same whatever file they go to; the added ones after them.
  static constexpr RecordChannels ch_{};
  static constexpr std::size_t kFirstAdded = 14, kMaxAdded = 6;
  std::array<std::uint16_t, kFirstAdded + kMaxAdded> file_channel_{};  // the open file's ids
  struct Added {
    std::string topic, schema_name, schema;
  };
  std::vector<Added> added_;
  BoundedQueue<TickSnapshot, 256> ticks_;
  BoundedQueue<TargetObservation, 1024> observations_;
  BoundedQueue<FrameRef, 32> frames_;
  BoundedQueue<std::uint32_t, 32> free_slots_;
  BoundedQueue<LogLine, 256> logs_;
  BoundedQueue<Found, 128> found_;
  std::vector<std::vector<std::uint8_t>> slots_;
  std::array<std::uint64_t, 2> frame_count_{};  // per camera, for frame_every (each camera's own thread)
  std::mutex extra_mutex_;
  std::deque<Extra> extra_;
  std::atomic<bool> running_{false};
  std::thread thread_;
  std::atomic<bool> tapped_{false};
  Logger log_{"recorder"};
  std::atomic<bool> mark_{false};
  mutable std::mutex file_mutex_;  // current_file_ for the status
  std::string current_file_;
  // The writer thread's.
  struct Held {
    std::uint16_t channel;
    TimeNs stamp_ns;
    std::string json;
  };
  std::deque<Held> ring_;
  std::uint64_t ring_held_ = 0;
  TimeNs newest_ns_ = 0;
  TimeNs event_until_ns_ = -1;  // events: the open file ends after this
  control::FollowerState last_state_ = control::FollowerState::kIdle;
  std::uint32_t last_reasons_ = 0;
  std::atomic<std::uint64_t> events_{0}, files_{0}, ring_bytes_{0};
  TimeNs last_static_tf_ns_ = -1;
  TimeNs last_base_ns_ = 0, last_imu_ns_ = 0, last_lidar_ns_ = 0;
  Status failed_;
  std::atomic<std::uint64_t> messages_{0}, frames_written_{0}, bytes_{0};
  std::atomic<std::uint64_t> dropped_ticks_{0}, dropped_frames_{0}, dropped_obs_{0}, dropped_logs_{0};
  std::string json_, payload_;
  std::vector<std::uint8_t> png_;
};

}  // namespace followd::runtime
