// SPDX-License-Identifier: Apache-2.0
// CPU time of each of the process's threads by name, from /proc/self/task: what each followd thread costs.
#pragma once

#include <string>
#include <vector>

namespace followd {

struct ThreadCpu {
  std::string name;
  double cpu_s = 0;
};

std::vector<ThreadCpu> thread_cpu_times();

}  // namespace followd
