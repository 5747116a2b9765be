// SPDX-License-Identifier: Apache-2.0
// The emulated V4L2 device.
#include "sim/emulated_v4l2.hpp"

#include <linux/videodev2.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <thread>

namespace followd::sim {
namespace {
constexpr std::size_t kPage = 4096;
constexpr int kPollSliceMs = 2;
int fail(int e) {
  errno = e;
  return -1;
}
}  // namespace

void EmulatedV4l2::add_device(const std::string& path, EmulatedCameraOptions options, Source source) {
  std::lock_guard lock(mutex_);
  if (options.formats.empty()) options.formats = {V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_GREY};
  // MJPEG at 640x480 and 120 fps, as many UVC fisheye cameras offer it.
  if (options.frame_rates.empty()) options.frame_rates = {120, 60, 30, 15};
  Device& d = devices_[path];
  d.options = options;
  d.source = std::move(source);
}

void EmulatedV4l2::unplug(const std::string& path) {
  std::lock_guard lock(mutex_);
  if (auto it = devices_.find(path); it != devices_.end()) it->second.present = false;
}

void EmulatedV4l2::replug(const std::string& path) {
  std::lock_guard lock(mutex_);
  if (auto it = devices_.find(path); it != devices_.end()) it->second.present = true;
}

void EmulatedV4l2::stall(const std::string& path, bool stalled) {
  std::lock_guard lock(mutex_);
  if (auto it = devices_.find(path); it != devices_.end()) it->second.stalled = stalled;
}

void EmulatedV4l2::corrupt(const std::string& path, int frames) {
  std::lock_guard lock(mutex_);
  if (auto it = devices_.find(path); it != devices_.end()) it->second.corrupt = frames;
}

std::uint64_t EmulatedV4l2::frames_produced(const std::string& path) const {
  std::lock_guard lock(mutex_);
  const auto it = devices_.find(path);
  return it == devices_.end() ? 0 : it->second.produced;
}

std::uint64_t EmulatedV4l2::frames_dropped(const std::string& path) const {
  std::lock_guard lock(mutex_);
  const auto it = devices_.find(path);
  return it == devices_.end() ? 0 : it->second.dropped;
}

void EmulatedV4l2::set_format(Device& d) {
  d.bytesperline = d.fourcc == V4L2_PIX_FMT_YUYV   ? 2 * static_cast<std::uint32_t>(d.width)
                   : d.fourcc == V4L2_PIX_FMT_GREY ? static_cast<std::uint32_t>(d.width)
                                                   : 0;
  d.sizeimage = d.fourcc == V4L2_PIX_FMT_MJPEG ? static_cast<std::uint32_t>(d.width * d.height)
                                               : d.bytesperline * static_cast<std::uint32_t>(d.height);
}

EmulatedV4l2::Device* EmulatedV4l2::by_fd(int fd) {
  const auto it = fds_.find(fd);
  if (it == fds_.end()) return nullptr;
  return &devices_.at(it->second);
}

int EmulatedV4l2::open(const char* path, int /*flags*/) {
  std::lock_guard lock(mutex_);
  const auto it = devices_.find(path);
  if (it == devices_.end()) return fail(ENOENT);
  Device& d = it->second;
  if (!d.present) return fail(ENODEV);
  if (d.fd >= 0) return fail(EBUSY);
  d.fd = next_fd_++;
  d.fourcc = d.options.formats.front();
  d.width = d.options.width;
  d.height = d.options.height;
  set_format(d);  // a device has a format before anyone sets one
  d.buffers.clear();
  d.state.clear();
  d.done.clear();
  d.streaming = false;
  fds_[d.fd] = path;
  return d.fd;
}

int EmulatedV4l2::close(int fd) {
  std::lock_guard lock(mutex_);
  Device* d = by_fd(fd);
  if (!d) return fail(EBADF);
  d->fd = -1;
  d->streaming = false;
  d->buffers.clear();
  fds_.erase(fd);
  return 0;
}

void* EmulatedV4l2::mmap(std::size_t length, int /*prot*/, int /*flags*/, int fd, off_t offset) {
  std::lock_guard lock(mutex_);
  Device* d = by_fd(fd);
  if (!d) {
    errno = EBADF;
    return MAP_FAILED;
  }
  const std::size_t stride = (d->sizeimage + kPage - 1) / kPage * kPage;
  const std::size_t index = static_cast<std::size_t>(offset) / std::max<std::size_t>(stride, 1);
  if (index >= d->buffers.size() || length > d->buffers[index].size()) {
    errno = EINVAL;
    return MAP_FAILED;
  }
  return d->buffers[index].data();
}

int EmulatedV4l2::munmap(void* /*addr*/, std::size_t /*length*/) {
  return 0;
}

void EmulatedV4l2::render(Device& d, TimeNs stamp) {
  d.render.create(d.height, d.width, CV_8UC1);
  if (d.source) d.source(stamp, d.render);
  if (d.fourcc == V4L2_PIX_FMT_MJPEG) {
    cv::imencode(".jpg", d.render, d.encoded,
                 {cv::IMWRITE_JPEG_QUALITY, 90, cv::IMWRITE_JPEG_RST_INTERVAL, d.options.jpeg_restart_mcus});
  }
}

void EmulatedV4l2::produce(Device& d, TimeNs now) {
  if (!d.streaming) return;
  const auto period = static_cast<TimeNs>(1e9 / d.options.fps);
  if (d.next_frame_ns == 0) d.next_frame_ns = now;
  if (d.stalled) {  // the sensor sends nothing; the frames it would have sent are never made
    while (now >= d.next_frame_ns) d.next_frame_ns += period;
    return;
  }
  while (now >= d.next_frame_ns) {
    const TimeNs stamp = d.next_frame_ns;
    d.next_frame_ns += period;
    const auto queued = std::find(d.state.begin(), d.state.end(), BufState::kQueued);
    ++d.sequence;
    if (queued == d.state.end()) {
      ++d.dropped;  // the driver had nowhere to put it
      continue;
    }
    const auto i = static_cast<std::size_t>(queued - d.state.begin());
    render(d, stamp);
    std::vector<std::uint8_t>& buf = d.buffers[i];
    std::uint32_t used = 0;
    if (d.fourcc == V4L2_PIX_FMT_MJPEG) {
      used = static_cast<std::uint32_t>(std::min(d.encoded.size(), buf.size()));
      if (used > 0) std::memcpy(buf.data(), d.encoded.data(), used);
      if (d.corrupt > 0) {
        --d.corrupt;
        used /= 3;  // a truncated, broken JPEG
        std::memset(buf.data() + used / 2, 0x5A, used / 2);
      }
    } else if (d.fourcc == V4L2_PIX_FMT_YUYV) {
      for (int y = 0; y < d.height; ++y) {
        const std::uint8_t* src = d.render.ptr(y);
        std::uint8_t* dst = buf.data() + static_cast<std::size_t>(y) * d.bytesperline;
        for (int x = 0; x < d.width; ++x) dst[2 * x] = src[x], dst[2 * x + 1] = 128;
      }
      used = d.sizeimage;
    } else {
      for (int y = 0; y < d.height; ++y)
        std::memcpy(buf.data() + static_cast<std::size_t>(y) * d.bytesperline, d.render.ptr(y),
                    static_cast<std::size_t>(d.width));
      used = d.sizeimage;
    }
    d.used[i] = used;
    d.stamps[i] = stamp;
    d.sequences[i] = d.sequence;
    d.state[i] = BufState::kDone;
    d.done.push_back(static_cast<std::uint32_t>(i));
    ++d.produced;
  }
}

void EmulatedV4l2::warm(int fd) {
  Device* d = nullptr;
  {
    std::lock_guard lock(mutex_);
    d = by_fd(fd);
    if (d == nullptr || !d->present || d->warmed || !d->source || d->buffers.empty() || d->streaming) return;
    d->warmed = true;
  }
  render(*d, monotonic_now_ns());  // this device's own buffers, in its reader's thread
}

int EmulatedV4l2::ioctl(int fd, unsigned long request, void* arg) {
  if (request == VIDIOC_STREAMON) warm(fd);
  std::lock_guard lock(mutex_);
  Device* d = by_fd(fd);
  if (!d) return fail(EBADF);
  if (!d->present) return fail(ENODEV);
  return handle(*d, request, arg);
}

int EmulatedV4l2::handle(Device& d, unsigned long request, void* arg) {
  switch (request) {
    case VIDIOC_QUERYCAP: {
      auto* cap = static_cast<v4l2_capability*>(arg);
      *cap = {};
      std::strncpy(reinterpret_cast<char*>(cap->driver), "followd-emu", sizeof cap->driver - 1);
      std::strncpy(reinterpret_cast<char*>(cap->card), "emulated fisheye", sizeof cap->card - 1);
      std::strncpy(reinterpret_cast<char*>(cap->bus_info), "platform:followd-emu", sizeof cap->bus_info - 1);
      cap->device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
      cap->capabilities = cap->device_caps | V4L2_CAP_DEVICE_CAPS;
      return 0;
    }
    case VIDIOC_ENUM_FMT: {
      auto* f = static_cast<v4l2_fmtdesc*>(arg);
      if (f->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || f->index >= d.options.formats.size()) return fail(EINVAL);
      const std::uint32_t fourcc = d.options.formats[f->index];
      const std::uint32_t index = f->index;
      *f = {};
      f->index = index;
      f->type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      f->pixelformat = fourcc;
      f->flags = fourcc == V4L2_PIX_FMT_MJPEG ? V4L2_FMT_FLAG_COMPRESSED : 0;
      const char* name = fourcc == V4L2_PIX_FMT_MJPEG  ? "Motion-JPEG"
                         : fourcc == V4L2_PIX_FMT_YUYV ? "YUYV 4:2:2"
                                                       : "8-bit Greyscale";
      std::strncpy(reinterpret_cast<char*>(f->description), name, sizeof f->description - 1);
      return 0;
    }
    case VIDIOC_ENUM_FRAMESIZES: {
      auto* f = static_cast<v4l2_frmsizeenum*>(arg);
      const auto& fm = d.options.formats;
      if (f->index != 0 || std::find(fm.begin(), fm.end(), f->pixel_format) == fm.end()) return fail(EINVAL);
      f->type = V4L2_FRMSIZE_TYPE_DISCRETE;
      f->discrete = {static_cast<std::uint32_t>(d.options.width),
                     static_cast<std::uint32_t>(d.options.height)};
      return 0;
    }
    case VIDIOC_ENUM_FRAMEINTERVALS: {
      auto* f = static_cast<v4l2_frmivalenum*>(arg);
      const auto& fm = d.options.formats;
      if (std::find(fm.begin(), fm.end(), f->pixel_format) == fm.end() ||
          f->width != static_cast<std::uint32_t>(d.options.width) ||
          f->height != static_cast<std::uint32_t>(d.options.height) ||
          f->index >= d.options.frame_rates.size()) {
        return fail(EINVAL);
      }
      f->type = V4L2_FRMIVAL_TYPE_DISCRETE;
      // Intervals in 1/1000 s as some UVC cameras give them, so a reader divides rather than inverts.
      f->discrete = {1000, static_cast<std::uint32_t>(d.options.frame_rates[f->index] * 1000.0 + 0.5)};
      return 0;
    }
    case VIDIOC_S_FMT:
    case VIDIOC_G_FMT: {
      auto* f = static_cast<v4l2_format*>(arg);
      if (f->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail(EINVAL);
      if (request == VIDIOC_S_FMT) {
        if (d.streaming || !d.buffers.empty()) return fail(EBUSY);
        const auto& fm = d.options.formats;
        // Like a real driver: adjust what it cannot do instead of failing.
        d.fourcc = std::find(fm.begin(), fm.end(), f->fmt.pix.pixelformat) != fm.end()
                       ? f->fmt.pix.pixelformat
                       : fm.front();
      }
      f->fmt.pix.width = static_cast<std::uint32_t>(d.width);
      f->fmt.pix.height = static_cast<std::uint32_t>(d.height);
      f->fmt.pix.pixelformat = d.fourcc;
      f->fmt.pix.field = V4L2_FIELD_NONE;
      set_format(d);
      f->fmt.pix.bytesperline = d.bytesperline;
      f->fmt.pix.sizeimage = d.sizeimage;
      return 0;
    }
    case VIDIOC_S_PARM: {
      auto* p = static_cast<v4l2_streamparm*>(arg);
      if (p->parm.capture.timeperframe.numerator > 0 && p->parm.capture.timeperframe.denominator > 0) {
        // The nearest rate it offers at or below the one asked for (the slowest when all are faster).
        const double asked = static_cast<double>(p->parm.capture.timeperframe.denominator) /
                             p->parm.capture.timeperframe.numerator;
        double rate = *std::min_element(d.options.frame_rates.begin(), d.options.frame_rates.end());
        for (const double r : d.options.frame_rates) {
          if (r <= asked + 1e-9) rate = std::max(rate, r);
        }
        d.options.fps = rate;
        p->parm.capture.timeperframe.numerator = 1000;
        p->parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(std::lround(rate * 1000));
      }
      return 0;
    }
    case VIDIOC_S_CTRL: {
      auto* c = static_cast<v4l2_control*>(arg);
      if (c->id == V4L2_CID_EXPOSURE_ABSOLUTE && c->value >= 1 && c->value <= 10000)
        return d.exposure = c->value, 0;
      if (c->id == V4L2_CID_GAIN && c->value >= 0 && c->value <= 255) return d.gain = c->value, 0;
      return fail(EINVAL);
    }
    case VIDIOC_REQBUFS: {
      auto* r = static_cast<v4l2_requestbuffers*>(arg);
      if (r->memory != V4L2_MEMORY_MMAP) return fail(EINVAL);
      if (d.streaming) return fail(EBUSY);
      r->count = std::min(r->count, d.options.max_buffers);  // fewer than asked is allowed
      d.buffers.assign(r->count, std::vector<std::uint8_t>(d.sizeimage));
      d.state.assign(r->count, BufState::kUser);
      d.used.assign(r->count, 0);
      d.stamps.assign(r->count, 0);
      d.sequences.assign(r->count, 0);
      d.done.clear();
      return 0;
    }
    case VIDIOC_QUERYBUF:
    case VIDIOC_QBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (b->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || b->memory != V4L2_MEMORY_MMAP ||
          b->index >= d.buffers.size()) {
        return fail(EINVAL);
      }
      if (request == VIDIOC_QUERYBUF) {
        b->length = d.sizeimage;
        b->m.offset = static_cast<std::uint32_t>(b->index * ((d.sizeimage + kPage - 1) / kPage * kPage));
        return 0;
      }
      if (d.state[b->index] != BufState::kUser) return fail(EINVAL);  // queued twice: the driver owns it
      d.state[b->index] = BufState::kQueued;
      return 0;
    }
    case VIDIOC_DQBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (!d.streaming) return fail(EINVAL);
      produce(d, monotonic_now_ns());
      if (d.done.empty()) return fail(EAGAIN);
      const std::uint32_t i = d.done.front();
      d.done.erase(d.done.begin());
      d.state[i] = BufState::kUser;
      b->index = i;
      b->bytesused = d.used[i];
      b->sequence = d.sequences[i];
      b->flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_EOF;
      b->timestamp.tv_sec = static_cast<time_t>(d.stamps[i] / kNsPerSecond);
      b->timestamp.tv_usec = static_cast<suseconds_t>((d.stamps[i] % kNsPerSecond) / 1000);
      b->field = V4L2_FIELD_NONE;
      return 0;
    }
    case VIDIOC_STREAMON:
      if (d.buffers.empty()) return fail(EINVAL);
      d.streaming = true;
      d.next_frame_ns = 0;
      return 0;
    case VIDIOC_STREAMOFF:
      d.streaming = false;
      d.done.clear();
      std::fill(d.state.begin(), d.state.end(), BufState::kUser);  // STREAMOFF returns every buffer
      return 0;
    default:
      return fail(ENOTTY);
  }
}

int EmulatedV4l2::poll(pollfd* fds, nfds_t n, int timeout_ms) {
  const TimeNs end = monotonic_now_ns() + static_cast<TimeNs>(timeout_ms) * kNsPerMs;
  for (;;) {
    int ready = 0;
    {
      std::lock_guard lock(mutex_);
      for (nfds_t k = 0; k < n; ++k) {
        fds[k].revents = 0;
        Device* d = by_fd(fds[k].fd);
        if (!d) {
          fds[k].revents = POLLNVAL;
        } else if (!d->present) {
          fds[k].revents = POLLERR | POLLHUP;
        } else {
          produce(*d, monotonic_now_ns());
          if (!d->done.empty()) fds[k].revents = POLLIN;
        }
        if (fds[k].revents) ++ready;
      }
    }
    if (ready > 0 || (timeout_ms >= 0 && monotonic_now_ns() >= end)) return ready;
    std::this_thread::sleep_for(std::chrono::milliseconds(kPollSliceMs));
  }
}

}  // namespace followd::sim
