// SPDX-License-Identifier: Apache-2.0
// A track for every person: the global assignment, births and deaths, and the followed identity kept through
// crossings, hidden stretches and strangers who wear the same beacon.
#include "tracking/people_tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

namespace followd::tracking {
namespace {

constexpr TimeNs kFrame = 33 * kNsPerMs;  // 30 fps
constexpr std::int32_t kMarker = 7;

TEST(Assignment, FindsTheCheapestWholeAssignmentNotTheNearestFirst) {
  AssignmentProblem p;
  // Nearest-first gives row 0 column 0 (1.0), then row 1 column 1 (10.0): 11. The whole optimum is 2 + 3.
  p.reset(2, 2);
  p.set(0, 0, 1.0);
  p.set(0, 1, 2.0);
  p.set(1, 0, 3.0);
  p.set(1, 1, 10.0);
  EXPECT_EQ(p.solve(), 2u);
  EXPECT_EQ(p.column_of(0), 1);
  EXPECT_EQ(p.column_of(1), 0);
}

TEST(Assignment, ForbiddenPairsAreNeverAssignedAndRowsMayStayAlone) {
  AssignmentProblem p;
  p.reset(3, 2);
  p.set(0, 0, 5.0);  // row 0 may only take column 0
  p.set(1, 0, 1.0);  // ...which row 1 wants too; row 1 could also take column 1
  p.set(1, 1, 4.0);
  // row 2: everything forbidden
  EXPECT_EQ(p.solve(), 2u);  // as many as the gates allow: rows 0 and 1, though row 1 pays more
  EXPECT_EQ(p.column_of(0), 0);
  EXPECT_EQ(p.column_of(1), 1);
  EXPECT_EQ(p.column_of(2), AssignmentProblem::kUnassigned);
  p.reset(1, 1);
  EXPECT_EQ(p.solve(), 0u);
  EXPECT_EQ(p.column_of(0), AssignmentProblem::kUnassigned);
}

TrackerConfig test_config() {
  TrackerConfig c;
  c.seed = 7;
  return c;
}

/// Someone in the world (the robot's odometry frame = the world here): where they are at t, and whether a
/// camera sees them then.
struct Walker {
  std::function<std::pair<double, double>(double)> at;
  std::function<bool(double)> seen = [](double) { return true; };
  std::int32_t identity = kNoIdentity;
  // Their IR beacon's code: the apex dark for kDark once every blink_period_s (0: steady) from blink_phase_s.
  double blink_period_s = 0, blink_phase_s = 0;
  bool dark(double ts) const {
    if (blink_period_s <= 0) return false;
    const double into = std::fmod(ts - blink_phase_s + 100 * blink_period_s, blink_period_s);
    return into < 0.1;
  }
};

TargetObservation observe(TimeNs stamp, std::uint64_t seq, double x, double y, std::int32_t identity) {
  TargetObservation o;
  o.stamp_ns = stamp;
  o.count = 1;
  o.frame_seq = seq;
  o.identity = identity;
  o.candidates[0] = {static_cast<float>(x), static_cast<float>(y), 0.3f};
  return o;
}

struct Outcome {
  std::uint32_t first_followed = 0;
  std::vector<std::pair<double, std::uint32_t>> followed;  // (t, id) each frame
  double worst_error_m = 0;  // the followed estimate's distance from walker 0 while it was seen, after 1 s
};

/// Frames at 30 fps for `seconds`, the robot standing at the origin, the ticks at 50 Hz between them.
/// `each`: called with every frame's followed estimate after the frame.
Outcome simulate(PeopleTracker& t, const std::vector<Walker>& walkers, double seconds,
                 const std::function<void(double, const TrackEstimate&)>& each = {}) {
  Outcome run;
  TimeNs now = kNsPerSecond;
  TimeNs next_frame = now;
  std::uint64_t seq = 0;
  const TimeNs end = now + static_cast<TimeNs>(seconds * 1e9);
  while (now < end) {
    now += 20 * kNsPerMs;
    t.predict(now, {});
    if (now < next_frame) continue;
    next_frame += kFrame;
    const double ts = ns_to_s(now - kNsPerSecond);
    std::vector<TargetObservation> frame;
    for (const Walker& w : walkers) {
      if (!w.seen(ts)) continue;
      const auto [x, y] = w.at(ts);
      frame.push_back(observe(now, seq, x, y, w.identity));
      frame.back().apex_dark = w.dark(ts);
    }
    ++seq;
    t.update_frame(frame.data(), frame.size());
    const TrackEstimate e = t.estimate();
    if (each) each(ts, e);
    if (run.first_followed == 0) run.first_followed = e.track_id;
    run.followed.emplace_back(ts, e.track_id);
    if (ts > 1.0 && e.valid() && walkers[0].seen(ts)) {
      const auto [x, y] = walkers[0].at(ts);
      run.worst_error_m = std::max(run.worst_error_m, std::hypot(e.x_m - x, e.y_m - y));
    }
  }
  return run;
}

// The person walks away along x; a stranger with the same beacon crosses between them and the robot
// 0.6 m in front of the person at 1 m/s, hiding the person for 0.4 s.
std::vector<Walker> crossing(double ahead_m, double speed_mps, double side) {
  Walker person{[](double ts) { return std::pair{1.5 + 0.5 * ts, 0.0}; }};
  const double cross_t = 4.0;  // the stranger is on the person's line then
  const double x_cross = 1.5 + 0.5 * cross_t - ahead_m;
  Walker stranger{[=](double ts) { return std::pair{x_cross, side * speed_mps * (cross_t - ts)}; }};
  const double hidden = 0.2 + 0.2 / speed_mps;  // the stranger's body in front of the person
  person.seen = [=](double ts) { return std::abs(ts - cross_t) > hidden / 2; };
  stranger.seen = [=](double ts) { return std::abs(side * speed_mps * (cross_t - ts)) < 3.0; };
  return {person, stranger};
}

TEST(PeopleTracker, AStrangerWithTheSameBeaconCrossingInFrontIsNeverFollowed) {
  for (double ahead : {0.3, 0.6, 1.0}) {
    for (double speed : {0.8, 1.5}) {
      for (double side : {-1.0, 1.0}) {
        PeopleTracker t(test_config(), kNoIdentity);
        const Outcome run = simulate(t, crossing(ahead, speed, side), 8.0);
        ASSERT_NE(run.first_followed, 0u);
        for (const auto& [ts, id] : run.followed) {
          if (ts > 0.5) {
            ASSERT_EQ(id, run.first_followed)
                << "ahead " << ahead << " speed " << speed << " side " << side << " at " << ts << " s";
          }
        }
        EXPECT_EQ(t.identity_switches(), 0u);
        EXPECT_LT(run.worst_error_m, 0.5) << ahead << " " << speed << " " << side;
        EXPECT_TRUE(t.estimate().valid());
      }
    }
  }
}

TEST(PeopleTracker, EveryoneInViewHasATrackOfTheirOwn) {
  std::vector<Walker> six;
  for (int i = 0; i < 6; ++i) {
    six.push_back({[i](double ts) { return std::pair{1.5 + 0.7 * i, -2.0 + 0.8 * i + 0.1 * ts}; }});
  }
  PeopleTracker t(test_config(), kNoIdentity);
  (void)simulate(t, six, 2.0);
  ASSERT_EQ(t.tracks().count, 6u);
  int followed = 0;
  for (std::size_t i = 0; i < t.tracks().count; ++i) followed += t.tracks().tracks[i].followed ? 1 : 0;
  EXPECT_EQ(followed, 1);
  // The nearest became the person.
  EXPECT_NEAR(t.estimate().x_m, 1.5, 0.2);
  EXPECT_NEAR(t.estimate().y_m, -2.0 + 0.2, 0.2);
}

TEST(PeopleTracker, AHiddenPersonIsKeptAndNotHandedToTheOneInView) {
  // The person stands at 2 m and is hidden from 2 s to 4 s; a stranger stands in view 1 m beside them the
  // whole time. The old single-target tracker replaced the track with the stranger after 250 ms.
  Walker person{[](double) { return std::pair{2.0, 0.0}; }, [](double ts) { return ts < 2.0 || ts > 4.0; }};
  Walker stranger{[](double) { return std::pair{2.0, 1.0}; }};
  PeopleTracker t(test_config(), kNoIdentity);
  const Outcome run = simulate(t, {person, stranger}, 6.0);
  for (const auto& [ts, id] : run.followed) {
    if (ts > 0.5) {
      ASSERT_EQ(id, run.first_followed) << ts;
    }
  }
  EXPECT_NEAR(t.estimate().y_m, 0.0, 0.2);
  EXPECT_TRUE(t.estimate().valid());
}

TEST(PeopleTracker, AfterTheTrackEndsOnlyEvidenceMakesSomeoneThePerson) {
  TrackerConfig c = test_config();
  c.hidden_hold_s = 1.0;
  c.forget_after_s = 5.0;
  // The person walks out of view at 2 s; a stranger who was in view all along stays; nobody is followed
  // until the forget time has passed, then the nearest (the stranger) is.
  Walker person{[](double ts) { return std::pair{2.0, 0.3 * ts}; }, [](double ts) { return ts < 2.0; }};
  Walker stranger{[](double) { return std::pair{2.5, -1.0}; }};
  PeopleTracker t(c, kNoIdentity);
  const Outcome run = simulate(t, {person, stranger}, 9.0);
  bool followed_nobody = false;
  for (const auto& [ts, id] : run.followed) {
    if (ts > 0.5 && ts < 2.0 + c.hidden_hold_s + c.forget_after_s - 0.1) {
      ASSERT_TRUE(id == run.first_followed || id == 0) << ts;
      followed_nobody |= id == 0;
    }
  }
  EXPECT_TRUE(followed_nobody);
  EXPECT_NE(t.estimate().track_id, 0u);
  EXPECT_EQ(t.identity_switches(), 1u);  // the robot, forgetting, follows a new person
}

TEST(PeopleTracker, APersonReappearingWhereTheyWereHeadingIsThemAgain) {
  TrackerConfig c = test_config();
  // Hidden for 2 s while walking on at 0.5 m/s: they come back 1 m on, outside the hidden track's gate.
  Walker person{[](double ts) {
                  return std::pair{2.0, -1.0 + 0.5 * ts};
                },
                [](double ts) { return ts < 2.0 || ts > 4.0; }};
  Walker stranger{[](double) { return std::pair{3.5, -1.5}; }};
  PeopleTracker t(c, kNoIdentity);
  const Outcome run = simulate(t, {person, stranger}, 6.0);
  EXPECT_EQ(t.estimate().track_id, run.first_followed);
  EXPECT_TRUE(t.estimate().valid());
  EXPECT_NEAR(t.estimate().y_m, -1.0 + 0.5 * 6.0, 0.3);
  EXPECT_EQ(t.identity_switches(), 0u);
}

TEST(PeopleTracker, AnotherMarkerIdIsNeverThePersonAndTheirOwnIsAnywhere) {
  TrackerConfig c = test_config();
  c.hidden_hold_s = 0.5;
  // The person (marker 7) stands at 3 m and is hidden from 1 s on; someone with marker 8 stands nearer, in
  // view all the time; the person comes back 2 m away at 3 s.
  Walker person{[](double ts) {
                  return ts < 2.0 ? std::pair{3.0, 0.0} : std::pair{3.0, 2.0};
                },
                [](double ts) { return ts < 1.0 || ts > 3.0; }, kMarker};
  Walker other{[](double) { return std::pair{1.5, 0.0}; }, [](double) { return true; }, kMarker + 1};
  PeopleTracker t(c, kMarker);
  const Outcome run = simulate(t, {person, other}, 5.0);
  for (const auto& [ts, id] : run.followed) {
    if (ts > 0.5) {
      ASSERT_TRUE(id == run.first_followed || id == 0) << ts;
    }
  }
  EXPECT_TRUE(t.estimate().valid());
  EXPECT_NEAR(t.estimate().y_m, 2.0, 0.2);
  EXPECT_NEAR(t.estimate().x_m, 3.0, 0.2);
}

// The person walks away at 0.5 m/s and is hidden for `hidden_s` from 2 s; `with_stranger`: by someone
// tracked who crosses slowly between them and the robot meanwhile. Returns whether the estimate stayed valid
// throughout, and the largest distance of a valid estimate from the person while hidden.
std::pair<bool, double> hidden_walk(bool with_stranger, double hidden_s, bool seen_stopping = false) {
  // (`seen_stopping`: the last 0.2 s of observations before they are hidden place them standing, as a
  // beacon seen past the stranger's shoulder may, which leaves the filter's velocity near zero.)
  Walker person{[=](double ts) {
                  const double lag = seen_stopping && ts > 1.8 && ts < 2.0 ? 0.5 * (ts - 1.8) : 0.0;
                  return std::pair{2.0 + 0.5 * ts - lag, 0.0};
                },
                [=](double ts) { return ts < 2.0 || ts > 2.0 + hidden_s; }};
  Walker stranger{[](double ts) {
                    return std::pair{1.2 + 0.5 * ts, 0.3 * (2.0 + 0.65 - ts)};
                  },
                  [](double ts) { return ts > 1.2; }};
  std::vector<Walker> walkers = {person};
  if (with_stranger) walkers.push_back(stranger);
  PeopleTracker t(test_config(), kNoIdentity);
  bool held = true;
  double worst = 0;
  (void)simulate(t, walkers, 2.0 + hidden_s, [&](double ts, const TrackEstimate& e) {
    if (ts < 2.0) return;
    held &= e.valid();
    if (e.valid()) worst = std::max(worst, std::hypot(e.x_m - 2.0 - 0.5 * ts, e.y_m));
  });
  return {held, worst};
}

TEST(PeopleTracker, APersonHiddenBehindSomeoneTrackedIsHeldOnTheirPrediction) {
  // 1.4 s hidden, more than tracker.lost_after_s: alone, the track is lost; behind someone tracked who stands
  // in the line of sight, it holds on its prediction (the person walked on 0.7 m meanwhile).
  const auto [alone_held, alone_worst] = hidden_walk(false, 1.4);
  EXPECT_FALSE(alone_held);
  const auto [held, worst] = hidden_walk(true, 1.4);
  EXPECT_TRUE(held);
  EXPECT_LT(worst, 0.5);
  // The prediction coasts at the pace they walked over the last second, not at the filter's velocity of the
  // last frames.
  const auto [stopping_held, stopping_worst] = hidden_walk(true, 1.4, true);
  EXPECT_TRUE(stopping_held);
  EXPECT_LT(stopping_worst, 0.35);
  // Not for longer than tracker.lidar_hold_s after the last sighting, whoever stands between.
  EXPECT_FALSE(hidden_walk(true, test_config().lidar_hold_s + 0.3).first);
  (void)alone_worst;
}

TEST(PeopleTracker, ATrackGrownUncertainWhileHiddenDoesNotTakeThePersonsObservations) {
  // The person walks away at 0.3 m/s, always in view; a stranger with the same beacon walks 1 m behind them
  // and crosses their line of sight, hidden behind them from 3.2 s to 4.8 s. The stranger's track grows
  // uncertain meanwhile: on the squared distance alone it was the cheaper home for the person's own
  // observation, and took it (the group's split).
  // (The person's observations wobble by a detector's few centimetres.)
  Walker person{[](double ts) {
    return std::pair{2.0 + 0.3 * ts + 0.08 * std::sin(23.0 * ts), 0.05 * std::cos(17.0 * ts)};
  }};
  Walker stranger{[](double ts) {
                    return std::pair{3.0 + 0.3 * ts, 1.0 - 0.25 * ts};
                  },
                  [](double ts) { return std::abs(1.0 - 0.25 * ts) > 0.2; }};
  PeopleTracker t(test_config(), kNoIdentity);
  double worst_other_m = 10;  // the nearest any other track came to the person while the stranger was hidden
  const Outcome run = simulate(t, {person, stranger}, 4.8, [&](double ts, const TrackEstimate&) {
    if (ts < 3.2) return;
    const TrackList& list = t.tracks();
    for (std::size_t i = 0; i < list.count; ++i) {
      const PersonTrack& p = list.tracks[i];
      if (!p.followed) worst_other_m = std::min(worst_other_m, std::hypot(p.x_m - 2.0 - 0.3 * ts, p.y_m));
    }
  });
  for (const auto& [ts, id] : run.followed) {
    if (ts > 0.5) {
      ASSERT_EQ(id, run.first_followed) << ts;
    }
  }
  EXPECT_LT(run.worst_error_m, 0.25);
  EXPECT_GT(worst_other_m, 0.4) << "the stranger's track took the person's observations";
}

// A wearer walking 1 m behind the person crosses behind them, hidden for 0.8 s, and walks out the other side:
// they come out on their own track (the id it had before they were hidden), and the person's is never theirs.
TEST(PeopleTracker, SomeoneHiddenBehindThePersonComesOutOnTheirOwnTrack) {
  Walker person{[](double ts) { return std::pair{2.0 + 0.3 * ts, 0.0}; }};
  Walker behind{[](double ts) {
                  return std::pair{3.0 + 0.3 * ts, 1.0 - 0.4 * ts};
                },
                [](double ts) { return std::abs(1.0 - 0.4 * ts) > 0.16; }};  // hidden from 2.1 s to 2.9 s
  PeopleTracker t(test_config(), kNoIdentity);
  // The track nearest the wearer behind, and how near, at a moment.
  auto nearest = [&](double ts) {
    const auto [bx, by] = behind.at(ts);
    std::uint32_t id = 0;
    double best = 10;
    const TrackList& list = t.tracks();
    for (std::size_t i = 0; i < list.count; ++i) {
      const PersonTrack& p = list.tracks[i];
      const double d = std::hypot(p.x_m - bx, p.y_m - by);
      if (!p.followed && d < best) best = d, id = p.id;
    }
    return std::pair{id, best};
  };
  std::uint32_t before = 0;
  std::vector<std::pair<double, std::uint32_t>> after;
  const Outcome run = simulate(t, {person, behind}, 5.0, [&](double ts, const TrackEstimate&) {
    if (ts > 1.8 && ts < 2.0) before = nearest(ts).first;
    if (ts > 3.3) after.emplace_back(ts, nearest(ts).first);
  });
  ASSERT_NE(before, 0u) << "the wearer behind has no track before they pass behind the person";
  for (const auto& [ts, id] : after) EXPECT_EQ(id, before) << "at " << ts << " s";
  for (const auto& [ts, id] : run.followed) {
    if (ts > 0.5) {
      ASSERT_EQ(id, run.first_followed) << ts;
    }
  }
  EXPECT_LT(run.worst_error_m, 0.25);
}

// A crowd's bend, as `crowd-bend` has it: someone walking beside the person turns back right in front of
// them (0.2 m nearer, hiding them for 0.8 s), and a third wearer crosses where the person comes out. The
// person's track is held on where they were walking to, at their pace (not pulled back by the one turning,
// whom the lidar meets), and they come out on their own track, not on the crossing wearer's.
TEST(PeopleTracker, APersonHiddenBySomeoneTurningBackComesOutOnTheirOwnTrack) {
  Walker person{[](double ts) {
                  return std::pair{2.0 + 0.5 * ts, 0.0};
                },
                [](double ts) { return ts < 3.0 || ts > 3.8; }};
  Walker turner{[](double ts) {
    if (ts < 2.5) return std::pair{2.3 + 0.5 * ts, -0.45};
    if (ts < 3.0) {  // in front of the person by 3 s
      const double f = (ts - 2.5) / 0.5;
      return std::pair{3.55 + f * (3.3 - 3.55), -0.45 + f * 0.45};
    }
    return std::pair{3.3 - 0.6 * (ts - 3.0), 0.4 * (ts - 3.0)};
  }};
  Walker cutter{[](double ts) {
                  return std::pair{4.6 - 0.51 * (ts - 2.52), -0.9 + 0.74 * (ts - 2.52)};
                },
                [](double ts) { return ts < 3.5 || ts > 3.9; }};
  PeopleTracker t(test_config(), kNoIdentity);
  const Outcome run = simulate(t, {person, turner, cutter}, 6.0);
  for (const auto& [ts, id] : run.followed) {
    if (ts > 0.5) {
      ASSERT_EQ(id, run.first_followed) << ts;
    }
  }
  EXPECT_LT(run.worst_error_m, 0.3);
}

// Runs the walkers for `seconds` and returns the followed estimate's worst distance from the person (walker
// 0) while it sat nearer walker `other` than them (on that one), from `from_s` on, and when.
std::pair<double, double> worst_on_other(const std::vector<Walker>& walkers, std::size_t other, double from_s,
                                         double seconds) {
  PeopleTracker t(test_config(), kNoIdentity);
  double worst_m = 0, worst_t = 0;
  (void)simulate(t, walkers, seconds, [&](double ts, const TrackEstimate& e) {
    if (ts < from_s || !e.valid()) return;
    const auto [px, py] = walkers[0].at(ts);
    const auto [ox, oy] = walkers[other].at(ts);
    const double to_person = std::hypot(e.x_m - px, e.y_m - py),
                 to_other = std::hypot(e.x_m - ox, e.y_m - oy);
    if (to_other < to_person && to_person > worst_m) worst_m = to_person, worst_t = ts;
  });
  return {worst_m, worst_t};
}

// Someone walking beside the person turns back in front of them, their beacon turned away while they turn
// (their track coasts on, where they no longer are): it shows again a step nearer and aside from the person's
// as their body hides the person, 1.8 m from the robot. Across the line of sight a camera places a beacon
// within millimetres: that step is someone else's, and the person's track is never on them.
TEST(PeopleTracker, ABeaconAStepAsideFromThePersonsIsSomeoneElses) {
  Walker person{[](double ts) {
                  return std::pair{0.4 + 0.5 * ts, 0.0};
                },
                [](double ts) { return ts < 2.8 || ts > 3.4; }};
  Walker turner{[](double ts) {
                  if (ts < 2.8) return std::pair{0.7 + 0.5 * std::min(ts, 2.0), -0.45};
                  return std::pair{1.68 - 0.48 * (ts - 2.8), -0.16 + 0.6 * (ts - 2.8)};
                },
                [](double ts) { return ts < 2.0 || ts >= 2.8; }};
  const auto [worst_m, worst_t] = worst_on_other({person, turner}, 1, 1.0, 5.0);
  EXPECT_LT(worst_m, 0.15) << "the person's estimate was on the one turning back at " << worst_t << " s";
}

// The person held behind someone who walks in front of them; a wearer never seen before (hidden behind the
// one in front until now) steps out beside them, 0.7 m from where the person is walking to. The held track
// takes only what lies within two of its prediction's sigmas: the person, coming out.
TEST(PeopleTracker, SomeoneSteppingOutBesideTheOneWhoHidesThePersonIsNotThem) {
  Walker person{[](double ts) {
                  return std::pair{1.0 + 0.5 * ts, 0.0};
                },
                [](double ts) { return ts < 2.6 || ts > 3.6; }};
  Walker hider{[](double ts) {
                 return std::pair{1.3 + 0.5 * std::min(ts, 2.0), -0.8 + 0.4 * std::clamp(ts - 2.0, 0.0, 2.0)};
               },
               [](double ts) { return ts > 2.0; }};
  Walker stepping{[](double ts) {
                    return std::pair{2.95 + 0.5 * (ts - 3.1), -0.5 + 0.2 * (ts - 3.1)};
                  },
                  [](double ts) { return ts >= 3.1; }};
  const auto [worst_m, worst_t] = worst_on_other({person, hider, stepping}, 2, 3.1, 5.0);
  EXPECT_LT(worst_m, 0.15) << "the person's estimate was on the one stepping out at " << worst_t << " s";
}

// Someone steps in front of the person (0.3 m nearer, hiding them) and turns back; as they do, another
// wearer shows for a moment 0.9 m from them. The one in front, seen a frame ago, cannot have stepped 0.9 m:
// their track keeps their own observation (the assignment would otherwise place both, the newcomer's on the
// one in front and theirs on the held person), and the person comes out on their own track.
TEST(PeopleTracker, ATrackSeenAMomentAgoDoesNotStepToSomeoneNew) {
  Walker person{[](double ts) {
                  return std::pair{1.0 + 0.5 * ts, 0.0};
                },
                [](double ts) { return ts < 2.6 || ts > 3.4; }};
  Walker hider{[](double ts) {
                 if (ts < 3.2) return std::pair{0.7 + 0.5 * ts, std::clamp(2.6 - ts, 0.0, 0.5)};
                 return std::pair{2.3 - 0.6 * (ts - 3.2), 0.75 * (ts - 3.2)};
               },
               [](double ts) { return ts > 1.5; }};
  Walker glimpsed{[](double) {
                    return std::pair{3.0, -0.6};
                  },
                  [](double ts) { return ts >= 3.0 && ts < 3.2; }};
  PeopleTracker t(test_config(), kNoIdentity);
  double off_m = 0, off_t = 0;
  (void)simulate(t, {person, hider, glimpsed}, 5.0, [&](double ts, const TrackEstimate& e) {
    if (ts < 3.6 || !e.valid()) return;
    const auto [px, py] = person.at(ts);
    const double off = std::hypot(e.x_m - px, e.y_m - py);
    if (off > off_m) off_m = off, off_t = ts;
  });
  EXPECT_LT(off_m, 0.3) << "the person's estimate was " << off_m << " m off them at " << off_t << " s";
}

TEST(PeopleTracker, TheLidarReturnOfABodyNearerThanThePersonDoesNotHoldThem) {
  // The person at 3 m ahead hidden from 1 s; a stranger stands in the beam 0.4 m nearer, in view: their
  // lidar return, within the single-target filter's 0.5 m of the person's range, must not hold the person's
  // track.
  Walker person{[](double) { return std::pair{3.0, 0.0}; }, [](double ts) { return ts < 1.0; }};
  Walker stranger{[](double) { return std::pair{2.6, 0.05}; }, [](double ts) { return ts > 0.5; }};
  PeopleTracker t(test_config(), kNoIdentity);
  (void)simulate(t, {person, stranger}, 1.0);
  ASSERT_TRUE(t.estimate().valid());
  ASSERT_NEAR(t.estimate().x_m, 3.0, 0.1);
  TimeNs now = kNsPerSecond + 1000 * kNsPerMs;
  for (int i = 0; i < 75; ++i) {  // 1.5 s of ticks: the stranger's return at 2.6 m
    now += 20 * kNsPerMs;
    t.predict(now, {});
    t.update_lidar(now, 2.6);
  }
  EXPECT_FALSE(t.estimate().valid());
}

}  // namespace
}  // namespace followd::tracking

