#pragma once
/// \file orb_extractor.hpp
/// ORB keypoints and descriptors of an RGB-D frame, spread over the image and with their depth,
/// for the SLAM's tracking. OpenCV's ORB detects; a grid then keeps the strongest keypoints per
/// cell so that texture-rich corners do not take the whole budget (ORB-SLAM distributes its
/// keypoints for the same reason).

#include "strux/geometry/frame.hpp"
#include "strux/geometry/sensor.hpp"
#include "strux/slam/features.hpp"

namespace strux::orb {

/// Configuration of ExtractOrbFeatures.
struct OrbConfig {
  int max_features = 1000;     ///< Keypoints kept per frame.
  double scale_factor = 1.2;   ///< Pyramid scale between levels (> 1).
  int levels = 8;              ///< Pyramid levels.
  int fast_threshold = 10;     ///< FAST corner threshold, grey levels (low: the grid thins).
  double grid_cell_deg = 4.0;  ///< Side of a distribution cell, degrees of view.

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;

  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("max_features", self.max_features);
    v("scale_factor", self.scale_factor);
    v("levels", self.levels);
    v("fast_threshold", self.fast_threshold);
    v("grid_cell_deg", self.grid_cell_deg);
  }
};

/// Extracts ORB features of `frame` (colour required; depth optional: keypoints without a depth
/// measurement within the sensor's [min_depth_m, max_depth_m] get depth_m = 0). The keypoints'
/// pixels are in the frame's camera. Throws std::invalid_argument for a frame without colour or
/// with colour and depth of different sizes.
slam::FeatureFrame ExtractOrbFeatures(const RgbdFrame& frame, const OrbConfig& config,
                                      const SensorConfig& sensor);

}  // namespace strux::orb
