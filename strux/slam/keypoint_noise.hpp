#pragma once
/// \file keypoint_noise.hpp
/// Noise of a keypoint observation: pixel noise that grows with the pyramid level, and depth
/// noise. A keypoint's depth is read at a corner of the colour image, which is where depth is
/// least reliable (depth edges, colour-to-depth misregistration), so its sigma is not the
/// sensor's sigma(z) on a flat surface but at least one pixel of disparity over a virtual stereo
/// baseline, sigma_z = z^2 sigma_px / (f b), as ORB-SLAM's RGB-D mode models it.

#include <algorithm>
#include <cmath>

#include "strux/geometry/sensor.hpp"
#include "strux/slam/features.hpp"

namespace strux::slam {

/// Keypoint noise model (nested in the tracker's and local mapper's configs).
struct KeypointNoiseConfig {
  double sigma_px = 1.0;             ///< Pixel noise at octave 0, pixels (x scale^octave).
  double virtual_baseline_m = 0.08;  ///< Baseline of the disparity model, metres.

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const {
    if (!(sigma_px > 0 && std::isfinite(sigma_px)))
      throw std::invalid_argument("sigma_px: must be > 0");
    if (!(virtual_baseline_m > 0 && std::isfinite(virtual_baseline_m)))
      throw std::invalid_argument("virtual_baseline_m: must be > 0 metres");
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("sigma_px", self.sigma_px);
    v("virtual_baseline_m", self.virtual_baseline_m);
  }
};

/// Pixel sigma of keypoint `kp` of `frame`, pixels.
inline double KeypointSigmaPx(const FeatureFrame& frame, const Keypoint& kp,
                              const KeypointNoiseConfig& noise) {
  return noise.sigma_px * std::pow(frame.scale_factor, kp.octave);
}

/// Depth sigma of keypoint `kp` of `frame` (depth_m > 0), metres: the larger of the sensor's
/// sigma(z) and one pixel sigma of disparity over the virtual baseline.
inline double KeypointSigmaDepth(const FeatureFrame& frame, const Keypoint& kp,
                                 const KeypointNoiseConfig& noise, const SensorConfig& sensor) {
  const double z = kp.depth_m;
  const double f = 0.5 * (std::abs(frame.camera.fx) + std::abs(frame.camera.fy));
  return std::max(sensor.depth_noise.Sigma(z),
                  z * z * KeypointSigmaPx(frame, kp, noise) / (f * noise.virtual_baseline_m));
}

}  // namespace strux::slam
