#pragma once
/// \file plane_detector.hpp
/// Stage 1 of the paper (Geometric Estimator): depth image -> planes with their inliers.
/// Two methods: an organized cell-grid region grower (default; CAPE/PEAC-style) and the paper's
/// multi-plane RANSAC over the down-sampled, range-filtered point cloud.

#include <array>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "strux/geometry/camera.hpp"
#include "strux/geometry/config.hpp"
#include "strux/geometry/image.hpp"
#include "strux/geometry/plane.hpp"
#include "strux/geometry/sensor.hpp"

namespace strux::detection {

/// Which plane-extraction method PlaneDetector runs.
enum class Method {
  kOrganized,  ///< Cell grid with running plane statistics, then region growing (default).
  kRansac,     ///< The paper's iterated multi-plane RANSAC on the filtered point cloud.
};

/// Planes found in one depth image.
struct PlaneDetectionResult {
  std::vector<DetectedPlane> planes;  ///< Canonical camera-frame planes, largest first.
  int width = 0;                      ///< Depth image width (inlier indices refer to it).
  int height = 0;                     ///< Depth image height.
  int stride_px = 1;                  ///< Inliers lie on the grid of every stride_px-th pixel
                                      ///< in u and v (from the sampling angle and the camera).
};

/// Paper's two-stage preprocessing: down-sampling, then distance filtration
/// (theta_min <= range <= theta_max: SensorConfig::min_depth_m, max_depth_m). Shared by both
/// methods.
struct PreprocessConfig {
  /// Down-sampling by angle: samples are this many degrees of view apart at the principal point
  /// (the stride in pixels is f tan(angle), rounded; 0.2183 deg = 2 px at f = 525 px). The same
  /// scene at any resolution with the same field of view gives the same sample grid.
  double sample_angle_deg = 0.2183;
  /// RANSAC only: voxel-grid down-sampling after the stride, voxel edge in metres (0 = off).
  double voxel_size_m = 0.0;
  /// Distance filtration on the Euclidean range |p| (the paper's wording) instead of the depth
  /// z; the range itself is SensorConfig::min_depth_m .. max_depth_m.
  bool euclidean_range = false;

  /// Throws std::invalid_argument for a non-positive stride or a negative voxel.
  void Validate() const;
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("sample_angle_deg", self.sample_angle_deg);
    v("voxel_size_m", self.voxel_size_m);
    v("euclidean_range", self.euclidean_range);
  }
};

/// Organized (cell-grid) method. Every depth-dependent tolerance below is a multiple of the
/// sensor's sigma(z) (SensorConfig::depth_noise).
struct OrganizedConfig {
  /// Cell edge on the sampled grid, samples (5 samples = 1.09 deg at the default sampling).
  int cell_size_samples = 5;
  /// A cell is a planarity candidate only when this fraction of its sampled pixels is valid.
  double min_valid_fraction = 0.5;
  /// Planarity test: the cell's RMS residual to its own fit must be below factor * sigma(z).
  double planarity_sigma_factor = 2.0;
  /// Use the 3x3-neighbourhood fit of planar cells as a cell's normal for seeding and the angle
  /// test (far cells hold few, quantized points).
  bool smooth_normals = false;
  /// Region growing: maximum angle between a cell's normal and the region's normal, degrees.
  double merge_angle_deg = 25.0;
  /// Region growing: a cell's RMS distance to the region plane must be below
  /// merge_offset_m + merge_sigma_factor * sigma(z).
  double merge_offset_m = 0.005;
  /// Region growing: noise multiple in the cell-to-region distance tolerance.
  double merge_sigma_factor = 2.5;
  /// After merging, grow every region once more into unassigned planar cells using its refined
  /// plane (recovers far cells whose own normals are too noisy for the first growth).
  bool regrow = true;
  /// Region merging: maximum angle between two adjacent regions on the same plane, degrees.
  double region_merge_angle_deg = 8.0;
  /// Region merging: maximum centroid-to-other-plane distance of two same-plane regions, metres.
  double region_merge_offset_m = 0.04;
  /// Region merging: depth-noise multiple added to region_merge_offset_m, at each centroid's
  /// depth (far pieces of one plane disagree by more than a fixed distance). 0.5 keeps 48/50
  /// real redkitchen floors (1.0: 47/50); on six synth presets geometry-only F1 is 0.674 at 0.5
  /// and 0.682 at 1.0, so the value is a compromise, not a tuned optimum.
  double region_merge_sigma_factor = 0.5;
  /// Region merging: also merge same-plane regions separated only by occluders in front of the
  /// plane (e.g. the floor seen on both sides of a chair).
  bool region_merge_occluded = true;
  /// Pixel-level refinement of non-planar cells next to a plane (recovers thin planes).
  bool refine_boundaries = true;
  /// Refinement: a pixel joins an adjacent plane when within refine_sigma_factor * sigma(z).
  double refine_sigma_factor = 3.0;
  /// Plane completion: unclaimed pixels join the closest reported plane within
  /// complete_sigma_factor * sigma(z) (planes seen in pieces get their whole extent).
  bool complete_planes = true;
  /// Plane completion: noise multiple of the pixel-to-plane tolerance.
  double complete_sigma_factor = 2.5;
  /// Final refit: weight every point by 1 / sigma(z)^2 (maximum likelihood under the depth
  /// noise model) instead of equally; inliers and stats stay unweighted.
  bool weighted_refit = true;
  /// Final refit: robust reweighting passes after the weighted fit (0 = none), each dropping
  /// the points beyond refit_sigma_factor * sigma(z) of the previous fit.
  int refit_irls_passes = 1;
  /// Final refit: noise multiple of the robust reweighting's point-to-plane cut.
  double refit_sigma_factor = 2.5;
  /// Regions with fewer planar cells than this are dropped before refinement.
  int min_region_cells = 3;
  /// A reported plane covers at least this solid angle, square degrees of view at the principal
  /// point (converted to samples per frame; 15.35 deg^2 = 400 samples at f = 585 px).
  double min_plane_area_deg2 = 15.35;

