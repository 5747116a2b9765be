// SPDX-License-Identifier: Apache-2.0
// SerialLink on LibSerial: configures the port and moves bytes; poll() bounds every wait.
#include "hal/serial_link.hpp"

#include <fcntl.h>
#include <libserial/SerialPort.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <functional>

#include "hal/open_error.hpp"

namespace followd::hal {
namespace {

/// Replaces `fd` by the slave side of a new pseudo-terminal; returns its master, which must stay open until
/// the descriptor is closed (or the slave hangs up too), or -1.
int swap_in_live_terminal(int fd) {
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (master < 0) return -1;
  char name[128];
  if (::grantpt(master) == 0 && ::unlockpt(master) == 0 && ::ptsname_r(master, name, sizeof name) == 0) {
    const int slave = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (slave >= 0) {
      ::dup2(slave, fd);
      ::close(slave);
      return master;
    }
  }
  ::close(master);
  return -1;
}

class LibSerialLink final : public SerialLink {
 public:
  LibSerialLink() : wake_fd_(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {
    rx_.reserve(4096);
    tx_.reserve(512);
  }
  ~LibSerialLink() override {
    close();
    if (wake_fd_ >= 0) ::close(wake_fd_);
  }

  void wake() override {
    const std::uint64_t one = 1;
    if (wake_fd_ >= 0) (void)!::write(wake_fd_, &one, sizeof one);
  }

  Status open(const std::string& device) override {
    close();
    try {
      port_.Open(device);
      port_.SetBaudRate(LibSerial::BaudRate::BAUD_115200);
      port_.SetCharacterSize(LibSerial::CharacterSize::CHAR_SIZE_8);
      port_.SetParity(LibSerial::Parity::PARITY_NONE);
      port_.SetStopBits(LibSerial::StopBits::STOP_BITS_1);
      port_.SetFlowControl(LibSerial::FlowControl::FLOW_CONTROL_NONE);
      port_.FlushInputBuffer();  // bytes queued before we opened are stale
    } catch (const std::exception& e) {
      close();
      // LibSerial's exception hides the cause (errno is clobbered by then, ENOENT came out as "Bad file
      // descriptor"): ask the node itself, only now that it failed.
      if (const int err = probe_open(device, O_RDWR | O_NOCTTY | O_NONBLOCK); err != 0) {
        return open_error(DeviceKind::kSerial, device, err);
      }
      return make_error(
          Errc::kIo,
          "cannot open serial port " + device + ": " + e.what() +
              (is_char_device(device) ? "" : " (it is not a character device: not a serial port)"));
    }
    device_ = device;
    return {};
  }

  void close() override {
    if (!port_.IsOpen()) return;
    try {
      port_.Close();
    } catch (const std::exception&) {
      // LibSerial's Close restores the saved terminal settings first and throws when the tty has hung up
      // (unplugged), leaving the port marked open; its destructor would then throw again and terminate the
      // process. Put a live pseudo-terminal on the dead descriptor so that Close can complete.
      const int master = swap_in_live_terminal(port_.GetFileDescriptor());
      try {
        port_.Close();
      } catch (const std::exception&) {
        // nothing more can be done; the descriptor is a fresh pty that nobody uses
      }
      if (master >= 0) ::close(master);
    }
  }

  bool is_open() const override { return port_.IsOpen(); }

  Result<std::size_t> read_some(std::span<std::uint8_t> out, TimeNs timeout_ns) override {
    const bool open = port_.IsOpen();
    // Closed: still wait (for the timeout or a wake) so that a caller's retry loop does not spin.
    pollfd fds[2] = {{open ? port_.GetFileDescriptor() : -1, POLLIN, 0}, {wake_fd_, POLLIN, 0}};
    const int timeout_ms = static_cast<int>((timeout_ns + kNsPerMs - 1) / kNsPerMs);
    const int r = ::poll(fds, 2, timeout_ms);  // a negative fd is ignored by poll
    if (r < 0) {
      if (errno == EINTR) return std::size_t{0};
      return make_error(Errc::kIo, std::string("poll on ") + device_ + ": " + std::strerror(errno));
    }
    if (fds[1].revents & POLLIN) {
      std::uint64_t count = 0;
      (void)!::read(wake_fd_, &count, sizeof count);
    }
    if (!open) return make_error(Errc::kNoDevice, "serial port is not open");
    const pollfd& pfd = fds[0];
    if (pfd.revents == 0) return std::size_t{0};
    if ((pfd.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0 && (pfd.revents & POLLIN) == 0) {
      return make_error(Errc::kNoDevice, device_ + " hung up");
    }
    int available = 0;
    if (::ioctl(pfd.fd, FIONREAD, &available) != 0) {
      return make_error(Errc::kNoDevice, device_ + ": " + std::strerror(errno));
    }
    if (available <= 0) {
      // Readable with nothing to read: the other end is gone.
      return make_error(Errc::kNoDevice, device_ + " closed");
    }
    const std::size_t n = std::min(out.size(), static_cast<std::size_t>(available));
    try {
      port_.Read(rx_, n, 0);
    } catch (const std::exception& e) {
      return make_error(Errc::kIo, std::string("read from ") + device_ + ": " + e.what());
    }
    std::memcpy(out.data(), rx_.data(), rx_.size());
    return rx_.size();
  }

  Status write_all(std::span<const std::uint8_t> data) override {
    if (!port_.IsOpen()) return make_error(Errc::kNoDevice, "serial port is not open");
    tx_.assign(data.begin(), data.end());
    try {
      port_.Write(tx_);
    } catch (const std::exception& e) {
      return make_error(Errc::kIo, std::string("write to ") + device_ + ": " + e.what());
    }
    return {};
  }

 private:
  LibSerial::SerialPort port_;
  LibSerial::DataBuffer rx_, tx_;
  std::string device_;
  int wake_fd_ = -1;
};

}  // namespace

std::unique_ptr<SerialLink> make_libserial_link() {
  return std::make_unique<LibSerialLink>();
}

namespace {

/// A link over a stream descriptor that is already open (one end of a socketpair): bytes written by the peer
/// are readable at once, so a single-threaded caller steps both sides deterministically.
class FdLink final : public SerialLink {
 public:
  FdLink(int fd, std::function<int()> reconnect)
      : fd_(fd), reconnect_(std::move(reconnect)), wake_fd_(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {}
  ~FdLink() override {
    close();
    if (wake_fd_ >= 0) ::close(wake_fd_);
  }
  Status open(const std::string& device) override {
    if (fd_ < 0 && reconnect_) fd_ = reconnect_();
    if (fd_ < 0) return make_error(Errc::kNoDevice, device + ": the link's descriptor is closed");
    open_ = true;
    return {};
  }
  void close() override {
    open_ = false;
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  bool is_open() const override { return open_; }
  Result<std::size_t> read_some(std::span<std::uint8_t> out, TimeNs timeout_ns) override {
    pollfd fds[2] = {{open_ ? fd_ : -1, POLLIN, 0}, {wake_fd_, POLLIN, 0}};
    const int ms = static_cast<int>((timeout_ns + kNsPerMs - 1) / kNsPerMs);
    const int r = ::poll(fds, 2, ms);
    if (r < 0 && errno != EINTR) return make_error(Errc::kIo, std::string("poll: ") + std::strerror(errno));
    if (fds[1].revents & POLLIN) {
      std::uint64_t count = 0;
      (void)!::read(wake_fd_, &count, sizeof count);
    }
    if (!open_ || out.empty() || !(fds[0].revents & (POLLIN | POLLHUP))) return std::size_t{0};
    const ssize_t n = ::read(fd_, out.data(), out.size());
    if (n == 0) return make_error(Errc::kNoDevice, "the peer closed the link");
    if (n < 0) {
      if (errno == EAGAIN || errno == EINTR) return std::size_t{0};
      return make_error(Errc::kIo, std::string("read: ") + std::strerror(errno));
    }
    return static_cast<std::size_t>(n);
  }
  Status write_all(std::span<const std::uint8_t> data) override {
    std::size_t done = 0;
    while (done < data.size()) {
      const ssize_t n = ::write(fd_, data.data() + done, data.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return make_error(Errc::kIo, std::string("write: ") + std::strerror(errno));
      done += static_cast<std::size_t>(n);
    }
    return {};
  }
  void wake() override {
    const std::uint64_t one = 1;
    if (wake_fd_ >= 0) (void)!::write(wake_fd_, &one, sizeof one);
  }

 private:
  int fd_ = -1;
  std::function<int()> reconnect_;
  int wake_fd_ = -1;
  bool open_ = false;
};

}  // namespace

std::unique_ptr<SerialLink> make_fd_link(int fd, std::function<int()> reconnect) {
  return std::make_unique<FdLink>(fd, std::move(reconnect));
}

}  // namespace followd::hal
