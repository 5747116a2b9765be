// SPDX-License-Identifier: Apache-2.0
// A run's measures from samples made by hand: the distance error against the aimed distance, the tracked
// fraction, collisions and contacts, the time the track sat on someone else, and the bars they decide.
#include "app/run_report.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>

#include "app/trajectory_plot.hpp"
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
  s.back().identity_switches = 5;  // the tracker's count of followed-track changes
  const RunReport r = compute(s, world, f, 0.05);
  EXPECT_NEAR(r.tracked_fraction, 0.75, 0.01);
  EXPECT_EQ(r.collisions, 2);
  EXPECT_NEAR(r.min_distance_m, 0.3, 1e-12);
  EXPECT_NEAR(r.followed_other_s, 30 * kSampleS, 1e-9);
  EXPECT_EQ(r.identity_switches, 2u) << "onto the stranger and back: judged on the truth";
  EXPECT_EQ(r.followed_track_changes, 5u);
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
  EXPECT_EQ(j["followed_track_changes"].as<int>(), 5);
  EXPECT_NEAR(j["followed_other_s"].as<double>(), 1.5, 1e-6);
  EXPECT_FALSE(j["bars_met"].as<bool>());
}

// The followed track slides onto the stranger and stays there: the tracker never changed the followed track,
// and it is one identity switch (CLEAR-MOT's, judged on whom the track sits on); a stretch on nobody between
// two sightings of the person is none.
TEST(RunReport, ATrackThatSlidesOntoSomeoneElseIsAnIdentitySwitch) {
  const sim::Scenario sc = scenario_with_a_stranger();
  const sim::World world(sc);
  FollowerConfig f;
  std::vector<RunSample> s = walking(1.2, 0.5);
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (i >= 40 && i < 50) s[i].followed = -1;  // on nobody, then the person again
    if (i >= 120) s[i].followed = 1;            // slid onto the stranger
  }
  const RunReport r = compute(s, world, f, 0.05);
  EXPECT_EQ(r.followed_track_changes, 0u);
  EXPECT_EQ(r.identity_switches, 1u);
  bool switches_met = true;
  for (const Bar& b : scenario_bars(r, sc, f)) {
    if (b.name == "identity_switches") switches_met = b.met;
  }
  EXPECT_FALSE(switches_met);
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

// A day of a person who stops every 4 s: the report lists the first kMaxListed stops, and its figures and
// bars are over all of them; the measures taken as the run went give, at any point, what the samples so far
// give.
TEST(RunReport, ADayOfStopsIsCountedWhereOnlyTheFirstAreListed) {
  const sim::Scenario sc = scenario_with_a_stranger();
  const sim::World world(sc);
  FollowerConfig f;
  RunMeasures m(world, f);
  std::vector<RunSample> first_minute;
  const std::size_t n = 1500 * 80;  // 1500 stops of 2 s after 2 s of walking each
  double x = 0;
  for (std::size_t i = 0; i < n; ++i) {
    RunSample s;
    s.t_s = static_cast<double>(i) * kSampleS;
    s.visible = s.tracked = true;
    s.followed = 0;
    s.walking = (i / 40) % 2 == 0;
    s.distance_m = s.walking ? 1.2 : 1.0 - 1e-6 * static_cast<double>(i);
    s.state = control::FollowerState::kFollow;
    // In the last half second of each stop the robot creeps 1 mm a sample; in the very last stop, 2 mm.
    if (s.walking) x += 0.05;
    if (!s.walking && i % 40 >= 30) x += i >= n - 40 ? 0.002 : 0.001;
    s.robot_x = x;
    m.add(s);
    if (i < 1200) first_minute.push_back(s);
    if (i == 1199) {
      const RunReport so_far = m.report(0.05);
      const RunReport again = compute(first_minute, world, f, 0.05);
      EXPECT_EQ(so_far.stop_count, again.stop_count);
      EXPECT_EQ(so_far.stop_count, 15u);  // the one under way at the minute is ended in the report
      EXPECT_DOUBLE_EQ(so_far.distance_error_rms_m, again.distance_error_rms_m);
      EXPECT_DOUBLE_EQ(so_far.max_standing_driven_m, again.max_standing_driven_m);
    }
  }
  const RunReport r = m.report(0.05);
  EXPECT_EQ(m.samples(), n);
  EXPECT_EQ(r.stop_count, 1500u);
  EXPECT_EQ(r.stops_after_walking, 1500u);
  EXPECT_EQ(r.stops.size(), kMaxListed);
  // 10 mm in a stop; the last stop's 20 mm, though it is not listed.
  EXPECT_NEAR(r.max_after_walking_driven_m, 0.020, 1e-9);
  EXPECT_NEAR(r.stops.front().driven_m, 0.010, 1e-9);
  EXPECT_NEAR(r.min_closest_after_stop_m, 1.0 - 1e-6 * static_cast<double>(n - 1), 1e-9);
  const std::vector<Bar> bars = scenario_bars(r, sc, f);
  for (const Bar& b : bars) {
    if (b.name == "standing_motion") {
      EXPECT_TRUE(b.met) << b.what;
    }
    if (b.name == "state_changes") {
      EXPECT_NE(b.what.find("1500 standing periods"), std::string::npos) << b.what;
    }
  }
}

