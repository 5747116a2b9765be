// SPDX-License-Identifier: Apache-2.0
// `followd check-config` and `followd print-config`.
#include <cstdio>

#include "app/cli.hpp"
#include "app/config_load.hpp"
#include "core/config.hpp"

namespace followd::app {

ConfigLoader load_from_args(const CommonOptions& common) {
  const std::string path = common.config_given ? common.config_path : kDefaultConfigPath;
  return load_config(path, common.overrides, !common.config_given);
}

bool report_config_errors(const ConfigLoader& loader) {
  for (const ConfigError& e : loader.errors()) std::fprintf(stderr, "%s\n", e.to_string().c_str());
  return loader.ok();
}

int cmd_check_config(const Args& args) {
  CommonOptions common = args.common;
  for (const std::string& w : args.rest) {
    if (w.starts_with("-")) {
      std::fprintf(stderr, "followd check-config: unknown option '%s'\n", w.c_str());
      return kExitUsage;
    }
    if (common.config_given) {
      std::fprintf(stderr, "followd check-config: only one FILE may be given\n");
      return kExitUsage;
    }
    common.config_path = w;
    common.config_given = true;
  }
  const ConfigLoader loader = load_from_args(common);
  if (!report_config_errors(loader)) return kExitConfig;
  std::printf("%s: ok\n", common.config_given ? common.config_path.c_str() : "built-in defaults");
  return kExitOk;
}

int cmd_print_config(const Args& args) {
  bool annotated = false;
  bool defaults = false;
  for (const std::string& w : args.rest) {
    if (w == "--annotated") {
      annotated = true;
    } else if (w == "--defaults") {
      defaults = true;
    } else {
      std::fprintf(stderr, "followd print-config: unknown argument '%s'\n", w.c_str());
      return kExitUsage;
    }
  }
  const ConfigLoader loader =
      defaults ? load_config("", args.common.overrides, true) : load_from_args(args.common);
  if (!report_config_errors(loader)) return kExitConfig;
  if (annotated) {
    std::printf(
        "# followd configuration: every key with its doc, unit, range and default.\n"
        "# Layering: built-in defaults < this file < FILE.d/*.yaml (name order) < --set key.path=value.\n"
        "# Device keys take a device path, 'sim' (the simulated device) or 'disabled' (optional sensors).\n"
        "# Keys marked 'reloaded by SIGHUP' take effect on systemctl reload followd; the others at a "
        "restart.\n");
  }
  std::fputs(config_to_yaml(loader.config(), annotated).c_str(), stdout);
  return kExitOk;
}

}  // namespace followd::app
