// SPDX-License-Identifier: Apache-2.0
// The telemetry log: whole JSON lines, decimation, state and safety events, rotation with a bounded number
// of files, and a clear error for a directory it cannot write.
#include "runtime/telemetry.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace followd::runtime {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

TelemetryRecord tick(std::uint64_t seq, control::FollowerState state, std::uint32_t reasons = 0) {
  TelemetryRecord r;
  r.tick.seq = seq;
  r.tick.now_ns = static_cast<TimeNs>(seq) * 20 * kNsPerMs;
  r.tick.state = state;
  r.tick.safety_reasons = reasons;
  r.robot_x_m = 0.01 * static_cast<double>(seq);
  return r;
}

class TelemetryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("followd-telemetry-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST(TelemetryLine, IsOneJsonObjectWithTheTrackedTarget) {
  TelemetryRecord r = tick(7, control::FollowerState::kFollow);
  r.tick.estimate.state = tracking::TrackState::kTracking;
  r.tick.estimate.x_m = 1.5;
  r.tick.estimate.range_m = 1.5;
  r.tick.estimate.last_camera = CameraId::kRear;
  r.tick.command.v_mps = 0.25;
  r.tick.wanted.w_radps = std::nan("");  // JSON has no NaN: null
  const YAML::Node n = YAML::Load(telemetry_line(r, 0));
  EXPECT_EQ(n["format"].as<int>(), kTelemetryFormat);
  EXPECT_DOUBLE_EQ(n["t_s"].as<double>(), 0.14);
  EXPECT_EQ(n["seq"].as<int>(), 7);
  EXPECT_EQ(n["state"].as<std::string>(), "follow");
  EXPECT_DOUBLE_EQ(n["target"]["range_m"].as<double>(), 1.5);
  EXPECT_EQ(n["target"]["camera"].as<std::string>(), "rear");
  EXPECT_DOUBLE_EQ(n["v_mps"].as<double>(), 0.25);
  EXPECT_TRUE(n["w_wanted_radps"].IsNull());
  EXPECT_EQ(n["safety"].as<std::string>(), "none");

  r.tick.estimate.state = tracking::TrackState::kNone;
  EXPECT_TRUE(YAML::Load(telemetry_line(r, 0))["target"].IsNull());
}

TEST_F(TelemetryTest, DecimatesTicksAndRecordsEveryChange) {
  TelemetryOptions o;
  o.path = (dir_ / "sub" / "telemetry.jsonl").string();  // the directory is created
  o.every_ticks = 5;
  {
    TelemetryLog log(o);
    ASSERT_TRUE(log.open(0));
    log.start();
    for (std::uint64_t k = 0; k < 20; ++k) {
      const auto state = k < 12 ? control::FollowerState::kFollow : control::FollowerState::kSearch;
      log.push(tick(k, state, k == 3 ? static_cast<std::uint32_t>(control::kBumper) : 0u));
    }
    log.stop();
    EXPECT_EQ(log.dropped(), 0u);
  }
  const auto lines = lines_of(o.path);
  std::vector<std::uint64_t> ticks;
  std::vector<std::string> events;
  for (const std::string& l : lines) {
    const YAML::Node n = YAML::Load(l);  // every line parses on its own
    if (n["event"]) {
      events.push_back(n["event"].as<std::string>() + ":" +
                       (n["to"] ? n["to"].as<std::string>() : std::string("-")));
    } else {
      ticks.push_back(n["seq"].as<std::uint64_t>());
    }
  }
  EXPECT_EQ(ticks, (std::vector<std::uint64_t>{0, 5, 10, 15}));
  EXPECT_EQ(events, (std::vector<std::string>{"start:-", "safety:bumper", "safety:none", "state:search"}));
}

TEST_F(TelemetryTest, RotatesKeepingTheConfiguredNumberOfFiles) {
  TelemetryOptions o;
  o.path = (dir_ / "telemetry.jsonl").string();
  o.max_bytes = 4096;
  o.files = 3;
  TelemetryLog log(o);
  ASSERT_TRUE(log.open(0));
  log.start();
  std::uint64_t seq = 0;
  // Push in bursts that the writer drains, so that nothing is dropped and rotation happens many times.
  for (int burst = 0; burst < 4; ++burst) {
    for (int k = 0; k < 500; ++k) log.push(tick(seq++, control::FollowerState::kFollow));
    for (int wait = 0; wait < 1000 && log.written_lines() < seq; ++wait) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  log.stop();
  EXPECT_EQ(log.dropped(), 0u);
  EXPECT_GE(log.rotations(), 3u);
  EXPECT_TRUE(fs::exists(o.path));
  EXPECT_TRUE(fs::exists(o.path + ".1"));
  EXPECT_TRUE(fs::exists(o.path + ".2"));
  EXPECT_FALSE(fs::exists(o.path + ".3"));
  // Each file holds whole records within its size bound, and the newest ones are continuous.
  std::uint64_t last = 0;
  bool first = true;
  for (const std::string& name : {o.path + ".2", o.path + ".1", o.path}) {
    EXPECT_LE(fs::file_size(name), o.max_bytes) << name;
    for (const std::string& l : lines_of(name)) {
      const YAML::Node n = YAML::Load(l);
      if (n["event"]) continue;
      const auto s = n["seq"].as<std::uint64_t>();
      if (!first) {
        EXPECT_EQ(s, last + 1) << name;
      }
      first = false;
      last = s;
    }
  }
  EXPECT_EQ(last, seq - 1);
}

TEST_F(TelemetryTest, AFullQueueDropsAndCounts) {
  TelemetryOptions o;
  o.path = (dir_ / "telemetry.jsonl").string();
  TelemetryLog log(o);
  ASSERT_TRUE(log.open(0));
  // Not started: nothing drains, so the queue fills and the rest are dropped, not blocked on.
  for (std::uint64_t k = 0; k < 3000; ++k) log.push(tick(k, control::FollowerState::kFollow));
  EXPECT_GT(log.dropped(), 0u);
  log.stop();
  EXPECT_EQ(log.written_lines() + log.dropped(), 3000u);
}

TEST_F(TelemetryTest, AnUnwritableDirectoryIsAnErrorNamingThePath) {
  fs::create_directories(dir_);
  std::ofstream(dir_ / "file") << "x";
  TelemetryOptions o;
  o.path = (dir_ / "file" / "telemetry.jsonl").string();
  TelemetryLog log(o);
  const Status st = log.open(0);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find(o.path), std::string::npos) << st.error().message;
}

}  // namespace
}  // namespace followd::runtime
