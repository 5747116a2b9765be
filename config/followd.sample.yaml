# SPDX-License-Identifier: Apache-2.0
# followd configuration: every key with its doc, unit, range and default.
# Layering: built-in defaults < this file < FILE.d/*.yaml (name order) < --set key.path=value.
# Device keys take a device path, 'sim' (the simulated device) or 'disabled' (optional sensors).
# Keys marked 'reloaded by SIGHUP' take effect on systemctl reload followd; the others at a restart.
# configuration format version [1, 1]
version: 1
# log levels per component, e.g. kobuki=debug,*=info; reloaded by SIGHUP
log_level: "*=info"
# calibration profiles and telemetry
state_dir: "/var/lib/followd"
# JSON status updated once a second; empty = none
status_file: ""

metrics:
  # the status as Prometheus series (followd_*) for node_exporter's textfile collector: a .prom file in its --collector.textfile.directory, rewritten atomically; empty = none
  textfile: ""
  # how often the metrics file is rewritten [1, 3600] s
  every_s: 5.0
# which target the person wears: IR beacon or ArUco marker (one of: ir aruco)
detector: "ir"
# simulated cameras: detections from ground truth, or rendered frames through emulated V4L2 devices, the real capture and the IR detector (one of: synthetic rendered)
sim_cameras: "synthetic"

telemetry:
  # write the rotating telemetry log STATE_DIR/telemetry.jsonl (true/false)
  enabled: true
  # size at which the telemetry log rotates [0.01, 1024] MiB
  max_file_mb: 8.0
  # telemetry files kept, the newest included [1, 100]
  files: 4
  # one tick record per N control ticks (events are always written) [1, 1000]
  every_ticks: 1

recorder:
  # the flight recorder (MCAP files that Foxglove, Lichtblick and PlotJuggler open): off; events (the last pre_s seconds kept in memory, written with post_s after each event: the person lost, a search given up, a safety stop of any kind, a mark from the operator: SIGUSR1 or `followd mark`); continuous (files rotated at max_file_mb, the oldest deleted to stay under max_disk_mb) (one of: off events continuous)
  mode: "off"
  # where the recordings go; empty = STATE_DIR/recordings
  dir: ""
  # events: seconds before each event that its file holds [0, 600] s
  pre_s: 20.0
  # events: seconds after the last event that its file holds [0, 600] s
  post_s: 10.0
  # camera frames recorded per camera and second (one in every fps / this; 0 = none) [0, 120] Hz
  frame_rate_hz: 5.0
  # events: the memory the pre-event seconds may take (the oldest go first beyond it) [1, 4096] MiB
  ring_mb: 96.0
  # continuous: size at which a recording file is closed [1, 65536] MiB
  max_file_mb: 256.0
  # continuous: the recordings are kept under this, the oldest deleted [1, 1048576] MiB
  max_disk_mb: 2048.0

control:
  # fixed control loop rate [5, 500] Hz
  rate_hz: 50.0
  # SCHED_FIFO priority of the control thread; 0 = normal [0, 99]
  realtime_priority: 0
  # CPU the control thread is pinned to; -1 = any [-1, 255]
  cpu: -1
  # lock the process memory (needs LimitMEMLOCK) (true/false)
  mlockall: false

kobuki:
  # Kobuki serial port or sim
  device: "sim"
  # no command from the loop for this long: the driver sends zero [0.02, 2] s
  command_timeout_s: 0.2
  # no valid packet for this long: link down [0.03, 2] s
  link_timeout_s: 0.1
  # longest wait between reconnection attempts [0.1, 60] s
  reconnect_backoff_max_s: 2.0
  # required firmware major version [0, 255]
  firmware_major: 1
  # heading from the base's gyro instead of the wheels (true/false)
  use_gyro_heading: true
  # voltage of a full battery [10, 20] V
  battery_capacity_v: 16.5
  # low battery warning [10, 20] V
  battery_low_v: 14.0
  # battery voltage at which the robot stops [10, 20] V
  battery_dangerous_v: 13.2

