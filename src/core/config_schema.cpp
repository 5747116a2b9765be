// SPDX-License-Identifier: Apache-2.0
// The schema: every configuration key with its type, unit, range, doc and place in Config. Defaults are the
// initial values of Config's members, so each default is written once.
#include <cmath>
#include <numbers>

#include "core/config.hpp"

namespace followd {
namespace {

void from_value(bool& out, const ConfigValue& v) {
  out = std::get<bool>(v);
}
void from_value(std::int64_t& out, const ConfigValue& v) {
  out = std::get<std::int64_t>(v);
}
void from_value(double& out, const ConfigValue& v) {
  out = std::get<double>(v);
}
void from_value(std::string& out, const ConfigValue& v) {
  out = std::get<std::string>(v);
}
void from_value(std::vector<double>& out, const ConfigValue& v) {
  out = std::get<std::vector<double>>(v);
}
void from_value(DeviceChoice& out, const ConfigValue& v) {
  out.value = std::get<std::string>(v);
}
ConfigValue to_value(const DeviceChoice& d) {
  return d.value;
}
template <class T>
ConfigValue to_value(const T& v) {
  return v;
}

template <class T>
constexpr ValueKind kind_of() {
  if constexpr (std::is_same_v<T, bool>) return ValueKind::kBool;
  if constexpr (std::is_same_v<T, std::int64_t>) return ValueKind::kInt;
  if constexpr (std::is_same_v<T, double>) return ValueKind::kDouble;
  if constexpr (std::is_same_v<T, std::vector<double>>) return ValueKind::kDoubleList;
  return ValueKind::kString;
}

struct Builder {
  std::vector<KeySpec> keys;
  bool tunable = false;  // the section being built is reloadable by SIGHUP

