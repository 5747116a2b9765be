// SPDX-License-Identifier: Apache-2.0
// V4L2 capture.
#include "drivers/v4l2/capture.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>
#include <opencv2/imgcodecs.hpp>

namespace followd::v4l2 {

std::uint32_t fourcc_for(const std::string& pixel_format) {
  if (pixel_format == "mjpeg") return V4L2_PIX_FMT_MJPEG;
  if (pixel_format == "yuyv") return V4L2_PIX_FMT_YUYV;
  return V4L2_PIX_FMT_GREY;
}

V4l2Capture::V4l2Capture(hal::VideoDevice& video, std::string path, const CameraConfig& config)
    : video_(video), path_(std::move(path)), config_(config) {}

V4l2Capture::~V4l2Capture() {
  close();
}

Error V4l2Capture::fail(const char* what) {
  const int e = errno;
  const Errc code = (e == ENODEV || e == ENOENT || e == EIO || e == ENXIO) ? Errc::kNoDevice : Errc::kIo;
  close();
  return make_error(code, path_ + ": " + what + ": " + std::strerror(e));
}

Status V4l2Capture::open() {
  close();
  fd_ = video_.open(path_.c_str(), O_RDWR | O_NONBLOCK);
  if (fd_ < 0) return fail("cannot open");
  v4l2_capability cap{};
  if (video_.ioctl(fd_, VIDIOC_QUERYCAP, &cap) < 0) return fail("VIDIOC_QUERYCAP (not a V4L2 device?)");
  const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING)) {
    close();
    return make_error(Errc::kUnsupported, path_ + ": not a streaming video capture device");
  }
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = static_cast<std::uint32_t>(config_.width_px);
  fmt.fmt.pix.height = static_cast<std::uint32_t>(config_.height_px);
  fmt.fmt.pix.pixelformat = fourcc_for(config_.pixel_format);
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (video_.ioctl(fd_, VIDIOC_S_FMT, &fmt) < 0) return fail("VIDIOC_S_FMT");
  // The driver adjusts what it cannot do: use what it set.
  const std::uint32_t got = fmt.fmt.pix.pixelformat;
  if (got != V4L2_PIX_FMT_MJPEG && got != V4L2_PIX_FMT_YUYV && got != V4L2_PIX_FMT_GREY) {
    close();
    return make_error(Errc::kUnsupported, path_ + ": the driver offers neither MJPEG, YUYV nor GREY");
  }
  stats_.width = static_cast<int>(fmt.fmt.pix.width);
  stats_.height = static_cast<int>(fmt.fmt.pix.height);
  stats_.fourcc = got;
  bytesperline_ = fmt.fmt.pix.bytesperline;
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  parm.parm.capture.timeperframe = {1, static_cast<std::uint32_t>(config_.fps_hz)};
  (void)video_.ioctl(fd_, VIDIOC_S_PARM, &parm);  // optional: not every driver sets the rate
  for (const auto& [id, value] :
       {std::pair{V4L2_CID_EXPOSURE_ABSOLUTE, config_.exposure}, std::pair{V4L2_CID_GAIN, config_.gain}}) {
    if (value < 0) continue;
    v4l2_control ctrl{static_cast<std::uint32_t>(id), static_cast<std::int32_t>(value)};
    if (video_.ioctl(fd_, VIDIOC_S_CTRL, &ctrl) < 0) return fail("VIDIOC_S_CTRL (exposure or gain)");
  }
  v4l2_requestbuffers req{};
  req.count = static_cast<std::uint32_t>(config_.buffers);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (video_.ioctl(fd_, VIDIOC_REQBUFS, &req) < 0) return fail("VIDIOC_REQBUFS (no mmap streaming?)");
  if (req.count < 1) {
    close();
    return make_error(Errc::kUnsupported, path_ + ": the driver gave no buffers");
  }
  buffers_.resize(req.count);
  stats_.buffers = static_cast<int>(req.count);
  for (std::uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = i;
    if (video_.ioctl(fd_, VIDIOC_QUERYBUF, &buf) < 0) return fail("VIDIOC_QUERYBUF");
    void* p =
        video_.mmap(buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, static_cast<off_t>(buf.m.offset));
    if (p == MAP_FAILED) return fail("mmap");
    buffers_[i] = {p, buf.length};
    if (video_.ioctl(fd_, VIDIOC_QBUF, &buf) < 0) return fail("VIDIOC_QBUF");
  }
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (video_.ioctl(fd_, VIDIOC_STREAMON, &type) < 0) return fail("VIDIOC_STREAMON");
  frame_.gray.create(stats_.height, stats_.width, CV_8UC1);
  return {};
}