imu:
  # I2C bus of the BNO055 (/dev/i2c-N), sim or disabled
  device: "sim"
  # 7-bit I2C address (0x28 or 0x29) [8, 119]
  address: 0x28
  # fusion mode: imu (no magnetometer) or ndof (one of: imu ndof)
  mode: "imu"
  # axis remap placement preset (one of: P0 P1 P2 P3 P4 P5 P6 P7)
  placement: "P1"
  # raw AXIS_MAP_CONFIG for a mounting no preset covers; -1 = the placement's [-1, 63]
  axis_map_config: -1
  # raw AXIS_MAP_SIGN; -1 = the placement's [-1, 7]
  axis_map_sign: -1
  # read rate [1, 200] Hz
  rate_hz: 100.0
  # failed reads in a row before re-initialising [1, 1000]
  max_failures: 5

lidar:
  # I2C bus of the LIDAR-Lite v3HP, sim or disabled
  device: "sim"
  # 7-bit I2C address [8, 119]
  address: 0x62
  # Garmin configuration 0..6 (0 = balanced default) [0, 6]
  preset: 0
  # one bias-corrected reading every N; 0 = never [0, 10000]
  bias_correction_interval: 0
  # measurement rate [1, 500] Hz
  rate_hz: 100.0
  # longest wait for the busy flag to clear [0.001, 1] s
  timeout_s: 0.02
  # failed readings in a row before re-initialising [1, 1000]
  max_failures: 5

cameras:
  front:
    # V4L2 capture device (/dev/videoN or /dev/v4l/by-path/...), sim or disabled
    device: "sim"
    # requested frame width (the driver may adjust it) [64, 4096] px
    width_px: 640
    # requested frame height [48, 4096] px
    height_px: 480
    # requested frame rate [1, 240] Hz
    fps_hz: 30.0
    # pixel format to negotiate (one of: mjpeg yuyv grey)
    pixel_format: "mjpeg"
    # mmap buffers; few keep frames fresh [2, 8]
    buffers: 2
    # the simulated camera's MJPEG restart interval (0 = no restart markers); a tracked window of a frame with restart markers decodes only the intervals that cover it [0, 65535] MCUs
    sim_restart_mcus: 0
    # V4L2 absolute exposure; -1 keeps the driver's setting [-1, 1e+05] 100us
    exposure: -1
    # V4L2 gain; -1 keeps the driver's setting [-1, 1e+05]
    gain: -1
    # no frame for this long: the camera is reported stalled [0.05, 10] s
    stall_timeout_s: 1.0
    # while the other camera tracks the person and this one has not seen them for a while, detect on one frame in this many (an idle camera costs a third); 1 = every frame [1, 30] frames
    idle_detect_every: 3
    # ROS camera_info YAML with the intrinsics; empty = the simulated lens
    camera_info: ""
    # camera position in the base frame, x forward [-5, 5] m
    x_m: 0.1
    # camera position in the base frame, y left [-5, 5] m
    y_m: 0.0
    # camera position in the base frame, z up [-5, 5] m
    z_m: 0.45
    # camera body roll about base x [-3.141592653589793, 3.141592653589793] rad
    roll_rad: 0.0
    # camera body pitch, positive down [-1.5707963267948966, 1.5707963267948966] rad
    pitch_rad: 0.0
    # camera body yaw; the rear camera has pi [-3.141592653589793, 3.141592653589793] rad
    yaw_rad: 0.0
    mapping:
      # apply the quadratic fisheye-to-Euclidean map (true/false)
      enabled: false
      # [c0, c1, c2]: bearing = c0 + c1 b + c2 b^2 (3 numbers, rad, or [])
      bearing: []
      # [c0, c1, c2]: range = c0 + c1 r + c2 r^2 (3 numbers, m, or [])
      range: []
  rear:
    # V4L2 capture device (/dev/videoN or /dev/v4l/by-path/...), sim or disabled
    device: "sim"
    # requested frame width (the driver may adjust it) [64, 4096] px
    width_px: 640
    # requested frame height [48, 4096] px
    height_px: 480
    # requested frame rate [1, 240] Hz
    fps_hz: 30.0
    # pixel format to negotiate (one of: mjpeg yuyv grey)
    pixel_format: "mjpeg"
    # mmap buffers; few keep frames fresh [2, 8]
    buffers: 2
    # the simulated camera's MJPEG restart interval (0 = no restart markers); a tracked window of a frame with restart markers decodes only the intervals that cover it [0, 65535] MCUs
    sim_restart_mcus: 0
    # V4L2 absolute exposure; -1 keeps the driver's setting [-1, 1e+05] 100us
    exposure: -1
    # V4L2 gain; -1 keeps the driver's setting [-1, 1e+05]
    gain: -1
    # no frame for this long: the camera is reported stalled [0.05, 10] s
    stall_timeout_s: 1.0
    # while the other camera tracks the person and this one has not seen them for a while, detect on one frame in this many (an idle camera costs a third); 1 = every frame [1, 30] frames
    idle_detect_every: 3
    # ROS camera_info YAML with the intrinsics; empty = the simulated lens
    camera_info: ""
    # camera position in the base frame, x forward [-5, 5] m
    x_m: 0.06
    # camera position in the base frame, y left [-5, 5] m
    y_m: 0.0
    # camera position in the base frame, z up [-5, 5] m
    z_m: 0.45
    # camera body roll about base x [-3.141592653589793, 3.141592653589793] rad
    roll_rad: 0.0
    # camera body pitch, positive down [-1.5707963267948966, 1.5707963267948966] rad
    pitch_rad: 0.0
    # camera body yaw; the rear camera has pi [-3.141592653589793, 3.141592653589793] rad
    yaw_rad: 3.141592653589793
    mapping:
      # apply the quadratic fisheye-to-Euclidean map (true/false)
      enabled: false
      # [c0, c1, c2]: bearing = c0 + c1 b + c2 b^2 (3 numbers, rad, or [])
      bearing: []
      # [c0, c1, c2]: range = c0 + c1 r + c2 r^2 (3 numbers, m, or [])
      range: []

