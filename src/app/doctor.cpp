// SPDX-License-Identifier: Apache-2.0
// followd doctor.
#include "app/doctor.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <thread>

#include "core/json.hpp"
#include "drivers/bno055/bno055.hpp"
#include "drivers/bno055/bno055_registers.hpp"
#include "drivers/kobuki/driver.hpp"
#include "drivers/lidarlite/lidarlite.hpp"
#include "drivers/v4l2/capture.hpp"
#include "hal/open_error.hpp"

namespace followd::app {
namespace {

constexpr std::uint8_t kBnoStResult = 0x36;  // ST_RESULT: bit 0 accelerometer, 1 magnetometer, 2 gyro, 3 MCU
constexpr double kMinFeedbackHz = 45.0;      // the base streams at 50 Hz (hardware.md 1.1)
constexpr double kIrBrightFraction = 0.005;  // more of the frame above the threshold than the beacon's LEDs
constexpr int kFrameTimeoutMs = 500;

std::string fmt(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string fmt(const char* format, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, format);
  std::vsnprintf(buf, sizeof buf, format, ap);
  va_end(ap);
  return buf;
}

void sleep_until_ns(TimeNs t) {
  const TimeNs now = monotonic_now_ns();
  if (t > now) std::this_thread::sleep_for(std::chrono::nanoseconds(t - now));
}

class Checks {
 public:
  explicit Checks(DoctorReport& r) : r_(r) {}
  void ok(std::string name, std::string message) {
    add(std::move(name), CheckStatus::kOk, std::move(message));
  }
  void warn(std::string name, std::string message, std::string hint) {
    add(std::move(name), CheckStatus::kWarn, std::move(message), std::move(hint));
  }
  void fail(std::string name, std::string message, std::string hint = {}) {
    add(std::move(name), CheckStatus::kFail, std::move(message), std::move(hint));
  }
  void add(std::string name, CheckStatus s, std::string message, std::string hint = {}) {
    r_.checks.push_back({std::move(name), s, std::move(message), std::move(hint)});
  }

 private:
  DoctorReport& r_;
};

// ---- the process and the device nodes -------------------------------------------------------------------

void check_process(Checks& c, const DoctorOptions& o) {
  std::vector<gid_t> groups(static_cast<std::size_t>(std::max(0, ::getgroups(0, nullptr))));
  const int n = ::getgroups(static_cast<int>(groups.size()), groups.data());
  groups.resize(static_cast<std::size_t>(std::max(0, n)));
  std::set<std::string> names{hal::group_name(::getegid(), o.group_file)};
  for (const gid_t g : groups) names.insert(hal::group_name(g, o.group_file));
  std::string list;
  for (const auto& g : names) {
    if (!list.empty()) list += ", ";
    list += g;
  }
  c.ok("process", fmt("uid %u, groups %s", static_cast<unsigned>(::geteuid()), list.c_str()));
}

// The flight recorder: its mode, whether its directory can be written, the free space there against its
// budget, and the recordings it holds.
void check_recorder(Checks& c, const Config& config) {
  const RecorderConfig& rc = config.recorder;
  if (rc.mode == RecorderMode::kOff) {
    c.ok("recorder", "off (recorder.mode events keeps the seconds around each incident)");
    return;
  }
  const std::string dir = rc.dir.empty() ? config.state_dir + "/recordings" : rc.dir;
  const char* mode = rc.mode == RecorderMode::kEvents ? "events" : "continuous";
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || ::access(dir.c_str(), W_OK) != 0) {
    c.fail("recorder",
           fmt("%s: %s cannot be written%s", mode, dir.c_str(), ec ? (": " + ec.message()).c_str() : ""),
           "the service's unit grants STATE_DIR; set recorder.dir inside it, or fix the directory's owner");
    return;
  }
  std::size_t files = 0;
  std::uint64_t bytes = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    if (!e.is_regular_file(ec)) continue;
    const std::string name = e.path().filename().string();
    if (!name.ends_with(".mcap") && !name.ends_with(".mcap.part")) continue;
    ++files;
    bytes += e.file_size(ec);
  }
  struct statvfs fs {};
  const double free_mb = ::statvfs(dir.c_str(), &fs) == 0
                             ? static_cast<double>(fs.f_bavail) * static_cast<double>(fs.f_frsize) / 1048576.0
                             : -1;
  const double need_mb = rc.mode == RecorderMode::kContinuous ? rc.max_disk_mb : 4 * rc.max_file_mb;
  const std::string what = fmt("%s in %s: %zu recordings, %.1f MiB; %.0f MiB free", mode, dir.c_str(), files,
                               static_cast<double>(bytes) / 1048576.0, free_mb);
  if (free_mb >= 0 && free_mb < need_mb - static_cast<double>(bytes) / 1048576.0) {
    c.warn("recorder", what,
           fmt("less free space than the recorder may use (%.0f MiB): lower recorder.max_disk_mb or free the "
               "disk",
               need_mb));
  } else {
    c.ok("recorder", what);
  }
}

