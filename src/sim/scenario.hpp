// SPDX-License-Identifier: Apache-2.0
// Scenarios of the simulated world: where the person walks, when the target is hidden, what else is in view.
#pragma once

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
};

/// Loads a scenario from a YAML file; errors name FILE:LINE:COLUMN and the key.
[[nodiscard]] Result<Scenario> load_scenario(const std::string& path);
/// Finds NAME in the scenario directory (config/scenarios next to the binary's source, or
/// /usr/share/followd).
[[nodiscard]] Result<Scenario> find_scenario(const std::string& name_or_path);

/// An error naming the mismatch when the person does not wear what `detector` (ir, aruco) looks for.
[[nodiscard]] Status check_detector(const Scenario& s, Detector detector);

/// The person's motion sampled once; positions at any time by interpolation. Immutable: thread-safe.
class Trajectory {
 public:
  explicit Trajectory(const Scenario& s);
  struct Sample {
    double x_m, y_m;
    bool walking;
  };
  Sample at(double t_s) const;
  double speed_at(double t_s) const;
  bool visible(double t_s) const;  // not occluded and not gone
  bool gone(double t_s) const { return scenario_.gone_at_s >= 0 && t_s >= scenario_.gone_at_s; }
  const Scenario& scenario() const { return scenario_; }

 private:
  static constexpr double kStepS = 0.01;
  Scenario scenario_;
  std::vector<Sample> samples_;
  std::size_t cycle_ = 0;  // samples in one lap of a looping path
};

}  // namespace followd::sim