// The picture's samples stay within their capacity however many come, evenly spread from the first to
// about the last.
TEST(PictureSamples, KeepsAtMostItsCapacityEvenlySpread) {
  PictureSamples p(1000);
  const std::size_t n = 1'728'000;  // a day at 20 samples a second
  for (std::size_t i = 0; i < n; ++i) {
    RunSample s;
    s.t_s = static_cast<double>(i) * kSampleS;
    p.add(s);
  }
  const std::vector<RunSample>& kept = p.samples();
  ASSERT_LE(kept.size(), 1000u);
  ASSERT_GE(kept.size(), 500u);
  EXPECT_EQ(kept.front().t_s, 0.0);
  const double step = kept[1].t_s - kept[0].t_s;
  for (std::size_t i = 1; i < kept.size(); ++i) EXPECT_NEAR(kept[i].t_s - kept[i - 1].t_s, step, 1e-6);
  EXPECT_GE(kept.back().t_s, static_cast<double>(n) * kSampleS - 2 * step);
  EXPECT_LE(p.bytes(), 1000 * sizeof(RunSample));
}

// The picture's tracks stay within kMaxPoints however long the run, every track drawn end to end.
TEST(PlotTracks, ADayOfTracksStaysWithinItsPoints) {
  PlotTracks t;
  // 24 h at 20 samples a second: the person walks a 20 m loop at 0.5 m/s, a new track every 10 minutes,
  // a stranger's beside it.
  const std::size_t n = 1'728'000;
  for (std::size_t i = 0; i < n; ++i) {
    const double s = static_cast<double>(i) * kSampleS * 0.5;
    const double a = std::fmod(s, 20.0) / 20.0 * 2 * M_PI;
    const auto id = static_cast<std::uint32_t>(1 + i / 12000 * 2);
    t.add(id, true, 3 * std::cos(a), 2 * std::sin(a), 0, 0, 0);
    t.add(id + 1, false, 3 * std::cos(a) + 1, 2 * std::sin(a), 0, 0, 0);
  }
  std::size_t points = 0;
  for (const PlotTracks::Track& k : t.tracks) {
    points += k.points.size();
    EXPECT_GE(k.points.size(), 2u) << "track " << k.id;
  }
  EXPECT_EQ(t.tracks.size(), 2 * (n / 12000));
  EXPECT_LE(points, PlotTracks::kMaxPoints);
  EXPECT_GE(points, PlotTracks::kMaxPoints / 4);
  EXPECT_LE(t.bytes(), PlotTracks::kMaxPoints * sizeof(std::pair<double, double>) +
                           t.tracks.size() * sizeof(PlotTracks::Track));
  EXPECT_TRUE(t.tracks.front().followed);
  EXPECT_FALSE(t.tracks[1].followed);
}

}  // namespace
}  // namespace followd::app
