/// \file peer_pcl.cpp
/// PCL peers. (1) The "extract several planes" tutorial recipe: organized cloud -> VoxelGrid ->
/// SACSegmentation (SACMODEL_PLANE, SAC_RANSAC) -> ExtractIndices (plane, then the rest) -> repeat
/// six times. (2) The organized recipe: IntegralImageNormalEstimation ->
/// OrganizedMultiPlaneSegmentation::segmentAndRefine (parameters of PCL's organized segmentation
/// demo). Only this file includes PCL.

#include <omp.h>
#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/features/integral_image_normal.h>
#include <pcl/filters/extract_indices.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/segmentation/organized_multi_plane_segmentation.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <limits>
#include <memory>
#include <sstream>

#include "bench/method.hpp"

namespace strux::bench {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

constexpr int kPlanes = 6;                    // planes extracted per frame (as for Open3D)
constexpr double kDistanceThresholdM = 0.02;  // RANSAC inlier distance (as for Open3D)
constexpr int kRansacIterations = 1000;       // as for Open3D

/// The organized cloud a PCL user gets from a depth image: NaN where the depth is invalid
/// (raw 0 or 65535), is_dense = false.
Cloud::Ptr OrganizedCloud(const DepthImage& depth, const PinholeCamera& cam) {
  auto cloud = std::make_shared<Cloud>(depth.width(), depth.height());
  cloud->is_dense = false;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inv_fx = static_cast<float>(1.0 / cam.fx), inv_fy = static_cast<float>(1.0 / cam.fy);
  const float cx = static_cast<float>(cam.cx), cy = static_cast<float>(cam.cy);
  const float inv_scale = static_cast<float>(1.0 / depth.depth_scale);
  for (int v = 0; v < depth.height(); ++v) {
    for (int u = 0; u < depth.width(); ++u) {
      const size_t i = static_cast<size_t>(v) * depth.width() + u;
      pcl::PointXYZ& p = (*cloud)[i];
      const uint16_t r = depth.raw.data[i];
      if (!DepthImage::IsValid(r)) {
        p.x = p.y = p.z = nan;
        continue;
      }
      const float z = r * inv_scale;
      p.x = (u - cx) * z * inv_fx;
      p.y = (v - cy) * z * inv_fy;
      p.z = z;
    }
  }
  return cloud;
}

std::vector<Eigen::Vector3d> Points(const Cloud& cloud) {
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(cloud.size());
  for (const auto& p : cloud) pts.emplace_back(p.x, p.y, p.z);
  return pts;
}

Eigen::Vector4d Coeffs(const pcl::ModelCoefficients& c) {
  return {c.values[0], c.values[1], c.values[2], c.values[3]};
}

class PclSacSegmentation final : public PlaneMethod {
 public:
  explicit PclSacSegmentation(double voxel_m) : voxel_m_(voxel_m) {}

  std::string Name() const override {
    std::ostringstream s;
    s << "PCL SACSegmentation x" << kPlanes << " (voxel " << voxel_m_ << " m)";
    return s.str();
  }
  std::string Family() const override { return "pcl"; }

  void Run(const DepthImage& depth, const PinholeCamera& camera) override {
    const Cloud::Ptr cloud = OrganizedCloud(depth, camera);
    auto rest = std::make_shared<Cloud>();
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setInputCloud(cloud);
    const float leaf = static_cast<float>(voxel_m_);
    grid.setLeafSize(leaf, leaf, leaf);
    grid.filter(*rest);
    input_points_ = rest->size();

    pcl::SACSegmentation<pcl::PointXYZ> seg;
    seg.setOptimizeCoefficients(true);
    seg.setModelType(pcl::SACMODEL_PLANE);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setMaxIterations(kRansacIterations);
    seg.setDistanceThreshold(kDistanceThresholdM);
    pcl::ExtractIndices<pcl::PointXYZ> extract;
    planes_.clear();
    for (int i = 0; i < kPlanes && rest->size() >= 3; ++i) {
      auto inliers = std::make_shared<pcl::PointIndices>();
      pcl::ModelCoefficients coeffs;
      seg.setInputCloud(rest);
      seg.segment(*inliers, coeffs);
      if (inliers->indices.size() < 3) break;
      auto plane_cloud = std::make_shared<Cloud>();
      auto remaining = std::make_shared<Cloud>();
      extract.setInputCloud(rest);
      extract.setIndices(inliers);
      extract.setNegative(false);
      extract.filter(*plane_cloud);
      extract.setNegative(true);
      extract.filter(*remaining);
      planes_.push_back({Coeffs(coeffs), plane_cloud});
      rest = remaining;
    }
  }

