// SPDX-License-Identifier: Apache-2.0
// `followd doctor`: what each device the config names answers.
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "app/cli.hpp"
#include "app/config_load.hpp"
#include "app/daemon.hpp"
#include "app/doctor.hpp"
#include "core/log.hpp"

namespace followd::app {

int cmd_doctor(const Args& args) {
  DoctorOptions options;
  bool json = false;
  std::string scenario_name = "patrol";
  for (std::size_t i = 0; i < args.rest.size(); ++i) {
    const std::string& w = args.rest[i];
    const bool has_value = i + 1 < args.rest.size();
    if (w == "--json") {
      json = true;
    } else if (w == "--seconds" && has_value) {
      char* end = nullptr;
      options.sample_s = std::strtod(args.rest[++i].c_str(), &end);
      if (*end != '\0' || !(options.sample_s >= 0.1 && options.sample_s <= 60)) {
        std::fprintf(stderr, "followd doctor: --seconds expects a number of seconds from 0.1 to 60\n");
        return kExitUsage;
      }
    } else if (w == "--scenario" && has_value) {
      scenario_name = args.rest[++i];
    } else {
      std::fprintf(stderr, "followd doctor: unexpected argument '%s' (see followd doctor --help)\n",
                   w.c_str());
      return kExitUsage;
    }
  }
  const ConfigLoader loader = load_from_args(args.common);
  if (!report_config_errors(loader)) {
    std::printf("fail  config  the configuration is invalid (the errors above); nothing else was checked\n");
    return kExitConfig;
  }
  const Config& config = loader.config();
  // The drivers' own log lines (a failing device logs why) go to stderr at warn unless asked otherwise.
  (void)log_sink().set_levels(args.common.log_level.empty() ? "*=warn" : args.common.log_level);
  auto made = tool_devices(config, scenario_name);
  if (!made) {
    std::fprintf(stderr, "followd doctor: %s\n", made.error().message.c_str());
    return kExitNoInput;
  }
  std::unique_ptr<runtime::DeviceFactory> devices = std::move(*made);
  const DoctorReport report = run_doctor(config, loader.files(), *devices, options);
  const std::string out = json ? report.json() : report.text();
  std::fwrite(out.data(), 1, out.size(), stdout);
  return report.ok() ? kExitOk : kExitFailure;
}

}  // namespace followd::app
