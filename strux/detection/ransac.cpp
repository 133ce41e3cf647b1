/// \file ransac.cpp
/// The paper's multi-plane RANSAC (placeholder while being written).
#include "strux/detection/detector_internal.hpp"

namespace strux::detection::internal {
std::vector<DetectedPlane> DetectRansac(const DepthImage&, const PinholeCamera&,
                                        const PreprocessConfig&, const RansacConfig&,
                                        RansacScratch&) {
  return {};
}
}  // namespace strux::detection::internal
