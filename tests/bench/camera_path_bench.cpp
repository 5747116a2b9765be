// SPDX-License-Identifier: Apache-2.0
// The whole camera path per frame: MJPEG bytes in, an observation in the control loop's queue out, through
// the capture's frame decoder and the camera's frame processor (detector, tracking window, idle rule), for IR
// and ArUco; a whole-frame search (nothing tracked), a tracked frame, and an idle frame. The frames are
// rendered and encoded as the emulated camera encodes them (grey JPEG, quality 90); the ArUco path also runs
// on a real colour photo (OpenCV's marker photo, 4:2:0). The tracked paths also run on the same frames
// encoded with restart markers, as many UVC cameras send them: every 4 MCUs ("Restart4") and once a row of
// MCUs ("RestartRow"). The ArUco tracked paths also run with aruco.coarse_search ("Coarse"), and the IR crowd
// with the person's beacon coded ("Coded": its apex dark in 3 frames of 15, a 0.5 s code at 30 fps, where the
// detector also looks for pulsing beacons' base LEDs). The baseline is
// today's path before decoding on demand: every frame decoded whole by OpenCV's imdecode, then processed.
#include <benchmark/benchmark.h>
#include <linux/videodev2.h>

#include <map>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <utility>
#include <vector>

#include "drivers/v4l2/frame_decoder.hpp"
#include "hal/serial_link.hpp"
#include "runtime/control_loop.hpp"
#include "runtime/frame_processor.hpp"
#include "sim/ir_renderer.hpp"
#include "sim/marker_renderer.hpp"

// Callgrind's client requests (a dump after each frame); without valgrind's headers (the aarch64 build,
// counted under QEMU instead) they are nothing.
#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#else
#define CALLGRIND_DUMP_STATS \
  do {                       \
  } while (0)
#define CALLGRIND_TOGGLE_COLLECT \
  do {                           \
  } while (0)
#endif

