#pragma once
/// \file completion.hpp
/// Post-processing step 4b: completion of validated components with the labelled pixels that lie
/// on their planes. The geometric estimator only claims pixels whose local planarity it can
/// verify; far walls (sigma(z) of several cm at 5 m) then keep a few percent of their pixels
/// although their plane is right. A pixel that no geometric plane claimed, that the segmentation
/// labels with the component's class and whose back-projected point lies within
/// sigma_factor * sigma(z) of the component's plane joins that component (the closest one in
/// units of sigma(z) when several qualify). The sums of the added points are returned so the
/// caller can refit the plane over the whole visible extent (refit_planes): a far wall's plane
/// from a few verified cells is biased by centimetres to decimetres.
///
/// Then the free-top test: a wall bounds the room up to the ceiling, so above its top edge the
/// image shows the ceiling (a concave junction: nearer than the wall plane continued upward) or
/// the image border. Each column is walked up from the component's topmost pixel, over pixels
/// still on the continued plane, to the first pixel clearly off it. A vertical surface with
/// something *behind* it there (beyond the continued plane by more than top_margin_m) in most
/// decided columns stands in front of the room boundary: a cabinet front or a partition the
/// segmentation called wall (TopEdge::kFree). Mostly nearer surfaces: kClosed. Too few decided
/// columns (the top is out of view): kUnknown, left to the sequence memory (free_top_memory.hpp).

#include <array>
#include <cstdint>
#include <stdexcept>
#include <utility>
#include <vector>

#include "strux/components/component.hpp"
#include "strux/geometry/camera.hpp"
#include "strux/geometry/depth_noise.hpp"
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
  bool refit_planes = true;               ///< Refit the plane over inliers + added pixels.
  double max_refit_angle_deg = 10.0;      ///< Keep the old plane if the refit turns more.
  bool reject_free_top_walls = true;      ///< Run the free-top test on walls.
  int top_gap_px = 6;                     ///< Most ambiguous pixels crossed above the top edge.
  int max_walk_px = 24;                   ///< Longest walk up from the topmost pixel, pixels.
  double top_margin_m = 0.15;             ///< "Behind": beyond the continued plane by this.
  double max_free_top_fraction = 0.5;     ///< Reject when more of the decided columns are free.
  int min_top_columns = 8;                ///< Columns that must be decided (else keep the wall).
  double min_decided_fraction = 0.3;      ///< ... and this share of the columns it spans.
  double max_roll_deg = 30.0;             ///< Test only when image up is within this of world up.

  /// The depth noise model of the three noise_* fields.
  DepthNoiseModel depth_noise() const {
    return {noise_sigma0_m, noise_quadratic_per_m, noise_z0_m};
  }
  void Validate() const {
    if (!(sigma_factor > 0.0 && min_band_m > 0.0 && max_band_m >= min_band_m))
      throw std::invalid_argument(
          "CompletionConfig: need sigma_factor > 0 and 0 < min_band_m <= max_band_m");
    if (!(noise_sigma0_m > 0.0 && noise_quadratic_per_m >= 0.0 && max_depth_m > 0.0))
      throw std::invalid_argument("CompletionConfig: noise model and max_depth_m must be > 0");
    if (!(max_refit_angle_deg > 0.0 && max_refit_angle_deg < 90.0))
      throw std::invalid_argument("CompletionConfig: max_refit_angle_deg must be in (0, 90)");
    if (!(top_gap_px >= 1 && max_walk_px >= 1 && top_margin_m > 0.0 &&
          max_free_top_fraction > 0.0 && max_free_top_fraction <= 1.0 && min_top_columns >= 1 &&
          min_decided_fraction >= 0.0 && min_decided_fraction <= 1.0 && max_roll_deg > 0.0 &&
          max_roll_deg <= 90.0))
      throw std::invalid_argument(
          "CompletionConfig: free-top test needs gap and walk >= 1 px, margin > 0, fraction in (0, "
          "1], "
          "min columns >= 1, roll in (0, 90] deg");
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
    v("refit_planes", self.refit_planes);
    v("max_refit_angle_deg", self.max_refit_angle_deg);
    v("reject_free_top_walls", self.reject_free_top_walls);
    v("top_gap_px", self.top_gap_px);
    v("max_walk_px", self.max_walk_px);
    v("top_margin_m", self.top_margin_m);
    v("max_free_top_fraction", self.max_free_top_fraction);
    v("min_top_columns", self.min_top_columns);
    v("min_decided_fraction", self.min_decided_fraction);
    v("max_roll_deg", self.max_roll_deg);
  }
};

/// What the free-top test saw above a wall's top edge.
enum class TopEdge {
  kUnknown,  ///< Not decided: not a wall, the top edge out of view, or too few columns.
  kClosed,   ///< Ceiling or nearer surfaces above the edge: consistent with a room wall.
  kFree,     ///< Something behind the continued plane above the edge: not a room wall.
};

/// Output of CompleteComponents().
struct CompletionResult {
  /// Per component (same order as the input): row-major pixel indices added to it, on the
  /// stride grid (u, v multiples of stride_px), disjoint from every geometric plane's inliers.
  std::vector<std::vector<int32_t>> pixels;
  std::vector<PlaneStats> stats;  ///< Per component: sums of the added points (camera, m).
  std::vector<TopEdge> top_edge;  ///< Per component: verdict of the free-top test.
};

/// Completes `components` (built on `planes`) with the pixels of `class_image` (SemanticClass per
/// pixel, the size of `depth`, else std::invalid_argument) that carry the component's label,
/// have a valid depth in (0, max_depth_m] and lie within the noise band of the component's
/// camera-frame plane. Pixels are visited on the grid of step `stride_px` (>= 1) starting at
/// (0, 0), the grid the detector's inliers lie on. An empty class image gives empty lists (no
/// completion; the free-top test still runs). `up_cam` is the unit up vector in the camera frame
/// (the free-top test needs image up close to it, see max_roll_deg).
/// Preconditions: config validated by the caller; plane indices of the components are valid.
CompletionResult CompleteComponents(const std::vector<DetectedPlane>& planes,
                                    const std::vector<Component>& components,
                                    const Image<uint8_t>& class_image, const DepthImage& depth,
                                    const PinholeCamera& camera, int stride_px,
                                    const Eigen::Vector3d& up_cam, const CompletionConfig& config);

}  // namespace strux::components

namespace strux {
template <>
struct EnumNames<components::TopEdge> {
  using T = components::TopEdge;
  static constexpr std::array<std::pair<T, const char*>, 3> kTable{
      {{T::kUnknown, "unknown"}, {T::kClosed, "closed"}, {T::kFree, "free"}}};
};
}  // namespace strux
