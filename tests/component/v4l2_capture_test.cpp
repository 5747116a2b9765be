// SPDX-License-Identifier: Apache-2.0
// The real V4L2 capture against the emulated device: negotiation, buffers, formats, timestamps, the newest
// frame winning, unplugging and corrupt MJPEG; and the camera thread from rendered frames to the detection
// queue.
#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "drivers/v4l2/capture.hpp"
#include "loop_rig.hpp"
#include "perception/aruco_detector.hpp"
#include "runtime/camera_thread.hpp"
#include "runtime/control_loop.hpp"
#include "sim/emulated_v4l2.hpp"
#include "sim/ir_renderer.hpp"
#include "sim/marker_renderer.hpp"

namespace followd {
namespace {

constexpr std::array<std::uint8_t, 2> kStartOfScan = {0xFF, 0xDA};  // a JPEG's SOS marker

/// A test pattern that changes with time: each frame's first pixel holds its frame count.
void pattern(TimeNs stamp, cv::Mat& gray) {
  for (int y = 0; y < gray.rows; ++y) {
    for (int x = 0; x < gray.cols; ++x)
      gray.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>((x / 40 + y / 40) % 2 ? 200 : 40);
  }
  (void)stamp;
}

CameraConfig camera(const std::string& format, std::int64_t buffers = 2) {
  CameraConfig c;
  c.pixel_format = format;
  c.buffers = buffers;
  return c;
}

TEST(V4l2Capture, NegotiatesAndReReadsWhatTheDriverSet) {
  sim::EmulatedV4l2 video;
  sim::EmulatedCameraOptions o;
  o.formats = {V4L2_PIX_FMT_MJPEG};
  o.max_buffers = 3;
  video.add_device("/dev/video0", o, pattern);
  CameraConfig c = camera("yuyv", 8);
  c.width_px = 1280;
  c.height_px = 720;
  v4l2::V4l2Capture cap(video, "/dev/video0", c);
  ASSERT_TRUE(cap.open());
  EXPECT_EQ(cap.stats().fourcc, V4L2_PIX_FMT_MJPEG);
  EXPECT_EQ(cap.stats().width, 640);
  EXPECT_EQ(cap.stats().height, 480);
  EXPECT_EQ(cap.stats().buffers, 3) << "fewer buffers than asked";
}

TEST(V4l2Capture, EveryFormatDecodesToGreyWithMonotonicTimestamps) {
  for (const char* format : {"grey", "yuyv", "mjpeg"}) {
    sim::EmulatedV4l2 video;
    video.add_device("/dev/video0", {}, pattern);
    v4l2::V4l2Capture cap(video, "/dev/video0", camera(format));
    ASSERT_TRUE(cap.open()) << format;
    TimeNs last = 0;
    std::uint32_t last_seq = 0;
    for (int i = 0; i < 5; ++i) {
      auto f = cap.next(1000);
      ASSERT_TRUE(f) << format << ": " << f.error().message;
      ASSERT_TRUE((*f)->gray()) << format << ": the frame does not decode";
      const cv::Mat& g = *(*f)->gray();
      ASSERT_EQ(g.type(), CV_8UC1);
      EXPECT_NEAR(g.at<std::uint8_t>(10, 10), 40, 6) << format;
      EXPECT_NEAR(g.at<std::uint8_t>(10, 50), 200, 6) << format;
      EXPECT_GT((*f)->stamp_ns, last);
      EXPECT_GT((*f)->sequence, last_seq);
      EXPECT_LE((*f)->stamp_ns, monotonic_now_ns());
      last = (*f)->stamp_ns;
      last_seq = (*f)->sequence;
    }
  }
}

// A device that sends restart markers: a window of its frames is decoded from the intervals that cover it,
// to the pixels of the whole frame.
TEST(V4l2Capture, AWindowOfAFrameWithRestartMarkersIsCutFromItsIntervals) {
  sim::EmulatedV4l2 video;
  sim::EmulatedCameraOptions o;
  o.jpeg_restart_mcus = 4;
  video.add_device("/dev/video0", o, pattern);
  v4l2::V4l2Capture cap(video, "/dev/video0", camera("mjpeg"));
  ASSERT_TRUE(cap.open());
  for (int i = 0; i < 3; ++i) {
    auto f = cap.next(1000);
    ASSERT_TRUE(f) << f.error().message;
    cv::Rect got;
    const cv::Mat* win = (*f)->pixels.window({300, 200, 50, 30}, got);
    ASSERT_NE(win, nullptr);
    EXPECT_EQ((*f)->pixels.cut_decodes(), 1u);
    const cv::Mat part = (*win)(got).clone();
    ASSERT_TRUE((*f)->gray());
    EXPECT_EQ(cv::norm(part, (*(*f)->gray())(got), cv::NORM_INF), 0);
  }
}

// One frame behind (a stall of a little over a period: a scheduling hiccup, a slow frame): the older is
// handed out, then the newer at once, and nothing is skipped.
TEST(V4l2Capture, OneFrameBehindIsCaughtUpNotSkipped) {
  sim::EmulatedV4l2 video;
  video.add_device("/dev/video0", {}, pattern);
  CameraConfig c = camera("grey", 4);
  c.fps_hz = 15;
  v4l2::V4l2Capture cap(video, "/dev/video0", c);
  ASSERT_TRUE(cap.open());
  const TimeNs period = kNsPerSecond / 15;
  bool tried = false;
  // (A sleep that overshoots past the third frame is more than one behind: tried again.)
  for (int attempt = 0; attempt < 5 && !tried; ++attempt) {
    auto f = cap.next(1000);
    ASSERT_TRUE(f);
    const std::uint32_t first = (*f)->sequence;
    const TimeNs first_ns = (*f)->stamp_ns;
    const std::uint64_t skipped = cap.stats().skipped;
    std::this_thread::sleep_for(std::chrono::nanoseconds(period * 5 / 2));
    f = cap.next(1000);
    ASSERT_TRUE(f);
    const std::uint32_t second = (*f)->sequence;
    if (monotonic_now_ns() - first_ns >= 3 * period) continue;
    tried = true;
    EXPECT_EQ(second, first + 1) << "the older of the two waiting";
    f = cap.next(0);
    ASSERT_TRUE(f) << "the newer one, kept: no wait";
    EXPECT_EQ((*f)->sequence, first + 2);
    EXPECT_EQ(cap.stats().skipped, skipped);
  }
  EXPECT_TRUE(tried) << "the sleeps overshot three periods five times";
}

TEST(V4l2Capture, TheNewestFrameWinsAndSkippedFramesAreCounted) {
  sim::EmulatedV4l2 video;
  video.add_device("/dev/video0", {}, pattern);
  v4l2::V4l2Capture cap(video, "/dev/video0", camera("grey", 4));
  ASSERT_TRUE(cap.open());
  ASSERT_TRUE(cap.next(1000));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // a slow detector: frames pile up
  // Every buffer filled meanwhile: the newest of them is handed out, the older ones are given back at once...
  auto f = cap.next(1000);
  ASSERT_TRUE(f);
  EXPECT_GE(cap.stats().skipped, 2u);
  // ...so the next frame is fresh again instead of three frames behind.
  f = cap.next(1000);
  ASSERT_TRUE(f);
  EXPECT_LT(monotonic_now_ns() - (*f)->stamp_ns, 70 * kNsPerMs);
}

// A device that fills each buffer as soon as it is given back (here: a renderer slower than the frame
// period, which fills every buffer it is handed) must not keep next() taking frames for ever.
TEST(V4l2Capture, ADriverThatRefillsEveryBufferAtOnceStillYieldsAFrame) {
  sim::EmulatedV4l2 video;
  int renders = 0;  // the capture and the emulated device run on this thread
  video.add_device("/dev/video0", {}, [&renders](TimeNs stamp, cv::Mat& gray) {
    // 60 ms a frame at 30 Hz, for the first 40 frames; then fast, so that a capture that loops still returns.
    if (++renders <= 40) std::this_thread::sleep_for(std::chrono::milliseconds(60));
    pattern(stamp, gray);
  });
  v4l2::V4l2Capture cap(video, "/dev/video0", camera("grey", 3));
  ASSERT_TRUE(cap.open());
  for (int i = 0; i < 3; ++i) {
    const int before = renders;
    ASSERT_TRUE(cap.next(1000));
    // Each buffer filled at most twice: once before the poll returns, once while it is taken.
    EXPECT_LE(renders - before, 6) << "frame " << i
                                   << ": the capture kept taking buffers the device refilled";
  }
}

TEST(V4l2Capture, UnplugMidStreamIsNoDeviceAndReopenWorks) {
  sim::EmulatedV4l2 video;
  video.add_device("/dev/video0", {}, pattern);
  v4l2::V4l2Capture cap(video, "/dev/video0", camera("mjpeg"));
  ASSERT_TRUE(cap.open());
  ASSERT_TRUE(cap.next(1000));
  video.unplug("/dev/video0");
  auto f = cap.next(1000);
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().code, Errc::kNoDevice);
  EXPECT_FALSE(cap.is_open());
  EXPECT_FALSE(cap.open());
  video.replug("/dev/video0");
  ASSERT_TRUE(cap.open());
  EXPECT_TRUE(cap.next(1000));
}

TEST(V4l2Capture, CorruptMjpegIsDroppedAndCounted) {
  sim::EmulatedV4l2 video;
  sim::EmulatedCameraOptions slow;
  slow.fps = 5;
  video.add_device("/dev/video0", slow, pattern);
  v4l2::V4l2Capture cap(video, "/dev/video0", camera("mjpeg"));
  ASSERT_TRUE(cap.open());
  video.corrupt("/dev/video0", 2);
  int corrupt = 0, good = 0;
  for (int i = 0; i < 6; ++i) {
    auto f = cap.next(1000);
    if (!f) {
      EXPECT_EQ(f.error().code, Errc::kProtocol) << f.error().message;
      ++corrupt;
    } else {
      ASSERT_TRUE((*f)->gray()) << "a good frame decodes";
      EXPECT_NEAR((*f)->gray()->at<std::uint8_t>(10, 50), 200, 6) << "a good frame after the broken ones";
      ++good;
    }
  }
  // Each broken frame is either decoded and refused, or skipped as stale behind a newer one (a slow
  // consumer): never handed out.
  EXPECT_GE(corrupt, 1);
  EXPECT_LE(corrupt, 2);
  EXPECT_EQ(corrupt + good, 6);
  EXPECT_EQ(cap.stats().corrupt, static_cast<std::uint64_t>(corrupt));
}

TEST(EmulatedV4l2, FollowsTheIoctlProtocol) {
  sim::EmulatedV4l2 video;
  video.add_device("/dev/video0", {}, pattern);
  const int fd = video.open("/dev/video0", 0);
  ASSERT_GE(fd, 0);
  EXPECT_LT(video.open("/dev/video0", 0), 0) << "busy";
  v4l2_requestbuffers req{};
  req.count = 2;
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  ASSERT_EQ(video.ioctl(fd, VIDIOC_REQBUFS, &req), 0);
  v4l2_buffer buf{};
  buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buf.memory = V4L2_MEMORY_MMAP;
  buf.index = 0;
  ASSERT_EQ(video.ioctl(fd, VIDIOC_QBUF, &buf), 0);
  EXPECT_EQ(video.ioctl(fd, VIDIOC_QBUF, &buf), -1) << "a queued buffer belongs to the driver";
  EXPECT_EQ(errno, EINVAL);
  EXPECT_EQ(video.ioctl(fd, VIDIOC_DQBUF, &buf), -1) << "not streaming";
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  EXPECT_EQ(video.ioctl(fd, VIDIOC_S_FMT, &fmt), -1) << "buffers are allocated";
  EXPECT_EQ(errno, EBUSY);
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  ASSERT_EQ(video.ioctl(fd, VIDIOC_STREAMON, &type), 0);
  buf = {};
  buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buf.memory = V4L2_MEMORY_MMAP;
  int r = video.ioctl(fd, VIDIOC_DQBUF, &buf);
  if (r < 0) {
    EXPECT_EQ(errno, EAGAIN);
  }
  EXPECT_EQ(video.ioctl(fd, 0xdeadbeef, &buf), -1);
  EXPECT_EQ(errno, ENOTTY);
  EXPECT_EQ(video.close(fd), 0);
  EXPECT_LT(video.open("/dev/video9", 0), 0);
  EXPECT_EQ(errno, ENOENT);
}

// A camera's first frame, rendered cold when its stream starts (the scene's and the encoder's buffers), holds
// up no other camera: another camera's ioctl is answered meanwhile (it waited for the whole first render,
// and at 120 fps its driver dropped the frames that came due).
TEST(EmulatedV4l2, ACameraStartingHoldsUpNoOther) {
  sim::EmulatedV4l2 video;
  std::atomic<bool> warming = false, answered = false;
  int renders = 0;  // (the rear's reader thread only)
  video.add_device("/dev/video0", {}, pattern);
  video.add_device("/dev/video1", {}, [&](TimeNs stamp, cv::Mat& gray) {
    if (renders++ == 0) {  // the first render: slow until the other camera has been answered (2 s at most)
      warming = true;
      const TimeNs end = monotonic_now_ns() + 2 * kNsPerSecond;
      while (!answered && monotonic_now_ns() < end) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      warming = false;
    }
    pattern(stamp, gray);
  });
  const int front = video.open("/dev/video0", 0);
  ASSERT_GE(front, 0);
  std::thread rear([&] {
    v4l2::V4l2Capture cap(video, "/dev/video1", camera("grey"));
    EXPECT_TRUE(cap.open());
  });
  while (!warming) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  v4l2_capability cap{};
  EXPECT_EQ(video.ioctl(front, VIDIOC_QUERYCAP, &cap), 0);
  const bool during = warming;
  answered = true;
  rear.join();
  EXPECT_TRUE(during) << "the other camera's ioctl waited for the first render";
  EXPECT_EQ(video.close(front), 0);
}

TEST(CameraThread, RenderedFramesReachTheDetectionQueueAndAnUnplugIsSurvived) {
  Config config;
  sim::EmulatedV4l2 video;
  const perception::CameraModel model(perception::simulated_fisheye(), config.camera(CameraId::kFront));
  sim::IrRenderer renderer(model, {config.beacon.width_m, config.beacon.height_m});
  std::mutex render_mutex;
  video.add_device("/emulated/front", {}, [&](TimeNs, cv::Mat& gray) {
    std::lock_guard lock(render_mutex);
    sim::IrScene scene;
    scene.beacon_in_base = sim::beacon_facing(2.0, 0.3, 1.1, 0.0);
    renderer.render(scene, gray);
  });
  kobuki::KobukiDriver base(config.kobuki, "/nonexistent", hal::make_libserial_link());  // never started
  runtime::ControlLoop loop(config, base);
  config.camera(CameraId::kFront).stall_timeout_s = 0.3;
  runtime::CameraThread thread(CameraId::kFront, config, perception::simulated_fisheye(), video,
                               "/emulated/front", loop);
  thread.start();
  auto wait_for = [&](auto pred) {
    for (int i = 0; i < 300 && !pred(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return pred();
  };
  ASSERT_TRUE(wait_for([&] { return thread.stats().detections >= 5; }));
  TargetObservation obs;
  ASSERT_TRUE(loop.detections().pop(obs));
  EXPECT_EQ(obs.camera, CameraId::kFront);
  EXPECT_NEAR(obs.candidates[0].x_m, 2.0, 0.15);
  EXPECT_NEAR(obs.candidates[0].y_m, 0.3, 0.05);
  video.unplug("/emulated/front");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto before = thread.stats().frames;
  video.replug("/emulated/front");
  EXPECT_TRUE(wait_for([&] { return thread.stats().frames > before + 3; }));
  EXPECT_GE(thread.stats().reopens, 1u);
  thread.stop();
}

// While the front camera tracks the person, the rear one, which has not seen them, detects on one frame in
// cameras.rear.idle_detect_every; once it has seen them it looks at every frame again.
TEST(CameraThread, AnIdleCameraLooksAtOneFrameInN) {
  for (const std::int64_t every : {std::int64_t{3}, std::int64_t{1}}) {
    Config config;
    config.camera(CameraId::kRear).idle_detect_every = every;
    test::LoopRig rig(config);
    runtime::ControlLoop& loop = rig.loop;
    const TimeNs& now = rig.now;
    for (int i = 0; i < 10; ++i) {  // the front camera sees the person: the track is the front's
      rig.see_person();
      rig.tick();
    }
    ASSERT_TRUE(loop.records().load().estimate.valid());
    ASSERT_EQ(loop.records().load().estimate.last_camera, CameraId::kFront);
    runtime::FrameProcessor rear(CameraId::kRear, config, perception::simulated_fisheye(), loop);
    const perception::CameraModel model(perception::simulated_fisheye(), config.camera(CameraId::kRear));
    sim::IrRenderer renderer(model, {config.beacon.width_m, config.beacon.height_m});
    sim::IrScene scene;
    scene.beacon_in_base = sim::beacon_facing(-2.0, 0.5, 1.1, 0.0);  // coming round behind
    cv::Mat empty, frame;
    renderer.render(sim::IrScene{}, empty);  // nothing behind the robot yet
    renderer.render(scene, frame);
    std::uint64_t seq = 0;
    for (int i = 0; i < 6; ++i) EXPECT_FALSE(rear.process(empty, now - 100 * kNsPerMs, seq++));
    EXPECT_EQ(rear.stats().idle, every == 3 ? 4u : 0u) << "idle_detect_every " << every;
    EXPECT_EQ(rear.stats().frames, 6u);
    // The person comes round: seen within `every` frames, then on every frame.
    int until = 0;
    while (until < 10 && !rear.process(frame, now - 80 * kNsPerMs, seq++)) ++until;
    EXPECT_LT(until, every) << "idle_detect_every " << every;
    for (int i = 0; i < 4; ++i) EXPECT_TRUE(rear.process(frame, now - 60 * kNsPerMs, seq++));
  }
}

// Two people in view, each wearing a beacon: both go to the tracker as observations of one frame (it tells
// the person's from the other's), the tracking window follows the nearer while there is no track, and a
// triangle that borrows an LED from a beacon and an LED-like source beside it is no third beacon.
TEST(CameraThread, EveryBeaconOfAFrameIsPassedOnAndTheWindowTakesTheNearer) {
  Config config;
  test::LoopRig rig(config);
  runtime::FrameProcessor front(CameraId::kFront, config, perception::simulated_fisheye(), rig.loop);
  const perception::CameraModel model(perception::simulated_fisheye(), config.camera(CameraId::kFront));
  sim::IrRenderer renderer(model, {config.beacon.width_m, config.beacon.height_m});
  sim::IrScene scene;
  scene.beacon_in_base = sim::beacon_facing(2.2, 0.9, 1.1, 0.0);  // the farther one, first
  scene.other_beacons.push_back({sim::beacon_facing(1.4, -0.1, 1.1, 0.0), 0u, 1.0});
  scene.point_sources.push_back({1.4, -0.4, 1.0});  // an LED-like source beside the nearer one
  cv::Mat frame;
  renderer.render(scene, frame);
  ASSERT_TRUE(front.process(frame, rig.now, 7));
  std::vector<TargetObservation> got;
  TargetObservation o;
  while (rig.loop.detections().pop(o)) got.push_back(o);
  ASSERT_EQ(got.size(), 2u);
  for (const TargetObservation& g : got) {
    EXPECT_EQ(g.frame_seq, 7u);
    EXPECT_EQ(g.stamp_ns, rig.now);
  }
  const auto near = std::find_if(got.begin(), got.end(), [](const TargetObservation& g) {
    return std::abs(g.candidates[0].x_m - 1.4f) < 0.2f && std::abs(g.candidates[0].y_m + 0.1f) < 0.15f;
  });
  EXPECT_NE(near, got.end()) << "the nearer beacon";
  // The next frames are searched in the window around the nearer beacon, and in the farther one's own
  // window: both are passed on, the window's first, and the LED-like source makes no third.
  for (std::uint64_t seq = 8; seq < 12; ++seq) {
    ASSERT_TRUE(front.process(frame, rig.now, seq));
    ASSERT_TRUE(rig.loop.detections().pop(o));
    EXPECT_NEAR(o.candidates[0].x_m, 1.4, 0.2);
    EXPECT_NEAR(o.candidates[0].y_m, -0.1, 0.15);
    ASSERT_TRUE(rig.loop.detections().pop(o)) << "the other beacon, from its own window";
    EXPECT_NEAR(o.candidates[0].x_m, 2.2, 0.3);
    EXPECT_NEAR(o.candidates[0].y_m, 0.9, 0.2);
    EXPECT_FALSE(rig.loop.detections().pop(o)) << "two beacons in view";
  }
  EXPECT_EQ(front.stats().tracked, 4u);
}

// The front camera's view of the person's beacon 1.5 m ahead, and with `wearers` three other wearers of the
// same beacon beside and beyond them.
cv::Mat person_and_wearers(const Config& config, bool wearers) {
  const perception::CameraModel model(perception::simulated_fisheye(), config.camera(CameraId::kFront));
  sim::IrRenderer renderer(model, {config.beacon.width_m, config.beacon.height_m});
  sim::IrScene scene;
  scene.beacon_in_base = sim::beacon_facing(1.5, 0.0, 1.1, 0.0);
  if (wearers) {
    scene.other_beacons.push_back({sim::beacon_facing(2.5, 1.3, 1.1, 0.0), 0u, 1.0});
    scene.other_beacons.push_back({sim::beacon_facing(3.0, -1.2, 1.1, 0.0), 0u, 1.0});
    scene.other_beacons.push_back({sim::beacon_facing(2.0, -2.0, 1.1, 0.0), 0u, 1.0});
  }
  cv::Mat frame;
  renderer.render(scene, frame);
  return frame;
}

// A wearer who comes into view while the person is tracked is found by the whole-frame search within 0.5 s
// at 30 frames a second (beacon.search_every), and is then seen in a window of their own on every frame
// that searches it: three others in view, each searched in turn, none dropped.
TEST(CameraThread, ANewWearerIsFoundWithinHalfASecondAndKeepsAWindow) {
  Config config;
  test::LoopRig rig(config);
  runtime::FrameProcessor front(CameraId::kFront, config, perception::simulated_fisheye(), rig.loop);
  cv::Mat frame = person_and_wearers(config, false);
  constexpr TimeNs kFrameNs = 33 * kNsPerMs;
  TimeNs t = rig.now;
  std::uint64_t seq = 1;
  auto count = [&] {
    std::size_t n = 0;
    TargetObservation o;
    while (rig.loop.detections().pop(o)) ++n;
    return n;
  };
  for (; seq <= 5; ++seq, t += kFrameNs) {
    ASSERT_TRUE(front.process(frame, t, seq));
    EXPECT_EQ(count(), 1u);
  }
  frame = person_and_wearers(config, true);
  const TimeNs entered = t;
  TimeNs found_at = -1;
  for (int k = 0; k < 40; ++k, ++seq, t += kFrameNs) {
    ASSERT_TRUE(front.process(frame, t, seq));
    const std::size_t n = count();
    if (n == 4 && found_at < 0) found_at = t;
    // Once found, each frame passes on the person's and one other's (its turn), or all four when searched
    // whole; none is ever lost for good.
    if (found_at >= 0) {
      EXPECT_GE(n, 2u) << "frame " << seq;
    }
  }
  ASSERT_GE(found_at, 0) << "the new wearers were never found";
  EXPECT_LE(found_at - entered, 500 * kNsPerMs);
  EXPECT_GE(front.stats().tracked, 30u) << "tracked frames, not whole searches";
}

// The person's marker at (2.0, 0.6) and another's (the next id) at (x, y).
sim::MarkerScene person_and_another(const Config& config, double x, double y) {
  sim::MarkerScene scene;
  scene.dictionary = perception::to_opencv(config.aruco.dictionary);
  scene.id = static_cast<int>(config.aruco.marker_id);
  scene.length_m = config.aruco.marker_length_m;
  scene.marker_in_base = sim::beacon_facing(2.0, 0.6, 1.1, 0.0);
  scene.others.emplace_back(static_cast<int>(config.aruco.marker_id + 1), sim::beacon_facing(x, y, 1.1, 0.0));
  return scene;
}

// The same through the control loop: wearers who come into view while the person is tracked have confirmed
// tracks of their own within 0.5 s (the whole-frame search finds them, their windows keep them), and the
// person is still the one followed.
TEST(CameraThread, ANewWearerIsTrackedWithinHalfASecond) {
  Config config;
  test::LoopRig rig(config);
  runtime::FrameProcessor front(CameraId::kFront, config, perception::simulated_fisheye(), rig.loop);
  cv::Mat frame = person_and_wearers(config, false);
  constexpr TimeNs kFrameNs = 33 * kNsPerMs;
  std::uint64_t seq = 1;
  TimeNs frame_ns = rig.now;
  // A frame every 33 ms, the loop ticking every 20 ms between them (and taking the frame's detections at its
  // next tick).
  auto one_frame = [&] {
    frame_ns += kFrameNs;
    while (rig.now + 20 * kNsPerMs <= frame_ns) rig.tick();
    ASSERT_TRUE(front.process(frame, frame_ns, seq++));
  };
  for (int k = 0; k < 30; ++k) one_frame();
  const tracking::TrackList before = rig.loop.records().load().tracks;
  ASSERT_EQ(before.count, 1u) << "the person alone";
  ASSERT_TRUE(before.tracks[0].followed);
  frame = person_and_wearers(config, true);
  const TimeNs entered = frame_ns;
  TimeNs tracked_at = -1;
  for (int k = 0; k < 40 && tracked_at < 0; ++k) {
    one_frame();
    rig.tick();
    const tracking::TrackList list = rig.loop.records().load().tracks;
    if (list.count == 4) tracked_at = rig.now;
  }
  ASSERT_GE(tracked_at, 0) << "the new wearers never had tracks of their own";
  EXPECT_LE(tracked_at - entered, 500 * kNsPerMs);
  const tracking::TrackList after = rig.loop.records().load().tracks;
  std::size_t followed = 0;
  for (std::size_t i = 0; i < after.count; ++i) {
    if (after.tracks[i].followed) {
      ++followed;
      EXPECT_EQ(after.tracks[i].id, before.tracks[0].id) << "the person is still the one followed";
    }
  }
  EXPECT_EQ(followed, 1u);
}

// aruco.coarse_search: the tracked frame searched whole looks at half resolution and reads the squares it
// finds at full resolution; the person's marker and the other's are passed on from it as from every frame.
TEST(CameraThread, ACoarseWholeSearchPassesOnThePersonsMarkerAndAnothers) {
  Config config;
  config.detector = Detector::kAruco;
  config.aruco.search_every = 4;
  config.aruco.coarse_search = true;
  test::LoopRig rig(config);
  runtime::FrameProcessor front(CameraId::kFront, config, perception::simulated_fisheye(), rig.loop);
  const perception::CameraModel model(perception::simulated_fisheye(), config.camera(CameraId::kFront));
  sim::MarkerScene scene = person_and_another(config, 2.5, -1.0);
  const int other_id = scene.others[0].first;
  cv::Mat frame;
  sim::render_marker(model, scene, frame);
  for (std::uint64_t seq = 1; seq < 10; ++seq) {
    ASSERT_TRUE(front.process(frame, rig.now, seq));
    std::vector<std::int32_t> ids;
    TargetObservation o;
    while (rig.loop.detections().pop(o)) ids.push_back(o.identity);
    std::sort(ids.begin(), ids.end());
    EXPECT_EQ(ids, (std::vector<std::int32_t>{static_cast<std::int32_t>(config.aruco.marker_id), other_id}))
        << "frame " << seq;
  }
  EXPECT_EQ(front.stats().tracked, 6u) << "one frame in four searched whole (the first: nothing tracked yet)";
}

// Two people in view wearing markers, the person's id and another: both go to the tracker with their ids
// (the other keeps a track of their own, and does not pull the person's when passing in front); the window
// follows the person's marker, the other's has a window of its own, a frame in aruco.search_every searches a
// part of the frame for others besides, and a window that holds only someone else's marker is no sighting of
// the person.
TEST(CameraThread, EveryMarkerGoesToTheTrackerWithItsIdAndTheWindowFollowsThePersons) {
  Config config;
  config.detector = Detector::kAruco;
  config.aruco.search_every = 4;
  test::LoopRig rig(config);
  runtime::FrameProcessor front(CameraId::kFront, config, perception::simulated_fisheye(), rig.loop);
  const perception::CameraModel model(perception::simulated_fisheye(), config.camera(CameraId::kFront));
  sim::MarkerScene scene = person_and_another(config, 1.5, -0.5);
  const int other_id = scene.others[0].first;
  cv::Mat frame;
  sim::render_marker(model, scene, frame);
  auto drain = [&] {
    std::vector<TargetObservation> got;
    TargetObservation o;
    while (rig.loop.detections().pop(o)) got.push_back(o);
    std::sort(got.begin(), got.end(), [](const auto& a, const auto& b) { return a.identity < b.identity; });
    return got;
  };
  ASSERT_TRUE(front.process(frame, rig.now, 1));
  std::vector<TargetObservation> got = drain();
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].identity, config.aruco.marker_id);
  EXPECT_NEAR(got[0].candidates[0].x_m, 2.0, 0.25);
  EXPECT_NEAR(got[0].candidates[0].y_m, 0.6, 0.2);
  EXPECT_EQ(got[1].identity, other_id);
  EXPECT_NEAR(got[1].candidates[0].x_m, 1.5, 0.25);
  EXPECT_NEAR(got[1].candidates[0].y_m, -0.5, 0.2);
  // Tracking: the window holds the person's marker; the other's is seen in its own window on every frame
  // (and on every fourth, searched whole).
  std::vector<std::size_t> counts;
  for (std::uint64_t seq = 2; seq < 10; ++seq) {
    ASSERT_TRUE(front.process(frame, rig.now, seq));
    got = drain();
    ASSERT_FALSE(got.empty());
    EXPECT_EQ(got[0].identity, config.aruco.marker_id);
    counts.push_back(got.size());
  }
  EXPECT_EQ(counts, (std::vector<std::size_t>{2, 2, 2, 2, 2, 2, 2, 2}));
  EXPECT_EQ(front.stats().tracked, 8u)
      << "every frame tracked (one in four searches a part of the frame too)";
  // The person's marker gone (hidden): the other's is still passed on, from the whole frame, and is no
  // sighting of the person (the window does not move to it).
  scene.marker_in_base = sim::beacon_facing(60.0, 0.0, 1.1, 0.0);  // a dot far away
  sim::render_marker(model, scene, frame);
  const std::uint64_t tracked = front.stats().tracked;
  for (std::uint64_t seq = 10; seq < 14; ++seq) {
    ASSERT_TRUE(front.process(frame, rig.now, seq));
    got = drain();
    ASSERT_EQ(got.size(), 1u);
    EXPECT_EQ(got[0].identity, other_id);
  }
  EXPECT_EQ(front.stats().tracked, tracked) << "someone else's marker is never the window's";
}

// ArUco: wearers of markers who come into view while the person is tracked are found within 0.5 s, near and
// far, left and right, by the parts of the search spread over the tracked frames (no frame is searched
// whole); a marker worn below aruco.min_height_m is nobody's.
TEST(CameraThread, ANewMarkerWearerIsFoundWithinHalfASecond) {
  Config config;
  config.detector = Detector::kAruco;
  test::LoopRig rig(config);
  runtime::FrameProcessor front(CameraId::kFront, config, perception::simulated_fisheye(), rig.loop);
  const perception::CameraModel model(perception::simulated_fisheye(), config.camera(CameraId::kFront));
  sim::MarkerScene scene = person_and_another(config, 1.5, -0.5);
  scene.others.clear();
  cv::Mat frame;
  sim::render_marker(model, scene, frame);
  constexpr TimeNs kFrameNs = 33 * kNsPerMs;
  TimeNs t = rig.now;
  std::uint64_t seq = 1;
  auto ids = [&] {
    std::vector<std::int64_t> got;
    TargetObservation o;
    while (rig.loop.detections().pop(o)) got.push_back(o.identity);
    return got;
  };
  for (; seq <= 10; ++seq, t += kFrameNs) {
    ASSERT_TRUE(front.process(frame, t, seq));
    EXPECT_EQ(ids(), std::vector<std::int64_t>{config.aruco.marker_id});
  }
  const int first = static_cast<int>(config.aruco.marker_id) + 1;
  const std::array<Eigen::Vector2d, 4> at = {Eigen::Vector2d(0.9, 0.5), Eigen::Vector2d(2.5, -1.2),
                                             Eigen::Vector2d(3.5, 1.0), Eigen::Vector2d(1.2, -1.0)};
  for (std::size_t i = 0; i < at.size(); ++i) {
    scene.others.emplace_back(first + static_cast<int>(i),
                              sim::beacon_facing(at[i].x(), at[i].y(), 1.1, 0.0));
  }
  scene.others.emplace_back(first + 4, sim::beacon_facing(1.4, 0.3, 0.3, 0.0));  // on a box, not worn
  sim::render_marker(model, scene, frame);
  const TimeNs entered = t;
  std::array<TimeNs, 4> found_at{-1, -1, -1, -1};
  const std::uint64_t tracked = front.stats().tracked;
  for (int k = 0; k < 30; ++k, ++seq, t += kFrameNs) {
    ASSERT_TRUE(front.process(frame, t, seq));
    for (const std::int64_t id : ids()) {
      EXPECT_NE(id, first + 4) << "a marker below the heights it is worn at";
      const std::int64_t i = id - first;
      if (i >= 0 && i < 4 && found_at[static_cast<std::size_t>(i)] < 0)
        found_at[static_cast<std::size_t>(i)] = t;
    }
  }
  for (std::size_t i = 0; i < at.size(); ++i) {
    ASSERT_GE(found_at[i], 0) << "the wearer at " << at[i].transpose() << " was never found";
    EXPECT_LE(found_at[i] - entered, 500 * kNsPerMs) << "the wearer at " << at[i].transpose();
  }
  EXPECT_EQ(front.stats().tracked - tracked, 30u) << "every frame tracked, none searched whole";
}

// More markers in view than a frame passes on (the person's and seven others'): the person's is always among
// those passed on, and the window follows it (a crowd of wearers would otherwise have every frame searched
// whole, and the person's sightings dropped).
TEST(CameraThread, ThePersonsMarkerIsPassedOnInACrowdOfMarkers) {
  Config config;
  config.detector = Detector::kAruco;
  test::LoopRig rig(config);
  runtime::FrameProcessor front(CameraId::kFront, config, perception::simulated_fisheye(), rig.loop);
  const perception::CameraModel model(perception::simulated_fisheye(), config.camera(CameraId::kFront));
  sim::MarkerScene scene;
  scene.dictionary = perception::to_opencv(config.aruco.dictionary);
  scene.id = static_cast<int>(config.aruco.marker_id);
  scene.length_m = config.aruco.marker_length_m;
  scene.marker_in_base = sim::beacon_facing(2.4, 0.0, 1.6, 0.0);  // the highest in the image
  for (int k = 0; k < 7; ++k) {
    const double y = 1.2 - 0.3 * k;
    scene.others.emplace_back(static_cast<int>(config.aruco.marker_id) + 1 + k,
                              sim::beacon_facing(2.0 + 0.4 * (k % 2), y, k % 2 == 0 ? 1.1 : 0.7, 0.0));
  }
  cv::Mat frame;
  sim::render_marker(model, scene, frame);
  for (std::uint64_t seq = 1; seq <= 10; ++seq) {
    ASSERT_TRUE(front.process(frame, rig.now, seq));
    bool person = false;
    std::size_t n = 0;
    TargetObservation o;
    while (rig.loop.detections().pop(o)) {
      ++n;
      person = person || o.identity == config.aruco.marker_id;
    }
    EXPECT_TRUE(person) << "frame " << seq << ": " << n << " markers passed on, none the person's";
  }
  EXPECT_GE(front.stats().tracked, 8u) << "the window follows the person's marker";
}

// The frame processor decodes what it looks at: an MJPEG frame of an idle camera not at all, a tracked one
// only around the target, the rows where a beacon can be seen when it searches; and a frame whose data is
// corrupt is counted, not used.
TEST(CameraThread, FramesAreDecodedOnlyWhereTheDetectorLooks) {
  Config config;
  config.camera(CameraId::kRear).idle_detect_every = 3;
  test::LoopRig rig(config);
  const TimeNs& now = rig.now;
  for (int i = 0; i < 10; ++i) {  // the front camera has the person
    rig.see_person();
    rig.tick();
  }
  const perception::CameraModel model(perception::simulated_fisheye(), config.camera(CameraId::kRear));
  sim::IrRenderer renderer(model, {config.beacon.width_m, config.beacon.height_m});
  sim::IrScene scene;
  scene.beacon_in_base = sim::beacon_facing(-2.0, 0.5, 1.1, 0.0);
  cv::Mat empty, frame;
  renderer.render(sim::IrScene{}, empty);
  renderer.render(scene, frame);
  std::vector<std::uint8_t> empty_jpeg, beacon_jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", empty, empty_jpeg, {cv::IMWRITE_JPEG_QUALITY, 90}));
  ASSERT_TRUE(cv::imencode(".jpg", frame, beacon_jpeg, {cv::IMWRITE_JPEG_QUALITY, 90}));
  const std::uint64_t whole = 640u * 480u;
  runtime::FrameProcessor rear(CameraId::kRear, config, perception::simulated_fisheye(), rig.loop);
  v4l2::EncodedFrame encoded;
  std::uint64_t seq = 0;
  // Idle: one frame in three is searched, the others not decoded at all. A search decodes the rows where a
  // worn beacon can be seen, which end short of the floor (perception::worn_rows): about half the frame.
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(encoded.reset(V4L2_PIX_FMT_MJPEG, 640, 480, 0, empty_jpeg.data(), empty_jpeg.size()));
    EXPECT_FALSE(rear.process(encoded, now - 100 * kNsPerMs, seq++));
  }
  EXPECT_EQ(rear.stats().idle, 2u);
  const cv::Rect rows = perception::worn_rows(model, config.beacon, 0);
  EXPECT_GE(rear.stats().decoded_px, 640u * static_cast<std::uint64_t>(rows.height));
  EXPECT_LT(rear.stats().decoded_px, 0.6 * static_cast<double>(whole));
  // The person comes round: found in a whole frame, then tracked in a window a few percent of the frame.
  int tries = 0;
  do {
    ASSERT_TRUE(encoded.reset(V4L2_PIX_FMT_MJPEG, 640, 480, 0, beacon_jpeg.data(), beacon_jpeg.size()));
  } while (!rear.process(encoded, now - 80 * kNsPerMs, seq++) && ++tries < 5);
  ASSERT_LT(tries, 3);
  const std::uint64_t before = rear.stats().decoded_px;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(encoded.reset(V4L2_PIX_FMT_MJPEG, 640, 480, 0, beacon_jpeg.data(), beacon_jpeg.size()));
    EXPECT_TRUE(rear.process(encoded, now - 60 * kNsPerMs, seq++));
  }
  EXPECT_EQ(rear.stats().tracked, 4u);
  const double per_tracked = static_cast<double>(rear.stats().decoded_px - before) / 4;
  EXPECT_LT(per_tracked, 0.1 * static_cast<double>(whole)) << "a tracked frame decodes its window only";
  EXPECT_GT(per_tracked, 0.0);
  // Corrupt data inside a frame: counted and dropped. (In the first rows' entropy data, which every decode
  // reads: a third of the way into the file may lie below the rows a tracked frame decodes.)
  std::vector<std::uint8_t> bad = beacon_jpeg;
  const auto sos = std::search(bad.begin(), bad.end(), kStartOfScan.begin(), kStartOfScan.end());
  ASSERT_NE(sos, bad.end());
  const auto at = static_cast<std::size_t>(sos - bad.begin()) + 64;
  for (std::size_t i = at; i < at + 300; ++i) bad[i] = 0xFF;
  ASSERT_TRUE(encoded.reset(V4L2_PIX_FMT_MJPEG, 640, 480, 0, bad.data(), bad.size()));
  const std::uint64_t detections = rear.stats().detections;
  (void)rear.process(encoded, now - 40 * kNsPerMs, seq++);
  EXPECT_EQ(rear.stats().corrupt, 1u);
  EXPECT_EQ(rear.stats().detections, detections) << "nothing detected in a corrupt frame";
}

}  // namespace
}  // namespace followd
