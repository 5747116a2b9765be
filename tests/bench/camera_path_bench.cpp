// SPDX-License-Identifier: Apache-2.0
// The whole camera path per frame: MJPEG bytes in, an observation in the control loop's queue out, through
// the capture's frame decoder and the camera's frame processor (detector, tracking window, idle rule), for IR
// and ArUco; a whole-frame search (nothing tracked), a tracked frame, and an idle frame. The frames are
// rendered and encoded as the emulated camera encodes them (grey JPEG, quality 90); the ArUco path also runs
// on a real colour photo (OpenCV's marker photo, 4:2:0). The tracked paths also run on the same frames
// encoded with restart markers, as many UVC cameras send them: every 4 MCUs ("Restart4") and once a row of
// MCUs ("RestartRow"). The baseline is today's path before decoding on demand: every frame decoded whole by
// OpenCV's imdecode, then processed.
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

enum class Frame { kIr, kDark, kMarker, kPhoto };

struct Jpegs {
  cv::Mat ir, marker, photo, dark;  // as rendered (the photo as read: colour)
  std::map<std::pair<Frame, int>, std::vector<std::uint8_t>> encoded;
  const std::vector<std::uint8_t>& get(Frame f, int restart) {
    std::vector<std::uint8_t>& out = encoded[{f, restart}];
    if (out.empty()) {
      const cv::Mat& image = f == Frame::kIr       ? ir
                             : f == Frame::kDark   ? dark
                             : f == Frame::kMarker ? marker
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
    photo = cv::imread(FOLLOWD_SOURCE_DIR "/tests/data/aruco/singlemarkersoriginal.jpg");
  }
};

Jpegs& jpegs() {
  static Jpegs j;
  return j;
}

enum class Mode { kSearch, kTracked, kIdle };

// A camera's frame processor against a control loop that is never stepped (the queue drops what it cannot
// hold). Idle: the track is the front camera's, fresh, and this camera (the rear) skips its frames.
struct Path {
  Config config;
  kobuki::KobukiDriver base;
  runtime::ControlLoop loop;
  runtime::FrameProcessor processor;
  TimeNs now = kNsPerSecond;
  static Config make(Detector detector, Mode mode, bool photo) {
    Config c;
    c.detector = detector;
    c.camera(CameraId::kRear).idle_detect_every = mode == Mode::kIdle ? 1000000 : 1;
    if (photo) {
      c.aruco.dictionary = ArucoDictionary::k6x6_250;
      c.aruco.marker_id = 23;
    }
    return c;
  }
  Path(Detector detector, Mode mode, bool photo = false)
      : config(make(detector, mode, photo)),
        base(config.kobuki, "/nonexistent", hal::make_libserial_link()),
        loop(config, base, [this] { return now; }),
        processor(CameraId::kRear, config, perception::simulated_fisheye(), loop) {
    loop.begin(now);
    if (mode == Mode::kIdle) {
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

// Stamps: tracked frames 33 ms apart (inside the tracking window), searched frames a second apart (outside
// it), idle frames all at one instant just before the front camera's last update (the track stays fresh).
TimeNs stamp_for(Mode mode, Path& p, std::uint64_t i) {
  switch (mode) {
    case Mode::kTracked:
      return p.now + static_cast<TimeNs>(i) * 33 * kNsPerMs;
    case Mode::kSearch:
      return p.now + static_cast<TimeNs>(i) * kNsPerSecond;
    case Mode::kIdle:
      break;
  }
  return p.now - 10 * kNsPerMs;
}

const std::vector<std::uint8_t>& bytes_for(Detector detector, Mode mode, bool photo, int restart) {
  Jpegs& j = jpegs();
  if (mode == Mode::kIdle) return j.get(Frame::kDark, restart);
  if (detector == Detector::kIr) return j.get(Frame::kIr, restart);
  return j.get(photo ? Frame::kPhoto : Frame::kMarker, restart);
}

void run_path(benchmark::State& state, Detector detector, Mode mode, bool photo, int restart) {
  Path p(detector, mode, photo);
  const std::vector<std::uint8_t>& bytes = bytes_for(detector, mode, photo, restart);
  v4l2::EncodedFrame frame;
  std::uint64_t i = 0, found = 0;
  if (mode == Mode::kTracked) {  // the first frame finds the target; the timed ones track it
    (void)frame.reset(V4L2_PIX_FMT_MJPEG, 640, 480, 0, bytes.data(), bytes.size());
    found += p.processor.process(frame, stamp_for(mode, p, i), i) ? 1u : 0u;
    ++i;
  }
  for (auto _ : state) {
    (void)frame.reset(V4L2_PIX_FMT_MJPEG, 640, 480, 0, bytes.data(), bytes.size());
    found += p.processor.process(frame, stamp_for(mode, p, i), i) ? 1u : 0u;
    ++i;
  }
  state.counters["found_fraction"] = static_cast<double>(found) / static_cast<double>(i);
  state.counters["decoded_px"] = static_cast<double>(p.processor.stats().decoded_px) / static_cast<double>(i);
  state.counters["tracked_fraction"] =
      static_cast<double>(p.processor.stats().tracked) / static_cast<double>(i);
}

// Before decoding on demand: every frame decoded whole by imdecode, then processed.
void run_whole_decode_path(benchmark::State& state, Detector detector, Mode mode, bool photo, int restart) {
  Path p(detector, mode, photo);
  const std::vector<std::uint8_t>& bytes = bytes_for(detector, mode, photo, restart);
  cv::Mat gray(480, 640, CV_8UC1);
  std::uint64_t i = 0, found = 0;
  auto one = [&] {
    const cv::Mat encoded(1, static_cast<int>(bytes.size()), CV_8UC1,
                          const_cast<std::uint8_t*>(bytes.data()));
    cv::imdecode(encoded, cv::IMREAD_GRAYSCALE, &gray);
    found += p.processor.process(gray, stamp_for(mode, p, i), i) ? 1u : 0u;
    ++i;
  };
  if (mode == Mode::kTracked) one();
  for (auto _ : state) one();
  state.counters["found_fraction"] = static_cast<double>(found) / static_cast<double>(i);
  state.counters["decoded_px"] = 640.0 * 480.0;
}

#define FOLLOWD_PATH(name, detector, mode, photo, restart)                                            \
  void BM_Path##name(benchmark::State& s) {                                                           \
    run_path(s, detector, mode, photo, restart);                                                      \
  }                                                                                                   \
  void BM_PathWholeDecode##name(benchmark::State& s) {                                                \
    run_whole_decode_path(s, detector, mode, photo, restart);                                         \
  }                                                                                                   \
  BENCHMARK(BM_Path##name)->Unit(benchmark::kMicrosecond);                                            \
  BENCHMARK(BM_PathWholeDecode##name)->Unit(benchmark::kMicrosecond);                                 \
  BENCHMARK(BM_Path##name)->Name("Callgrind_Path" #name "/20")->Iterations(20);                       \
  BENCHMARK(BM_Path##name)->Name("Callgrind_Path" #name "/120")->Iterations(120);                     \
  BENCHMARK(BM_PathWholeDecode##name)->Name("Callgrind_PathWholeDecode" #name "/20")->Iterations(20); \
  BENCHMARK(BM_PathWholeDecode##name)->Name("Callgrind_PathWholeDecode" #name "/120")->Iterations(120)

FOLLOWD_PATH(IrSearch, Detector::kIr, Mode::kSearch, false, kNoRestart);
FOLLOWD_PATH(IrTracked, Detector::kIr, Mode::kTracked, false, kNoRestart);
FOLLOWD_PATH(IrIdle, Detector::kIr, Mode::kIdle, false, kNoRestart);
FOLLOWD_PATH(ArucoSearch, Detector::kAruco, Mode::kSearch, false, kNoRestart);
FOLLOWD_PATH(ArucoTracked, Detector::kAruco, Mode::kTracked, false, kNoRestart);
FOLLOWD_PATH(ArucoPhotoSearch, Detector::kAruco, Mode::kSearch, true, kNoRestart);
FOLLOWD_PATH(ArucoPhotoTracked, Detector::kAruco, Mode::kTracked, true, kNoRestart);
FOLLOWD_PATH(IrTrackedRestart4, Detector::kIr, Mode::kTracked, false, kRestart4);
FOLLOWD_PATH(IrTrackedRestartRow, Detector::kIr, Mode::kTracked, false, kRestartRow);
FOLLOWD_PATH(IrSearchRestart4, Detector::kIr, Mode::kSearch, false, kRestart4);
FOLLOWD_PATH(ArucoTrackedRestart4, Detector::kAruco, Mode::kTracked, false, kRestart4);
FOLLOWD_PATH(ArucoTrackedRestartRow, Detector::kAruco, Mode::kTracked, false, kRestartRow);
FOLLOWD_PATH(ArucoPhotoTrackedRestart4, Detector::kAruco, Mode::kTracked, true, kRestart4);

}  // namespace
}  // namespace followd