  template <class Ref>
  KeySpec& add(std::string path, std::string unit, double lo, double hi, std::string doc, Ref ref) {
    using T = std::remove_reference_t<decltype(ref(std::declval<Config&>()))>;
    KeySpec spec;
    spec.path = std::move(path);
    spec.kind = kind_of<T>();
    spec.unit = std::move(unit);
    spec.min = lo;
    spec.max = hi;
    spec.doc = std::move(doc);
    spec.tunable = tunable;
    spec.set = [ref](Config& c, const ConfigValue& v) { from_value(ref(c), v); };
    spec.get = [ref](const Config& c) { return to_value(ref(const_cast<Config&>(c))); };
    spec.default_value = spec.get(Config{});
    keys.push_back(std::move(spec));
    return keys.back();
  }
  template <class Ref>
  KeySpec& choice(std::string path, std::vector<std::string> choices, std::string doc, Ref ref) {
    KeySpec& k = add(std::move(path), "", 0, 0, std::move(doc), ref);
    k.choices = std::move(choices);
    return k;
  }
  /// A choice stored as an enum: `names[i]` is the enum's value i.
  template <class Ref>
  KeySpec& choice_enum(std::string path, const std::vector<std::string>& names, std::string doc, Ref ref) {
    using E = std::remove_reference_t<decltype(ref(std::declval<Config&>()))>;
    KeySpec spec;
    spec.path = std::move(path);
    spec.kind = ValueKind::kString;
    spec.doc = std::move(doc);
    spec.choices = names;
    spec.tunable = tunable;
    spec.set = [ref, names](Config& c, const ConfigValue& v) {
      const auto& name = std::get<std::string>(v);
      for (std::size_t i = 0; i < names.size(); ++i) {
        if (names[i] == name) ref(c) = static_cast<E>(i);
      }
    };
    spec.get = [ref, names](const Config& c) -> ConfigValue {
      return names[static_cast<std::size_t>(ref(const_cast<Config&>(c)))];
    };
    spec.default_value = spec.get(Config{});
    keys.push_back(std::move(spec));
    return keys.back();
  }
  template <class Ref>
  KeySpec& text(std::string path, std::string doc, Ref ref) {
    return add(std::move(path), "", 0, 0, std::move(doc), ref);
  }
  template <class Ref>
  KeySpec& device(std::string path, bool optional, std::string doc, Ref ref) {
    KeySpec& k = add(std::move(path), "", 0, 0, std::move(doc), ref);
    k.check = [optional](const std::string& v) -> std::string {
      if (v == "sim" || v.starts_with("/")) return "";
      if (v == "disabled") return optional ? "" : "this device cannot be disabled (use a device path or sim)";
      return "expected a device path starting with '/', 'sim'" +
             std::string(optional ? " or 'disabled'" : "") + ", got '" + v + "'";
    };
    return k;
  }
};

std::string path_check(const std::string& v) {
  if (v.empty() || v.starts_with("/")) return "";
  return "expected an absolute path, got '" + v + "'";
}

void add_camera(Builder& b, CameraId id) {
  const std::string p = std::string("cameras.") + camera_key_name(id) + ".";
  auto ref = [id](auto member) {
    return [ id, member ](Config & c) -> auto& {
      return c.camera(id).*member;
    };
  };
  b.device(p + "device", true, "V4L2 capture device (/dev/videoN or /dev/v4l/by-path/...), sim or disabled",
           ref(&CameraConfig::device));
  b.add(p + "width_px", "px", 64, 4096, "requested frame width (the driver may adjust it)",
        ref(&CameraConfig::width_px));
  b.add(p + "height_px", "px", 48, 4096, "requested frame height", ref(&CameraConfig::height_px));
  b.add(p + "fps_hz", "Hz", 1, 240, "requested frame rate", ref(&CameraConfig::fps_hz));
  b.choice(p + "pixel_format", {"mjpeg", "yuyv", "grey"}, "pixel format to negotiate",
           ref(&CameraConfig::pixel_format));
  b.add(p + "buffers", "", 2, 8, "mmap buffers; few keep frames fresh", ref(&CameraConfig::buffers));
  b.add(p + "sim_restart_mcus", "MCUs", 0, 65535,
        "the simulated camera's MJPEG restart interval (0 = no restart markers); a tracked window of a frame "
        "with restart markers decodes only the intervals that cover it",
        ref(&CameraConfig::sim_restart_mcus));
  b.add(p + "exposure", "100us", -1, 100000, "V4L2 absolute exposure; -1 keeps the driver's setting",
        ref(&CameraConfig::exposure));
  b.add(p + "gain", "", -1, 100000, "V4L2 gain; -1 keeps the driver's setting", ref(&CameraConfig::gain));
  b.add(p + "stall_timeout_s", "s", 0.05, 10, "no frame for this long: the camera is reported stalled",
        ref(&CameraConfig::stall_timeout_s));
  b.add(p + "idle_detect_every", "frames", 1, 30,
        "while the other camera tracks the person and this one has not seen them for a while, detect on one "
        "frame in this many (an idle camera costs a third); 1 = every frame",
        ref(&CameraConfig::idle_detect_every));
  b.text(p + "camera_info", "ROS camera_info YAML with the intrinsics; empty = the simulated lens",
         ref(&CameraConfig::camera_info))
      .check = path_check;
  b.add(p + "x_m", "m", -5, 5, "camera position in the base frame, x forward", ref(&CameraConfig::x_m));
  b.add(p + "y_m", "m", -5, 5, "camera position in the base frame, y left", ref(&CameraConfig::y_m));
  b.add(p + "z_m", "m", -5, 5, "camera position in the base frame, z up", ref(&CameraConfig::z_m));
  b.add(p + "roll_rad", "rad", -std::numbers::pi, std::numbers::pi, "camera body roll about base x",
        ref(&CameraConfig::roll_rad));
  b.add(p + "pitch_rad", "rad", -std::numbers::pi / 2, std::numbers::pi / 2,
        "camera body pitch, positive down", ref(&CameraConfig::pitch_rad));
  b.add(p + "yaw_rad", "rad", -std::numbers::pi, std::numbers::pi, "camera body yaw; the rear camera has pi",
        ref(&CameraConfig::yaw_rad));
  b.add(p + "mapping.enabled", "", 0, 0, "apply the quadratic fisheye-to-Euclidean map",
        ref(&CameraConfig::mapping_enabled));
  b.add(p + "mapping.bearing", "rad", 3, 3, "[c0, c1, c2]: bearing = c0 + c1 b + c2 b^2",
        ref(&CameraConfig::mapping_bearing));
  b.add(p + "mapping.range", "m", 3, 3, "[c0, c1, c2]: range = c0 + c1 r + c2 r^2",
        ref(&CameraConfig::mapping_range));
}

std::vector<KeySpec> build_schema() {
  Builder b;
  b.add(
      "version", "", 1, 1, "configuration format version", [](Config & c) -> auto& { return c.version; });
  b.text(
       "log_level", "log levels per component, e.g. kobuki=debug,*=info",
       [](Config & c) -> auto& { return c.log_level; })
      .tunable = true;
  b.text(
       "state_dir", "calibration profiles and telemetry", [](Config & c) -> auto& { return c.state_dir; })
      .check = path_check;
  b.text(
       "status_file", "JSON status updated once a second; empty = none",
       [](Config & c) -> auto& { return c.status_file; })
      .check = path_check;
  b.text(
       "metrics.textfile",
       "the status as Prometheus series (followd_*) for node_exporter's textfile collector: a .prom file in "
       "its --collector.textfile.directory, rewritten atomically; empty = none",
       [](Config & c) -> auto& { return c.metrics_textfile; })
      .check = path_check;
  b.add(
      "metrics.every_s", "s", 1, 3600, "how often the metrics file is rewritten",
      [](Config & c) -> auto& { return c.metrics_every_s; });
  b.choice_enum(
      "detector", detector_names(), "which target the person wears: IR beacon or ArUco marker",
      [](Config & c) -> auto& { return c.detector; });
  b.choice_enum(
      "sim_cameras", sim_cameras_names(),
      "simulated cameras: detections from ground truth, or rendered frames through emulated V4L2 devices, "
      "the real "
      "capture and the IR detector",
      [](Config & c) -> auto& { return c.sim_cameras; });

  b.add(
      "telemetry.enabled", "", 0, 0, "write the rotating telemetry log STATE_DIR/telemetry.jsonl",
      [](Config & c) -> auto& { return c.telemetry.enabled; });
  b.add(
      "telemetry.max_file_mb", "MiB", 0.01, 1024, "size at which the telemetry log rotates",
      [](Config & c) -> auto& { return c.telemetry.max_file_mb; });
  b.add(
      "telemetry.files", "", 1, 100, "telemetry files kept, the newest included",
      [](Config & c) -> auto& { return c.telemetry.files; });
  b.add(
      "telemetry.every_ticks", "", 1, 1000, "one tick record per N control ticks (events are always written)",
      [](Config & c) -> auto& { return c.telemetry.every_ticks; });
  b.choice_enum(
      "recorder.mode", recorder_mode_names(),
      "the flight recorder (MCAP files that Foxglove, Lichtblick and PlotJuggler open): off; events (the "
      "last "
      "pre_s seconds kept in memory, written with post_s after each event: the person lost, a search given "
      "up, a safety stop of any kind, a mark from the operator: SIGUSR1 or `followd mark`); continuous "
      "(files "
      "rotated at max_file_mb, the oldest deleted to stay under max_disk_mb)",
      [](Config & c) -> auto& { return c.recorder.mode; });
  b.text(
      "recorder.dir", "where the recordings go; empty = STATE_DIR/recordings",
      [](Config & c) -> auto& { return c.recorder.dir; });
  b.add(
      "recorder.pre_s", "s", 0, 600, "events: seconds before each event that its file holds",
      [](Config & c) -> auto& { return c.recorder.pre_s; });
  b.add(
      "recorder.post_s", "s", 0, 600, "events: seconds after the last event that its file holds",
      [](Config & c) -> auto& { return c.recorder.post_s; });
  b.add(
      "recorder.frame_rate_hz", "Hz", 0, 120,
      "camera frames recorded per camera and second (one in every fps / this; 0 = none)",
      [](Config & c) -> auto& { return c.recorder.frame_rate_hz; });
  b.add(
      "recorder.ring_mb", "MiB", 1, 4096,
      "events: the memory the pre-event seconds may take (the oldest go first beyond it)",
      [](Config & c) -> auto& { return c.recorder.ring_mb; });
  b.add(
      "recorder.max_file_mb", "MiB", 1, 65536, "continuous: size at which a recording file is closed",
      [](Config & c) -> auto& { return c.recorder.max_file_mb; });
  b.add(
      "recorder.max_disk_mb", "MiB", 1, 1048576,
      "continuous: the recordings are kept under this, the oldest deleted",
      [](Config & c) -> auto& { return c.recorder.max_disk_mb; });
  b.add(
      "control.rate_hz", "Hz", 5, 500, "fixed control loop rate",
      [](Config & c) -> auto& { return c.control.rate_hz; });
  b.add(
      "control.realtime_priority", "", 0, 99, "SCHED_FIFO priority of the control thread; 0 = normal",
      [](Config & c) -> auto& { return c.control.realtime_priority; });
  b.add(
      "control.cpu", "", -1, 255, "CPU the control thread is pinned to; -1 = any",
      [](Config & c) -> auto& { return c.control.cpu; });
  b.add(
      "control.mlockall", "", 0, 0, "lock the process memory (needs LimitMEMLOCK)",
      [](Config & c) -> auto& { return c.control.mlockall; });

  b.device(
      "kobuki.device", false, "Kobuki serial port or sim",
      [](Config & c) -> auto& { return c.kobuki.device; });
  b.add(
      "kobuki.command_timeout_s", "s", 0.02, 2,
      "no command from the loop for this long: the driver sends zero",
      [](Config & c) -> auto& { return c.kobuki.command_timeout_s; });
  b.add(
      "kobuki.link_timeout_s", "s", 0.03, 2, "no valid packet for this long: link down",
      [](Config & c) -> auto& { return c.kobuki.link_timeout_s; });
  b.add(
      "kobuki.reconnect_backoff_max_s", "s", 0.1, 60, "longest wait between reconnection attempts",
      [](Config & c) -> auto& { return c.kobuki.reconnect_backoff_max_s; });
  b.add(
      "kobuki.firmware_major", "", 0, 255, "required firmware major version",
      [](Config & c) -> auto& { return c.kobuki.firmware_major; });
  b.add(
      "kobuki.use_gyro_heading", "", 0, 0, "heading from the base's gyro instead of the wheels",
      [](Config & c) -> auto& { return c.kobuki.use_gyro_heading; });
  b.add(
      "kobuki.battery_capacity_v", "V", 10, 20, "voltage of a full battery",
      [](Config & c) -> auto& { return c.kobuki.battery_capacity_v; });
  b.add(
      "kobuki.battery_low_v", "V", 10, 20, "low battery warning",
      [](Config & c) -> auto& { return c.kobuki.battery_low_v; });
  b.add(
      "kobuki.battery_dangerous_v", "V", 10, 20, "battery voltage at which the robot stops",
      [](Config & c) -> auto& { return c.kobuki.battery_dangerous_v; });

  b.device(
      "imu.device", true, "I2C bus of the BNO055 (/dev/i2c-N), sim or disabled",
      [](Config & c) -> auto& { return c.imu.device; });
  b.add(
      "imu.address", "", 0x08, 0x77, "7-bit I2C address (0x28 or 0x29)",
      [](Config & c) -> auto& { return c.imu.address; });
  b.choice(
      "imu.mode", {"imu", "ndof"}, "fusion mode: imu (no magnetometer) or ndof",
      [](Config & c) -> auto& { return c.imu.mode; });
  b.choice(
      "imu.placement", {"P0", "P1", "P2", "P3", "P4", "P5", "P6", "P7"}, "axis remap placement preset",
      [](Config & c) -> auto& { return c.imu.placement; });
  b.add(
      "imu.axis_map_config", "", -1, 0x3F,
      "raw AXIS_MAP_CONFIG for a mounting no preset covers; -1 = the placement's",
      [](Config & c) -> auto& { return c.imu.axis_map_config; });
  b.add(
      "imu.axis_map_sign", "", -1, 0x07, "raw AXIS_MAP_SIGN; -1 = the placement's",
      [](Config & c) -> auto& { return c.imu.axis_map_sign; });
  b.add(
      "imu.rate_hz", "Hz", 1, 200, "read rate", [](Config & c) -> auto& { return c.imu.rate_hz; });
  b.add(
      "imu.max_failures", "", 1, 1000, "failed reads in a row before re-initialising",
      [](Config & c) -> auto& { return c.imu.max_failures; });

  b.device(
      "lidar.device", true, "I2C bus of the LIDAR-Lite v3HP, sim or disabled",
      [](Config & c) -> auto& { return c.lidar.device; });
  b.add(
      "lidar.address", "", 0x08, 0x77, "7-bit I2C address",
      [](Config & c) -> auto& { return c.lidar.address; });
  b.add(
      "lidar.preset", "", 0, 6, "Garmin configuration 0..6 (0 = balanced default)",
      [](Config & c) -> auto& { return c.lidar.preset; });
  b.add(
      "lidar.bias_correction_interval", "", 0, 10000, "one bias-corrected reading every N; 0 = never",
      [](Config & c) -> auto& { return c.lidar.bias_correction_interval; });
  b.add(
      "lidar.rate_hz", "Hz", 1, 500, "measurement rate", [](Config & c) -> auto& { return c.lidar.rate_hz; });
  b.add(
      "lidar.timeout_s", "s", 0.001, 1, "longest wait for the busy flag to clear",
      [](Config & c) -> auto& { return c.lidar.timeout_s; });
  b.add(
      "lidar.max_failures", "", 1, 1000, "failed readings in a row before re-initialising",
      [](Config & c) -> auto& { return c.lidar.max_failures; });

  for (const CameraId id : kCameraIds) add_camera(b, id);

  b.tunable = true;
  b.add(
      "beacon.width_m", "m", 0.01, 1, "distance between the two base LEDs",
      [](Config & c) -> auto& { return c.beacon.width_m; });
  b.add(
      "beacon.height_m", "m", 0.01, 1, "distance from the base to the apex LED",
      [](Config & c) -> auto& { return c.beacon.height_m; });
  b.add(
      "beacon.threshold", "", 1, 255, "pixel value above which a pixel is an LED",
      [](Config & c) -> auto& { return c.beacon.threshold; });
  b.add(
      "beacon.max_side_difference_px", "px", 0, 1000, "apex-to-base sides may differ by at most this",
      [](Config & c) -> auto& { return c.beacon.max_side_difference_px; });
  b.add(
      "beacon.max_blob_radius_px", "px", 0.5, 200, "largest enclosing-circle radius of an LED blob",
      [](Config & c) -> auto& { return c.beacon.max_blob_radius_px; });
  b.add(
      "beacon.max_side_px", "px", 1, 2000, "longest triangle side",
      [](Config & c) -> auto& { return c.beacon.max_side_px; });
  b.add(
      "beacon.min_side_px", "px", 0, 100, "shortest triangle side",
      [](Config & c) -> auto& { return c.beacon.min_side_px; });
  b.choice_enum(
      "beacon.pixel_test", pixel_test_names(),
      "the paper's two pixel tests: the puck between the LEDs is dark (below) or, literally, above the "
      "thresholds",
      [](Config & c) -> auto& { return c.beacon.pixel_test; });
  b.add(
      "beacon.side_midpoint_threshold", "", 0, 255, "threshold of the pixel midway along each side",
      [](Config & c) -> auto& { return c.beacon.side_midpoint_threshold; });
  b.add(
      "beacon.centre_threshold", "", 0, 255, "threshold of the pixel at the triangle's centre",
      [](Config & c) -> auto& { return c.beacon.centre_threshold; });
  b.add(
      "beacon.max_reprojection_px", "px", 0.1, 50,
      "a pose whose LEDs reproject farther than this is rejected",
      [](Config & c) -> auto& { return c.beacon.max_reprojection_px; });
  b.add(
      "beacon.upright_only", "", 0, 0,
      "reject poses with the puck over 53 degrees off upright (reflections, ghosts)",
      [](Config & c) -> auto& { return c.beacon.upright_only; });
  b.add(
      "beacon.min_height_m", "m", -1, 5,
      "the puck is worn at least this high above the floor: a lower pose is a triangle made of a beacon's "
      "LEDs and another light (nearer than the beacon, so lower), or the LEDs' reflection in the floor; a "
      "whole-frame search looks only at the rows where a puck worn at these heights can be seen",
      [](Config & c) -> auto& { return c.beacon.min_height_m; });
  b.add(
      "beacon.max_height_m", "m", 0, 10, "...and at most this high",
      [](Config & c) -> auto& { return c.beacon.max_height_m; });
  b.add(
      "beacon.newton_tolerance", "", 1e-16, 1e-2, "Newton stops when the step norm is below this",
      [](Config & c) -> auto& { return c.beacon.newton_tolerance; });
  b.add(
      "beacon.newton_max_iterations", "", 1, 200, "Newton iteration cap",
      [](Config & c) -> auto& { return c.beacon.newton_max_iterations; });
  b.add(
      "beacon.roi_margin_px", "px", 0, 1000, "margin of the tracking window around the predicted beacon",
      [](Config & c) -> auto& { return c.beacon.roi_margin_px; });
  b.add(
      "beacon.search_every", "", 1, 1000,
      "while tracking, one frame in this many is searched whole instead of the tracking window, so that "
      "wearers of a beacon who come into view are seen (and tracked) before they come near the person (each "
      "one seen keeps a window of their own, searched in turn on the other frames); 1 = every frame",
      [](Config & c) -> auto& { return c.beacon.search_every; });
  b.add(
      "beacon.others_search_every", "", 1, 1000, "...and one in this many while someone else is tracked",
      [](Config & c) -> auto& { return c.beacon.others_search_every; });
  b.add(
      "beacon.blink_period_s", "s", 0, 10,
      "the person's beacon code: its apex LED goes dark for blink_dark_s once every this long, and a beacon "
      "that blinks otherwise, or not at all, is someone else's; 0 = a steady beacon (no code: wearers are "
      "told apart by their motion alone)",
      [](Config & c) -> auto& { return c.beacon.blink_period_s; });
  b.add(
      "beacon.blink_dark_s", "s", 0.02, 1,
      "how long the coded beacon's apex LED stays dark each period (at least three frame times)",
      [](Config & c) -> auto& { return c.beacon.blink_dark_s; });

  b.choice_enum(
      "aruco.dictionary", aruco_dictionary_names(), "ArUco dictionary of the person's marker",
      [](Config & c) -> auto& { return c.aruco.dictionary; });
  b.add(
      "aruco.marker_id", "", 0, 1023, "id of the person's marker; other markers are ignored",
      [](Config & c) -> auto& { return c.aruco.marker_id; });
  b.add(
      "aruco.marker_length_m", "m", 0.01, 2, "side of the marker's black square",
      [](Config & c) -> auto& { return c.aruco.marker_length_m; });
  b.add(
      "aruco.aruco3", "", 0, 0, "ArUco3 detection (faster, loses small markers)",
      [](Config & c) -> auto& { return c.aruco.aruco3; });
  b.add(
      "aruco.roi_margin_px", "px", 0, 1000, "margin of the tracking window around the predicted marker",
      [](Config & c) -> auto& { return c.aruco.roi_margin_px; });
  b.add(
      "aruco.min_height_m", "m", -1, 5,
      "the marker is worn at least this high above the floor (its centre): a lower one is no wearer's; a "
      "search looks only at the rows where a marker worn at these heights can be seen",
      [](Config & c) -> auto& { return c.aruco.min_height_m; });
  b.add(
      "aruco.max_height_m", "m", 0, 10, "...and at most this high",
      [](Config & c) -> auto& { return c.aruco.max_height_m; });
  b.add(
      "aruco.search_every", "", 1, 1000,
      "while tracking, one frame in this many also searches one part of the frame for wearers of a marker "
      "who come into view, so that they are seen (and tracked) before they come near the person: OpenCV's "
      "adaptive thresholds one at a time, on the left and the right half in turn, so that six such frames "
      "make a whole search and no frame carries one (each wearer seen keeps a window of their own, searched "
      "in turn on every frame); 1 = every frame",
      [](Config & c) -> auto& { return c.aruco.search_every; });
  b.add(
      "aruco.others_search_every", "", 1, 1000, "...and one in this many while someone else is tracked",
      [](Config & c) -> auto& { return c.aruco.others_search_every; });
  b.add(
      "aruco.coarse_search", "", 0, 0,
      "instead of a part, a tracked frame's search for others (search_every) is a whole search, looked at at "
      "half resolution first and read at full resolution only in the windows of the squares that look finds",
      [](Config & c) -> auto& { return c.aruco.coarse_search; });

  b.tunable = false;
  b.add(
      "tracker.particles", "", 16, 100000, "particle count",
      [](Config & c) -> auto& { return c.tracker.particles; });
  b.add(
      "tracker.seed", "", 0, 4294967295.0, "random seed; 0 = from the clock",
      [](Config & c) -> auto& { return c.tracker.seed; });
  b.tunable = true;
  b.add(
      "tracker.position_noise_mps", "m/s", 0, 10, "process noise of the target position per sqrt(s)",
      [](Config & c) -> auto& { return c.tracker.position_noise_mps; });
  b.add(
      "tracker.velocity_noise_mps2", "m/s^2", 0, 20, "process noise of the target velocity per sqrt(s)",
      [](Config & c) -> auto& { return c.tracker.velocity_noise_mps2; });
  b.add(
      "tracker.range_sigma_m", "m", 0.001, 5, "range measurement noise at 1 m (grows with range)",
      [](Config & c) -> auto& { return c.tracker.range_sigma_m; });
  b.add(
      "tracker.bearing_sigma_rad", "rad", 0.001, 1, "bearing measurement noise",
      [](Config & c) -> auto& { return c.tracker.bearing_sigma_rad; });
  b.add(
      "tracker.lidar_sigma_m", "m", 0.001, 1, "lidar range noise",
      [](Config & c) -> auto& { return c.tracker.lidar_sigma_m; });
  b.add(
      "tracker.lost_after_s", "s", 0.05, 30, "no observation for this long: the track is lost",
      [](Config & c) -> auto& { return c.tracker.lost_after_s; });
  b.add(
      "tracker.max_position_sigma_m", "m", 0.05, 10, "position uncertainty above which the track is lost",
      [](Config & c) -> auto& { return c.tracker.max_position_sigma_m; });
  b.add(
      "tracker.lidar_hold_s", "s", 0, 10,
      "while the forward lidar sees the person at the predicted range, the track holds this long without a "
      "camera observation (an occluded beacon); 0 = cameras only",
      [](Config & c) -> auto& { return c.tracker.lidar_hold_s; });
  b.add(
      "tracker.lidar_refute_s", "s", 0, 1,
      "when the forward lidar sees past the track, squarely in its beam, this long and no camera sees the "
      "person either, the track is lost at once (the person has gone); 0 = wait for tracker.lost_after_s "
      "(a lidar that may miss a person who is there)",
      [](Config & c) -> auto& { return c.tracker.lidar_refute_s; });
  b.add(
      "tracker.gate_m", "m", 0.05, 10, "observations farther than this from the track are candidates",
      [](Config & c) -> auto& { return c.tracker.gate_m; });
  b.add(
      "tracker.confirm_observations", "", 1, 100, "consistent observations needed to start or move a track",
      [](Config & c) -> auto& { return c.tracker.confirm_observations; });
  b.add(
      "tracker.resample_threshold", "", 0.01, 1, "resample when effective sample size / N drops below",
      [](Config & c) -> auto& { return c.tracker.resample_threshold; });
  b.add(
      "tracker.hidden_hold_s", "s", 0.1, 30,
      "the followed person's track is kept this long unseen (its prediction coasting, the velocity "
      "decaying); "
      "it is never handed to another person's track for going unseen",
      [](Config & c) -> auto& { return c.tracker.hidden_hold_s; });
  b.add(
      "tracker.forget_after_s", "s", 1, 3600,
      "once the followed person's track has ended, only evidence makes a track the person (where they were "
      "predicted to reappear, their marker id); after this long the nearest person is followed again",
      [](Config & c) -> auto& { return c.tracker.forget_after_s; });
  b.add(
      "tracker.blink_tolerance_s", "s", 0.005, 0.5,
      "a coded beacon's dark pulses fit the person's code when they fall within this of its period's "
      "multiples (frame quantisation: about two frame times)",
      [](Config & c) -> auto& { return c.tracker.blink_tolerance_s; });

  b.add(
      "follower.standoff_m", "m", 0.3, 5, "distance d held from the person",
      [](Config & c) -> auto& { return c.follower.standoff_m; });
  b.add(
      "follower.deadband_m", "m", 0, 1, "range part of the deadband epsilon",
      [](Config & c) -> auto& { return c.follower.deadband_m; });
  b.add(
      "follower.deadband_bearing_rad", "rad", 0, 1, "bearing part of the deadband epsilon",
      [](Config & c) -> auto& { return c.follower.deadband_bearing_rad; });
  b.add(
      "follower.kp_range", "1/s", 0, 20, "P gain on range error",
      [](Config & c) -> auto& { return c.follower.kp_range; });
  b.add(
      "follower.ki_range", "1/s^2", 0, 20, "I gain on range error",
      [](Config & c) -> auto& { return c.follower.ki_range; });
  b.add(
      "follower.kd_range", "", 0, 20, "D gain on range (on measurement)",
      [](Config & c) -> auto& { return c.follower.kd_range; });
  b.add(
      "follower.kp_bearing", "1/s", 0, 20, "P gain on bearing",
      [](Config & c) -> auto& { return c.follower.kp_bearing; });
  b.add(
      "follower.ki_bearing", "1/s^2", 0, 20, "I gain on bearing",
      [](Config & c) -> auto& { return c.follower.ki_bearing; });
  b.add(
      "follower.kd_bearing", "", 0, 20, "D gain on bearing (on measurement)",
      [](Config & c) -> auto& { return c.follower.kd_bearing; });
  b.add(
      "follower.integral_limit", "", 0, 10, "bound of each integral term's contribution (windup)",
      [](Config & c) -> auto& { return c.follower.integral_limit; });
  b.add(
      "follower.max_speed_mps", "m/s", 0, 0.7, "forward speed limit (Kobuki: 0.7)",
      [](Config & c) -> auto& { return c.follower.max_speed_mps; });
  b.add(
      "follower.max_accel_mps2", "m/s^2", 0.05, 5, "acceleration limit",
      [](Config & c) -> auto& { return c.follower.max_accel_mps2; });
  b.add(
      "follower.max_decel_mps2", "m/s^2", 0.05, 5, "deceleration limit",
      [](Config & c) -> auto& { return c.follower.max_decel_mps2; });
  b.add(
      "follower.max_jerk_mps3", "m/s^3", 0.1, 100, "jerk limit",
      [](Config & c) -> auto& { return c.follower.max_jerk_mps3; });
  b.add(
      "follower.max_yaw_rate_radps", "rad/s", 0, std::numbers::pi, "turn rate limit (Kobuki: pi)",
      [](Config & c) -> auto& { return c.follower.max_yaw_rate_radps; });
  b.add(
      "follower.max_yaw_accel_radps2", "rad/s^2", 0.1, 20, "turn acceleration limit",
      [](Config & c) -> auto& { return c.follower.max_yaw_accel_radps2; });
  b.add(
      "follower.allow_reverse", "", 0, 0, "back away when closer than the standoff",
      [](Config & c) -> auto& { return c.follower.allow_reverse; });
  b.add(
      "follower.rotate_in_place_rad", "rad", 0.1, std::numbers::pi,
      "|bearing| above this: turn in place first",
      [](Config & c) -> auto& { return c.follower.rotate_in_place_rad; });
  b.add(
      "follower.search_delay_s", "s", 0, 10, "lost this long: start searching",
      [](Config & c) -> auto& { return c.follower.search_delay_s; });
  b.add(
      "follower.search_max_s", "s", 0, 120, "give up searching after this long",
      [](Config & c) -> auto& { return c.follower.search_max_s; });
  b.add(
      "follower.search_max_angle_rad", "rad", 0, 20, "give up after turning this far",
      [](Config & c) -> auto& { return c.follower.search_max_angle_rad; });
  b.add(
      "follower.search_yaw_rate_radps", "rad/s", 0.05, 3, "turn rate while searching",
      [](Config & c) -> auto& { return c.follower.search_yaw_rate_radps; });
  b.add(
      "follower.trail_enabled", "", 0, 0,
      "where the line to the person is blocked or they went out of sight, drive along their path",
      [](Config & c) -> auto& { return c.follower.trail_enabled; });
  b.add(
      "follower.trail_blocked_margin_m", "m", 0.05, 5,
      "the line is blocked when the lidar sees something ahead nearer than the person by this much",
      [](Config & c) -> auto& { return c.follower.trail_blocked_margin_m; });
  b.add(
      "follower.trail_speed_mps", "m/s", 0.05, 2, "speed limit on the trail once the person is out of sight",
      [](Config & c) -> auto& { return c.follower.trail_speed_mps; });
  b.add(
      "follower.trail_max_s", "s", 0, 60, "follow the trail at most this long after the person was last seen",
      [](Config & c) -> auto& { return c.follower.trail_max_s; });
  b.add(
      "follower.velocity_feedforward", "", 0, 1.5, "share of the person's own speed added to the range PID",
      [](Config & c) -> auto& { return c.follower.velocity_feedforward; });
  b.add(
      "follower.target_timeout_s", "s", 0.02, 5,
      "no observation for this long: coast on the prediction, no speeding up",
      [](Config & c) -> auto& { return c.follower.target_timeout_s; });
  b.add(
      "follower.coast_s", "s", 0.02, 5,
      "no observation for this long: the person is lost, slow to a stop and search",
      [](Config & c) -> auto& { return c.follower.coast_s; });
  b.add(
      "follower.walking_mps", "m/s", 0.01, 2, "the person walks when faster than this for walking_dwell_s",
      [](Config & c) -> auto& { return c.follower.walking_mps; });
  b.add(
      "follower.walking_dwell_s", "s", 0, 5, "how long the person must be faster than walking_mps",
      [](Config & c) -> auto& { return c.follower.walking_dwell_s; });
  b.add(
      "follower.standing_mps", "m/s", 0, 2,
      "a walker stands again when slower than this for standing_dwell_s (below walking_mps: hysteresis)",
      [](Config & c) -> auto& { return c.follower.standing_mps; });
  b.add(
      "follower.standing_dwell_s", "s", 0, 5, "how long a walker must be slower than standing_mps",
      [](Config & c) -> auto& { return c.follower.standing_dwell_s; });
  b.add(
      "follower.state_dwell_s", "s", 0, 5,
      "least time between two switches of follow and hold (a person coming too close is held at once)",
      [](Config & c) -> auto& { return c.follower.state_dwell_s; });
  b.add(
      "follower.noise_margin_sigmas", "", 0, 10,
      "the deadband's exit margins widen by this many of the tracker's position sigma",
      [](Config & c) -> auto& { return c.follower.noise_margin_sigmas; });
  b.add(
      "follower.rotate_exit_margin_rad", "rad", 0, 1,
      "turning in place toward the person ends this far inside rotate_in_place_rad",
      [](Config & c) -> auto& { return c.follower.rotate_exit_margin_rad; });
  b.add(
      "follower.speed_aware_standoff", "", 0, 0,
      "keep d + v t + v^2 / (2 a) from a walker (v: their speed away), so the robot stops at d when they "
      "stop",
      [](Config & c) -> auto& { return c.follower.speed_aware_standoff; });
  b.add(
      "follower.stop_reaction_s", "s", 0, 2,
      "added to the measured detection latency: how long the tracker takes to see that the person stopped",
      [](Config & c) -> auto& { return c.follower.stop_reaction_s; });
  b.add(
      "follower.stop_decel_mps2", "m/s^2", 0.1, 5,
      "the deceleration the speed-aware standoff plans with: the base's own braking (the simulated base's "
      "1.5)",
      [](Config & c) -> auto& { return c.follower.stop_decel_mps2; });

  b.add(
      "safety.min_clearance_m", "m", 0.05, 5, "lidar obstacle closer than this: no forward motion",
      [](Config & c) -> auto& { return c.safety.min_clearance_m; });
  b.add(
      "safety.detection_timeout_s", "s", 0.05, 10, "target observation older than this: decelerate to a stop",
      [](Config & c) -> auto& { return c.safety.detection_timeout_s; });
  b.add(
      "safety.contact_hold_s", "s", 0, 30, "bumper/cliff/wheel drop must be clear this long to release",
      [](Config & c) -> auto& { return c.safety.contact_hold_s; });
  b.add(
      "safety.contact_memory_s", "s", 0, 60,
      "after a contact, no driving toward the side that was hit for this long",
      [](Config & c) -> auto& { return c.safety.contact_memory_s; });
  b.add(
      "safety.require_imu", "", 0, 0, "stop when the BNO055 is lost (the heading comes from the base's gyro)",
      [](Config & c) -> auto& { return c.safety.require_imu; });
  b.add(
      "safety.max_overrun_ticks", "", 1, 1000, "missed control periods in a row before stopping",
      [](Config & c) -> auto& { return c.safety.max_overrun_ticks; });
  b.add(
      "safety.imu_timeout_s", "s", 0.01, 10, "IMU snapshot older than this: IMU health lost",
      [](Config & c) -> auto& { return c.safety.imu_timeout_s; });
  b.add(
      "safety.camera_timeout_s", "s", 0.05, 10, "no frame from any camera for this long: stop",
      [](Config & c) -> auto& { return c.safety.camera_timeout_s; });
  return std::move(b.keys);
}

}  // namespace

const std::vector<std::string>& detector_names() {
  static const std::vector<std::string> names = {"ir", "aruco"};
  return names;
}
const std::vector<std::string>& sim_cameras_names() {
  static const std::vector<std::string> names = {"synthetic", "rendered"};
  return names;
}
const std::vector<std::string>& recorder_mode_names() {
  static const std::vector<std::string> names = {"off", "events", "continuous"};
  return names;
}
const std::vector<std::string>& pixel_test_names() {
  static const std::vector<std::string> names = {"below", "above"};
  return names;
}
const std::vector<std::string>& aruco_dictionary_names() {
  static const std::vector<std::string> names = {
      "DICT_4X4_50",  "DICT_4X4_100",  "DICT_4X4_250", "DICT_4X4_1000", "DICT_5X5_50",        "DICT_5X5_100",
      "DICT_5X5_250", "DICT_5X5_1000", "DICT_6X6_50",  "DICT_6X6_100",  "DICT_6X6_250",       "DICT_6X6_1000",
      "DICT_7X7_50",  "DICT_7X7_100",  "DICT_7X7_250", "DICT_7X7_1000", "DICT_ARUCO_ORIGINAL"};
  return names;
}
const char* detector_name(Detector d) {
  return detector_names()[static_cast<std::size_t>(d)].c_str();
}
const char* sim_cameras_name(SimCameras c) {
  return sim_cameras_names()[static_cast<std::size_t>(c)].c_str();
}
const char* aruco_dictionary_name(ArucoDictionary d) {
  return aruco_dictionary_names()[static_cast<std::size_t>(d)].c_str();
}
const char* camera_key_name(CameraId id) {
  return id == CameraId::kFront ? "front" : "rear";
}

Config::Config() {
  kobuki.device.value = "sim";
  imu.device.value = "sim";
  lidar.device.value = "sim";
  CameraConfig& front = camera(CameraId::kFront);
  CameraConfig& rear = camera(CameraId::kRear);
  front.device.value = "sim";
  rear.device.value = "sim";
  front.x_m = 0.10;
  front.z_m = 0.45;
  rear.x_m = 0.06;
  rear.z_m = 0.45;
  rear.yaw_rad = std::numbers::pi;
}

const std::vector<KeySpec>& config_schema() {
  static const std::vector<KeySpec> schema = build_schema();
  return schema;
}

const KeySpec* find_key(const std::string& path) {
  for (const KeySpec& k : config_schema()) {
    if (k.path == path) return &k;
  }
  return nullptr;
}

void apply_tunables(const Config& from, Config& to) {
  for (const KeySpec& k : config_schema()) {
    if (k.tunable) k.set(to, k.get(from));
  }
}

Tunables tunables_of(const Config& config, std::uint64_t revision) {
  static_assert(std::is_trivially_copyable_v<Tunables>, "tunables go through a mailbox");
  return {revision, config.tracker, config.follower, config.safety, config.beacon, config.aruco};
}

std::vector<std::string> restart_keys_changed(const Config& running, const Config& fresh) {
  std::vector<std::string> changed;
  for (const KeySpec& k : config_schema()) {
    if (!k.tunable && k.get(running) != k.get(fresh)) changed.push_back(k.path);
  }
  return changed;
}

}  // namespace followd
