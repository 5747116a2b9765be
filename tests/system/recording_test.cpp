// SPDX-License-Identifier: Apache-2.0
// The flight recorder's files as an independent reader sees them: `followd sim --record` in lockstep with
// rendered IR frames, read by the MCAP project's own TypeScript reader (tests/mcap/check_mcap.js, with
// Debian's nodejs): every channel with its schema, message counts, time order, CRCs, and each Foxglove-typed
// message valid against Foxglove's published schemas; a copy cut short reads up to its last complete chunk; a
// copy with a flipped byte fails its CRC.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "run_process.hpp"

namespace fs = std::filesystem;

namespace followd::test {
namespace {

struct Checked {
  int exit_code = -1;
  YAML::Node summary;
  std::string out;
};

Checked check_mcap(const fs::path& file, bool stream) {
  const fs::path script = fs::path(FOLLOWD_SOURCE_DIR) / "tests" / "mcap" / "check_mcap.js";
  const fs::path out = file.string() + (stream ? ".stream.json" : ".json");
  const std::string cmd = "node " + script.string() + (stream ? " --stream " : " ") + file.string() + " >" +
                          out.string() + " 2>&1";
  Checked c;
  const int rc = std::system(cmd.c_str());
  c.exit_code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  std::ifstream in(out);
  std::stringstream ss;
  ss << in.rdbuf();
  c.out = ss.str();
  try {
    c.summary = YAML::Load(c.out);
  } catch (const YAML::Exception&) {
  }
  return c;
}

class Recording : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("followd-recording-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    file_ = dir_ / "run.mcap";
    run_ = run_followd({"sim", "--lockstep", "--scenario", "stranger-crossing", "--duration", "6", "--set",
                        "sim_cameras=rendered", "--set", "detector=ir", "--record", file_.string(),
                        "--report", (dir_ / "report").string()},
                       240.0);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static inline fs::path dir_, file_;
  static inline ProcessResult run_;
};

TEST_F(Recording, TheMcapReaderReadsEveryChannelAndEveryMessageIsValid) {
  ASSERT_EQ(run_.exit_code, 0) << run_.err;
  ASSERT_TRUE(fs::exists(file_)) << run_.err;
  EXPECT_FALSE(fs::exists(file_.string() + ".part"));
  const Checked c = check_mcap(file_, false);
  ASSERT_EQ(c.exit_code, 0) << c.out;
  ASSERT_TRUE(c.summary["channels"]) << c.out;
  EXPECT_EQ(c.summary["problems"].size(), 0u) << c.out;
  const YAML::Node ch = c.summary["channels"];
  // Six seconds at 50 Hz ticks and 30 frames/s per camera; every Foxglove type validated.
  const std::map<std::string, std::pair<std::string, int>> want = {
      {"/tf", {"foxglove.FrameTransforms", 290}},
      {"/camera/front", {"foxglove.CompressedImage", 170}},
      {"/camera/rear", {"foxglove.CompressedImage", 170}},
      {"/tracks", {"foxglove.SceneUpdate", 290}},
      {"/log", {"foxglove.Log", 3}},
      {"/sim/world", {"foxglove.SceneUpdate", 55}},
      {"/follow", {"followd.Tick", 290}},
      {"/detections", {"followd.Observation", 150}},
      {"/kobuki", {"followd.KobukiFeedback", 250}},
      {"/imu", {"followd.Imu", 200}},
      {"/lidar", {"followd.Lidar", 250}},
      {"/camera/front/annotations", {"foxglove.ImageAnnotations", 170}},
      {"/camera/rear/annotations", {"foxglove.ImageAnnotations", 170}}};
  for (const auto& [topic, expect] : want) {
    const YAML::Node t = ch[topic];
    ASSERT_TRUE(t) << topic << " missing: " << c.out;
    EXPECT_EQ(t["schema"].as<std::string>(), expect.first) << topic;
    EXPECT_EQ(t["encoding"].as<std::string>(), "json") << topic;
    EXPECT_EQ(t["schema_encoding"].as<std::string>(), "jsonschema") << topic;
    EXPECT_GE(t["messages"].as<int>(), expect.second) << topic;
    EXPECT_EQ(t["invalid"].as<int>(), 0) << topic;
    if (expect.first.starts_with("foxglove.")) {
      EXPECT_TRUE(t["validated"].as<bool>()) << topic;
    }
  }
  EXPECT_GE(c.summary["chunks"].as<int>(), 10);
  EXPECT_EQ(c.summary["library"].as<std::string>(), "followd");
  // The effective config, each key's value as YAML writes it.
  EXPECT_EQ(c.summary["metadata"]["config"]["beacon.threshold"].as<std::string>(), "200");
  EXPECT_EQ(c.summary["metadata"]["config"]["sim_cameras"].as<std::string>(), "\"rendered\"");
}

TEST_F(Recording, AFileCutShortReadsUpToItsLastCompleteChunk) {
  ASSERT_EQ(run_.exit_code, 0) << run_.err;
  const Checked whole = check_mcap(file_, true);
  ASSERT_EQ(whole.exit_code, 0) << whole.out;
  EXPECT_TRUE(whole.summary["complete"].as<bool>()) << whole.out;
  // As the process killed while writing leaves it: the first 60 % of the bytes.
  const fs::path cut = dir_ / "cut.mcap";
  {
    std::ifstream in(file_, std::ios::binary);
    std::ofstream out(cut, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() * 6 / 10));
  }
  const Checked c = check_mcap(cut, true);
  ASSERT_TRUE(c.summary["messages"]) << c.out;
  EXPECT_EQ(c.exit_code, 0) << c.out;
  EXPECT_FALSE(c.summary["complete"].as<bool>()) << c.out;
  const int total = whole.summary["messages"].as<int>(), read = c.summary["messages"].as<int>();
  // Everything up to the last complete chunk (a chunk is at most 1 MiB, a few frames): more than half.
  EXPECT_GT(read, total / 2) << c.out;
  EXPECT_LT(read, total);
  EXPECT_GE(c.summary["channels"]["/camera/front"]["messages"].as<int>(), 80) << c.out;
}

TEST_F(Recording, FollowdPlotDrawsTheRecording) {
  ASSERT_EQ(run_.exit_code, 0) << run_.err;
  const std::string png = (dir_ / "plot.png").string();
  const ProcessResult r = run_followd({"plot", file_.string(), "--output", png}, 60.0);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(png));
  // Its /follow channel holds the ticks: six seconds of them.
  EXPECT_NE(r.out.find("person tracked in"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("follow"), std::string::npos) << r.out;
}

YAML::Node replay_report(const fs::path& report) {
  try {
    return YAML::LoadFile(report.string());
  } catch (const YAML::Exception&) {
    return YAML::Node();
  }
}

// Replayed with its own config, the recording comes out as it went in: every frame's detections identical,
// every command within 1e-9 (here: equal), every state the same; the replay's own recording reads.
TEST_F(Recording, ReplayedWithItsOwnConfigItReproducesTheRun) {
  ASSERT_EQ(run_.exit_code, 0) << run_.err;
  const fs::path report = dir_ / "replay.json", out = dir_ / "replayed.mcap";
  const ProcessResult r =
      run_followd({"replay", file_.string(), "--report", report.string(), "--record", out.string()}, 240.0);
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const YAML::Node j = replay_report(report);
  ASSERT_TRUE(j["ticks"]) << r.out;
  const int ticks = j["ticks"].as<int>();
  EXPECT_GE(ticks, 290);
  for (const char* cam : {"front", "rear"}) {
    const YAML::Node c = j["cameras"][cam];
    EXPECT_GE(c["frames"].as<int>(), 170) << cam;
    EXPECT_EQ(c["missing"].as<int>(), 0) << cam;
    EXPECT_EQ(c["identical"].as<int>(), c["detected"].as<int>()) << cam << ": " << r.out;
    EXPECT_EQ(c["differ"].as<int>() + c["recorded_only"].as<int>() + c["replayed_only"].as<int>(), 0) << cam;
  }
  EXPECT_GE(j["cameras"]["front"]["detected"].as<int>(), 150) << r.out;
  EXPECT_EQ(j["recorded_observations"].as<int>(), j["replayed_observations"].as<int>());
  EXPECT_EQ(j["stand_ins"].as<int>(), 0);
  EXPECT_EQ(j["commands_equal"].as<int>(), ticks) << r.out;
  EXPECT_LE(j["max_dv_mps"].as<double>(), 1e-9);
  EXPECT_LE(j["max_dw_radps"].as<double>(), 1e-9);
  EXPECT_EQ(j["states_differ"].as<int>(), 0);
  EXPECT_TRUE(j["identical"].as<bool>()) << r.out;
  EXPECT_GT(j["recorded_states"]["follow"].as<int>(), 100) << r.out;
  // The run's measures (app/run_report's) come out the same on the replayed ticks.
  const YAML::Node m = j["measures"];
  for (const char* k : {"tracked", "lost_s", "follow_hold_changes", "identity_switches", "max_v_mps"}) {
    EXPECT_EQ(m["recorded"][k].as<double>(), m["replayed"][k].as<double>()) << k;
  }
  EXPECT_GT(m["recorded"]["tracked"].as<double>(), 0.9);
  // Both side by side in a recording the MCAP reader reads.
  const Checked c = check_mcap(out, false);
  ASSERT_EQ(c.exit_code, 0) << c.out;
  EXPECT_EQ(c.summary["channels"]["/follow"]["messages"].as<int>(), ticks) << c.out;
  EXPECT_EQ(c.summary["channels"]["/replay/diff"]["messages"].as<int>(), ticks) << c.out;
  EXPECT_GE(c.summary["channels"]["/recorded/follow"]["messages"].as<int>(), ticks) << c.out;
  EXPECT_GE(c.summary["channels"]["/detections"]["messages"].as<int>(), 150) << c.out;
}

// With the beacon's threshold at 255 nothing is detected: from the start, the robot never sees the person;
// taken as a reload at 2 s, it loses them there and would have searched.
TEST_F(Recording, ReplayedWithTheThresholdAt255ItDetectsNothingAndWouldHaveSearched) {
  ASSERT_EQ(run_.exit_code, 0) << run_.err;
  const fs::path report = dir_ / "replay-255.json";
  const ProcessResult r = run_followd(
      {"replay", file_.string(), "--set", "beacon.threshold=255", "--report", report.string()}, 240.0);
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const YAML::Node j = replay_report(report);
  ASSERT_TRUE(j["ticks"]) << r.out;
  EXPECT_EQ(j["replayed_observations"].as<int>(), 0) << r.out;
  EXPECT_EQ(j["cameras"]["front"]["identical"].as<int>(), 0);
  EXPECT_GE(j["cameras"]["front"]["recorded_only"].as<int>(), 150);
  EXPECT_FALSE(j["replayed_states"]["follow"]) << r.out;
  EXPECT_FALSE(j["identical"].as<bool>());
  EXPECT_NE(r.out.find("replayed none"), std::string::npos) << r.out;

  const fs::path reload = dir_ / "replay-255-at-2.json";
  const ProcessResult at = run_followd({"replay", file_.string(), "--set", "beacon.threshold=255",
                                        "--reload-at", "2", "--report", reload.string()},
                                       240.0);
  ASSERT_EQ(at.exit_code, 0) << at.err << at.out;
  const YAML::Node k = replay_report(reload);
  ASSERT_TRUE(k["ticks"]) << at.out;
  EXPECT_NEAR(k["reloaded_at_s"].as<double>(), 2.0, 0.021);
  EXPECT_GE(k["cameras"]["front"]["identical"].as<int>(), 50) << "the frames before the reload";
  EXPECT_GE(k["cameras"]["front"]["recorded_only"].as<int>(), 100) << "the frames after it";
  EXPECT_GT(k["replayed_states"]["search"].as<int>(), 10) << at.out;
  EXPECT_GT(k["measures"]["replayed"]["lost_s"].as<double>(),
            k["measures"]["recorded"]["lost_s"].as<double>() + 1.0)
      << at.out;
  EXPECT_GT(k["first_difference_s"].as<double>(), 2.0);
}

// A recording cut short replays up to its last complete chunk and says so.
TEST_F(Recording, AFileCutShortReplaysUpToItsLastCompleteChunk) {
  ASSERT_EQ(run_.exit_code, 0) << run_.err;
  const fs::path cut = dir_ / "cut-for-replay.mcap";
  {
    std::ifstream in(file_, std::ios::binary);
    std::ofstream out(cut, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  }
  const fs::path report = dir_ / "replay-cut.json";
  const ProcessResult r = run_followd({"replay", cut.string(), "--report", report.string()}, 240.0);
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.err.find("replayed up to there"), std::string::npos) << r.err;
  const YAML::Node j = replay_report(report);
  ASSERT_TRUE(j["ticks"]) << r.out;
  EXPECT_GT(j["ticks"].as<int>(), 50);
  EXPECT_LT(j["to_s"].as<double>(), 5.0);
  EXPECT_EQ(j["commands_equal"].as<int>(), j["ticks"].as<int>()) << r.out;
}

TEST_F(Recording, AFlippedByteFailsItsChunksCrc) {
  ASSERT_EQ(run_.exit_code, 0) << run_.err;
  const fs::path bad = dir_ / "flipped.mcap";
  fs::copy_file(file_, bad, fs::copy_options::overwrite_existing);
  {
    std::fstream f(bad, std::ios::binary | std::ios::in | std::ios::out);
    f.seekg(static_cast<std::streamoff>(fs::file_size(bad) / 3));
    char b = 0;
    f.read(&b, 1);
    f.seekp(static_cast<std::streamoff>(fs::file_size(bad) / 3));
    b = static_cast<char>(b ^ 0x20);
    f.write(&b, 1);
  }
  const Checked c = check_mcap(bad, false);
  EXPECT_EQ(c.exit_code, 1) << c.out;
  EXPECT_NE(c.out.find("CRC"), std::string::npos) << c.out;
}

}  // namespace
}  // namespace followd::test

