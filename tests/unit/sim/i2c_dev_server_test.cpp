// SPDX-License-Identifier: Apache-2.0
// i2c-dev's ioctls over the chip models, called as the kernel's CUSE calls an unrestricted ioctl: the
// server's retries name the caller's memory (here this process's own), which the test copies in and out as
// the kernel would, until the server answers.
#include "sim/i2c_dev_server.hpp"

#include <gtest/gtest.h>
#include <linux/i2c-dev.h>
#include <linux/i2c.h>

#include <cerrno>
#include <cstring>

#include "drivers/bno055/bno055_registers.hpp"
#include "sim/i2c_sim.hpp"

namespace followd::sim {
namespace {

struct Outcome {
  IoctlReply::Kind kind;
  int result;
  int errnum;
  int rounds;
};

/// The kernel's side of an unrestricted CUSE ioctl (fs/fuse/ioctl.c): at most a few retries, each copying the
/// named in spans from the caller and, at the end, the answer into the out spans.
Outcome call(I2cDevServer& server, unsigned int cmd, std::uint64_t arg) {
  std::vector<CallerSpan> in_spans, out_spans;
  for (int round = 1; round <= 8; ++round) {
    std::vector<std::uint8_t> in;
    std::size_t out_size = 0;
    for (const CallerSpan& s : in_spans) {
      const auto* p = reinterpret_cast<const std::uint8_t*>(static_cast<std::uintptr_t>(s.address));
      in.insert(in.end(), p, p + s.length);
    }
    for (const CallerSpan& s : out_spans) out_size += s.length;
    const IoctlReply r = server.ioctl(cmd, arg, in, out_size);
    if (r.kind == IoctlReply::Kind::kRetry) {
      in_spans = r.in;
      out_spans = r.out;
      continue;
    }
    if (r.kind == IoctlReply::Kind::kDone) {
      EXPECT_LE(r.data.size(), out_size);
      std::size_t at = 0;
      for (const CallerSpan& s : out_spans) {
        const std::size_t n = std::min(s.length, r.data.size() - at);
        std::memcpy(reinterpret_cast<void*>(static_cast<std::uintptr_t>(s.address)), r.data.data() + at, n);
        at += n;
      }
    }
    return {r.kind, r.result, r.errnum, round};
  }
  return {IoctlReply::Kind::kError, 0, ELOOP, 8};
}

std::uint64_t ptr(const void* p) {
  return reinterpret_cast<std::uintptr_t>(p);
}

class I2cDevServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    bus_.set_logging(true);
    bus_.attach(0x28, std::make_shared<Bno055Model>(clock(), [] { return ImuMotion{}; }));
    now_ += 2 * kNsPerSecond;  // past the chip's boot
  }
  Clock clock() {
    return [this] { return now_; };
  }
  TimeNs now_ = kNsPerSecond;
  SimI2cBus bus_{clock()};
  I2cDevServer server_{bus_, I2C_FUNC_I2C};
};

TEST_F(I2cDevServerTest, FuncsAreWrittenToTheCallersWord) {
  unsigned long funcs = 0;
  const Outcome o = call(server_, I2C_FUNCS, ptr(&funcs));
  ASSERT_EQ(o.kind, IoctlReply::Kind::kDone);
  EXPECT_EQ(o.result, 0);
  EXPECT_EQ(o.rounds, 2);
  EXPECT_EQ(funcs, static_cast<unsigned long>(I2C_FUNC_I2C));
}

TEST_F(I2cDevServerTest, ACombinedRegisterReadReachesTheChipAsOneTransaction) {
  // As hal::I2cBus builds it: the register address written, then the bytes read after a repeated start.
  std::uint8_t reg = bno055::kChipId;
  std::uint8_t value[2] = {0, 0};
  i2c_msg msgs[2] = {{0x28, 0, 1, &reg}, {0x28, I2C_M_RD, 2, value}};
  i2c_rdwr_ioctl_data data{msgs, 2};
  bus_.clear_log();
  const Outcome o = call(server_, I2C_RDWR, ptr(&data));
  ASSERT_EQ(o.kind, IoctlReply::Kind::kDone) << o.errnum;
  EXPECT_EQ(o.result, 2);  // i2c-dev returns the number of messages
  EXPECT_EQ(o.rounds, 4);  // the argument, the message table, the buffers, the answer
  EXPECT_EQ(value[0], bno055::kChipIdValue);
  const std::vector<I2cTransaction> log = bus_.log();
  ASSERT_EQ(log.size(), 1u);
  EXPECT_EQ(log[0].address, 0x28);
  EXPECT_EQ(log[0].tx, std::vector<std::uint8_t>{bno055::kChipId});
  EXPECT_EQ(log[0].rx_len, 2u);
}

