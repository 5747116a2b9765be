// SPDX-License-Identifier: Apache-2.0
// The followd command line: global options, subcommands and sysexits exit codes.
#pragma once

#include <string>
#include <vector>

namespace followd::app {

// sysexits(3)
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 64;
constexpr int kExitDataErr = 65;
constexpr int kExitNoInput = 66;
constexpr int kExitUnavailable = 69;
constexpr int kExitSoftware = 70;
constexpr int kExitIoErr = 74;
constexpr int kExitConfig = 78;

constexpr const char* kDefaultConfigPath = "/etc/followd/followd.yaml";

/// Options shared by the subcommands that load a config.
struct CommonOptions {
  std::string config_path;  // empty: the default path, optional
  bool config_given = false;
  std::vector<std::string> overrides;
  std::string log_level;
};

/// Arguments left for a subcommand after the common options were taken out.
struct Args {
  std::string command;
  std::vector<std::string> rest;
  CommonOptions common;
};

int run_main(int argc, char** argv);

int cmd_check_config(const Args& args);
int cmd_print_config(const Args& args);
int cmd_kobuki_sim(const Args& args);
int cmd_run(const Args& args);
int cmd_sim(const Args& args);
int cmd_calibrate(const Args& args);
int cmd_detect(const Args& args);
int cmd_plot(const Args& args);
int cmd_doctor(const Args& args);
int cmd_mark(const Args& args);
int cmd_replay(const Args& args);
int cmd_view(const Args& args);
void print_version();

}  // namespace followd::app
