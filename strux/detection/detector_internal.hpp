#pragma once
/// \file detector_internal.hpp
/// Private to strux::detection: the two method implementations and their scratch buffers.
/// Not installed, not included outside strux/detection/*.cpp.

#include <cstdint>
#include <vector>

#include "strux/detection/plane_detector.hpp"

namespace strux::detection::internal {

/// Per-cell running sums of the organized method, float SoA-free struct (10 floats).
struct CellSums {
  float n, sx, sy, sz, sxx, sxy, sxz, syy, syz, szz;
};

/// Reusable buffers of the organized method (sized on first use, kept between frames).
struct OrganizedScratch {
  std::vector<float> x_of_col;        ///< (u - cx) / fx per sampled column.
  std::vector<float> z;               ///< Depth of each sampled pixel (0 = invalid), sampled grid.
  std::vector<CellSums> sums;         ///< Per cell sums.
  std::vector<int32_t> label;         ///< Region of each cell (-1 none).
  std::vector<uint8_t> planar;        ///< Cell passed the planarity test.
  std::vector<uint8_t> seeded;        ///< Cell already used as a seed.
  std::vector<float> cell_normal;     ///< 3 per cell.
  std::vector<float> cell_mean;       ///< 3 per cell.
  std::vector<float> cell_cov;        ///< 6 per cell (xx, xy, xz, yy, yz, zz).
  std::vector<float> cell_mse;        ///< Own-fit mean squared residual per cell, m^2.
  std::vector<float> cell_sigma;      ///< sigma(z) at the cell's mean depth, metres.
  std::vector<float> smooth_normal;   ///< 3 per cell: 3x3-neighbourhood normal.
  std::vector<float> seed_score;      ///< Seed priority (lower first).
  std::vector<int32_t> order;         ///< Planar cells sorted by seed score.
  std::vector<uint64_t> sort_keys;    ///< (score bits, cell) keys for sorting `order`.
  std::vector<int32_t> queue;         ///< BFS queue of cells.
  std::vector<uint8_t> refined;       ///< Cell went through pixel-level refinement.
  std::vector<int32_t> pixel_region;  ///< Region of each refined sampled pixel (-1 none).
};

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
                                           OrganizedScratch& scratch);

/// The paper's multi-plane RANSAC (see plane_detector.hpp). Returns unsorted planes.
std::vector<DetectedPlane> DetectRansac(const DepthImage& depth, const PinholeCamera& camera,
                                        const PreprocessConfig& pre, const RansacConfig& cfg,
                                        RansacScratch& scratch);

}  // namespace strux::detection::internal
