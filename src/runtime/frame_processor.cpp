// SPDX-License-Identifier: Apache-2.0
// A camera's frame processing.
#include "runtime/frame_processor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace followd::runtime {
namespace {
// A detection older than this no longer predicts where the target is: the next frame is searched whole.
constexpr TimeNs kTrackWindowNs = 200 * kNsPerMs;
// Another wearer's window is searched one frame in as many as there are others (in turn): it is kept this
// long after they were last seen in it.
constexpr TimeNs kOtherWindowNs = 500 * kNsPerMs;
// ArUco: the parts of a whole search spread over frames are the left and the right of the frame, each this
// far past the middle: a marker up to twice as wide (0.2 m at 0.23 m in front of the lens) lies whole in one.
constexpr int kPartOverlapPx = 80;

// The window around the last detection's image points, widened by the configured margin.
template <std::size_t N>
cv::Rect tracking_window(const std::array<cv::Point2f, N>& points, double margin_px) {
  float x0 = points[0].x, x1 = points[0].x, y0 = points[0].y, y1 = points[0].y;
  for (const cv::Point2f& p : points) {
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  }
  const auto m = static_cast<float>(margin_px);
  return cv::Rect(
      cv::Point(static_cast<int>(std::floor(x0 - m)), static_cast<int>(std::floor(y0 - m))),
      cv::Point(static_cast<int>(std::ceil(x1 + m)) + 1, static_cast<int>(std::ceil(y1 + m)) + 1));
}
}  // namespace

FrameProcessor::FrameProcessor(CameraId id, const Config& config, const perception::Intrinsics& intrinsics,
                               ControlLoop& loop)
    : id_(id),
      detector_(config.detector),
      idle_detect_every_(config.camera(id).idle_detect_every),
      camera_(intrinsics, config.camera(id)),
      loop_(loop),
      ir_(config.beacon, camera_),
      aruco_(config.aruco, camera_, /*any_id=*/true),
      builder_(camera_, config.camera(id), id) {
  beacons_.reserve(2 * perception::IrBeaconDetector::kMaxDetections);  // the person's window and another's
  take_tunables();
}

void FrameProcessor::take_tunables() {
  const Mailbox<Tunables>& mailbox = loop_.tunables();
  const std::uint64_t version = mailbox.version();
  if (version == tunables_seen_) return;
  tunables_seen_ = version;
  const Tunables t = mailbox.load();
  revision_ = t.revision;
  if (detector_ == Detector::kIr) {
    ir_.set_config(t.beacon);
    roi_margin_px_ = t.beacon.roi_margin_px;
    search_every_ = t.beacon.search_every;
    others_search_every_ = t.beacon.others_search_every;
    reach_px_ = static_cast<int>(std::ceil(t.beacon.max_blob_radius_px)) + 3;  // the LED centre's refinement
    worn_rows_ = perception::worn_rows(camera_, t.beacon, reach_px_);
    ir_.set_search_area(worn_rows_);
  } else {
    aruco_.set_config(t.aruco);  // (a new dictionary or marker rebuilds OpenCV's detector: it allocates)
    roi_margin_px_ = t.aruco.roi_margin_px;
    search_every_ = t.aruco.search_every;
    others_search_every_ = t.aruco.others_search_every;
    coarse_search_ = t.aruco.coarse_search;
    reach_px_ =
        6;  // the corners' sub-pixel refinement window (OpenCV's cornerRefinementWinSize 5) and one more
    worn_rows_ = perception::worn_rows(camera_, t.aruco, reach_px_);
    aruco_.set_search_area(worn_rows_);
  }
}

bool FrameProcessor::process(const cv::Mat& gray, TimeNs stamp_ns, std::uint64_t sequence) {
  v4l2::GrayFrame frame(gray);
  return process(frame, stamp_ns, sequence);
}

