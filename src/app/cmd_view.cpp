// SPDX-License-Identifier: Apache-2.0
// `followd view`: both cameras and what the detector sees in them, in a browser.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "app/cli.hpp"
#include "app/config_load.hpp"
#include "app/daemon.hpp"
#include "app/signals.hpp"
#include "app/view.hpp"
#include "core/log.hpp"

namespace followd::app {

int cmd_view(const Args& args) {
  ViewOptions options;
  std::string scenario_name = "patrol";
  double duration_s = -1;
  for (std::size_t i = 0; i < args.rest.size(); ++i) {
    const std::string& w = args.rest[i];
    const bool has_value = i + 1 < args.rest.size();
    if (w == "--bind" && has_value) {
      if (auto st = parse_bind(args.rest[++i], options); !st) {
        std::fprintf(stderr, "followd view: %s\n", st.error().message.c_str());
        return kExitUsage;
      }
    } else if (w == "--scenario" && has_value) {
      scenario_name = args.rest[++i];
    } else if (w == "--duration" && has_value) {
      char* end = nullptr;
      duration_s = std::strtod(args.rest[++i].c_str(), &end);
      if (*end != '\0' || !(duration_s > 0)) {
        std::fprintf(stderr, "followd view: --duration expects seconds > 0\n");
        return kExitUsage;
      }
    } else {
      std::fprintf(stderr, "followd view: unexpected argument '%s' (see followd view --help)\n", w.c_str());
      return kExitUsage;
    }
  }
  const ConfigLoader loader = load_from_args(args.common);
  if (!report_config_errors(loader)) return kExitConfig;
  const Config& config = loader.config();
  (void)log_sink().set_levels(args.common.log_level.empty() ? config.log_level : args.common.log_level);
  auto made = tool_devices(config, scenario_name);
  if (!made) {
    std::fprintf(stderr, "followd view: %s\n", made.error().message.c_str());
    return kExitNoInput;
  }
  std::unique_ptr<runtime::DeviceFactory> devices = std::move(*made);
  block_termination_signals();
  const TimeNs until = duration_s > 0 ? monotonic_now_ns() + s_to_ns(duration_s) : 0;
  const Status st = run_view(
      config, *devices, options,
      [](const std::string& url) {
        std::printf("followd view: serving %s (Ctrl-C to stop)\n", url.c_str());
        std::fflush(stdout);
      },
      [until] {
        const int sig = wait_for_termination_signal(0);
        return sig == SIGINT || sig == SIGTERM || (until != 0 && monotonic_now_ns() >= until);
      });
  if (!st) {
    std::fprintf(stderr, "followd view: %s\n", st.error().message.c_str());
    return st.error().code == Errc::kConfig ? kExitConfig : kExitUnavailable;
  }
  return kExitOk;
}

}  // namespace followd::app
