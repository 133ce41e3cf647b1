#pragma once
/// \file plane_detector.hpp
/// Stage 1 of the paper (Geometric Estimator): depth image -> planes with their inliers.
/// Two methods: an organized cell-grid region grower (default; CAPE/PEAC-style) and the paper's
/// multi-plane RANSAC over the down-sampled, range-filtered point cloud.

#include <array>
#include <utility>
#include <vector>

#include "strux/geometry/camera.hpp"
#include "strux/geometry/config.hpp"
#include "strux/geometry/image.hpp"
#include "strux/geometry/plane.hpp"

namespace strux::detection {

/// Which plane-extraction method PlaneDetector runs.
enum class Method {
  kOrganized,  ///< Cell grid with running plane statistics, then region growing (default).
  kRansac,     ///< The paper's iterated multi-plane RANSAC on the filtered point cloud.
};

/// Planes found in one depth image.
struct PlaneDetectionResult {
  std::vector<DetectedPlane> planes;  ///< Canonical camera-frame planes, largest first.
  int width = 0;                      ///< Depth image width (inlier indices refer to it).
  int height = 0;                     ///< Depth image height.
};

}  // namespace strux::detection

namespace strux {
template <>
struct EnumNames<detection::Method> {
  static constexpr std::array<std::pair<detection::Method, const char*>, 2> kTable{
      {{detection::Method::kOrganized, "organized"}, {detection::Method::kRansac, "ransac"}}};
};
}  // namespace strux
