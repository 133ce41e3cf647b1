#pragma once
/// \file method.hpp
/// The interface every plane-extraction method in strux-bench implements (strux's estimator and
/// the peers: Open3D, PCL, OpenCV rgbd). Each peer lives in its own target so that its headers
/// (PCL, Open3D, opencv2/rgbd) never reach any other translation unit.

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "strux/geometry/camera.hpp"
#include "strux/geometry/image.hpp"
#include "strux/geometry/plane.hpp"

namespace strux::bench {

/// Planes of one frame in strux's canonical form, converted from a method's native output.
struct MethodOutput {
  std::vector<DetectedPlane> planes;  ///< Canonical camera-frame planes (d > 0), stats filled.
  size_t input_points = 0;            ///< Points the method worked on (valid pixels or voxels).
};

/// One plane-extraction method, used as its users would use it. The factories below also limit
/// their library to one thread (OpenMP, OpenCV's pool): the bench measures one core.
class PlaneMethod {
 public:
  virtual ~PlaneMethod() = default;
  /// Row label, e.g. "Open3D SegmentPlane x6 (voxel 0.02 m)".
  virtual std::string Name() const = 0;
  /// Peer family for --peers selection: "strux", "open3d", "pcl" or "opencv".
  virtual std::string Family() const = 0;
  /// Runs the method on a raw depth image (the timed part): its own conversion from the raw depth
  /// (0 and 65535 invalid) to its point representation, then all its steps to its final planes.
  /// Keeps the native result for Collect(). Precondition: depth matches camera's size.
  virtual void Run(const DepthImage& depth, const PinholeCamera& camera) = 0;
  /// Converts the last Run()'s native planes to canonical strux planes (not timed).
  virtual MethodOutput Collect() const = 0;
};

using MethodList = std::vector<std::unique_ptr<PlaneMethod>>;

/// Builds a canonical DetectedPlane from plane coefficients a x + b y + c z + d = 0 (any scale
/// and sign, camera frame, metres) and its inlier points (camera frame). The plane is normalised
/// and oriented toward the camera; centroid, stats, RMSE and extent come from the inliers.
inline DetectedPlane CanonicalPlane(const Eigen::Vector4d& coeffs,
                                    const std::vector<Eigen::Vector3d>& inliers_cam,
                                    std::vector<int32_t> inlier_pixels = {}) {
  DetectedPlane dp;
  const double norm = coeffs.head<3>().norm();
  dp.plane_cam.normal = coeffs.head<3>() / norm;
  dp.plane_cam.d = coeffs(3) / norm;
  dp.plane_cam = dp.plane_cam.OrientedToward(Eigen::Vector3d::Zero());
  for (const auto& p : inliers_cam) dp.stats.Add(p);
  if (const auto fit = dp.stats.Fit()) {
    dp.centroid_cam = fit->centroid;
    dp.extent_m = {std::sqrt(12.0 * fit->eigenvalues(2)), std::sqrt(12.0 * fit->eigenvalues(1))};
    double sq = 0.0;
    for (const auto& p : inliers_cam) sq += std::pow(dp.plane_cam.SignedDistance(p), 2);
    dp.rmse_m = std::sqrt(sq / static_cast<double>(inliers_cam.size()));
  }
  dp.inlier_pixels = std::move(inlier_pixels);
  return dp;
}

/// strux's PlaneDetector, Method::kOrganized (default) and Method::kRansac.
MethodList MakeStruxMethods();
#ifdef STRUX_BENCH_WITH_OPEN3D
/// Open3D PointCloud::CreateFromDepthImage + VoxelDownSample + SegmentPlane x6, one per voxel size.
MethodList MakeOpen3dMethods(const std::vector<double>& voxel_sizes_m);
#endif
#ifdef STRUX_BENCH_WITH_PCL
/// PCL VoxelGrid + SACSegmentation/ExtractIndices x6 per voxel size, and
/// IntegralImageNormalEstimation + OrganizedMultiPlaneSegmentation.
MethodList MakePclMethods(const std::vector<double>& voxel_sizes_m);
#endif
#ifdef STRUX_BENCH_WITH_OPENCV_RGBD
/// OpenCV contrib cv::rgbd::depthTo3d + cv::rgbd::RgbdPlane (default method and parameters).
MethodList MakeOpencvMethods();
#endif

}  // namespace strux::bench
