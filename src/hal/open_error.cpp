// SPDX-License-Identifier: Apache-2.0
// Device open errors.
#include "hal/open_error.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

namespace followd::hal {
namespace {

const char* kind_name(DeviceKind kind) {
  switch (kind) {
    case DeviceKind::kSerial:
      return "serial port";
    case DeviceKind::kI2c:
      return "I2C bus";
    case DeviceKind::kVideo:
      return "camera";
  }
  return "device";
}

// What usually grants access to each kind of node on Debian (the service's groups, from the unit file).
const char* usual_group(DeviceKind kind) {
  switch (kind) {
    case DeviceKind::kSerial:
      return "dialout";
    case DeviceKind::kI2c:
      return "i2c";
    case DeviceKind::kVideo:
      return "video";
  }
  return "";
}

const char* missing_hint(DeviceKind kind, const std::string& path) {
  if (path.rfind("/dev/kobuki", 0) == 0 || path.rfind("/dev/followd-cam-", 0) == 0) {
    return "a name made by /lib/udev/rules.d/60-followd.rules: is the device plugged in, and does the rule "
           "match it (udevadm info --query=property)?";
  }
  switch (kind) {
    case DeviceKind::kSerial:
      return "is the base's USB cable plugged in? (ls /dev/ttyUSB* /dev/serial/by-id/)";
    case DeviceKind::kI2c:
      return "is the bus enabled and i2c-dev loaded? (modprobe i2c-dev; ls /dev/i2c-*)";
    case DeviceKind::kVideo:
      return "is the camera plugged in? (ls /dev/video* /dev/v4l/by-path/)";
  }
  return "";
}

}  // namespace

std::string group_name(unsigned gid, const std::string& group_file) {
  std::ifstream in(group_file);
  std::string line;
  while (std::getline(in, line)) {
    // name:password:gid:members
    const auto a = line.find(':');
    if (a == std::string::npos) continue;
    const auto b = line.find(':', a + 1);
    if (b == std::string::npos) continue;
    const auto c = line.find(':', b + 1);
    const std::string id = line.substr(b + 1, c == std::string::npos ? std::string::npos : c - b - 1);
    if (id == std::to_string(gid)) return line.substr(0, a);
  }
  return std::to_string(gid);
}

bool is_char_device(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

int probe_open(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return errno;
  ::close(fd);
  return 0;
}

Error open_error(DeviceKind kind, const std::string& path, int err) {
  const std::string head = std::string("cannot open ") + kind_name(kind) + " " + path + ": ";
  struct stat st {};
  const bool exists = ::stat(path.c_str(), &st) == 0;
  switch (err) {
    case ENOENT:
      return make_error(Errc::kNoDevice, head + "no such device node; " + missing_hint(kind, path));
    case EACCES:
    case EPERM: {
      if (!exists) return make_error(Errc::kIo, head + "permission denied on a directory of its path");
      const std::string group = group_name(st.st_gid);
      char mode[8];
      std::snprintf(mode, sizeof mode, "%03o", st.st_mode & 0777);
      std::string msg = head + "permission denied: the node is mode " + mode + ", group " + group +
                        "; add the user to group " + group + " (usermod -aG " + group +
                        " USER, then log in again)";
      if (group != usual_group(kind)) {
        msg += std::string(", or give the node to group ") + usual_group(kind) + " with a udev rule";
      }
      return make_error(Errc::kIo, msg + "; the followd service has the dialout, video and i2c groups");
    }
    case EBUSY:
      return make_error(Errc::kBusy, head +
                                         "the device is busy: another process holds it (is followd.service "
                                         "running? fuser " +
                                         path + ")");
    case ENXIO:
    case ENODEV:
      return make_error(Errc::kNoDevice, head + "the node exists but no device answers (unplugged?)");
    default:
      break;
  }
  std::string msg = head + std::strerror(err);
  if (exists && !is_char_device(path)) msg += " (it is not a character device: the wrong path?)";
  return make_error(Errc::kIo, msg);
}

}  // namespace followd::hal
