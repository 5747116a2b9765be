// SPDX-License-Identifier: Apache-2.0
// i2c-dev's ioctls over chip models (see the header), in the order and with the checks of i2c-dev.c.
#include "sim/i2c_dev_server.hpp"

#include <linux/i2c-dev.h>
#include <linux/i2c.h>

#include <cerrno>
#include <climits>
#include <cstring>

namespace followd::sim {

namespace {

constexpr std::size_t kMaxMessageBytes = 8192;  // i2c-dev refuses longer messages (EINVAL)

IoctlReply error(int errnum) {
  IoctlReply r;
  r.kind = IoctlReply::Kind::kError;
  r.errnum = errnum;
  return r;
}

IoctlReply done(int result, std::vector<std::uint8_t> data = {}) {
  IoctlReply r;
  r.kind = IoctlReply::Kind::kDone;
  r.result = result;
  r.data = std::move(data);
  return r;
}

IoctlReply retry(std::vector<CallerSpan> in, std::vector<CallerSpan> out = {}) {
  IoctlReply r;
  r.kind = IoctlReply::Kind::kRetry;
  r.in = std::move(in);
  r.out = std::move(out);
  return r;
}

std::uint64_t address_of(const void* p) {
  return reinterpret_cast<std::uintptr_t>(p);
}

}  // namespace

int i2c_errno(Errc code) {
  switch (code) {
    case Errc::kNoAck:
      return ENXIO;
    case Errc::kTimeout:
      return ETIMEDOUT;
    case Errc::kBusy:
      return EAGAIN;
    case Errc::kNoDevice:
      return ENODEV;
    case Errc::kUnsupported:
      return EOPNOTSUPP;
    case Errc::kProtocol:
      return EPROTO;
    default:
      return EIO;
  }
}

I2cDevServer::I2cDevServer(hal::I2cBus& bus, unsigned long funcs) : bus_(bus), funcs_(funcs) {}

IoctlReply I2cDevServer::ioctl(unsigned int cmd, std::uint64_t arg, std::span<const std::uint8_t> in,
                               std::size_t out_size) {
  switch (cmd) {
    case I2C_SLAVE:
    case I2C_SLAVE_FORCE:
      // No ten-bit addressing on this bus (I2C_TENBIT is refused below), so 7 bits.
      if (arg > 0x7f) return error(EINVAL);
      address_ = static_cast<std::uint16_t>(arg);
      return done(0);
    case I2C_TENBIT:
      return error(EOPNOTSUPP);
    case I2C_PEC:
      return done(0);
    case I2C_FUNCS: {
      if (out_size < sizeof(unsigned long)) return retry({}, {{arg, sizeof(unsigned long)}});
      std::vector<std::uint8_t> bytes(sizeof(unsigned long));
      std::memcpy(bytes.data(), &funcs_, sizeof funcs_);
      return done(0, std::move(bytes));
    }
    case I2C_TIMEOUT:
    case I2C_RETRIES:
      if (arg > static_cast<std::uint64_t>(INT_MAX)) return error(EINVAL);
      return done(0);
    case I2C_RDWR:
      return rdwr(arg, in, out_size);
    default:
      return error(ENOTTY);
  }
}

IoctlReply I2cDevServer::rdwr(std::uint64_t arg, std::span<const std::uint8_t> in, std::size_t out_size) {
  constexpr std::size_t kHead = sizeof(i2c_rdwr_ioctl_data);
  const CallerSpan head{arg, kHead};
  if (in.size() < kHead) return retry({head});
  i2c_rdwr_ioctl_data data{};
  std::memcpy(&data, in.data(), kHead);
  if (data.msgs == nullptr || data.nmsgs == 0 || data.nmsgs > I2C_RDWR_IOCTL_MAX_MSGS) return error(EINVAL);
  const std::size_t table_bytes = data.nmsgs * sizeof(i2c_msg);
  const CallerSpan table{address_of(data.msgs), table_bytes};
  if (in.size() < kHead + table_bytes) return retry({head, table});
  std::vector<i2c_msg> msgs(data.nmsgs);
  std::memcpy(msgs.data(), in.data() + kHead, table_bytes);

  std::vector<CallerSpan> ins{head, table}, outs;
  std::size_t write_bytes = 0, read_bytes = 0;
  for (const i2c_msg& m : msgs) {
    if (m.len > kMaxMessageBytes) return error(EINVAL);
    if ((m.flags & I2C_M_TEN) != 0 || (m.flags & I2C_M_RECV_LEN) != 0) return error(EOPNOTSUPP);
    if (m.len == 0) continue;
    if (m.buf == nullptr) return error(EFAULT);
    if ((m.flags & I2C_M_RD) != 0) {
      outs.push_back({address_of(m.buf), m.len});
      read_bytes += m.len;
    } else {
      ins.push_back({address_of(m.buf), m.len});
      write_bytes += m.len;
    }
  }
  // The third stage has every written buffer in and every read buffer writable; a transfer without data
  // (zero-length messages: a quick command) is complete at the second.
  const bool complete = in.size() == kHead + table_bytes + write_bytes && out_size == read_bytes;
  if (!complete) return retry(std::move(ins), std::move(outs));

  // The messages as the adapter puts them on the wire: a write followed by a read of the same address is one
  // combined transaction (repeated start), as the chips expect for register reads.
  std::vector<std::uint8_t> read_data(read_bytes);
  const std::uint8_t* wp = in.data() + kHead + table_bytes;
  std::uint8_t* rp = read_data.data();
  for (std::size_t i = 0; i < msgs.size(); ++i) {
    const i2c_msg& m = msgs[i];
    if (m.addr > 0x7f) return error(EINVAL);
    const auto addr = static_cast<std::uint8_t>(m.addr);
    std::span<const std::uint8_t> tx;
    std::span<std::uint8_t> rx;
    if ((m.flags & I2C_M_RD) == 0) {
      tx = {wp, m.len};
      wp += m.len;
      if (i + 1 < msgs.size() && (msgs[i + 1].flags & I2C_M_RD) != 0 && msgs[i + 1].addr == m.addr) {
        rx = {rp, msgs[i + 1].len};
        rp += msgs[i + 1].len;
        ++i;
      }
    } else {
      rx = {rp, m.len};
      rp += m.len;
    }
    if (Status st = bus_.transfer(addr, tx, rx); !st) return error(i2c_errno(st.error().code));
  }
  ++transfers_;
  return done(static_cast<int>(msgs.size()), std::move(read_data));
}

}  // namespace followd::sim
