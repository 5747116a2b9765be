// SPDX-License-Identifier: Apache-2.0
// A raw pseudo-terminal pair for simulated serial devices.
#include "sim/pty.hpp"

#include <fcntl.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace followd::sim {

Status Pty::open(const std::string& link) {
  close();
  master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (master_ < 0) return make_error(Errc::kIo, std::string("posix_openpt: ") + std::strerror(errno));
  if (::grantpt(master_) != 0 || ::unlockpt(master_) != 0) {
    const Error e = make_error(Errc::kIo, std::string("grantpt/unlockpt: ") + std::strerror(errno));
    close();
    return e;
  }
  char name[128];
  if (::ptsname_r(master_, name, sizeof name) != 0) {
    const Error e = make_error(Errc::kIo, std::string("ptsname: ") + std::strerror(errno));
    close();
    return e;
  }
  slave_path_ = name;
  slave_hold_ = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (slave_hold_ < 0) {
    const Error e = make_error(Errc::kIo, "open " + slave_path_ + ": " + std::strerror(errno));
    close();
    return e;
  }
  termios tio{};
  ::tcgetattr(slave_hold_, &tio);
  ::cfmakeraw(&tio);
  ::cfsetspeed(&tio, B115200);
  ::tcsetattr(slave_hold_, TCSANOW, &tio);
  if (!link.empty()) {
    const std::string tmp = link + ".tmp";
    ::unlink(tmp.c_str());
    if (::symlink(name, tmp.c_str()) != 0 || ::rename(tmp.c_str(), link.c_str()) != 0) {
      const Error e =
          make_error(Errc::kIo, "cannot link " + link + " to " + slave_path_ + ": " + std::strerror(errno));
      close();
      return e;
    }
    link_ = link;
  }
  return {};
}

Status Pty::open_socketpair(int& peer) {
  close();
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
    return make_error(Errc::kIo, std::string("socketpair: ") + std::strerror(errno));
  // The simulator's side never blocks, as with the terminal's master.
  ::fcntl(sv[0], F_SETFL, ::fcntl(sv[0], F_GETFL) | O_NONBLOCK);
  master_ = sv[0];
  peer = sv[1];
  slave_path_ = "socketpair";
  return {};
}

void Pty::close() {
  if (slave_hold_ >= 0) ::close(slave_hold_);
  if (master_ >= 0) ::close(master_);
  slave_hold_ = master_ = -1;
  if (!link_.empty()) ::unlink(link_.c_str());
  link_.clear();
}

}  // namespace followd::sim
