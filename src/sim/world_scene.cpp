// SPDX-License-Identifier: Apache-2.0
// The simulated world for the recording.
#include "sim/world_scene.hpp"

#include <cmath>
#include <vector>

#include "core/json.hpp"
#include "record/foxglove.hpp"

namespace followd::sim {

std::string world_scene_json(const World& world, double t_s, TimeNs stamp_ns, const kobuki::Pose2d& robot,
                             bool with_static) {
  JsonWriter w(6, 0, true);
  w.begin_object().key("deletions").begin_array().end_array().key("entities").begin_array();
  const Eigen::Vector2d robot_xy(robot.x_m, robot.y_m);
  {
    // The bodies and the robot last until the next update (0.1 s apart; a little longer, not to flicker).
    record::SceneEntityWriter e(w, stamp_ns, "odom", "sim_bodies", 0.25);
    for (std::size_t i = 0; i < world.people(); ++i) {
      if (!world.present(i, t_s)) continue;
      const Eigen::Vector2d c = world.body_centre(i, t_s, robot_xy);
      const record::Rgba colour =
          i == 0 ? record::Rgba{0.1, 0.45, 0.8, 0.5} : record::Rgba{0.6, 0.4, 0.7, 0.5};
      e.cylinder(c.x(), c.y(), 0, 2 * kTorsoRadiusM, kPersonHeightM, colour);
      e.text(c.x(), c.y(), kPersonHeightM + 0.15, world.name(i), 12, colour);
    }
    e.cylinder(robot.x_m, robot.y_m, 0, 2 * kRobotRadiusM, 0.1, {1.0, 0.55, 0.1, 0.8});
    const double head[4] = {robot.x_m, robot.y_m, robot.x_m + 0.3 * std::cos(robot.yaw_rad),
                            robot.y_m + 0.3 * std::sin(robot.yaw_rad)};
    e.line(head, 2, 0.12, 0.03, false, {1.0, 0.55, 0.1, 1.0});
    e.close();
  }
  if (with_static && (!world.segments().empty() || !world.round_pillars().empty())) {
    record::SceneEntityWriter e(w, stamp_ns, "odom", "sim_walls", 0.0);
    for (const World::Segment& s : world.segments()) {
      const double xy[4] = {s.a.x(), s.a.y(), s.b.x(), s.b.y()};
      e.line(xy, 2, 0.0, 0.1, false, {0.45, 0.45, 0.45, 1.0});
    }
    for (const World::Circle& c : world.round_pillars()) {
      e.cylinder(c.c.x(), c.c.y(), 0, 2 * c.r, kWallHeightM, {0.45, 0.45, 0.45, 0.6});
    }
    e.close();
  }
  w.end_array().end_object();
  return w.take();
}

}  // namespace followd::sim
