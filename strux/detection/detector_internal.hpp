#pragma once
/// \file detector_internal.hpp
/// Private to strux::detection: the two method implementations and their scratch buffers.
/// Not installed, not included outside strux/detection/*.cpp.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "strux/detection/organized_steps.hpp"
#include "strux/detection/plane_detector.hpp"
#include "strux/geometry/random.hpp"
#include "strux/geometry/sensor.hpp"

namespace strux::detection::internal {

/// Reusable buffers of the RANSAC method.
struct RansacScratch {
  std::vector<float> x, y, z;          ///< Filtered, down-sampled points (SoA), camera frame.
  std::vector<int32_t> pixel;          ///< Full-resolution pixel index of each point.
  std::vector<int32_t> grid_of_point;  ///< Sampled-grid index of each point.
  std::vector<int32_t> point_of_grid;  ///< Point index at each sampled-grid cell (-1 none).
  std::vector<int32_t> remaining;      ///< Indices of points not yet assigned.
  std::vector<float> rx, ry, rz;       ///< Coordinates of `remaining`, compacted alongside.
  std::vector<uint8_t> mask;           ///< Inlier flags over `remaining`.
  std::vector<int32_t> inliers;        ///< Inliers of the current plane.
  std::vector<int32_t> stamp;          ///< Per point: round in which it was an inlier.
  std::vector<int32_t> visited;        ///< Per point: round in which BFS visited it.
  std::vector<int32_t> queue;          ///< BFS queue.
  std::vector<int32_t> piece;          ///< Per point: connected piece within its round.
  std::vector<int32_t> piece_sizes;    ///< Points per piece of the current round.
  std::vector<float> sx, sy, sz;       ///< Scoring subset (SoA).
  std::vector<int64_t> voxel_keys;     ///< Voxel keys (voxel down-sampling).
  std::vector<int32_t> voxel_order;    ///< Sort order of voxel keys.
};

/// Organized cell-grid detector (see plane_detector.hpp). Returns unsorted planes.
std::vector<DetectedPlane> DetectOrganized(const DepthImage& depth, const PinholeCamera& camera,
                                           const PreprocessConfig& pre, const OrganizedConfig& cfg,
                                           const SensorConfig& sensor, OrganizedScratch& scratch);

/// The paper's multi-plane RANSAC (see plane_detector.hpp): SamplePoints, then per plane
/// FindBestHypothesis, RefineAndCollect, SplitConnected, FitPlane and EmitPlane. Returns unsorted
/// planes.
std::vector<DetectedPlane> DetectRansac(const DepthImage& depth, const PinholeCamera& camera,
                                        const PreprocessConfig& pre, const RansacConfig& cfg,
                                        const SensorConfig& sensor, RansacScratch& scratch);

// ---- The steps of DetectRansac (ransac.cpp), declared for the unit tests. ----

/// The sampled image grid of the RANSAC method (every stride-th pixel), padded by `pad` empty
/// cells on every side so that neighbour lookups are fixed index offsets without bounds checks.
struct RansacGrid {
  int width = 0;   ///< Sampled columns.
  int height = 0;  ///< Sampled rows.
  int pad = 0;     ///< Empty cells on every side (the connectivity radius).
  /// Columns of the padded grid.
  int padded_width() const { return width + 2 * pad; }
};

/// A RANSAC plane hypothesis n . p + d = 0 (float, as the point buffers) and its support.
struct RansacHypothesis {
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();  ///< Unit normal, camera frame.
  float d = 0.0f;                                     ///< Offset, metres.
  int subset_inliers = 0;  ///< Points of the scoring subset within the inlier threshold.
  int subset_size = 0;     ///< Points in the scoring subset.
};

/// Connected pieces of one plane's inliers (SplitConnected).
struct ConnectedPieces {
  std::vector<std::vector<int32_t>> kept;  ///< Pieces of >= min_inliers points, inlier order.
  std::vector<int32_t> fragments;          ///< Points of the smaller pieces, inlier order.
};

/// Step 1, the paper's P_d and P_f: stride down-sampling, distance filtration to the sensor's
/// range (depth z, or |p| with pre.euclidean_range), back-projection and the optional voxel grid
/// (first point of every occupied voxel). Fills the point buffers of `s` and puts every point in
/// the pool of unassigned points. `pad` is the padding of the returned grid.
RansacGrid SamplePoints(const DepthImage& depth, const PinholeCamera& camera,
                        const PreprocessConfig& pre, const SensorConfig& sensor, int pad,
                        RansacScratch& s);

/// RANSAC's iteration count k = log(1 - p) / log(1 - w^3) (rounded up) for `log_fail` =
/// log(1 - p) and inlier ratio w: enough 3-point draws to hit one all-inlier sample with
/// probability p. 0 for w >= 1; the largest long for w <= 0.
long RequiredIterations(double inlier_ratio, double log_fail);

/// Step 2: the best plane through 3 unassigned points (locally sampled when
/// cfg.local_sampling_radius > 0), scored on a random subset of the pool, with the adaptive
/// iteration count. std::nullopt when the pool is smaller than cfg.min_inliers or when the best
/// plane, scaled from the subset to the pool, has fewer than half of cfg.min_inliers points (the
/// largest plane left is too small).
std::optional<RansacHypothesis> FindBestHypothesis(const RansacConfig& cfg, const RansacGrid& grid,
                                                   Rng& rng, RansacScratch& s);

/// Step 3: the pool points within cfg.distance_threshold_m of `h` into s.inliers, then up to
/// cfg.max_refits times a least-squares refit on them and the pool points within the threshold
/// of the refitted plane (s.inliers, in point order = row-major pixel order), until the inlier
/// set stops growing. Returns the last refitted plane (`h` itself when the first inlier set
/// cannot be fitted).
Plane RefineAndCollect(const RansacHypothesis& h, const RansacConfig& cfg, RansacScratch& s);

/// Step 4: splits s.inliers (all marked s.stamp[i] == round) into pieces connected on the sampled
/// grid (neighbours within cfg.connectivity_radius grid steps and cfg.connectivity_max_gap_m in
/// 3D).
ConnectedPieces SplitConnected(const RansacConfig& cfg, const RansacGrid& grid, int round,
                               RansacScratch& s);

/// Step 5a: the plane of `points` (indices into the point buffers): least squares, then with
/// cfg.weighted_refit the maximum-likelihood plane under the sensor's noise (RefitWeighted:
/// weights 1 / sigma(z)^2, cfg.refit_irls_passes robust passes cutting at cfg.refit_sigma_factor
/// sigma(z)). std::nullopt for fewer than 3 points.
std::optional<Plane> FitPlane(const std::vector<int32_t>& points, const RansacConfig& cfg,
                              const SensorConfig& sensor, const RansacScratch& s);

/// Step 5b: the reported plane of points `members` on `plane` (FitPlane of the piece, or of all
/// inliers of its round with cfg.pieces_share_plane): inliers, stats, centroid and extent of the
/// members, RMSE against `plane`. std::nullopt for fewer than 3 points.
std::optional<DetectedPlane> EmitPlane(const std::vector<int32_t>& members, const Plane& plane,
                                       const RansacScratch& s);

}  // namespace strux::detection::internal
