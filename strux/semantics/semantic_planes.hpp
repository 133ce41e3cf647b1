#pragma once
/// \file semantic_planes.hpp
/// Stage 2b of the paper (Semantic Validator): class filtration of the label map to the building
/// classes Psi, then a confidence- and noise-weighted RANSAC per labelled segment, giving the
/// labelled planes Pi_Psi with their uncertainty.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "strux/geometry/camera.hpp"
#include "strux/geometry/image.hpp"
#include "strux/geometry/plane.hpp"
#include "strux/geometry/sensor.hpp"
#include "strux/semantics/class_map.hpp"
#include "strux/semantics/segmenter.hpp"

namespace strux::semantics {

/// Configuration of SemanticPlaneExtractor. Image sizes are angles of view (converted with
/// PinholeCamera::PixelsForAngle) and sample counts are on that angular grid, so the same scene at
/// any resolution with the same field of view gives the same planes. The depth noise model and
/// the depth range come from the shared SensorConfig.
struct SemanticPlanesConfig {
  double sample_angle_deg = 0.4365;    ///< Sample grid step in u and v, degrees (4 px at f 525).
  int min_segment_samples = 60;        ///< Smallest segment worth a RANSAC, grid samples.
  int min_plane_samples = 40;          ///< Smallest inlier set kept as a plane, grid samples.
  int max_planes_per_segment = 2;      ///< Planes extracted per segment (corners join walls).
  double min_confidence = 0.3;         ///< Pixels below this segmentation confidence are ignored.
  double max_depth_jump_ratio = 0.06;  ///< Neighbouring samples with |dz| > ratio * z split a
                                       ///< segment (occlusion edges).
  int ransac_iterations = 60;          ///< RANSAC hypotheses per plane.
  int ransac_eval_samples = 400;       ///< Points scoring each hypothesis (subset, for speed).
  double inlier_sigmas = 3.0;          ///< Inlier band in units of the depth noise sigma(z).
  double min_inlier_threshold_m = 0.015;  ///< Inlier band floor, metres.
  uint32_t seed = 1;                      ///< RANSAC seed (mixed with the frame index).

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const {
    auto fail = [](const char* what) {
      throw std::invalid_argument(std::string("SemanticPlanesConfig.") + what);
    };
    if (!(sample_angle_deg > 0.0 && sample_angle_deg < 10.0))
      fail("sample_angle_deg: must be in (0, 10)");
    if (min_segment_samples < 3) fail("min_segment_samples: must be >= 3");
    if (min_plane_samples < 3) fail("min_plane_samples: must be >= 3");
    if (max_planes_per_segment < 1) fail("max_planes_per_segment: must be >= 1");
    if (!(min_confidence >= 0.0 && min_confidence <= 1.0))
      fail("min_confidence: must be in [0, 1]");
    if (!(max_depth_jump_ratio > 0.0)) fail("max_depth_jump_ratio: must be > 0");
    if (ransac_iterations < 1) fail("ransac_iterations: must be >= 1");
    if (ransac_eval_samples < 3) fail("ransac_eval_samples: must be >= 3");
    if (!(inlier_sigmas > 0.0)) fail("inlier_sigmas: must be > 0");
    if (!(min_inlier_threshold_m > 0.0)) fail("min_inlier_threshold_m: must be > 0");
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("sample_angle_deg", self.sample_angle_deg);
    v("min_segment_samples", self.min_segment_samples);
    v("min_plane_samples", self.min_plane_samples);
    v("max_planes_per_segment", self.max_planes_per_segment);
    v("min_confidence", self.min_confidence);
    v("max_depth_jump_ratio", self.max_depth_jump_ratio);
    v("ransac_iterations", self.ransac_iterations);
    v("ransac_eval_samples", self.ransac_eval_samples);
    v("inlier_sigmas", self.inlier_sigmas);
    v("min_inlier_threshold_m", self.min_inlier_threshold_m);
    v("seed", self.seed);
  }
};

/// A labelled plane from one segment of the label map (an element of Pi_Psi).
struct SemanticPlane {
  SemanticClass label = SemanticClass::kNone;  ///< Wall, floor or ceiling.
  int class_id = -1;                           ///< Raw class id of the segment's first sample.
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

/// The semantic validator: class filtration + weighted RANSAC per segment (the steps are in
/// semantic_planes_steps.hpp). Segments are instances (when the label map has an instance map) or
/// 4-connected components of one building class on the angular sample grid. Reuses its sample
/// and segment buffers between calls, so use one instance per thread.
class SemanticPlaneExtractor {
 public:
  /// Validates `config`, `class_map` and `sensor` (std::invalid_argument). `sensor` gives the
  /// depth noise sigma(z) (weights, inlier band) and the usable depth range.
  SemanticPlaneExtractor(const SemanticPlanesConfig& config, ClassMap class_map,
                         const SensorConfig& sensor = {});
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
  const SensorConfig& sensor() const { return sensor_; }

 private:
  struct Scratch;
  SemanticPlanesConfig config_;
  ClassMap class_map_;
  SensorConfig sensor_;
  std::unique_ptr<Scratch> scratch_;
};

}  // namespace strux::semantics
