// SPDX-License-Identifier: Apache-2.0
// `followd mark`: an operator's mark for the running daemon's flight recorder (SIGUSR1 to it).
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "app/cli.hpp"
#include "app/config_load.hpp"
#include "core/atomic_file.hpp"

namespace followd::app {

int cmd_mark(const Args& args) {
  long pid = 0;
  for (std::size_t i = 0; i < args.rest.size(); ++i) {
    const std::string& w = args.rest[i];
    if (w == "--pid" && i + 1 < args.rest.size()) {
      const std::string& v = args.rest[++i];
      char* end = nullptr;
      pid = std::strtol(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || pid <= 1) {
        std::fprintf(stderr, "followd mark: --pid expects the daemon's process id, got '%s'\n", v.c_str());
        return kExitUsage;
      }
    } else {
      std::fprintf(stderr, "followd mark: unexpected argument '%s' (see followd mark --help)\n", w.c_str());
      return kExitUsage;
    }
  }
  if (pid == 0) {
    // The running daemon names itself in its status file.
    const ConfigLoader loader = load_from_args(args.common);
    if (!report_config_errors(loader)) return kExitConfig;
    const std::string& path = loader.config().status_file;
    if (path.empty()) {
      std::fprintf(stderr, "followd mark: the config has no status_file to find the daemon by; give --pid\n");
      return kExitUsage;
    }
    const Result<std::string> text = read_file(path);
    if (!text) {
      std::fprintf(stderr, "followd mark: %s: is followd running?\n", text.error().message.c_str());
      return kExitUnavailable;
    }
    try {
      const YAML::Node status = YAML::Load(*text);
      if (status["pid"]) pid = status["pid"].as<long>();
    } catch (const YAML::Exception&) {
    }
    if (pid <= 1) {
      std::fprintf(stderr, "followd mark: %s names no daemon process (no \"pid\")\n", path.c_str());
      return kExitUnavailable;
    }
  }
  if (::kill(static_cast<pid_t>(pid), SIGUSR1) != 0) {
    std::fprintf(stderr, "followd mark: cannot signal process %ld: %s\n", pid, std::strerror(errno));
    return kExitUnavailable;
  }
  std::printf("marked: process %ld records the seconds around now (recorder.mode events or continuous)\n",
              pid);
  return kExitOk;
}

}  // namespace followd::app
