/// \file odometry_open3d.cpp
/// Open3D RGB-D odometry peers: pipelines::odometry::ComputeRGBDOdometry with
/// RGBDOdometryJacobianFromHybridTerm (photometric + depth, Open3D's default) and
/// RGBDOdometryJacobianFromColorTerm (photometric, Steinbruecker et al.), the default
/// OdometryOption (iterations {20, 10, 5}, depth_diff_max 0.03 m) with depth_max set. A strux frame
/// becomes a geometry::RGBDImage at the edge the way RGBDImage::CreateFromColorAndDepth builds
/// one: float intensity in [0, 1] (weighted 0.299 R + 0.587 G + 0.114 B) and float depth in
/// metres, 0 where the raw depth is invalid (0 and 65535). Only this file (and peer_open3d.cpp)
/// includes Open3D.

#include <omp.h>
#include <open3d/camera/PinholeCameraIntrinsic.h>
#include <open3d/geometry/Image.h>
#include <open3d/geometry/RGBDImage.h>
#include <open3d/pipelines/odometry/Odometry.h>
#include <open3d/utility/Logging.h>

#include <cstdlib>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

#include "bench/odometry_bench.hpp"

namespace strux::bench {
namespace {

namespace o3d = open3d;

/// The frame as Open3D's odometry input, or null when it has no colour.
std::unique_ptr<o3d::geometry::RGBDImage> ToRgbdImage(const RgbdFrame& frame) {
  if (frame.color.empty()) return nullptr;
  auto rgbd = std::make_unique<o3d::geometry::RGBDImage>();
  const int w = frame.depth.width(), h = frame.depth.height();
  rgbd->depth_.Prepare(w, h, 1, 4);
  float* depth = reinterpret_cast<float*>(rgbd->depth_.data_.data());
  const float inv_scale = static_cast<float>(1.0 / frame.depth.depth_scale);
  for (size_t i = 0; i < frame.depth.raw.data.size(); ++i) {
    const uint16_t r = frame.depth.raw.data[i];
    depth[i] = DepthImage::IsValid(r) ? static_cast<float>(r) * inv_scale : 0.0f;
  }
  rgbd->color_.Prepare(frame.color.width, frame.color.height, 1, 4);
  float* intensity = reinterpret_cast<float*>(rgbd->color_.data_.data());
  const uint8_t* rgb = frame.color.data.data();
  for (size_t i = 0; i < frame.color.pixels(); ++i, rgb += 3) {
    intensity[i] = (0.2990f * rgb[0] + 0.5870f * rgb[1] + 0.1140f * rgb[2]) / 255.0f;
  }
  return rgbd;
}

class Open3dOdometry final : public OdometryMethod {
 public:
  Open3dOdometry(std::string name, std::string description, const PinholeCamera& camera,
                 double max_depth_m,
                 std::unique_ptr<o3d::pipelines::odometry::RGBDOdometryJacobian> jacobian)
      : name_(std::move(name)),
        description_(std::move(description)),
        intrinsic_(camera.width, camera.height, camera.fx, camera.fy, camera.cx, camera.cy),
        jacobian_(std::move(jacobian)) {
    option_.depth_max_ = max_depth_m;
  }

  std::string Name() const override { return name_; }
  std::string Description() const override { return description_; }

  void Start(const RgbdFrame& frame) override { previous_ = ToRgbdImage(frame); }

  std::optional<Eigen::Isometry3d> Track(const RgbdFrame& frame) override {
    std::unique_ptr<o3d::geometry::RGBDImage> current = ToRgbdImage(frame);
    std::unique_ptr<o3d::geometry::RGBDImage> previous = std::move(previous_);
    if (!current || !previous) {
      previous_ = std::move(current);
      return std::nullopt;
    }
    // source = current, target = previous: the result maps current-camera points into the
    // previous camera.
    bool ok = false;
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    try {
      std::tie(ok, T, std::ignore) = o3d::pipelines::odometry::ComputeRGBDOdometry(
          *current, *previous, intrinsic_, Eigen::Matrix4d::Identity(), *jacobian_, option_);
    } catch (const std::runtime_error& e) {  // Open3D's LogError throws
      if (!warned_) std::cerr << "strux-bench: " << name_ << ": " << e.what() << "\n";
      warned_ = true;
      ok = false;
    }
    previous_ = std::move(current);
    if (!ok) return std::nullopt;
    Eigen::Isometry3d T_previous_current(T);
    return T_previous_current;
  }

 private:
  std::string name_;
  std::string description_;
  o3d::camera::PinholeCameraIntrinsic intrinsic_;
  std::unique_ptr<o3d::pipelines::odometry::RGBDOdometryJacobian> jacobian_;
  o3d::pipelines::odometry::OdometryOption option_;
  bool warned_ = false;
  std::unique_ptr<o3d::geometry::RGBDImage> previous_;
};

}  // namespace

OdometryMethodList MakeOpen3dOdometryMethods(const PinholeCamera& camera, double max_depth_m) {
  // One thread. Open3D 0.16's odometry loops ask for num_threads(utility::EstimateMaxThreads()),
  // which is the number of physical cores unless OMP_NUM_THREADS or OMP_DYNAMIC is set, and only
  // then omp_get_max_threads(): omp_set_num_threads alone leaves a second thread spinning on the
  // pinned core. With the variable set (to anything), omp_set_num_threads(1) applies.
  setenv("OMP_NUM_THREADS", "1", /*overwrite=*/0);
  omp_set_num_threads(1);
  // A failed frame is counted by the bench; Open3D's per-frame warnings would flood stderr.
  o3d::utility::SetVerbosityLevel(o3d::utility::VerbosityLevel::Error);
  using o3d::pipelines::odometry::RGBDOdometryJacobianFromColorTerm;
  using o3d::pipelines::odometry::RGBDOdometryJacobianFromHybridTerm;
  OdometryMethodList methods;
  methods.push_back(std::make_unique<Open3dOdometry>(
      "open3d-hybrid", "ComputeRGBDOdometry, RGBDOdometryJacobianFromHybridTerm (defaults)", camera,
      max_depth_m, std::make_unique<RGBDOdometryJacobianFromHybridTerm>()));
  methods.push_back(std::make_unique<Open3dOdometry>(
      "open3d-color", "ComputeRGBDOdometry, RGBDOdometryJacobianFromColorTerm (defaults)", camera,
      max_depth_m, std::make_unique<RGBDOdometryJacobianFromColorTerm>()));
  return methods;
}

}  // namespace strux::bench
