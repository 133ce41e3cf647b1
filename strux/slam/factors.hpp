#pragma once
/// \file factors.hpp
/// Ceres cost functions of the SLAM: RGB-D point observations, plane observations, points on
/// planes, structural priors between planes, room centres and relative poses (pose graph).
///
/// Blocks and Jacobians follow manifolds.hpp: poses are 7-double blocks of T_camera_world on
/// PoseManifold, planes are 4-double blocks of plane_world on PlaneManifold, points and room
/// centres are 3-double Euclidean world-frame blocks (metres). Each factor writes the analytic
/// Jacobian with respect to a manifold block's *tangent* coordinates into the first
/// TangentSize() columns and zeros into the rest, so each factor must be used with those
/// manifolds. Every residual is whitened (divided by its sigma or multiplied by a square-root
/// information), so a residual's squared norm is a chi-square variable for Gaussian noise.
/// Constructors throw std::invalid_argument on non-positive or non-finite sigmas.

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "strux/geometry/camera.hpp"
#include "strux/geometry/plane.hpp"
#include "strux/slam/manifolds.hpp"

namespace strux::slam {

/// Square-root information diag(1/sigma_normal_rad, 1/sigma_normal_rad, 1/sigma_offset_m) of a
/// plane observation (two normal-angle components in radians, the offset in metres). Throws
/// std::invalid_argument unless both sigmas are finite and > 0.
Eigen::Matrix3d PlaneSqrtInformation(double sigma_normal_rad, double sigma_offset_m);

/// RGB-D observation of a map point: blocks (pose_cw[7], point_world[3]).
/// p_c = R_cw p_w + t_cw; residual r = [(fx x/z + cx - u) / sigma_px, (fy y/z + cy - v) /
/// sigma_px, (z - depth_m) / sigma_depth_m]. With depth_m <= 0 the observation is monocular:
/// the third residual and its Jacobian rows are 0. Evaluate returns false when z < 1e-3 m (the
/// point is behind or at the camera). Uses the camera's own fx, fy (fy may be negative).
class RgbdPointFactor final : public ceres::SizedCostFunction<3, 7, 3> {
 public:
  /// `uv` pixel (pixels), `depth_m` measured depth along the optical axis (metres, <= 0 for
  /// none), `sigma_px` pixel noise (pixels, > 0), `sigma_depth_m` depth noise (metres, > 0; only
  /// checked when depth_m > 0).
  RgbdPointFactor(const Eigen::Vector2d& uv, double depth_m, const PinholeCamera& camera,
                  double sigma_px, double sigma_depth_m);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::Vector2d uv_;
  double depth_m_;
  PinholeCamera camera_;
  double inv_sigma_px_;
  double inv_sigma_depth_;
};

/// Observation of a plane landmark in one camera: blocks (pose_cw[7], plane_world[4]).
/// Predicted n_c = R_cw n_w, d_c = d_w - n_c . t_cw; r = S [B^T n_c ; d_c - d_obs] with B =
/// TangentBasis(n_obs) of the observed camera-frame normal (fixed at construction) and S the
/// 3x3 square-root information. Note: n_c = -n_obs also zeroes the normal part, so the plane must
/// be initialised on the observed side (as data association does).
class PlaneObservationFactor final : public ceres::SizedCostFunction<3, 7, 4> {
 public:
  /// `plane_cam` observed canonical plane in the camera frame (normal normalised here),
  /// `sqrt_information` upper-triangular S (e.g. PlaneSqrtInformation), units 1/rad, 1/m.
  PlaneObservationFactor(const Plane& plane_cam, const Eigen::Matrix3d& sqrt_information);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::Vector3d n_obs_;
  double d_obs_;
  Eigen::Matrix<double, 3, 2> basis_obs_;
  Eigen::Matrix3d sqrt_information_;
};

/// A map point lying on a plane: blocks (point_world[3], plane_world[4]);
/// r = (n . p + d) / sigma_m (signed point-to-plane distance, metres).
class PointOnPlaneFactor final : public ceres::SizedCostFunction<1, 3, 4> {
 public:
  /// `sigma_m` distance noise (metres, > 0).
  explicit PointOnPlaneFactor(double sigma_m);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  double inv_sigma_;
};

/// Prior that a plane's normal points along a world direction (the floor's normal along up):
/// block (plane_world[4]); r = TangentBasis(direction)^T n / sigma_rad (2 residuals, ~ the
/// angle components in radians; zero also at n = -direction, so initialise on the right side).
class PlaneNormalPriorFactor final : public ceres::SizedCostFunction<2, 4> {
 public:
  /// `direction_world` (normalised here, non-zero), `sigma_rad` angle noise (radians, > 0).
  PlaneNormalPriorFactor(const Eigen::Vector3d& direction_world, double sigma_rad);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::Matrix<double, 3, 2> basis_;
  double inv_sigma_;
};

/// Prior that a plane's normal is horizontal (a wall): block (plane_world[4]);
/// r = n . up / sigma_rad, `up` the world up direction.
class HorizontalNormalFactor final : public ceres::SizedCostFunction<1, 4> {
 public:
  /// `up_world` (normalised here, non-zero), `sigma_rad` angle noise (radians, > 0).
  HorizontalNormalFactor(const Eigen::Vector3d& up_world, double sigma_rad);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::Vector3d up_;
  double inv_sigma_;
};

/// Two perpendicular planes (a wall and the floor, two walls of a room): blocks (plane_a[4],
/// plane_b[4]); r = n_a . n_b / sigma_rad.
class PerpendicularPlanesFactor final : public ceres::SizedCostFunction<1, 4, 4> {
 public:
  /// `sigma_rad` angle noise (radians, > 0).
  explicit PerpendicularPlanesFactor(double sigma_rad);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  double inv_sigma_;
};

/// Two parallel planes: blocks (plane_a[4], plane_b[4]); r = (n_a - s n_b) / sigma_rad with
/// s = -1 when `opposite` (two facing walls of a room, normals pointing into the room) and +1
/// otherwise.
class ParallelPlanesFactor final : public ceres::SizedCostFunction<3, 4, 4> {
 public:
  /// `opposite` normals anti-parallel; `sigma_rad` angle noise (radians, > 0).
  ParallelPlanesFactor(bool opposite, double sigma_rad);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  double sign_;
  double inv_sigma_;
};

/// A room centre equidistant from two facing walls whose normals point into the room: blocks
/// (centre_world[3], wall_a[4], wall_b[4]); r = ((n_a . c + d_a) - (n_b . c + d_b)) / sigma_m.
class RoomCentreFactor final : public ceres::SizedCostFunction<1, 3, 4, 4> {
 public:
  /// `sigma_m` noise of the distance difference (metres, > 0).
  explicit RoomCentreFactor(double sigma_m);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  double inv_sigma_;
};

/// Pose-graph edge: blocks (pose_a_cw[7], pose_b_cw[7]). The measurement T_a_b is camera b's
/// pose in camera a's frame (T_a_cw * T_b_cw^-1). With E = T_a_b_meas^-1 * T_a_cw * T_b_cw^-1,
/// r = S [t_E (metres); Log(R_E) (radians)], S the 6x6 square-root information.
class RelativePoseFactor final : public ceres::SizedCostFunction<6, 7, 7> {
 public:
  /// `T_a_b` measured relative pose, `sqrt_information` S (any invertible 6x6, usually upper
  /// triangular), units 1/m for the first three, 1/rad for the last three components.
  RelativePoseFactor(const Eigen::Isometry3d& T_a_b,
                     const Eigen::Matrix<double, 6, 6>& sqrt_information);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::Matrix3d R_meas_;
  Eigen::Vector3d t_meas_;
  Eigen::Matrix<double, 6, 6> sqrt_information_;
};

}  // namespace strux::slam