namespace followd::test {
namespace {

// recorder.mode events in a real-time run: a bumper fault at 8 s gives one file, from pre_s before it to
// post_s after, with every channel the daemon records, and the event named in its metadata.
void expect_one_file_around_the_bumper(const std::string& cameras, const std::vector<std::string>& channels) {
  const fs::path dir = fs::temp_directory_path() / ("followd-events-" + cameras + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    std::ofstream plan(dir / "bump.yaml");
    plan << "version: 1\nfaults:\n  - {kind: bumper, at_s: 8, duration_s: 0.5}\n";
  }
  const ProcessResult r = run_followd(
      {"sim", "--scenario", "straight", "--duration", "13", "--faults", (dir / "bump.yaml").string(), "--set",
       "recorder.mode=events", "--set", "recorder.pre_s=3", "--set", "recorder.post_s=2", "--set",
       "sim_cameras=" + cameras, "--report", (dir / "report").string()},
      120.0);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir / "report" / "recordings")) files.push_back(e.path());
  ASSERT_EQ(files.size(), 1u) << r.err;
  ASSERT_EQ(files[0].extension(), ".mcap") << files[0];
  const Checked c = check_mcap(files[0], false);
  ASSERT_EQ(c.exit_code, 0) << c.out;
  for (const std::string& topic : channels) {
    ASSERT_TRUE(c.summary["channels"][topic]) << topic << ": " << c.out;
    EXPECT_GT(c.summary["channels"][topic]["messages"].as<int>(), 0) << topic;
  }
  const YAML::Node event = c.summary["metadata"]["event"];
  ASSERT_TRUE(event) << c.out;
  EXPECT_NE(event["what"].as<std::string>().find("bumper"), std::string::npos) << c.out;
  const double at = std::stod(event["t_ns"].as<std::string>()) / 1e9;
  const double first = c.summary["first_ns"].as<double>() / 1e9,
               last = c.summary["last_ns"].as<double>() / 1e9;
  EXPECT_NEAR(at - first, 3.0, 0.15) << "pre_s before the event";
  EXPECT_NEAR(last - at, 2.0, 0.15) << "post_s after the event";
  // Ticks all through it at 50 Hz.
  EXPECT_GE(c.summary["channels"]["/follow"]["messages"].as<int>(), 240);
  // It replays: the frames it kept (5 a second) through the frame processing, the rest's observations as
  // recorded; the tracker starts afresh at the file's first tick, so the first ticks differ, the bumper's
  // safety stop does not.
  const fs::path report = dir / "replay.json";
  const ProcessResult rp = run_followd({"replay", files[0].string(), "--report", report.string()}, 240.0);
  ASSERT_EQ(rp.exit_code, 0) << rp.err << rp.out;
  const YAML::Node j = YAML::LoadFile(report.string());
  EXPECT_GE(j["ticks"].as<int>(), 240);
  EXPECT_GT(j["stand_ins"].as<int>(), 0) << rp.out;
  if (cameras == "rendered") {
    EXPECT_GT(j["cameras"]["front"]["frames"].as<int>(), 15) << rp.out;
  }
  EXPECT_GT(j["recorded_states"]["safety_stop"].as<int>(), 10) << rp.out;
  EXPECT_EQ(j["replayed_states"]["safety_stop"].as<int>(), j["recorded_states"]["safety_stop"].as<int>())
      << rp.out;
  fs::remove_all(dir);
}