beacon:
  # distance between the two base LEDs [0.01, 1] m; reloaded by SIGHUP
  width_m: 0.2
  # distance from the base to the apex LED [0.01, 1] m; reloaded by SIGHUP
  height_m: 0.14
  # pixel value above which a pixel is an LED [1, 255]; reloaded by SIGHUP
  threshold: 200
  # apex-to-base sides may differ by at most this [0, 1000] px; reloaded by SIGHUP
  max_side_difference_px: 8.0
  # largest enclosing-circle radius of an LED blob [0.5, 200] px; reloaded by SIGHUP
  max_blob_radius_px: 12.0
  # longest triangle side [1, 2000] px; reloaded by SIGHUP
  max_side_px: 200.0
  # shortest triangle side [0, 100] px; reloaded by SIGHUP
  min_side_px: 3.0
  # the paper's two pixel tests: the puck between the LEDs is dark (below) or, literally, above the thresholds (one of: below above); reloaded by SIGHUP
  pixel_test: "below"
  # threshold of the pixel midway along each side [0, 255]; reloaded by SIGHUP
  side_midpoint_threshold: 120
  # threshold of the pixel at the triangle's centre [0, 255]; reloaded by SIGHUP
  centre_threshold: 120
  # a pose whose LEDs reproject farther than this is rejected [0.1, 50] px; reloaded by SIGHUP
  max_reprojection_px: 2.0
  # reject poses with the puck over 53 degrees off upright (reflections, ghosts) (true/false); reloaded by SIGHUP
  upright_only: true
  # the puck is worn at least this high above the floor: a lower pose is a triangle made of a beacon's LEDs and another light (nearer than the beacon, so lower), or the LEDs' reflection in the floor; a whole-frame search looks only at the rows where a puck worn at these heights can be seen [-1, 5] m; reloaded by SIGHUP
  min_height_m: 0.7
  # ...and at most this high [0, 10] m; reloaded by SIGHUP
  max_height_m: 2.0
  # Newton stops when the step norm is below this [1e-16, 0.01]; reloaded by SIGHUP
  newton_tolerance: 1e-10
  # Newton iteration cap [1, 200]; reloaded by SIGHUP
  newton_max_iterations: 30
  # margin of the tracking window around the predicted beacon [0, 1000] px; reloaded by SIGHUP
  roi_margin_px: 40.0
  # while tracking, one frame in this many is searched whole instead of the tracking window, so that wearers of a beacon who come into view are seen (and tracked) before they come near the person (each one seen keeps a window of their own, searched in turn on the other frames); 1 = every frame [1, 1000]; reloaded by SIGHUP
  search_every: 10
  # ...and one in this many while someone else is tracked [1, 1000]; reloaded by SIGHUP
  others_search_every: 10
  # the person's beacon code: its apex LED goes dark for blink_dark_s once every this long, and a beacon that blinks otherwise, or not at all, is someone else's; 0 = a steady beacon (no code: wearers are told apart by their motion alone) [0, 10] s; reloaded by SIGHUP
  blink_period_s: 0.0
  # how long the coded beacon's apex LED stays dark each period (at least three frame times) [0.02, 1] s; reloaded by SIGHUP
  blink_dark_s: 0.1

