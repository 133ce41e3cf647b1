#pragma once
/// \file plane_refit.hpp
/// The one weighted plane refit of strux, shared by the organized detector, the RANSAC detector
/// and the semantic planes: the maximum-likelihood plane under the depth noise model (every
/// point weighted by 1 / sigma(z)^2), with robust reweighting passes (IRLS) that drop the points
/// beyond a multiple of sigma(z) from the previous pass's plane. The RMSE reported with the
/// plane is that of the unweighted inliers against the refitted plane.

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <optional>

#include "strux/geometry/depth_noise.hpp"
#include "strux/geometry/plane.hpp"

namespace strux {

/// Weighted point sums kept relative to `origin` (a point near the data, e.g. the unweighted
/// centroid) so that the covariance does not cancel catastrophically. All sums go through
/// PlaneStats.
struct CentredPlaneStats {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< Reference point, same frame as points.
  PlaneStats stats;                                  ///< Sums of the weighted (p - origin).

  /// Adds point `p` with weight `w` (> 0).
  void Add(const Eigen::Vector3d& p, double w) { stats.Add(p - origin, w); }
  /// Adds a set of points given by their mean and covariance (about that mean), with total
  /// weight `w` (for n points of equal weight w_i: w = n w_i). O(1). MomentSums adds many.
  void AddMoments(double w, const Eigen::Vector3d& mean, const Eigen::Matrix3d& cov);
  /// The weighted least-squares plane, normal toward the origin of the points' frame (the
  /// camera for camera-frame points); std::nullopt for no weight or fewer than 3 points' worth.
  std::optional<Plane> Fit() const {
    if (!(stats.count > 0.0)) return std::nullopt;
    const Eigen::Vector3d mean = stats.sum / stats.count;
    const Eigen::Matrix3d cov = stats.sum_outer / stats.count - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(cov);
    return Plane::FromPointNormal(mean + origin, es.eigenvectors().col(0))
        .OrientedToward(Eigen::Vector3d::Zero());
  }
};

/// The moments of many point sets (e.g. the cells of a region) summed before they enter a
/// CentredPlaneStats, in the six distinct entries of the symmetric outer sums: no 3x3 matrix per
/// set, for the thousands of cells a refit adds.
struct MomentSums {
  double w = 0.0;                    ///< Total weight.
  double s[3] = {0, 0, 0};           ///< Weighted sum of (mean - origin).
  double o[6] = {0, 0, 0, 0, 0, 0};  ///< xx, xy, xz, yy, yz, zz of the weighted outer sums.

  /// Adds a set of total weight `wc` with mean `mean[3]` and covariance `cov[6]` (packed as o).
  template <class T>
  void Add(double wc, const T* mean, const T* cov, const Eigen::Vector3d& origin) {
    const double m[3] = {mean[0] - origin.x(), mean[1] - origin.y(), mean[2] - origin.z()};
    w += wc;
    for (int a = 0; a < 3; ++a) s[a] += wc * m[a];
    static constexpr int kRow[6] = {0, 0, 0, 1, 1, 2}, kCol[6] = {0, 1, 2, 1, 2, 2};
    for (int e = 0; e < 6; ++e) o[e] += wc * (cov[e] + m[kRow[e]] * m[kCol[e]]);
  }
  /// Adds the sums to `sums` (whose origin the sets were added with).
  void AddTo(CentredPlaneStats& sums) const {
    sums.stats.count += w;
    sums.stats.sum += Eigen::Vector3d(s[0], s[1], s[2]);
    Eigen::Matrix3d outer;
    outer << o[0], o[1], o[2], o[1], o[3], o[4], o[2], o[4], o[5];
    sums.stats.sum_outer += outer;
  }
};

inline void CentredPlaneStats::AddMoments(double w, const Eigen::Vector3d& mean,
                                          const Eigen::Matrix3d& cov) {
  const double packed[6] = {cov(0, 0), cov(0, 1), cov(0, 2), cov(1, 1), cov(1, 2), cov(2, 2)};
  MomentSums m;
  m.Add(w, mean.data(), packed, origin);
  m.AddTo(*this);
}

/// RMS distance to `plane` of the points summarised by `stats` (from their moments), metres.
inline double RmsDistance(const PlaneStats& stats, const Plane& plane) {
  if (!(stats.count > 0.0)) return 0.0;
  const Eigen::Vector3d mean = stats.sum / stats.count;
  const Eigen::Matrix3d cov = stats.sum_outer / stats.count - mean * mean.transpose();
  const double off = plane.SignedDistance(mean);
  return std::sqrt(std::max(0.0, plane.normal.dot(cov * plane.normal) + off * off));
}

/// Options of RefitWeighted (each stage config exposes them under its own field names).
struct RefitOptions {
  int irls_passes = 1;            ///< Robust passes after the first weighted fit (0 = none).
  double cut_sigma_factor = 2.5;  ///< A robust pass drops points beyond this many sigma(z).
};

/// One pass of RefitWeighted: the plane of the previous pass and the cut that applies.
struct RefitPass {
  Plane plane;                    ///< Plane of the previous pass (the start plane in pass 0).
  double cut_sigma_factor = 0.0;  ///< +infinity in pass 0 (the start plane may be tilted).
  DepthNoiseModel noise;          ///< The sensor's noise model.

  /// 1 / sigma(z)^2 for point `p` (camera frame) within cut_sigma_factor * sigma(z) of `plane`,
  /// else 0 (leave the point out).
  double Weight(const Eigen::Vector3d& p) const {
    const double sigma = noise.Sigma(p.z());
    if (std::abs(plane.SignedDistance(p)) > cut_sigma_factor * sigma) return 0.0;
    return 1.0 / (sigma * sigma);
  }
  /// Whether a set of points at depth sigma `sigma_m` whose mean squared distance to `plane` is
  /// `mean_sq_dist_m2` passes the cut as a whole (cells of a planar region).
  bool Keeps(double mean_sq_dist_m2, double sigma_m) const {
    return mean_sq_dist_m2 <= cut_sigma_factor * cut_sigma_factor * sigma_m * sigma_m;
  }
};

/// The weighted refit. `add_points(const RefitPass& pass, CentredPlaneStats& sums)` adds every
/// point of the plane that the pass keeps, each with weight pass.Weight(p) (or groups of points
/// through AddMoments). `origin` is a point near the data (the unweighted centroid). Starts from
/// `start` (camera frame); a pass that keeps nothing ends the refit with the last good plane.
template <class AddPoints>
Plane RefitWeighted(const Plane& start, const Eigen::Vector3d& origin, const DepthNoiseModel& noise,
                    const RefitOptions& options, AddPoints&& add_points) {
  Plane plane = start;
  for (int pass = 0; pass <= options.irls_passes; ++pass) {
    const RefitPass p{
        plane, pass == 0 ? std::numeric_limits<double>::infinity() : options.cut_sigma_factor,
        noise};
    CentredPlaneStats sums;
    sums.origin = origin;
    add_points(p, sums);
    const auto fit = sums.Fit();
    if (!fit) break;
    plane = *fit;
  }
  return plane;
}

/// Sets `dp`'s plane to the refitted `plane` and its RMSE to that of its (unweighted) inliers
/// against it; inliers, stats, centroid and extent stay those of all points.
inline void ApplyRefit(DetectedPlane& dp, const Plane& plane) {
  dp.plane_cam = plane;
  dp.rmse_m = RmsDistance(dp.stats, plane);
}

}  // namespace strux
