// SPDX-License-Identifier: Apache-2.0
// Why a device node did not open, in words a person bringing up the robot can act on: the node is missing
// (and what makes it), permission is denied (and the group that would grant it), the device is busy, or the
// node is not the kind of device it should be.
#pragma once

#include <string>

#include "core/result.hpp"

namespace followd::hal {

enum class DeviceKind { kSerial, kI2c, kVideo };

/// `what` is e.g. "serial port"; `err` the errno of the failed open(). The message names the path and the
/// cause; the code is kNoDevice for a missing or absent device, kBusy for a busy one, kIo otherwise.
[[nodiscard]] Error open_error(DeviceKind kind, const std::string& path, int err);

/// The name of group `gid` from `group_file` (an /etc/group), or its number when it is not listed. Parsed
/// directly: a static binary makes no NSS lookups.
std::string group_name(unsigned gid, const std::string& group_file = "/etc/group");

/// Whether `path` is a character device node (a tty, an i2c-dev or V4L2 node).
bool is_char_device(const std::string& path);

/// Opens `path` as the device's driver would be opened, to learn why it fails (a library may hide errno).
/// Returns 0 when it opens, else the errno.
int probe_open(const std::string& path, int flags);

}  // namespace followd::hal
