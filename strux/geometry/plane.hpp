#pragma once
/// \file plane.hpp
/// Planes and their running statistics.
///
/// Canonical plane form (used everywhere in strux): a unit normal n and an offset d with
///   n . p + d = 0   for points p on the plane,
/// expressed in the frame named by the variable (`plane_cam`, `plane_world`). In a camera frame
/// (x right, y down, z forward) the normal points toward the camera, so d > 0 is the distance
/// from the camera centre to the plane. A transformed plane keeps its normal on the same side of
/// the surface (the free-space side seen by the camera), so in the world frame d may be negative.

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

namespace strux {

/// An infinite plane n . p + d = 0 with |n| = 1.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< Unit normal.
  double d = 0.0;                                     ///< Offset, metres.

  /// Signed distance of point `p` (same frame as the plane) in metres; > 0 on the normal's side.
  double SignedDistance(const Eigen::Vector3d& p) const { return normal.dot(p) + d; }

  /// Plane through `point` with normal `n` (need not be unit; must be non-zero).
  static Plane FromPointNormal(const Eigen::Vector3d& point, const Eigen::Vector3d& n) {
    const Eigen::Vector3d nu = n.normalized();
    return {nu, -nu.dot(point)};
  }

  /// The same plane with the normal flipped so that `viewpoint` lies on its positive side
  /// (for a camera-frame plane and the camera origin this gives the canonical d >= 0).
  Plane OrientedToward(const Eigen::Vector3d& viewpoint) const {
    return SignedDistance(viewpoint) >= 0.0 ? *this : Plane{-normal, -d};
  }

  /// This plane (given in frame a) expressed in frame b, for the rigid transform T_b_a.
  /// The normal stays on the same physical side of the surface.
  Plane Transformed(const Eigen::Isometry3d& T_b_a) const {
    const Eigen::Vector3d n_b = T_b_a.linear() * normal;
    return {n_b, d - n_b.dot(T_b_a.translation())};
  }

  /// Angle between the two normals in degrees, in [0, 180].
  double AngleDeg(const Plane& other) const {
    const double c = std::clamp(normal.dot(other.normal), -1.0, 1.0);
    return std::acos(c) * 180.0 / M_PI;
  }
};

/// Least-squares plane fit result from PlaneStats::Fit.
struct PlaneFit {
  Plane plane;                   ///< Fitted plane, normal toward the origin of the frame.
  Eigen::Vector3d centroid;      ///< Mean of the points, metres.
  double mse_m2 = 0.0;           ///< Mean squared point-to-plane distance, m^2.
  Eigen::Vector3d eigenvalues;   ///< Covariance eigenvalues, ascending, m^2.
  Eigen::Matrix3d eigenvectors;  ///< Matching eigenvectors as columns (col 0 = normal).
};

/// Running sums of 3D points (CAPE-style), so that merging two sets is O(1).
/// Sums are kept relative to nothing (raw); double precision is ample for indoor ranges.
struct PlaneStats {
  double count = 0.0;                                   ///< Number (or total weight) of points.
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();        ///< Sum of w p.
  Eigen::Matrix3d sum_outer = Eigen::Matrix3d::Zero();  ///< Sum of w p p^T.

  /// Adds point `p` with weight `w` (> 0).
  void Add(const Eigen::Vector3d& p, double w = 1.0) {
    count += w;
    sum += w * p;
    sum_outer.noalias() += w * p * p.transpose();
  }
  /// Adds all points of `other` (O(1)).
  void Merge(const PlaneStats& other) {
    count += other.count;
    sum += other.sum;
    sum_outer += other.sum_outer;
  }
  /// Removes points previously added via `other` (O(1)).
  void Subtract(const PlaneStats& other) {
    count -= other.count;
    sum -= other.sum;
    sum_outer -= other.sum_outer;
  }
  /// The same points moved by the rigid transform T_b_a (sums given in frame a, result in b).
  PlaneStats Transformed(const Eigen::Isometry3d& T_b_a) const {
    const Eigen::Matrix3d R = T_b_a.linear();
    const Eigen::Vector3d t = T_b_a.translation();
    const Eigen::Vector3d Rs = R * sum;
    PlaneStats out;
    out.count = count;
    out.sum = Rs + count * t;
    out.sum_outer = R * sum_outer * R.transpose() + Rs * t.transpose() + t * Rs.transpose() +
                    count * t * t.transpose();
    return out;
  }
  /// Least-squares plane (smallest eigenvector of the covariance); std::nullopt for fewer than
  /// three points. The normal is oriented toward the frame origin (camera: canonical d >= 0).
  std::optional<PlaneFit> Fit() const {
    if (count < 3.0) return std::nullopt;
    const Eigen::Vector3d mean = sum / count;
    Eigen::Matrix3d cov = sum_outer / count - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(cov);
    PlaneFit fit;
    fit.centroid = mean;
    fit.eigenvalues = es.eigenvalues().cwiseMax(0.0);
    fit.eigenvectors = es.eigenvectors();
    fit.mse_m2 = fit.eigenvalues(0);
    fit.plane = Plane::FromPointNormal(mean, es.eigenvectors().col(0))
                    .OrientedToward(Eigen::Vector3d::Zero());
    return fit;
  }
};

/// A plane found in one frame, with its support. Produced by the detection stage.
struct DetectedPlane {
  int id = 0;                          ///< Index within the frame's result.
  Plane plane_cam;                     ///< Canonical plane in the camera frame (d > 0).
  std::vector<int32_t> inlier_pixels;  ///< Row-major pixel indices (v * width + u) of inliers.
  Eigen::Vector3d centroid_cam = Eigen::Vector3d::Zero();  ///< Inlier centroid, metres.
  double rmse_m = 0.0;  ///< RMS point-to-plane distance of the inliers, metres.
  Eigen::Vector2d extent_m = Eigen::Vector2d::Zero();  ///< Major/minor side lengths, metres
                                                       ///< (sqrt(12 lambda), uniform-rectangle).
  PlaneStats stats;  ///< Running sums of the inlier points (camera frame).
};

/// Builds a DetectedPlane from the running sums of its inliers: least-squares plane, centroid,
/// RMSE and extent. std::nullopt when `stats` holds fewer than three points.
inline std::optional<DetectedPlane> DetectedPlaneFromStats(const PlaneStats& stats,
                                                           std::vector<int32_t> inlier_pixels) {
  const auto fit = stats.Fit();
  if (!fit) return std::nullopt;
  DetectedPlane dp;
  dp.plane_cam = fit->plane;
  dp.centroid_cam = fit->centroid;
  dp.rmse_m = std::sqrt(fit->mse_m2);
  dp.extent_m = {std::sqrt(12.0 * fit->eigenvalues(2)), std::sqrt(12.0 * fit->eigenvalues(1))};
  dp.stats = stats;
  dp.inlier_pixels = std::move(inlier_pixels);
  return dp;
}

}  // namespace strux