namespace followd::tracking {
namespace {

constexpr BlinkParams kCode{0.5, 0.1, 0.07};

// Feeds a decoder a beacon's frames at `fps` for `seconds`; returns the time its code was first `want`
// (negative: never), and the code at the end.
std::pair<double, BeaconCode> read_code(double period_s, double phase_s, double fps, double seconds,
                                        BeaconCode want, const std::function<bool(double)>& glitch = {}) {
  BlinkDecoder d;
  double first = -1;
  for (double ts = 0; ts < seconds; ts += 1.0 / fps) {
    bool dark = false;
    if (period_s > 0) dark = std::fmod(ts - phase_s + 100 * period_s, period_s) < 0.1;
    if (glitch && glitch(ts)) dark = !dark;
    d.observe(static_cast<TimeNs>((ts + 1) * 1e9), dark, kCode);
    if (first < 0 && d.code() == want) first = ts;
  }
  return {first, d.code()};
}

TEST(BlinkDecoder, ReadsThePersonsCodeWithinThreePulses) {
  for (double phase : {0.0, 0.13, 0.31, 0.47}) {
    for (double fps : {30.0, 15.0}) {  // every frame, or the whole-frame searches only
      const auto [at, end] = read_code(0.5, phase, fps, 6.0, BeaconCode::kPerson);
      EXPECT_GE(at, 0) << phase << " at " << fps << " fps";
      EXPECT_LE(at, 1.6) << phase << " at " << fps << " fps";
      EXPECT_EQ(end, BeaconCode::kPerson) << phase << " at " << fps << " fps";
    }
  }
}

TEST(BlinkDecoder, ASteadyBeaconOrAnotherCodeIsSomeoneElse) {
  const auto [steady_at, steady] = read_code(0.0, 0.0, 30.0, 3.0, BeaconCode::kOther);
  EXPECT_EQ(steady, BeaconCode::kOther);
  EXPECT_LE(steady_at, 0.75);
  for (double other : {0.8, 1.1, 1.3}) {
    const auto [at, end] = read_code(other, 0.2, 30.0, 8.0, BeaconCode::kOther);
    EXPECT_EQ(end, BeaconCode::kOther) << other;
    EXPECT_GE(at, 0) << other;
    // Never taken for the person on the way.
    EXPECT_LT(read_code(other, 0.2, 30.0, 8.0, BeaconCode::kPerson).first, 0) << other;
  }
}

TEST(BlinkDecoder, AStrayDarkFrameOrAHiddenApexDoesNotLoseTheCode) {
  // One frame's apex missed at 2.3 s (a speck of noise), and the apex hidden for a second from 4 s: the
  // person's code read before stays read.
  auto glitch = [](double ts) { return std::abs(ts - 2.3) < 0.01 || (ts > 4.0 && ts < 5.0); };
  BlinkDecoder d;
  BeaconCode worst = BeaconCode::kPerson;
  for (double ts = 0; ts < 7.0; ts += 1.0 / 30) {
    const bool dark = std::fmod(ts, 0.5) < 0.1 || glitch(ts);
    d.observe(static_cast<TimeNs>((ts + 1) * 1e9), dark, kCode);
    if (ts > 2.0 && d.code() != BeaconCode::kPerson) worst = d.code();
  }
  EXPECT_EQ(worst, BeaconCode::kPerson);
}

TEST(BlinkDecoder, ThePersonsTrackThatTakesASteadyBeaconIsSomeoneElsesWithinAPeriod) {
  BlinkDecoder d;
  double ts = 0;
  for (; ts < 3.0; ts += 1.0 / 30)
    d.observe(static_cast<TimeNs>((ts + 1) * 1e9), std::fmod(ts, 0.5) < 0.1, kCode);
  ASSERT_EQ(d.code(), BeaconCode::kPerson);
  const double switched = ts;
  for (; ts < 5.0 && d.code() == BeaconCode::kPerson; ts += 1.0 / 30)
    d.observe(static_cast<TimeNs>((ts + 1) * 1e9), false, kCode);
  EXPECT_EQ(d.code(), BeaconCode::kOther);
  EXPECT_LE(ts - switched, 0.5 + 0.1 + 0.05);
}

// The person, coded, is hidden for 1.5 s while a stranger with a steady beacon walks on where they were
// heading; the person reappears a metre to the side. Without a code the stranger is where the person would
// reappear and is followed for the rest of the run. With it, the stranger (who stepped into the person's
// gate the moment they vanished, and is taken for them) is dropped once their beacon stays lit through the
// person's next pulse, within a period and a pulse, and the person is followed again.
std::vector<Walker> decoy(double person_code_s) {
  Walker person{[](double ts) {
    return std::pair{2.0, ts < 3.0 ? 0.5 * (ts - 3.0) : -1.0 + 0.3 * (ts - 4.5)};
  }};
  person.seen = [](double ts) { return ts < 3.0 || ts > 4.5; };
  person.blink_period_s = person_code_s;
  person.blink_phase_s = 0.21;
  Walker stranger{[](double ts) { return std::pair{2.0, 0.5 * (ts - 3.0)}; }};
  stranger.seen = [](double ts) { return ts > 3.2; };
  return {person, stranger};
}

TEST(PeopleTracker, TheCodeKeepsTheFollowedPersonThroughADecoy) {
  for (const bool coded : {false, true}) {
    TrackerConfig c = test_config();
    PeopleTracker t(c, kNoIdentity);
    if (coded) t.set_person_code(kCode);
    const std::vector<Walker> w = decoy(coded ? 0.5 : 0.0);
    // Where the followed estimate sits each frame.
    double on_stranger_s = 0, on_person_after_s = 0;
    (void)simulate(t, w, 8.0, [&](double ts, const TrackEstimate& e) {
      if (!e.valid() || e.state != TrackState::kTracking || ts < 3.2) return;
      const auto [sx, sy] = w[1].at(ts);
      const auto [px, py] = w[0].at(ts);
      if (std::hypot(e.x_m - sx, e.y_m - sy) < 0.3) on_stranger_s += 1.0 / 30;
      if (ts > 6.5 && std::hypot(e.x_m - px, e.y_m - py) < 0.3) on_person_after_s += 1.0 / 30;
    });
    if (coded) {
      EXPECT_LE(on_stranger_s, 0.5 + 0.1 + 0.07 + 1.0 / 30);
      EXPECT_GT(on_person_after_s, 1.2) << "followed again within a second and a half of reappearing";
    } else {
      EXPECT_GT(on_stranger_s, 3.0) << "without a code the decoy is the person (the test's premise)";
      EXPECT_EQ(on_person_after_s, 0.0);
    }
  }
}

// Two wearers in view, the person (coded) farther than a stranger whose beacon is steady: while no beacon in
// view shows the person's code the estimate says the code is being read (the follower holds still), the
// person's code is read on them within a second and a half, and from then on it is not being read.
TEST(PeopleTracker, ThePersonsCodeIsReadWithinASecondAndAHalfWhileTheRobotWaits) {
  for (const double phase : {0.0, 0.17, 0.33, 0.49}) {
    PeopleTracker t(test_config(), kNoIdentity);
    t.set_person_code(kCode);
    Walker person{[](double) { return std::pair{2.5, 0.4}; }};
    person.blink_period_s = 0.5;
    person.blink_phase_s = phase;
    Walker stranger{[](double) { return std::pair{1.5, -0.3}; }};
    double read_at = -1, reading_after = -1, on_person_from = -1;
    (void)simulate(t, {person, stranger}, 4.0, [&](double ts, const TrackEstimate& e) {
      if (ts < 0.2) return;
      if (read_at < 0 && !e.reading_code) read_at = ts;
      if (read_at >= 0 && e.reading_code && reading_after < 0) reading_after = ts;
      const bool on_person = e.valid() && std::hypot(e.x_m - 2.5, e.y_m - 0.4) < 0.3;
      if (on_person && on_person_from < 0) on_person_from = ts;
    });
    EXPECT_GE(read_at, 0) << phase;
    EXPECT_LE(read_at, 1.5) << phase;
    EXPECT_LT(reading_after, 0) << phase << ": read, then reading again at " << reading_after;
    EXPECT_GE(on_person_from, 0) << phase;
    EXPECT_LE(on_person_from, read_at + 0.05) << phase;
  }
}

}  // namespace
}  // namespace followd::tracking
