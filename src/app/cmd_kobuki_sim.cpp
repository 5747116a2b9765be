// SPDX-License-Identifier: Apache-2.0
// `followd kobuki-sim --link PATH [--status FILE]`: the simulated base on a pseudo-terminal, for anything
// that speaks Kobuki. With --status, what it received is written to FILE ten times a second (JSON, replaced
// atomically): the command count, the last Base Control command and its age, the feedback packets sent.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "app/cli.hpp"
#include "app/signals.hpp"
#include "core/atomic_file.hpp"
#include "core/json.hpp"
#include "sim/kobuki_sim.hpp"

namespace followd::app {

namespace {

std::string status_json(const sim::KobukiSim& sim) {
  const sim::KobukiTruth t = sim.truth();
  JsonWriter j;
  j.begin_object().field("commands", t.commands);
  j.field("speed_mmps", static_cast<int>(t.last_command.speed_mmps));
  j.field("radius_mm", static_cast<int>(t.last_command.radius_mm));
  j.key("last_command_age_s")
      .fixed(t.commands == 0 ? -1.0 : ns_to_s(monotonic_now_ns() - t.last_command_ns), 3);
  j.field("feedback_packets", sim.feedback_packets());
  j.key("x_m").fixed(t.pose.x_m, 4).key("y_m").fixed(t.pose.y_m, 4);
  j.key("v_mps").fixed(t.v_mps, 4).key("w_radps").fixed(t.w_radps, 4).end_object();
  return j.take() + "\n";
}

}  // namespace

int cmd_kobuki_sim(const Args& args) {
  sim::KobukiSimOptions options;
  std::string status_file;
  for (std::size_t i = 0; i < args.rest.size(); ++i) {
    const std::string& w = args.rest[i];
    if (w == "--link" && i + 1 < args.rest.size()) {
      options.link = args.rest[++i];
    } else if (w == "--status" && i + 1 < args.rest.size()) {
      status_file = args.rest[++i];
    } else if (w == "--slip" && i + 1 < args.rest.size()) {
      char* end = nullptr;
      options.slip_fraction = std::strtod(args.rest[++i].c_str(), &end);
      if (*end != '\0' || !(options.slip_fraction >= 0 && options.slip_fraction < 0.5)) {
        std::fprintf(stderr, "followd kobuki-sim: --slip expects a fraction in [0, 0.5)\n");
        return kExitUsage;
      }
    } else {
      std::fprintf(stderr,
                   "followd kobuki-sim: unexpected argument '%s' (usage: followd kobuki-sim --link PATH "
                   "[--status FILE] [--slip F])\n",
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
  int sig = 0;
  while (sig == 0) {
    if (!status_file.empty()) {
      if (auto st = write_file_atomically(status_file, status_json(sim)); !st) {
        std::fprintf(stderr, "followd kobuki-sim: --status: %s\n", st.error().message.c_str());
        sim.stop();
        return kExitIoErr;
      }
    }
    sig = wait_for_termination_signal(status_file.empty() ? -1 : 100);
  }
  sim.stop();
  const sim::KobukiTruth truth = sim.truth();
  std::printf("last command: speed %d mm/s radius %d mm (%llu commands)\n", truth.last_command.speed_mmps,
              truth.last_command.radius_mm, static_cast<unsigned long long>(truth.commands));
  std::fprintf(stderr, "followd kobuki-sim: stopped by signal %d after %llu feedback packets\n", sig,
               static_cast<unsigned long long>(sim.feedback_packets()));
  return kExitOk;
}

}  // namespace followd::app
