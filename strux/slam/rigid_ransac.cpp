#include "strux/slam/rigid_ransac.hpp"

#include <Eigen/Geometry>

#include "strux/geometry/random.hpp"

namespace strux::slam {
namespace {

/// Rigid fit of the selected pairs (dst = T * src); std::nullopt for a degenerate set.
std::optional<Eigen::Isometry3d> FitRigid(const std::vector<Eigen::Vector3d>& dst,
                                          const std::vector<Eigen::Vector3d>& src,
                                          const std::vector<int>& pick) {
  Eigen::Matrix3Xd a(3, pick.size()), b(3, pick.size());
  for (size_t k = 0; k < pick.size(); ++k) {
    a.col(static_cast<Eigen::Index>(k)) = src[static_cast<size_t>(pick[k])];
    b.col(static_cast<Eigen::Index>(k)) = dst[static_cast<size_t>(pick[k])];
  }
  const Eigen::Matrix4d T = Eigen::umeyama(a, b, false);
  if (!T.allFinite()) return std::nullopt;
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = T.topLeftCorner<3, 3>();
  out.translation() = T.topRightCorner<3, 1>();
  return out;
}

/// True when the three sampled camera points span a triangle (not collinear, not coincident).
bool WellSpread(const std::vector<Eigen::Vector3d>& p, int i, int j, int k) {
  const Eigen::Vector3d e1 = p[static_cast<size_t>(j)] - p[static_cast<size_t>(i)];
  const Eigen::Vector3d e2 = p[static_cast<size_t>(k)] - p[static_cast<size_t>(i)];
  return e1.cross(e2).norm() > 1e-3;  // twice the area > 10 cm x 1 cm
}

int CountInliers(const std::vector<Eigen::Vector3d>& p_world,
                 const std::vector<Eigen::Vector3d>& p_cam, const std::vector<double>& sigma_m,
                 const Eigen::Isometry3d& T, double sigmas, std::vector<bool>* inlier) {
  int n = 0;
  for (size_t i = 0; i < p_world.size(); ++i) {
    const bool in = (T * p_cam[i] - p_world[i]).norm() < sigmas * sigma_m[i];
    if (inlier) (*inlier)[i] = in;
    n += in;
  }
  return n;
}

}  // namespace

std::optional<RigidRansacResult> EstimateRigidRansac(const std::vector<Eigen::Vector3d>& p_world,
                                                     const std::vector<Eigen::Vector3d>& p_cam,
                                                     const std::vector<double>& sigma_m,
                                                     const RigidRansacConfig& config) {
  const int n = static_cast<int>(p_world.size());
  if (n < 3 || static_cast<int>(p_cam.size()) != n || static_cast<int>(sigma_m.size()) != n)
    return std::nullopt;
  Rng rng(config.seed);
  int best_count = -1;
  Eigen::Isometry3d best = Eigen::Isometry3d::Identity();
  for (int it = 0; it < config.iterations; ++it) {
    const int i = static_cast<int>(rng.Below(static_cast<uint32_t>(n)));
    const int j = static_cast<int>(rng.Below(static_cast<uint32_t>(n)));
    const int k = static_cast<int>(rng.Below(static_cast<uint32_t>(n)));
    if (i == j || j == k || i == k || !WellSpread(p_cam, i, j, k)) continue;
    const auto T = FitRigid(p_world, p_cam, {i, j, k});
    if (!T) continue;
    const int count = CountInliers(p_world, p_cam, sigma_m, *T, config.inlier_sigmas, nullptr);
    if (count > best_count) {
      best_count = count;
      best = *T;
    }
  }
  if (best_count < std::max(3, config.min_inliers)) return std::nullopt;
  RigidRansacResult result;
  result.inlier.assign(static_cast<size_t>(n), false);
  CountInliers(p_world, p_cam, sigma_m, best, config.inlier_sigmas, &result.inlier);
  std::vector<int> pick;
  for (int i = 0; i < n; ++i)
    if (result.inlier[static_cast<size_t>(i)]) pick.push_back(i);
  if (const auto refit = FitRigid(p_world, p_cam, pick)) result.T_world_camera = *refit;
  result.inliers = CountInliers(p_world, p_cam, sigma_m, result.T_world_camera,
                                config.inlier_sigmas, &result.inlier);
  if (result.inliers < std::max(3, config.min_inliers)) return std::nullopt;
  return result;
}

}  // namespace strux::slam
