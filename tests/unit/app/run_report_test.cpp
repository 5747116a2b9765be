// SPDX-License-Identifier: Apache-2.0
// A run's measures from samples made by hand: the distance error against the aimed distance, the tracked
// fraction, collisions and contacts, the time the track sat on someone else, and the bars they decide.
#include "app/run_report.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>

#include "control/follower.hpp"

namespace followd::app {
namespace {

sim::Scenario scenario_with_a_stranger() {
  sim::Scenario sc;
  sc.name = "by hand";
  sc.duration_s = 10;
  sim::Person stranger;
  stranger.name = "stranger";
  stranger.wears = "ir";
  stranger.start_x_m = 3;
  sc.people.push_back(stranger);
  return sc;
}

// Ten seconds of a walking person at `distance` m, tracked and in view, the robot following.
std::vector<RunSample> walking(double distance, double away_mps) {
  std::vector<RunSample> out;
  for (double t = 0; t < 10; t += kSampleS) {
    RunSample s;
    s.t_s = t;
    s.distance_m = distance;
    s.walking = true;
    s.visible = true;
    s.tracked = true;
    s.followed = 0;
    s.state = control::FollowerState::kFollow;
    s.person_away_mps = away_mps;
    out.push_back(s);
  }
  return out;
}

TEST(RunReport, TheDistanceErrorIsAgainstTheAimedDistance) {
  const sim::Scenario sc = scenario_with_a_stranger();
  const sim::World world(sc);
  FollowerConfig f;
  const double aim = control::aimed_distance_m(f, 0.5, 0.05);
  const RunReport exact = compute(walking(aim, 0.5), world, f, 0.05);
  EXPECT_NEAR(exact.distance_error_rms_m, 0.0, 1e-9);
  EXPECT_NEAR(exact.mean_walking_distance_m, aim, 1e-9);
  const RunReport behind = compute(walking(aim + 0.3, 0.5), world, f, 0.05);
  EXPECT_NEAR(behind.distance_error_rms_m, 0.3, 1e-9);
  EXPECT_EQ(behind.collisions, 0);
  EXPECT_NEAR(behind.tracked_fraction, 1.0, 1e-12);
}

TEST(RunReport, TrackedFractionCollisionsAndWhomTheTrackSatOn) {
  const sim::Scenario sc = scenario_with_a_stranger();
  const sim::World world(sc);
  FollowerConfig f;
  std::vector<RunSample> s = walking(1.2, 0.5);
  // A quarter of the time in view but not tracked; two brushes closer than 0.35 m; 1.5 s on the stranger.
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (i % 4 == 0) s[i].tracked = false;
    if ((i >= 20 && i < 24) || (i >= 60 && i < 62)) s[i].distance_m = 0.3;
    if (i >= 100 && i < 130) s[i].followed = 1;
  }
  s.back().identity_switches = 2;
  const RunReport r = compute(s, world, f, 0.05);
  EXPECT_NEAR(r.tracked_fraction, 0.75, 0.01);
  EXPECT_EQ(r.collisions, 2);
  EXPECT_NEAR(r.min_distance_m, 0.3, 1e-12);
  EXPECT_NEAR(r.followed_other_s, 30 * kSampleS, 1e-9);
  EXPECT_EQ(r.identity_switches, 2u);
  // The bars it decides where the scenario has other people.
  const std::vector<Bar> bars = scenario_bars(r, sc, f);
  auto met = [&](const std::string& name) {
    for (const Bar& b : bars) {
      if (b.name == name) return b.met;
    }
    ADD_FAILURE() << "no bar " << name;
    return true;
  };
  EXPECT_FALSE(met("followed_target"));
  EXPECT_FALSE(met("identity_switches"));
  EXPECT_FALSE(met("tracked"));
  EXPECT_FALSE(met("collisions"));
  // And the report's JSON says the same.
  const YAML::Node j =
      YAML::Load(report_json(r, bars, sc, 10, "picture.png", "synthetic", true, 1.0, nullptr));
  EXPECT_EQ(j["identity_switches"].as<int>(), 2);
  EXPECT_NEAR(j["followed_other_s"].as<double>(), 1.5, 1e-6);
  EXPECT_FALSE(j["bars_met"].as<bool>());
}

TEST(RunReport, AFollowedStrangerWhileSearchingIsNotFollowingThem) {
  const sim::Scenario sc = scenario_with_a_stranger();
  const sim::World world(sc);
  FollowerConfig f;
  std::vector<RunSample> s = walking(1.2, 0.5);
  for (std::size_t i = 100; i < 130; ++i) {
    s[i].followed = 1;
    s[i].state = control::FollowerState::kSearch;
  }
  const RunReport r = compute(s, world, f, 0.05);
  EXPECT_EQ(r.followed_other_s, 0.0);
  EXPECT_NEAR(r.time_lost_s, 30 * kSampleS, 1e-9);
}

}  // namespace
}  // namespace followd::app