aruco:
  # ArUco dictionary of the person's marker (one of: DICT_4X4_50 DICT_4X4_100 DICT_4X4_250 DICT_4X4_1000 DICT_5X5_50 DICT_5X5_100 DICT_5X5_250 DICT_5X5_1000 DICT_6X6_50 DICT_6X6_100 DICT_6X6_250 DICT_6X6_1000 DICT_7X7_50 DICT_7X7_100 DICT_7X7_250 DICT_7X7_1000 DICT_ARUCO_ORIGINAL); reloaded by SIGHUP
  dictionary: "DICT_4X4_50"
  # id of the person's marker; other markers are ignored [0, 1023]; reloaded by SIGHUP
  marker_id: 7
  # side of the marker's black square [0.01, 2] m; reloaded by SIGHUP
  marker_length_m: 0.2
  # ArUco3 detection (faster, loses small markers) (true/false); reloaded by SIGHUP
  aruco3: false
  # margin of the tracking window around the predicted marker [0, 1000] px; reloaded by SIGHUP
  roi_margin_px: 60.0
  # the marker is worn at least this high above the floor (its centre): a lower one is no wearer's; a search looks only at the rows where a marker worn at these heights can be seen [-1, 5] m; reloaded by SIGHUP
  min_height_m: 0.5
  # ...and at most this high [0, 10] m; reloaded by SIGHUP
  max_height_m: 2.0
  # while tracking, one frame in this many also searches one part of the frame for wearers of a marker who come into view, so that they are seen (and tracked) before they come near the person: OpenCV's adaptive thresholds one at a time, on the left and the right half in turn, so that six such frames make a whole search and no frame carries one (each wearer seen keeps a window of their own, searched in turn on every frame); 1 = every frame [1, 1000]; reloaded by SIGHUP
  search_every: 3
  # ...and one in this many while someone else is tracked [1, 1000]; reloaded by SIGHUP
  others_search_every: 3
  # instead of a part, a tracked frame's search for others (search_every) is a whole search, looked at at half resolution first and read at full resolution only in the windows of the squares that look finds (true/false); reloaded by SIGHUP
  coarse_search: false

