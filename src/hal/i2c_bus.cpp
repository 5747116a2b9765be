// SPDX-License-Identifier: Apache-2.0
// I2cBus on Linux i2c-dev: I2C_RDWR combined transfers, or SMBus block calls where the adapter only offers
// those.
#include "hal/i2c_bus.hpp"

#include <fcntl.h>
#include <linux/i2c-dev.h>
#include <linux/i2c.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "hal/open_error.hpp"

extern "C" {
#include <i2c/smbus.h>
}

namespace followd::hal {

Error i2c_error(int errnum, const std::string& what) {
  const std::string why = what + ": " + std::strerror(errnum);
  switch (errnum) {
    case ENXIO:
    case EREMOTEIO:
      return make_error(Errc::kNoAck, why + " (no acknowledge: is the device connected and addressed?)");
    case ETIMEDOUT:
      return make_error(Errc::kTimeout, why + " (the bus timed out: a device may hold the clock)");
    case EAGAIN:
      return make_error(Errc::kBusy, why + " (arbitration lost)");
    case ENODEV:
    case ENOENT:
      return make_error(Errc::kNoDevice, why);
    case EOPNOTSUPP:
      return make_error(Errc::kUnsupported, why);
    case EPROTO:
      return make_error(Errc::kProtocol, why);
    default:
      return make_error(Errc::kIo, why);
  }
}

namespace {

constexpr std::size_t kSmbusBlockMax = 32;  // I2C_SMBUS_BLOCK_MAX

class LinuxI2cBus final : public I2cBus {
 public:
  LinuxI2cBus(int fd, std::string device, bool plain_i2c)
      : fd_(fd), device_(std::move(device)), plain_(plain_i2c) {}
  ~LinuxI2cBus() override { ::close(fd_); }

  Status transfer(std::uint8_t address, std::span<const std::uint8_t> tx,
                  std::span<std::uint8_t> rx) override {
    if (plain_) {
      i2c_msg msgs[2];
      __u32 n = 0;
      if (!tx.empty()) {
        msgs[n++] = {address, 0, static_cast<__u16>(tx.size()), const_cast<__u8*>(tx.data())};
      }
      if (!rx.empty()) msgs[n++] = {address, I2C_M_RD, static_cast<__u16>(rx.size()), rx.data()};
      if (n == 0) return {};
      i2c_rdwr_ioctl_data data{msgs, n};
      if (::ioctl(fd_, I2C_RDWR, &data) < 0) return i2c_error(errno, device_ + " @0x" + hex(address));
      return {};
    }
    // SMBus-only adapter: register writes and reads as block transactions.
    if (::ioctl(fd_, I2C_SLAVE, address) < 0) return i2c_error(errno, device_ + " I2C_SLAVE");
    if (tx.empty())
      return make_error(Errc::kUnsupported, device_ + ": an SMBus adapter needs a register address");
    if (rx.empty()) {
      const int r = tx.size() == 1 ? i2c_smbus_write_byte(fd_, tx[0])
                                   : i2c_smbus_write_i2c_block_data(
                                         fd_, tx[0], static_cast<__u8>(tx.size() - 1), tx.data() + 1);
      if (r < 0) return i2c_error(errno, device_ + " @0x" + hex(address));
      return {};
    }
    if (tx.size() != 1 || rx.size() > kSmbusBlockMax) {
      return make_error(Errc::kUnsupported, device_ + ": transfer too large for an SMBus adapter");
    }
    const int r = i2c_smbus_read_i2c_block_data(fd_, tx[0], static_cast<__u8>(rx.size()), rx.data());
    if (r < 0) return i2c_error(errno, device_ + " @0x" + hex(address));
    if (static_cast<std::size_t>(r) != rx.size())
      return make_error(Errc::kProtocol, device_ + ": short SMBus read");
    return {};
  }

 private:
  static std::string hex(std::uint8_t a) {
    char b[4];
    std::snprintf(b, sizeof b, "%02x", a);
    return b;
  }
  int fd_;
  std::string device_;
  bool plain_;
};

}  // namespace

Result<std::unique_ptr<I2cBus>> open_linux_i2c(const std::string& device, TimeNs timeout) {
  const int fd = ::open(device.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) return open_error(DeviceKind::kI2c, device, errno);
  unsigned long funcs = 0;
  if (::ioctl(fd, I2C_FUNCS, &funcs) < 0) {
    const int e = errno;
    ::close(fd);
    return make_error(Errc::kNoDevice, device + " is not an I2C adapter (" + std::strerror(e) + ")");
  }
  const bool plain = (funcs & I2C_FUNC_I2C) != 0;
  if (!plain && (funcs & I2C_FUNC_SMBUS_I2C_BLOCK) == 0) {
    ::close(fd);
    return make_error(Errc::kUnsupported, device + " offers neither plain I2C nor SMBus block transfers");
  }
  const long tenths = std::max<long>(1, static_cast<long>(timeout / (10 * kNsPerMs)));
  (void)::ioctl(fd, I2C_TIMEOUT, tenths);  // best effort: not every adapter honours it
  (void)::ioctl(fd, I2C_RETRIES, 1);
  return std::unique_ptr<I2cBus>(std::make_unique<LinuxI2cBus>(fd, device, plain));
}

}  // namespace followd::hal
