// SPDX-License-Identifier: Apache-2.0
// `followd check-config` and `followd print-config`.
#include <cstdio>

#include "app/cli.hpp"
#include "app/config_load.hpp"
#include "core/config.hpp"
#include "runtime/devices.hpp"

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
  std::string root;  // --root DIR: the config as installed in a staging root (its absolute paths under DIR)
  for (std::size_t i = 0; i < args.rest.size(); ++i) {
    const std::string& w = args.rest[i];
    if (w == "--root" && i + 1 < args.rest.size()) {
      root = args.rest[++i];
      if (root.empty() || root.front() != '/') {
        std::fprintf(stderr, "followd check-config: --root expects an absolute directory, got '%s'\n",
                     root.c_str());
        return kExitUsage;
      }
      continue;
    }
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
  // The files the config names and the daemon reads at start-up: a camera's intrinsics (a real camera has
  // none built in), so that the unit's ExecStartPre and scripts/deploy refuse what the daemon would refuse.
  bool files_ok = true;
  for (const CameraId id : kCameraIds) {
    CameraConfig cam = loader.config().camera(id);
    if (cam.device.is_disabled()) continue;
    if (!root.empty() && cam.camera_info.starts_with("/")) cam.camera_info = root + cam.camera_info;
    if (auto k = runtime::camera_intrinsics(id, cam); !k) {
      std::fprintf(stderr, "%s\n", k.error().message.c_str());
      files_ok = false;
    }
  }
  if (!files_ok) return kExitConfig;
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
