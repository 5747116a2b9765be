// SPDX-License-Identifier: Apache-2.0
// `followd run`: the daemon.
#include <cstdio>
#include <cstdlib>

#include "app/cli.hpp"
#include "app/config_load.hpp"
#include "app/daemon.hpp"
#include "app/signals.hpp"

namespace followd::app {

int cmd_run(const Args& args) {
  DaemonOptions options;
  options.common = args.common;
  double duration_s = -1;
  for (std::size_t i = 0; i < args.rest.size(); ++i) {
    const std::string& w = args.rest[i];
    const bool has_value = i + 1 < args.rest.size();
    if (w == "--status-file" && has_value) {
      options.status_file = args.rest[++i];
    } else if (w == "--scenario" && has_value) {
      options.scenario = args.rest[++i];
    } else if (w == "--duration" && has_value) {
      char* end = nullptr;
      duration_s = std::strtod(args.rest[++i].c_str(), &end);
      if (*end != '\0' || !(duration_s > 0)) {
        std::fprintf(stderr, "followd run: --duration expects seconds > 0\n");
        return kExitUsage;
      }
    } else {
      std::fprintf(stderr, "followd run: unexpected argument '%s' (see followd run --help)\n", w.c_str());
      return kExitUsage;
    }
  }
  const ConfigLoader loader = load_from_args(options.common);
  if (!report_config_errors(loader)) return kExitConfig;
  if (loader.files().empty()) {
    std::fprintf(stderr,
                 "followd: no config file at %s: running on the built-in defaults (every device simulated)\n",
                 kDefaultConfigPath);
  }
  block_termination_signals();
  Daemon daemon(loader.config(), options);
  if (const int rc = daemon.start(); rc != kExitOk) {
    daemon.stop();
    return rc;
  }
  daemon.wait(duration_s);
  daemon.stop();
  return kExitOk;
}

}  // namespace followd::app