namespace followd {
namespace {

// Restart intervals: none, every 4 MCUs, or once per row of MCUs (80 grey MCUs, 40 colour ones of 16 px).
constexpr int kNoRestart = 0, kRestart4 = 4, kRestartRow = -1;

std::vector<std::uint8_t> encode(const cv::Mat& image, int restart) {
  if (restart == kRestartRow) restart = image.channels() == 1 ? image.cols / 8 : image.cols / 16;
  std::vector<std::uint8_t> out;
  cv::imencode(".jpg", image, out, {cv::IMWRITE_JPEG_QUALITY, 90, cv::IMWRITE_JPEG_RST_INTERVAL, restart});
  return out;
}

enum class Frame { kIr, kDark, kMarker, kPhoto, kIrCrowd, kMarkerCrowd, kIrCrowdPulse };

struct Jpegs {
  cv::Mat ir, marker, photo, dark;  // as rendered (the photo as read: colour)
  cv::Mat ir_crowd, marker_crowd;   // the person and three other wearers
  cv::Mat ir_crowd_pulse;           // the same, the person's beacon in its code's pulse (apex dark)
  std::map<std::pair<Frame, int>, std::vector<std::uint8_t>> encoded;
  const std::vector<std::uint8_t>& get(Frame f, int restart) {
    std::vector<std::uint8_t>& out = encoded[{f, restart}];
    if (out.empty()) {
      const cv::Mat& image = f == Frame::kIr             ? ir
                             : f == Frame::kDark         ? dark
                             : f == Frame::kMarker       ? marker
                             : f == Frame::kIrCrowd      ? ir_crowd
                             : f == Frame::kMarkerCrowd  ? marker_crowd
                             : f == Frame::kIrCrowdPulse ? ir_crowd_pulse
                                                         : photo;
      out = encode(image, restart);
    }
    return out;
  }
  Jpegs() {
    Config config;
    const perception::CameraModel camera(perception::simulated_fisheye(), config.camera(CameraId::kFront));
    sim::IrRenderer renderer(camera, {config.beacon.width_m, config.beacon.height_m});
    sim::IrScene scene;
    scene.beacon_in_base = sim::beacon_facing(2.0, 0.3, 1.1, 0.0);
    scene.floor_reflections = true;
    renderer.render(scene, ir);
    renderer.render(sim::IrScene{}, dark);
    sim::MarkerScene ms;
    ms.id = static_cast<int>(config.aruco.marker_id);
    ms.length_m = config.aruco.marker_length_m;
    ms.marker_in_base = sim::beacon_facing(1.5, 0.2, 0.6, 0.0);
    sim::render_marker(camera, ms, marker);
    // Three other wearers beside the person, nearer and farther, left and right (the same steady beacon,
    // markers of other ids).
    const std::array<Eigen::Vector3d, 3> others = {
        Eigen::Vector3d(1.6, -0.9, 1.1), Eigen::Vector3d(3.0, 1.2, 1.1), Eigen::Vector3d(2.6, -1.8, 1.1)};
    for (const Eigen::Vector3d& o : others) {
      scene.other_beacons.push_back({sim::beacon_facing(o.x(), o.y(), o.z(), 0.0), 0, 1.0});
      ms.others.emplace_back(
          static_cast<int>(config.aruco.marker_id) + 1 + static_cast<int>(ms.others.size()),
          sim::beacon_facing(o.x() - 0.5, o.y() * 0.8, 0.6, 0.0));
    }
    renderer.render(scene, ir_crowd);
    scene.apex_level = 0.0;
    renderer.render(scene, ir_crowd_pulse);
    sim::render_marker(camera, ms, marker_crowd);
    photo = cv::imread(FOLLOWD_SOURCE_DIR "/tests/data/aruco/singlemarkersoriginal.jpg");
  }
};

Jpegs& jpegs() {
  static Jpegs j;
  return j;
}

enum class Mode { kSearch, kTracked, kIdle };

// One path: the detector, what the frames show, how they are encoded, and whether the camera searches, tracks
// or idles. A crowd's control loop is stepped after each frame, so that the others have tracks of their own
// (as in a run, where that changes how the camera searches for them).
struct Case {
  Detector detector;
  Mode mode;
  Frame frame;
  int restart;
  bool coarse = false;  // aruco.coarse_search
  bool coded = false;   // beacon.blink_period_s 0.5 s, the person's apex dark in 3 frames of 15
  bool crowd() const { return frame == Frame::kIrCrowd || frame == Frame::kMarkerCrowd; }
};

// A camera's frame processor against a control loop that is never stepped (the queue drops what it cannot
// hold) unless the case is a crowd. Idle: the track is the front camera's, fresh, and this camera (the rear)
// skips its frames.
struct Path {
  Config config;
  kobuki::KobukiDriver base;
  runtime::ControlLoop loop;
  runtime::FrameProcessor processor;
  TimeNs now = kNsPerSecond;
  static Config make(const Case& c) {
    Config config;
    config.detector = c.detector;
    config.camera(CameraId::kRear).idle_detect_every = c.mode == Mode::kIdle ? 1000000 : 1;
    config.aruco.coarse_search = c.coarse;
    // A coarse search is a whole one: one frame in ten, as it was measured (not a part every third frame).
    if (c.coarse) config.aruco.search_every = config.aruco.others_search_every = 10;
    if (c.coded) config.beacon.blink_period_s = 0.5;
    if (c.frame == Frame::kPhoto) {
      config.aruco.dictionary = ArucoDictionary::k6x6_250;
      config.aruco.marker_id = 23;
      // The photo was not taken from the robot's mount: its markers are at no height in particular.
      config.aruco.min_height_m = -1.0;
      config.aruco.max_height_m = 10.0;
    }
    return config;
  }
  explicit Path(const Case& c)
      : config(make(c)),
        base(config.kobuki, "/nonexistent", hal::make_libserial_link()),
        loop(config, base, [this] { return now; }),
        processor(CameraId::kRear, config, perception::simulated_fisheye(), loop) {
    loop.begin(now);
    if (c.mode == Mode::kIdle) {
      for (int i = 0; i < 10; ++i) {
        TargetObservation obs;
        obs.stamp_ns = now;
        obs.camera = CameraId::kFront;
        obs.count = 1;
        obs.candidates[0] = {2.0f, 0.0f, 0.5f};
        (void)loop.detections().push(obs);
        loop.note_frame(CameraId::kFront, now);
        now += 20 * kNsPerMs;
        loop.step({now, 20 * kNsPerMs, 0});
      }
    }
  }
};

constexpr TimeNs kFrameNs = 33 * kNsPerMs;

// Stamps: tracked frames 33 ms apart (inside the tracking window), searched frames a second apart (outside
// it), idle frames all at one instant just before the front camera's last update (the track stays fresh).
TimeNs stamp_for(Mode mode, Path& p, std::uint64_t i) {
  switch (mode) {
    case Mode::kTracked:
      return p.now + static_cast<TimeNs>(i) * kFrameNs;
    case Mode::kSearch:
      return p.now + static_cast<TimeNs>(i) * kNsPerSecond;
    case Mode::kIdle:
      break;
  }
  return p.now - 10 * kNsPerMs;
}

const std::vector<std::uint8_t>& bytes_for(const Case& c) {
  return jpegs().get(c.mode == Mode::kIdle ? Frame::kDark : c.frame, c.restart);
}

// Under callgrind (scripts/bench) each frame's instructions are a dump of their own (`dump`), the control
// loop's step of a crowd left out of them: a frame's cost is the camera thread's.
void step_crowd(const Case& c, Path& p, TimeNs stamp) {
  if (!c.crowd()) return;
  CALLGRIND_TOGGLE_COLLECT;
  p.now = stamp;  // the loop's clock
  p.loop.note_frame(CameraId::kRear, stamp);
  p.loop.step({stamp, kFrameNs, 0});
  CALLGRIND_TOGGLE_COLLECT;
}

// One frame after another through the frame processor, each decoded on demand (`whole_decode` false) or, as
// before decoding on demand, whole by OpenCV's imdecode first.
void run_path(benchmark::State& state, const Case& c, bool whole_decode, bool dump) {
  Path p(c);
  const std::vector<std::uint8_t>& lit = bytes_for(c);
  const std::vector<std::uint8_t>& pulse = c.coded ? jpegs().get(Frame::kIrCrowdPulse, c.restart) : lit;
  v4l2::EncodedFrame frame;
  cv::Mat gray(480, 640, CV_8UC1);
  std::uint64_t i = 0, found = 0;
  const TimeNs t0 = p.now;
  auto one = [&] {
    const TimeNs stamp =
        c.mode == Mode::kTracked ? t0 + static_cast<TimeNs>(i) * kFrameNs : stamp_for(c.mode, p, i);
    const std::vector<std::uint8_t>& bytes = i % 15 < 3 ? pulse : lit;
    bool hit = false;
    if (whole_decode) {
      const cv::Mat encoded(1, static_cast<int>(bytes.size()), CV_8UC1,
                            const_cast<std::uint8_t*>(bytes.data()));
      cv::imdecode(encoded, cv::IMREAD_GRAYSCALE, &gray);
      hit = p.processor.process(gray, stamp, i);
    } else {
      (void)frame.reset(V4L2_PIX_FMT_MJPEG, 640, 480, 0, bytes.data(), bytes.size());
      hit = p.processor.process(frame, stamp, i);
    }
    found += hit ? 1u : 0u;
    if (dump) CALLGRIND_DUMP_STATS;
    step_crowd(c, p, stamp);
    ++i;
  };
  // Frames before the timed ones (and before the counted dumps): the first finds the target, a crowd's first
  // second gives the others their tracks.
  for (int k = 0; k < (c.crowd() ? 30 : 1); ++k) one();
  for (auto _ : state) one();
  state.counters["found_fraction"] = static_cast<double>(found) / static_cast<double>(i);
  state.counters["decoded_px"] =
      whole_decode ? 640.0 * 480.0
                   : static_cast<double>(p.processor.stats().decoded_px) / static_cast<double>(i);
  if (!whole_decode) {
    state.counters["tracked_fraction"] =
        static_cast<double>(p.processor.stats().tracked) / static_cast<double>(i);
  }
}

// Each path: BM_Path* (timed), BM_PathWholeDecode* (its baseline) and, for scripts/bench under callgrind,
// Frames_Path* and Frames_PathWholeDecode*: 100 frames, each its own dump (and Short_Path*: 20 of them).
#define FOLLOWD_PATH(name, ...)                                        \
  void BM_Path##name(benchmark::State& s) {                            \
    run_path(s, Case{__VA_ARGS__}, false, false);                      \
  }                                                                    \
  void BM_PathWholeDecode##name(benchmark::State& s) {                 \
    run_path(s, Case{__VA_ARGS__}, true, false);                       \
  }                                                                    \
  void Frames_Path##name(benchmark::State& s) {                        \
    run_path(s, Case{__VA_ARGS__}, false, true);                       \
  }                                                                    \
  void Frames_PathWholeDecode##name(benchmark::State& s) {             \
    run_path(s, Case{__VA_ARGS__}, true, true);                        \
  }                                                                    \
  BENCHMARK(BM_Path##name)->Unit(benchmark::kMicrosecond);             \
  BENCHMARK(BM_PathWholeDecode##name)->Unit(benchmark::kMicrosecond);  \
  BENCHMARK(Frames_Path##name)->Iterations(kCountedFrames);            \
  BENCHMARK(Frames_PathWholeDecode##name)->Iterations(kCountedFrames); \
  BENCHMARK(Frames_Path##name)->Name("Short_Path" #name)->Iterations(kShortFrames)

constexpr int kCountedFrames = 100;
// A counter of the whole process (QEMU's instruction-counting plugin: scripts/bench --arch arm64) takes the
// difference of Frames_Path* and Short_Path* over the frames between them: start-up cancels out.
constexpr int kShortFrames = 20;
using enum Mode;
constexpr Detector kIrDetector = Detector::kIr, kArucoDetector = Detector::kAruco;

FOLLOWD_PATH(IrSearch, kIrDetector, kSearch, Frame::kIr, kNoRestart);
FOLLOWD_PATH(IrTracked, kIrDetector, kTracked, Frame::kIr, kNoRestart);
FOLLOWD_PATH(IrIdle, kIrDetector, kIdle, Frame::kIr, kNoRestart);
FOLLOWD_PATH(IrCrowdTracked, kIrDetector, kTracked, Frame::kIrCrowd, kNoRestart);
FOLLOWD_PATH(ArucoSearch, kArucoDetector, kSearch, Frame::kMarker, kNoRestart);
FOLLOWD_PATH(ArucoTracked, kArucoDetector, kTracked, Frame::kMarker, kNoRestart);
FOLLOWD_PATH(ArucoCrowdTracked, kArucoDetector, kTracked, Frame::kMarkerCrowd, kNoRestart);
FOLLOWD_PATH(ArucoPhotoSearch, kArucoDetector, kSearch, Frame::kPhoto, kNoRestart);
FOLLOWD_PATH(ArucoPhotoTracked, kArucoDetector, kTracked, Frame::kPhoto, kNoRestart);
FOLLOWD_PATH(IrTrackedRestart4, kIrDetector, kTracked, Frame::kIr, kRestart4);
FOLLOWD_PATH(IrTrackedRestartRow, kIrDetector, kTracked, Frame::kIr, kRestartRow);
FOLLOWD_PATH(IrSearchRestart4, kIrDetector, kSearch, Frame::kIr, kRestart4);
FOLLOWD_PATH(ArucoTrackedRestart4, kArucoDetector, kTracked, Frame::kMarker, kRestart4);
FOLLOWD_PATH(ArucoTrackedRestartRow, kArucoDetector, kTracked, Frame::kMarker, kRestartRow);
FOLLOWD_PATH(ArucoPhotoTrackedRestart4, kArucoDetector, kTracked, Frame::kPhoto, kRestart4);
// aruco.coarse_search: the tracked frames searched whole, coarsely.
FOLLOWD_PATH(ArucoTrackedCoarse, kArucoDetector, kTracked, Frame::kMarker, kNoRestart, true);
FOLLOWD_PATH(ArucoCrowdTrackedCoarse, kArucoDetector, kTracked, Frame::kMarkerCrowd, kNoRestart, true);
FOLLOWD_PATH(ArucoPhotoTrackedCoarse, kArucoDetector, kTracked, Frame::kPhoto, kNoRestart, true);
// The IR crowd with the person's beacon coded.
FOLLOWD_PATH(IrCrowdTrackedCoded, kIrDetector, kTracked, Frame::kIrCrowd, kNoRestart, false, true);

}  // namespace
}  // namespace followd