  /// Throws std::invalid_argument for a value outside its meaningful range.
  void Validate() const;
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("cell_size_samples", self.cell_size_samples);
    v("min_valid_fraction", self.min_valid_fraction);
    v("planarity_sigma_factor", self.planarity_sigma_factor);
    v("smooth_normals", self.smooth_normals);
    v("merge_angle_deg", self.merge_angle_deg);
    v("merge_offset_m", self.merge_offset_m);
    v("merge_sigma_factor", self.merge_sigma_factor);
    v("regrow", self.regrow);
    v("region_merge_angle_deg", self.region_merge_angle_deg);
    v("region_merge_offset_m", self.region_merge_offset_m);
    v("region_merge_sigma_factor", self.region_merge_sigma_factor);
    v("region_merge_occluded", self.region_merge_occluded);
    v("refine_boundaries", self.refine_boundaries);
    v("refine_sigma_factor", self.refine_sigma_factor);
    v("complete_planes", self.complete_planes);
    v("complete_sigma_factor", self.complete_sigma_factor);
    v("weighted_refit", self.weighted_refit);
    v("refit_irls_passes", self.refit_irls_passes);
    v("refit_sigma_factor", self.refit_sigma_factor);
    v("min_region_cells", self.min_region_cells);
    v("min_plane_area_deg2", self.min_plane_area_deg2);
  }
};

/// The paper's iterated multi-plane RANSAC.
struct RansacConfig {
  /// Inlier threshold epsilon: point-to-plane distance, metres.
  double distance_threshold_m = 0.02;
  /// Upper bound on RANSAC iterations per plane.
  int max_iterations = 200;
  /// Probability of drawing at least one all-inlier sample; sets the adaptive iteration count.
  double confidence = 0.995;
  /// Stop after this many planes have been extracted (before the connectivity split).
  int max_planes = 20;
  /// A reported plane (or connected piece) has at least this many inlier points.
  int min_inliers = 300;
  /// Hypotheses are scored on at most this many randomly chosen remaining points (0 = all).
  int score_sample_size = 1500;
  /// Local sampling: the 2nd and 3rd sample points are drawn within this many sampled-grid steps
  /// of the first (NAPSAC-style; finds small planes with fewer draws). 0 = uniform (classic).
  int local_sampling_radius = 20;
  /// Split each plane's inliers into connected pieces on the sampled image grid.
  bool split_connected = true;
  /// Connectivity: inliers of pieces below min_inliers return to the pool for later planes.
  bool return_fragments = true;
  /// Connectivity: report every piece on the plane refitted to all inliers of its round instead
  /// of on its own fit: the wider support steadies small far pieces (a floor seen between
  /// furniture: 45.4 vs 41.4 of 50 redkitchen floors, mean of 12 seeds) and voxel-thinned
  /// clouds, whose pieces are mostly fragments.
  bool pieces_share_plane = true;
  /// Connectivity: neighbours on the sampled grid within this many grid steps are adjacent.
  int connectivity_radius = 1;
  /// Connectivity: adjacent inliers farther apart than this in 3D are not connected, metres.
  double connectivity_max_gap_m = 0.10;
  /// Least-squares refits per plane, each followed by recollecting the inliers of the refitted
  /// plane; stops early once the inlier set no longer grows. One refit stays tilted toward the
  /// hypothesis (the threshold truncates the noise on its side); 3 converge, more gain nothing
  /// on the redkitchen frames.
  int max_refits = 3;
  /// Seed of the deterministic random generator (same seed and input -> same planes).
  int seed = 42;
  /// Final fit of every reported plane weighted by 1 / sigma(z)^2 (maximum likelihood under the
  /// sensor's depth noise model) instead of equally; inliers and stats stay unweighted.
  bool weighted_refit = true;
  /// Final fit: robust reweighting passes after the weighted fit (0 = none), each dropping the
  /// points beyond refit_sigma_factor * sigma(z) of the previous fit (the strips of crossing
  /// surfaces that the inlier band catches, e.g. the top of a table's sides).
  int refit_irls_passes = 1;
  /// Final fit: noise multiple of the robust reweighting's point-to-plane cut.
  double refit_sigma_factor = 2.5;

