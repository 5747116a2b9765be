// SPDX-License-Identifier: Apache-2.0
// `followd kobuki-sim --link PATH`: the simulated base on a pseudo-terminal, for anything that speaks Kobuki.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "app/cli.hpp"
#include "app/signals.hpp"
#include "sim/kobuki_sim.hpp"

namespace followd::app {

int cmd_kobuki_sim(const Args& args) {
  sim::KobukiSimOptions options;
  for (std::size_t i = 0; i < args.rest.size(); ++i) {
    const std::string& w = args.rest[i];
    if (w == "--link" && i + 1 < args.rest.size()) {
      options.link = args.rest[++i];
    } else if (w == "--slip" && i + 1 < args.rest.size()) {
      char* end = nullptr;
      options.slip_fraction = std::strtod(args.rest[++i].c_str(), &end);
      if (*end != '\0' || !(options.slip_fraction >= 0 && options.slip_fraction < 0.5)) {
        std::fprintf(stderr, "followd kobuki-sim: --slip expects a fraction in [0, 0.5)\n");
        return kExitUsage;
      }
    } else {
      std::fprintf(stderr,
                   "followd kobuki-sim: unexpected argument '%s' (usage: followd kobuki-sim --link PATH)\n",
                   w.c_str());
      return kExitUsage;
    }
  }
  if (options.link.empty()) {
    std::fprintf(stderr, "followd kobuki-sim: --link PATH is required\n");
    return kExitUsage;
  }
  block_termination_signals();
  sim::KobukiSim sim(options);
  if (auto st = sim.open(); !st) {
    std::fprintf(stderr, "followd kobuki-sim: %s\n", st.error().message.c_str());
    return kExitIoErr;
  }
  sim.start();
  std::printf("%s\n", sim.path().c_str());
  std::fflush(stdout);
  const int sig = wait_for_termination_signal(-1);
  sim.stop();
  const sim::KobukiTruth truth = sim.truth();
  std::printf("last command: speed %d mm/s radius %d mm (%llu commands)\n", truth.last_command.speed_mmps,
              truth.last_command.radius_mm, static_cast<unsigned long long>(truth.commands));
  std::fprintf(stderr, "followd kobuki-sim: stopped by signal %d after %llu feedback packets\n", sig,
               static_cast<unsigned long long>(sim.feedback_packets()));
  return kExitOk;
}

}  // namespace followd::app
