// SPDX-License-Identifier: Apache-2.0
// A device that does not open says why: a missing node and what makes it, permission and the group that
// grants it, a busy device, a node that is no device of that kind. Through the real Linux seams (LibSerial,
// i2c-dev).
#include "hal/open_error.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>

#include "hal/i2c_bus.hpp"
#include "hal/serial_link.hpp"

namespace followd::hal {
namespace {

namespace fs = std::filesystem;

TEST(OpenError, AMissingNodeSaysSoAndWhatMakesIt) {
  auto link = make_libserial_link();
  const Status st = link->open("/dev/kobuki-not-here");
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().code, Errc::kNoDevice);
  EXPECT_NE(st.error().message.find("cannot open serial port /dev/kobuki-not-here: no such device node"),
            std::string::npos)
      << st.error().message;
  EXPECT_NE(st.error().message.find("60-followd.rules"), std::string::npos) << st.error().message;
  EXPECT_EQ(st.error().message.find("Bad file descriptor"), std::string::npos) << st.error().message;
  auto bus = open_linux_i2c("/dev/i2c-97", kNsPerSecond);
  ASSERT_FALSE(bus);
  EXPECT_EQ(bus.error().code, Errc::kNoDevice);
  EXPECT_NE(
      bus.error().message.find("cannot open I2C bus /dev/i2c-97: no such device node; is the bus enabled"),
      std::string::npos)
      << bus.error().message;
}

TEST(OpenError, PermissionNamesTheNodesGroup) {
  const fs::path dir = fs::temp_directory_path() / ("followd-open-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "group") << "root:x:0:\ndialout:x:20:pi\nvideo:x:44:\n";
  EXPECT_EQ(group_name(20, (dir / "group").string()), "dialout");
  EXPECT_EQ(group_name(44, (dir / "group").string()), "video");
  EXPECT_EQ(group_name(4242, (dir / "group").string()), "4242");
  // A node of group 0 (root): the message names it, and the group that would usually grant a camera.
  const fs::path node = dir / "video9";
  std::ofstream(node) << "";
  ASSERT_EQ(::chmod(node.c_str(), 0600), 0);
  struct stat st {};
  ASSERT_EQ(::stat(node.c_str(), &st), 0);
  const std::string group = group_name(st.st_gid);
  const Error e = open_error(DeviceKind::kVideo, node.string(), EACCES);
  EXPECT_NE(e.message.find("permission denied: the node is mode 600, group " + group), std::string::npos)
      << e.message;
  EXPECT_NE(e.message.find("usermod -aG " + group), std::string::npos) << e.message;
  if (group != "video") {
    EXPECT_NE(e.message.find("or give the node to group video with a udev rule"), std::string::npos)
        << e.message;
  }
  fs::remove_all(dir);
}

TEST(OpenError, BusyAndWrongKindsOfNode) {
  const Error busy = open_error(DeviceKind::kVideo, "/dev/video0", EBUSY);
  EXPECT_EQ(busy.code, Errc::kBusy);
  EXPECT_NE(busy.message.find("another process holds it (is followd.service running?"), std::string::npos);
  const Error gone = open_error(DeviceKind::kSerial, "/dev/ttyUSB0", ENXIO);
  EXPECT_EQ(gone.code, Errc::kNoDevice);
  // A regular file is no serial port and no I2C adapter.
  const fs::path file = fs::temp_directory_path() / ("followd-notatty-" + std::to_string(::getpid()));
  std::ofstream(file) << "x";
  auto link = make_libserial_link();
  const Status st = link->open(file.string());
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("not a character device"), std::string::npos) << st.error().message;
  auto bus = open_linux_i2c(file.string(), kNsPerSecond);
  ASSERT_FALSE(bus);
  EXPECT_NE(bus.error().message.find("is not an I2C adapter"), std::string::npos) << bus.error().message;
  fs::remove(file);
}

}  // namespace
}  // namespace followd::hal
