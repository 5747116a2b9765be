// SPDX-License-Identifier: Apache-2.0
// Turns detections into the tracker's observations: candidate positions in the base frame, through the
// camera's quadratic fisheye map when it is configured. Reentrant.
#pragma once

#include <vector>

#include "core/config.hpp"
#include "core/observation.hpp"
#include "perception/aruco_detector.hpp"
#include "perception/fisheye_mapping.hpp"
#include "perception/ir_detector.hpp"

namespace followd::perception {

class ObservationBuilder {
 public:
  ObservationBuilder(const CameraModel& camera, const CameraConfig& config, CameraId id);
  /// The best beacon detection as one observation with every pose solution as a candidate.
  bool from_beacon(const BeaconDetection& d, TimeNs stamp_ns, TargetObservation& out) const;
  bool from_marker(const MarkerDetection& d, TimeNs stamp_ns, TargetObservation& out) const;
  /// A point in the optical frame → (x, y) in the base frame, with the mapping applied to its bearing and
  /// range.
  Eigen::Vector2d to_base(const Eigen::Vector3d& p_cam) const;

 private:
  const CameraModel& camera_;
  bool mapping_;
  QuadraticMap map_;
  CameraId id_;
  double yaw_;
};

}  // namespace followd::perception
