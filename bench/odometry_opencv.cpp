/// \file odometry_opencv.cpp
/// OpenCV contrib rgbd odometry peers: cv::rgbd::RgbdOdometry (photometric + depth,
/// Steinbruecker et al.), ICPOdometry (KinectFusion point-to-plane ICP) and RgbdICPOdometry (both
/// terms), default parameters. A strux frame becomes an OpenCV frame at the edge: RGB8 -> CV_8UC1
/// grey, raw depth -> CV_32FC1 metres with NaN where invalid (raw 0 and 65535). Every frame is an
/// OdometryFrame, so its pyramids are built once and reused when it becomes the previous frame.
/// Only this file (and peer_opencv.cpp) includes opencv2/rgbd.hpp.

#include <iostream>
#include <limits>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/rgbd.hpp>
#include <string>
#include <utility>

#include "bench/odometry_bench.hpp"
#include "bench/opencv_depth.hpp"

namespace strux::bench {
namespace {

/// RGB8 -> CV_8UC1 grey (OpenCV's RGB2GRAY weights).
cv::Mat Grey(const ColorImage& color) {
  // cv::Mat needs a non-const pointer; cvtColor only reads it.
  const cv::Mat rgb(color.height, color.width, CV_8UC3, const_cast<uint8_t*>(color.data.data()));
  cv::Mat grey;
  cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
  return grey;
}

class OpencvOdometry final : public OdometryMethod {
 public:
  OpencvOdometry(std::string name, std::string description, cv::Ptr<cv::rgbd::Odometry> odometry,
                 bool uses_color)
      : name_(std::move(name)),
        description_(std::move(description)),
        odometry_(std::move(odometry)),
        uses_color_(uses_color) {}

  std::string Name() const override { return name_; }
  std::string Description() const override { return description_; }

  void Start(const RgbdFrame& frame) override { previous_ = Convert(frame); }

  std::optional<Eigen::Isometry3d> Track(const RgbdFrame& frame) override {
    cv::Ptr<cv::rgbd::OdometryFrame> current = Convert(frame);
    cv::Ptr<cv::rgbd::OdometryFrame> previous = std::move(previous_);
    previous_ = current;
    if (!current || !previous) return std::nullopt;
    // src = current, dst = previous: Rt maps current-camera points into the previous camera.
    cv::Mat Rt;
    bool ok = false;
    try {
      ok = odometry_->compute(current, previous, Rt);
    } catch (const cv::Exception& e) {
      if (!warned_) std::cerr << "strux-bench: " << name_ << ": " << e.what() << "\n";
      warned_ = true;
      return std::nullopt;
    }
    if (!ok || Rt.rows != 4 || Rt.cols != 4) return std::nullopt;
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) m(r, c) = Rt.at<double>(r, c);
    }
    Eigen::Isometry3d T_previous_current(m);
    return T_previous_current;
  }

 private:
  /// The frame as an OdometryFrame, or null when it lacks colour a photometric method needs.
  cv::Ptr<cv::rgbd::OdometryFrame> Convert(const RgbdFrame& frame) const {
    cv::Mat grey;
    if (uses_color_) {
      if (frame.color.empty()) return nullptr;
      grey = Grey(frame.color);
    }
    return cv::rgbd::OdometryFrame::create(grey, DepthMetres(frame.depth));
  }

  std::string name_;
  std::string description_;
  cv::Ptr<cv::rgbd::Odometry> odometry_;
  bool uses_color_;
  bool warned_ = false;
  cv::Ptr<cv::rgbd::OdometryFrame> previous_;
};

}  // namespace

OdometryMethodList MakeOpencvOdometryMethods(const PinholeCamera& camera, double max_depth_m) {
  cv::setNumThreads(1);  // the odometry and its normals use OpenCV's parallel_for
  const cv::Mat K = (cv::Mat_<double>(3, 3) << camera.fx, 0.0, camera.cx, 0.0, camera.fy, camera.cy,
                     0.0, 0.0, 1.0);
  using cv::rgbd::Odometry;
  const float min_depth = Odometry::DEFAULT_MIN_DEPTH();
  const float max_depth = static_cast<float>(max_depth_m);
  OdometryMethodList methods;
  methods.push_back(std::make_unique<OpencvOdometry>(
      "opencv-rgbd", "cv::rgbd::RgbdOdometry (defaults)",
      cv::rgbd::RgbdOdometry::create(K, min_depth, max_depth), true));
  methods.push_back(std::make_unique<OpencvOdometry>(
      "opencv-icp", "cv::rgbd::ICPOdometry (defaults)",
      cv::rgbd::ICPOdometry::create(K, min_depth, max_depth), false));
  methods.push_back(std::make_unique<OpencvOdometry>(
      "opencv-rgbd-icp", "cv::rgbd::RgbdICPOdometry (defaults)",
      cv::rgbd::RgbdICPOdometry::create(K, min_depth, max_depth), true));
  return methods;
}

}  // namespace strux::bench
