/// \file peer_opencv.cpp
/// OpenCV contrib rgbd peer: raw depth -> float metres (NaN where invalid) -> cv::rgbd::depthTo3d
/// -> cv::rgbd::RgbdPlane (default method and parameters, the variant without normals). Only
/// this file includes opencv2/rgbd.hpp.

#include <limits>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/rgbd.hpp>

#include "bench/method.hpp"
#include "bench/opencv_depth.hpp"

namespace strux::bench {
namespace {

class OpencvRgbdPlane final : public PlaneMethod {
 public:
  std::string Name() const override { return "OpenCV RgbdPlane"; }
  std::string Family() const override { return "opencv"; }

  void Run(const DepthImage& depth, const PinholeCamera& camera) override {
    const cv::Mat metres = DepthMetres(depth);  // invalid -> NaN (not rescaleDepth)
    const cv::Matx33f K(static_cast<float>(camera.fx), 0.f, static_cast<float>(camera.cx), 0.f,
                        static_cast<float>(camera.fy), static_cast<float>(camera.cy), 0.f, 0.f,
                        1.f);
    cv::rgbd::depthTo3d(metres, K, points_);
    cv::rgbd::RgbdPlane plane;
    plane(points_, mask_, coefficients_);
  }

  MethodOutput Collect() const override {
    MethodOutput out;
    const int n = coefficients_.rows;
    std::vector<std::vector<Eigen::Vector3d>> pts(static_cast<size_t>(n));
    std::vector<std::vector<int32_t>> pixels(static_cast<size_t>(n));
    for (int v = 0; v < points_.rows; ++v) {
      for (int u = 0; u < points_.cols; ++u) {
        const cv::Vec3f& p = points_.at<cv::Vec3f>(v, u);
        if (!std::isfinite(p[2])) continue;
        ++out.input_points;
        const int label = mask_.at<uint8_t>(v, u);
        if (label >= n) continue;  // 255: no plane
        pts[label].emplace_back(p[0], p[1], p[2]);
        pixels[label].push_back(v * points_.cols + u);
      }
    }
    for (int k = 0; k < n; ++k) {
      if (pts[k].size() < 3) continue;
      const cv::Vec4f c = coefficients_.at<cv::Vec4f>(k, 0);
      out.planes.push_back(
          CanonicalPlane(Eigen::Vector4d(c[0], c[1], c[2], c[3]), pts[k], std::move(pixels[k])));
      out.planes.back().id = static_cast<int>(out.planes.size()) - 1;
    }
    return out;
  }

 private:
  cv::Mat points_;
  cv::Mat mask_;
  cv::Mat coefficients_;
};

}  // namespace

MethodList MakeOpencvMethods() {
  cv::setNumThreads(1);  // RgbdPlane / depthTo3d may use OpenCV's parallel_for
  MethodList methods;
  methods.push_back(std::make_unique<OpencvRgbdPlane>());
  return methods;
}

}  // namespace strux::bench
