#pragma once
/// \file manifolds.hpp
/// Parameter blocks of the SLAM optimisation and their Ceres manifolds. This is the contract
/// between the factors (factors.hpp), the optimiser (optimizer.hpp) and the SLAM stages.
///
/// Parameter blocks
///  - Pose block, kPoseParams = 7 doubles [tx ty tz qx qy qz qw] of T_camera_world (maps world
///    points into the camera: p_cam = R p_world + t), unit quaternion (Eigen's x, y, z, w order,
///    scalar last). Tangent (6): delta = [dt(3), dtheta(3)], a decoupled left perturbation:
///      R' = Exp(dtheta) R,   t' = t + dt.
///  - Plane block, kPlaneParams = 4 doubles [nx ny nz d] of plane_world in the canonical form of
///    strux/geometry/plane.hpp (n . p_world + d = 0, |n| = 1). Tangent (3): delta = [a, b, dd]:
///      n' = SphereExp(n, TangentBasis(n) [a b]^T),   d' = d + dd,
///    with the exact exponential map of the unit sphere, so |n'| = 1 always, and the basis
///    evaluated at the current n (the linearisation point).
///  - Points (3 doubles, metres, world frame) and room centres are plain Euclidean blocks.
///
/// Jacobian convention (as in VINS-Mono's local parameterizations). Every factor writes its
/// Jacobian with respect to the *tangent* coordinates of a manifold block into the first
/// TangentSize() columns of the ambient Jacobian that Ceres asks for, and zeros into the
/// remaining AmbientSize() - TangentSize() columns. PlusJacobian() of both manifolds returns
/// [I; 0], so the product Ceres forms (ambient Jacobian x PlusJacobian) is exactly the tangent
/// Jacobian of the factor. Consequences: (1) a factor on these blocks is only correct together
/// with these manifolds (never on a block with another or no manifold); (2) numeric or automatic
/// differentiation through the ambient coordinates cannot be mixed in on the same blocks.
/// MinusJacobian() is [I 0] accordingly.

#include <ceres/manifold.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

#include "strux/geometry/plane.hpp"

namespace strux::slam {

/// Number of doubles of a pose block [tx ty tz qx qy qz qw].
constexpr int kPoseParams = 7;
/// Tangent size of a pose block [dt(3), dtheta(3)].
constexpr int kPoseTangent = 6;
/// Number of doubles of a plane block [nx ny nz d].
constexpr int kPlaneParams = 4;
/// Tangent size of a plane block [a, b, dd].
constexpr int kPlaneTangent = 3;

/// Pose block of T_camera_world (world -> camera): [t, q] with q = unit quaternion of the
/// rotation part (normalised here).
std::array<double, 7> PoseToParams(const Eigen::Isometry3d& T_camera_world);

/// T_camera_world from a pose block `params` (7 doubles; the quaternion is normalised, so it must
/// be non-zero).
Eigen::Isometry3d ParamsToPose(const double* params);

/// Plane block [nx ny nz d] of `plane` (the normal is normalised; it must be non-zero).
std::array<double, 4> PlaneToParams(const Plane& plane);

/// Plane from a plane block `params` (4 doubles; the normal is normalised, so it must be
/// non-zero).
Plane ParamsToPlane(const double* params);

/// An orthonormal basis (b1, b2) of the plane orthogonal to the unit vector `n`, as the columns
/// of a 3x2 matrix, with (b1, b2, n) right-handed.
///
/// Construction: b1 = normalize(a x n) with the fixed axis a = (1, 1, 1) / sqrt(3), except when
/// |n . a| > 0.9, where a = (1, -1, 0) / sqrt(2) is used instead; b2 = n x b1. Thus |a x n| >=
/// 0.43 always (never singular), and the basis is smooth (infinitely differentiable) on the
/// whole sphere except on the two circles |n . (1,1,1)/sqrt(3)| = 0.9, ~26 degrees around the
/// diagonals +-(1,1,1)/sqrt(3). Every normal orthogonal to a coordinate axis (floors, ceilings
/// and walls of any orientation for gravity along any axis, and all six +-x, +-y, +-z) is at
/// least 9 degrees away from the switch. No basis is continuous on the whole sphere (hairy-ball
/// theorem), but the switch never matters to the optimiser: Plus and the factors only use the
/// basis at one linearisation point.
Eigen::Matrix<double, 3, 2> TangentBasis(const Eigen::Vector3d& n);

/// Manifold of a pose block: ambient 7, tangent 6 (see the file comment).
/// Plus: R' = Exp(dtheta) R, t' = t + dt. Minus(y, x) = [t_y - t_x, Log(R_y R_x^T)] (exact
/// inverse of Plus for |dtheta| < pi). PlusJacobian = [I6; 0] (7x6, row-major) and
/// MinusJacobian = [I6 0] (6x7) by the Jacobian convention above.
class PoseManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return kPoseParams; }
  int TangentSize() const override { return kPoseTangent; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

/// Manifold of a plane block: ambient 4, tangent 3 (see the file comment).
/// Plus: n' = cos|v| n + sin|v| v / |v| with v = TangentBasis(n) [a b]^T (exact sphere
/// exponential), d' = d + dd. Minus(y, x) = [TangentBasis(n_x)^T v, d_y - d_x] with v the sphere
/// logarithm of n_y at n_x (exact inverse of Plus for |v| < pi). PlusJacobian = [I3; 0] (4x3),
/// MinusJacobian = [I3 0] (3x4).
class PlaneManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return kPlaneParams; }
  int TangentSize() const override { return kPlaneTangent; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

}  // namespace strux::slam
