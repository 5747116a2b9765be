// SPDX-License-Identifier: Apache-2.0
// Fault plans: every broken file is refused naming file, line, column and key; a plan's times, periods and
// cycles expand as written; a scenario's faults: are the same; the soak plan covers every kind. The fault
// runner's bookkeeping: a fault noticed late or never recovered from is reported as such.
#include "sim/fault_plan.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>

#include "app/fault_runner.hpp"
#include "sim/scenario.hpp"

namespace followd::sim {
namespace {

namespace fs = std::filesystem;
const fs::path kSource = FOLLOWD_SOURCE_DIR;

TEST(FaultPlan, EveryBrokenFileIsRefusedNamingFileLineAndKey) {
  int n = 0;
  for (const auto& entry : fs::directory_iterator(kSource / "tests/data/faults/bad")) {
    std::ifstream in(entry.path());
    std::string first;
    std::getline(in, first);
    std::smatch m;
    ASSERT_TRUE(std::regex_match(first, m, std::regex(R"(# expect: (\d+:\d+) (\S+) (.+))"))) << entry.path();
    const auto plan = load_fault_plan(entry.path().string(), 3600);
    ASSERT_FALSE(plan) << entry.path();
    const std::string want =
        entry.path().string() + ":" + std::string(m[1]) + ": " + std::string(m[2]) + ": " + std::string(m[3]);
    EXPECT_EQ(plan.error().message.rfind(want, 0), 0u)
        << "want: " << want << "\ngot:  " << plan.error().message;
    ++n;
  }
  EXPECT_GE(n, 14);
}

TEST(FaultPlan, TimesPeriodsAndCyclesExpandAsWritten) {
  const YAML::Node root = YAML::Load(
      "version: 1\n"
      "faults:\n"
      "  - {kind: bumper, at_s: 12}\n"
      "  - {kind: i2c_nak, device: lidar, every_s: 20, from_s: 5, until_s: 45, probability: 0.5}\n"
      "cycle:\n"
      "  every_s: 30\n"
      "  from_s: 100\n"
      "  faults:\n"
      "    - {kind: camera_stall, camera: rear}\n"
      "    - {kind: sighup}\n");
  const auto plan = parse_fault_plan(root, "plan.yaml", 170);
  ASSERT_TRUE(plan) << plan.error().message;
  std::vector<std::string> got;
  for (const FaultEvent& e : *plan) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%g %s %g", e.start_s, e.label().c_str(), e.duration_s);
    got.emplace_back(buf);
  }
  const std::vector<std::string> want = {
      "5 i2c_nak lidar 1",       "12 bumper 0.5", "25 i2c_nak lidar 1",     "45 i2c_nak lidar 1",
      "100 camera_stall rear 2", "130 sighup 0",  "160 camera_stall rear 2"};
  EXPECT_EQ(got, want);
  EXPECT_DOUBLE_EQ((*plan)[0].probability, 0.5);
  EXPECT_DOUBLE_EQ((*plan)[1].probability, 1.0);
}

TEST(FaultPlan, TheSoakPlanCyclesThroughEveryKind) {
  const auto plan = load_fault_plan((kSource / "config/faults/soak.yaml").string(), 3600);
  ASSERT_TRUE(plan) << plan.error().message;
  std::set<FaultKind> kinds;
  for (const FaultEvent& e : *plan) kinds.insert(e.kind);
  EXPECT_EQ(static_cast<int>(kinds.size()), kFaultKinds);
  ASSERT_GE(plan->size(), 59u);  // one a minute from 30 s
  for (std::size_t i = 1; i < plan->size(); ++i) {
    EXPECT_DOUBLE_EQ((*plan)[i].start_s - (*plan)[i - 1].start_s, 60.0);
  }
}

TEST(FaultPlan, AScenarioCarriesItsFaultsAndTheirOcclusions) {
  const fs::path file =
      fs::temp_directory_path() / ("followd-faults-" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(file) << "version: 1\nname: f\nduration_s: 30\nperson:\n  start: [1.1, 0]\n  path:\n"
                         "    - {pause_s: 30}\nfaults:\n  - {kind: occlusion, at_s: 4, duration_s: 2}\n"
                         "  - {kind: bumper, at_s: 10}\n  - {kind: bumper, at_s: 40}\n";
  const auto s = load_scenario(file.string());
  fs::remove(file);
  ASSERT_TRUE(s) << s.error().message;
  ASSERT_EQ(s->faults.size(), 2u);  // the third starts after the scenario's 30 s
  ASSERT_EQ(s->occlusions.size(), 1u);
  EXPECT_DOUBLE_EQ(s->occlusions[0].from_s, 4);
  EXPECT_DOUBLE_EQ(s->occlusions[0].to_s, 6);
}

// The runner against hand-made robot states: a bumper the base reports within one feedback period is noticed
// in time, two periods late is not; a robot that follows again recovers, one that never does never recovers.
app::FaultRecord run_bumper(double seen_after_s, bool follows_again) {
  Config config;
  FaultEvent e;
  e.kind = FaultKind::kBumper;
  e.start_s = 1.0;
  e.duration_s = 0.5;
  app::FaultRunner runner({e}, config, 0.001);
  int started = 0, ended = 0;
  for (int ms = 0; ms <= 6000; ++ms) {
    app::RobotState s;
    s.t_s = ms / 1000.0;
    s.base.link = kobuki::LinkState::kUp;
    s.base.bumper = (s.t_s >= e.start_s + seen_after_s && s.t_s < e.end_s() + 0.02) ? 0x02 : 0;
    const bool following = s.t_s < e.start_s || (follows_again && s.t_s > e.end_s() + 1.2);
    s.rec.now_ns = s_to_ns(s.t_s);
    s.rec.state = following ? control::FollowerState::kFollow : control::FollowerState::kSafetyStop;
    s.rec.estimate.state = tracking::TrackState::kTracking;
    s.rec.estimate.last_update_ns = s.rec.now_ns;
    s.rec.command.v_mps = following ? 0.4 : 0.0;
    runner.apply(
        s,
        [&](const FaultEvent& f, bool on) {
          EXPECT_EQ(f.kind, FaultKind::kBumper);
          (on ? started : ended)++;
          return true;
        },
        [](bool) {});
    runner.observe(s);
  }
  EXPECT_EQ(started, 1);
  EXPECT_EQ(ended, 1);
  return runner.records().front();
}

TEST(FaultRunner, NoticeAndRecoveryAreMeasuredAgainstTheirBounds) {
  const app::FaultRecord on_time = run_bumper(0.015, true);
  EXPECT_TRUE(on_time.noticed_in_time());
  EXPECT_NEAR(on_time.notice_delay_s(), 0.015, 1e-6);
  EXPECT_TRUE(on_time.recovered_in_time());
  EXPECT_NEAR(on_time.recover_delay_s(), 1.201, 1e-6);
  EXPECT_NEAR(on_time.max_v_mps, 0.4, 1e-9);  // the command as the fault started, before the stop

  const app::FaultRecord late = run_bumper(0.045, true);
  EXPECT_FALSE(late.noticed_in_time());
  EXPECT_NEAR(late.notice_delay_s(), 0.045, 1e-6);

  const app::FaultRecord stuck = run_bumper(0.015, false);
  EXPECT_TRUE(stuck.noticed_in_time());
  EXPECT_FALSE(stuck.recovered_in_time());
  EXPECT_LT(stuck.recovered_s, 0);
}

}  // namespace
}  // namespace followd::sim
