#pragma once
/// \file opencv_depth.hpp
/// strux depth images as OpenCV float depth, for the OpenCV peers of strux-bench.

#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>

#include "strux/geometry/image.hpp"

namespace strux::bench {

/// Raw depth -> float metres, NaN for invalid pixels (NaN rather than 0 so that OpenCV's depth
/// pyramid cannot blend holes into valid depth; rescaleDepth would keep 65535 as 65.5 m).
inline cv::Mat DepthMetres(const DepthImage& depth) {
  cv::Mat metres(depth.height(), depth.width(), CV_32F);
  const float inv_scale = static_cast<float>(1.0 / depth.depth_scale);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  float* out = metres.ptr<float>();
  for (size_t i = 0; i < depth.raw.data.size(); ++i) {
    const uint16_t r = depth.raw.data[i];
    out[i] = DepthImage::IsValid(r) ? static_cast<float>(r) * inv_scale : nan;
  }
  return metres;
}

}  // namespace strux::bench