// The fleet metrics' file: whether its directory can be written (node_exporter's textfile collector reads
// it).
void check_metrics(Checks& c, const Config& config) {
  if (config.metrics_textfile.empty()) return;
  const std::filesystem::path file(config.metrics_textfile);
  const std::string dir = file.has_parent_path() ? file.parent_path().string() : ".";
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    c.fail("metrics", fmt("%s: its directory %s does not exist", file.c_str(), dir.c_str()),
           "point metrics.textfile into node_exporter's --collector.textfile.directory");
    return;
  }
  if (::access(dir.c_str(), W_OK) != 0) {
    c.fail("metrics", fmt("%s: its directory %s cannot be written", file.c_str(), dir.c_str()),
           "give the service's user write permission there, and the unit ReadWritePaths= for it");
    return;
  }
  if (file.extension() != ".prom") {
    c.warn("metrics", fmt("%s: node_exporter's textfile collector reads only *.prom files", file.c_str()),
           "name the file followd.prom");
    return;
  }
  c.ok("metrics", fmt("%s, every %.0f s", file.c_str(), config.metrics_every_s));
}

// Whether the node at `path` may be opened; a fail line says why not.
bool check_node(Checks& c, const std::string& name, hal::DeviceKind kind, const std::string& path) {
  struct stat lst {};
  if (::lstat(path.c_str(), &lst) != 0 || ::access(path.c_str(), F_OK) != 0) {
    c.fail(name, hal::open_error(kind, path, ENOENT).message);
    return false;
  }
  std::string where = path;
  if (S_ISLNK(lst.st_mode)) {
    std::error_code ec;
    const auto target = std::filesystem::canonical(path, ec);
    where += " -> " + (ec ? std::string("?") : target.string());
  }
  if (!hal::is_char_device(path)) {
    c.fail(name, where + " is not a character device", "the wrong path? a device node is in /dev");
    return false;
  }
  struct stat st {};
  ::stat(path.c_str(), &st);
  const std::string group = hal::group_name(st.st_gid);
  if (::access(path.c_str(), R_OK | W_OK) != 0) {
    c.fail(name, hal::open_error(kind, path, errno).message);
    return false;
  }
  c.ok(name, fmt("%s, mode %03o, group %s: this process may open it", where.c_str(), st.st_mode & 0777,
                 group.c_str()));
  return true;
}

/// The nodes that cannot be opened, by path, with the check that said so.
using BadNodes = std::map<std::string, std::string>;

BadNodes check_nodes(Checks& c, const Config& config) {
  BadNodes bad;
  auto node = [&](const std::string& name, hal::DeviceKind kind, const DeviceChoice& d) {
    if (!d.is_path() || bad.count(d.value)) return;
    if (!check_node(c, name, kind, d.value)) bad[d.value] = name;
  };
  node("kobuki.node", hal::DeviceKind::kSerial, config.kobuki.device);
  node("imu.node", hal::DeviceKind::kI2c, config.imu.device);
  if (config.lidar.device.value != config.imu.device.value) {
    node("lidar.node", hal::DeviceKind::kI2c, config.lidar.device);
  }
  for (const CameraId id : kCameraIds) {
    node(std::string("cameras.") + camera_key_name(id) + ".node", hal::DeviceKind::kVideo,
         config.camera(id).device);
  }
  return bad;
}

/// A fail line instead of a device's checks when its node cannot be opened.
bool skip_bad(Checks& c, const BadNodes& bad, const std::string& name, const DeviceChoice& d) {
  const auto it = bad.find(d.value);
  if (it == bad.end()) return false;
  c.fail(name, "not checked: " + d.value + " cannot be opened (" + it->second + ")");
  return true;
}

// ---- the Kobuki -------------------------------------------------------------------------------------------