tracker:
  # particle count [16, 1e+05]
  particles: 400
  # random seed; 0 = from the clock [0, 4294967295]
  seed: 0
  # process noise of the target position per sqrt(s) [0, 10] m/s; reloaded by SIGHUP
  position_noise_mps: 0.3
  # process noise of the target velocity per sqrt(s) [0, 20] m/s^2; reloaded by SIGHUP
  velocity_noise_mps2: 2.0
  # range measurement noise at 1 m (grows with range) [0.001, 5] m; reloaded by SIGHUP
  range_sigma_m: 0.1
  # bearing measurement noise [0.001, 1] rad; reloaded by SIGHUP
  bearing_sigma_rad: 0.05
  # lidar range noise [0.001, 1] m; reloaded by SIGHUP
  lidar_sigma_m: 0.05
  # no observation for this long: the track is lost [0.05, 30] s; reloaded by SIGHUP
  lost_after_s: 1.0
  # position uncertainty above which the track is lost [0.05, 10] m; reloaded by SIGHUP
  max_position_sigma_m: 1.0
  # while the forward lidar sees the person at the predicted range, the track holds this long without a camera observation (an occluded beacon); 0 = cameras only [0, 10] s; reloaded by SIGHUP
  lidar_hold_s: 2.0
  # when the forward lidar sees past the track, squarely in its beam, this long and no camera sees the person either, the track is lost at once (the person has gone); 0 = wait for tracker.lost_after_s (a lidar that may miss a person who is there) [0, 1] s; reloaded by SIGHUP
  lidar_refute_s: 0.04
  # observations farther than this from the track are candidates [0.05, 10] m; reloaded by SIGHUP
  gate_m: 1.0
  # consistent observations needed to start or move a track [1, 100]; reloaded by SIGHUP
  confirm_observations: 3
  # resample when effective sample size / N drops below [0.01, 1]; reloaded by SIGHUP
  resample_threshold: 0.5
  # the followed person's track is kept this long unseen (its prediction coasting, the velocity decaying); it is never handed to another person's track for going unseen [0.1, 30] s; reloaded by SIGHUP
  hidden_hold_s: 3.0
  # once the followed person's track has ended, only evidence makes a track the person (where they were predicted to reappear, their marker id); after this long the nearest person is followed again [1, 3600] s; reloaded by SIGHUP
  forget_after_s: 10.0
  # a coded beacon's dark pulses fit the person's code when they fall within this of its period's multiples (frame quantisation: about two frame times) [0.005, 0.5] s; reloaded by SIGHUP
  blink_tolerance_s: 0.07

