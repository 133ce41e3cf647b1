/// \file peer_strux.cpp
/// strux's own estimator as a bench method: strux::detection::PlaneDetector on the raw depth
/// image, Method::kOrganized (default) and Method::kRansac (the paper's).

#include <memory>
#include <optional>

#include "bench/method.hpp"
#include "strux/detection/plane_detector.hpp"

namespace strux::bench {
namespace {

class StruxPlaneDetector final : public PlaneMethod {
 public:
  explicit StruxPlaneDetector(detection::Method method) : method_(method) {
    detection::PlaneDetectorConfig cfg;
    cfg.method = method;
    detector_.emplace(cfg);
  }

  std::string Name() const override {
    return method_ == detection::Method::kOrganized ? "strux PlaneDetector organized (default)"
                                                    : "strux PlaneDetector ransac";
  }
  std::string Family() const override { return "strux"; }

  void Run(const DepthImage& depth, const PinholeCamera& camera) override {
    depth_ = &depth;
    camera_ = camera;
    result_ = detector_->Detect(depth, camera);
  }

  MethodOutput Collect() const override {
    MethodOutput out;
    if (depth_ == nullptr) return out;
    for (uint16_t r : depth_->raw.data) out.input_points += DepthImage::IsValid(r) ? 1 : 0;
    // Keep strux's planes; recompute centroid / stats / extent from the inlier pixels so that
    // the support measures are computed exactly as for the peers (CanonicalPlane).
    for (const auto& p : result_.planes) {
      std::vector<Eigen::Vector3d> pts;
      pts.reserve(p.inlier_pixels.size());
      for (int32_t i : p.inlier_pixels) {
        const float z = depth_->MetresAt(static_cast<size_t>(i));
        if (z > 0.0f) pts.push_back(camera_.Backproject(i % camera_.width, i / camera_.width, z));
      }
      DetectedPlane dp =
          CanonicalPlane(Eigen::Vector4d(p.plane_cam.normal.x(), p.plane_cam.normal.y(),
                                         p.plane_cam.normal.z(), p.plane_cam.d),
                         pts, p.inlier_pixels);
      dp.id = p.id;
      out.planes.push_back(std::move(dp));
    }
    return out;
  }

 private:
  detection::Method method_;
  std::optional<detection::PlaneDetector> detector_;
  detection::PlaneDetectionResult result_;
  const DepthImage* depth_ = nullptr;
  PinholeCamera camera_;
};

}  // namespace

MethodList MakeStruxMethods() {
  MethodList methods;
  methods.push_back(std::make_unique<StruxPlaneDetector>(detection::Method::kOrganized));
  methods.push_back(std::make_unique<StruxPlaneDetector>(detection::Method::kRansac));
  return methods;
}

}  // namespace strux::bench
