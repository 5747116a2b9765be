// SPDX-License-Identifier: Apache-2.0
// `followd replay`: a flight recording through the frame processing, tracker, follower and safety again.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>

#include "app/cli.hpp"
#include "app/config_load.hpp"
#include "app/replay.hpp"
#include "core/atomic_file.hpp"
#include "core/log.hpp"
#include "record/mcap_reader.hpp"

namespace followd::app {

int cmd_replay(const Args& args) {
  ReplayOptions o;
  std::string report_path;
  for (std::size_t i = 0; i < args.rest.size(); ++i) {
    const std::string& w = args.rest[i];
    auto value = [&](const char* name) -> const std::string* {
      if (i + 1 >= args.rest.size()) {
        std::fprintf(stderr, "followd replay: %s needs a value\n", name);
        return nullptr;
      }
      return &args.rest[++i];
    };
    if (w == "--record") {
      const auto* v = value("--record");
      if (!v) return kExitUsage;
      o.out_path = *v;
    } else if (w == "--report") {
      const auto* v = value("--report");
      if (!v) return kExitUsage;
      report_path = *v;
    } else if (w == "--reload-at") {
      const auto* v = value("--reload-at");
      if (!v) return kExitUsage;
      char* end = nullptr;
      o.reload_at_s = std::strtod(v->c_str(), &end);
      if (v->empty() || *end != '\0' || !(o.reload_at_s >= 0 && o.reload_at_s < 1e9)) {
        std::fprintf(stderr, "followd replay: --reload-at expects seconds of the robot's run, got '%s'\n",
                     v->c_str());
        return kExitUsage;
      }
    } else if (w == "--max-lines") {
      const auto* v = value("--max-lines");
      if (!v) return kExitUsage;
      char* end = nullptr;
      const long n = std::strtol(v->c_str(), &end, 10);
      if (v->empty() || *end != '\0' || n < 0 || n > 1000000) {
        std::fprintf(stderr, "followd replay: --max-lines expects a count in [0, 1000000], got '%s'\n",
                     v->c_str());
        return kExitUsage;
      }
      o.max_lines = static_cast<std::size_t>(n);
    } else if (!w.empty() && w[0] == '-') {
      std::fprintf(stderr, "followd replay: unknown option '%s' (see followd replay --help)\n", w.c_str());
      return kExitUsage;
    } else if (o.path.empty()) {
      o.path = w;
    } else {
      std::fprintf(stderr, "followd replay: one recording at a time, got '%s' too\n", w.c_str());
      return kExitUsage;
    }
  }
  if (o.path.empty()) {
    std::fprintf(stderr, "followd replay: which recording? followd replay FILE.mcap\n");
    return kExitUsage;
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(o.path, ec)) {
    std::fprintf(stderr, "followd replay: %s: no such file\n", o.path.c_str());
    return kExitNoInput;
  }
  if (!record::is_mcap_file(o.path)) {
    std::fprintf(stderr, "followd replay: %s: not an MCAP recording\n", o.path.c_str());
    return kExitDataErr;
  }
  if (!o.out_path.empty() && std::filesystem::equivalent(o.path, o.out_path, ec)) {
    std::fprintf(stderr, "followd replay: --record %s would overwrite the recording replayed\n",
                 o.out_path.c_str());
    return kExitUsage;
  }
  // The config: the recording's own (its metadata), or --config FILE instead; --set on top of either. With
  // --reload-at, the recording's own until then and the changed one's tunables from then on.
  std::vector<std::string> recorded_keys;
  if (!args.common.config_given || o.reload_at_s >= 0) {
    auto recorded = record::read_metadata(o.path, "config");
    if (!recorded) {
      std::fprintf(stderr, "followd replay: %s%s\n", recorded.error().message.c_str(),
                   o.reload_at_s >= 0 ? "" : "; give --config FILE");
      return kExitDataErr;
    }
    // Not carried over: the format's version, and the robot's own files (a replay writes none of them, and a
    // path of that machine may not be one here: a simulated run's state directory is relative).
    static const std::set<std::string> kNotCarried = {"version", "state_dir", "status_file", "recorder.dir",
                                                      "metrics.textfile"};
    for (const auto& [key, value] : *recorded) {
      if (!kNotCarried.contains(key)) recorded_keys.push_back(key + "=" + value);
    }
  }
  std::vector<std::string> overrides = args.common.config_given ? std::vector<std::string>{} : recorded_keys;
  overrides.insert(overrides.end(), args.common.overrides.begin(), args.common.overrides.end());
  const ConfigLoader loader =
      args.common.config_given ? load_from_args(args.common) : load_config("", overrides, true);
  if (!report_config_errors(loader)) return kExitConfig;
  Config config = loader.config();
  if (o.reload_at_s >= 0) {
    const ConfigLoader before = load_config("", recorded_keys, true);
    if (!report_config_errors(before)) return kExitConfig;
    for (const KeySpec& k : config_schema()) {
      if (k.tunable || key_value_text(k, before.config()) == key_value_text(k, config)) continue;
      std::fprintf(
          stderr,
          "followd replay: %s is not reloaded by SIGHUP: with --reload-at only the tunables may change\n",
          k.path.c_str());
      return kExitUsage;
    }
    o.reload = tunables_of(config, 1);
    config = before.config();
  }
  (void)log_sink().set_levels(args.common.log_level.empty() ? "*=warn" : args.common.log_level);
  // Each camera's lens as the robot had it (a robot's camera_info file need not be on this machine).
  if (auto lenses = record::read_metadata(o.path, "intrinsics"); lenses) {
    for (const CameraId id : kCameraIds) {
      if (!lenses->contains(std::string(camera_key_name(id)) + ".fx")) continue;
      auto k = perception::intrinsics_from_entries(*lenses, camera_key_name(id));
      if (!k) {
        std::fprintf(stderr, "followd replay: %s: intrinsics: %s\n", o.path.c_str(),
                     k.error().message.c_str());
        return kExitDataErr;
      }
      o.intrinsics[static_cast<std::size_t>(id)] = *k;
    }
  }
  std::printf("replay %s with %s%s\n", o.path.c_str(),
              args.common.config_given ? args.common.config_path.c_str() : "the recording's config",
              args.common.overrides.empty()
                  ? ""
                  : (" and " + std::to_string(args.common.overrides.size()) + " --set").c_str());
  if (o.reload_at_s >= 0) std::printf("the changed tunables taken at %.3f s, as a reload\n", o.reload_at_s);
  std::printf("where the replay differs from the recording (at most %zu lines of each kind):\n", o.max_lines);
  auto figures = replay_recording(config, o, stdout);
  if (!figures) {
    std::fprintf(stderr, "followd replay: %s\n", figures.error().message.c_str());
    return figures.error().code == Errc::kIo ? kExitIoErr : kExitDataErr;
  }
  const ReplayFigures& f = *figures;
  if (!f.read_problem.empty()) {
    std::fprintf(stderr, "followd replay: %s; replayed up to there\n", f.read_problem.c_str());
  }
  std::printf("ticks         %llu, %.2f s to %.2f s of the robot's run\n",
              static_cast<unsigned long long>(f.ticks), f.from_s, f.to_s);
  for (const CameraId id : kCameraIds) {
    const ReplayCamera& c = f.cameras[static_cast<std::size_t>(id)];
    if (c.frames == 0 && c.missing == 0) continue;
    std::printf(
        "%-13s %llu frames replayed (%llu recorded without their image): %llu with detections, %llu "
        "identical, "
        "%llu differ, %llu found only by the robot, %llu only by the replay\n",
        camera_key_name(id), static_cast<unsigned long long>(c.frames),
        static_cast<unsigned long long>(c.missing), static_cast<unsigned long long>(c.detected),
        static_cast<unsigned long long>(c.identical), static_cast<unsigned long long>(c.differ),
        static_cast<unsigned long long>(c.recorded_only), static_cast<unsigned long long>(c.replayed_only));
  }
  std::printf(
      "observations  %llu applied by the robot's ticks, %llu by the replay's (%llu of them as recorded: "
      "their frames are not in the recording)\n",
      static_cast<unsigned long long>(f.recorded_observations),
      static_cast<unsigned long long>(f.replayed_observations), static_cast<unsigned long long>(f.stand_ins));
  std::printf("commands      %llu of %llu within %.0e (largest difference %.3g m/s, %.3g rad/s)",
              static_cast<unsigned long long>(f.commands_equal), static_cast<unsigned long long>(f.ticks),
              o.tolerance, f.max_dv_mps, f.max_dw_radps);
  if (f.first_difference_s >= 0) std::printf("; first difference at %.3f s", f.first_difference_s);
  std::printf("\nstates        %llu ticks differ; robot:", static_cast<unsigned long long>(f.states_differ));
  for (const auto& [name, n] : f.recorded_states)
    std::printf(" %s %llu", name.c_str(), static_cast<unsigned long long>(n));
  std::printf("; replay:");
  for (const auto& [name, n] : f.replayed_states)
    std::printf(" %s %llu", name.c_str(), static_cast<unsigned long long>(n));
  std::printf("\n");
  const ReplayMeasures &a = f.recorded, &b = f.replayed;
  std::printf(
      "measures      robot -> replay: an estimate in %.3f -> %.3f of the ticks, searching or lost %.2f -> "
      "%.2f s, "
      "follow/hold switches %u -> %u, identity switches %llu -> %llu, largest command %.3f -> %.3f m/s, "
      "%.3f -> %.3f rad/s\n",
      a.tracked, b.tracked, a.lost_s, b.lost_s, a.follow_hold_changes, b.follow_hold_changes,
      static_cast<unsigned long long>(a.identity_switches),
      static_cast<unsigned long long>(b.identity_switches), a.max_v_mps, b.max_v_mps, a.max_w_radps,
      b.max_w_radps);
  if (!o.out_path.empty())
    std::printf("recording     %s (/follow replayed beside /recorded/follow, /replay/diff)\n",
                o.out_path.c_str());
  if (!report_path.empty()) {
    if (auto st = write_file_atomically(report_path, replay_json(f, o)); !st) {
      std::fprintf(stderr, "followd replay: %s\n", st.error().message.c_str());
      return kExitIoErr;
    }
    std::printf("report        %s\n", report_path.c_str());
  }
  return kExitOk;
}

}  // namespace followd::app
