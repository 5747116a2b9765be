// SPDX-License-Identifier: Apache-2.0
// Scenarios of the simulated world: where the person walks, when the target is hidden, what else is in view.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/result.hpp"
#include "sim/fault_plan.hpp"

namespace followd::sim {

struct PathStep {
  double x_m = 0, y_m = 0;  // walk to here (world frame: the robot starts at the origin facing +x)...
  double speed_mps = 0;     // ...at this pace; 0 = stand for pause_s
  double pause_s = 0;
};

struct Interval {
  double from_s = 0, to_s = 0;
};

/// Someone else in the world: a body with a path of its own, wearing a beacon, a marker, both or nothing.
struct Person {
  std::string name;
  std::string wears = "none";  // ir, aruco, both or none
  double start_x_m = 0, start_y_m = 0;
  std::vector<PathStep> path;
  bool loop = false;
  double blink_period_s = 0;    // their IR beacon's code (0: steady); the target's is beacon.blink_period_s
  std::int64_t marker_id = -1;  // their ArUco marker (-1: an id of the robot's dictionary besides its own)
  int phase_index = -1;         // whose phase their code blinks on (-1: their index in the world)
};

/// One robot of a fleet: where it starts in the scenario's frame, whom it follows, and its config on top of
/// the run's (`set:` KEY: VALUE, as --set KEY=VALUE).
struct RobotSpec {
  std::string name;
  double x_m = 0, y_m = 0, yaw_rad = 0;
  std::string follows;
  std::vector<std::string> set;  // KEY=VALUE, in the file's order
};

/// Static geometry, from the floor to kWallHeightM: a wall is a polyline (a segment or more), a pillar a
/// closed polygon or, given a radius, a round column around its one point.
struct Wall {
  std::vector<std::pair<double, double>> points;
};
struct Pillar {
  std::vector<std::pair<double, double>> points;
  double radius_m = 0;  // > 0: round, around points[0]
};

/// Bars a scenario sets for itself (0: the suite's default).
struct ScenarioBars {
  double rms_m = 0;
  double reacquire_s = 0;  // after the person comes back into view, or an occlusion ends
  // Round a pillar or a corner the robot takes the person's longer way, so the straight-line distance
  // understates how far behind it is: a scenario of walls and pillars may allow more.
  double walking_margin_m = 0;
  double standing_driven_m = 0;
};

/// A bright lamp in the infrared (a ceiling light, a window): no beacon, but a large bright blob.
struct Lamp {
  double x_m = 0, y_m = 0, height_m = 2.0;
};

struct Scenario {
  std::string name;
  std::string description;
  double duration_s = 30;
  std::string target = "both";  // what the person wears: ir (the beacon), aruco (the marker) or both
  bool wears(Detector detector) const { return target == "both" || target == detector_name(detector); }
  double start_x_m = 1.1, start_y_m = 0;
  std::vector<PathStep> path;
  std::vector<Interval> occlusions;  // the target is hidden from every camera
  double gone_at_s = -1;             // from then on the person is gone for good
  bool loop = false;                 // walk the path again and again (it must end where it starts)
  std::vector<std::pair<double, double>> distractors;  // second sources standing in the world
  std::vector<Lamp> lamps;                             // seen by the rendered IR cameras
  std::vector<FaultEvent> faults;  // `faults:`, as a fault plan (its occlusions are above too)
  std::string target_name = "target";
  std::vector<Person> people;  // everyone besides the target
  std::vector<Wall> walls;
  std::vector<Pillar> pillars;
  ScenarioBars bars;
  /// A fleet (`robots:`): every person is in `people`, and each robot follows one of them. Such a scenario
  /// runs as each robot's view of it (fleet_view).
  std::vector<RobotSpec> robots;
  // A fleet's view: the target's own code and marker (-1: the robot's config), the phase its code blinks on
  // (-1: the target's index, 0), and where the view's frame (the robot's start) lies in the fleet's.
  double target_blink_period_s = -1;
  std::int64_t target_marker_id = -1;
  int target_phase_index = -1;
  double frame_x_m = 0, frame_y_m = 0, frame_yaw_rad = 0;
};

/// Robot `k`'s view of a fleet scenario: the person it follows is the target, everyone else is someone
/// else, and every place is in the robot's frame (it starts at the origin facing +x). The view keeps no
/// robots; the others are bodies in its world (FleetBodies).
[[nodiscard]] Scenario fleet_view(const Scenario& fleet, std::size_t k);
/// The config a fleet's robot `k` runs with, on top of the run's: its person's code and marker (when they
/// have them), then the robot's `set:`; as --set KEY=VALUE.
std::vector<std::string> fleet_overrides(const Scenario& fleet, std::size_t k);

/// Loads a scenario from a YAML file; errors name FILE:LINE:COLUMN and the key.
[[nodiscard]] Result<Scenario> load_scenario(const std::string& path);
/// Finds NAME in the scenario directory (config/scenarios next to the binary's source, or
/// /usr/share/followd).
[[nodiscard]] Result<Scenario> find_scenario(const std::string& name_or_path);

/// An error naming the mismatch when the person does not wear what `detector` (ir, aruco) looks for.
[[nodiscard]] Status check_detector(const Scenario& s, Detector detector);

/// One person's motion sampled once; positions at any time by interpolation. Immutable: thread-safe.
class Trajectory {
 public:
  /// The target's: the scenario's path, its occlusions and when the person is gone.
  explicit Trajectory(const Scenario& s);
  /// Someone else's, over the scenario's duration.
  Trajectory(const Person& p, double duration_s);
  struct Sample {
    double x_m, y_m;
    bool walking;
  };
  Sample at(double t_s) const;
  double speed_at(double t_s) const;
  bool visible(double t_s) const;  // not occluded and not gone
  bool gone(double t_s) const { return gone_at_s_ >= 0 && t_s >= gone_at_s_; }

 private:
  static constexpr double kStepS = 0.01;
  void sample(double start_x, double start_y, const std::vector<PathStep>& path, bool loop,
              double duration_s);
  std::vector<Interval> occlusions_;
  double gone_at_s_ = -1;
  std::vector<Sample> samples_;
  std::size_t cycle_ = 0;  // samples in one lap of a looping path
};

}  // namespace followd::sim
