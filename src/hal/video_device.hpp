// SPDX-License-Identifier: Apache-2.0
// The V4L2 seam: the handful of system calls a capture uses (open, close, ioctl, mmap, munmap, poll). The
// Linux implementation calls the kernel; the emulated device answers the same calls with the V4L2 ioctl
// protocol. Errors are reported the POSIX way: -1 (or MAP_FAILED) and errno.
#pragma once

#include <poll.h>
#include <sys/types.h>

#include <cstddef>

namespace followd::hal {

class VideoDevice {
 public:
  virtual ~VideoDevice() = default;
  virtual int open(const char* path, int flags) = 0;
  virtual int close(int fd) = 0;
  virtual int ioctl(int fd, unsigned long request, void* arg) = 0;
  virtual void* mmap(std::size_t length, int prot, int flags, int fd, off_t offset) = 0;
  virtual int munmap(void* addr, std::size_t length) = 0;
  virtual int poll(pollfd* fds, nfds_t n, int timeout_ms) = 0;
};

/// The kernel's V4L2 devices. Thread-safe (the calls are the kernel's).
VideoDevice& linux_video();

}  // namespace followd::hal
