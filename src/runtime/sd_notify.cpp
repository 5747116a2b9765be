// SPDX-License-Identifier: Apache-2.0
// sd_notify without libsystemd.
#include "runtime/sd_notify.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <cstring>

namespace followd::runtime {

Notifier::Notifier() {
  if (const char* s = std::getenv("NOTIFY_SOCKET")) socket_ = s;
  const char* usec = std::getenv("WATCHDOG_USEC");
  const char* pid = std::getenv("WATCHDOG_PID");
  if (usec != nullptr) {
    char* end = nullptr;
    const unsigned long long us = std::strtoull(usec, &end, 10);
    const bool for_us = pid == nullptr || std::strtol(pid, nullptr, 10) == static_cast<long>(::getpid());
    if (*end == '\0' && us > 0 && for_us) watchdog_ns_ = static_cast<TimeNs>(us) * 1000;
  }
}

Status Notifier::notify(std::string_view message) const {
  if (socket_.empty()) return {};
  if (message.empty()) return make_error(Errc::kInvalidArgument, "sd_notify: empty message");
  if (socket_[0] != '/' && socket_[0] != '@') {
    return make_error(Errc::kUnsupported,
                      "NOTIFY_SOCKET '" + socket_ + "' is neither a path nor an abstract name");
  }
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (socket_.size() >= sizeof addr.sun_path) {
    return make_error(Errc::kInvalidArgument, "NOTIFY_SOCKET is too long for a unix socket address");
  }
  std::memcpy(addr.sun_path, socket_.data(), socket_.size());
  if (addr.sun_path[0] == '@') addr.sun_path[0] = '\0';
  // An abstract name is every byte the address length covers: pass exactly the name, no NUL padding.
  const auto length = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + socket_.size());
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return make_error(Errc::kIo, std::string("sd_notify: socket: ") + std::strerror(errno));
  const ssize_t n =
      ::sendto(fd, message.data(), message.size(), MSG_NOSIGNAL, reinterpret_cast<sockaddr*>(&addr), length);
  const int err = errno;
  ::close(fd);
  if (n < 0) return make_error(Errc::kIo, "sd_notify to " + socket_ + ": " + std::strerror(err));
  return {};
}

}  // namespace followd::runtime
