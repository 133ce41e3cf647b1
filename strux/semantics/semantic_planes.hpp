#pragma once
/// \file semantic_planes.hpp
/// Stage 2b of the paper (Semantic Validator): class filtration of the label map to the building
/// classes Psi, then a confidence- and noise-weighted RANSAC per labelled segment, giving the
/// labelled planes Pi_Psi with their uncertainty.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

#include "strux/geometry/camera.hpp"
#include "strux/geometry/depth_noise.hpp"
#include "strux/geometry/image.hpp"
#include "strux/geometry/plane.hpp"
#include "strux/semantics/class_map.hpp"
#include "strux/semantics/segmenter.hpp"

namespace strux::semantics {

/// Configuration of SemanticPlaneExtractor.
struct SemanticPlanesConfig {
  int stride_px = 4;                   ///< Sample every stride-th pixel in u and v (>= 1).
  int min_segment_samples = 60;        ///< Smallest segment (in samples) worth a RANSAC.
  int min_plane_samples = 40;          ///< Smallest inlier set (in samples) kept as a plane.
  int max_planes_per_segment = 2;      ///< Planes extracted per segment (corners join walls).
  double min_confidence = 0.3;         ///< Pixels below this segmentation confidence are ignored.
  double min_depth_m = 0.3;            ///< Nearest depth used, metres.
  double max_depth_m = 8.0;            ///< Farthest depth used, metres.
  double max_depth_jump_ratio = 0.06;  ///< Neighbouring samples with |dz| > ratio * z split a
                                       ///< segment (occlusion edges).
  int ransac_iterations = 60;          ///< RANSAC hypotheses per plane.
  int ransac_eval_samples = 400;       ///< Points scoring each hypothesis (subset, for speed).
  double inlier_sigmas = 3.0;          ///< Inlier band in units of the depth noise sigma(z).
  double min_inlier_threshold_m = 0.015;  ///< Inlier band floor, metres.
  double noise_sigma0_m = 0.0012;  ///< Depth noise sigma(z) = s0 + s2 (z - z0)^2: s0, metres.
  double noise_quadratic_per_m = 0.0019;  ///< s2, 1/metres.
  double noise_z0_m = 0.4;                ///< z0, metres.
  uint32_t seed = 1;                      ///< RANSAC seed (mixed with the frame index).

  /// The depth noise model of the three noise_* fields.
  DepthNoiseModel depth_noise() const {
    return {noise_sigma0_m, noise_quadratic_per_m, noise_z0_m};
  }
  void Validate() const {
    if (stride_px < 1 || min_segment_samples < 3 || min_plane_samples < 3 ||
        max_planes_per_segment < 1 || ransac_iterations < 1 || ransac_eval_samples < 3)
      throw std::invalid_argument("SemanticPlanesConfig: counts must be positive (stride >= 1)");
    if (!(min_confidence >= 0.0 && min_confidence <= 1.0))
      throw std::invalid_argument("SemanticPlanesConfig: min_confidence must be in [0, 1]");
    if (!(min_depth_m >= 0.0 && max_depth_m > min_depth_m))
      throw std::invalid_argument("SemanticPlanesConfig: need 0 <= min_depth_m < max_depth_m");
    if (!(max_depth_jump_ratio > 0.0))
      throw std::invalid_argument("SemanticPlanesConfig: max_depth_jump_ratio must be > 0");
    if (!(inlier_sigmas > 0.0 && min_inlier_threshold_m > 0.0 && noise_sigma0_m > 0.0 &&
          noise_quadratic_per_m >= 0.0))
      throw std::invalid_argument("SemanticPlanesConfig: noise model and thresholds must be > 0");
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("stride_px", self.stride_px);
    v("min_segment_samples", self.min_segment_samples);
    v("min_plane_samples", self.min_plane_samples);
    v("max_planes_per_segment", self.max_planes_per_segment);
    v("min_confidence", self.min_confidence);
    v("min_depth_m", self.min_depth_m);
    v("max_depth_m", self.max_depth_m);
    v("max_depth_jump_ratio", self.max_depth_jump_ratio);
    v("ransac_iterations", self.ransac_iterations);
    v("ransac_eval_samples", self.ransac_eval_samples);
    v("inlier_sigmas", self.inlier_sigmas);
    v("min_inlier_threshold_m", self.min_inlier_threshold_m);
    v("noise_sigma0_m", self.noise_sigma0_m);
    v("noise_quadratic_per_m", self.noise_quadratic_per_m);
    v("noise_z0_m", self.noise_z0_m);
    v("seed", self.seed);
  }
};

/// A labelled plane from one segment of the label map (an element of Pi_Psi).
struct SemanticPlane {
  SemanticClass label = SemanticClass::kNone;  ///< Wall, floor or ceiling.
  int class_id = -1;                           ///< Most frequent raw class id of the segment.
  int instance_id = 0;  ///< Instance id when the segment came from an instance map.
  Plane plane_cam;      ///< Canonical camera-frame plane (d > 0).
  Eigen::Vector3d centroid_cam = Eigen::Vector3d::Zero();  ///< Weighted inlier centroid, m.
  double normal_std_deg = 0.0;   ///< Angular std of the normal from the weighted fit, degrees.
  double offset_std_m = 0.0;     ///< Std of d from the weighted fit, metres.
  int segment_samples = 0;       ///< Samples in the segment.
  int inlier_samples = 0;        ///< Samples supporting this plane.
  double mean_confidence = 0.0;  ///< Mean segmentation confidence of the inliers.
};

/// Output of SemanticPlaneExtractor::Extract.
struct SemanticPlanesResult {
  std::vector<SemanticPlane> planes;  ///< Labelled planes.
  Image<uint8_t> class_image;  ///< SemanticClass per full-resolution pixel (kNone where no label).
  bool has_segmentation = false;  ///< False for an empty LabelMap (the `none` backend).
};

/// Class filtration + weighted RANSAC per segment. Segments are instances (when the label map
/// has an instance map) or 4-connected components of one building class on the sample grid.
/// Keeps scratch buffers between calls (no per-frame allocation), so use one instance per thread.
class SemanticPlaneExtractor {
 public:
  /// Validates `config` and `class_map` (std::invalid_argument).
  SemanticPlaneExtractor(const SemanticPlanesConfig& config, ClassMap class_map);
  ~SemanticPlaneExtractor();
  SemanticPlaneExtractor(SemanticPlaneExtractor&&) noexcept;
  SemanticPlaneExtractor& operator=(SemanticPlaneExtractor&&) noexcept;

  /// Extracts labelled planes. `labels` must be empty or of the depth image's size (else
  /// std::invalid_argument); a class id outside the class map throws std::invalid_argument naming
  /// the pixel and the map. `seed_salt` (e.g. the frame index) makes RANSAC deterministic per
  /// frame. An empty `labels` gives an empty result with has_segmentation == false.
  SemanticPlanesResult Extract(const LabelMap& labels, const DepthImage& depth,
                               const PinholeCamera& camera, uint64_t seed_salt = 0);

  const ClassMap& class_map() const { return class_map_; }

 private:
  struct Scratch;
  SemanticPlanesConfig config_;
  ClassMap class_map_;
  std::vector<SemanticClass> table_;
  std::unique_ptr<Scratch> scratch_;
};

}  // namespace strux::semantics
