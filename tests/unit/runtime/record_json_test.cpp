// SPDX-License-Identifier: Apache-2.0
// The replay's records read back exactly as they were written, and a broken one names the field.
#include "runtime/record_json.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <random>

namespace followd::runtime {
namespace {

TEST(RecordJson, ATickReadsBackBitForBit) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  for (int i = 0; i < 200; ++i) {
    TickSnapshot s;
    s.tick.seq = rng();
    s.in.now_ns = 1'000'000'000 + static_cast<TimeNs>(rng() % 1'000'000'000'000);
    s.in.start_ns = s.in.now_ns - static_cast<TimeNs>(rng() % 1'000'000'000);
    s.in.period_ns = 20'000'000 + static_cast<TimeNs>(rng() % 1000);
    s.in.missed = static_cast<std::int64_t>(rng() % 3);
    s.in.newest_frame_ns = s.in.now_ns - 33'000'000;
    s.in.base.stamp_ns = s.in.now_ns - 5'000'000;
    s.in.base.link = static_cast<kobuki::LinkState>(rng() % 5);
    s.in.base.pose = {u(rng), u(rng), u(rng) / 300};
    s.in.base.bumper = static_cast<std::uint8_t>(rng() % 8);
    s.in.base.battery = static_cast<kobuki::BatteryLevel>(rng() % 3);
    s.in.base.odometry_discontinuities = rng() % 4;
    s.in.has_imu = i % 2 == 0;
    s.in.imu.stamp_ns = s.in.now_ns - 7;
    s.in.imu.health = bno055::Health::kDegraded;
    s.in.has_lidar = i % 3 == 0;
    s.in.lidar.stamp_ns = s.in.now_ns - 11;
    s.in.lidar.valid = true;
    s.in.lidar.range_m = std::abs(u(rng)) / 100;
    s.applied_count = static_cast<std::uint8_t>(rng() % 5);
    for (std::size_t k = 0; k < s.applied_count; ++k)
      s.applied[k] = {k % 2 ? CameraId::kRear : CameraId::kFront, rng()};
    s.tick.state = static_cast<control::FollowerState>(rng() % 6);
    s.tick.safety_reasons = static_cast<std::uint32_t>(rng());
    s.tick.command = {u(rng) / 1000, u(rng) / 1000};
    s.tick.wanted = {u(rng) / 1000, u(rng) / 1000};
    s.tick.follow_hold_changes = static_cast<std::uint32_t>(rng() % 100000);
    s.tick.identity_switches = rng() % 1000;
    const auto t = replay_tick_from_json(replay_tick_json(s));
    ASSERT_TRUE(t) << t.error().message;
    EXPECT_EQ(t->seq, s.tick.seq);
    EXPECT_EQ(t->in.now_ns, s.in.now_ns);
    EXPECT_EQ(t->in.start_ns, s.in.start_ns);
    EXPECT_EQ(t->in.period_ns, s.in.period_ns);
    EXPECT_EQ(t->in.missed, s.in.missed);
    EXPECT_EQ(t->in.newest_frame_ns, s.in.newest_frame_ns);
    EXPECT_EQ(t->in.base.link, s.in.base.link);
    EXPECT_EQ(std::memcmp(&t->in.base.pose.x_m, &s.in.base.pose.x_m, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&t->in.base.pose.y_m, &s.in.base.pose.y_m, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&t->in.base.pose.yaw_rad, &s.in.base.pose.yaw_rad, sizeof(double)), 0);
    EXPECT_EQ(t->in.base.bumper, s.in.base.bumper);
    EXPECT_EQ(t->in.base.battery, s.in.base.battery);
    EXPECT_EQ(t->in.base.odometry_discontinuities, s.in.base.odometry_discontinuities);
    EXPECT_EQ(t->in.has_imu, s.in.has_imu);
    EXPECT_EQ(t->in.has_lidar, s.in.has_lidar);
    if (s.in.has_imu) {
      EXPECT_EQ(t->in.imu.health, s.in.imu.health);
    }
    if (s.in.has_lidar) {
      EXPECT_EQ(t->in.lidar.range_m, s.in.lidar.range_m);
    }
    ASSERT_EQ(t->applied.size(), s.applied_count);
    for (std::size_t k = 0; k < s.applied_count; ++k)
      EXPECT_EQ(t->applied[k].frame_seq, s.applied[k].frame_seq);
    EXPECT_EQ(t->state, s.tick.state);
    EXPECT_EQ(t->safety_reasons, s.tick.safety_reasons);
    EXPECT_EQ(t->command.v_mps, s.tick.command.v_mps);
    EXPECT_EQ(t->command.w_radps, s.tick.command.w_radps);
    EXPECT_EQ(t->wanted.v_mps, s.tick.wanted.v_mps);
    EXPECT_EQ(t->follow_hold_changes, s.tick.follow_hold_changes);
    EXPECT_EQ(t->identity_switches, s.tick.identity_switches);
    EXPECT_EQ(t->tracked, s.tick.estimate.valid());
  }
}

TEST(RecordJson, AnObservationReadsBackBitForBit) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-20.f, 20.f);
  for (int i = 0; i < 500; ++i) {
    TargetObservation o;
    o.stamp_ns = 123'456'789'012 + i;
    o.camera = i % 2 ? CameraId::kRear : CameraId::kFront;
    o.detector = i % 3 ? DetectorKind::kIrBeacon : DetectorKind::kAruco;
    o.quality = std::abs(u(rng)) / 20;
    o.count = static_cast<std::uint8_t>(1 + i % 4);
    for (std::size_t k = 0; k < o.count; ++k) o.candidates[k] = {u(rng), u(rng), std::abs(u(rng)) / 7};
    o.frame_seq = static_cast<std::uint64_t>(i) * 7919;
    o.identity = i % 5 ? kNoIdentity : 7;
    o.apex_dark = i % 7 == 0;
    const auto r = observation_from_json(observation_json(o));
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r->stamp_ns, o.stamp_ns);
    EXPECT_EQ(r->camera, o.camera);
    EXPECT_EQ(r->detector, o.detector);
    EXPECT_EQ(r->quality, o.quality);
    ASSERT_EQ(r->count, o.count);
    for (std::size_t k = 0; k < o.count; ++k) {
      EXPECT_EQ(r->candidates[k].x_m, o.candidates[k].x_m);
      EXPECT_EQ(r->candidates[k].y_m, o.candidates[k].y_m);
      EXPECT_EQ(r->candidates[k].reprojection_px, o.candidates[k].reprojection_px);
    }
    EXPECT_EQ(r->frame_seq, o.frame_seq);
    EXPECT_EQ(r->identity, o.identity);
    EXPECT_EQ(r->apex_dark, o.apex_dark);
  }
}

