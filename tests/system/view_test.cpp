// SPDX-License-Identifier: Apache-2.0
// followd view as a black box: the page served from the simulated world, loaded by headless Chromium, shows
// both camera panes with the detection drawn where the beacon is (pixels of the screenshot, against the
// detection's image points from /status.json); the server refuses writes and survives malformed and oversized
// requests; SIGTERM stops it.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <thread>

#include "run_process.hpp"

namespace followd::test {
namespace {

namespace fs = std::filesystem;

/// Sends `request` as it is and returns the server's answer (empty when it closes without one; 5 s at most).
std::string get(int port, const std::string& path) {
  return http_get(port, path);
}

int status_code(const std::string& response) {
  std::smatch m;
  if (!std::regex_search(response, m, std::regex(R"(^HTTP/1\.[01] (\d{3}))"))) return -1;
  return std::stoi(m[1]);
}

class View : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("followd-view-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    // The person stands 1.6 m ahead and a little to the left, facing the robot, for the whole test.
    scenario_ = (dir_ / "standing.yaml").string();
    std::ofstream(scenario_) << "version: 1\nname: standing\nduration_s: 600\ntarget: ir\nperson:\n"
                                "  start: [1.6, 0.25]\n  path:\n    - {pause_s: 600}\n";
    view_ = std::make_unique<Background>(std::vector<std::string>{
        "view", "--bind", "127.0.0.1:0", "--scenario", scenario_, "--duration", "120", "--set",
        "state_dir=" + dir_.string(), "--set", "sim_cameras=rendered"});
    const std::string line = view_->first_line(20);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(line, m, std::regex(R"(serving http://127\.0\.0\.1:(\d+)/)")))
        << line << view_->err();
    port_ = std::stoi(m[1]);
  }
  void TearDown() override {
    if (view_) {
      view_->signal(SIGTERM);
      EXPECT_EQ(view_->wait(10), 0) << view_->err();
    }
    fs::remove_all(dir_);
  }

  /// The front camera's detection points from /status.json, once it has one.
  std::vector<cv::Point2f> front_detection() const {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    const std::regex points(
        R"re("camera":"front".*?"points_px":\[\[([\d.]+),([\d.]+)\],\[([\d.]+),([\d.]+)\],\[([\d.]+),([\d.]+)\]\])re");
    while (std::chrono::steady_clock::now() < until) {
      const std::string s = get(port_, "/status.json");
      std::smatch m;
      if (std::regex_search(s, m, points)) {
        std::vector<cv::Point2f> out;
        for (std::size_t i = 0; i < 3; ++i)
          out.emplace_back(std::stof(m[1 + 2 * i]), std::stof(m[2 + 2 * i]));
        return out;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    return {};
  }

  fs::path dir_;
  std::string scenario_;
  std::unique_ptr<Background> view_;
  int port_ = 0;
};

bool is_grey(const cv::Vec3b& p) {
  return std::abs(p[0] - p[1]) < 14 && std::abs(p[1] - p[2]) < 14;
}
bool is_green(const cv::Vec3b& p) {  // BGR
  return p[1] > 170 && p[0] < 110 && p[2] < 110;
}
/// Any green pixel within `r` of `at`.
bool green_near(const cv::Mat& img, cv::Point2f at, int r) {
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const int x = static_cast<int>(at.x) + dx, y = static_cast<int>(at.y) + dy;
      if (x >= 0 && y >= 0 && x < img.cols && y < img.rows && is_green(img.at<cv::Vec3b>(y, x))) return true;
    }
  }
  return false;
}

