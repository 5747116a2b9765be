// SPDX-License-Identifier: Apache-2.0
// The top-view picture of a run: person and robot paths, the standoff circle, search/lost segments, and the
// distance over time; for a simulated world, its walls, pillars and other people beneath. Drawn from the
// simulation's ground truth (`followd sim`) or from the telemetry log of a run on the robot (`followd plot`).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "control/follower.hpp"
#include "core/result.hpp"

namespace followd::sim {
class World;
}  // namespace followd::sim

namespace followd::app {

struct TrajectorySample {
  double t_s = 0;
  double person_x = 0, person_y = 0;  // ground truth, or the tracked estimate in the odometry frame
  double robot_x = 0, robot_y = 0, robot_yaw = 0;
  double distance_m = 0;  // NaN: unknown at this sample (not drawn)
  bool walking = false;
  bool visible = false;      // person drawn strong when visible, pale when hidden
  bool person_known = true;  // false: no person position at this sample (not drawn)
  bool tracked = false;
  control::FollowerState state = control::FollowerState::kIdle;
  double command_v_mps = 0, command_w_radps = 0;  // what went to the base
  double person_away_mps = 0;                     // the person's speed away from the robot (ground truth)
  std::uint32_t follow_hold_changes = 0;          // the follower's switches between follow and hold so far
  std::uint64_t identity_switches = 0;            // the tracker's changes of the followed track id so far
  bool faulted = false;  // in a device fault's window (an injected fault, or a safety stop for a device)
  int touching = -2;     // what the robot touches: -2 nothing, -1 a wall or pillar, else a person (0 target)
  int followed = -2;     // whom the track sits on: -2 nobody, else a person (0 the target)
};

/// What stands and walks in a simulated world, drawn beneath the run (world frame: the odometry frame of a
/// simulated run, whose robot starts at the origin facing +x).
struct PlotWorld {
  struct Segment {
    double ax, ay, bx, by;
  };
  struct Disc {
    double x, y, r;
  };
  struct Walker {
    std::string name;
    std::vector<std::pair<double, double>> points;  // where they walked, in time order
  };
  std::vector<Segment> walls;  // walls' and polygon pillars' edges
  std::vector<Disc> pillars;   // round pillars
  std::vector<Walker> others;  // everyone besides the target
  std::vector<Walker> robots;  // a fleet's other robots, where they drove
  std::string frame = "odometry frame; the robot starts at 0, 0 facing +x";  // what the axes measure
};

/// Everyone the tracker kept a track of, in the picture's frame, each drawn with its id: the followed
/// person's track and the others'.
struct PlotTracks {
  struct Track {
    std::uint32_t id = 0;
    bool followed = false;  // followed at some time
    std::vector<std::pair<double, double>> points;
  };
  std::vector<Track> tracks;
  /// A track's position (x_m, y_m in the base frame) seen from the robot at (rx, ry, ryaw); a point within
  /// 5 cm of the track's last one is left out. Past kMaxPoints in all, every track keeps every other point
  /// and the spacing doubles, so that a day's run is drawn from as much memory as an hour's.
  void add(std::uint32_t id, bool followed, double bx, double by, double rx, double ry, double ryaw);
  /// The memory the points have filled (its high-water mark), and the tracks'.
  std::size_t bytes() const {
    return most_ * sizeof(std::pair<double, double>) + tracks.size() * sizeof(Track);
  }
  static constexpr std::size_t kMaxTracks = 2000, kMaxPoints = 100000;

 private:
  double min_step_m_ = 0.05;
  std::size_t points_ = 0, most_ = 0;
};

/// The walls, pillars and other people's paths of `world` from `t0_s` to `t1_s` (world time).
PlotWorld plot_world(const sim::World& world, double t0_s, double t1_s);

/// Writes a PNG (atomically); an error names the path.
[[nodiscard]] Status draw_trajectory(const std::vector<TrajectorySample>& samples, double standoff_m,
                                     const std::string& title, const std::string& person_label,
                                     const std::string& path, const PlotWorld& world = {},
                                     const PlotTracks& tracks = {});

}  // namespace followd::app
