// SPDX-License-Identifier: Apache-2.0
// The daemon as a black box: READY on a notify socket (path and abstract), the status file, SIGHUP with a
// good and a bad config, SIGTERM, and the last Kobuki command seen by the base on the pty being zero.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstddef>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "run_process.hpp"

namespace followd::test {
namespace {

/// A datagram socket standing in for systemd's notification socket.
class NotifyListener {
 public:
  explicit NotifyListener(bool abstract) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    const std::string name = "/tmp/followd-notify-" + std::to_string(::getpid()) + (abstract ? "-a" : "-p");
    std::memcpy(addr.sun_path, name.data(), name.size());
    socklen_t len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + name.size());
    if (abstract) {
      addr.sun_path[0] = '\0';  // the same name in the abstract namespace, exact length
      env_ = "NOTIFY_SOCKET=@" + name.substr(1);
    } else {
      ::unlink(name.c_str());
      path_ = name;
      env_ = "NOTIFY_SOCKET=" + name;
    }
    bound_ = ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), len) == 0;
  }
  ~NotifyListener() {
    ::close(fd_);
    if (!path_.empty()) ::unlink(path_.c_str());
  }
  bool bound() const { return bound_; }
  const std::string& env() const { return env_; }
  /// Collects messages until one contains `needle` or the time is up; returns everything received.
  std::string wait_for(const std::string& needle, double timeout_s) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 50) > 0) {
        char buf[1024];
        const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
        if (n > 0) {
          const std::string msg(buf, static_cast<std::size_t>(n));
          received_ += msg + "\n--\n";
          if (msg.find(needle) != std::string::npos) return received_;
        }
      }
    }
    return received_;
  }

 private:
  int fd_ = -1;
  bool bound_ = false;
  std::string path_, env_, received_;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

class DaemonTest : public ::testing::TestWithParam<bool> {};

