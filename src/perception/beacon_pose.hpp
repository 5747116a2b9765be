// SPDX-License-Identifier: Apache-2.0
// The paper's pose solver for the IR beacon: multivariate Newton's method x ← x − J⁺ f(x) over SE(3) on the
// three LEDs' rays. f stacks, for each LED, the two components of its predicted direction across the observed
// ray (6 equations, 6 unknowns); the rotation is updated on the manifold. Three points admit up to four
// solutions and the isosceles triangle adds a mirror: without a prior the solver starts from several poses
// and returns every distinct solution with its reprojection error, best first. Reentrant.
#pragma once

#include <Eigen/Core>
#include <array>

namespace followd::perception {

/// Beacon frame: origin at the triangle's centroid, x to the right, y up toward the apex, z out of the puck.
struct BeaconGeometry {
  double width_m = 0.08;   // between the two base LEDs
  double height_m = 0.05;  // from the base to the apex LED
  /// Apex, base left, base right.
  std::array<Eigen::Vector3d, 3> leds() const;
};

struct PoseSolution {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // beacon → camera (optical frame)
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();   // the centroid in the optical frame
  double error_rad = 0;  // RMS angle between the observed and predicted rays
  int iterations = 0;
  bool converged = false;
};

constexpr int kMaxPoseSolutions = 4;

class NewtonPoseSolver {
 public:
  NewtonPoseSolver(const BeaconGeometry& geometry, double tolerance, int max_iterations);
  /// From one initial pose (warm start, e.g. the tracked pose). `rays`: unit rays of apex, left, right.
  PoseSolution solve(const std::array<Eigen::Vector3d, 3>& rays, const Eigen::Matrix3d& r0,
                     const Eigen::Vector3d& t0) const;
  /// With a prior: the warm solve, and the solve from its mirror twin (the puck's plane reflected about the
  /// line of sight, where three points of an isosceles triangle admit a second solution); returns how many
  /// distinct converged solutions were written, the one nearest the prior's position first.
  int solve_tracked(const std::array<Eigen::Vector3d, 3>& rays, const Eigen::Matrix3d& r0,
                    const Eigen::Vector3d& t0, std::array<PoseSolution, kMaxPoseSolutions>& out) const;
  /// Without a prior: several starts; returns how many distinct solutions were written, best first.
  int solve_cold(const std::array<Eigen::Vector3d, 3>& rays,
                 std::array<PoseSolution, kMaxPoseSolutions>& out) const;

 private:
  std::array<Eigen::Vector3d, 3> leds_;
  double tolerance_;
  int max_iterations_;
  double width_m_;
};

}  // namespace followd::perception
