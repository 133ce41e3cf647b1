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
    return method_ == detection::Method::kOrganized ? "strux PlaneDetector (organized, default)"
                                                    : "strux PlaneDetector (ransac)";
  }
  std::string Family() const override { return "strux"; }

  void Run(const DepthImage& depth, const PinholeCamera& camera) override {
    depth_ = &depth;
    result_ = detector_->Detect(depth, camera);
  }

  MethodOutput Collect() const override {
    MethodOutput out;
    out.planes = result_.planes;
    if (depth_ != nullptr) {
      for (uint16_t r : depth_->raw.data) out.input_points += DepthImage::IsValid(r) ? 1 : 0;
    }
    return out;
  }

 private:
  detection::Method method_;
  std::optional<detection::PlaneDetector> detector_;
  detection::PlaneDetectionResult result_;
  const DepthImage* depth_ = nullptr;
};

}  // namespace

MethodList MakeStruxMethods() {
  MethodList methods;
  methods.push_back(std::make_unique<StruxPlaneDetector>(detection::Method::kOrganized));
  methods.push_back(std::make_unique<StruxPlaneDetector>(detection::Method::kRansac));
  return methods;
}

}  // namespace strux::bench
