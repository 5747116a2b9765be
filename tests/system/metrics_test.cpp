// SPDX-License-Identifier: Apache-2.0
// Fleet metrics: a real-time simulation writes metrics.textfile, and Debian's prometheus-node-exporter,
// scraping that directory with its textfile collector on loopback, serves the followd_* series on /metrics.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <regex>
#include <string>
#include <thread>

#include "run_process.hpp"

namespace fs = std::filesystem;

namespace followd::test {
namespace {

// A free port on loopback for node_exporter.
int free_port() {
  return 20000 + static_cast<int>(::getpid() % 20000);
}

TEST(Metrics, NodeExporterServesTheFollowdSeriesWhileASimRuns) {
  const char* exporter = "/usr/bin/prometheus-node-exporter";
  ASSERT_TRUE(fs::exists(exporter)) << "prometheus-node-exporter is not installed (scripts/setup-deps)";
  const fs::path dir = fs::temp_directory_path() / ("followd-metrics-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "textfile");
  const std::string prom = (dir / "textfile" / "followd.prom").string();
  Background sim({"sim", "--scenario", "straight", "--duration", "30", "--set", "metrics.textfile=" + prom,
                  "--set", "metrics.every_s=1", "--report", (dir / "report").string()});
  const int port = free_port();
  // node_exporter is not followd: run it as a plain child process.
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string textfile = "--collector.textfile.directory=" + (dir / "textfile").string();
    const std::string listen = "--web.listen-address=127.0.0.1:" + std::to_string(port);
    ::execl(exporter, exporter, "--collector.disable-defaults", "--collector.textfile", textfile.c_str(),
            listen.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::string metrics;
  const std::regex follow(R"re(followd_state\{state="follow"\} 1)re");
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(25);
  while (std::chrono::steady_clock::now() < until) {
    metrics = http_get(port, "/metrics");
    if (std::regex_search(metrics, follow)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  sim.signal(SIGTERM);
  EXPECT_EQ(sim.wait(30), 0) << sim.err();
  fs::remove_all(dir);
  ASSERT_NE(metrics.find("HTTP/1.1 200"), std::string::npos) << metrics.substr(0, 400);
  EXPECT_TRUE(std::regex_search(metrics, follow)) << metrics;
  for (const char* series :
       {"followd_up 1", "followd_tracked 1", "# TYPE followd_loop_ticks_total counter",
        "followd_kobuki_link_up 1", "followd_camera_frames_total{camera=\"front\"}",
        "followd_loop_jitter_seconds{quantile=\"0.99\"}", "followd_resident_memory_bytes",
        "followd_cpu_seconds_total", "followd_recorder_mode{mode=\"off\"} 1",
        "followd_device_faults_total{device=\"kobuki\",kind=\"checksum\"} 0", "followd_battery_volts"}) {
    EXPECT_NE(metrics.find(series), std::string::npos) << series << "\n" << metrics;
  }
  // node_exporter read the file without complaint.
  EXPECT_NE(metrics.find("node_textfile_scrape_error 0"), std::string::npos) << metrics;
}

}  // namespace
}  // namespace followd::test
