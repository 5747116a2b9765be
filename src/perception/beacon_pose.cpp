// SPDX-License-Identifier: Apache-2.0
// Newton's method on SE(3) for the three-LED beacon.
#include "perception/beacon_pose.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <iterator>

namespace followd::perception {
namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

/// Two unit vectors across `ray`.
void basis(const Eigen::Vector3d& ray, Eigen::Vector3d& b1, Eigen::Vector3d& b2) {
  const Eigen::Vector3d helper =
      std::abs(ray.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  b1 = ray.cross(helper).normalized();
  b2 = ray.cross(b1);
}

constexpr double kStartTiltsRad[] = {0.6, 1.2};  // the starts around the facing pose
constexpr double kSameRotationRad = 0.05;        // solutions closer than this and kSameTranslationM are one
constexpr double kSameTranslationM = 0.01;
constexpr double kMaxErrorRad = 0.02;  // a start that converges worse than this found no solution
constexpr double kMaxRangeM = 50.0;    // no beacon is seen farther than this

}  // namespace

std::array<Eigen::Vector3d, 3> BeaconGeometry::leds() const {
  const double third = height_m / 3.0;
  return {Eigen::Vector3d(0, 2 * third, 0), Eigen::Vector3d(-width_m / 2, -third, 0),
          Eigen::Vector3d(width_m / 2, -third, 0)};
}

NewtonPoseSolver::NewtonPoseSolver(const BeaconGeometry& geometry, double tolerance, int max_iterations)
    : leds_(geometry.leds()),
      tolerance_(tolerance),
      max_iterations_(max_iterations),
      width_m_(geometry.width_m) {}

PoseSolution NewtonPoseSolver::solve(const std::array<Eigen::Vector3d, 3>& rays, const Eigen::Matrix3d& r0,
                                     const Eigen::Vector3d& t0) const {
  std::array<Eigen::Vector3d, 3> b1, b2;
  for (int i = 0; i < 3; ++i)
    basis(rays[static_cast<std::size_t>(i)], b1[static_cast<std::size_t>(i)],
          b2[static_cast<std::size_t>(i)]);
  PoseSolution s;
  s.rotation = r0;
  s.translation = t0;
  Mat6 j;
  Vec6 f;
  for (s.iterations = 0; s.iterations < max_iterations_; ++s.iterations) {
    for (std::size_t i = 0; i < 3; ++i) {
      const Eigen::Vector3d rp = s.rotation * leds_[i];
      const Eigen::Vector3d p = rp + s.translation;
      const double n = p.norm();
      if (!(n > 1e-9)) return s;  // degenerate: the beacon at the camera
      const Eigen::Vector3d u = p / n;
      // d(u)/d(p) = (I − u uᵀ) / |p|; d(p)/d(t) = I; d(p)/d(δ) = −[R p_i]× for R ← exp([δ]×) R.
      const Eigen::Matrix3d du = (Eigen::Matrix3d::Identity() - u * u.transpose()) / n;
      const Eigen::Matrix3d dp_drot = -skew(rp);
      const auto row = static_cast<Eigen::Index>(2 * i);
      f(row) = b1[i].dot(u);
      f(row + 1) = b2[i].dot(u);
      j.block<1, 3>(row, 0) = b1[i].transpose() * du * dp_drot;
      j.block<1, 3>(row + 1, 0) = b2[i].transpose() * du * dp_drot;
      j.block<1, 3>(row, 3) = b1[i].transpose() * du;
      j.block<1, 3>(row + 1, 3) = b2[i].transpose() * du;
    }
    // J⁺ f: for a well-conditioned square J that is J⁻¹ f (an LU solve); where J is near rank-deficient (an
    // edge-on beacon) the pseudoinverse keeps the step defined.
    const Eigen::PartialPivLU<Mat6> lu(j);
    const double pivot = lu.matrixLU().diagonal().cwiseAbs().minCoeff();
    const double scale = lu.matrixLU().diagonal().cwiseAbs().maxCoeff();
    const Vec6 step =
        pivot > 1e-9 * scale ? Vec6(-lu.solve(f)) : Vec6(-j.completeOrthogonalDecomposition().solve(f));
    if (!step.allFinite()) return s;
    const Eigen::Vector3d w = step.head<3>();
    const double angle = w.norm();
    if (angle > 1e-15) s.rotation = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix() * s.rotation;
    s.translation += step.tail<3>();
    // A start that runs off (behind the camera, or absurdly far) will not come back: stop wasting iterations.
    if (s.translation.dot(rays[0]) <= 0 || s.translation.squaredNorm() > kMaxRangeM * kMaxRangeM) return s;
    if (step.norm() < tolerance_) {
      ++s.iterations;
      s.converged = true;
      break;
    }
  }
  // The error, and a check that every LED lies in front along its ray (not behind, where f is zero too).
  double sq = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    const Eigen::Vector3d u = (s.rotation * leds_[i] + s.translation).normalized();
    const double c = std::clamp(u.dot(rays[i]), -1.0, 1.0);
    if (c <= 0) s.converged = false;
    const double a = std::acos(c);
    sq += a * a;
  }
  s.error_rad = std::sqrt(sq / 3.0);
  // Orthonormalise what accumulated rounding did to the rotation.
  s.rotation = Eigen::Quaterniond(s.rotation).normalized().toRotationMatrix();
  return s;
}

