// SPDX-License-Identifier: Apache-2.0
// The simulated world's ground truth as a foxglove.SceneUpdate (frame "odom": the world frame, where the
// robot's odometry starts): every person's body where they stand (the target blue, the others violet, each
// named), the robot's true pose, and the walls and pillars.
#pragma once

#include <string>

#include "core/time.hpp"
#include "drivers/kobuki/odometry.hpp"
#include "sim/world.hpp"

namespace followd::sim {

/// The bodies and the robot at world time `t_s`, stamped `stamp_ns`; with the walls and pillars when
/// `with_static` (they are sent once, to last).
std::string world_scene_json(const World& world, double t_s, TimeNs stamp_ns, const kobuki::Pose2d& robot,
                             bool with_static);

}  // namespace followd::sim
