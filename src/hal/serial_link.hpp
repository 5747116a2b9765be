// SPDX-License-Identifier: Apache-2.0
// The serial seam: a byte link to a device, and its Linux implementation on LibSerial.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "core/result.hpp"
#include "core/time.hpp"

namespace followd::hal {

/// A byte stream to one device. Thread-compatible: the owner serialises calls.
class SerialLink {
 public:
  virtual ~SerialLink() = default;
  /// Opens `device` at 115200 8N1, no flow control.
  [[nodiscard]] virtual Status open(const std::string& device) = 0;
  virtual void close() = 0;
  virtual bool is_open() const = 0;
  /// Waits up to `timeout_ns` for bytes and reads what is there. 0 bytes = timeout; kNoDevice = unplugged.
  [[nodiscard]] virtual Result<std::size_t> read_some(std::span<std::uint8_t> out, TimeNs timeout_ns) = 0;
  [[nodiscard]] virtual Status write_all(std::span<const std::uint8_t> data) = 0;
  /// Makes a pending or the next read_some return at once. The only call that is safe from another thread.
  virtual void wake() = 0;
};

/// LibSerial-backed link; the real port on the robot and the simulator's pseudo-terminal alike.
std::unique_ptr<SerialLink> make_libserial_link();

/// A link over an open stream descriptor it takes ownership of (a socketpair end), for the lockstep
/// simulation, where the simulated base sits at the other end. Once closed, open() takes a new descriptor
/// from `reconnect` (a cable plugged back in; -1: none yet).
std::unique_ptr<SerialLink> make_fd_link(int fd, std::function<int()> reconnect = {});

}  // namespace followd::hal
