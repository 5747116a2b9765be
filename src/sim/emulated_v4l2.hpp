// SPDX-License-Identifier: Apache-2.0
// An emulated V4L2 capture device behind the video seam: it answers the ioctl protocol the way a UVC camera
// does (capability flags, S_FMT adjusting the request, REQBUFS granting fewer buffers, QBUF/DQBUF ownership,
// EAGAIN, buffer flags and monotonic timestamps, the format, frame size and frame interval enumerations) and
// fills its buffers at the frame rate from a frame source (the renderer), encoded as the negotiated format.
// Unplugging (ENODEV mid-stream) and corrupt MJPEG are injected. Thread-safe.
#pragma once

#include <functional>
#include <map>
#include <mutex>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/time.hpp"
#include "hal/video_device.hpp"

namespace followd::sim {

struct EmulatedCameraOptions {
  int width = 640, height = 480;
  double fps = 30;
  std::vector<std::uint32_t> formats;  // empty: MJPEG, YUYV, GREY
  std::vector<double> frame_rates;     // the rates it enumerates; empty: 120, 60, 30 and 15 Hz
  std::uint32_t max_buffers = 4;
  int jpeg_restart_mcus = 0;  // the MJPEG frames' restart interval in MCUs; 0 = no restart markers
};

class EmulatedV4l2 final : public hal::VideoDevice {
 public:
  using Source = std::function<void(TimeNs stamp_ns, cv::Mat& gray)>;
  void add_device(const std::string& path, EmulatedCameraOptions options, Source source);
  void unplug(const std::string& path);
  void replug(const std::string& path);
  /// While stalled the device streams nothing (its node stays, no error).
  void stall(const std::string& path, bool stalled);
  /// The next `frames` MJPEG frames are truncated garbage.
  void corrupt(const std::string& path, int frames);
  std::uint64_t frames_produced(const std::string& path) const;
  std::uint64_t frames_dropped(const std::string& path) const;  // nobody had queued a buffer

  int open(const char* path, int flags) override;
  int close(int fd) override;
  int ioctl(int fd, unsigned long request, void* arg) override;
  void* mmap(std::size_t length, int prot, int flags, int fd, off_t offset) override;
  int munmap(void* addr, std::size_t length) override;
  int poll(pollfd* fds, nfds_t n, int timeout_ms) override;

 private:
  enum class BufState { kUser, kQueued, kDone };
  struct Device {
    EmulatedCameraOptions options;
    Source source;
    bool present = true;
    bool stalled = false;
    int fd = -1;
    std::uint32_t fourcc = 0;
    int width = 0, height = 0;
    std::uint32_t sizeimage = 0, bytesperline = 0;
    std::vector<std::vector<std::uint8_t>> buffers;
    std::vector<BufState> state;
    std::vector<std::uint32_t> used;
    std::vector<TimeNs> stamps;
    std::vector<std::uint32_t> sequences;
    std::vector<std::uint32_t> done;  // indices in fill order
    bool streaming = false;
    bool warmed = false;  // the source rendered and encoded once, before the first STREAMON
    TimeNs next_frame_ns = 0;
    std::uint32_t sequence = 0;
    int corrupt = 0;
    std::int32_t exposure = 100, gain = 0;
    std::uint64_t produced = 0, dropped = 0;
    cv::Mat render;
    std::vector<std::uint8_t> encoded;
  };
  Device* by_fd(int fd);
  static void set_format(Device& d);
  // Renders the source's frame for `stamp` into d.render (and, MJPEG, encodes it into d.encoded).
  void render(Device& d, TimeNs stamp);
  // The emulated sensor renders each frame in the reader's ioctl, not beside it as a camera does: its first
  // render and encode (cold: the scene's and the encoder's buffers, 25 ms for a rendered ArUco scene) would
  // take the reader's time for a frame period or more, and the reader would find two frames waiting and skip
  // one. They are warmed at STREAMON, before the frame clock starts, and outside the lock that every
  // camera's ioctl takes: warmed under it, one camera starting held up the other one streaming at 120 fps
  // for as long, and its driver dropped two frames.
  void warm(int fd);
  void produce(Device& d, TimeNs now);
  int handle(Device& d, unsigned long request, void* arg);

  mutable std::mutex mutex_;
  std::map<std::string, Device> devices_;
  std::map<int, std::string> fds_;
  int next_fd_ = 1000;
};

}  // namespace followd::sim
