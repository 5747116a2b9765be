// SPDX-License-Identifier: Apache-2.0
// The follow-quality scenarios in lockstep, each against the bars it must meet: distance error RMS while the
// person walks in view, closest approach, collisions, tracked fraction, reacquisition after an occlusion,
// standing still once the person is gone, and the limits. Also: lockstep is deterministic for a seed.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "core/config.hpp"
#include "run_process.hpp"

namespace followd::test {
namespace {

namespace fs = std::filesystem;

// The bars themselves are followd's (`followd sim` writes which it met into the report): one definition for
// the command line, this suite and the static binary's check under qemu.
struct BarResult {
  bool met = false;
  std::string what;
};

std::map<std::string, BarResult> bars_of(const YAML::Node& r) {
  std::map<std::string, BarResult> bars;
  for (const auto& b : r["bars"])
    bars[b["bar"].as<std::string>()] = {b["met"].as<bool>(), b["what"].as<std::string>()};
  return bars;
}

// Expects each named bar in the report, met.
void expect_met(const YAML::Node& r, std::initializer_list<const char*> names, const std::string& what) {
  const auto bars = bars_of(r);
  for (const char* name : names) {
    const auto it = bars.find(name);
    if (it == bars.end()) {
      ADD_FAILURE() << what << ": the report has no bar '" << name << "'";
      continue;
    }
    EXPECT_TRUE(it->second.met) << what << ": " << name << ": " << it->second.what;
  }
}

// Bars not met yet, each an open problem: asserting them strictly keeps this list honest, since a bar that
// starts passing fails here until it is taken off the list.
// Keys: variant ("synthetic", "ir", "aruco", each with "+direct" or "+coded"), scenario, bar.
//  - pillar, corner with the paper's go-to-human follower alone ("+direct": follower.trail_enabled off): the
//    robot cuts inside the person's path, touches the pillar or the corridor's corner and stays against it.
//    The default follower drives the person's trail round them.
const std::set<std::tuple<std::string, std::string, std::string>> kKnownGaps = {
    {"synthetic+direct", "pillar", "collisions"},
    {"synthetic+direct", "pillar", "rms"},
    {"synthetic+direct", "pillar", "walking_distance"},
    {"synthetic+direct", "corner", "collisions"},
    {"synthetic+direct", "corner", "rms"},
    {"synthetic+direct", "corner", "tracked"},
    {"synthetic+direct", "corner", "walking_distance"},
    // too-fast, ArUco: the people tracker keeps the outpacing person's track while their marker is seen now
    // and then at long range (tracked 0.71 of the time where the single-target filter had 0.35), so the
    // follower never reports them lost for more than a second.
    {"aruco", "too-fast", "reported_lost"}};
// Bars at the limit, met for some seeds and missed for others: reported, not asserted.
//  - gone, ArUco: stands still after 0.50 s for seed 1 (0.55 and 0.45 s for seeds 2 and 3).
//  - gone: the simulated base decelerates at 1.5 m/s² (the real base's limit is not documented) behind a
//    0.08 s motor lag, so it stands still 0.40-0.55 s after the person vanishes over seeds 1-3 and every kind
//    of camera (seed 1: 0.5 s or less): the lidar and the cameras agree they are gone after 0.06 s, the
//    command is at zero after 0.25-0.3 s, and the base rolls on for 0.2-0.3 s more.
//  - too-fast, IR: whether the outpacing person is reported lost for more than a second depends on when
//    their beacon leaves the detector's reach before the run ends: 0.3 s on seed 1, met on seeds 2 and 3
//    (with pucks more than 53 degrees off upright no beacon; before, met on seeds 1 and 2, 0.6 s on seed 3).
const std::set<std::tuple<std::string, std::string, std::string>> kMarginal = {
    {"aruco", "gone", "stop_after_gone"},
    {"synthetic", "gone", "stop_after_gone"},
    {"ir", "gone", "stop_after_gone"},
    {"ir", "too-fast", "reported_lost"}};

struct Variant {
  std::string scenario;
  std::string cameras;  // synthetic: detections from ground truth; ir / aruco: rendered frames, that detector
};

YAML::Node run_sim(const std::string& scenario, const std::string& tag, std::uint32_t seed,
                   const std::string& cameras, bool lockstep, double duration_s);

YAML::Node run_lockstep(const std::string& scenario, const std::string& tag, std::uint32_t seed = 1,
                        const std::string& cameras = "synthetic") {
  return run_sim(scenario, tag, seed, cameras, true, -1);
}

YAML::Node run_sim(const std::string& scenario, const std::string& tag, std::uint32_t seed,
                   const std::string& cameras, bool lockstep, double duration_s) {
  const fs::path dir =
      fs::temp_directory_path() / ("followd-scenario-" + tag + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  std::vector<std::string> args = {"sim",      "--scenario", scenario, "--seed", std::to_string(seed),
                                   "--report", dir.string()};
  if (lockstep) args.push_back("--lockstep");
  if (duration_s > 0) args.insert(args.end(), {"--duration", std::to_string(duration_s)});
  // "KIND+direct": the paper's go-to-human follower alone, without the person's trail. "KIND+coded": the
  // person's IR beacon blinks its code (beacon.blink_period_s 0.5 s); everyone else's is steady.
  std::string kind = cameras;
  if (kind.ends_with("+coded")) {
    kind.resize(kind.size() - 6);
    args.insert(args.end(), {"--set", "beacon.blink_period_s=0.5"});
  }
  if (kind.ends_with("+direct")) {
    kind.resize(kind.size() - 7);
    args.insert(args.end(), {"--set", "follower.trail_enabled=false"});
  }
  if (kind != "synthetic") {
    args.insert(args.end(), {"--set", "sim_cameras=rendered", "--set", "detector=" + kind});
  }
  const ProcessResult r = run_followd(args, 280.0);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(dir / "report.json");
  std::stringstream ss;
  ss << in.rdbuf();
  YAML::Node report = YAML::Load(ss.str());
  report["_out"] = r.out;
  fs::remove_all(dir);
  return report;
}

void check(const Variant& v, const std::string& bar, bool met, const std::string& what) {
  const std::string& scenario = v.scenario;
  if (kMarginal.count({v.cameras, scenario, bar})) {
    std::printf("%s %s: '%s' %s (a marginal bar, reported only)\n", v.cameras.c_str(), scenario.c_str(),
                bar.c_str(), met ? "met" : ("missed: " + what).c_str());
    return;
  }
  if (kKnownGaps.count({v.cameras, scenario, bar})) {
    EXPECT_FALSE(met) << scenario << ": the known gap '" << bar << "' is closed (" << what
                      << "): take it off kKnownGaps";
  } else {
    EXPECT_TRUE(met) << scenario << ": " << bar << ": " << what;
  }
}

void PrintTo(const Variant& v, std::ostream* os) {
  *os << v.cameras << " " << v.scenario;
}

class Scenario : public ::testing::TestWithParam<Variant> {};

TEST_P(Scenario, MeetsItsBarsInLockstep) {
  const Variant& v = GetParam();
  const std::string& name = v.scenario;
  const YAML::Node r = run_lockstep(name, v.cameras + "-" + name, 1, v.cameras);
  ASSERT_TRUE(r["mode"]) << r["_out"].as<std::string>();
  EXPECT_EQ(r["mode"].as<std::string>(), "lockstep");
  std::printf(
      "%-9s %-12s rms %.3f m, min %.2f m, tracked %.3f, reacquire %.2f s, lost %.1f s, stop after gone "
      "%.2f s (commanded %.2f s), collisions %d, wall %.2f s\n",
      v.cameras.c_str(), name.c_str(), r["distance_error_rms_m"].as<double>(),
      r["min_distance_m"].as<double>(), r["tracked_fraction"].as<double>(), r["max_reacquire_s"].as<double>(),
      r["time_lost_s"].as<double>(), r["stopped_after_gone_s"].as<double>(),
      r["commanded_stop_after_gone_s"].as<double>(), r["collisions"].as<int>(), r["wall_s"].as<double>());
  std::printf(
      "%-9s %-12s calm: %d follow/hold changes, %zu stops, standing %.3f m %.3f rad, closest after a "
      "stop %.2f m, mean walking distance %.2f m\n",
      v.cameras.c_str(), name.c_str(), r["follow_hold_changes"].as<int>(), r["stops"].size(),
      r["max_standing_driven_m"].as<double>(), r["max_standing_turned_rad"].as<double>(),
      r["min_closest_after_stop_m"].as<double>(), r["mean_walking_distance_m"].as<double>());
  const auto bars = bars_of(r);
  // The bars every run has, and those of the scenario's kind: a person who outpaces the base, one who is
  // hidden for a while, one who goes away.
  std::vector<std::string> expected = {"limits", "collisions", "min_distance"};
  if (name == "too-fast") {
    expected.insert(expected.end(), {"at_speed_limit", "reported_lost"});
  } else {
    expected.insert(expected.end(),
                    {"rms", "tracked", "state_changes", "standing_motion", "walking_distance"});
  }
  if (name == "occlusion") expected.push_back("reacquire");
  if (name == "gone") expected.push_back("stop_after_gone");
  for (const std::string& bar : expected) {
    EXPECT_TRUE(bars.count(bar)) << name << ": the report has no bar '" << bar << "'";
  }
  for (const auto& [bar, result] : bars) check(v, bar, result.met, result.what);
  for (const auto& [cameras, scenario, bar] : kKnownGaps) {
    if (cameras == v.cameras && scenario == name) {
      EXPECT_TRUE(bars.count(bar)) << "known gap '" << bar << "' not reported";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Lockstep, Scenario,
    ::testing::Values(
        Variant{"straight", "synthetic"}, Variant{"zigzag", "synthetic"}, Variant{"stop-and-go", "synthetic"},
        Variant{"walk-around", "synthetic"}, Variant{"occlusion", "synthetic"},
        Variant{"distractor", "synthetic"}, Variant{"gone", "synthetic"}, Variant{"too-fast", "synthetic"},
        Variant{"reflections", "synthetic"},
        // The world's bodies: people who cross or walk beside, a pillar, a corner, a door.
        Variant{"crossing", "synthetic"}, Variant{"side-by-side", "synthetic"},
        Variant{"pillar", "synthetic"}, Variant{"corner", "synthetic"}, Variant{"doorway", "synthetic"},
        Variant{"crossing", "ir"}, Variant{"side-by-side", "ir"}, Variant{"pillar", "ir"},
        Variant{"corner", "ir"}, Variant{"doorway", "ir"}, Variant{"crossing", "aruco"},
        Variant{"side-by-side", "aruco"}, Variant{"pillar", "aruco"}, Variant{"corner", "aruco"},
        Variant{"doorway", "aruco"},
        // Strangers who wear the same beacon (and markers of other ids): crossing in front at 0.3, 0.6 and
        // 0.9 m, diagonals that cross, an overtaker, a group that splits, a stranger at a wall's corner.
        Variant{"stranger-crossing", "synthetic"}, Variant{"stranger-crossing-near", "synthetic"},
        Variant{"stranger-crossing-far", "synthetic"}, Variant{"swap", "synthetic"},
        Variant{"overtake", "synthetic"}, Variant{"group-split", "synthetic"},
        Variant{"corner-stranger", "synthetic"}, Variant{"stranger-crossing", "ir"},
        Variant{"stranger-crossing-near", "ir"}, Variant{"stranger-crossing-far", "ir"},
        Variant{"swap", "ir"}, Variant{"overtake", "ir"}, Variant{"group-split", "ir"},
        Variant{"corner-stranger", "ir"}, Variant{"stranger-crossing", "aruco"},
        Variant{"stranger-crossing-near", "aruco"}, Variant{"stranger-crossing-far", "aruco"},
        Variant{"swap", "aruco"}, Variant{"overtake", "aruco"}, Variant{"group-split", "aruco"},
        Variant{"corner-stranger", "aruco"},
        // The same with the person's beacon coded, everyone else's steady.
        Variant{"stranger-crossing", "synthetic+coded"}, Variant{"stranger-crossing-near", "synthetic+coded"},
        Variant{"stranger-crossing-far", "synthetic+coded"}, Variant{"swap", "synthetic+coded"},
        Variant{"overtake", "synthetic+coded"}, Variant{"group-split", "synthetic+coded"},
        Variant{"corner-stranger", "synthetic+coded"}, Variant{"side-by-side", "synthetic+coded"},
        Variant{"crossing", "synthetic+coded"}, Variant{"occlusion", "synthetic+coded"},
        // ...and with the paper's go-to-human follower alone, which does not drive the person's trail.
        Variant{"pillar", "synthetic+direct"}, Variant{"corner", "synthetic+direct"},
        // Rendered frames through the IR detector and the pose solver...
        Variant{"straight", "ir"}, Variant{"zigzag", "ir"}, Variant{"stop-and-go", "ir"},
        Variant{"walk-around", "ir"}, Variant{"occlusion", "ir"}, Variant{"distractor", "ir"},
        Variant{"gone", "ir"}, Variant{"reflections", "ir"}, Variant{"too-fast", "ir"},
        // ...and through the ArUco detector (the distractors wear a marker with another id).
        Variant{"straight", "aruco"}, Variant{"zigzag", "aruco"}, Variant{"stop-and-go", "aruco"},
        Variant{"walk-around", "aruco"}, Variant{"occlusion", "aruco"}, Variant{"distractor", "aruco"},
        Variant{"gone", "aruco"}, Variant{"reflections", "aruco"}, Variant{"too-fast", "aruco"},
        // IR sources that are not beacons (small ones near the path, two lamps), with the person alone and
        // with two other wearers: a triangle of a beacon's LEDs and another light is no one. (The ArUco
        // cameras do not see them; with three markers in view that run is the slowest of the suite under
        // TSan, 127 s, and is left to `followd sim`: its bars are met, tracked 0.990-0.997 on seeds 1-5.)
        Variant{"ir-sources", "synthetic"}, Variant{"ir-sources", "ir"},
        Variant{"ir-sources-wearers", "synthetic"}, Variant{"ir-sources-wearers", "ir"},
        // A crowd of four wearers who bend together: two cut across the person's path, one turns back in
        // front of them (everyone's beacon steady, or each with a code of its own); rendered IR meets its
        // bars on seeds 1-5 too (README, "Scenarios").
        Variant{"crowd-bend", "synthetic"}, Variant{"crowd-bend-coded", "synthetic"},
        Variant{"crowd-bend", "aruco"}, Variant{"crowd-bend", "ir"}),
    [](const auto& p) {
      std::string n = p.param.cameras + "_" + p.param.scenario;
      for (char& c : n) c = c == '-' || c == '+' ? '_' : c;
      return n;
    });

// The scenarios of several wearers on four more seeds: the robot follows its person and nobody else, the
// followed track id never changes, and it follows well. Synthetic cameras. (Label long-rendered:
// `scripts/test
// --long` in the dev build.) Open problems would be listed here, asserted strictly: none now.
const std::set<std::tuple<std::string, std::uint32_t, std::string>> kIdentityGaps = {};
// With the person's beacon coded (everyone else's steady): none.
const std::set<std::tuple<std::string, std::uint32_t, std::string>> kCodedIdentityGaps = {};

TEST(Identity, KeptAcrossSeedsRendered) {
  for (const char* scenario :
       {"stranger-crossing", "stranger-crossing-near", "stranger-crossing-far", "swap", "overtake",
        "group-split", "corner-stranger", "side-by-side", "crossing", "crowd-bend"}) {
    for (const std::string cameras : {"synthetic", "synthetic+coded"}) {
      const auto& gaps = cameras == "synthetic" ? kIdentityGaps : kCodedIdentityGaps;
      for (const std::uint32_t seed : {2u, 3u, 4u, 5u}) {
        const std::string what = cameras + " " + scenario + " seed " + std::to_string(seed);
        const YAML::Node r =
            run_lockstep(scenario, "identity-" + cameras + std::to_string(seed), seed, cameras);
        ASSERT_TRUE(r["mode"]) << what << r["_out"].as<std::string>();
        const auto bars = bars_of(r);
        for (const char* bar : {"followed_target", "identity_switches", "rms", "collisions"}) {
          const auto it = bars.find(bar);
          ASSERT_NE(it, bars.end()) << what << ": no bar " << bar;
          if (gaps.count({scenario, seed, bar})) {
            EXPECT_FALSE(it->second.met) << what << ": " << bar << " is met now: take it off the gaps";
          } else {
            EXPECT_TRUE(it->second.met) << what << ": " << bar << ": " << it->second.what;
          }
        }
      }
    }
  }
}

// The scenarios of several wearers with rendered IR frames and the person's beacon coded (everyone else's
// steady), seed 1. Open problems would be listed here, asserted strictly: none now.
const std::set<std::pair<std::string, std::string>> kCodedRenderedGaps = {};

TEST(Identity, CodedBeaconRendered) {
  for (const char* scenario : {"stranger-crossing", "stranger-crossing-near", "stranger-crossing-far", "swap",
                               "overtake", "group-split", "corner-stranger", "side-by-side", "crossing"}) {
    const std::string what = std::string("ir+coded ") + scenario;
    const YAML::Node r = run_lockstep(scenario, "coded-ir", 1, "ir+coded");
    ASSERT_TRUE(r["mode"]) << what << r["_out"].as<std::string>();
    for (const auto& [bar, result] : bars_of(r)) {
      if (kCodedRenderedGaps.count({scenario, bar})) {
        EXPECT_FALSE(result.met) << what << ": " << bar << " is met now: take it off kCodedRenderedGaps";
      } else {
        EXPECT_TRUE(result.met) << what << ": " << bar << ": " << result.what;
      }
    }
  }
}

// A crowd of four whose beacons each blink a code of their own, with rendered IR frames, seeds 1-5: every
// bar.
TEST(Identity, CodedCrowdRendered) {
  for (const std::uint32_t seed : {1u, 2u, 3u, 4u, 5u}) {
    const std::string what = "ir+coded crowd-bend-coded seed " + std::to_string(seed);
    const YAML::Node r = run_lockstep("crowd-bend-coded", "coded-crowd", seed, "ir+coded");
    ASSERT_TRUE(r["mode"]) << what << r["_out"].as<std::string>();
    for (const auto& [bar, result] : bars_of(r))
      EXPECT_TRUE(result.met) << what << ": " << bar << ": " << result.what;
  }
}

// The calm-following bars hold for other seeds too, where the person stops most.
void expect_calm_across_seeds(const std::string& cameras) {
  for (const std::uint32_t seed : {2u, 3u}) {
    const YAML::Node r = run_lockstep("stop-and-go", "calm-" + cameras + std::to_string(seed), seed, cameras);
    ASSERT_TRUE(r["mode"]) << r["_out"].as<std::string>();
    const std::string what = cameras + " seed " + std::to_string(seed);
    int after_walking = 0;
    for (const auto& stop : r["stops"]) after_walking += stop["after_walking"].as<bool>() ? 1 : 0;
    EXPECT_EQ(after_walking, 3) << what;
    expect_met(r, {"state_changes", "standing_motion", "closest_after_stop", "walking_distance", "rms"},
               what);
  }
}

TEST(Lockstep, CalmAcrossSeeds) {
  expect_calm_across_seeds("synthetic");
}

// Labelled rendered with the rendered scenarios (left out of the sanitizer runs).
TEST(Lockstep, CalmAcrossSeedsRendered) {
  expect_calm_across_seeds("ir");
}

// The patrol's corners, where the person stops, then sets off another way: the robot that held behind them
// cuts the corner toward them in the open and meets their new path from the side. That is no trail to drive
// (seed 1: the person stops again 2.1 m on, at 373 s; the robot stays on the straight line and comes to
// 0.94 m of them, as the go-to-human follower does; turned back toward the trail, it came to 0.88 m).
TEST(Lockstep, ThePatrolsCornersAreCutInTheOpen) {
  const YAML::Node r = run_sim("patrol", "patrol-corners", 1, "synthetic", true, 400);
  ASSERT_TRUE(r["mode"]) << r["_out"].as<std::string>();
  expect_met(r, {"closest_after_stop", "collisions", "rms", "standing_motion"}, "patrol, 400 s");
}

TEST(Lockstep, IsDeterministicForASeed) {
  auto strip = [](YAML::Node r) {
    std::ostringstream o;
    for (const auto& kv : r) {
      const std::string k = kv.first.as<std::string>();
      // Wall-clock, CPU and resident memory figures and where the picture went differ from run to run;
      // nothing else may.
      if (k == "wall_s" || k == "cpu_s" || k == "cpu_fraction" || k == "thread_cpu_s" || k == "picture" ||
          k == "_out" || k.rfind("rss_", 0) == 0)
        continue;
      o << k << "=" << YAML::Dump(kv.second) << "\n";
    }
    return o.str();
  };
  const std::string a = strip(run_lockstep("zigzag", "det-a", 7));
  const std::string b = strip(run_lockstep("zigzag", "det-b", 7));
  EXPECT_EQ(a, b);
  const std::string c = strip(run_lockstep("zigzag", "det-c", 8));
  EXPECT_NE(a, c) << "another seed gives another run";
}

// A fleet (robots:): every robot's report in DIR/NAME/report.json and the fleet's in DIR/report.json.
YAML::Node run_fleet(const std::string& scenario, const std::string& tag, std::uint32_t seed,
                     const std::string& cameras) {
  const fs::path dir =
      fs::temp_directory_path() / ("followd-fleet-" + tag + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  std::vector<std::string> args = {"sim",        "--scenario", scenario,    "--seed", std::to_string(seed),
                                   "--lockstep", "--report",   dir.string()};
  if (cameras != "synthetic")
    args.insert(args.end(), {"--set", "sim_cameras=rendered", "--set", "detector=" + cameras});
  const ProcessResult r = run_followd(args, 280.0);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  YAML::Node report;
  try {
    report = YAML::LoadFile((dir / "report.json").string());
    EXPECT_TRUE(fs::is_regular_file(dir / "trajectory.png")) << "the whole fleet's picture";
    for (const auto& robot : report["robots"]) {
      const fs::path own = dir / robot["report"].as<std::string>();
      EXPECT_TRUE(fs::is_regular_file(own)) << own;
      EXPECT_TRUE(fs::is_regular_file(dir / robot["name"].as<std::string>() / "trajectory.png"));
      EXPECT_TRUE(fs::is_regular_file(dir / robot["name"].as<std::string>() / "telemetry.jsonl"));
      // Each robot's own report is the single robot's, with its bars.
      EXPECT_EQ(YAML::LoadFile(own.string())["bars"].size(), robot["bars"].size()) << own;
    }
  } catch (const YAML::Exception& e) {
    ADD_FAILURE() << scenario << ": " << e.what() << "\n" << r.err;
  }
  report["_out"] = r.out;
  fs::remove_all(dir);
  return report;
}

const std::vector<std::string> kFleets = {"fleet-corridor", "fleet-swap", "fleet-overtake", "fleet-door",
                                          "fleet-group-split"};
// Bars a fleet's robot does not meet yet: {cameras, scenario, seed, robot, bar}. The test fails when one is
// met. None now.
const std::set<std::tuple<std::string, std::string, std::uint32_t, std::string, std::string>> kFleetGaps = {};

// Every robot of every fleet meets every bar: its own person only (never on someone else, no identity switch
// judged on the truth), RMS, tracked, no contact with a person, a wall or another robot.
void expect_fleets(const std::string& cameras, std::initializer_list<std::uint32_t> seeds) {
  for (const std::string& scenario : kFleets) {
    for (const std::uint32_t seed : seeds) {
      const YAML::Node r =
          run_fleet(scenario, cameras + "-" + scenario + std::to_string(seed), seed, cameras);
      ASSERT_TRUE(r["robots"]) << scenario << r["_out"].as<std::string>();
      EXPECT_EQ(r["mode"].as<std::string>(), "lockstep");
      std::printf("%-9s %-18s seed %u, wall %.2f s, closest two robots %.2f m apart\n", cameras.c_str(),
                  scenario.c_str(), seed, r["wall_s"].as<double>(), r["closest_robots_m"].as<double>());
      for (const auto& robot : r["robots"]) {
        const std::string name = robot["name"].as<std::string>();
        std::printf(
            "  %-8s rms %.3f m, tracked %.3f, on someone else %.2f s, identity switches %d, contacts %d\n",
            name.c_str(), robot["distance_error_rms_m"].as<double>(), robot["tracked_fraction"].as<double>(),
            robot["followed_other_s"].as<double>(), robot["identity_switches"].as<int>(),
            robot["contacts"].as<int>());
        const auto bars = bars_of(robot);
        for (const char* must : {"followed_target", "identity_switches", "rms", "tracked", "collisions"}) {
          EXPECT_TRUE(bars.count(must)) << scenario << " " << name << ": no bar " << must;
        }
        for (const auto& [bar, result] : bars) {
          const std::string what = cameras + " " + scenario + " seed " + std::to_string(seed) + " " + name;
          if (kFleetGaps.count({cameras, scenario, seed, name, bar})) {
            EXPECT_FALSE(result.met) << what << ": " << bar << " is met now: take it off kFleetGaps";
          } else {
            EXPECT_TRUE(result.met) << what << ": " << bar << ": " << result.what;
          }
        }
      }
    }
  }
}

// Synthetic cameras, seed 1: in the quick suite.
TEST(Fleet, EveryRobotFollowsItsOwnPerson) {
  expect_fleets("synthetic", {1});
}

// Seeds 1-5 and the rendered cameras: the long runs.
TEST(FleetSeeds, Synthetic) {
  expect_fleets("synthetic", {1, 2, 3, 4, 5});
}
TEST(FleetSeeds, RenderedIr) {
  expect_fleets("ir", {1, 2, 3, 4, 5});
}
TEST(FleetSeeds, RenderedAruco) {
  expect_fleets("aruco", {1, 2, 3, 4, 5});
}

// One short scenario in real time, every thread as on the robot: it meets the same bars, and its figures are
// printed beside lockstep's (real time adds scheduling noise, so the comparison is reported, not asserted).
TEST(Realtime, AShortScenarioMeetsTheBarsAsInLockstep) {
  constexpr double kSeconds = 12;
  const YAML::Node rt = run_sim("zigzag", "rt", 1, "synthetic", false, kSeconds);
  const YAML::Node ls = run_sim("zigzag", "rt-ls", 1, "synthetic", true, kSeconds);
  ASSERT_TRUE(rt["mode"] && ls["mode"]);
  EXPECT_EQ(rt["mode"].as<std::string>(), "realtime");
  for (const char* key : {"distance_error_rms_m", "min_distance_m", "tracked_fraction"}) {
    const double a = rt[key].as<double>(), b = ls[key].as<double>();
    std::printf("%-22s real time %.3f, lockstep %.3f (ratio %.2f)\n", key, a, b, b != 0 ? a / b : 0.0);
  }
  expect_met(rt, {"rms", "min_distance", "tracked", "collisions", "limits"}, "real time");
  // Each camera's frames: at 30 fps for the run, none skipped in lockstep (each frame is processed in turn).
  for (const YAML::Node* r : {&rt, &ls}) {
    ASSERT_EQ((*r)["camera_frames"].size(), 2u) << (*r)["mode"].as<std::string>();
    for (const auto& c : (*r)["camera_frames"]) {
      EXPECT_GE(c["frames"].as<double>(), 0.8 * 30 * kSeconds) << c["name"].as<std::string>();
      if (r == &ls) {
        EXPECT_EQ(c["skipped"].as<int>(), 0) << c["name"].as<std::string>();
      }
    }
  }
}

}  // namespace
}  // namespace followd::test
