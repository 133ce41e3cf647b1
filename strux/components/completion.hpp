#pragma once
/// \file completion.hpp
/// Post-processing step 4b: completion of validated components with the labelled pixels that lie
/// on their planes. The geometric estimator only claims pixels whose local planarity it can
/// verify; far walls (sigma(z) of several cm at 5 m) then keep a few percent of their pixels
/// although their plane is right. A pixel that no geometric plane claimed, that the segmentation
/// labels with the component's class and whose back-projected point lies within
/// sigma_factor * sigma(z) of the component's plane joins that component (the closest one in
/// units of sigma(z) when several qualify). The plane itself is not changed.

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "strux/components/component.hpp"
#include "strux/geometry/camera.hpp"
#include "strux/geometry/image.hpp"
#include "strux/geometry/plane.hpp"

namespace strux::components {

/// Configuration of CompleteComponents().
struct CompletionConfig {
  bool enabled = true;                    ///< Run the completion (needs a segmentation).
  double sigma_factor = 3.0;              ///< Band half-width in units of the depth noise sigma(z).
  double min_band_m = 0.01;               ///< Band half-width floor, metres.
  double max_band_m = 0.15;               ///< Band half-width ceiling, metres.
  double noise_sigma0_m = 0.0012;         ///< sigma(z) = s0 + s2 (z - z0)^2: s0, metres.
  double noise_quadratic_per_m = 0.0019;  ///< s2, 1/metres.
  double noise_z0_m = 0.4;                ///< z0, metres.
  double max_depth_m = 8.0;               ///< Farther pixels are not completed, metres.

  void Validate() const {
    if (!(sigma_factor > 0.0 && min_band_m > 0.0 && max_band_m >= min_band_m))
      throw std::invalid_argument(
          "CompletionConfig: need sigma_factor > 0 and 0 < min_band_m <= max_band_m");
    if (!(noise_sigma0_m > 0.0 && noise_quadratic_per_m >= 0.0 && max_depth_m > 0.0))
      throw std::invalid_argument("CompletionConfig: noise model and max_depth_m must be > 0");
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("enabled", self.enabled);
    v("sigma_factor", self.sigma_factor);
    v("min_band_m", self.min_band_m);
    v("max_band_m", self.max_band_m);
    v("noise_sigma0_m", self.noise_sigma0_m);
    v("noise_quadratic_per_m", self.noise_quadratic_per_m);
    v("noise_z0_m", self.noise_z0_m);
    v("max_depth_m", self.max_depth_m);
  }
};

/// Output of CompleteComponents().
struct CompletionResult {
  /// Per component (same order as the input): row-major pixel indices added to it, on the
  /// stride grid (u, v multiples of stride_px), disjoint from every geometric plane's inliers.
  std::vector<std::vector<int32_t>> pixels;
};

/// Completes `components` (built on `planes`) with the pixels of `class_image` (SemanticClass per
/// pixel, the size of `depth`, else std::invalid_argument) that carry the component's label,
/// have a valid depth in (0, max_depth_m] and lie within the noise band of the component's
/// camera-frame plane. Pixels are visited on the grid of step `stride_px` (>= 1) starting at
/// (0, 0), the grid the detector's inliers lie on. An empty class image gives empty lists.
/// Preconditions: config validated by the caller; plane indices of the components are valid.
CompletionResult CompleteComponents(const std::vector<DetectedPlane>& planes,
                                    const std::vector<Component>& components,
                                    const Image<uint8_t>& class_image, const DepthImage& depth,
                                    const PinholeCamera& camera, int stride_px,
                                    const CompletionConfig& config);

}  // namespace strux::components
