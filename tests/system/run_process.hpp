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