bool FrameProcessor::process(v4l2::FrameSource& frame, TimeNs stamp_ns, std::uint64_t sequence) {
  take_tunables();
  if (recorder_ != nullptr) record(frame, stamp_ns, sequence);
  loop_.note_frame(id_, stamp_ns);
  std::array<TargetObservation, kMaxFrameBeacons> obs;
  std::size_t found_count = 0;
  bool found = false;
  bool person_found = true;  // (ArUco: the person's own marker among those found)
  // Tracking: search a window around the last detection first (the detectors fall back to the whole frame),
  // and warm-start the beacon's pose from the last one.
  const bool recent = last_found_ns_ > 0 && stamp_ns - last_found_ns_ <= kTrackWindowNs;
  bool tracking = recent;
  // Idle: the person is tracked through the other camera and this one has not seen them lately. It looks at
  // one frame in cameras.*.idle_detect_every, enough to notice them coming round.
  bool idle = false;
  // The track as the control loop last published it, read once per frame: for the idle rule and for the
  // beacon the tracking window follows.
  const CameraView published = loop_.camera_view().load();
  const tracking::TrackEstimate& est = published.estimate;
  // The window holds the person's beacon or marker. Every other wearer seen in this camera keeps a window of
  // their own, searched on each tracked frame beside the person's, so that each keeps a track of their own
  // and none is taken for the person when it passes through the window; a wearer not seen yet (a stranger
  // coming into view) is found on one frame in beacon.search_every (aruco.*; others_search_every while
  // someone else is tracked): IR searches it whole; ArUco (unless aruco.coarse_search) tracks it and searches
  // one part of the whole search besides, in turn, so that no frame carries a whole search.
  std::size_t part = kNoPart;
  if (tracking) {
    const std::int64_t every = published.others > 0 ? others_search_every_ : search_every_;
    if (++since_whole_ >= every) {
      since_whole_ = 0;
      if (detector_ == Detector::kAruco && !coarse_search_) {
        part = next_part_++ % (2 * aruco_.threshold_count());
      } else {
        tracking = false;
      }
    }
  }
  if (!tracking) since_whole_ = 0;
  if (!tracking && idle_detect_every_ > 1) {
    const bool elsewhere =
        est.valid() && est.last_camera != id_ && stamp_ns - est.last_update_ns <= kTrackWindowNs;
    idle = elsewhere && idle_frames_++ % static_cast<std::uint64_t>(idle_detect_every_) != 0;
    if (!elsewhere) idle_frames_ = 0;
  }
  found_shapes_.count = 0;
  found_shapes_.sequence = sequence;
  found_shapes_.after_tick = published.seq;
  const cv::Rect frame_rect(0, 0, frame.width(), frame.height());
  auto widened = [&](const cv::Rect& r) {
    return cv::Rect(r.x - reach_px_, r.y - reach_px_, r.width + 2 * reach_px_, r.height + 2 * reach_px_) &
           frame_rect;
  };
  auto fresh = [&](const OtherWindow& w) { return stamp_ns - w.seen_ns <= kOtherWindowNs; };
  // IR: every beacon found goes to the tracker, which tells the person's from another's; the tracking window
  // follows the one nearest the track, or while there is none the one nearest the robot (the tracker
  // acquires the nearest person); the others keep windows of their own.
  auto take_beacons = [&]() {
    found_count = 0;
    kept_count_ = 0;
    const double to_x = est.valid() ? est.x_m : 0.0, to_y = est.valid() ? est.y_m : 0.0;
    std::size_t window_beacon = 0;
    double nearest = std::numeric_limits<double>::infinity();
    std::array<std::size_t, kMaxFrameBeacons> taken{};
    for (std::size_t i = 0; i < beacons_.size() && found_count < kMaxFrameBeacons; ++i) {
      const perception::BeaconDetection& b = beacons_[i];
      TargetObservation& o = obs[found_count];
      if (!builder_.from_beacon(b, stamp_ns, o)) continue;
      taken[found_count] = i;
      if (recorder_ != nullptr) note_shape(b.points_px.data(), 3, !b.apex_lit, o);
      const double d = std::hypot(o.candidates[0].x_m - to_x, o.candidates[0].y_m - to_y);
      if (d < nearest) nearest = d, window_beacon = i;
      ++found_count;
    }
    if (found_count == 0) return false;
    window_ = tracking_window(beacons_[window_beacon].points_px, roi_margin_px_);
    last_pose_ = beacons_[window_beacon].poses[0];
    for (std::size_t k = 0; k < found_count; ++k) {
      if (taken[k] != window_beacon) {
        keep_other(tracking_window(beacons_[taken[k]].points_px, roi_margin_px_), stamp_ns, 0,
                   beacons_[taken[k]].poses[0]);
      }
    }
    return true;
  };
  // ArUco: every marker of the dictionary goes to the tracker with its id: the person's id is theirs,
  // another is someone else, who keeps a track of their own (and so does not pull the person's when
  // passing) and a window of their own. The window follows the person's marker; a window that holds only
  // someone else's is a miss.
  auto take_markers = [&](bool whole) {
    // The person's marker first: with more markers in view than are passed on, theirs is never the one left
    // out (the window would never follow it, and every frame would be searched whole).
    const auto theirs =
        std::find_if(markers_.begin(), markers_.end(),
                     [&](const perception::MarkerDetection& m) { return m.id == aruco_.config().marker_id; });
    if (theirs != markers_.end()) std::rotate(markers_.begin(), theirs, theirs + 1);
    found_count = 0;
    kept_count_ = 0;
    bool person = false;
    for (std::size_t i = 0; i < markers_.size() && found_count < kMaxFrameBeacons; ++i) {
      const perception::MarkerDetection& m = markers_[i];
      // A marker found in two windows is one marker.
      const bool twice = std::any_of(markers_.begin(), markers_.begin() + static_cast<std::ptrdiff_t>(i),
                                     [&](const perception::MarkerDetection& e) { return same_marker(e, m); });
      TargetObservation& o = obs[found_count];
      if (twice || !perception::is_worn_height(camera_, m, aruco_.config()) ||
          !builder_.from_marker(m, stamp_ns, o))
        continue;
      if (recorder_ != nullptr) note_shape(m.corners_px.data(), 4, false, o);
      ++found_count;
      if (person || m.id != aruco_.config().marker_id) {
        keep_other(tracking_window(m.corners_px, roi_margin_px_), stamp_ns, aruco_.module_px_of(m), {});
        continue;
      }
      person = true;
      window_ = tracking_window(m.corners_px, roi_margin_px_);
    }
    person_found = person;
    return person || (whole && found_count > 0);
  };
  // A tracked frame searches one other wearer's window beside the person's, each in turn (a frame's cost
  // does not grow with the crowd), unless the person's window holds it.
  const std::size_t turn = other_count_ > 0 ? next_other_++ % other_count_ : 0;
  auto searched = [&](std::size_t k, const cv::Rect& roi) {
    const OtherWindow& w = others_[k];
    return k == turn && fresh(w) && (w.window & frame_rect & roi) != (w.window & frame_rect);
  };
  bool corrupt = false;
  if (idle) {
    ++stats_.idle;
  } else {
    const std::uint64_t before = frame.decoded_px();
    const cv::Rect roi = tracking ? window_ & frame_rect : cv::Rect();
    if (roi.area() > 0) {
      // One decode for what a tracked frame looks at: the person's window and the others', with the pixels
      // the detector reads around them.
      cv::Rect wanted = widened(roi);
      for (std::size_t k = 0; k < other_count_; ++k) {
        if (searched(k, roi)) wanted |= widened(others_[k].window & frame_rect);
      }
      const cv::Rect part_rect = part != kNoPart ? search_part(part, frame_rect) : cv::Rect();
      if (part_rect.area() > 0) wanted |= widened(part_rect);
      cv::Rect decoded;
      const cv::Mat* gray = frame.window(wanted, decoded);
      corrupt = gray == nullptr;
      if (gray) {
        if (detector_ == Detector::kIr) {
          ir_.set_prior(&last_pose_);
          ir_.detect(*gray, roi, beacons_, false);
          if (!beacons_.empty()) {
            for (std::size_t k = 0; k < other_count_; ++k) {
              if (!searched(k, roi)) continue;
              ir_.set_prior(&others_[k].pose);
              ir_.detect(*gray, others_[k].window & frame_rect, more_beacons_, false);
              // A beacon found in two windows is one beacon, and a triangle that borrows a blob of one
              // found in the person's window is a ghost of it (the detector's rule, across windows).
              const std::size_t from = beacons_.size();
              beacons_.insert(beacons_.end(), more_beacons_.begin(), more_beacons_.end());
              (void)perception::drop_ghosts(beacons_, from, &others_[k].pose);
            }
            found = take_beacons();
            if (found) ++stats_.tracked;  // (a window whose beacons all fail is searched whole below)
          }
        } else {
          aruco_.detect(*gray, roi, markers_, false);
          if (std::any_of(markers_.begin(), markers_.end(), [&](const perception::MarkerDetection& m) {
                return m.id == aruco_.config().marker_id;
              })) {
            for (std::size_t k = 0; k < other_count_; ++k) {
              if (searched(k, roi)) {
                aruco_.search(*gray, others_[k].window & frame_rect, others_[k].module_px, markers_);
              }
            }
            // This frame's part of the search for wearers not seen yet: one threshold, one half.
            if (part_rect.area() > 0) {
              aruco_.search_threshold(*gray, part_rect, part / 2, markers_);
            }
            found = take_markers(false);
            if (found) ++stats_.tracked;
          }
        }
      }
    }
    if (!found && !corrupt) {
      // Not tracking, or the window held nothing: the whole frame, which is the rows where a worn beacon or
      // marker can be seen (the detectors' search area), and (IR) the person's window.
      const cv::Rect window = window_ & frame_rect;
      const bool person_first = detector_ == Detector::kIr && recent && roi.area() == 0 && window.area() > 0;
      const bool coarse = detector_ == Detector::kAruco && coarse_search_ && recent && roi.area() == 0;
      const cv::Rect rows = worn_rows_ & frame_rect;
      const bool banded = !coarse && rows.area() > 0 && rows != frame_rect;
      cv::Rect decoded;
      const cv::Mat* gray =
          banded ? frame.window(person_first ? rows | widened(window) : rows, decoded) : frame.all();
      corrupt = gray == nullptr;
      if (gray) {
        if (detector_ == Detector::kIr) {
          // The person's beacon tracked lately, on a frame searched whole to find others: their window first,
          // warm-started, so that theirs is found however many triangles of other lights the frame holds
          // (the whole frame's search solves the best-shaped few).
          beacons_.clear();
          if (person_first) {
            ir_.set_prior(&last_pose_);
            ir_.detect(*gray, window, beacons_, false);
          }
          // Cold solves; the person's beacon (if tracked lately) decides which of the triangles that share
          // its LEDs is theirs.
          ir_.set_prior(recent ? &last_pose_ : nullptr, /*warm_start=*/false);
          ir_.detect(*gray, cv::Rect(), more_beacons_, true);
          const std::size_t from = beacons_.size();
          beacons_.insert(beacons_.end(), more_beacons_.begin(), more_beacons_.end());
          (void)perception::drop_ghosts(beacons_, from, recent ? &last_pose_ : nullptr);
          found = take_beacons();
        } else {
          // A tracked frame's whole search for others where aruco.coarse_search is set, coarse (while the
          // person is lost, at full resolution: the detector's reach).
          if (coarse) {
            aruco_.search_coarse(*gray, markers_);
          } else {
            aruco_.detect(*gray, cv::Rect(), markers_, true);
          }
          found = take_markers(true);
        }
      }
    }
    if (!corrupt) {
      // The others seen this frame, and those seen lately that it did not find again (a wearer hidden for a
      // frame keeps their window while it is fresh), none wholly inside the person's window (searched with
      // it). Found again: a window seen this frame and a kept one that each hold the other's centre (the same
      // wearer, moved less than the margin). Two wearers side by side have windows that overlap by their
      // margins, and each keeps theirs; so does one whose window the person's overlaps.
      auto centre = [](const cv::Rect& r) { return cv::Point(r.x + r.width / 2, r.y + r.height / 2); };
      for (std::size_t k = 0; k < other_count_ && kept_count_ < kMaxOthers; ++k) {
        const OtherWindow& w = others_[k];
        const bool again =
            std::any_of(kept_.begin(), kept_.begin() + static_cast<std::ptrdiff_t>(kept_count_),
                        [&](const OtherWindow& n) {
                          return n.window.contains(centre(w.window)) && w.window.contains(centre(n.window));
                        });
        if (!again && fresh(w) && (w.window & window_) != w.window) kept_[kept_count_++] = w;
      }
      others_ = kept_;
      other_count_ = kept_count_;
    }
    stats_.decoded_px += frame.decoded_px() - before;
  }
  if (corrupt) ++stats_.corrupt;
  if (recorder_ != nullptr) recorder_->detections(id_, stamp_ns, found_shapes_);
  if (found) {
    if (person_found) last_found_ns_ = stamp_ns;
    for (std::size_t i = 0; i < found_count; ++i) {
      obs[i].frame_seq = sequence;
      (void)loop_.detections().push(obs[i]);
    }
    if (person_found) ++stats_.detections;  // (ArUco: frames with the person's marker)
  }
  ++stats_.frames;
  return found;
}

