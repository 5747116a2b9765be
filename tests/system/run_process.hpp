// SPDX-License-Identifier: Apache-2.0
// Runs the built followd binary as a black box and captures what it prints.
#pragma once

#include <string>
#include <vector>

namespace followd::test {

struct ProcessResult {
  int exit_code = -1;  // -1: killed by a signal or timed out
  std::string out, err;
};

/// Runs FOLLOWD_BINARY with `args`; kills it after `timeout_s`.
ProcessResult run_followd(const std::vector<std::string>& args, double timeout_s = 30.0);

}  // namespace followd::test

namespace followd::test {

/// A followd process running in the background, its output going to files.
class Background {
 public:
  Background(const std::vector<std::string>& args, const std::vector<std::string>& env = {});
  ~Background();
  int pid() const { return pid_; }
  void signal(int sig) const;
  /// Waits up to `timeout_s` for the exit; returns the exit code, or -1 (then it is killed).
  int wait(double timeout_s);
  std::string out() const;
  std::string err() const;
  /// Waits until stdout has a complete first line and returns it.
  std::string first_line(double timeout_s) const;

 private:
  int pid_ = -1;
  std::string out_path_, err_path_;
  bool reaped_ = false;
};

/// One HTTP request to 127.0.0.1:`port` as written; the whole response (headers and body), empty when the
/// connection fails. Waits at most 5 s for each read.
std::string http_raw(int port, const std::string& request);
/// GET `path`, Connection: close.
std::string http_get(int port, const std::string& path);

}  // namespace followd::test