TEST(RecorderEvents, ABumperFaultGivesOneFileAroundItWithEveryChannel) {
  expect_one_file_around_the_bumper("rendered", {"/tf", "/camera/front", "/camera/rear", "/tracks", "/log",
                                                 "/follow", "/detections", "/kobuki", "/imu", "/lidar"});
}

// The same without frames (detections from ground truth), for the sanitizer builds.
TEST(RecorderEventsSynthetic, ABumperFaultGivesOneFileAroundIt) {
  expect_one_file_around_the_bumper(
      "synthetic", {"/tf", "/tracks", "/log", "/follow", "/detections", "/kobuki", "/imu", "/lidar"});
}

}  // namespace
}  // namespace followd::test

namespace followd::test {
namespace {

// A lockstep run recorded whole with synthetic cameras (no frames: detections from ground truth), for the
// sanitizer builds: the recorder waits for room rather than drop, and the reader finds every tick.
// A run with synthetic cameras has no frames: the replay applies the recorded observations, and the ticks
// come out as recorded; what is wrong with a replay's input is said, with its exit code.
TEST(RecordingSynthetic, ARunWithoutFramesReplaysFromItsObservationsAndBadInputIsNamed) {
  const fs::path dir = fs::temp_directory_path() / ("followd-replay-synthetic-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path file = dir / "run.mcap", report = dir / "replay.json", out = dir / "replayed.mcap";
  const ProcessResult sim = run_followd({"sim", "--lockstep", "--scenario", "stop-and-go", "--duration", "6",
                                         "--record", file.string(), "--report", (dir / "report").string()},
                                        240.0);
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  const ProcessResult r =
      run_followd({"replay", file.string(), "--report", report.string(), "--record", out.string()}, 240.0);
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const YAML::Node j = YAML::LoadFile(report.string());
  EXPECT_GE(j["ticks"].as<int>(), 290);
  EXPECT_EQ(j["cameras"]["front"]["frames"].as<int>(), 0);
  EXPECT_GT(j["stand_ins"].as<int>(), 100);
  EXPECT_EQ(j["stand_ins"].as<int>(), j["recorded_observations"].as<int>());
  EXPECT_EQ(j["commands_equal"].as<int>(), j["ticks"].as<int>()) << r.out;
  EXPECT_TRUE(j["identical"].as<bool>()) << r.out;
  // A tunable changed from the start changes what the follower does.
  const ProcessResult closer =
      run_followd({"replay", file.string(), "--set", "follower.standoff_m=0.8", "--max-lines", "2"}, 240.0);
  ASSERT_EQ(closer.exit_code, 0) << closer.err;
  EXPECT_NE(closer.out.find("tick "), std::string::npos) << closer.out;
  // Bad input, each with its own exit code and a message naming what is wrong.
  const ProcessResult none = run_followd({"replay", (dir / "no-such.mcap").string()});
  EXPECT_EQ(none.exit_code, 66);
  EXPECT_NE(none.err.find("no-such.mcap: no such file"), std::string::npos) << none.err;
  { std::ofstream(dir / "text.mcap") << "not a recording\n"; }
  const ProcessResult text = run_followd({"replay", (dir / "text.mcap").string()});
  EXPECT_EQ(text.exit_code, 65);
  EXPECT_NE(text.err.find("not an MCAP recording"), std::string::npos) << text.err;
  const ProcessResult replayed = run_followd({"replay", out.string()});
  EXPECT_EQ(replayed.exit_code, 65) << replayed.err;
  EXPECT_NE(replayed.err.find("no /replay/tick messages"), std::string::npos) << replayed.err;
  const ProcessResult bad_set = run_followd({"replay", file.string(), "--set", "follower.standoff_m=99"});
  EXPECT_EQ(bad_set.exit_code, 78);
  EXPECT_NE(bad_set.err.find("follower.standoff_m"), std::string::npos) << bad_set.err;
  const ProcessResult restart =
      run_followd({"replay", file.string(), "--set", "control.rate_hz=100", "--reload-at", "1"});
  EXPECT_EQ(restart.exit_code, 64);
  EXPECT_NE(restart.err.find("control.rate_hz is not reloaded by SIGHUP"), std::string::npos) << restart.err;
  const ProcessResult overwrite = run_followd({"replay", file.string(), "--record", file.string()});
  EXPECT_EQ(overwrite.exit_code, 64);
  const ProcessResult no_file = run_followd({"replay"});
  EXPECT_EQ(no_file.exit_code, 64);
  fs::remove_all(dir);
}

TEST(RecordingSynthetic, ALockstepRunIsRecordedWhole) {
  const fs::path dir =
      fs::temp_directory_path() / ("followd-recording-synthetic-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const fs::path file = dir / "run.mcap";
  const ProcessResult r = run_followd({"sim", "--lockstep", "--scenario", "swap", "--duration", "5",
                                       "--record", file.string(), "--report", (dir / "report").string()},
                                      240.0);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Checked c = check_mcap(file, false);
  ASSERT_EQ(c.exit_code, 0) << c.out;
  // 50 Hz ticks for 5 s, each with its transform and tracks; the world's truth at 10 Hz; no frame.
  EXPECT_GE(c.summary["channels"]["/follow"]["messages"].as<int>(), 245) << c.out;
  EXPECT_GE(c.summary["channels"]["/tracks"]["messages"].as<int>(), 245) << c.out;
  EXPECT_GE(c.summary["channels"]["/sim/world"]["messages"].as<int>(), 45) << c.out;
  EXPECT_EQ(c.summary["channels"]["/camera/front"]["messages"].as<int>(), 0) << c.out;
  EXPECT_NE(r.err.find("dropped 0 ticks, 0 frames, 0 observations"), std::string::npos) << r.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace followd::test
