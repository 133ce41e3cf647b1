/// \file peer_open3d.cpp
/// Open3D peer: the tutorial recipe for several planes. Depth image -> CreateFromDepthImage ->
/// VoxelDownSample -> SegmentPlane (RANSAC) -> remove the inliers (SelectByIndex) -> repeat, six
/// times. Only this file includes Open3D.

#include <omp.h>
#include <open3d/camera/PinholeCameraIntrinsic.h>
#include <open3d/geometry/Image.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/utility/Random.h>

#include <cstring>
#include <memory>
#include <sstream>

#include "bench/method.hpp"

namespace strux::bench {
namespace {

/// Knobs shared by the iterated-RANSAC peers (same values for PCL, see peer_pcl.cpp).
constexpr int kPlanes = 6;                    // planes extracted per frame
constexpr double kDistanceThresholdM = 0.02;  // RANSAC inlier distance
constexpr int kRansacIterations = 1000;       // Open3D tutorial value
constexpr double kMaxDepthM = 10.0;           // depth_trunc: drops 65535 (65.5 m or 13.1 m)

class Open3dSegmentPlane final : public PlaneMethod {
 public:
  explicit Open3dSegmentPlane(double voxel_m) : voxel_m_(voxel_m) {}

  std::string Name() const override {
    std::ostringstream s;
    s << "Open3D SegmentPlane x" << kPlanes << " (voxel " << voxel_m_ << " m)";
    return s.str();
  }
  std::string Family() const override { return "open3d"; }

  void Run(const DepthImage& depth, const PinholeCamera& camera) override {
    open3d::geometry::Image image;
    image.Prepare(depth.width(), depth.height(), 1, 2);
    std::memcpy(image.data_.data(), depth.raw.data.data(), depth.raw.data.size() * 2);
    const open3d::camera::PinholeCameraIntrinsic intrinsic(camera.width, camera.height, camera.fx,
                                                           camera.fy, camera.cx, camera.cy);
    auto cloud = open3d::geometry::PointCloud::CreateFromDepthImage(
        image, intrinsic, Eigen::Matrix4d::Identity(), depth.depth_scale, kMaxDepthM);
    auto rest = cloud->VoxelDownSample(voxel_m_);
    input_points_ = rest->points_.size();
    planes_.clear();
    for (int i = 0; i < kPlanes && rest->points_.size() >= 3; ++i) {
      auto [model, inliers] = rest->SegmentPlane(kDistanceThresholdM, 3, kRansacIterations);
      if (inliers.size() < 3) break;
      planes_.push_back({model, rest->SelectByIndex(inliers)});
      rest = rest->SelectByIndex(inliers, /*invert=*/true);
    }
  }

  MethodOutput Collect() const override {
    MethodOutput out;
    out.input_points = input_points_;
    for (const auto& [model, cloud] : planes_) {
      out.planes.push_back(CanonicalPlane(model, cloud->points_));
      out.planes.back().id = static_cast<int>(out.planes.size()) - 1;
    }
    return out;
  }

 private:
  double voxel_m_;
  size_t input_points_ = 0;
  std::vector<std::pair<Eigen::Vector4d, std::shared_ptr<open3d::geometry::PointCloud>>> planes_;
};

}  // namespace

MethodList MakeOpen3dMethods(const std::vector<double>& voxel_sizes_m) {
  omp_set_num_threads(1);            // SegmentPlane / VoxelDownSample use OpenMP
  open3d::utility::random::Seed(1);  // reproducible RANSAC samples
  MethodList methods;
  for (double v : voxel_sizes_m) methods.push_back(std::make_unique<Open3dSegmentPlane>(v));
  return methods;
}

}  // namespace strux::bench
