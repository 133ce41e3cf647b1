#pragma once
/// \file rigid_ransac.hpp
/// Camera pose from 3D-3D correspondences (map points in the world, keypoints with depth in the
/// camera) by RANSAC over minimal sets of three, with Eigen's Umeyama (Horn) alignment as the
/// solver. RGB-D makes the 3D-3D problem available where a monocular system needs PnP; the
/// result is then refined on reprojection and depth residuals by the optimiser.

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <vector>

namespace strux::slam {

/// Settings of EstimateRigidRansac.
struct RigidRansacConfig {
  int iterations = 200;        ///< Minimal-set hypotheses.
  double inlier_sigmas = 3.0;  ///< Inlier: 3D residual below this many sigmas of the pair.
  int min_inliers = 20;        ///< Fewer inliers: no pose.
  uint64_t seed = 7;           ///< Seed of the sampler (strux's Rng).

  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("iterations", self.iterations);
    v("inlier_sigmas", self.inlier_sigmas);
    v("min_inliers", self.min_inliers);
    v("seed", self.seed);
  }
};

/// A RANSAC pose with its inliers.
struct RigidRansacResult {
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();  ///< Camera to world.
  std::vector<bool> inlier;                                          ///< Per correspondence.
  int inliers = 0;  ///< Count of true entries in `inlier`.
};

/// Estimates T_world_camera with p_world[i] ~ T_world_camera * p_cam[i]; `sigma_m[i]` is the 3D
/// uncertainty of pair i (metres, > 0; the depth noise at the keypoint). The best hypothesis is
/// refitted on all its inliers. std::nullopt with fewer than min_inliers inliers or fewer than
/// three pairs. Preconditions: the three vectors have the same size.
std::optional<RigidRansacResult> EstimateRigidRansac(const std::vector<Eigen::Vector3d>& p_world,
                                                     const std::vector<Eigen::Vector3d>& p_cam,
                                                     const std::vector<double>& sigma_m,
                                                     const RigidRansacConfig& config);

}  // namespace strux::slam
