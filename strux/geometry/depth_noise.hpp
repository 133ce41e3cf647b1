#pragma once
/// \file depth_noise.hpp
/// Axial depth noise of a Kinect-style RGB-D sensor, sigma(z) = sigma0 + quadratic (z - z0)^2
/// (standard deviation along the optical axis, metres; the quadratic model of Nguyen, Izadi and
/// Lovell 2012). Every depth-dependent tolerance of the stages evaluates it through this one
/// type; each stage config keeps its own three fields (its YAML keys) and builds the model from
/// them with a `depth_noise()` accessor.

namespace strux {

/// sigma(z) = sigma0_m + quadratic_per_m * (z - z0_m)^2, metres.
struct DepthNoiseModel {
  double sigma0_m = 0.0012;         ///< Noise at z0, metres.
  double quadratic_per_m = 0.0019;  ///< Growth with the squared distance from z0, 1/metres.
  double z0_m = 0.4;                ///< Depth of the smallest noise, metres.

  /// sigma at depth `z` (metres, along the optical axis), computed in T: float on the per-pixel
  /// paths, double elsewhere.
  template <class T>
  T Sigma(T z) const {
    const T dz = z - static_cast<T>(z0_m);
    return static_cast<T>(sigma0_m) + static_cast<T>(quadratic_per_m) * dz * dz;
  }
};

}  // namespace strux