TEST_F(View, ChromiumShowsBothCamerasWithTheBeaconAnnotatedWhereItIs) {
  const std::vector<cv::Point2f> beacon = front_detection();
  ASSERT_EQ(beacon.size(), 3u) << get(port_, "/status.json");
  // The front camera's detections go through the people tracker: the beacon becomes a track, followed, at
  // the detection's range (the labels on the frame are its id).
  {
    const std::regex followed(
        R"re("camera":"front".*?"tracks":\[\{"id":\d+,"followed":true,"range_m":([\d.]+))re");
    const std::regex detected(R"re("camera":"front".*?"detections":\[\{"range_m":([\d.]+))re");
    std::smatch m, d;
    std::string s;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < until) {
      s = get(port_, "/status.json");
      if (std::regex_search(s, m, followed) && std::regex_search(s, d, detected)) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    ASSERT_TRUE(std::regex_search(s, m, followed)) << s;
    ASSERT_TRUE(std::regex_search(s, d, detected)) << s;
    EXPECT_NEAR(std::stod(m[1]), std::stod(d[1]), 0.3) << s;
  }
  const std::string shot = (dir_ / "view.png").string();
  const std::string cmd =
      "timeout 90 chromium --headless --no-sandbox --disable-gpu --hide-scrollbars "
      "--force-device-scale-factor=1 --window-size=1320,900 --screenshot=" +
      shot + " http://127.0.0.1:" + std::to_string(port_) + "/ >" + (dir_ / "chromium.log").string() +
      " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "chromium failed; is it installed (scripts/setup-deps)?";
  const cv::Mat img = cv::imread(shot, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty()) << shot;
  ASSERT_GE(img.cols, 1300);
  ASSERT_GE(img.rows, 600);
  // The page: a header 40 px tall, the front pane at x 0, the rear at x 660, each 640×480 at 1:1.
  const cv::Point front(0, 40), rear(660, 40);
  for (const cv::Point origin : {front, rear}) {
    int grey = 0, total = 0;
    for (int y = 40; y < 440; y += 4) {
      for (int x = 10; x < 630; x += 4) {
        grey += is_grey(img.at<cv::Vec3b>(origin.y + y, origin.x + x));
        ++total;
      }
    }
    EXPECT_GT(grey, total * 95 / 100) << "the pane at x " << origin.x << " shows no camera frame";
  }
  // Between the panes is the page's background, not a frame: the panes are where the test looks.
  EXPECT_FALSE(is_grey(img.at<cv::Vec3b>(300, 650)));
  // The beacon's triangle is drawn green at each LED the detector reported...
  for (const cv::Point2f& p : beacon) {
    EXPECT_TRUE(green_near(img, p + cv::Point2f(front), 3)) << "no annotation at LED " << p;
  }
  // ...and nowhere far from it in the front pane, nor anywhere in the rear one (nothing is behind the robot).
  int green_far = 0, green_rear = 0;
  const cv::Point2f centre = (beacon[0] + beacon[1] + beacon[2]) * (1.0f / 3.0f);
  for (int y = 30; y < 470; ++y) {
    for (int x = 0; x < 640; ++x) {
      if (std::hypot(static_cast<float>(x) - centre.x, static_cast<float>(y) - centre.y) > 120.0f &&
          is_green(img.at<cv::Vec3b>(front.y + y, front.x + x))) {
        ++green_far;
      }
      green_rear += is_green(img.at<cv::Vec3b>(rear.y + y, rear.x + x));
    }
  }
  EXPECT_LT(green_far, 20);
  EXPECT_EQ(green_rear, 0);
}

TEST_F(View, ReadOnlyAndRobustAgainstBadRequests) {
  EXPECT_EQ(status_code(get(port_, "/")), 200);
  const std::string frame = get(port_, "/frame/front.jpg");
  const bool frame_ok = status_code(frame) == 200 || status_code(frame) == 503;  // 503 before the first frame
  EXPECT_TRUE(frame_ok) << frame.substr(0, 200);
  EXPECT_EQ(status_code(get(port_, "/frame/side.jpg")), 404);
  EXPECT_EQ(status_code(get(port_, "/../../etc/passwd")), 404);
  EXPECT_EQ(status_code(http_raw(port_,
                                 "POST /status.json HTTP/1.1\r\nHost: x\r\nContent-Length: 3\r\n"
                                 "Connection: close\r\n\r\nabc")),
            405);
  EXPECT_EQ(status_code(http_raw(port_, "DELETE / HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")), 405);
  // Malformed: no request line, a bogus method, a broken version, binary junk.
  for (const std::string& bad :
       {std::string("GARBAGE\r\n\r\n"), std::string("BREW / HTTP/1.1\r\n\r\n"),
        std::string("GET / HTTX/9\r\n\r\n"), std::string("\x01\x02\xff\xfe\r\n\r\n", 8)}) {
    const int code = status_code(http_raw(port_, bad));
    EXPECT_TRUE(code == 400 || code == -1) << "'" << bad << "' → " << code;
  }
  // Oversized: a 20 kB request line, a 20 kB header, a 100 MB body announced.
  EXPECT_EQ(status_code(get(port_, "/" + std::string(20000, 'a'))), 414);
  const int big_header =
      status_code(http_raw(port_, "GET / HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(20000, 'b') +
                                      "\r\nConnection: close\r\n\r\n"));
  EXPECT_TRUE(big_header == 400 || big_header == 431 || big_header == -1) << big_header;
  EXPECT_EQ(status_code(http_raw(port_,
                                 "POST / HTTP/1.1\r\nHost: x\r\nContent-Length: 100000000\r\n"
                                 "Connection: close\r\n\r\nxyz")),
            413);
  // Still serving, with the detector's keys on the status.
  const std::string status = get(port_, "/status.json");
  EXPECT_EQ(status_code(status), 200);
  EXPECT_NE(status.find("\"key\":\"beacon.threshold\",\"value\":\"200\""), std::string::npos) << status;
}

// A stop asked for before the HTTP server's listener runs (here, --duration ends at once) still stops it.
TEST(ViewDuration, AViewThatEndsAtOnceStopsItsServer) {
  const fs::path dir = fs::temp_directory_path() / ("followd-view-short-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (int i = 0; i < 5; ++i) {
    const ProcessResult r = run_followd(
        {"view", "--bind", "127.0.0.1:0", "--duration", "0.000001", "--set", "state_dir=" + dir.string()},
        20);
    EXPECT_EQ(r.exit_code, 0) << "run " << i << ": " << r.out << r.err;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace followd::test
