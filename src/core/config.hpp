// SPDX-License-Identifier: Apache-2.0
// The daemon's configuration: typed values, the one schema that defines every key, and layered loading.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "core/observation.hpp"

namespace followd {

/// Which implementation stands behind a device seam: a Linux device path, the simulated device, or none.
struct DeviceChoice {
  std::string value;  // "/dev/...", "sim" or "disabled"
  bool is_sim() const { return value == "sim"; }
  bool is_disabled() const { return value == "disabled"; }
  bool is_path() const { return !value.empty() && value.front() == '/'; }
};

/// What the person wears, and so which detector the cameras run.
enum class Detector : std::uint8_t { kIr, kAruco };
/// How simulated cameras see the world: detections from ground truth, or rendered frames.
enum class SimCameras : std::uint8_t { kSynthetic, kRendered };
/// The paper's two pixel tests on the puck between the LEDs.
enum class PixelTest : std::uint8_t { kBelow, kAbove };
/// ArUco dictionaries, in the order (and with the values) of OpenCV's PREDEFINED_DICTIONARY_NAME.
enum class ArucoDictionary : std::uint8_t {
  k4x4_50,
  k4x4_100,
  k4x4_250,
  k4x4_1000,
  k5x5_50,
  k5x5_100,
  k5x5_250,
  k5x5_1000,
  k6x6_50,
  k6x6_100,
  k6x6_250,
  k6x6_1000,
  k7x7_50,
  k7x7_100,
  k7x7_250,
  k7x7_1000,
  kOriginal
};

/// The names a config file uses for each choice, indexed by the enum's value.
const std::vector<std::string>& detector_names();
const std::vector<std::string>& sim_cameras_names();
const std::vector<std::string>& pixel_test_names();
const std::vector<std::string>& aruco_dictionary_names();
const std::vector<std::string>& recorder_mode_names();
const char* detector_name(Detector d);
const char* sim_cameras_name(SimCameras c);
const char* aruco_dictionary_name(ArucoDictionary d);
/// Both cameras, front first.
inline constexpr std::array<CameraId, 2> kCameraIds = {CameraId::kFront, CameraId::kRear};
/// "front" or "rear", as the config's keys name them.
const char* camera_key_name(CameraId id);

struct CameraConfig {
  DeviceChoice device;
  std::int64_t width_px = 640;
  std::int64_t height_px = 480;
  double fps_hz = 30.0;
  std::string pixel_format = "mjpeg";
  std::int64_t buffers = 2;
  std::int64_t sim_restart_mcus = 0;  // the emulated device's MJPEG restart interval; 0 = none
  std::int64_t exposure = -1;  // V4L2 exposure_time_absolute (100 µs units); -1 leaves the driver's value
  std::int64_t gain = -1;
  double stall_timeout_s = 1.0;
  std::int64_t idle_detect_every = 3;  // frames per detection while the other camera has the person
  std::string camera_info;  // path of a ROS camera_info YAML; empty = built-in model of the simulated lens
  double x_m = 0, y_m = 0, z_m = 0, roll_rad = 0, pitch_rad = 0, yaw_rad = 0;  // camera body in base frame
  bool mapping_enabled = false;
  std::vector<double> mapping_bearing;  // Euclidean bearing = c0 + c1·b + c2·b², b = fisheye bearing [rad]
  std::vector<double> mapping_range;    // Euclidean range = c0 + c1·r + c2·r², r = fisheye range [m]
};

struct KobukiConfig {
  DeviceChoice device;
  double command_timeout_s = 0.2;
  double link_timeout_s = 0.1;
  double reconnect_backoff_max_s = 2.0;
  std::int64_t firmware_major = 1;
  bool use_gyro_heading = true;
  double battery_capacity_v = 16.5;
  double battery_low_v = 14.0;
  double battery_dangerous_v = 13.2;
};

struct ImuConfig {
  DeviceChoice device;
  std::int64_t address = 0x28;
  std::string mode = "imu";
  std::string placement = "P1";
  std::int64_t axis_map_config = -1;  // raw AXIS_MAP_CONFIG / AXIS_MAP_SIGN; -1 = from the placement
  std::int64_t axis_map_sign = -1;
  double rate_hz = 100.0;
  std::int64_t max_failures = 5;
};

struct LidarConfig {
  DeviceChoice device;
  std::int64_t address = 0x62;
  std::int64_t preset = 0;
  std::int64_t bias_correction_interval = 0;
  double rate_hz = 100.0;
  double timeout_s = 0.02;
  std::int64_t max_failures = 5;
};

struct BeaconConfig {
  double width_m = 0.20;
  double height_m = 0.14;
  std::int64_t threshold = 200;
  double max_side_difference_px = 8.0;
  double max_blob_radius_px = 12.0;
  double max_side_px = 200.0;
  double min_side_px = 3.0;
  PixelTest pixel_test = PixelTest::kBelow;
  std::int64_t side_midpoint_threshold = 120;
  std::int64_t centre_threshold = 120;
  double max_reprojection_px = 2.0;
  bool upright_only = true;
  // The puck is worn on the chest: a pose whose centre is outside these heights above the floor is not a
  // beacon (a triangle of a beacon's LEDs and another light, or LEDs mirrored in the floor).
  double min_height_m = 0.7;
  double max_height_m = 2.0;
  double newton_tolerance = 1e-10;
  std::int64_t newton_max_iterations = 30;
  double roi_margin_px = 40.0;
  std::int64_t search_every = 10;
  std::int64_t others_search_every = 10;
  // The person's beacon code: the apex LED dark for blink_dark_s once every blink_period_s (0: a steady
  // beacon, no code).
  double blink_period_s = 0.0;
  double blink_dark_s = 0.1;
};

struct ArucoConfig {
  ArucoDictionary dictionary = ArucoDictionary::k4x4_50;
  std::int64_t marker_id = 7;
  double marker_length_m = 0.20;
  bool aruco3 = false;
  double roi_margin_px = 60.0;
  // The marker is worn on the body: one whose centre is outside these heights above the floor is no
  // wearer's (a marker on a wall or the floor), and a search looks only where a worn one can be seen.
  double min_height_m = 0.5;
  double max_height_m = 2.0;
  // While tracking, one frame in search_every searches one part of the whole frame for others, in turn.
  std::int64_t search_every = 3;
  std::int64_t others_search_every = 3;
  // A tracked frame's search for others is a whole search, coarse (ArucoDetector::search_coarse).
  bool coarse_search = false;
};

struct TrackerConfig {
  std::int64_t particles = 400;
  std::int64_t seed = 0;
  double position_noise_mps = 0.3;
  double velocity_noise_mps2 = 2.0;
  double range_sigma_m = 0.10;
  double bearing_sigma_rad = 0.05;
  double lidar_sigma_m = 0.05;
  double lost_after_s = 1.0;
  double lidar_hold_s = 2.0;
  double lidar_refute_s = 0.04;
  double max_position_sigma_m = 1.0;
  double gate_m = 1.0;
  std::int64_t confirm_observations = 3;
  double resample_threshold = 0.5;
  double hidden_hold_s = 3.0;
  double forget_after_s = 10.0;
  double blink_tolerance_s = 0.07;
};

struct FollowerConfig {
  double standoff_m = 1.0;
  double deadband_m = 0.10;
  double deadband_bearing_rad = 0.10;
  double kp_range = 2.0, ki_range = 0.05, kd_range = 0.1;
  double kp_bearing = 2.0, ki_bearing = 0.0, kd_bearing = 0.1;
  double integral_limit = 0.5;
  double max_speed_mps = 0.7;
  double max_accel_mps2 = 1.0;
  double max_decel_mps2 = 3.0;
  double max_jerk_mps3 = 5.0;
  double max_yaw_rate_radps = 2.0;
  double max_yaw_accel_radps2 = 3.5;
  bool allow_reverse = false;
  double rotate_in_place_rad = 1.2;
  double search_delay_s = 1.0;
  double search_max_s = 6.0;
  double search_max_angle_rad = 3.5;
  double search_yaw_rate_radps = 0.8;
  double velocity_feedforward = 1.0;
  double target_timeout_s = 0.12;
  double coast_s = 0.12;
  // Calm decisions: hysteresis and dwell against the noise of the tracker's estimate.
  double walking_mps = 0.15;  // a person faster than this for walking_dwell_s walks...
  double walking_dwell_s = 0.25;
  double standing_mps = 0.08;  // ...until slower than this for standing_dwell_s
  double standing_dwell_s = 0.3;
  double state_dwell_s = 0.5;           // least time between two switches of follow and hold
  double noise_margin_sigmas = 2.0;     // hysteresis margins widen by this many of the tracker's sigmas
  double rotate_exit_margin_rad = 0.2;  // turning in place ends this far inside rotate_in_place_rad
  // The speed-aware standoff: while the person walks away at v, keep d + v·t + v²/(2·a) so that the robot can
  // stop at d if they stop now (t: the measured detection latency plus stop_reaction_s; a: stop_decel_mps2).
  bool speed_aware_standoff = true;
  double stop_reaction_s = 0.12;
  double stop_decel_mps2 = 1.5;
  // The trail: where the straight line to the person is blocked (the lidar sees something nearer than them
  // by trail_blocked_margin_m, ahead) or they went out of sight, the robot drives along the path it saw them
  // walk, at most trail_speed_mps on an old sighting and for trail_max_s after it.
  // Off: the paper's go-to-human rule alone, which cuts inside the person's path round a pillar or a corner.
  bool trail_enabled = true;
  double trail_blocked_margin_m = 0.4;
  double trail_speed_mps = 0.45;
  double trail_max_s = 8.0;
};

struct SafetyConfig {
  double min_clearance_m = 0.35;
  double detection_timeout_s = 0.5;
  double contact_hold_s = 1.0;
  double contact_memory_s = 3.0;
  std::int64_t max_overrun_ticks = 5;
  double imu_timeout_s = 0.5;
  bool require_imu = false;
  double camera_timeout_s = 1.0;
};

struct ControlConfig {
  double rate_hz = 50.0;
  std::int64_t realtime_priority = 0;
  std::int64_t cpu = -1;
  bool mlockall = false;
};

enum class RecorderMode : std::uint8_t { kOff, kEvents, kContinuous };

/// The flight recorder (MCAP files in recorder.dir, default STATE_DIR/recordings).
struct RecorderConfig {
  RecorderMode mode = RecorderMode::kOff;
  std::string dir;
  double pre_s = 20.0;
  double post_s = 10.0;
  double frame_rate_hz = 5.0;   // camera frames recorded per camera and second (at most the camera's rate)
  double ring_mb = 96.0;        // events: the memory the last pre_s seconds may take
  double max_file_mb = 256.0;   // continuous: a file is closed and the next begun at this size
  double max_disk_mb = 2048.0;  // continuous: the oldest files are deleted to stay under this
};

struct TelemetryConfig {
  bool enabled = true;
  double max_file_mb = 8.0;
  std::int64_t files = 4;
  std::int64_t every_ticks = 1;
};

struct Config {
  Config();
  std::int64_t version = 1;
  std::string log_level = "*=info";
  std::string state_dir = "/var/lib/followd";
  std::string status_file;
  // node_exporter's textfile collector: the status as Prometheus series, written atomically (empty: none).
  std::string metrics_textfile;
  double metrics_every_s = 5.0;
  Detector detector = Detector::kIr;
  SimCameras sim_cameras = SimCameras::kSynthetic;
  ControlConfig control;
  KobukiConfig kobuki;
  ImuConfig imu;
  LidarConfig lidar;
  std::array<CameraConfig, 2> cameras;  // indexed by CameraId
  CameraConfig& camera(CameraId id) { return cameras[static_cast<std::size_t>(id)]; }
  const CameraConfig& camera(CameraId id) const { return cameras[static_cast<std::size_t>(id)]; }
  BeaconConfig beacon;
  ArucoConfig aruco;
  TrackerConfig tracker;
  FollowerConfig follower;
  SafetyConfig safety;
  TelemetryConfig telemetry;
  RecorderConfig recorder;
};

using ConfigValue = std::variant<bool, std::int64_t, double, std::string, std::vector<double>>;

enum class ValueKind { kBool, kInt, kDouble, kString, kDoubleList };

/// One key of the schema: its path, type, unit, range, default and doc, and where it lives in Config.
struct KeySpec {
  std::string path;
  ValueKind kind = ValueKind::kDouble;
  std::string unit;
  double min = 0, max = 0;           // inclusive range for numbers; list length for lists
  std::vector<std::string> choices;  // allowed strings (empty = any, subject to `check`)
  std::string doc;
  ConfigValue default_value;
  bool tunable = false;                                  // applied by SIGHUP while running
  std::function<std::string(const std::string&)> check;  // extra string check; returns an error or ""
  std::function<void(Config&, const ConfigValue&)> set;
  std::function<ConfigValue(const Config&)> get;
};

const std::vector<KeySpec>& config_schema();
const KeySpec* find_key(const std::string& path);

/// An error that names FILE:LINE:COLUMN, the key path and what is wrong.
struct ConfigError {
  std::string file;
  int line = 0;    // 1-based; 0 = unknown
  int column = 0;  // 1-based
  std::string key;
  std::string message;
  std::string to_string() const;
};

/// Loads the layers: built-in defaults < FILE < FILE.d/*.yaml (name order) < --set key=value.
class ConfigLoader {
 public:
  ConfigLoader();
  /// Applies one YAML file. A missing file is an error unless `optional`.
  void apply_file(const std::string& path, bool optional = false);
  /// Applies FILE.d/*.yaml in name order, if that directory exists.
  void apply_dropins(const std::string& path);
  /// Applies "key.path=value"; the value is read as YAML. Errors name "--set:N:COLUMN" for the N-th override.
  void apply_override(const std::string& assignment);
  void apply_yaml_text(const std::string& text, const std::string& name);
  /// Checks relations between keys; call after the last layer.
  void finish();