int NewtonPoseSolver::solve_cold(const std::array<Eigen::Vector3d, 3>& rays,
                                 std::array<PoseSolution, kMaxPoseSolutions>& out) const {
  // The facing pose: centroid along the mean ray at the distance the base's angular width implies; the puck's
  // z toward the camera and its y toward the apex.
  const Eigen::Vector3d c = (rays[0] + rays[1] + rays[2]).normalized();
  const double base_angle = std::acos(std::clamp(rays[1].dot(rays[2]), -1.0, 1.0));
  const double distance = width_m_ / (2.0 * std::tan(std::max(base_angle, 1e-4) / 2.0));
  const Eigen::Vector3d z = -c;
  Eigen::Vector3d y = rays[0] - c * c.dot(rays[0]);
  if (y.norm() < 1e-12) y = Eigen::Vector3d::UnitY();
  y = (y - z * z.dot(y)).normalized();
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Matrix3d facing;
  facing.col(0) = x, facing.col(1) = y, facing.col(2) = z;
  const Eigen::Vector3d t0 = c * distance;

  // The facing pose and poses tilted about the puck's vertical and horizontal axes: together they fall into
  // the basins of all the solutions three points and a mirror admit.
  Eigen::Matrix3d starts[1 + 4 * std::size(kStartTiltsRad)];
  std::size_t count = 0;
  starts[count++] = facing;
  for (const double tilt : kStartTiltsRad) {
    for (const double sign : {1.0, -1.0}) {
      starts[count++] = facing * Eigen::AngleAxisd(sign * tilt, Eigen::Vector3d::UnitY()).toRotationMatrix();
      starts[count++] = facing * Eigen::AngleAxisd(sign * tilt, Eigen::Vector3d::UnitX()).toRotationMatrix();
    }
  }
  int n = 0;
  for (const Eigen::Matrix3d& r0 : starts) {
    const PoseSolution s = solve(rays, r0, t0);
    if (!s.converged || s.error_rad > kMaxErrorRad) continue;
    bool duplicate = false;
    for (int k = 0; k < n; ++k) {
      const double dr =
          Eigen::AngleAxisd(out[static_cast<std::size_t>(k)].rotation.transpose() * s.rotation).angle();
      if (dr < kSameRotationRad &&
          (out[static_cast<std::size_t>(k)].translation - s.translation).norm() < kSameTranslationM) {
        duplicate = true;
        break;
      }
    }
    if (!duplicate && n < kMaxPoseSolutions) out[static_cast<std::size_t>(n++)] = s;
  }
  // Three rays fit every solution exactly, so the error rarely separates them; a puck worn toward the robot
  // faces the camera, so among equally good solutions the one tilted least from facing it comes first.
  auto tilt = [&](const PoseSolution& p) {
    return std::acos(std::clamp(-p.rotation.col(2).dot(p.translation.normalized()), -1.0, 1.0));
  };
  std::sort(out.begin(), out.begin() + n, [&](const PoseSolution& a, const PoseSolution& b) {
    constexpr double kSameErrorRad = 1e-3;
    if (std::abs(a.error_rad - b.error_rad) > kSameErrorRad) return a.error_rad < b.error_rad;
    return tilt(a) < tilt(b);
  });
  return n;
}

}  // namespace followd::perception
