// SPDX-License-Identifier: Apache-2.0
// V4L2 capture.
#include "drivers/v4l2/capture.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

#include "hal/open_error.hpp"

namespace followd::v4l2 {

bool is_readable_fourcc(std::uint32_t fourcc) {
  return fourcc == V4L2_PIX_FMT_MJPEG || fourcc == V4L2_PIX_FMT_YUYV || fourcc == V4L2_PIX_FMT_GREY;
}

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
  if (fd_ < 0) {
    const int e = errno;
    fd_ = -1;
    return hal::open_error(hal::DeviceKind::kVideo, path_, e);
  }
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
  if (!is_readable_fourcc(got)) {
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
  have_sequence_ = false;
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
  return {};
}

void V4l2Capture::close() {
  holding_ = false;
  pending_ = false;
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

bool V4l2Capture::requeue_held() {
  if (!holding_) return true;
  holding_ = false;
  v4l2_buffer buf{};
  buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buf.memory = V4L2_MEMORY_MMAP;
  buf.index = held_index_;
  return video_.ioctl(fd_, VIDIOC_QBUF, &buf) == 0;
}

Result<Frame*> V4l2Capture::next(int timeout_ms) {
  if (fd_ < 0) return make_error(Errc::kNoDevice, path_ + ": not open");
  // The last frame's buffer goes back to the driver first.
  if (!requeue_held()) return fail("VIDIOC_QBUF");
  // A frame kept from the call before (one period behind) is handed out unless newer ones came meanwhile:
  // poll only looks whether they did.
  pollfd pfd{fd_, POLLIN, 0};
  const int r = video_.poll(&pfd, 1, pending_ ? 0 : timeout_ms);
  if (r < 0) {
    if (errno == EINTR) return make_error(Errc::kTimeout, path_ + ": interrupted");
    return fail("poll");
  }
  if (r == 0 && pending_) {
    pending_ = false;
    return deliver(pending_buf_);
  }
  if (r == 0) {
    ++stats_.timeouts;
    return make_error(Errc::kTimeout, path_ + ": no frame within " + std::to_string(timeout_ms) + " ms");
  }
  if (pfd.revents & (POLLERR | POLLHUP | POLLNVAL)) {
    errno = ENODEV;
    return fail("the device went away");
  }
  // Take every filled buffer (at most as many as the driver holds: one more could only be a frame filled into
  // a buffer given back during this loop, and a driver that fills them as fast as they come back would keep
  // the loop from ever ending). One frame behind, the older is handed out and the newer kept for the next
  // call, which catches up (a frame takes a small part of a period to process; a stall of a period, a
  // scheduling hiccup, loses nothing, and a coded beacon's pulse is not missed). More behind, the newest is
  // handed out and the others are given back at once: the detector does not work through stale frames.
  v4l2_buffer older{}, newest{};
  std::size_t waiting = 0;  // frames taken: newest, and older when two or more
  if (pending_) {
    newest = pending_buf_;
    pending_ = false;
    waiting = 1;
  }
  for (std::size_t taken = 0; taken < buffers_.size(); ++taken) {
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
    if (waiting >= 2 && video_.ioctl(fd_, VIDIOC_QBUF, &older) < 0) return fail("VIDIOC_QBUF");
    older = newest;
    newest = buf;
    ++waiting;
  }
  if (waiting == 0) return make_error(Errc::kTimeout, path_ + ": readable but no buffer");
  if (waiting == 2) {
    // One frame behind: the older now, the newer next.
    pending_buf_ = newest;
    pending_ = true;
    return deliver(older);
  }
  if (waiting > 2 && video_.ioctl(fd_, VIDIOC_QBUF, &older) < 0) return fail("VIDIOC_QBUF");
  return deliver(newest);
}

Result<Frame*> V4l2Capture::deliver(v4l2_buffer& buf) {
  // The frames between this one and the one before never reached the caller: skipped here, or dropped by the
  // driver (no buffer free when they came).
  if (have_sequence_ && buf.sequence > last_sequence_ + 1)
    stats_.skipped += buf.sequence - last_sequence_ - 1;
  if (!have_sequence_ || buf.sequence > last_sequence_) last_sequence_ = buf.sequence;
  have_sequence_ = true;
  const bool error_flag = (buf.flags & V4L2_BUF_FLAG_ERROR) != 0;
  const std::size_t used = std::min<std::size_t>(buf.bytesused, buffers_[buf.index].length);
  // The container is checked now (a frame cut short is refused at once); the pixels are decoded when asked.
  const bool ok =
      !error_flag && frame_.pixels.reset(stats_.fourcc, stats_.width, stats_.height, bytesperline_,
                                         static_cast<const std::uint8_t*>(buffers_[buf.index].start), used);
  frame_.stamp_ns = static_cast<TimeNs>(buf.timestamp.tv_sec) * kNsPerSecond +
                    static_cast<TimeNs>(buf.timestamp.tv_usec) * 1000;
  frame_.sequence = buf.sequence;
  if (!ok) {
    if (video_.ioctl(fd_, VIDIOC_QBUF, &buf) < 0) return fail("VIDIOC_QBUF");
    ++stats_.corrupt;
    return make_error(Errc::kProtocol,
                      path_ + ": a corrupt frame (" + std::to_string(used) + " bytes) was dropped");
  }
  holding_ = true;
  held_index_ = buf.index;
  ++stats_.frames;
  return &frame_;
}

}  // namespace followd::v4l2
