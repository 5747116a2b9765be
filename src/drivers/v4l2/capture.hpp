// SPDX-License-Identifier: Apache-2.0
// V4L2 mmap streaming capture: QUERYCAP checks, format negotiation that re-reads what the driver set (MJPEG,
// YUYV or GREY), a small buffer count so frames are fresh, controls from the config, buffer timestamps, and
// frames handed out as the camera sent them, decoded to 8-bit grey on demand (frame_decoder.hpp: all of it, a
// window, or nothing). The frame's buffer stays dequeued until the next call of next(). Two frames waiting
// (one period behind) are both handed out, the older first; more, and the newest wins. Every frame that never
// reached the caller counts as skipped, by the gaps in the driver's sequence numbers: those given back here,
// and those the driver dropped for want of a free buffer. Thread-bound (the camera's thread).
#pragma once

#include <linux/videodev2.h>

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/result.hpp"
#include "core/time.hpp"
#include "drivers/v4l2/frame_decoder.hpp"
#include "hal/video_device.hpp"

namespace followd::v4l2 {

struct Frame {
  TimeNs stamp_ns = 0;  // the buffer's monotonic timestamp
  std::uint32_t sequence = 0;
  EncodedFrame pixels;  // valid until the next call of next()
  /// The whole frame as grey (decoded now); nullptr when its data is corrupt.
  const cv::Mat* gray() { return pixels.all(); }
};

struct CaptureStats {
  std::uint64_t frames = 0, skipped = 0, corrupt = 0, timeouts = 0;
  int width = 0, height = 0, buffers = 0;
  std::uint32_t fourcc = 0;
};

class V4l2Capture {
 public:
  V4l2Capture(hal::VideoDevice& video, std::string path, const CameraConfig& config);
  ~V4l2Capture();
  V4l2Capture(const V4l2Capture&) = delete;
  V4l2Capture& operator=(const V4l2Capture&) = delete;

  /// Opens, negotiates, maps the buffers and starts streaming.
  [[nodiscard]] Status open();
  void close();
  bool is_open() const { return fd_ >= 0; }
  /// Waits up to `timeout_ms` for a frame. kTimeout: nothing came; kNoDevice: unplugged (close and reopen).
  [[nodiscard]] Result<Frame*> next(int timeout_ms);
  const CaptureStats& stats() const { return stats_; }

 private:
  Error fail(const char* what);
  [[nodiscard]] bool requeue_held();
  // Hands out the frame in `buf` (dequeued), or gives it back and says why it is refused.
  [[nodiscard]] Result<Frame*> deliver(v4l2_buffer& buf);
  hal::VideoDevice& video_;
  std::string path_;
  CameraConfig config_;
  int fd_ = -1;
  struct Buffer {
    void* start = nullptr;
    std::size_t length = 0;
  };
  std::vector<Buffer> buffers_;
  std::uint32_t bytesperline_ = 0;
  Frame frame_;
  bool holding_ = false;  // frame_'s buffer is dequeued
  std::uint32_t held_index_ = 0;
  bool have_sequence_ = false;  // last_sequence_ is a frame handed out since open()
  std::uint32_t last_sequence_ = 0;
  bool pending_ = false;  // pending_buf_ is dequeued, a frame newer than frame_, handed out next
  v4l2_buffer pending_buf_{};
  CaptureStats stats_;
};

std::uint32_t fourcc_for(const std::string& pixel_format);
/// The pixel formats the frame decoder reads: MJPEG, YUYV and GREY.
bool is_readable_fourcc(std::uint32_t fourcc);

}  // namespace followd::v4l2