TEST_F(I2cDevServerTest, AWriteAloneCarriesItsBytes) {
  std::uint8_t bytes[2] = {bno055::kPageId, 0};
  i2c_msg msg{0x28, 0, 2, bytes};
  i2c_rdwr_ioctl_data data{&msg, 1};
  bus_.clear_log();
  const Outcome o = call(server_, I2C_RDWR, ptr(&data));
  ASSERT_EQ(o.kind, IoctlReply::Kind::kDone) << o.errnum;
  EXPECT_EQ(o.result, 1);
  ASSERT_EQ(bus_.log().size(), 1u);
  EXPECT_EQ(bus_.log()[0].tx, (std::vector<std::uint8_t>{bno055::kPageId, 0}));
}

TEST_F(I2cDevServerTest, NobodyAtTheAddressIsEnxio) {
  std::uint8_t reg = 0;
  std::uint8_t value = 0;
  i2c_msg msgs[2] = {{0x29, 0, 1, &reg}, {0x29, I2C_M_RD, 1, &value}};
  i2c_rdwr_ioctl_data data{msgs, 2};
  const Outcome o = call(server_, I2C_RDWR, ptr(&data));
  ASSERT_EQ(o.kind, IoctlReply::Kind::kError);
  EXPECT_EQ(o.errnum, ENXIO);
}

TEST_F(I2cDevServerTest, MalformedTransfersAreRefusedAsI2cDevRefusesThem) {
  std::uint8_t buf[16] = {};
  i2c_msg msg{0x28, 0, 1, buf};
  i2c_rdwr_ioctl_data none{&msg, 0};
  EXPECT_EQ(call(server_, I2C_RDWR, ptr(&none)).errnum, EINVAL);
  i2c_rdwr_ioctl_data null_table{nullptr, 1};
  EXPECT_EQ(call(server_, I2C_RDWR, ptr(&null_table)).errnum, EINVAL);
  std::vector<i2c_msg> many(I2C_RDWR_IOCTL_MAX_MSGS + 1, msg);
  i2c_rdwr_ioctl_data too_many{many.data(), static_cast<__u32>(many.size())};
  EXPECT_EQ(call(server_, I2C_RDWR, ptr(&too_many)).errnum, EINVAL);
  i2c_msg long_msg{0x28, 0, 8193, buf};
  i2c_rdwr_ioctl_data too_long{&long_msg, 1};
  EXPECT_EQ(call(server_, I2C_RDWR, ptr(&too_long)).errnum, EINVAL);
  i2c_msg null_buf{0x28, 0, 1, nullptr};
  i2c_rdwr_ioctl_data no_buffer{&null_buf, 1};
  EXPECT_EQ(call(server_, I2C_RDWR, ptr(&no_buffer)).errnum, EFAULT);
}

TEST_F(I2cDevServerTest, ValueIoctlsCheckTheirArgument) {
  EXPECT_EQ(call(server_, I2C_SLAVE, 0x28).kind, IoctlReply::Kind::kDone);
  EXPECT_EQ(server_.address(), 0x28);
  EXPECT_EQ(call(server_, I2C_SLAVE, 0x80).errnum, EINVAL);
  EXPECT_EQ(call(server_, I2C_TIMEOUT, 2).kind, IoctlReply::Kind::kDone);
  EXPECT_EQ(call(server_, I2C_RETRIES, 1).kind, IoctlReply::Kind::kDone);
  EXPECT_EQ(call(server_, I2C_TIMEOUT, 1ull << 40).errnum, EINVAL);
  EXPECT_EQ(call(server_, 0x5401 /* TCGETS */, 0).errnum, ENOTTY);
}

}  // namespace
}  // namespace followd::sim