void V4l2Capture::close() {
  if (fd_ < 0) return;
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  (void)video_.ioctl(fd_, VIDIOC_STREAMOFF, &type);
  for (Buffer& b : buffers_) {
    if (b.start) (void)video_.munmap(b.start, b.length);
  }
  buffers_.clear();
  v4l2_requestbuffers req{};
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  (void)video_.ioctl(fd_, VIDIOC_REQBUFS, &req);  // count 0 frees them
  (void)video_.close(fd_);
  fd_ = -1;
}

bool V4l2Capture::decode(const std::uint8_t* data, std::size_t size) {
  const int w = stats_.width, h = stats_.height;
  switch (stats_.fourcc) {
    case V4L2_PIX_FMT_GREY: {
      const std::size_t stride = bytesperline_ ? bytesperline_ : static_cast<std::size_t>(w);
      if (size < stride * static_cast<std::size_t>(h - 1) + static_cast<std::size_t>(w)) return false;
      for (int y = 0; y < h; ++y)
        std::memcpy(frame_.gray.ptr(y), data + stride * static_cast<std::size_t>(y),
                    static_cast<std::size_t>(w));
      return true;
    }
    case V4L2_PIX_FMT_YUYV: {
      const std::size_t stride = bytesperline_ ? bytesperline_ : 2 * static_cast<std::size_t>(w);
      if (size < stride * static_cast<std::size_t>(h)) return false;
      for (int y = 0; y < h; ++y) {  // the Y plane: every other byte
        const std::uint8_t* src = data + stride * static_cast<std::size_t>(y);
        std::uint8_t* dst = frame_.gray.ptr(y);
        for (int x = 0; x < w; ++x) dst[x] = src[2 * x];
      }
      return true;
    }
    default: {
      // A UVC frame cut short has no end-of-image marker; libjpeg would still "decode" it into garbage.
      while (size > 2 && data[size - 1] == 0) --size;
      if (size < 4 || data[0] != 0xFF || data[1] != 0xD8 || data[size - 2] != 0xFF ||
          data[size - 1] != 0xD9) {
        return false;
      }
      // MJPEG straight to grey; the decoder reuses the frame's buffer when the size matches.
      const cv::Mat encoded(1, static_cast<int>(size), CV_8UC1, const_cast<std::uint8_t*>(data));
      cv::imdecode(encoded, cv::IMREAD_GRAYSCALE, &frame_.gray);
      return !frame_.gray.empty() && frame_.gray.cols == w && frame_.gray.rows == h;
    }
  }
}

Result<Frame*> V4l2Capture::next(int timeout_ms) {
  if (fd_ < 0) return make_error(Errc::kNoDevice, path_ + ": not open");
  pollfd pfd{fd_, POLLIN, 0};
  const int r = video_.poll(&pfd, 1, timeout_ms);
  if (r < 0) {
    if (errno == EINTR) return make_error(Errc::kTimeout, path_ + ": interrupted");
    return fail("poll");
  }
  if (r == 0) {
    ++stats_.timeouts;
    return make_error(Errc::kTimeout, path_ + ": no frame within " + std::to_string(timeout_ms) + " ms");
  }
  if (pfd.revents & (POLLERR | POLLHUP | POLLNVAL)) {
    errno = ENODEV;
    return fail("the device went away");
  }
  // Take every filled buffer; keep the newest, give the others back at once.
  v4l2_buffer newest{};
  bool have = false;
  for (;;) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    if (video_.ioctl(fd_, VIDIOC_DQBUF, &buf) < 0) {
      if (errno == EAGAIN) break;
      return fail("VIDIOC_DQBUF");
    }
    if (buf.index >= buffers_.size()) {
      errno = EPROTO;
      return fail("VIDIOC_DQBUF returned a buffer index out of range");
    }
    if (have) {
      ++stats_.skipped;
      if (video_.ioctl(fd_, VIDIOC_QBUF, &newest) < 0) return fail("VIDIOC_QBUF");
    }
    newest = buf;
    have = true;
  }
  if (!have) return make_error(Errc::kTimeout, path_ + ": readable but no buffer");
  const bool error_flag = (newest.flags & V4L2_BUF_FLAG_ERROR) != 0;
  const std::size_t used = std::min<std::size_t>(newest.bytesused, buffers_[newest.index].length);
  const bool ok = !error_flag && decode(static_cast<const std::uint8_t*>(buffers_[newest.index].start), used);
  frame_.stamp_ns = static_cast<TimeNs>(newest.timestamp.tv_sec) * kNsPerSecond +
                    static_cast<TimeNs>(newest.timestamp.tv_usec) * 1000;
  frame_.sequence = newest.sequence;
  if (video_.ioctl(fd_, VIDIOC_QBUF, &newest) < 0) return fail("VIDIOC_QBUF");
  if (!ok) {
    ++stats_.corrupt;
    return make_error(Errc::kProtocol,
                      path_ + ": a corrupt frame (" + std::to_string(used) + " bytes) was dropped");
  }
  ++stats_.frames;
  return &frame_;
}

}  // namespace followd::v4l2
