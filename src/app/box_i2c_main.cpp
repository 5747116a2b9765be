// SPDX-License-Identifier: Apache-2.0
// `followd-box-i2c`: the BNO055 and LIDAR-Lite v3HP register models on an I2C bus character device served in
// user space (CUSE, libfuse3), answering i2c-dev's ioctls and read/write as the kernel's i2c-dev does. It is
// the box's I2C hardware (scripts/box): the QEMU machine the box boots has no I2C controller, and Debian's
// kernel has no i2c-stub. Registered on the i2c-dev major with the name "i2c", so that /proc/devices lists it
// as the kernel's i2c-dev would and a unit's DeviceAllow=char-i2c is what admits it.
//
// Usage: followd-box-i2c [--name NAME] [--major N] [--minor N] [--bno055 ADDR] [--lidar ADDR] [--range-m M]
#define FUSE_USE_VERSION 31
#include <cuse_lowlevel.h>
#include <linux/i2c.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "runtime/sd_notify.hpp"
#include "sim/i2c_dev_server.hpp"
#include "sim/i2c_sim.hpp"

namespace {

using followd::sim::CallerSpan;
using followd::sim::I2cDevServer;
using followd::sim::IoctlReply;

struct Box {
  std::unique_ptr<followd::sim::SimI2cBus> bus;
  std::map<std::uint64_t, std::unique_ptr<I2cDevServer>> files;
  std::uint64_t next_file = 1;
  std::string name;
};

Box& box_of(fuse_req_t req) {
  return *static_cast<Box*>(fuse_req_userdata(req));
}

I2cDevServer* server_of(fuse_req_t req, fuse_file_info* fi) {
  Box& box = box_of(req);
  const auto it = box.files.find(fi->fh);
  return it == box.files.end() ? nullptr : it->second.get();
}

void box_open(fuse_req_t req, fuse_file_info* fi) {
  Box& box = box_of(req);
  fi->fh = box.next_file++;
  fi->direct_io = 1;
  fi->nonseekable = 1;
  box.files.emplace(fi->fh, std::make_unique<I2cDevServer>(*box.bus, I2C_FUNC_I2C));
  fuse_reply_open(req, fi);
}

void box_release(fuse_req_t req, fuse_file_info* fi) {
  box_of(req).files.erase(fi->fh);
  fuse_reply_err(req, 0);
}

// read() and write() on i2c-dev: one plain message to the I2C_SLAVE address.
void box_read(fuse_req_t req, size_t size, off_t /*off*/, fuse_file_info* fi) {
  I2cDevServer* s = server_of(req, fi);
  if (s == nullptr) return void(fuse_reply_err(req, EBADF));
  if (size > 8192) size = 8192;
  std::vector<std::uint8_t> rx(size);
  if (auto st = box_of(req).bus->transfer(static_cast<std::uint8_t>(s->address()), {}, rx); !st)
    return void(fuse_reply_err(req, followd::sim::i2c_errno(st.error().code)));
  fuse_reply_buf(req, reinterpret_cast<const char*>(rx.data()), rx.size());
}

void box_write(fuse_req_t req, const char* buf, size_t size, off_t /*off*/, fuse_file_info* fi) {
  I2cDevServer* s = server_of(req, fi);
  if (s == nullptr) return void(fuse_reply_err(req, EBADF));
  if (size > 8192) return void(fuse_reply_err(req, EINVAL));
  const std::span<const std::uint8_t> tx(reinterpret_cast<const std::uint8_t*>(buf), size);
  if (auto st = box_of(req).bus->transfer(static_cast<std::uint8_t>(s->address()), tx, {}); !st)
    return void(fuse_reply_err(req, followd::sim::i2c_errno(st.error().code)));
  fuse_reply_write(req, size);
}

void box_ioctl(fuse_req_t req, int cmd, void* arg, fuse_file_info* fi, unsigned int flags, const void* in_buf,
               size_t in_bufsz, size_t out_bufsz) {
  I2cDevServer* s = server_of(req, fi);
  if (s == nullptr) return void(fuse_reply_err(req, EBADF));
  if ((flags & FUSE_IOCTL_COMPAT) != 0) return void(fuse_reply_err(req, ENOSYS));
  const IoctlReply r = s->ioctl(static_cast<unsigned int>(cmd), reinterpret_cast<std::uintptr_t>(arg),
                                {static_cast<const std::uint8_t*>(in_buf), in_bufsz}, out_bufsz);
  switch (r.kind) {
    case IoctlReply::Kind::kRetry: {
      auto iov = [](const std::vector<CallerSpan>& spans) {
        std::vector<iovec> v;
        for (const CallerSpan& c : spans)
          v.push_back({reinterpret_cast<void*>(static_cast<std::uintptr_t>(c.address)), c.length});
        return v;
      };
      const std::vector<iovec> in = iov(r.in), out = iov(r.out);
      fuse_reply_ioctl_retry(req, in.data(), in.size(), out.data(), out.size());
      return;
    }
    case IoctlReply::Kind::kDone:
      fuse_reply_ioctl(req, r.result, r.data.data(), r.data.size());
      return;
    case IoctlReply::Kind::kError:
      fuse_reply_err(req, r.errnum);
      return;
  }
}

void box_init_done(void* userdata) {
  const Box& box = *static_cast<const Box*>(userdata);
  std::fprintf(stderr, "followd-box-i2c: /dev/%s is up (BNO055 and LIDAR-Lite models)\n", box.name.c_str());
  (void)followd::runtime::Notifier().notify("READY=1\nSTATUS=serving /dev/" + box.name);
}

bool parse_uint(const char* s, unsigned long max, unsigned long& out) {
  char* end = nullptr;
  errno = 0;
  const unsigned long v = std::strtoul(s, &end, 0);
  if (errno != 0 || end == s || *end != '\0' || v > max) return false;
  out = v;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string name = "i2c";
  unsigned long major = 89, minor = 1, bno055 = 0x28, lidar = 0x62;
  double range_m = 3.0;
  for (int i = 1; i < argc; ++i) {
    const std::string w = argv[i];
    const bool has_value = i + 1 < argc;
    bool ok = has_value;
    if (w == "--name" && has_value) {
      name = argv[++i];
      ok = !name.empty() && name.find('/') == std::string::npos;
    } else if (w == "--major" && has_value) {
      ok = parse_uint(argv[++i], 4095, major);
    } else if (w == "--minor" && has_value) {
      ok = parse_uint(argv[++i], 1048575, minor);
    } else if (w == "--bno055" && has_value) {
      ok = parse_uint(argv[++i], 0x7f, bno055);
    } else if (w == "--lidar" && has_value) {
      ok = parse_uint(argv[++i], 0x7f, lidar);
    } else if (w == "--range-m" && has_value) {
      char* end = nullptr;
      range_m = std::strtod(argv[++i], &end);
      ok = *end == '\0' && range_m >= 0.05 && range_m <= 40;
    } else {
      std::fprintf(
          stderr,
          "followd-box-i2c: unexpected argument '%s' (usage: followd-box-i2c [--name NAME] [--major N] "
          "[--minor N] [--bno055 ADDR] [--lidar ADDR] [--range-m M])\n",
          w.c_str());
      return 64;
    }
    if (!ok) {
      std::fprintf(stderr, "followd-box-i2c: bad value for %s\n", w.c_str());
      return 64;
    }
  }

  Box box;
  box.name = name;
  const followd::sim::Clock clock = [] { return followd::monotonic_now_ns(); };
  box.bus = std::make_unique<followd::sim::SimI2cBus>(clock);
  box.bus->set_logging(false);
  box.bus->attach(static_cast<std::uint8_t>(bno055), std::make_shared<followd::sim::Bno055Model>(
                                                         clock, [] { return followd::sim::ImuMotion{}; }));
  box.bus->attach(static_cast<std::uint8_t>(lidar),
                  std::make_shared<followd::sim::LidarLiteModel>([range_m] { return range_m; }));

  const std::string devname = "DEVNAME=" + name;
  const char* dev_info[] = {devname.c_str()};
  cuse_info ci{};
  ci.dev_major = static_cast<unsigned>(major);
  ci.dev_minor = static_cast<unsigned>(minor);
  ci.dev_info_argc = 1;
  ci.dev_info_argv = dev_info;
  ci.flags = CUSE_UNRESTRICTED_IOCTL;

  cuse_lowlevel_ops ops{};
  ops.init_done = box_init_done;
  ops.open = box_open;
  ops.release = box_release;
  ops.read = box_read;
  ops.write = box_write;
  ops.ioctl = box_ioctl;

  char prog[] = "followd-box-i2c", fg[] = "-f", single[] = "-s";
  char* fuse_argv[] = {prog, fg, single, nullptr};
  return cuse_lowlevel_main(3, fuse_argv, &ci, &ops, &box);
}