cv::Rect FrameProcessor::search_part(std::size_t part, const cv::Rect& frame) const {
  const cv::Rect rows = worn_rows_ & frame;
  const cv::Rect area = rows.area() > 0 ? rows : frame;
  const int middle = area.x + area.width / 2;
  const cv::Rect half = part % 2 == 0
                            ? cv::Rect(area.x, area.y, middle + kPartOverlapPx - area.x, area.height)
                            : cv::Rect(middle - kPartOverlapPx, area.y,
                                       area.x + area.width - (middle - kPartOverlapPx), area.height);
  return half & area;
}

void FrameProcessor::keep_other(const cv::Rect& window, TimeNs stamp_ns, double module_px,
                                const perception::PoseSolution& pose) {
  if (kept_count_ >= kMaxOthers) return;
  kept_[kept_count_++] = {window, stamp_ns, module_px, pose};
}

void FrameProcessor::note_shape(const cv::Point2f* points, std::size_t n, bool apex_dark,
                                const TargetObservation& obs) {
  if (found_shapes_.count >= found_shapes_.shapes.size()) return;
  FrameDetections::Shape& s = found_shapes_.shapes[found_shapes_.count++];
  s.points = static_cast<std::uint8_t>(std::min<std::size_t>(n, 4));
  for (std::size_t k = 0; k < s.points; ++k) s.xy[2 * k] = points[k].x, s.xy[2 * k + 1] = points[k].y;
  s.apex_dark = apex_dark;
  s.range_m = std::hypot(obs.candidates[0].x_m, obs.candidates[0].y_m);
  s.bearing_rad = std::atan2(obs.candidates[0].y_m, obs.candidates[0].x_m);
}

void FrameProcessor::record(v4l2::FrameSource& frame, TimeNs stamp_ns, std::uint64_t sequence) {
  const std::uint8_t* jpeg = nullptr;
  std::size_t size = 0;
  if (frame.jpeg(jpeg, size)) {
    recorder_->frame(id_, stamp_ns, sequence, FrameBytes::kJpeg, frame.width(), frame.height(), jpeg, size);
    return;
  }
  // A frame of another kind (a rendered one, raw YUYV or GREY): its grey pixels, as the detectors see them.
  const cv::Mat* gray = frame.all();
  if (gray == nullptr || !gray->isContinuous()) return;
  recorder_->frame(id_, stamp_ns, sequence, FrameBytes::kGray, gray->cols, gray->rows, gray->data,
                   gray->total());
}

}  // namespace followd::runtime
