// SPDX-License-Identifier: Apache-2.0
// Config loading: the broken-file corpus (each file states the error it must produce), layering, overrides.
#include "core/config.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>

namespace followd {
namespace {

namespace fs = std::filesystem;
const fs::path kBad = fs::path(FOLLOWD_SOURCE_DIR) / "tests/data/config/bad";

struct Expectation {
  int line = 0, column = 0;
  std::string key, message;
};

Expectation read_expectation(const fs::path& file) {
  std::ifstream in(file);
  std::string first;
  std::getline(in, first);
  static const std::regex re(R"(# expect: (\d+):(\d+) (\S+) (.+))");
  std::smatch m;
  EXPECT_TRUE(std::regex_match(first, m, re)) << file << " lacks an '# expect:' first line";
  if (m.empty()) return {};
  return {std::stoi(m[1]), std::stoi(m[2]), m[3] == "-" ? "" : std::string(m[3]), m[4]};
}

TEST(ConfigCorpus, EveryBrokenFileNamesItsLineKeyAndProblem) {
  int files = 0;
  for (const auto& entry : fs::directory_iterator(kBad)) {
    ++files;
    const Expectation want = read_expectation(entry.path());
    const ConfigLoader loader = load_config(entry.path().string(), {}, false);
    ASSERT_FALSE(loader.ok()) << entry.path() << " was accepted";
    bool found = false;
    std::string all;
    for (const ConfigError& e : loader.errors()) {
      all += e.to_string() + "\n";
      if (e.file == entry.path().string() && e.line == want.line && e.column == want.column &&
          e.key == want.key && e.message.find(want.message) != std::string::npos) {
        found = true;
      }
    }
    EXPECT_TRUE(found) << entry.path().filename() << ": wanted " << want.line << ":" << want.column << " "
                       << want.key << " '" << want.message << "', got:\n"
                       << all;
  }
  EXPECT_GE(files, 20);
}

TEST(ConfigCorpus, ErrorLineFormat) {
  const ConfigLoader loader = load_config((kBad / "out-of-range.yaml").string(), {}, false);
  ASSERT_EQ(loader.errors().size(), 1u);
  EXPECT_EQ(loader.errors()[0].to_string(),
            (kBad / "out-of-range.yaml").string() +
                ":4:18: follower.max_speed_mps: value 2.0 is out of range [0, 0.7] m/s");
}

class ConfigFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("followd-config-test-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
  }
  fs::path dir_;
};

TEST_F(ConfigFiles, DirectoryMissingAndUnreadableFiles) {
  const ConfigLoader as_dir = load_config(dir_.string(), {}, false);
  ASSERT_EQ(as_dir.errors().size(), 1u);
  EXPECT_NE(as_dir.errors()[0].message.find("is a directory"), std::string::npos);

  const ConfigLoader missing = load_config((dir_ / "nope.yaml").string(), {}, false);
  ASSERT_EQ(missing.errors().size(), 1u);
  EXPECT_NE(missing.errors()[0].message.find("No such file"), std::string::npos);
  EXPECT_TRUE(load_config((dir_ / "nope.yaml").string(), {}, true).ok());  // the default path may be absent

  const std::string secret = write("secret.yaml", "version: 1\n");
  ::chmod(secret.c_str(), 0);
  // root reads anything, so the check runs as an unprivileged user in a child process
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::geteuid() == 0 && ::setuid(65534) != 0) ::_exit(3);
    const ConfigLoader l = load_config(secret, {}, false);
    ::_exit(l.errors().size() == 1 && l.errors()[0].message.find("Permission denied") != std::string::npos
                ? 0
                : 1);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

TEST_F(ConfigFiles, LayersApplyInOrder) {
  const std::string main =
      write("followd.yaml", "version: 1\nfollower:\n  standoff_m: 1.5\n  kp_range: 0.5\n");
  write("followd.yaml.d/20-late.yaml", "version: 1\nfollower:\n  kp_range: 0.9\n");
  write("followd.yaml.d/10-early.yaml", "version: 1\nfollower:\n  kp_range: 0.7\n  kd_range: 0.3\n");
  write("followd.yaml.d/ignored.txt", "not yaml at all: [");
  const ConfigLoader loader = load_config(main, {"follower.kd_range=0.4"}, false);
  ASSERT_TRUE(loader.ok()) << loader.errors()[0].to_string();
  const Config& c = loader.config();
  EXPECT_DOUBLE_EQ(c.follower.standoff_m, 1.5);
  EXPECT_DOUBLE_EQ(c.follower.kp_range, 0.9);
  EXPECT_DOUBLE_EQ(c.follower.kd_range, 0.4);
  EXPECT_DOUBLE_EQ(c.follower.ki_range, Config{}.follower.ki_range);
}

TEST_F(ConfigFiles, DropInErrorsNameTheDropIn) {
  const std::string main = write("f.yaml", "version: 1\n");
  const std::string drop = write("f.yaml.d/a.yaml", "version: 1\nfollower:\n  kp_range: high\n");
  const ConfigLoader loader = load_config(main, {}, false);
  ASSERT_EQ(loader.errors().size(), 1u);
  EXPECT_EQ(loader.errors()[0].file, drop);
  EXPECT_EQ(loader.errors()[0].line, 3);
}

TEST(ConfigOverrides, ErrorsNameTheOverride) {
  const ConfigLoader loader = load_config(
      "", {"follower.kp_range=1", "follower.kp_rnge=2", "follower=3", "control.rate_hz=abc", "novalue"},
      true);
  ASSERT_EQ(loader.errors().size(), 4u);
  EXPECT_EQ(loader.errors()[0].to_string(),
            "--set:2:18: follower.kp_rnge: unknown key (did you mean 'follower.kp_range'?)");
  EXPECT_EQ(loader.errors()[1].key, "follower");
  EXPECT_EQ(loader.errors()[2].line, 4);
  EXPECT_NE(loader.errors()[2].message.find("expected a number"), std::string::npos);
  EXPECT_NE(loader.errors()[3].message.find("key.path=value"), std::string::npos);
}

TEST(ConfigOverrides, TypedValues) {
  const ConfigLoader loader = load_config(
      "",
      {"imu.address=0x29", "control.mlockall=true", "detector=aruco",
       "cameras.front.mapping.bearing=[0, 1.1, 0.02]", "kobuki.device=/dev/ttyUSB0", "lidar.device=disabled"},
      true);
  ASSERT_TRUE(loader.ok()) << loader.errors()[0].to_string();
  const Config& c = loader.config();
  EXPECT_EQ(c.imu.address, 0x29);
  EXPECT_TRUE(c.control.mlockall);
  EXPECT_EQ(c.detector, Detector::kAruco);
  ASSERT_EQ(c.camera(CameraId::kFront).mapping_bearing.size(), 3u);
  EXPECT_DOUBLE_EQ(c.camera(CameraId::kFront).mapping_bearing[1], 1.1);
  EXPECT_TRUE(c.kobuki.device.is_path());
  EXPECT_TRUE(c.lidar.device.is_disabled());
}

TEST(ConfigYaml, PrintedConfigLoadsBackIdentically) {
  const ConfigLoader first =
      load_config("", {"follower.standoff_m=1.25", "cameras.rear.mapping.range=[0.1, 0.9, 0.01]"}, true);
  ASSERT_TRUE(first.ok());
  const std::string yaml = config_to_yaml(first.config(), false);
  ConfigLoader second;
  second.apply_yaml_text(yaml, "printed");
  second.finish();
  ASSERT_TRUE(second.ok()) << second.errors()[0].to_string();
  EXPECT_EQ(config_to_yaml(second.config(), false), yaml);
  const std::string annotated = config_to_yaml(first.config(), true);
  ConfigLoader third;
  third.apply_yaml_text(annotated, "annotated");
  ASSERT_TRUE(third.ok());
  EXPECT_EQ(config_to_yaml(third.config(), false), yaml);
}

TEST(ConfigSchema, EveryKeyHasDocAndItsDefaultIsInRange) {
  for (const KeySpec& k : config_schema()) {
    EXPECT_FALSE(k.doc.empty()) << k.path;
    if (const auto* d = std::get_if<double>(&k.default_value)) {
      EXPECT_GE(*d, k.min) << k.path;
      EXPECT_LE(*d, k.max) << k.path;
    }
    if (const auto* i = std::get_if<std::int64_t>(&k.default_value)) {
      EXPECT_GE(static_cast<double>(*i), k.min) << k.path;
      EXPECT_LE(static_cast<double>(*i), k.max) << k.path;
    }
  }
  EXPECT_TRUE(load_config("", {}, true).ok());
}

TEST(ConfigSchema, TunablesCopyOnlyTunableKeys) {
  Config running;
  Config fresh;
  fresh.follower.kp_range = 3.0;
  fresh.kobuki.device.value = "/dev/other";
  apply_tunables(fresh, running);
  EXPECT_DOUBLE_EQ(running.follower.kp_range, 3.0);
  EXPECT_EQ(running.kobuki.device.value, "sim");
}

TEST(ConfigSchema, RestartKeysAreTheChangedKeysThatAreNotTunable) {
  Config running;
  Config fresh;
  fresh.follower.kp_range = 3.0;  // tunable: not listed
  fresh.camera(CameraId::kFront).device.value = "/dev/video4";
  fresh.control.rate_hz = 40;
  EXPECT_EQ(restart_keys_changed(running, fresh),
            (std::vector<std::string>{"control.rate_hz", "cameras.front.device"}));
  EXPECT_TRUE(restart_keys_changed(running, running).empty());
  const Tunables t = tunables_of(fresh, 3);
  EXPECT_EQ(t.revision, 3u);
  EXPECT_DOUBLE_EQ(t.follower.kp_range, 3.0);
}

}  // namespace
}  // namespace followd
