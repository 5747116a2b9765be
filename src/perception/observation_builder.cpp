// SPDX-License-Identifier: Apache-2.0
// Detections to observations.
#include "perception/observation_builder.hpp"

#include <cmath>

namespace followd::perception {

ObservationBuilder::ObservationBuilder(const CameraModel& camera, const CameraConfig& config, CameraId id)
    : camera_(camera), mapping_(config.mapping_enabled), id_(id), yaw_(config.yaw_rad) {
  if (mapping_ && config.mapping_bearing.size() == 3 && config.mapping_range.size() == 3) {
    map_.bearing = {config.mapping_bearing[0], config.mapping_bearing[1], config.mapping_bearing[2]};
    map_.range = {config.mapping_range[0], config.mapping_range[1], config.mapping_range[2]};
  } else {
    mapping_ = false;
  }
}

Eigen::Vector2d ObservationBuilder::to_base(const Eigen::Vector3d& p_cam) const {
  const Eigen::Vector3d p = camera_.base_from_camera() * p_cam;
  if (!mapping_) return p.head<2>();
  // The map is fitted in the camera's own view: bearing relative to where it looks, range from the base.
  const double b = std::remainder(std::atan2(p.y(), p.x()) - yaw_, 2 * M_PI);
  const double r = std::hypot(p.x(), p.y());
  const double mb = map_.map_bearing(b) + yaw_, mr = std::max(0.0, map_.map_range(r));
  return {mr * std::cos(mb), mr * std::sin(mb)};
}

bool ObservationBuilder::from_beacon(const BeaconDetection& d, TimeNs stamp_ns,
                                     TargetObservation& out) const {
  if (d.pose_count == 0) return false;
  out = {};
  out.stamp_ns = stamp_ns;
  out.camera = id_;
  out.detector = DetectorKind::kIrBeacon;
  out.quality = static_cast<float>(d.quality);
  out.apex_dark = !d.apex_lit;
  for (int i = 0; i < d.pose_count && i < static_cast<int>(kMaxCandidates); ++i) {
    const PoseSolution& p = d.poses[static_cast<std::size_t>(i)];
    const Eigen::Vector2d xy = to_base(p.translation);
    out.candidates[out.count++] = {static_cast<float>(xy.x()), static_cast<float>(xy.y()),
                                   static_cast<float>(p.error_rad * camera_.focal_px())};
  }
  return true;
}

bool ObservationBuilder::from_marker(const MarkerDetection& d, TimeNs stamp_ns,
                                     TargetObservation& out) const {
  out = {};
  out.stamp_ns = stamp_ns;
  out.camera = id_;
  out.detector = DetectorKind::kAruco;
  out.identity = d.id;
  out.quality = static_cast<float>(std::exp(-d.reprojection_px));
  const Eigen::Vector2d xy = to_base(d.t_cam);
  out.candidates[out.count++] = {static_cast<float>(xy.x()), static_cast<float>(xy.y()),
                                 static_cast<float>(d.reprojection_px)};
  return true;
}

}  // namespace followd::perception