follower:
  # distance d held from the person [0.3, 5] m; reloaded by SIGHUP
  standoff_m: 1.0
  # range part of the deadband epsilon [0, 1] m; reloaded by SIGHUP
  deadband_m: 0.1
  # bearing part of the deadband epsilon [0, 1] rad; reloaded by SIGHUP
  deadband_bearing_rad: 0.1
  # P gain on range error [0, 20] 1/s; reloaded by SIGHUP
  kp_range: 2.0
  # I gain on range error [0, 20] 1/s^2; reloaded by SIGHUP
  ki_range: 0.05
  # D gain on range (on measurement) [0, 20]; reloaded by SIGHUP
  kd_range: 0.1
  # P gain on bearing [0, 20] 1/s; reloaded by SIGHUP
  kp_bearing: 2.0
  # I gain on bearing [0, 20] 1/s^2; reloaded by SIGHUP
  ki_bearing: 0.0
  # D gain on bearing (on measurement) [0, 20]; reloaded by SIGHUP
  kd_bearing: 0.1
  # bound of each integral term's contribution (windup) [0, 10]; reloaded by SIGHUP
  integral_limit: 0.5
  # forward speed limit (Kobuki: 0.7) [0, 0.7] m/s; reloaded by SIGHUP
  max_speed_mps: 0.7
  # acceleration limit [0.05, 5] m/s^2; reloaded by SIGHUP
  max_accel_mps2: 1.0
  # deceleration limit [0.05, 5] m/s^2; reloaded by SIGHUP
  max_decel_mps2: 3.0
  # jerk limit [0.1, 100] m/s^3; reloaded by SIGHUP
  max_jerk_mps3: 5.0
  # turn rate limit (Kobuki: pi) [0, 3.141592653589793] rad/s; reloaded by SIGHUP
  max_yaw_rate_radps: 2.0
  # turn acceleration limit [0.1, 20] rad/s^2; reloaded by SIGHUP
  max_yaw_accel_radps2: 3.5
  # back away when closer than the standoff (true/false); reloaded by SIGHUP
  allow_reverse: false
  # |bearing| above this: turn in place first [0.1, 3.141592653589793] rad; reloaded by SIGHUP
  rotate_in_place_rad: 1.2
  # lost this long: start searching [0, 10] s; reloaded by SIGHUP
  search_delay_s: 1.0
  # give up searching after this long [0, 120] s; reloaded by SIGHUP
  search_max_s: 6.0
  # give up after turning this far [0, 20] rad; reloaded by SIGHUP
  search_max_angle_rad: 3.5
  # turn rate while searching [0.05, 3] rad/s; reloaded by SIGHUP
  search_yaw_rate_radps: 0.8
  # where the line to the person is blocked or they went out of sight, drive along their path (true/false); reloaded by SIGHUP
  trail_enabled: true
  # the line is blocked when the lidar sees something ahead nearer than the person by this much [0.05, 5] m; reloaded by SIGHUP
  trail_blocked_margin_m: 0.4
  # speed limit on the trail once the person is out of sight [0.05, 2] m/s; reloaded by SIGHUP
  trail_speed_mps: 0.45
  # follow the trail at most this long after the person was last seen [0, 60] s; reloaded by SIGHUP
  trail_max_s: 8.0
  # share of the person's own speed added to the range PID [0, 1.5]; reloaded by SIGHUP
  velocity_feedforward: 1.0
  # no observation for this long: coast on the prediction, no speeding up [0.02, 5] s; reloaded by SIGHUP
  target_timeout_s: 0.12
  # no observation for this long: the person is lost, slow to a stop and search [0.02, 5] s; reloaded by SIGHUP
  coast_s: 0.12
  # the person walks when faster than this for walking_dwell_s [0.01, 2] m/s; reloaded by SIGHUP
  walking_mps: 0.15
  # how long the person must be faster than walking_mps [0, 5] s; reloaded by SIGHUP
  walking_dwell_s: 0.25
  # a walker stands again when slower than this for standing_dwell_s (below walking_mps: hysteresis) [0, 2] m/s; reloaded by SIGHUP
  standing_mps: 0.08
  # how long a walker must be slower than standing_mps [0, 5] s; reloaded by SIGHUP
  standing_dwell_s: 0.3
  # least time between two switches of follow and hold (a person coming too close is held at once) [0, 5] s; reloaded by SIGHUP
  state_dwell_s: 0.5
  # the deadband's exit margins widen by this many of the tracker's position sigma [0, 10]; reloaded by SIGHUP
  noise_margin_sigmas: 2.0
  # turning in place toward the person ends this far inside rotate_in_place_rad [0, 1] rad; reloaded by SIGHUP
  rotate_exit_margin_rad: 0.2
  # keep d + v t + v^2 / (2 a) from a walker (v: their speed away), so the robot stops at d when they stop (true/false); reloaded by SIGHUP
  speed_aware_standoff: true
  # added to the measured detection latency: how long the tracker takes to see that the person stopped [0, 2] s; reloaded by SIGHUP
  stop_reaction_s: 0.12
  # the deceleration the speed-aware standoff plans with: the base's own braking (the simulated base's 1.5) [0.1, 5] m/s^2; reloaded by SIGHUP
  stop_decel_mps2: 1.5

safety:
  # lidar obstacle closer than this: no forward motion [0.05, 5] m; reloaded by SIGHUP
  min_clearance_m: 0.35
  # target observation older than this: decelerate to a stop [0.05, 10] s; reloaded by SIGHUP
  detection_timeout_s: 0.5
  # bumper/cliff/wheel drop must be clear this long to release [0, 30] s; reloaded by SIGHUP
  contact_hold_s: 1.0
  # after a contact, no driving toward the side that was hit for this long [0, 60] s; reloaded by SIGHUP
  contact_memory_s: 3.0
  # stop when the BNO055 is lost (the heading comes from the base's gyro) (true/false); reloaded by SIGHUP
  require_imu: false
  # missed control periods in a row before stopping [1, 1000]; reloaded by SIGHUP
  max_overrun_ticks: 5
  # IMU snapshot older than this: IMU health lost [0.01, 10] s; reloaded by SIGHUP
  imu_timeout_s: 0.5
  # no frame from any camera for this long: stop [0.05, 10] s; reloaded by SIGHUP
  camera_timeout_s: 1.0