std::unique_ptr<kobuki::KobukiDriver> check_kobuki(Checks& c, const Config& config, const BadNodes& bad,
                                                   runtime::DeviceFactory& devices, const DoctorOptions& o) {
  if (skip_bad(c, bad, "kobuki", config.kobuki.device)) return nullptr;
  auto port = devices.kobuki(config.kobuki);
  if (!port) {
    c.fail("kobuki", port.error().message);
    return nullptr;
  }
  const std::string name = port->name;
  auto driver = std::make_unique<kobuki::KobukiDriver>(config.kobuki, name, std::move(port->link));
  const TimeNs t0 = monotonic_now_ns();
  driver->start();
  kobuki::KobukiSnapshot s = driver->latest();
  while (monotonic_now_ns() - t0 < s_to_ns(o.handshake_s)) {
    s = driver->latest();
    if (s.link == kobuki::LinkState::kUp || s.link == kobuki::LinkState::kIncompatible) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const double up_after_s = ns_to_s(monotonic_now_ns() - t0);
  const std::string where = config.kobuki.device.is_sim() ? "the simulated base" : name;
  if (s.link == kobuki::LinkState::kIncompatible) {
    c.fail("kobuki",
           fmt("%s answers with firmware %u.%u.%u: not compatible, kobuki.firmware_major is %lld",
               where.c_str(), s.firmware.major, s.firmware.minor, s.firmware.patch,
               static_cast<long long>(config.kobuki.firmware_major)),
           "update the base's firmware (kobuki_ftdi / the Kobuki firmware flasher), or set "
           "kobuki.firmware_major "
           "only if that firmware speaks the same protocol");
    return driver;
  }
  if (s.link != kobuki::LinkState::kUp) {
    c.fail(
        "kobuki",
        fmt("no handshake with %s in %.1f s (link %s, %llu packets, %llu checksum errors)", where.c_str(),
            o.handshake_s, kobuki::link_state_name(s.link), static_cast<unsigned long long>(s.packets),
            static_cast<unsigned long long>(s.checksum_errors)),
        "is the base switched on and its USB cable plugged in? Checksum errors: another program on the port "
        "(fuser), or the wrong port");
    return driver;
  }
  c.ok("kobuki",
       fmt("up on %s after %.2f s: hardware %u.%u.%u, firmware %u.%u.%u, UDID %08x-%08x-%08x", where.c_str(),
           up_after_s, s.hardware.major, s.hardware.minor, s.hardware.patch, s.firmware.major,
           s.firmware.minor, s.firmware.patch, s.udid.words[0], s.udid.words[1], s.udid.words[2]));
  // Listen for the sampling window: the feedback rate and what the sensors say.
  const kobuki::KobukiSnapshot first = driver->latest();
  const TimeNs window_start = monotonic_now_ns();
  sleep_until_ns(window_start + s_to_ns(o.sample_s));
  const kobuki::KobukiSnapshot last = driver->latest();
  const double window_s = ns_to_s(last.stamp_ns - first.stamp_ns);
  const double rate = window_s > 0 ? static_cast<double>(last.packets - first.packets) / window_s : 0.0;
  const auto errors = (last.checksum_errors - first.checksum_errors) + (last.malformed - first.malformed);
  const std::string feedback = fmt("%.1f Hz feedback, %llu bad packets, %llu resyncs in %.1f s", rate,
                                   static_cast<unsigned long long>(errors),
                                   static_cast<unsigned long long>(last.resyncs - first.resyncs), o.sample_s);
  if (rate < kMinFeedbackHz || errors > 0) {
    c.warn(
        "kobuki.feedback", feedback,
        "the base streams at 50 Hz: a slow or noisy link is a bad cable or a USB hub; the safety supervisor "
        "stops the robot when feedback is late");
  } else {
    c.ok("kobuki.feedback", feedback);
  }
  const std::string battery =
      fmt("%.1f V, %.0f %% (low below %.1f V, dangerous below %.1f V)", last.battery_v, last.battery_percent,
          config.kobuki.battery_low_v, config.kobuki.battery_dangerous_v);
  if (last.battery == kobuki::BatteryLevel::kDangerous) {
    c.fail("kobuki.battery", battery, "charge the base: the robot does not drive on a dangerous battery");
  } else if (last.battery == kobuki::BatteryLevel::kLow) {
    c.warn("kobuki.battery", battery, "charge the base soon");
  } else {
    c.ok("kobuki.battery", battery);
  }
  std::string pressed;
  auto note = [&](std::uint8_t flags, const char* what) {
    static const char* kSide[] = {"right", "centre", "left"};
    for (int i = 0; i < 3; ++i) {
      if (flags & (1u << i)) pressed += std::string(pressed.empty() ? "" : ", ") + what + " " + kSide[i];
    }
  };
  note(last.bumper, "bumper");
  note(last.cliff, "cliff");
  if (last.wheel_drop & 0x1) pressed += std::string(pressed.empty() ? "" : ", ") + "right wheel dropped";
  if (last.wheel_drop & 0x2) pressed += std::string(pressed.empty() ? "" : ", ") + "left wheel dropped";
  if (pressed.empty()) {
    c.ok("kobuki.sensors", "bumpers, cliff sensors and wheel drops clear");
  } else {
    c.warn("kobuki.sensors", pressed,
           "the robot does not drive while a bumper is pressed, a cliff is seen or a wheel is dropped: is it "
           "lifted or against something?");
  }
  return driver;
}

// ---- the BNO055 ------------------------------------------------------------------------------------------

void check_imu(Checks& c, const Config& config, const BadNodes& bad, runtime::DeviceFactory& devices,
               const DoctorOptions& o) {
  const ImuConfig& imu = config.imu;
  if (skip_bad(c, bad, "imu", imu.device)) return;
  if (imu.device.is_disabled()) {
    if (config.safety.require_imu) {
      c.fail("imu", "disabled, but safety.require_imu is true: the robot will never drive",
             "set imu.device, or safety.require_imu: false");
    } else {
      c.ok("imu", "disabled by imu.device (heading from the base's gyro)");
    }
    return;
  }
  auto bus = devices.i2c(imu.device, runtime::I2cChip::kBno055, static_cast<std::uint8_t>(imu.address));
  if (!bus) {
    c.fail("imu", bus.error().message);
    return;
  }
  const auto addr = static_cast<std::uint8_t>(imu.address);
  const std::string where =
      fmt("0x%02x on %s", addr, imu.device.is_sim() ? "the simulated bus" : imu.device.value.c_str());
  // The chip id, retried through the boot window (the BNO055 NAKs while it boots).
  std::uint8_t id = 0;
  Status st = make_error(Errc::kNoAck, "no answer");
  const TimeNs until = monotonic_now_ns() + bno055::kBootWindowNs;
  while (monotonic_now_ns() < until) {
    const std::uint8_t page[2] = {bno055::kPageId, 0};
    const std::uint8_t reg[1] = {bno055::kChipId};
    st = (*bus)->transfer(addr, page, {});
    if (st) st = (*bus)->transfer(addr, reg, {&id, 1});
    if (st) break;
    std::this_thread::sleep_for(std::chrono::nanoseconds(bno055::kRetryNs));
  }
  if (!st) {
    c.fail(
        "imu", "no answer at " + where + ": " + st.error().message,
        "check the wiring and the address (imu.address: 0x28, or 0x29 with ADR high); i2cdetect -y N lists "
        "what answers on bus N");
    return;
  }
  if (id != bno055::kChipIdValue) {
    c.fail("imu", fmt("the chip at %s has id 0x%02x, not a BNO055's 0xA0", where.c_str(), id),
           "another chip at this address? check imu.address");
    return;
  }
  c.ok("imu", "BNO055 (chip id 0xA0) at " + where);
  std::uint8_t self_test = 0;
  const std::uint8_t st_reg[1] = {kBnoStResult};
  if (auto r = (*bus)->transfer(addr, st_reg, {&self_test, 1}); !r) {
    c.fail("imu.selftest", "cannot read ST_RESULT: " + r.error().message);
  } else if ((self_test & 0x0F) == 0x0F) {
    c.ok("imu.selftest", "power-on self test passed (accelerometer, magnetometer, gyroscope, MCU)");
  } else {
    std::string failed;
    const char* parts[] = {"accelerometer", "magnetometer", "gyroscope", "MCU"};
    for (int i = 0; i < 4; ++i) {
      if (!(self_test & (1u << i))) failed += std::string(failed.empty() ? "" : ", ") + parts[i];
    }
    c.fail("imu.selftest", fmt("power-on self test failed (ST_RESULT 0x%02x): %s", self_test, failed.c_str()),
           "a failed self test is a damaged or badly powered chip: check its 3.3 V supply, then replace it");
  }
  // The daemon's driver, through its whole bring-up, until fusion runs (no profile saved or restored here).
  bno055::Bno055 driver(**bus, imu, "");
  const TimeNs t0 = monotonic_now_ns();
  TimeNs next = t0;
  bno055::ImuSnapshot s;
  TimeNs ok_since = 0;
  while (monotonic_now_ns() - t0 < s_to_ns(o.handshake_s + o.sample_s)) {
    sleep_until_ns(next);
    next = driver.step(monotonic_now_ns());
    s = driver.latest();
    if (s.health == bno055::Health::kOk && ok_since == 0) ok_since = monotonic_now_ns();
    if (ok_since != 0 && monotonic_now_ns() - ok_since >= s_to_ns(o.sample_s)) break;
  }
  const std::string calib = fmt("calibration sys %u gyr %u acc %u mag %u (of 3)", s.calib_sys, s.calib_gyr,
                                s.calib_acc, s.calib_mag);
  if (s.health != bno055::Health::kOk) {
    c.fail("imu.fusion",
           fmt("fusion not running after %.1f s (%s): %llu failed transfers, %llu re-initialisations",
               o.handshake_s + o.sample_s, bno055::health_name(s.health),
               static_cast<unsigned long long>(s.failures), static_cast<unsigned long long>(s.reinits)),
           "an unreliable bus: check the wiring, pull-ups and cable length; the BNO055 stretches the clock, "
           "which some I2C adapters cannot do");
  } else {
    c.ok("imu.fusion", fmt("%s mode running, heading %.1f°, %llu reads, %llu failed; %s", imu.mode.c_str(),
                           s.yaw_rad * 180.0 / M_PI, static_cast<unsigned long long>(s.reads),
                           static_cast<unsigned long long>(s.failures), calib.c_str()));
  }
  const std::string profile = config.state_dir + "/bno055-calibration.bin";
  std::ifstream in(profile, std::ios::binary);
  if (!in) {
    c.warn(
        "imu.profile", "no saved calibration profile at " + profile,
        "the daemon saves one once the chip is fully calibrated (sys 3): turn the robot in place and move it "
        "in a figure eight once after mounting");
    return;
  }
  std::ostringstream data;
  data << in.rdbuf();
  auto decoded = bno055::decode_profile(data.str());
  if (!decoded) {
    c.fail("imu.profile", profile + ": " + decoded.error().message,
           "remove the file: the daemon saves a new one once the chip is fully calibrated");
    return;
  }
  std::error_code ec;
  const auto mtime = std::filesystem::last_write_time(profile, ec);
  const double age_days =
      ec ? -1.0
         : std::chrono::duration<double>(std::filesystem::file_time_type::clock::now() - mtime).count() /
               86400.0;
  c.ok("imu.profile", fmt("%s, saved %.1f days ago", profile.c_str(), age_days));
}

// ---- the LIDAR-Lite
// ----------------------------------------------------------------------------------------

void check_lidar(Checks& c, const Config& config, const BadNodes& bad, runtime::DeviceFactory& devices,
                 const DoctorOptions& o) {
  const LidarConfig& lidar = config.lidar;
  if (skip_bad(c, bad, "lidar", lidar.device)) return;
  if (lidar.device.is_disabled()) {
    c.ok("lidar", "disabled by lidar.device (no range from the lidar: the cameras alone measure it)");
    return;
  }
  auto bus =
      devices.i2c(lidar.device, runtime::I2cChip::kLidarLite, static_cast<std::uint8_t>(lidar.address));
  if (!bus) {
    c.fail("lidar", bus.error().message);
    return;
  }
  const std::string where = fmt("0x%02x on %s", static_cast<unsigned>(lidar.address),
                                lidar.device.is_sim() ? "the simulated bus" : lidar.device.value.c_str());
  lidarlite::LidarLite driver(**bus, lidar);
  std::vector<double> ranges;
  std::vector<int> signals;
  const TimeNs t0 = monotonic_now_ns();
  TimeNs next = t0;
  std::uint64_t seen = 0;
  lidarlite::LidarSnapshot s;
  while (monotonic_now_ns() - t0 < s_to_ns(o.sample_s)) {
    sleep_until_ns(next);
    next = driver.step(monotonic_now_ns());
    s = driver.latest();
    if (s.readings != seen) {
      seen = s.readings;
      if (s.valid) {
        ranges.push_back(s.range_m);
        signals.push_back(s.signal);
      }
    }
  }
  if (s.readings == 0) {
    if (s.timeouts > 0) {
      c.fail(
          "lidar",
          fmt("no reading from %s in %.1f s: the busy flag never cleared (%llu measurements timed out after "
              "lidar.timeout_s %.3f s)",
              where.c_str(), o.sample_s, static_cast<unsigned long long>(s.timeouts), lidar.timeout_s),
          "power-cycle the LIDAR-Lite and check its 5 V supply (it draws 85 mA, more in bursts; a 680 µF "
          "capacitor across it is recommended)");
    } else {
      c.fail("lidar",
             fmt("no answer at %s: %llu failed transfers", where.c_str(),
                 static_cast<unsigned long long>(s.failures)),
             "check the wiring and lidar.address (0x62 unless it was changed); i2cdetect -y N lists what "
             "answers");
    }
    return;
  }
  if (ranges.empty()) {
    c.warn("lidar",
           fmt("%llu readings from %s in %.1f s, none valid (no return or a weak signal)",
               static_cast<unsigned long long>(s.readings), where.c_str(), o.sample_s),
           "point it at something between 0.05 and 40 m; a dirty lens weakens the signal");
    return;
  }
  double mean = 0;
  for (const double r : ranges) mean += r;
  mean /= static_cast<double>(ranges.size());
  double var = 0;
  for (const double r : ranges) var += (r - mean) * (r - mean);
  const double spread = std::sqrt(var / static_cast<double>(ranges.size()));
  const auto [smin, smax] = std::minmax_element(signals.begin(), signals.end());
  c.ok("lidar",
       fmt("%zu valid of %llu readings from %s in %.1f s: range %.2f m, spread %.3f m, signal %d..%d",
           ranges.size(), static_cast<unsigned long long>(s.readings), where.c_str(), o.sample_s, mean,
           spread, *smin, *smax));
}

// ---- the cameras
// -------------------------------------------------------------------------------------------

struct Mode {
  std::uint32_t fourcc = 0;
  std::uint32_t width = 0, height = 0;
  std::vector<double> rates;
};

/// What the driver offers, from the V4L2 enumerations; empty when it enumerates nothing.
std::vector<Mode> enumerate_modes(hal::VideoDevice& video, int fd) {
  std::vector<Mode> modes;
  for (std::uint32_t i = 0; i < 64; ++i) {
    v4l2_fmtdesc f{};
    f.index = i;
    f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (video.ioctl(fd, VIDIOC_ENUM_FMT, &f) < 0) break;
    for (std::uint32_t j = 0; j < 64; ++j) {
      v4l2_frmsizeenum sz{};
      sz.index = j;
      sz.pixel_format = f.pixelformat;
      if (video.ioctl(fd, VIDIOC_ENUM_FRAMESIZES, &sz) < 0) break;
      if (sz.type != V4L2_FRMSIZE_TYPE_DISCRETE) {
        // Stepwise or continuous: the largest size stands for the range.
        modes.push_back({f.pixelformat, sz.stepwise.max_width, sz.stepwise.max_height, {}});
        break;
      }
      Mode m{f.pixelformat, sz.discrete.width, sz.discrete.height, {}};
      for (std::uint32_t k = 0; k < 32; ++k) {
        v4l2_frmivalenum iv{};
        iv.index = k;
        iv.pixel_format = f.pixelformat;
        iv.width = m.width;
        iv.height = m.height;
        if (video.ioctl(fd, VIDIOC_ENUM_FRAMEINTERVALS, &iv) < 0) break;
        if (iv.type != V4L2_FRMIVAL_TYPE_DISCRETE) {
          if (iv.stepwise.min.numerator > 0) {
            m.rates.push_back(static_cast<double>(iv.stepwise.min.denominator) / iv.stepwise.min.numerator);
          }
          break;
        }
        if (iv.discrete.numerator > 0) {
          m.rates.push_back(static_cast<double>(iv.discrete.denominator) / iv.discrete.numerator);
        }
      }
      modes.push_back(std::move(m));
    }
  }
  return modes;
}

std::string describe(const std::vector<Mode>& modes) {
  std::string out;
  for (const Mode& m : modes) {
    if (!out.empty()) out += "; ";
    out += fmt("%s %ux%u", fourcc_name(m.fourcc).c_str(), m.width, m.height);
    std::string rates;
    for (const double r : m.rates) {
      if (!rates.empty()) rates += "/";
      rates += fmt("%g", r);
    }
    if (!rates.empty()) out += " @" + rates + " Hz";
  }
  return out;
}

// An MJPEG frame's restart markers, as the stream line says them.
std::string describe(v4l2::JpegRestartIndex& restart) {
  const int interval = restart.interval_mcus();
  if (interval == 0) return ", no restart markers (a window decodes every row above it)";
  if (restart.cuttable()) {
    return fmt(", restart markers every %d MCUs (a window decodes only the intervals that cover it)",
               interval);
  }
  return fmt(", restart markers every %d MCUs, not on the rows of MCUs (a window decodes every row above it)",
             interval);
}

void check_camera(Checks& c, CameraId id, const Config& config, const BadNodes& bad,
                  runtime::DeviceFactory& devices, const DoctorOptions& o) {
  const std::string key = std::string("cameras.") + camera_key_name(id);
  const CameraConfig& cam = config.camera(id);
  if (cam.device.is_disabled()) {
    c.ok(key, "disabled by " + key + ".device");
    return;
  }
  if (skip_bad(c, bad, key, cam.device)) return;
  // Without its intrinsics a real camera is still probed (the simulated lens stands in).
  auto intrinsics = runtime::camera_intrinsics(id, cam);
  if (!intrinsics) c.fail(key + ".camera_info", intrinsics.error().message);
  const perception::Intrinsics lens = intrinsics ? *intrinsics : perception::simulated_fisheye();
  auto port = devices.video(id, config, lens);
  if (!port) {
    c.fail(key, port.error().message);
    return;
  }
  hal::VideoDevice& video = *port->video;
  const int fd = video.open(port->path.c_str(), O_RDWR | O_NONBLOCK);
  if (fd < 0) {
    c.fail(key, hal::open_error(hal::DeviceKind::kVideo, port->path, errno).message);
    return;
  }
  v4l2_capability cap{};
  if (video.ioctl(fd, VIDIOC_QUERYCAP, &cap) < 0) {
    const int e = errno;
    video.close(fd);
    c.fail(key, port->path + ": VIDIOC_QUERYCAP: " + std::strerror(e), "not a V4L2 node: the wrong path?");
    return;
  }
  std::vector<Mode> modes = enumerate_modes(video, fd);
  video.close(fd);
  c.ok(key, fmt("%s: driver %s, card '%s', bus %s", port->description.c_str(),
                reinterpret_cast<const char*>(cap.driver), reinterpret_cast<const char*>(cap.card),
                reinterpret_cast<const char*>(cap.bus_info)));
  const std::uint32_t want = v4l2::fourcc_for(cam.pixel_format);
  const std::string wanted =
      fmt("%s %lldx%lld @%g Hz", cam.pixel_format.c_str(), static_cast<long long>(cam.width_px),
          static_cast<long long>(cam.height_px), cam.fps_hz);
  if (modes.empty()) {
    c.warn(key + ".modes", "the driver enumerates no formats; " + wanted + " is configured",
           "v4l2-ctl --list-formats-ext -d " + port->path + " shows what it can do");
  } else {
    bool found = false;
    for (const Mode& m : modes) {
      if (m.fourcc != want || m.width != static_cast<std::uint32_t>(cam.width_px) ||
          m.height != static_cast<std::uint32_t>(cam.height_px)) {
        continue;
      }
      found = m.rates.empty() || std::any_of(m.rates.begin(), m.rates.end(),
                                             [&](double r) { return std::abs(r - cam.fps_hz) < 0.5; });
    }
    // What the camera offers in the formats followd reads (a test driver such as vivid offers dozens more).
    std::vector<Mode> readable;
    for (const Mode& m : modes) {
      if (v4l2::is_readable_fourcc(m.fourcc)) readable.push_back(m);
    }
    const std::string offered =
        readable.empty() ? fmt("none of MJPEG, YUYV and GREY (%zu modes in other formats)", modes.size())
                         : describe(readable);
    if (found) {
      c.ok(key + ".modes", wanted + " is offered; the camera offers " + offered);
    } else {
      c.fail(key + ".modes", wanted + " is not offered; the camera offers " + offered,
             "set " + key +
                 ".pixel_format, width_px, height_px and fps_hz to an offered mode (and calibrate at "
                 "that size)");
    }
  }
  // A second of frames through the daemon's own capture.
  v4l2::V4l2Capture capture(video, port->path, cam);
  if (auto st = capture.open(); !st) {
    c.fail(key + ".stream", st.error().message);
    return;
  }
  const TimeNs t0 = monotonic_now_ns();
  std::uint64_t frames = 0, corrupt = 0;
  std::string restart;  // an MJPEG camera's restart markers, as the first frame has them
  TimeNs first_stamp = 0, last_stamp = 0;
  double brightness = 0, bright_fraction_max = 0;
  std::string error;
  // The sampling window, stretched (by up to the handshake time) until two frames have come.
  for (;;) {
    const TimeNs elapsed = monotonic_now_ns() - t0;
    if (elapsed >= s_to_ns(o.sample_s) && (frames >= 2 || elapsed >= s_to_ns(o.sample_s + o.handshake_s)))
      break;
    auto frame = capture.next(kFrameTimeoutMs);
    if (!frame) {
      if (frame.error().code == Errc::kTimeout) continue;
      error = frame.error().message;
      break;
    }
    const cv::Mat* gray = (*frame)->gray();
    if (!gray) {
      ++corrupt;
      continue;
    }
    if (frames == 0) {
      first_stamp = (*frame)->stamp_ns;
      if ((*frame)->pixels.fourcc() == V4L2_PIX_FMT_MJPEG) restart = describe((*frame)->pixels.restart());
    }
    last_stamp = (*frame)->stamp_ns;
    ++frames;
    brightness += cv::mean(*gray)[0];
    const double above =
        static_cast<double>(cv::countNonZero(*gray >= static_cast<double>(config.beacon.threshold)));
    bright_fraction_max = std::max(bright_fraction_max, above / static_cast<double>(gray->total()));
  }
  const v4l2::CaptureStats stats = capture.stats();
  capture.close();
  if (!error.empty() || frames == 0) {
    c.fail(key + ".stream",
           error.empty() ? fmt("no frame in %.1f s (%llu corrupt)", o.sample_s,
                               static_cast<unsigned long long>(corrupt))
                         : error,
           "a stalled camera: unplug and replug it; on a USB 2.0 hub two MJPEG cameras share 480 Mbit/s");
    return;
  }
  brightness /= static_cast<double>(frames);
  const double fps = frames > 1 ? static_cast<double>(frames - 1) / ns_to_s(last_stamp - first_stamp) : 0.0;
  const std::string stream =
      fmt("%llu frames of %s %dx%d in %.1f s: %.1f Hz, mean brightness %.0f of 255%s%s",
          static_cast<unsigned long long>(frames), fourcc_name(stats.fourcc).c_str(), stats.width,
          stats.height, o.sample_s, fps, brightness,
          corrupt ? fmt(", %llu corrupt", static_cast<unsigned long long>(corrupt)).c_str() : "",
          restart.c_str());
  if (fps < 0.8 * cam.fps_hz || corrupt > 0) {
    c.warn(key + ".stream", stream,
           "frames slower than fps_hz or corrupt: exposure too long for the rate (exposure), or a USB link "
           "short "
           "of bandwidth");
  } else {
    c.ok(key + ".stream", stream);
  }
  if (config.detector == Detector::kIr) {
    const std::string ir = fmt("at most %.3f %% of the frame at or above beacon.threshold %lld",
                               100.0 * bright_fraction_max, static_cast<long long>(config.beacon.threshold));
    if (bright_fraction_max > kIrBrightFraction) {
      c.warn(key + ".ir", ir,
             "more light than three LEDs: an IR filter missing, a lamp or the sun in view; raise "
             "beacon.threshold "
             "or lower the exposure");
    } else {
      c.ok(key + ".ir", ir);
    }
  }
  if (!intrinsics) {
    // said above
  } else if (cam.camera_info.empty()) {
    c.ok(key + ".camera_info",
         fmt("the built-in model of the simulated lens, %dx%d", intrinsics->width, intrinsics->height));
  } else if (intrinsics->width != stats.width || intrinsics->height != stats.height) {
    c.fail(
        key + ".camera_info",
        fmt("%s is for %dx%d, the camera streams %dx%d", cam.camera_info.c_str(), intrinsics->width,
            intrinsics->height, stats.width, stats.height),
        "calibrate at the streaming size (followd calibrate fisheye), or set width_px and height_px to the "
        "calibrated size");
  } else {
    c.ok(key + ".camera_info", fmt("%s matches %dx%d", cam.camera_info.c_str(), stats.width, stats.height));
  }
}

}  // namespace

