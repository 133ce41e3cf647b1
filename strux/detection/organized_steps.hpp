#pragma once
/// \file organized_steps.hpp
/// Private to strux::detection: the steps of the organized (cell-grid) detector, each a function
/// that a test can call. DetectOrganized (organized.cpp) runs them in the order of the paper's
/// geometric estimator, CAPE / PEAC style:
///   1. SampleDepth + AccumulateCellSums: down-sampling, distance filtration, per-cell sums,
///   2. FitCells: per-cell least-squares plane and planarity test against sigma(z),
///   3. OrderSeeds + GrowRegions: region growing from the flattest cells,
///   4. MergeRegions: regions on one plane (touching, or separated only by occluders),
///   5. Regrow: the merged planes collect the planar cells left over,
///   6. RefineBoundaries + CompletePlanes: pixel-level assignment of non-planar cells,
///   7. GatherInliers + RefitPlanes: inliers in row-major order, the weighted refit.
/// Not installed; not included outside strux/detection/*.cpp and its tests.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "strux/detection/plane_detector.hpp"
#include "strux/geometry/plane.hpp"
#include "strux/geometry/sensor.hpp"

namespace strux::detection::internal {

/// The sampled grid of one frame. Sample (i, j) is pixel (i stride, j stride); cells are squares
/// of cell_samples x cell_samples samples (the last row and column may be smaller). The stride
/// comes from an angle (PreprocessConfig::sample_angle_deg), so one scene at any resolution with
/// the same field of view gives the same grid.
struct SampleGrid {
  int width = 0;         ///< Image width, pixels.
  int height = 0;        ///< Image height, pixels.
  int stride_px = 1;     ///< Pixels between samples in u and v.
  int cols = 0;          ///< Samples per row.
  int rows = 0;          ///< Sample rows.
  int cell_samples = 1;  ///< Cell edge, samples.
  int cells_x = 0;       ///< Cells per row.
  int cells_y = 0;       ///< Cell rows.
  int num_cells() const { return cells_x * cells_y; }
  /// Samples of cell c along u as [begin, end).
  int CellCol0(int c) const { return (c % cells_x) * cell_samples; }
  int CellCol1(int c) const { return std::min(cols, CellCol0(c) + cell_samples); }
  /// Samples of cell c along v as [begin, end).
  int CellRow0(int c) const { return (c / cells_x) * cell_samples; }
  int CellRow1(int c) const { return std::min(rows, CellRow0(c) + cell_samples); }
};

/// The grid for `camera` (stride from sample_angle_deg, cell edge in samples).
SampleGrid MakeSampleGrid(const PinholeCamera& camera, const PreprocessConfig& pre,
                          const OrganizedConfig& cfg);

/// Per-cell running sums in float (10 values): the hot per-sample loop accumulates these, and
/// ToStats turns them into PlaneStats for everything downstream.
struct CellSums {
  float n, sx, sy, sz, sxx, sxy, sxz, syy, syz, szz;
};

/// The cell's sums as PlaneStats (double). Inline: growth merges one per joining cell.
inline PlaneStats ToStats(const CellSums& c) {
  PlaneStats s;
  s.count = c.n;
  s.sum = Eigen::Vector3d(c.sx, c.sy, c.sz);
  s.sum_outer << c.sxx, c.sxy, c.sxz, c.sxy, c.syy, c.syz, c.sxz, c.syz, c.szz;
  return s;
}

/// A plane in the working form of region growing (float, camera frame, normal to the camera).
struct WorkPlane {
  Eigen::Vector3f n = Eigen::Vector3f::UnitZ();
  float d = 0.0f;
  float Distance(const Eigen::Vector3f& p) const { return n.dot(p) + d; }
};

/// One region of cells (and later pixels) on one plane.
struct Region {
  PlaneStats stats;              ///< Sums of the region's cells and assigned pixels.
  WorkPlane plane;               ///< Current least-squares fit.
  double count_at_fit = 0.0;     ///< stats.count when `plane` was fitted.
  std::vector<int32_t> cells;    ///< Cells of the region.
  std::vector<int32_t> samples;  ///< Samples (j cols + i) added one by one (steps 6a, 6b).
  int parent = -1;               ///< Union-find parent during merging (-1 = root).
  int merged_into = -1;          ///< Region this one was folded into (-1 = none).
  bool alive = true;             ///< False once merged into another region.
  void Refit();                  ///< plane = least-squares fit of stats.
};

/// Reusable buffers and per-frame state of the organized method (kept between frames).
struct OrganizedScratch {
  std::vector<float> x_of_col;        ///< (u - cx) / fx per sample column.
  std::vector<float> y_of_row;        ///< (v - cy) / fy per sample row.
  std::vector<float> z;               ///< Metric depth per sample (0 = invalid / filtered).
  std::vector<float> row_terms;       ///< 10 per sample column: one cell row's column sums.
  std::vector<CellSums> sums;         ///< Per-cell sums.
  std::vector<uint8_t> planar;        ///< Cell passed the planarity test.
  std::vector<float> cell_normal;     ///< 3 per cell, toward the camera.
  std::vector<float> cell_mean;       ///< 3 per cell, metres.
  std::vector<float> cell_cov;        ///< 6 per cell (xx, xy, xz, yy, yz, zz), m^2.
  std::vector<float> cell_mse;        ///< Own-fit mean squared residual per cell, m^2.
  std::vector<float> cell_sigma;      ///< sigma(z) at the cell's mean depth, metres.
  std::vector<float> seed_normal;     ///< 3 per cell: normal used for seeding / the angle test.
  std::vector<float> seed_score;      ///< Seed priority (lower first).
  std::vector<int32_t> order;         ///< Planar cells in seed order.
  std::vector<uint64_t> sort_keys;    ///< (score bits, cell) keys for sorting `order`.
  std::vector<uint64_t> sort_tmp;     ///< Radix sort buffer.
  std::vector<int32_t> label;         ///< Region of each cell (-1 none).
  std::vector<uint8_t> seeded;        ///< Cell already used as a seed.
  std::vector<int32_t> queue;         ///< Growth queue of cells.
  std::vector<uint8_t> refined;       ///< Cell's samples were assigned one by one.
  std::vector<int32_t> pixel_region;  ///< Region of each sample of a refined cell (-1 none).
  std::vector<Region> regions;        ///< Regions of the current frame.
  std::vector<std::vector<int32_t>> spare_lists;  ///< Emptied lists of earlier regions, reused.
};

/// Step 1a: metric depth of every sample (0 for invalid raw 0 / 65535 and outside the sensor's
/// range; range on z, or on |p| with `euclidean_range`), and the ray factors of each sample.
void SampleDepth(const DepthImage& depth, const PinholeCamera& camera, const SampleGrid& grid,
                 const SensorConfig& sensor, bool euclidean_range, OrganizedScratch& s);

/// Step 1b: per-cell running sums of the back-projected samples (camera frame).
void AccumulateCellSums(const SampleGrid& grid, OrganizedScratch& s);

/// Smallest and second eigenvalue of a symmetric PSD 3x3 matrix and the unit eigenvector of the
/// smallest, without trigonometry (Newton on the characteristic polynomial from 0, which
/// converges monotonically to the smallest root). False when ill-conditioned, and false with
/// *above_limit set (without the eigenvector) when the smallest eigenvalue certainly exceeds
/// max_l0.
bool SmallestEigen(const Eigen::Matrix3f& cov, float* l0, float* l1, Eigen::Vector3f* v,
                   double max_l0 = std::numeric_limits<double>::infinity(),
                   bool* above_limit = nullptr);

/// Matrices per SmallestEigenBatch call.
constexpr int kEigenBatch = 4;

/// SmallestEigen of kEigenBatch matrices at once (with SSE2 two per operation, and two such
/// chains side by side: about twice the throughput): for each k, ok[k] and the outputs are those
/// of SmallestEigen(cov[k], &l0[k], &l1[k], &v[k], max_l0[k], &above_limit[k]), bit for bit;
/// the outputs of a failed solve are left unchanged.
void SmallestEigenBatch(const Eigen::Matrix3f cov[kEigenBatch], const double max_l0[kEigenBatch],
                        float l0[kEigenBatch], float l1[kEigenBatch],
                        Eigen::Vector3f v[kEigenBatch], bool ok[kEigenBatch],
                        bool above_limit[kEigenBatch]);

/// Step 2: fits every cell with enough valid samples and marks it planar when its RMS residual
/// is below planarity_sigma_factor * sigma(z) and its points are not on a line.
void FitCells(const SampleGrid& grid, const OrganizedConfig& cfg, const DepthNoiseModel& noise,
              OrganizedScratch& s);

/// Step 3a: seed normals (the cell's own, or the fit of its planar 3x3 block with
/// smooth_normals) and the planar cells sorted by seed score (flattest first).
void OrderSeeds(const SampleGrid& grid, const OrganizedConfig& cfg, const DepthNoiseModel& noise,
                OrganizedScratch& s);

/// Mean squared distance of cell c's points to `plane` (from its covariance, O(1)). Inline:
/// growth and the refit call it for every candidate cell.
inline float CellMeanSquaredDistance(const OrganizedScratch& s, int c, const WorkPlane& p) {
  const float* cv = &s.cell_cov[6 * static_cast<size_t>(c)];
  const float* m = &s.cell_mean[3 * static_cast<size_t>(c)];
  const Eigen::Vector3f& n = p.n;
  const float var = n.x() * n.x() * cv[0] + n.y() * n.y() * cv[3] + n.z() * n.z() * cv[5] +
                    2.0f * (n.x() * n.y() * cv[1] + n.x() * n.z() * cv[2] + n.y() * n.z() * cv[4]);
  const float off = n.x() * m[0] + n.y() * m[1] + n.z() * m[2] + p.d;
  return var + off * off;
}

/// Grows region `rid` from the cells in s.queue over the 4-neighbour cell graph: a free planar
/// neighbour joins when its normal (from `normals`) is within acos(cos_min) of the region's
/// plane and its points lie within merge_offset_m + merge_sigma_factor * sigma(z) of it.
void GrowRegion(const SampleGrid& grid, const OrganizedConfig& cfg, int rid,
                const std::vector<float>& normals, float cos_min, bool refit_while_growing,
                OrganizedScratch& s);

/// Step 3b: region growing from every seed in order; regions of fewer than min_region_cells
/// cells release their cells. Fills s.regions and s.label.
void GrowRegions(const SampleGrid& grid, const OrganizedConfig& cfg, OrganizedScratch& s);

/// True when regions A and B lie on one plane: normals within acos(cos_rmerge) (from
/// region_merge_angle_deg), each centroid within region_merge_offset_m +
/// region_merge_sigma_factor sigma(z) of the other's plane (z: that centroid's depth). Inline:
/// merging tests most pairs of regions, and most fail on the normals.
inline bool SamePlane(const OrganizedConfig& cfg, const DepthNoiseModel& noise, float cos_rmerge,
                      const Region& A, const Region& B) {
  if (A.plane.n.dot(B.plane.n) < cos_rmerge) return false;
  const Eigen::Vector3f ca = (A.stats.sum / A.stats.count).cast<float>();
  const Eigen::Vector3f cb = (B.stats.sum / B.stats.count).cast<float>();
  // The tolerance grows with the depth noise where it is tested: far pieces of one wall
  // disagree by several sigma(z) (and real depth is distorted by centimetres at range).
  const float off = static_cast<float>(cfg.region_merge_offset_m);
  const float k = static_cast<float>(cfg.region_merge_sigma_factor);
  return std::abs(B.plane.Distance(ca)) < off + k * noise.Sigma(ca.z()) &&
         std::abs(A.plane.Distance(cb)) < off + k * noise.Sigma(cb.z());
}

/// cos(angle_deg) as float.
float CosDeg(double angle_deg);

/// Step 4: merges regions on one plane that touch (within one cell) or, with
/// region_merge_occluded, whose straight path in the image crosses only things in front of the
/// plane; refits the merged regions.
void MergeRegions(const SampleGrid& grid, const PinholeCamera& camera, const OrganizedConfig& cfg,
                  const DepthNoiseModel& noise, OrganizedScratch& s);

/// Step 5: every region grows once more into free planar cells with its merged plane (normals
/// within twice merge_angle_deg).
void Regrow(const SampleGrid& grid, const OrganizedConfig& cfg, OrganizedScratch& s);

/// Step 6a: samples of the non-planar cells bordering a region join the closest adjacent region
/// within refine_sigma_factor * sigma(z).
void RefineBoundaries(const SampleGrid& grid, const OrganizedConfig& cfg,
                      const DepthNoiseModel& noise, OrganizedScratch& s);

/// Step 6b: every still unclaimed sample joins the closest reportable plane (at most 32, the
/// largest) within complete_sigma_factor * sigma(z).
void CompletePlanes(const SampleGrid& grid, const OrganizedConfig& cfg,
                    const DepthNoiseModel& noise, int min_samples, OrganizedScratch& s);

/// Step 7a: the inlier pixels (row-major full-resolution indices) of every region with at least
/// `min_samples` samples; `out_of_region[r]` is region r's output index or -1.
std::vector<std::vector<int32_t>> GatherInliers(const SampleGrid& grid, int min_samples,
                                                const OrganizedScratch& s,
                                                std::vector<int>* out_of_region);

/// Step 7b: the weighted refit (plane_refit.hpp) of region r: cells enter through their moments
/// at their mean depth's weight, refined and completed samples one by one.
Plane RefitRegion(const SampleGrid& grid, const OrganizedConfig& cfg, const DepthNoiseModel& noise,
                  int r, const OrganizedScratch& s);

/// The minimum plane size in samples for `grid`: min_plane_area_deg2 over the solid angle of one
/// sample at the principal point (at least 3).
int MinPlaneSamples(const SampleGrid& grid, const PinholeCamera& camera,
                    const OrganizedConfig& cfg);

}  // namespace strux::detection::internal
