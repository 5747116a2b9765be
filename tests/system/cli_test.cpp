// SPDX-License-Identifier: Apache-2.0
// The followd binary as a black box: exit codes, config checking, the sample config, version, kobuki-sim.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <sstream>

#include "perception/camera_model.hpp"
#include "run_process.hpp"
#include "sim/ir_renderer.hpp"
#include "sim/marker_renderer.hpp"

namespace followd::test {
namespace {

namespace fs = std::filesystem;
const fs::path kSource = FOLLOWD_SOURCE_DIR;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Cli, CheckConfigRejectsEveryBrokenFileWithExit78) {
  int n = 0;
  for (const auto& entry : fs::directory_iterator(kSource / "tests/data/config/bad")) {
    std::ifstream in(entry.path());
    std::string first;
    std::getline(in, first);
    std::smatch m;
    ASSERT_TRUE(std::regex_match(first, m, std::regex(R"(# expect: (\d+:\d+) (\S+) .+)")));
    const ProcessResult r = run_followd({"check-config", entry.path().string()});
    EXPECT_EQ(r.exit_code, 78) << entry.path();
    const std::string key = m[2] == "-" ? "" : std::string(m[2]) + ": ";
    EXPECT_NE(r.err.find(entry.path().string() + ":" + std::string(m[1]) + ": " + key), std::string::npos)
        << entry.path() << "\n"
        << r.err;
    ++n;
  }
  EXPECT_GE(n, 20);
}

// A broken scenario names file, line, column and key, and the run does not start (exit 66: no usable input).
TEST(Cli, SimRejectsEveryBrokenScenarioNamingFileLineAndKey) {
  int n = 0;
  for (const auto& entry : fs::directory_iterator(kSource / "tests/data/scenario/bad")) {
    std::ifstream in(entry.path());
    std::string first;
    std::getline(in, first);
    std::smatch m;
    ASSERT_TRUE(std::regex_match(first, m, std::regex(R"(# expect: (\d+:\d+) (\S+) (.+))"))) << entry.path();
    const ProcessResult r =
        run_followd({"sim", "--lockstep", "--duration", "1", "--scenario", entry.path().string(), "--report",
                     (fs::temp_directory_path() / "followd-bad-scenario").string()});
    EXPECT_EQ(r.exit_code, 66) << entry.path() << "\n" << r.err;
    const std::string want =
        entry.path().string() + ":" + std::string(m[1]) + ": " + std::string(m[2]) + ": " + std::string(m[3]);
    EXPECT_NE(r.err.find(want), std::string::npos) << "want: " << want << "\ngot: " << r.err;
    ++n;
  }
  EXPECT_GE(n, 17);
}

TEST(Cli, ShippedConfigsAreValid) {
  for (const char* f : {"config/sim.yaml", "config/followd.sample.yaml"}) {
    const ProcessResult r = run_followd({"check-config", (kSource / f).string()});
    EXPECT_EQ(r.exit_code, 0) << f << ": " << r.err;
  }
  // The robot's config as the package installs it: with the cameras' nominal camera_info beside it.
  const std::string nominal = (kSource / "config/camera-nominal.yaml").string();
  const ProcessResult robot =
      run_followd({"check-config", (kSource / "config/followd.yaml").string(), "--set",
                   "cameras.front.camera_info=" + nominal, "--set", "cameras.rear.camera_info=" + nominal});
  EXPECT_EQ(robot.exit_code, 0) << robot.err;
}

// A config whose camera cannot read its intrinsics is refused by check-config as the daemon would refuse it
// (the unit's ExecStartPre and scripts/deploy rely on that), and --root looks for the file in a staging root.
TEST(Cli, CheckConfigRefusesACameraWithoutItsIntrinsics) {
  const fs::path root = fs::temp_directory_path() / ("followd-check-root-" + std::to_string(::getpid()));
  fs::create_directories(root / "etc/followd");
  const ProcessResult missing =
      run_followd({"check-config", (kSource / "config/followd.yaml").string(), "--set",
                   "cameras.front.camera_info=/etc/followd/no-such-lens.yaml"});
  EXPECT_EQ(missing.exit_code, 78);
  EXPECT_NE(missing.err.find("cameras.front.camera_info: /etc/followd/no-such-lens.yaml"), std::string::npos)
      << missing.err;
  fs::copy_file(kSource / "config/camera-nominal.yaml", root / "etc/followd/camera-front.yaml");
  fs::copy_file(kSource / "config/camera-nominal.yaml", root / "etc/followd/camera-rear.yaml");
  const ProcessResult staged =
      run_followd({"check-config", (kSource / "config/followd.yaml").string(), "--root", root.string()});
  EXPECT_EQ(staged.exit_code, 0) << staged.err;
  EXPECT_EQ(run_followd({"check-config", "--root", "relative"}).exit_code, 64);
  fs::remove_all(root);
}

TEST(Cli, SampleConfigMatchesTheSchema) {
  const ProcessResult r = run_followd({"print-config", "--defaults", "--annotated"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string sample = slurp(kSource / "config/followd.sample.yaml");
  const std::string spdx = "# SPDX-License-Identifier: Apache-2.0\n";
  ASSERT_TRUE(sample.starts_with(spdx));
  sample.erase(0, spdx.size());
  EXPECT_EQ(sample, r.out)
      << "regenerate config/followd.sample.yaml with followd print-config --defaults --annotated";
}

TEST(Cli, PrintConfigAppliesOverrides) {
  const ProcessResult r = run_followd({"print-config", "--config", (kSource / "config/sim.yaml").string(),
                                       "--set", "follower.standoff_m=1.4"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("  standoff_m: 1.4\n"), std::string::npos);
  EXPECT_NE(r.out.find("state_dir: \"/tmp/followd\""), std::string::npos);
}

TEST(Cli, UsageErrors) {
  EXPECT_EQ(run_followd({"fly"}).exit_code, 64);
  EXPECT_EQ(run_followd({"check-config", "--bogus"}).exit_code, 64);
  EXPECT_EQ(run_followd({"print-config", "--set"}).exit_code, 64);
  EXPECT_EQ(run_followd({"--log-level", "kobuki=shout", "print-config"}).exit_code, 64);
  const ProcessResult bad_set = run_followd({"check-config", "--set", "follower.standoff_m=9"});
  EXPECT_EQ(bad_set.exit_code, 78);
  EXPECT_NE(bad_set.err.find("--set:1:21: follower.standoff_m: value 9 is out of range"), std::string::npos)
      << bad_set.err;
  const ProcessResult bad_seed = run_followd({"sim", "--lockstep", "--seed", "12x"});
  EXPECT_EQ(bad_seed.exit_code, 64);
  EXPECT_NE(bad_seed.err.find("--seed expects a number in [0, 4294967295], got '12x'"), std::string::npos)
      << bad_seed.err;
  EXPECT_EQ(run_followd({"sim", "--lockstep", "--duration", "-3"}).exit_code, 64);
  const ProcessResult too_long = run_followd({"sim", "--lockstep", "--duration", "700000"});
  EXPECT_EQ(too_long.exit_code, 64);
  EXPECT_NE(too_long.err.find("--duration expects seconds in (0, 604800] (a week), got '700000'"),
            std::string::npos)
      << too_long.err;
  EXPECT_EQ(run_followd({"sim", "--lockstep", "--scenario", "no-such-walk"}).exit_code, 66);
}

// The doctor on the built-in simulated robot: every device answers, so it exits 0 with the one warning of a
// machine without a config file; a missing device node is a fail line and exit 1; bad options are usage
// errors.
TEST(Cli, DoctorOnTheSimulatedRobotAndOnAMissingDevice) {
  const ProcessResult r = run_followd({"doctor", "--seconds", "0.3", "--set", "state_dir=/tmp"});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("ok    kobuki "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" 0 fail\n"), std::string::npos) << r.out;
  const ProcessResult j = run_followd({"doctor", "--json", "--seconds", "0.3", "--set", "state_dir=/tmp"});
  EXPECT_EQ(j.exit_code, 0) << j.err;
  EXPECT_TRUE(j.out.starts_with("{")) << j.out;
  EXPECT_NE(j.out.find("\"check\": \"cameras.rear.stream\""), std::string::npos) << j.out;
  const ProcessResult missing =
      run_followd({"doctor", "--seconds", "0.3", "--set", "kobuki.device=/dev/followd-no-such-base"});
  EXPECT_EQ(missing.exit_code, 1) << missing.out;
  EXPECT_NE(missing.out.find("fail  kobuki.node"), std::string::npos) << missing.out;
  EXPECT_NE(missing.out.find("no such device node"), std::string::npos) << missing.out;
  EXPECT_EQ(run_followd({"doctor", "--seconds", "0"}).exit_code, 64);
  EXPECT_EQ(run_followd({"doctor", "--frobnicate"}).exit_code, 64);
  EXPECT_EQ(run_followd({"doctor", "--set", "follower.standoff_m=9"}).exit_code, 78);
}

// The scenario says what the person wears; a detector that looks for something else has nothing to follow.
TEST(Cli, ASimWhosePersonWearsNothingTheDetectorSeesIsAConfigError) {
  const fs::path file =
      fs::temp_directory_path() / ("followd-ir-only-" + std::to_string(::getpid()) + ".yaml");
  {
    std::ofstream out(file);
    out << "version: 1\nname: ir-only\nduration_s: 2\ntarget: ir\nperson:\n  start: [1.1, 0.0]\n"
           "  path:\n    - {pause_s: 1}\n";
  }
  const ProcessResult r =
      run_followd({"sim", "--lockstep", "--scenario", file.string(), "--set", "detector=aruco"});
  EXPECT_EQ(r.exit_code, 78);
  EXPECT_NE(r.err.find("scenario 'ir-only': the person wears an IR beacon only (target: ir) and the detector "
                       "is aruco: nothing to follow"),
            std::string::npos)
      << r.err;
  fs::remove(file);
}

TEST(Cli, HelpAndVersion) {
  const ProcessResult help = run_followd({"--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("check-config"), std::string::npos);
  EXPECT_EQ(run_followd({"check-config", "--help"}).exit_code, 0);
  const ProcessResult v = run_followd({"--version"});
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_TRUE(std::regex_search(v.out, std::regex(R"(followd \d+\.\d+\.\d+ \(git \S+\))"))) << v.out;
  EXPECT_TRUE(std::regex_search(v.out, std::regex(R"(build: \S+, (x86_64|aarch64), (static|dynamic))")))
      << v.out;
  EXPECT_TRUE(std::regex_search(
      v.out, std::regex(R"(opencv 4\.\d+\.\d+, eigen 3\.4\.\d+, yaml-cpp 0\.7\.\d+, libserial 1\.)")))
      << v.out;
}

TEST(Cli, KobukiSimLinksAPseudoTerminalAndStopsOnSigterm) {
  const std::string link = "/tmp/followd-kobuki-sim-cli-" + std::to_string(::getpid());
  int out_pipe[2];
  ASSERT_EQ(::pipe(out_pipe), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(out_pipe[1], 1);
    ::execl(FOLLOWD_BINARY, FOLLOWD_BINARY, "kobuki-sim", "--link", link.c_str(), nullptr);
    ::_exit(127);
  }
  ::close(out_pipe[1]);
  char buf[256] = {};
  const ssize_t n = ::read(out_pipe[0], buf, sizeof buf - 1);
  ::close(out_pipe[0]);
  ASSERT_GT(n, 0);
  EXPECT_EQ(std::string(buf), link + "\n");
  struct stat st {};
  EXPECT_EQ(::stat(link.c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_NE(::lstat(link.c_str(), &st), 0) << "the link is removed on exit";
  EXPECT_EQ(run_followd({"kobuki-sim"}).exit_code, 64);
}

TEST(Cli, CalibrateImuSavesAProfileInTheStateDirectory) {
  const fs::path dir = fs::temp_directory_path() / ("followd-cal-" + std::to_string(::getpid()));
  const ProcessResult r =
      run_followd({"calibrate", "imu", "--state-dir", dir.string(), "--timeout", "20"}, 30);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("system 3/3  gyroscope 3/3  accelerometer 3/3"), std::string::npos) << r.out;
  EXPECT_EQ(fs::file_size(dir / "bno055-calibration.bin"), 35u);
  fs::remove_all(dir);
  EXPECT_EQ(run_followd({"calibrate"}).exit_code, 64);
  EXPECT_EQ(run_followd({"calibrate", "imu", "--set", "imu.device=disabled"}).exit_code, 78);
}

TEST(Cli, DetectPrintsOneJsonObjectPerImage) {
  const fs::path dir = fs::temp_directory_path() / ("followd-detect-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Config config;
  const perception::CameraModel camera(perception::simulated_fisheye(), CameraConfig{});
  sim::IrRenderer renderer(camera, {config.beacon.width_m, config.beacon.height_m});
  sim::IrScene scene;
  scene.beacon_in_base = sim::beacon_facing(2.0, 0.0, 0.0, 0.0);  // 2 m straight ahead of the lens
  cv::Mat frame;
  renderer.render(scene, frame);
  const std::string image = (dir / "beacon.png").string();
  ASSERT_TRUE(cv::imwrite(image, frame));
  const ProcessResult r = run_followd({"detect", "--detector", "ir", image, (dir / "missing.png").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::smatch m;
  ASSERT_TRUE(
      std::regex_search(r.out, m, std::regex(R"json("range_m": ([0-9.]+), "bearing_rad": ([-0-9.e]+))json")))
      << r.out;
  EXPECT_NEAR(std::stod(m[1]), 2.0, 0.15);
  EXPECT_NEAR(std::stod(m[2]), 0.0, 0.02);
  EXPECT_NE(r.out.find("missing.png\", \"error\": \"cannot read the image\""), std::string::npos) << r.out;
  EXPECT_EQ(run_followd({"detect", "--detector", "laser", image}).exit_code, 64);
  // An image comes with no mount: a beacon well below the camera's axis is no reflection in a floor that
  // detect knows nothing of, and is reported (the daemon's rule for its mounted cameras dropped it).
  scene.beacon_in_base = sim::beacon_facing(2.0, 0.3, -0.6, 0.0);
  renderer.render(scene, frame);
  const std::string below = (dir / "below.png").string();
  ASSERT_TRUE(cv::imwrite(below, frame));
  const ProcessResult b = run_followd({"detect", "--detector", "ir", below});
  EXPECT_EQ(b.exit_code, 0) << b.err;
  EXPECT_NE(b.out.find("\"range_m\""), std::string::npos) << "no beacon 0.6 m below the axis: " << b.out;
  fs::remove_all(dir);
}

TEST(Cli, CalibrateFisheyeFromRenderedCheckerboards) {
  const fs::path dir = fs::temp_directory_path() / ("followd-fisheye-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // A 10x7-square board (9x6 inner corners) of 4 cm squares with a white margin, through the simulated lens.
  constexpr int kSq = 40;
  cv::Mat board(9 * kSq, 12 * kSq, CV_8UC1, cv::Scalar(235));
  for (int r = 0; r < 7; ++r) {
    for (int c = 0; c < 10; ++c) {
      if ((r + c) % 2 == 0) board(cv::Rect((c + 1) * kSq, (r + 1) * kSq, kSq, kSq)).setTo(25);
    }
  }
  const perception::CameraModel camera(perception::simulated_fisheye(), CameraConfig{});
  std::vector<std::string> args = {"calibrate",  "fisheye", "--board",  "9x6",
                                   "--square-m", "0.04",    "--output", (dir / "camera_info.yaml").string()};
  int n = 0;
  for (double yaw : {-0.3, 0.0, 0.3}) {
    for (double pitch : {-0.25, 0.25}) {
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.linear() = (Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()) *  // face the camera...
                       Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()) *
                       Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitZ()) *
                       Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) *
                       Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()))
                          .toRotationMatrix();
      pose.translation() = Eigen::Vector3d(0.45, 0.25 * yaw, 0.2 * pitch);
      cv::Mat frame;
      sim::render_texture(camera, board, 0.48, 0.36, pose, 120.0, 1.0, frame);
      const std::string path = (dir / ("board" + std::to_string(n++) + ".png")).string();
      ASSERT_TRUE(cv::imwrite(path, frame));
      args.push_back(path);
    }
  }
  args.push_back((dir / "missing.png").string());
  const ProcessResult r = run_followd(args, 120);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("missing.png: cannot read the image, skipped"), std::string::npos) << r.out;
  std::smatch m;
  ASSERT_TRUE(
      std::regex_search(r.out, m, std::regex(R"(reprojection RMS ([0-9.]+) px\nfx ([0-9.]+) fy ([0-9.]+))")))
      << r.out;
  EXPECT_LT(std::stod(m[1]), 1.0);
  EXPECT_NEAR(std::stod(m[2]), camera.intrinsics().fx, 0.03 * camera.intrinsics().fx) << r.out;
  EXPECT_TRUE(perception::load_camera_info((dir / "camera_info.yaml").string()));
  fs::remove_all(dir);
}

TEST(Cli, FitMappingPrintsTheCoefficients) {
  const fs::path file = fs::temp_directory_path() / ("followd-fit-" + std::to_string(::getpid()) + ".csv");
  {
    std::ofstream out(file);
    out << "measured_bearing_rad,measured_range_m,true_bearing_rad,true_range_m\n";
    for (double b = -1; b <= 1; b += 0.25)
      out << b << "," << 1 + b << "," << 1.1 * b << "," << 1.2 + b << "\n";
  }
  const ProcessResult r = run_followd({"calibrate", "fit-mapping", file.string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex(R"(bearing: \[(\S+), (\S+), (\S+)\])"))) << r.out;
  EXPECT_NEAR(std::stod(m[1]), 0.0, 1e-9);
  EXPECT_NEAR(std::stod(m[2]), 1.1, 1e-9);
  EXPECT_NEAR(std::stod(m[3]), 0.0, 1e-9);
  EXPECT_EQ(run_followd({"calibrate", "fit-mapping", "/nonexistent.csv"}).exit_code, 65);
  fs::remove(file);
}

}  // namespace
}  // namespace followd::test

namespace followd::test {
namespace {

TEST(Cli, PlotSkipsTornLinesAndRefusesAnEmptyLog) {
  const fs::path dir = fs::temp_directory_path() / ("followd-plot-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string log = "{\"t\":0.000,\"event\":\"start\",\"wall\":\"2026-01-01T00:00:00Z\"}\n";
  for (int k = 0; k < 100; ++k) {
    const double t = 0.02 * k, x = 0.01 * k;
    char line[400];
    std::snprintf(
        line, sizeof line,
        "{\"t\":%.3f,\"seq\":%d,\"state\":\"%s\",\"x\":%.4f,\"y\":0.0,\"yaw\":0.0,\"target\":%s,"
        "\"v\":0.2,\"w\":0.0,\"v_wanted\":0.2,\"w_wanted\":0.0,\"safety\":\"none\",\"observations\":1}\n",
        t, k, k < 80 ? "follow" : "search", x,
        k < 80 ? "{\"x\":1.0,\"y\":0.0,\"range\":1.0,\"bearing\":0.0,\"sigma\":0.05,"
                 "\"confidence\":0.9,\"camera\":\"front\"}"
               : "null");
    log += line;
  }
  log += "{\"format\":3,\"t_s\":2.0}\n";    // from a newer followd
  log += "{\"t\":2.000,\"seq\":100,\"sta";  // torn by a power cut
  const fs::path good = dir / "telemetry.jsonl";
  std::ofstream(good) << log;
  const ProcessResult r = run_followd({"plot", good.string(), "--output", (dir / "out.png").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("telemetry.jsonl:102: skipped, not a telemetry record (unknown telemetry format 3)"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("telemetry.jsonl:103: skipped"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("100 ticks over 2.0 s in 1 run(s), 1 events, 2 lines skipped"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("person tracked in 80.0 % of the ticks, closest 1.00 m"), std::string::npos) << r.out;
  const cv::Mat png = cv::imread((dir / "out.png").string());
  ASSERT_FALSE(png.empty());
  // Readable: the top view is fitted to the data (a straight walk gets a flat map, the path in its middle),
  // and the distance strip shades the search at the end. Header 60 px, strip 220 px.
  EXPECT_LT(png.rows, 60 + 640 + 220) << "the map keeps the data's aspect";
  const int map_top = 60, map_bottom = png.rows - 220;
  double rows = 0, count = 0;
  int band = 0;
  for (int y = 0; y < png.rows; ++y) {
    for (int x = 0; x < png.cols; ++x) {
      const cv::Vec3b c = png.at<cv::Vec3b>(y, x);
      if (y > map_top && y < map_bottom && std::abs(c[0] - 30) < 20 && std::abs(c[1] - 140) < 20 &&
          c[2] > 235) {
        rows += y, ++count;  // the robot's path
      }
      if (y > map_bottom && c == cv::Vec3b(225, 225, 255)) ++band;  // search/lost shading
    }
  }
  ASSERT_GT(count, 50) << "the robot's path is drawn";
  EXPECT_NEAR(rows / count, 0.5 * (map_top + map_bottom), 0.1 * (map_bottom - map_top))
      << "centred on the data";
  EXPECT_GT(band, 500) << "the search is shaded in the distance strip";

  const fs::path empty = dir / "empty.jsonl";
  std::ofstream(empty) << "not json at all\n";
  const ProcessResult e = run_followd({"plot", empty.string()});
  EXPECT_EQ(e.exit_code, 65) << e.err;
  EXPECT_NE(e.err.find("no tick records in " + empty.string()), std::string::npos) << e.err;
  EXPECT_EQ(run_followd({"plot", (dir / "missing.jsonl").string()}).exit_code, 66);
  EXPECT_EQ(run_followd({"plot"}).exit_code, 64);
  fs::remove_all(dir);
}

// With --scenario the picture of a simulated run shows that world beneath it: the walls and pillars filled
// dark grey, the other people's paths pale violet. Without it, neither.
TEST(Cli, PlotDrawsTheSimulatedWorldBeneathTheRun) {
  const fs::path dir = fs::temp_directory_path() / ("followd-plot-world-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string log = "{\"t\":0.000,\"event\":\"start\",\"wall\":\"2026-01-01T00:00:00Z\"}\n";
  for (int k = 0; k < 100; ++k) {
    char line[400];
    std::snprintf(line, sizeof line,
                  "{\"t\":%.3f,\"seq\":%d,\"state\":\"follow\",\"x\":%.4f,\"y\":0.0,\"yaw\":0.0,\"target\":"
                  "{\"x\":1.0,\"y\":0.0,\"range\":1.0,\"bearing\":0.0,\"sigma\":0.05,\"confidence\":0.9,"
                  "\"camera\":\"front\"},\"v\":0.5,\"w\":0.0,\"v_wanted\":0.5,\"w_wanted\":0.0,"
                  "\"safety\":\"none\",\"observations\":1}\n",
                  0.02 * k, k, 0.01 * k);
    log += line;
  }
  const fs::path telemetry = dir / "telemetry.jsonl";
  std::ofstream(telemetry) << log;
  const fs::path world = dir / "world.yaml";
  std::ofstream(world) << "version: 1\nname: plotted\nduration_s: 2\n"
                          "person: {start: [1.0, 0.0], path: [{to: [2.0, 0.0], speed_mps: 0.5}]}\n"
                          "people:\n  - {name: walker, start: [0.0, 2.0], path: [{to: [2.0, 2.0], "
                          "speed_mps: 1.0}]}\n"
                          "walls:\n  - {points: [[-1.0, -1.0], [3.0, -1.0]]}\n"
                          "pillars:\n  - {at: [1.5, 1.0], radius_m: 0.3}\n";
  auto count = [](const fs::path& png_path, const cv::Vec3b& bgr) {
    const cv::Mat png = cv::imread(png_path.string());
    int n = 0;
    for (int y = 60; y < png.rows - 220; ++y) {  // the map, between the header and the distance strip
      for (int x = 0; x < png.cols; ++x) n += png.at<cv::Vec3b>(y, x) == bgr ? 1 : 0;
    }
    return n;
  };
  const cv::Vec3b wall(110, 110, 110), other(190, 140, 190);
  const ProcessResult r = run_followd(
      {"plot", "--scenario", world.string(), "--output", (dir / "world.png").string(), telemetry.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GT(count(dir / "world.png", wall), 500) << "the wall and the pillar";
  EXPECT_GT(count(dir / "world.png", other), 50) << "the walker's path";
  ASSERT_EQ(run_followd({"plot", "--output", (dir / "bare.png").string(), telemetry.string()}).exit_code, 0);
  EXPECT_LT(count(dir / "bare.png", wall), 20);  // (a grey of the labels' anti-aliasing may match)
  EXPECT_LT(count(dir / "bare.png", other), 20);
  const ProcessResult missing = run_followd({"plot", "--scenario", "no-such-world", telemetry.string()});
  EXPECT_EQ(missing.exit_code, 66);
  EXPECT_NE(missing.err.find("no scenario named 'no-such-world'"), std::string::npos) << missing.err;
  std::ofstream(world) << "version: 1\nname: broken\nwalls: [{points: [[0, 0]]}]\n";
  const ProcessResult broken = run_followd({"plot", "--scenario", world.string(), telemetry.string()});
  EXPECT_EQ(broken.exit_code, 66);
  EXPECT_NE(broken.err.find(world.string()), std::string::npos) << broken.err;
  fs::remove_all(dir);
}

// --csv: the tick records as one flat table that PlotJuggler and spreadsheets open as it is.
TEST(Cli, PlotCsvIsOneFlatTableWithUnitsInTheHeaders) {
  const fs::path dir = fs::temp_directory_path() / ("followd-csv-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string target =
      R"({"x_m":1.5,"y_m":0.1,"range_m":1.5033,"bearing_rad":0.0666,"vx_mps":0.3,"vy_mps":0.0,"sigma_m":0.05,)"
      R"("velocity_sigma_mps":0.1,"confidence":0.9,"camera":"front"})";
  auto tick = [&](int seq, const std::string& tgt, const std::string& safety) {
    return R"({"format":2,"t_s":)" + std::to_string(0.02 * seq) + R"(,"seq":)" + std::to_string(seq) +
           R"(,"state":"follow","x_m":0.5,"y_m":0.0,"yaw_rad":0.0,"target":)" + tgt +
           R"(,"v_mps":0.2,"w_radps":0.0,"v_wanted_mps":0.2,"w_wanted_radps":0.0,"safety":")" + safety +
           R"(","observations":1})" + "\n";
  };
  std::string log = R"({"format":2,"t_s":0.0,"event":"start"})"
                    "\n";
  log += tick(1, "null", "stale detection");
  log += tick(2, target, "none");
  log += R"({"format":9,"t_s":0.06})"
         "\n";                               // a newer format: left out
  log += "{\"format\":2,\"t_s\":0.08,\"se";  // torn
  const fs::path file = dir / "telemetry.jsonl";
  std::ofstream(file) << log;
  const fs::path csv = dir / "run.csv";
  const ProcessResult r = run_followd({"plot", "--csv", csv.string(), file.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("2 ticks, 23 columns, 2 lines skipped"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(file.string() + ".png")) << "--csv alone draws no picture";
  std::ifstream in(csv);
  std::string header, first, second, extra;
  std::getline(in, header);
  std::getline(in, first);
  std::getline(in, second);
  EXPECT_FALSE(std::getline(in, extra));
  EXPECT_EQ(header.rfind("format,t [s],seq,state,x [m],y [m],yaw [rad],v [m/s],w [rad/s],", 0), 0u) << header;
  EXPECT_NE(header.find(",target.range [m],target.bearing [rad],target.vx [m/s],"), std::string::npos)
      << header;
  EXPECT_EQ(header.find(",target,"), std::string::npos) << "no column for the null target: " << header;
  const auto columns = [](const std::string& line) { return std::count(line.begin(), line.end(), ',') + 1; };
  EXPECT_EQ(columns(first), columns(header));
  EXPECT_EQ(columns(second), columns(header));
  EXPECT_NE(first.find(",stale detection,1,,,,"), std::string::npos) << "no target: empty cells: " << first;
  EXPECT_NE(second.find(",1.5,0.1,1.5033,0.0666,0.3,"), std::string::npos) << second;
  EXPECT_EQ(run_followd({"plot", "--csv", (dir / "no-such-dir" / "x.csv").string(), file.string()}).exit_code,
            74);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace followd::test
