#pragma once
/// \file semantic_planes_steps.hpp
/// The steps of the semantic validator (SemanticPlaneExtractor::Extract), one function each so
/// that tests can call them: class filtration to the building classes (the paper's L_Psi),
/// sampling of the labelled pixels with depth on an angular grid, segments split at depth jumps,
/// then per segment a confidence- and noise-weighted RANSAC, the weighted refit
/// (strux/geometry/plane_refit.hpp) and the labelled plane with its uncertainty.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "strux/geometry/camera.hpp"
#include "strux/geometry/image.hpp"
#include "strux/geometry/plane.hpp"
#include "strux/geometry/random.hpp"
#include "strux/geometry/sensor.hpp"
#include "strux/semantics/class_map.hpp"
#include "strux/semantics/segmenter.hpp"
#include "strux/semantics/semantic_planes.hpp"

namespace strux::semantics::steps {

/// One usable sample of the grid: the back-projected point of a building-class pixel.
struct Sample {
  Eigen::Vector3f p = Eigen::Vector3f::Zero();  ///< Camera-frame point, metres.
  float weight = 0.0f;      ///< confidence / sigma(z)^2, 1/m^2 (the RANSAC score and fit weight).
  float threshold = 0.0f;   ///< Inlier band max(min_inlier_threshold_m, inlier_sigmas sigma(z)).
  float confidence = 1.0f;  ///< Segmentation confidence of the pixel.
  uint16_t class_id = 0;    ///< Raw class id of the pixel.
  uint16_t instance = 0;    ///< Instance id of the pixel (0 = none).
  SemanticClass cls = SemanticClass::kNone;  ///< Building class (wall, floor or ceiling).
};

/// The labelled samples on the grid of step `stride_px` starting at pixel (0, 0).
struct SampleGrid {
  int stride_px = 1;            ///< Grid step in pixels (PixelsForAngle of sample_angle_deg).
  int cols = 0;                 ///< Grid columns, ceil(width / stride_px).
  int rows = 0;                 ///< Grid rows, ceil(height / stride_px).
  std::vector<int> cell;        ///< Sample index per grid cell (row-major), -1 where none.
  std::vector<Sample> samples;  ///< The usable samples, in grid order.
};

/// Segments as contiguous ranges of `members` (sample indices): segment g holds
/// members[start[g]] .. members[start[g + 1] - 1].
struct Segments {
  std::vector<int> start;    ///< Range starts, plus the end of the last range.
  std::vector<int> members;  ///< Sample indices, grouped by segment.

  /// Number of segments.
  size_t size() const { return start.empty() ? 0 : start.size() - 1; }
  /// Number of samples in segment `g`.
  int Size(size_t g) const { return start[g + 1] - start[g]; }
  /// The sample indices of segment `g`.
  std::vector<int> Members(size_t g) const {
    return {members.begin() + start[g], members.begin() + start[g + 1]};
  }
};

/// A plane refitted to a segment with the samples that support it.
struct SegmentFit {
  Plane plane;               ///< Canonical camera-frame plane of the weighted refit.
  std::vector<int> inliers;  ///< Samples of the final pass (within their inlier band of the
                             ///< first refit), in the order of the segment's points.
};

/// Throws std::invalid_argument when the label, confidence or instance image of `labels` is not
/// `width` x `height`.
void CheckLabelMapSize(const LabelMap& labels, int width, int height);

/// Class filtration (the paper's L_Psi): the SemanticClass of every pixel of `labels`, kNone where
/// the confidence is below `min_confidence`. Throws std::invalid_argument naming the pixel and the
/// map for a class id outside `class_map` (which must be valid).
Image<uint8_t> FilterClasses(const LabelMap& labels, const ClassMap& class_map,
                             double min_confidence);

/// Samples the building-class pixels of `class_image` (wall, floor, ceiling) whose depth lies in
/// the sensor's range on the grid of step camera.PixelsForAngle(config.sample_angle_deg): each
/// becomes a camera-frame point weighted by confidence / sigma(z)^2. `labels` supplies the raw
/// ids, confidence and instances (same size as `class_image`). `reuse` donates its buffers.
SampleGrid SampleLabelledPoints(const Image<uint8_t>& class_image, const LabelMap& labels,
                                const DepthImage& depth, const PinholeCamera& camera,
                                const SemanticPlanesConfig& config, const SensorConfig& sensor,
                                SampleGrid reuse = {});

/// Segments of the sample grid: samples with an instance id grouped by (instance, class), in
/// order of first appearance; then 4-connected components of one class among the samples
/// without an instance, not crossing neighbours whose depths differ by more than
/// `max_depth_jump_ratio` * z (occlusion edges). `reuse` donates its buffers.
Segments SplitSegments(const SampleGrid& grid, double max_depth_jump_ratio, Segments reuse = {});

/// The seed of segment `segment` of a frame: config seed, frame salt and segment index mixed, so
/// a segment's planes do not depend on the others'.
uint64_t SegmentSeed(uint32_t config_seed, uint64_t seed_salt, size_t segment);

/// The paper's second RANSAC on L_Psi, confidence- and noise-weighted: `ransac_iterations`
/// three-point hypotheses from `points` (sample indices), each scored by the summed weights of
/// the samples within their inlier band among an evaluation subset of at most
/// `ransac_eval_samples` points. std::nullopt when no hypothesis has support.
std::optional<Plane> WeightedRansac(const std::vector<Sample>& samples,
                                    const std::vector<int>& points,
                                    const SemanticPlanesConfig& config, Rng& rng);

/// The weighted refit of a RANSAC hypothesis (RefitWeighted with one robust pass): the samples of
/// `points` within their inlier band of `hypothesis`, weighted by confidence / sigma(z)^2, give a
/// plane; the samples within their band of that plane give the final one. The inlier band is
/// the cut of every pass (its min_inlier_threshold_m floor matters at near range, where
/// inlier_sigmas sigma(z) is millimetres). std::nullopt when a pass has fewer than
/// `min_plane_samples` inliers.
std::optional<SegmentFit> RefitSegmentPlane(const std::vector<Sample>& samples,
                                            const std::vector<int>& points, const Plane& hypothesis,
                                            const SemanticPlanesConfig& config,
                                            const SensorConfig& sensor);

/// The labelled plane of a refitted segment: label, class and instance of the segment's first
/// sample `first`, the plane and its uncertainty from the weighted covariance of the inliers
/// (residual variance over the Kish effective sample count: normal angle std and offset std).
SemanticPlane MakeSemanticPlane(const std::vector<Sample>& samples, const SegmentFit& fit,
                                const Sample& first, int segment_samples);

/// `points` without `inliers` (a subsequence of `points`), order kept.
std::vector<int> RemoveInliers(const std::vector<int>& points, const std::vector<int>& inliers);

/// Up to `max_planes_per_segment` labelled planes of one segment (sample indices `members`):
/// RANSAC, refit and plane, then again on the samples left. Nothing for a segment smaller than
/// `min_segment_samples`.
std::vector<SemanticPlane> SegmentPlanes(const std::vector<Sample>& samples,
                                         const std::vector<int>& members,
                                         const SemanticPlanesConfig& config,
                                         const SensorConfig& sensor, Rng& rng);

}  // namespace strux::semantics::steps