// A fourcc as v4l2-ctl prints it: its four characters (a byte that is not printable as \xNN), "-BE" for the
// big-endian flag (bit 31, V4L2_PIX_FMT_FLAG_BE_FOURCC).
std::string fourcc_name(std::uint32_t f) {
  constexpr std::uint32_t kBigEndian = 1u << 31;
  const bool be = (f & kBigEndian) != 0;
  f &= ~kBigEndian;
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const auto ch = static_cast<unsigned char>((f >> (8 * i)) & 0xff);
    if (std::isprint(ch) != 0) {
      s += static_cast<char>(ch);
    } else {
      s += fmt("\\x%02x", ch);
    }
  }
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return be ? s + "-BE" : s;
}

const char* check_status_name(CheckStatus s) {
  switch (s) {
    case CheckStatus::kOk:
      return "ok";
    case CheckStatus::kWarn:
      return "warn";
    case CheckStatus::kFail:
      return "fail";
  }
  return "?";
}

int DoctorReport::count(CheckStatus s) const {
  return static_cast<int>(
      std::count_if(checks.begin(), checks.end(), [s](const Check& c) { return c.status == s; }));
}

const Check* DoctorReport::find(const std::string& name) const {
  for (const Check& c : checks) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

std::string DoctorReport::text() const {
  std::size_t width = 0;
  for (const Check& c : checks) width = std::max(width, c.name.size());
  std::string out;
  for (const Check& c : checks) {
    out += fmt("%-4s  %-*s  ", check_status_name(c.status), static_cast<int>(width), c.name.c_str()) +
           c.message + "\n";
    if (!c.hint.empty()) out += std::string(6 + width + 2, ' ') + "hint: " + c.hint + "\n";
  }
  out += fmt("%d ok, %d warn, %d fail\n", count(CheckStatus::kOk), count(CheckStatus::kWarn),
             count(CheckStatus::kFail));
  return out;
}

std::string DoctorReport::json() const {
  JsonWriter w(6, 2);
  w.begin_object();
  w.field("ok", ok());
  w.key("counts").begin_object();
  w.field("ok", count(CheckStatus::kOk)).field("warn", count(CheckStatus::kWarn));
  w.field("fail", count(CheckStatus::kFail));
  w.end_object();
  w.key("checks").begin_array();
  for (const Check& c : checks) {
    w.begin_object();
    w.field("check", c.name).field("status", check_status_name(c.status)).field("message", c.message);
    if (!c.hint.empty()) w.field("hint", c.hint);
    w.end_object();
  }
  w.end_array();
  w.end_object();
  return w.take() + "\n";
}

DoctorReport run_doctor(const Config& config, const std::vector<std::string>& config_files,
                        runtime::DeviceFactory& devices, const DoctorOptions& options) {
  DoctorReport report;
  Checks c(report);
  if (config_files.empty()) {
    c.warn("config",
           std::string("no config file: the built-in defaults") +
               (config.kobuki.device.is_sim() ? ", the simulated world" : ""),
           "install one at /etc/followd/followd.yaml (the package's sample lists every key)");
  } else {
    std::string files;
    for (const auto& f : config_files) {
      if (!files.empty()) files += ", ";
      files += f;
    }
    c.ok("config", files + ": valid, detector " + detector_name(config.detector));
  }
  check_process(c, options);
  check_recorder(c, config);
  check_metrics(c, config);
  const BadNodes bad = check_nodes(c, config);
  Mailbox<kobuki::KobukiSnapshot> no_base;
  auto base = check_kobuki(c, config, bad, devices, options);
  devices.begin(monotonic_now_ns(), base ? base->snapshot() : no_base);
  check_imu(c, config, bad, devices, options);
  check_lidar(c, config, bad, devices, options);
  for (const CameraId id : kCameraIds) check_camera(c, id, config, bad, devices, options);
  if (base) base->stop();
  devices.stop();
  return report;
}

}  // namespace followd::app
