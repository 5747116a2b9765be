// SPDX-License-Identifier: Apache-2.0
// A pseudo-terminal pair in raw mode: the simulated device holds the master side, a driver opens the slave.
#pragma once

#include <string>

#include "core/result.hpp"

namespace followd::sim {

/// Thread-compatible.
class Pty {
 public:
  Pty() = default;
  ~Pty() { close(); }
  Pty(const Pty&) = delete;
  Pty& operator=(const Pty&) = delete;

  /// Opens a new pair; when `link` is not empty a symlink there points at the slave side.
  [[nodiscard]] Status open(const std::string& link = "");
  /// Instead of a terminal, one end of a socketpair: bytes cross at once, for the lockstep simulation.
  /// `peer` gets the other end (the caller owns it).
  [[nodiscard]] Status open_socketpair(int& peer);
  void close();
  bool is_open() const { return master_ >= 0; }
  int master_fd() const { return master_; }
  const std::string& slave_path() const { return slave_path_; }
  /// The path a driver should open: the symlink if one was made, else the slave device.
  const std::string& path() const { return link_.empty() ? slave_path_ : link_; }

 private:
  int master_ = -1;
  int slave_hold_ = -1;  // keeps the slave open so the master never sees EIO between driver sessions
  std::string slave_path_;
  std::string link_;
};

}  // namespace followd::sim
