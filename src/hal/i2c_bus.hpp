// SPDX-License-Identifier: Apache-2.0
// The I2C seam: one combined transaction (write, repeated start, read) to a 7-bit address, and its Linux
// implementation on i2c-dev. Thread-compatible: one thread owns a bus.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "core/result.hpp"
#include "core/time.hpp"

namespace followd::hal {

class I2cBus {
 public:
  virtual ~I2cBus() = default;
  /// Writes `tx` (if any), then reads `rx.size()` bytes (if any) after a repeated start; one STOP at the end.
  /// Errors: kNoAck (nothing answered, ENXIO), kTimeout, kBusy (arbitration lost), kNoDevice (adapter gone),
  /// kIo.
  [[nodiscard]] virtual Status transfer(std::uint8_t address, std::span<const std::uint8_t> tx,
                                        std::span<std::uint8_t> rx) = 0;
};

/// Maps an errno from an i2c-dev call to the error it means (Documentation/i2c/fault-codes.rst).
Error i2c_error(int errnum, const std::string& what);

/// Opens /dev/i2c-N; `timeout` bounds each transfer in the adapter (I2C_TIMEOUT, 10 ms units).
[[nodiscard]] Result<std::unique_ptr<I2cBus>> open_linux_i2c(const std::string& device, TimeNs timeout);

}  // namespace followd::hal