TEST(RecordJson, ABrokenRecordNamesWhatIsWrong) {
  auto tick_error = [](const std::string& json) {
    const auto t = replay_tick_from_json(json);
    return t ? std::string("(read)") : t.error().message;
  };
  EXPECT_NE(tick_error("{not json").find("not JSON"), std::string::npos);
  EXPECT_NE(tick_error("[1, 2]").find("not a JSON object"), std::string::npos);
  TickSnapshot s;
  s.in.now_ns = 5;
  std::string good = replay_tick_json(s);
  ASSERT_EQ(tick_error(good), "(read)");
  std::string no_base = good;
  no_base.replace(no_base.find("\"base\""), 6, "\"bass\"");
  EXPECT_NE(tick_error(no_base).find("base: missing"), std::string::npos) << tick_error(no_base);
  std::string bad_link = good;
  bad_link.replace(bad_link.find("\"link\":0"), 8, "\"link\":9");
  EXPECT_NE(tick_error(bad_link).find("base.link: 9 is out of range"), std::string::npos)
      << tick_error(bad_link);
  std::string bad_x = good;
  bad_x.replace(bad_x.find("\"x_m\":0"), 7, "\"x_m\":\"far\"");
  EXPECT_NE(tick_error(bad_x).find("base.x_m: 'far' is not valid"), std::string::npos) << tick_error(bad_x);
  const auto o = observation_from_json(R"({"timestamp":{"sec":1,"nsec":0},"camera":"left","detector":"ir",)"
                                       R"("frame_seq":1,"quality":1,"candidates":[]})");
  ASSERT_FALSE(o);
  EXPECT_NE(o.error().message.find("camera: 'left' is not front or rear"), std::string::npos)
      << o.error().message;
  const auto f = replay_frame_from_json(R"({"camera":0,"stamp_ns":1,"seq":2})");
  ASSERT_FALSE(f);
  EXPECT_NE(f.error().message.find("after_tick: missing"), std::string::npos) << f.error().message;
}

}  // namespace
}  // namespace followd::runtime
