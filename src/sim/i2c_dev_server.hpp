// SPDX-License-Identifier: Apache-2.0
// i2c-dev's ioctls answered from a bus of chip models, for a character device served in user space (CUSE):
// I2C_FUNCS, I2C_SLAVE, I2C_SLAVE_FORCE, I2C_TIMEOUT, I2C_RETRIES, I2C_PEC and I2C_RDWR with the same
// semantics and errors as drivers/i2c/i2c-dev.c, so that a real i2c-dev client (followd's hal::I2cBus, or
// i2c-tools) cannot tell it from the kernel's. Unrestricted CUSE ioctls carry no sizes: the server asks for
// the caller's memory in stages (FUSE_IOCTL_RETRY), first the ioctl's argument, then what it points to.
// Thread-compatible: one server per open file.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "hal/i2c_bus.hpp"

namespace followd::sim {

/// A piece of the caller's memory: its address in the caller and its length.
struct CallerSpan {
  std::uint64_t address = 0;
  std::size_t length = 0;
};

/// What to answer an ioctl call: ask again with these spans read (in) and writable (out), or the result (and,
/// for out spans, their new contents concatenated), or an errno.
struct IoctlReply {
  enum class Kind { kRetry, kDone, kError };
  Kind kind = Kind::kError;
  int result = 0;  // kDone: the ioctl's return value
  int errnum = 0;  // kError
  std::vector<CallerSpan> in, out;
  std::vector<std::uint8_t> data;
};

class I2cDevServer {
 public:
  /// `funcs` is what I2C_FUNCS reports (the kernel's adapter functionality bits).
  I2cDevServer(hal::I2cBus& bus, unsigned long funcs);

  /// One call of an ioctl. `arg` is the caller's argument (a value or a pointer), `in` the caller's memory
  /// asked for so far (the in spans of the last retry, concatenated), `out_size` the length of the out spans.
  IoctlReply ioctl(unsigned int cmd, std::uint64_t arg, std::span<const std::uint8_t> in,
                   std::size_t out_size);

  std::uint16_t address() const { return address_; }
  std::uint64_t transfers() const { return transfers_; }

 private:
  IoctlReply rdwr(std::uint64_t arg, std::span<const std::uint8_t> in, std::size_t out_size);
  hal::I2cBus& bus_;
  unsigned long funcs_;
  std::uint16_t address_ = 0;
  std::uint64_t transfers_ = 0;
};

/// The errno an i2c-dev adapter returns for a transfer's error (Documentation/i2c/fault-codes.rst).
int i2c_errno(Errc code);

}  // namespace followd::sim
