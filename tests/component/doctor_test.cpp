// SPDX-License-Identifier: Apache-2.0
// followd doctor against the simulated robot: every check passes on a healthy one, and a fault per device
// (a camera without the configured mode, a base with the wrong firmware major, a NAKing IMU, a lidar stuck
// busy, a flat battery, a bright scene, a node that is not a device) gives that device's fail or warn line
// while the other devices stay ok.
#include "app/doctor.hpp"

#include <gtest/gtest.h>
#include <linux/videodev2.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "drivers/bno055/bno055.hpp"
#include "sim/simulated_devices.hpp"

namespace followd::app {
namespace {

namespace fs = std::filesystem;

class Doctor : public ::testing::Test {
 protected:
  Doctor() {
    dir_ = fs::temp_directory_path() / ("followd-doctor-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    config_.state_dir = dir_.string();
    config_.sim_cameras = SimCameras::kRendered;
    options_.sample_s = 0.4;
    options_.handshake_s = 2.0;
  }
  ~Doctor() override { fs::remove_all(dir_); }

  sim::SimulatedDevices& world() {
    if (!world_) {
      auto scenario = sim::load_scenario(std::string(FOLLOWD_SOURCE_DIR) + "/config/scenarios/patrol.yaml");
      EXPECT_TRUE(scenario) << scenario.error().message;
      world_ = std::make_unique<sim::SimulatedDevices>(config_, *scenario, 1, sim::Stepping::kRealTime,
                                                       monotonic_now_ns);
    }
    return *world_;
  }
  DoctorReport run() { return run_doctor(config_, {"/etc/followd/followd.yaml"}, world(), options_); }

  static CheckStatus status(const DoctorReport& r, const std::string& name) {
    const Check* c = r.find(name);
    EXPECT_NE(c, nullptr) << "no check " << name << "\n" << r.text();
    return c ? c->status : CheckStatus::kFail;
  }
  static std::string message(const DoctorReport& r, const std::string& name) {
    const Check* c = r.find(name);
    return c ? c->message : "";
  }
  /// Every check but those in `except` is ok. The rate checks (the base's feedback, the cameras' frames) may
  /// warn instead: they measure this machine too, and a loaded one (a sanitizer build) renders fewer frames.
  static void expect_ok_except(const DoctorReport& r, std::initializer_list<std::string> except) {
    for (const Check& c : r.checks) {
      if (std::find(except.begin(), except.end(), c.name) != except.end()) continue;
      const bool rate = c.name == "kobuki.feedback" || c.name.ends_with(".stream");
      if (rate && c.status == CheckStatus::kWarn) {
        EXPECT_NE(c.message.find(" Hz"), std::string::npos) << c.name << ": " << c.message;
        continue;
      }
      EXPECT_EQ(c.status, CheckStatus::kOk) << c.name << ": " << c.message;
    }
  }

  fs::path dir_;
  Config config_;
  DoctorOptions options_;
  std::unique_ptr<sim::SimulatedDevices> world_;
};

// A driver's fourccs as v4l2-ctl prints them: vivid offers big-endian ones (bit 31 set), whose last byte
// printed as it is was not text.
TEST(DoctorFourcc, NamesAreTextWithTheBigEndianFlagSpelledOut) {
  EXPECT_EQ(fourcc_name(V4L2_PIX_FMT_MJPEG), "MJPG");
  EXPECT_EQ(fourcc_name(V4L2_PIX_FMT_Y10), "Y10");
  EXPECT_EQ(fourcc_name(V4L2_PIX_FMT_Y16_BE), "Y16-BE");
  EXPECT_EQ(fourcc_name(v4l2_fourcc('X', 'R', '1', 0x01)), "XR1\\x01");
}

TEST_F(Doctor, AHealthySimulatedRobotPassesEveryCheck) {
  const DoctorReport r = run();
  EXPECT_TRUE(r.ok()) << r.text();
  EXPECT_EQ(r.count(CheckStatus::kFail), 0);
  // No calibration profile has been saved in a fresh state directory: that is the one warning.
  expect_ok_except(r, {"imu.profile"});
  EXPECT_EQ(status(r, "imu.profile"), CheckStatus::kWarn);
  for (const char* name : {"config",
                           "process",
                           "kobuki",
                           "kobuki.feedback",
                           "kobuki.battery",
                           "kobuki.sensors",
                           "imu",
                           "imu.selftest",
                           "imu.fusion",
                           "lidar",
                           "cameras.front",
                           "cameras.front.modes",
                           "cameras.front.stream",
                           "cameras.front.ir",
                           "cameras.front.camera_info",
                           "cameras.rear",
                           "cameras.rear.modes",
                           "cameras.rear.stream",
                           "cameras.rear.ir",
                           "cameras.rear.camera_info"}) {
    EXPECT_NE(r.find(name), nullptr) << name;
  }
  EXPECT_NE(message(r, "kobuki").find("firmware 1.2.0"), std::string::npos) << message(r, "kobuki");
  EXPECT_NE(message(r, "cameras.front.modes").find("MJPG 640x480 @120/60/30/15 Hz"), std::string::npos)
      << message(r, "cameras.front.modes");
  EXPECT_NE(message(r, "lidar").find("range 1."), std::string::npos) << message(r, "lidar");  // patrol: 1.1 m
  const std::string json = r.json();
  EXPECT_NE(json.find("\"ok\": true"), std::string::npos) << json;
  EXPECT_NE(json.find("\"check\": \"kobuki.battery\""), std::string::npos) << json;
  EXPECT_NE(r.text().find("0 fail\n"), std::string::npos);
}

// The recorder and the metrics file: their directories must be writable (and a metrics file named *.prom).
TEST_F(Doctor, TheRecorderAndTheMetricsFileAreChecked) {
  config_.recorder.mode = RecorderMode::kEvents;
  config_.recorder.dir = (dir_ / "recordings").string();
  config_.metrics_textfile = (dir_ / "followd.prom").string();
  DoctorReport r = run();
  EXPECT_EQ(status(r, "recorder"), CheckStatus::kOk) << message(r, "recorder");
  EXPECT_NE(message(r, "recorder").find("events in " + config_.recorder.dir + ": 0 recordings"),
            std::string::npos)
      << message(r, "recorder");
  EXPECT_EQ(status(r, "metrics"), CheckStatus::kOk) << message(r, "metrics");
  config_.recorder.dir = "/proc/followd-recordings";
  config_.metrics_textfile = (dir_ / "missing" / "followd.prom").string();
  r = run();
  EXPECT_EQ(status(r, "recorder"), CheckStatus::kFail) << message(r, "recorder");
  EXPECT_EQ(status(r, "metrics"), CheckStatus::kFail) << message(r, "metrics");
  EXPECT_NE(message(r, "metrics").find("does not exist"), std::string::npos) << message(r, "metrics");
}

TEST_F(Doctor, ACameraWithoutTheConfiguredModeFails) {
  world().set_camera_formats(CameraId::kFront, {V4L2_PIX_FMT_YUYV});
  const DoctorReport r = run();
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(status(r, "cameras.front.modes"), CheckStatus::kFail);
  EXPECT_NE(message(r, "cameras.front.modes")
                .find("mjpeg 640x480 @30 Hz is not offered; the camera offers YUYV 640x480 @120/60/30/15 Hz"),
            std::string::npos)
      << message(r, "cameras.front.modes");
  EXPECT_EQ(status(r, "cameras.rear.modes"), CheckStatus::kOk);
  expect_ok_except(r, {"imu.profile", "cameras.front.modes"});
}

TEST_F(Doctor, ABaseWithTheWrongFirmwareMajorFails) {
  world().base_options().firmware = {2, 0, 1};
  const DoctorReport r = run();
  EXPECT_EQ(status(r, "kobuki"), CheckStatus::kFail);
  EXPECT_NE(message(r, "kobuki").find("firmware 2.0.1: not compatible, kobuki.firmware_major is 1"),
            std::string::npos)
      << message(r, "kobuki");
  EXPECT_EQ(status(r, "imu"), CheckStatus::kOk);
}

TEST_F(Doctor, ANakingImuFails) {
  world().i2c_bus().set_faults(0x28, sim::I2cFaults{.nak_probability = 1.0});
  const DoctorReport r = run();
  EXPECT_EQ(status(r, "imu"), CheckStatus::kFail);
  EXPECT_NE(message(r, "imu").find("no answer at 0x28 on the simulated bus"), std::string::npos)
      << message(r, "imu");
  EXPECT_EQ(status(r, "lidar"), CheckStatus::kOk);  // the other chip on the bus still answers
  EXPECT_EQ(status(r, "kobuki"), CheckStatus::kOk);
}

TEST_F(Doctor, ALidarStuckBusyFails) {
  world().set_lidar_stuck_busy(true);
  const DoctorReport r = run();
  EXPECT_EQ(status(r, "lidar"), CheckStatus::kFail);
  EXPECT_NE(message(r, "lidar").find("the busy flag never cleared"), std::string::npos)
      << message(r, "lidar");
  expect_ok_except(r, {"imu.profile", "lidar"});
}

TEST_F(Doctor, AFlatBatteryFailsAndALowOneWarns) {
  world().base_options().battery_v = 13.0;
  DoctorReport r = run();
  EXPECT_EQ(status(r, "kobuki.battery"), CheckStatus::kFail) << message(r, "kobuki.battery");
  world_.reset();
  world().base_options().battery_v = 13.8;
  r = run();
  EXPECT_EQ(status(r, "kobuki.battery"), CheckStatus::kWarn) << message(r, "kobuki.battery");
}

TEST_F(Doctor, TooMuchLightAboveTheBeaconThresholdWarns) {
  config_.beacon.threshold = 5;  // the floor and the walls pass: as with an IR filter missing
  const DoctorReport r = run();
  EXPECT_EQ(status(r, "cameras.front.ir"), CheckStatus::kWarn) << message(r, "cameras.front.ir");
  EXPECT_TRUE(r.ok());
}

TEST_F(Doctor, TheSavedCalibrationProfileIsReadAndACorruptOneFails) {
  const std::string path = dir_.string() + "/bno055-calibration.bin";
  {
    std::ofstream out(path, std::ios::binary);
    bno055::CalibrationProfile profile;
    profile.bytes[18] = 0xE8;  // accelerometer radius 1000 (little endian)
    profile.bytes[19] = 0x03;
    profile.bytes[20] = 0xE0;  // magnetometer radius 480
    profile.bytes[21] = 0x01;
    out << bno055::encode_profile(profile);
  }
  DoctorReport r = run();
  EXPECT_EQ(status(r, "imu.profile"), CheckStatus::kOk) << message(r, "imu.profile");
  EXPECT_NE(message(r, "imu.profile").find("saved 0.0 days ago"), std::string::npos)
      << message(r, "imu.profile");
  {
    std::ofstream out(path, std::ios::binary);
    out << "not a profile";
  }
  world_.reset();
  r = run();
  EXPECT_EQ(status(r, "imu.profile"), CheckStatus::kFail) << message(r, "imu.profile");
}

// Whether a camera's MJPEG frames carry restart markers, and so whether a tracked window can be decoded
// alone.
TEST_F(Doctor, TheStreamSaysWhetherTheFramesHaveRestartMarkers) {
  config_.camera(CameraId::kRear).sim_restart_mcus = 4;
  const DoctorReport r = run();
  EXPECT_NE(message(r, "cameras.front.stream").find("no restart markers"), std::string::npos)
      << message(r, "cameras.front.stream");
  EXPECT_NE(message(r, "cameras.rear.stream")
                .find("restart markers every 4 MCUs (a window decodes only the intervals that cover it)"),
            std::string::npos)
      << message(r, "cameras.rear.stream");
}

TEST_F(Doctor, ANodeThatIsNotADeviceFailsAndItsDeviceIsNotProbed) {
  const std::string file = dir_.string() + "/not-a-tty";
  std::ofstream(file) << "x";
  config_.kobuki.device.value = file;
  const DoctorReport r = run();
  EXPECT_EQ(status(r, "kobuki.node"), CheckStatus::kFail);
  EXPECT_NE(message(r, "kobuki.node").find("is not a character device"), std::string::npos);
  EXPECT_EQ(status(r, "kobuki"), CheckStatus::kFail);
  EXPECT_NE(message(r, "kobuki").find("not checked"), std::string::npos);
  // The cameras are still probed (their rate may warn on a loaded machine, as in expect_ok_except).
  EXPECT_NE(status(r, "cameras.front.stream"), CheckStatus::kFail) << message(r, "cameras.front.stream");
}

}  // namespace
}  // namespace followd::app
