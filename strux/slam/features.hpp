#pragma once
/// \file features.hpp
/// Image features as the SLAM sees them: keypoints with a 256-bit binary descriptor (ORB) and,
/// where the depth image has a measurement, their depth. The SLAM core takes these as plain
/// values; backends/orb extracts them with OpenCV.

#include <Eigen/Core>
#include <array>
#include <bitset>
#include <cstdint>
#include <vector>

#include "strux/geometry/camera.hpp"

namespace strux::slam {

/// A 256-bit binary descriptor (ORB's rBRIEF), as four 64-bit words.
using Descriptor = std::array<uint64_t, 4>;

/// Hamming distance of two descriptors, in bits (0..256).
inline int HammingDistance(const Descriptor& a, const Descriptor& b) {
  int bits = 0;
  for (int w = 0; w < 4; ++w) bits += __builtin_popcountll(a[w] ^ b[w]);
  return bits;
}

/// One keypoint of a frame.
struct Keypoint {
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  ///< Pixel position (undistorted), pixels.
  int octave = 0;        ///< Pyramid level it was detected at (0 = full resolution).
  float angle_deg = 0;   ///< Orientation, degrees in [0, 360).
  float response = 0;    ///< Detector response (larger is stronger).
  double depth_m = 0.0;  ///< Depth along the optical axis, metres; 0 = no measurement.
};

/// The features of one frame, in the frame's camera.
struct FeatureFrame {
  std::vector<Keypoint> keypoints;      ///< Keypoints, any order.
  std::vector<Descriptor> descriptors;  ///< One per keypoint.
  double scale_factor = 1.2;            ///< Pyramid scale between octaves.
  int levels = 8;                       ///< Number of pyramid levels.
  PinholeCamera camera;                 ///< Intrinsics of the image the features came from.

  size_t size() const { return keypoints.size(); }
  /// Camera-frame point of keypoint `i` (requires depth_m > 0).
  Eigen::Vector3d PointCam(size_t i) const {
    return camera.Backproject(keypoints[i].uv.x(), keypoints[i].uv.y(), keypoints[i].depth_m);
  }
};

}  // namespace strux::slam