  const Config& config() const { return config_; }
  const std::vector<ConfigError>& errors() const { return errors_; }
  bool ok() const { return errors_.empty(); }
  std::vector<std::string> files() const { return files_; }

 private:
  struct Origin {
    std::string file;
    int line = 0, column = 0;
  };
  void error(const Origin& at, const std::string& key, const std::string& message);
  void error_at_key(const std::string& key, const std::string& message);
  Config config_;
  std::vector<ConfigError> errors_;
  std::map<std::string, Origin> origins_;
  std::vector<std::string> files_;
  int override_count_ = 0;
  friend struct ConfigWalker;
};

/// Builds the effective config: defaults, the file (and its drop-ins), then overrides.
ConfigLoader load_config(const std::string& file, const std::vector<std::string>& overrides,
                         bool file_optional);

/// The value of `spec`'s key in `config` as the YAML dump writes it.
std::string key_value_text(const KeySpec& spec, const Config& config);

/// The effective config as YAML; `annotated` adds each key's doc, unit, range and default as comments.
std::string config_to_yaml(const Config& config, bool annotated);

/// Copies the keys marked tunable from `from` into `to` (SIGHUP reload).
void apply_tunables(const Config& from, Config& to);

/// The sections a reload changes while the robot runs, as one trivially copyable snapshot: published whole
/// on each accepted reload, taken by the control loop every tick and by each camera before each frame.
struct Tunables {
  std::uint64_t revision = 0;  // 0: the config the robot started with; one more per accepted reload
  TrackerConfig tracker;
  FollowerConfig follower;
  SafetyConfig safety;
  BeaconConfig beacon;
  ArucoConfig aruco;
};
Tunables tunables_of(const Config& config, std::uint64_t revision = 0);

/// The keys that differ between the running config and a reloaded one and take effect only at a restart.
std::vector<std::string> restart_keys_changed(const Config& running, const Config& fresh);

}  // namespace followd
