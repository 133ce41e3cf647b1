#pragma once
/// \file depth_noise.hpp
/// Axial depth noise of a Kinect-style RGB-D sensor, sigma(z) = sigma0 + quadratic (z - z0)^2
/// (standard deviation along the optical axis, metres; the quadratic model of Nguyen, Izadi and
/// Lovell 2012). Every depth-dependent tolerance of the stages evaluates it through this one
/// type, which lives once in the shared SensorConfig (strux/geometry/sensor.hpp).

#include <cmath>
#include <stdexcept>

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

  /// Throws std::invalid_argument naming the field for a non-positive sigma0, a negative
  /// quadratic term or a non-finite value.
  void Validate() const {
    if (!(std::isfinite(sigma0_m) && sigma0_m > 0.0))
      throw std::invalid_argument("depth_noise.sigma0_m: must be finite and > 0");
    if (!(std::isfinite(quadratic_per_m) && quadratic_per_m >= 0.0))
      throw std::invalid_argument("depth_noise.quadratic_per_m: must be finite and >= 0");
    if (!std::isfinite(z0_m)) throw std::invalid_argument("depth_noise.z0_m: must be finite");
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("sigma0_m", self.sigma0_m);
    v("quadratic_per_m", self.quadratic_per_m);
    v("z0_m", self.z0_m);
  }
};

}  // namespace strux
