#pragma once
/// \file camera.hpp
/// Pinhole intrinsics. Camera frame: x right, y down, z forward (optical axis), metres.

#include <Eigen/Core>
#include <cmath>
#include <stdexcept>
#include <string>

namespace strux {

/// Pinhole camera intrinsics for an image of `width` x `height` pixels, without distortion.
struct PinholeCamera {
  double fx = 525.0;  ///< Focal length along x, in pixels.
  double fy = 525.0;  ///< Focal length along y, in pixels (negative for ICL-NUIM's flipped y).
  double cx = 319.5;  ///< Principal point x, in pixels.
  double cy = 239.5;  ///< Principal point y, in pixels.
  int width = 640;    ///< Image width, in pixels.
  int height = 480;   ///< Image height, in pixels.

  /// Throws std::invalid_argument when the intrinsics cannot describe a camera.
  void Validate() const {
    if (!(fx != 0.0) || !(fy != 0.0) || !std::isfinite(fx) || !std::isfinite(fy) ||
        !std::isfinite(cx) || !std::isfinite(cy) || width <= 0 || height <= 0) {
      throw std::invalid_argument("PinholeCamera: invalid intrinsics fx=" + std::to_string(fx) +
                                  " fy=" + std::to_string(fy) + " size=" + std::to_string(width) +
                                  "x" + std::to_string(height));
    }
  }
  /// Back-projects pixel (u, v) at depth z (metres, along the optical axis) to the camera frame.
  Eigen::Vector3d Backproject(double u, double v, double z) const {
    return {(u - cx) * z / fx, (v - cy) * z / fy, z};
  }
  /// Projects a camera-frame point (z > 0) to pixel coordinates.
  Eigen::Vector2d Project(const Eigen::Vector3d& p_cam) const {
    return {fx * p_cam.x() / p_cam.z() + cx, fy * p_cam.y() / p_cam.z() + cy};
  }
  /// Pixels spanned by `angle_deg` (> 0) of view at the principal point: max(1, round(f
  /// tan(angle))) with f the mean of |fx| and |fy|. Stages state image sizes (strides, cells,
  /// walk lengths) as angles and convert them here, so that one scene seen at 640x480 and at
  /// 1280x960 with the same field of view gives the same sample grid and the same results.
  int PixelsForAngle(double angle_deg) const {
    const double f = 0.5 * (std::abs(fx) + std::abs(fy));
    const double px = f * std::tan(angle_deg * M_PI / 180.0);
    return px < 1.5 ? 1 : static_cast<int>(std::lround(px));
  }
  /// Returns these intrinsics for an image resized to `new_width` x `new_height`.
  PinholeCamera Scaled(int new_width, int new_height) const {
    const double sx = static_cast<double>(new_width) / width;
    const double sy = static_cast<double>(new_height) / height;
    // Pixel centres: u' + 0.5 = s (u + 0.5).
    return {fx * sx, fy * sy, (cx + 0.5) * sx - 0.5, (cy + 0.5) * sy - 0.5, new_width, new_height};
  }
};

}  // namespace strux
