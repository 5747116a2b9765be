// SPDX-License-Identifier: Apache-2.0
// One camera's frame processing: the configured detector on a grey frame (inside the tracking window around
// the last detection first, the beacon's pose warm-started from the last one), the idle-camera rule, and the
// observations pushed to the control loop's queue (every beacon in view, as one frame's alternatives). It
// takes the published tunables before each frame, so a reload reaches the detector on the next frame. The
// camera thread calls it for every captured frame, the lockstep simulation for every rendered one.
// Thread-bound.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <vector>

#include "core/config.hpp"
#include "core/seqlock.hpp"
#include "drivers/v4l2/frame_decoder.hpp"
#include "perception/aruco_detector.hpp"
#include "perception/camera_model.hpp"
#include "perception/ir_detector.hpp"
#include "perception/observation_builder.hpp"
#include "runtime/control_loop.hpp"
#include "runtime/record_sink.hpp"

namespace followd::runtime {

struct CameraStats {
  // detections: frames with a beacon in view, or with the person's marker (another marker is passed on too)
  std::uint64_t frames = 0, detections = 0, skipped = 0, corrupt = 0, stalls = 0, reopens = 0;
  std::uint64_t closes = 0;      // the capture closed on an error (an unplug), to reopen
  std::uint64_t tracked = 0;     // frames found inside the tracking window (warm-started for the beacon)
  std::uint64_t idle = 0;        // frames not searched while the other camera had the person
  std::uint64_t decoded_px = 0;  // pixels decoded: idle frames none, tracked frames their window
};

class FrameProcessor {
 public:
  FrameProcessor(CameraId id, const Config& config, const perception::Intrinsics& intrinsics,
                 ControlLoop& loop);
  FrameProcessor(const FrameProcessor&) = delete;
  FrameProcessor& operator=(const FrameProcessor&) = delete;
  /// One frame through detection into the control loop's queue; returns whether the target was found. It
  /// decodes what it looks at: nothing of an idle frame, the tracking window of a tracked one, the whole
  /// frame when it searches it. A frame whose data turns out corrupt is counted (stats().corrupt) and
  /// dropped.
  bool process(v4l2::FrameSource& frame, TimeNs stamp_ns, std::uint64_t sequence);
  bool process(const cv::Mat& gray, TimeNs stamp_ns, std::uint64_t sequence);
  CameraId id() const { return id_; }
  /// The flight recorder: each frame as it is processed (JPEG as captured, else its grey pixels).
  void attach_recorder(RecordSink* recorder) { recorder_ = recorder; }
  /// Frames, detections, tracked and idle frames so far (the capture's counters are the caller's).
  const CameraStats& stats() const { return stats_; }
  /// The revision of the tunables the detectors run with.
  std::uint64_t revision() const { return revision_; }

 private:
  // Beacons or markers of one frame passed on: the person's and up to five others' (three other wearers in
  // view and a ghost or two), best first, the person's marker always among them.
  static constexpr std::size_t kMaxFrameBeacons = 6;
  static constexpr std::size_t kMaxOthers = kMaxFrameBeacons - 1;  // other wearers' windows kept
  // Another wearer seen in this camera: the window a tracked frame searches for them.
  struct OtherWindow {
    cv::Rect window;
    TimeNs seen_ns = 0;
    double module_px = 0;           // ArUco: their marker's side over its modules (the window's threshold)
    perception::PoseSolution pose;  // IR: their beacon's last pose (the window's solves start from it)
  };
  void take_tunables();
  void keep_other(const cv::Rect& window, TimeNs stamp_ns, double module_px,
                  const perception::PoseSolution& pose);
  CameraId id_;
  Detector detector_;
  std::int64_t idle_detect_every_;
  perception::CameraModel camera_;
  ControlLoop& loop_;
  perception::IrBeaconDetector ir_;
  perception::ArucoDetector aruco_;
  perception::ObservationBuilder builder_;
  std::uint64_t tunables_seen_ = 0;  // the mailbox version last taken
  std::uint64_t revision_ = 0;
  double roi_margin_px_ = 0;
  // One tracked frame in this many searched whole (beacon.* or aruco.*), and in that many while someone else
  // is tracked.
  std::int64_t search_every_ = 1, others_search_every_ = 1;
  std::int64_t since_whole_ = 0;  // tracked frames since the last whole one
  bool coarse_search_ = false;    // aruco.coarse_search
  static constexpr std::size_t kNoPart = ~std::size_t{0};
  std::size_t next_part_ = 0;  // ArUco: the part of the whole search the next search for others takes
  cv::Rect search_part(std::size_t part, const cv::Rect& frame) const;
  // The other wearers seen lately, each with a window of their own that tracked frames search too.
  std::array<OtherWindow, kMaxOthers> others_{};
  std::size_t other_count_ = 0;
  std::size_t next_other_ = 0;  // the one whose window the next tracked frame searches (one a frame, in turn)
  std::array<OtherWindow, kMaxOthers> kept_{};  // this frame's, becoming others_
  std::size_t kept_count_ = 0;
  std::vector<perception::BeaconDetection> more_beacons_;  // another wearer's window's
  int reach_px_ = 0;  // how far outside a blob or a corner the detector reads pixels
  // The rows where a worn beacon or marker can be seen: what a whole-frame search decodes and searches.
  cv::Rect worn_rows_;
  CameraStats stats_;
  std::vector<perception::BeaconDetection> beacons_;
  RecordSink* recorder_ = nullptr;
  void record(v4l2::FrameSource& frame, TimeNs stamp_ns, std::uint64_t sequence);
  void note_shape(const cv::Point2f* points, std::size_t n, bool apex_dark, const TargetObservation& obs);
  FrameDetections found_shapes_;  // this frame's, for the recorder
  std::vector<perception::MarkerDetection> markers_;
  TimeNs last_found_ns_ = 0;
  std::uint64_t idle_frames_ = 0;
  cv::Rect window_;
  perception::PoseSolution last_pose_;
};

}  // namespace followd::runtime
