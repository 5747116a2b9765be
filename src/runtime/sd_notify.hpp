// SPDX-License-Identifier: Apache-2.0
// The systemd notification protocol, implemented from its documentation (no libsystemd in a static binary):
// one datagram of newline-separated KEY=VALUE to the AF_UNIX socket named by $NOTIFY_SOCKET, a path or an
// abstract name ('@' first). Thread-compatible.
#pragma once

#include <string>
#include <string_view>

#include "core/result.hpp"
#include "core/time.hpp"

namespace followd::runtime {

class Notifier {
 public:
  /// Reads NOTIFY_SOCKET, WATCHDOG_USEC and WATCHDOG_PID from the environment.
  Notifier();
  /// True when a service manager listens.
  bool enabled() const { return !socket_.empty(); }
  /// Sends `message` (e.g. "READY=1\nSTATUS=following"); a no-op without NOTIFY_SOCKET.
  [[nodiscard]] Status notify(std::string_view message) const;
  /// The watchdog interval systemd asked for, or 0 when it did not (or asked another process).
  TimeNs watchdog_ns() const { return watchdog_ns_; }
  /// For tests.
  void set_socket(std::string socket) { socket_ = std::move(socket); }

 private:
  std::string socket_;
  TimeNs watchdog_ns_ = 0;
};

}  // namespace followd::runtime