  MethodOutput Collect() const override {
    MethodOutput out;
    out.input_points = input_points_;
    for (const auto& [model, cloud] : planes_) {
      out.planes.push_back(CanonicalPlane(model, Points(*cloud)));
      out.planes.back().id = static_cast<int>(out.planes.size()) - 1;
    }
    return out;
  }

 private:
  double voxel_m_;
  size_t input_points_ = 0;
  std::vector<std::pair<Eigen::Vector4d, Cloud::Ptr>> planes_;
};

class PclOrganizedMultiPlane final : public PlaneMethod {
 public:
  std::string Name() const override { return "PCL OrganizedMultiPlaneSegmentation"; }
  std::string Family() const override { return "pcl"; }

  void Run(const DepthImage& depth, const PinholeCamera& camera) override {
    cloud_ = OrganizedCloud(depth, camera);
    auto normals = std::make_shared<pcl::PointCloud<pcl::Normal>>();
    pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setNormalEstimationMethod(ne.COVARIANCE_MATRIX);
    ne.setMaxDepthChangeFactor(0.02f);
    ne.setNormalSmoothingSize(20.0f);
    ne.setInputCloud(cloud_);
    ne.compute(*normals);

    pcl::OrganizedMultiPlaneSegmentation<pcl::PointXYZ, pcl::Normal, pcl::Label> mps;
    mps.setMinInliers(3000);  // 1 % of a 640x480 frame
    mps.setAngularThreshold(2.0 * M_PI / 180.0);
    mps.setDistanceThreshold(0.02);
    mps.setInputNormals(normals);
    mps.setInputCloud(cloud_);
    std::vector<pcl::PlanarRegion<pcl::PointXYZ>,
                Eigen::aligned_allocator<pcl::PlanarRegion<pcl::PointXYZ>>>
        regions;
    auto labels = std::make_shared<pcl::PointCloud<pcl::Label>>();
    std::vector<pcl::PointIndices> label_indices, boundary_indices;
    coefficients_.clear();
    inliers_.clear();
    mps.segmentAndRefine(regions, coefficients_, inliers_, labels, label_indices, boundary_indices);
  }

  MethodOutput Collect() const override {
    MethodOutput out;
    for (const auto& p : *cloud_) out.input_points += std::isfinite(p.z) ? 1 : 0;
    for (size_t k = 0; k < coefficients_.size() && k < inliers_.size(); ++k) {
      std::vector<Eigen::Vector3d> pts;
      std::vector<int32_t> pixels;
      for (int i : inliers_[k].indices) {
        const auto& p = (*cloud_)[static_cast<size_t>(i)];
        if (!std::isfinite(p.z)) continue;
        pts.emplace_back(p.x, p.y, p.z);
        pixels.push_back(i);
      }
      if (pts.size() < 3) continue;
      out.planes.push_back(CanonicalPlane(Coeffs(coefficients_[k]), pts, std::move(pixels)));
      out.planes.back().id = static_cast<int>(out.planes.size()) - 1;
    }
    return out;
  }

 private:
  Cloud::Ptr cloud_;
  std::vector<pcl::ModelCoefficients> coefficients_;
  std::vector<pcl::PointIndices> inliers_;
};

}  // namespace

MethodList MakePclMethods(const std::vector<double>& voxel_sizes_m) {
  omp_set_num_threads(1);  // PCL's OpenMP paths (none of the classes used here, but be safe)
  MethodList methods;
  for (double v : voxel_sizes_m) methods.push_back(std::make_unique<PclSacSegmentation>(v));
  methods.push_back(std::make_unique<PclOrganizedMultiPlane>());
  return methods;
}

}  // namespace strux::bench