  /// Throws std::invalid_argument for a value outside its meaningful range.
  void Validate() const;
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("distance_threshold_m", self.distance_threshold_m);
    v("max_iterations", self.max_iterations);
    v("confidence", self.confidence);
    v("max_planes", self.max_planes);
    v("min_inliers", self.min_inliers);
    v("score_sample_size", self.score_sample_size);
    v("local_sampling_radius", self.local_sampling_radius);
    v("split_connected", self.split_connected);
    v("return_fragments", self.return_fragments);
    v("pieces_share_plane", self.pieces_share_plane);
    v("connectivity_radius", self.connectivity_radius);
    v("connectivity_max_gap_m", self.connectivity_max_gap_m);
    v("max_refits", self.max_refits);
    v("seed", self.seed);
    v("weighted_refit", self.weighted_refit);
    v("refit_irls_passes", self.refit_irls_passes);
    v("refit_sigma_factor", self.refit_sigma_factor);
  }
};

/// Configuration of the geometric estimator.
struct PlaneDetectorConfig {
  /// Plane-extraction method.
  Method method = Method::kOrganized;
  /// Down-sampling and distance filtration (both methods).
  PreprocessConfig preprocess;
  /// Organized method parameters.
  OrganizedConfig organized;
  /// RANSAC method parameters.
  RansacConfig ransac;

  /// Validates all nested configs; throws std::invalid_argument naming the bad field.
  void Validate() const;
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("method", self.method);
    v("preprocess", self.preprocess);
    v("organized", self.organized);
    v("ransac", self.ransac);
  }
};

/// The geometric estimator: finds the planes of one depth image. Keeps scratch buffers between
/// calls, so use one instance per thread.
class PlaneDetector {
 public:
  /// Validates `config` and `sensor` (throws std::invalid_argument naming the field). `sensor`
  /// gives the depth range of the distance filtration and sigma(z) of every noise tolerance.
  explicit PlaneDetector(const PlaneDetectorConfig& config = {}, const SensorConfig& sensor = {});
  ~PlaneDetector();
  PlaneDetector(const PlaneDetector& other);
  PlaneDetector& operator=(const PlaneDetector& other);
  PlaneDetector(PlaneDetector&&) noexcept;
  PlaneDetector& operator=(PlaneDetector&&) noexcept;

  /// Detects planes in `depth` (raw values with their scale; raw 0 and 65535 are invalid).
  /// `camera` holds the intrinsics of `depth`; its width/height must equal the image's, else
  /// std::invalid_argument. Returns canonical camera-frame planes (d > 0) sorted by inlier count,
  /// largest first, with id == index; an empty list when nothing planar is found.
  PlaneDetectionResult Detect(const DepthImage& depth, const PinholeCamera& camera);

  /// The validated configuration.
  const PlaneDetectorConfig& config() const { return config_; }
  /// The validated sensor (noise model and depth range).
  const SensorConfig& sensor() const { return sensor_; }

 private:
  struct Scratch;
  PlaneDetectorConfig config_;
  SensorConfig sensor_;
  std::unique_ptr<Scratch> scratch_;
};

}  // namespace strux::detection

namespace strux {
template <>
struct EnumNames<detection::Method> {
  static constexpr std::array<std::pair<detection::Method, const char*>, 2> kTable{
      {{detection::Method::kOrganized, "organized"}, {detection::Method::kRansac, "ransac"}}};
};
}  // namespace strux
