#pragma once
/// \file sensor.hpp
/// What every stage needs to know about the depth sensor: its noise model and its usable range.
/// One SensorConfig is nested once in the pipeline's config (YAML section `sensor:`), as Hydra
/// nests a shared sub-config, and every stage that has a depth-dependent tolerance or a range
/// filter reads it from there; no stage config keeps a copy.

#include <cmath>
#include <stdexcept>
#include <string>

#include "strux/geometry/depth_noise.hpp"

namespace strux {

/// The depth sensor: axial noise and the depth range that the stages use.
struct SensorConfig {
  /// Axial depth noise sigma(z) (Kinect / RealSense-style quadratic model).
  DepthNoiseModel depth_noise;
  /// Nearest depth any stage uses (the paper's theta_min), metres.
  double min_depth_m = 0.3;
  /// Farthest depth any stage uses (the paper's theta_max), metres. 6 m (the detector's old
  /// limit) rather than the 8 m of the old semantic planes and completion: both give the same
  /// frame-level P / R / F1 on the six strux synth presets (0.980 / 0.993 / 0.987, 120 frames
  /// each, medium segmentation noise) and the same redkitchen floors, as almost no pixel lies
  /// beyond 6 m; on a tie the shorter range wins (sigma(z) exceeds 6 cm beyond it).
  double max_depth_m = 6.0;

  /// Throws std::invalid_argument naming the field for a bad noise model or range.
  void Validate() const {
    try {
      depth_noise.Validate();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("sensor.") + e.what());
    }
    if (!(std::isfinite(min_depth_m) && min_depth_m >= 0.0))
      throw std::invalid_argument("sensor.min_depth_m: must be finite and >= 0");
    if (!(std::isfinite(max_depth_m) && max_depth_m > min_depth_m))
      throw std::invalid_argument("sensor.max_depth_m: must be finite and > min_depth_m");
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("depth_noise", self.depth_noise);
    v("min_depth_m", self.min_depth_m);
    v("max_depth_m", self.max_depth_m);
  }
};

}  // namespace strux