TEST_P(DaemonTest, ReadyStatusReloadAndStopWithZeroOnTheWire) {
  const std::string tag = std::to_string(::getpid()) + (GetParam() ? "a" : "p");
  const std::string link = "/tmp/followd-daemon-kobuki-" + tag;
  const std::string config = "/tmp/followd-daemon-" + tag + ".yaml";
  const std::string status = "/tmp/followd-daemon-status-" + tag + ".json";
  const std::string state_dir = "/tmp/followd-daemon-state-" + tag;
  ::unlink(status.c_str());
  std::filesystem::remove_all(state_dir);
  Background base({"kobuki-sim", "--link", link});
  ASSERT_EQ(base.first_line(10), link) << base.err();

  const std::string good = "version: 1\nkobuki:\n  device: \"" + link +
                           "\"\nimu:\n  device: disabled\nlidar:\n  device: disabled\nstatus_file: \"" +
                           status + "\"\nstate_dir: \"" + state_dir + "\"\n";
  write(config, good);
  NotifyListener notify(GetParam());
  ASSERT_TRUE(notify.bound());
  Background daemon({"run", "--config", config}, {notify.env()});
  const std::string ready = notify.wait_for("READY=1", 15);
  ASSERT_NE(ready.find("READY=1"), std::string::npos) << daemon.err();

  // The status file appears and says what the daemon does.
  std::string st;
  for (int i = 0; i < 300 && st.find("\"state\"") == std::string::npos; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    st = slurp(status);
  }
  EXPECT_NE(st.find("\"link\": \"up\""), std::string::npos) << st;
  EXPECT_TRUE(std::regex_search(st, std::regex(R"("ticks": [1-9])"))) << st;
  EXPECT_TRUE(std::regex_search(st, std::regex(R"("cameras": \[\{"camera": "front", "frames": \d+)"))) << st;

  // The robot follows the walking person of the built-in world...
  const std::regex speed(R"("v_mps": ([-0-9.e]+))");
  auto commanded_speed = [&] {
    std::smatch m;
    const std::string now = slurp(status);
    return std::regex_search(now, m, speed) ? std::stod(m[1]) : -1.0;
  };
  double fastest = 0;
  for (int i = 0; i < 80 && fastest < 0.05; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    fastest = std::max(fastest, commanded_speed());
  }
  EXPECT_GT(fastest, 0.05) << "the robot never drove before the reload";
  // ...until a good reload takes its speed away; a key that needs a restart is named and waits.
  write(config, good + "follower:\n  max_speed_mps: 0.0\ncontrol:\n  rate_hz: 40\n");
  daemon.signal(SIGHUP);
  const std::string reloaded = notify.wait_for("READY=1", 5);
  EXPECT_NE(reloaded.find("RELOADING=1"), std::string::npos);
  // The control loop takes the reload on its next tick, and the status says so within a status period (on a
  // loaded machine, a few): from then on the robot brakes to a stop and stays stopped.
  const std::regex applied(R"("applied_revision": 1\b)");
  bool taken = false;
  for (int i = 0; i < 100 && !taken; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    taken = std::regex_search(slurp(status), applied);
  }
  EXPECT_TRUE(taken) << "the control loop never applied the reload: " << slurp(status);
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));  // braking, and a status period
  double after = 0;
  for (int i = 0; i < 10; ++i) {
    after = std::max(after, std::abs(commanded_speed()));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_EQ(after, 0.0) << "the reloaded speed limit did not reach the control loop";
  const std::string st_reloaded = slurp(status);
  EXPECT_NE(st_reloaded.find("\"revision\": 1"), std::string::npos) << st_reloaded;
  EXPECT_NE(st_reloaded.find("\"control.rate_hz changed: takes effect at restart\""), std::string::npos)
      << st_reloaded;
  // A bad one is rejected with its error, and the daemon runs on.
  write(config, good + "follower:\n  standoff_m: 9\n");
  daemon.signal(SIGHUP);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const std::string err = daemon.err();
  EXPECT_NE(
      err.find(
          "configuration reloaded (revision 1): tunables applied; control.rate_hz changed: takes effect at "
          "restart"),
      std::string::npos)
      << err;
  EXPECT_NE(err.find("reload rejected: " + config + ":11:15: follower.standoff_m: value 9 is out of range"),
            std::string::npos)
      << err;
  const std::string before = slurp(status);
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  EXPECT_NE(slurp(status), before) << "the status file is still updated after the bad reload";

  daemon.signal(SIGTERM);
  EXPECT_EQ(daemon.wait(10), 0) << daemon.err();
  EXPECT_NE(notify.wait_for("STOPPING=1", 2).find("STOPPING=1"), std::string::npos);
  base.signal(SIGTERM);
  EXPECT_EQ(base.wait(10), 0);
  EXPECT_NE(base.out().find("last command: speed 0 mm/s radius 0 mm"), std::string::npos) << base.out();

  // The telemetry log of the run: a start event, then one record per tick; `followd plot` draws it.
  const std::string telemetry = state_dir + "/telemetry.jsonl";
  const std::string log = slurp(telemetry);
  EXPECT_EQ(log.rfind("{\"format\":2,\"t_s\":0.000,\"event\":\"start\"", 0), 0u) << log.substr(0, 200);
  EXPECT_TRUE(std::regex_search(log, std::regex(R"("seq":50,"state":")"))) << "fewer than 50 ticks logged";
  EXPECT_EQ(log.back(), '\n');
  const ProcessResult plot = run_followd({"plot", telemetry});
  EXPECT_EQ(plot.exit_code, 0) << plot.err;
  EXPECT_NE(plot.out.find("picture " + telemetry + ".png"), std::string::npos) << plot.out;
  EXPECT_TRUE(std::filesystem::exists(telemetry + ".png"));
  EXPECT_NE(st.find("\"telemetry\": {\"lines\": "), std::string::npos) << st;
  ::unlink(config.c_str());
  ::unlink(status.c_str());
  std::filesystem::remove_all(state_dir);
}

INSTANTIATE_TEST_SUITE_P(NotifySocket, DaemonTest, ::testing::Values(false, true),
                         [](const auto& p) { return p.param ? "Abstract" : "Path"; });

// The watchdog is fed while every thread goes round, also while a camera's device is away and being reopened
// (its absence is reported, and the robot runs on the other camera); it was fed only while frames came, so
// systemd would have killed a daemon whose camera was unplugged, and its first check came before the cameras
// had gone round once.
TEST(Daemon, AnAbsentCameraDoesNotStarveTheWatchdog) {
  const std::string tag = std::to_string(::getpid()) + "w";
  const std::string link = "/tmp/followd-daemon-kobuki-" + tag;
  const std::string config = "/tmp/followd-daemon-" + tag + ".yaml";
  const std::string state_dir = "/tmp/followd-daemon-state-" + tag;
  std::filesystem::remove_all(state_dir);
  Background base({"kobuki-sim", "--link", link});
  ASSERT_EQ(base.first_line(10), link) << base.err();
  write(config,
        "version: 1\nkobuki:\n  device: \"" + link +
            "\"\nimu:\n  device: disabled\nlidar:\n  device: disabled\nstate_dir: \"" + state_dir +
            "\"\ncameras:\n  rear:\n    device: \"/dev/followd-no-such-camera\"\n    camera_info: \"" +
            std::string(FOLLOWD_SOURCE_DIR) + "/config/camera-nominal.yaml\"\n");
  NotifyListener notify(false);
  ASSERT_TRUE(notify.bound());
  Background daemon({"run", "--config", config}, {notify.env(), "WATCHDOG_USEC=400000"});
  ASSERT_NE(notify.wait_for("READY=1", 15).find("READY=1"), std::string::npos) << daemon.err();
  const std::string got = notify.wait_for("no such message", 3);
  std::size_t keepalives = 0;
  for (std::size_t at = got.find("WATCHDOG=1"); at != std::string::npos; at = got.find("WATCHDOG=1", at + 1))
    ++keepalives;
  EXPECT_GE(keepalives, 10u) << "keep-alives in 3 s at a 0.4 s watchdog: " << keepalives << "\n"
                             << daemon.err();
  EXPECT_EQ(daemon.err().find("stopped making progress"), std::string::npos) << daemon.err();
  daemon.signal(SIGTERM);
  EXPECT_EQ(daemon.wait(10), 0) << daemon.err();
  base.signal(SIGTERM);
  EXPECT_EQ(base.wait(10), 0);
  ::unlink(config.c_str());
  std::filesystem::remove_all(state_dir);
}

TEST(Daemon, RefusesABadConfigWithExit78) {
  const std::string config = "/tmp/followd-daemon-bad-" + std::to_string(::getpid()) + ".yaml";
  write(config, "version: 1\nkobuki:\n  devce: sim\n");
  const ProcessResult r = run_followd({"run", "--config", config});
  EXPECT_EQ(r.exit_code, 78);
  EXPECT_NE(r.err.find(config + ":3:3: kobuki.devce: unknown key (did you mean 'kobuki.device'?)"),
            std::string::npos)
      << r.err;
  ::unlink(config.c_str());
}

}  // namespace
}  // namespace followd::test
