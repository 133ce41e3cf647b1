/// \file organized.cpp
/// The organized (cell-grid) geometric estimator, CAPE / PEAC style. DetectOrganized is the
/// paper's geometric estimator as a script of the steps in organized_steps.hpp: down-sampling
/// and distance filtration, cell statistics, region growing, merging, pixel-level assignment and
/// the weighted refit.

#include <algorithm>
#include <cmath>

#include "strux/detection/detector_internal.hpp"
#include "strux/detection/organized_steps.hpp"
#include "strux/geometry/plane_refit.hpp"

namespace strux::detection::internal {

namespace {

/// What GatherInliers does with the samples of one cell.
enum CellOutput : int32_t { kNoOutput = -1, kPerSample = -2 };

/// Per cell: the output plane of its region (>= 0; every valid sample goes there), kPerSample
/// for a refined cell (each sample's own region) or kNoOutput; and whether every sample of the
/// cell is valid (so a row of it is one arithmetic run of pixel indices).
void ClassifyCells(const SampleGrid& grid, const OrganizedScratch& s,
                   const std::vector<int>& out_of_region, std::vector<int32_t>* output,
                   std::vector<uint8_t>* full) {
  output->resize(grid.num_cells());
  full->resize(grid.num_cells());
  for (int c = 0; c < grid.num_cells(); ++c) {
    const int l = s.label[c];
    (*output)[c] = l >= 0 ? out_of_region[l] : (s.refined[c] ? kPerSample : kNoOutput);
    const int area = (grid.CellCol1(c) - grid.CellCol0(c)) * (grid.CellRow1(c) - grid.CellRow0(c));
    (*full)[c] = s.sums[c].n == static_cast<float>(area);
  }
}

}  // namespace

std::vector<std::vector<int32_t>> GatherInliers(const SampleGrid& grid, int min_samples,
                                                const OrganizedScratch& s,
                                                std::vector<int>* out_of_region) {
  out_of_region->assign(s.regions.size(), -1);
  std::vector<std::vector<int32_t>> pixels;
  pixels.reserve(s.regions.size());
  for (size_t r = 0; r < s.regions.size(); ++r) {
    if (!s.regions[r].alive || s.regions[r].stats.count < min_samples) continue;
    (*out_of_region)[r] = static_cast<int>(pixels.size());
    // stats.count is exactly the number of the region's valid samples; one spare slot takes the
    // branch-free store of a trailing invalid sample.
    pixels.emplace_back(static_cast<size_t>(s.regions[r].stats.count) + 1);
  }
  if (pixels.empty()) return pixels;
  std::vector<int32_t> output;
  std::vector<uint8_t> full;
  ClassifyCells(grid, s, *out_of_region, &output, &full);
  std::vector<int32_t*> out(pixels.size());
  for (size_t o = 0; o < pixels.size(); ++o) out[o] = pixels[o].data();
  const int cs = grid.cell_samples, st = grid.stride_px;
  // One row-major sweep, so every plane's inliers come out sorted without a sort.
  for (int j = 0; j < grid.rows; ++j) {
    const float* zrow = s.z.data() + static_cast<size_t>(j) * grid.cols;
    const int32_t* lrow = s.pixel_region.data() + static_cast<size_t>(j) * grid.cols;
    const int32_t base = static_cast<int32_t>(j * st) * grid.width;
    const int c0 = (j / cs) * grid.cells_x;
    for (int gx = 0; gx < grid.cells_x; ++gx) {
      const int c = c0 + gx, o = output[c];
      const int i0 = gx * cs;
      if (o >= 0 && full[c]) {
        // A run of full cells of one plane: every sample is an inlier.
        while (gx + 1 < grid.cells_x && output[c0 + gx + 1] == o && full[c0 + gx + 1]) ++gx;
        const int n = std::min(grid.cols, (gx + 1) * cs) - i0;
        int32_t* dst = out[o];
        for (int t = 0; t < n; ++t) dst[t] = base + (i0 + t) * st;
        out[o] = dst + n;
      } else if (o >= 0) {
        int32_t* dst = out[o];
        for (int i = i0; i < std::min(grid.cols, i0 + cs); ++i) {
          *dst = base + i * st;
          dst += zrow[i] > 0.0f ? 1 : 0;
        }
        out[o] = dst;
      } else if (o == kPerSample) {
        for (int i = i0; i < std::min(grid.cols, i0 + cs); ++i) {
          if (lrow[i] < 0) continue;
          const int r = (*out_of_region)[lrow[i]];
          if (r >= 0) *out[r]++ = base + i * st;
        }
      }
    }
  }
  for (size_t o = 0; o < pixels.size(); ++o) pixels[o].resize(out[o] - pixels[o].data());
  return pixels;
}

Plane RefitRegion(const SampleGrid& grid, const OrganizedConfig& cfg, const DepthNoiseModel& noise,
                  int r, const OrganizedScratch& s) {
  const Region& R = s.regions[r];
  const auto start = R.stats.Fit();
  if (!start) return Plane{};
  const RefitOptions options{cfg.refit_irls_passes, cfg.refit_sigma_factor};
  // Sample k = j cols + i: the row from a double product, exact for any image size (the
  // quotient is at least 0.5 / cols from an integer), instead of an integer division.
  const double inv_cols = 1.0 / grid.cols;
  auto add_points = [&](const RefitPass& pass, CentredPlaneStats& sums) {
    const WorkPlane P{pass.plane.normal.cast<float>(), static_cast<float>(pass.plane.d)};
    // Cells of a planar region (sigma(z) barely varies inside one) enter through their mean and
    // covariance with the weight at their mean depth; the cut applies to their RMS distance.
    MomentSums cells;
    for (const int32_t c : R.cells) {
      const double sigma = s.cell_sigma[c];
      if (!pass.Keeps(CellMeanSquaredDistance(s, c, P), sigma)) continue;
      cells.Add(s.sums[c].n / (sigma * sigma), &s.cell_mean[3 * static_cast<size_t>(c)],
                &s.cell_cov[6 * static_cast<size_t>(c)], sums.origin);
    }
    cells.AddTo(sums);
    // Samples assigned one by one (boundary refinement and completion).
    for (const int32_t k : R.samples) {
      const int j = static_cast<int>((k + 0.5) * inv_cols), i = k - j * grid.cols;
      const double z = s.z[k];
      const Eigen::Vector3d p(s.x_of_col[i] * z, s.y_of_row[j] * z, z);
      const double w = pass.Weight(p);
      if (w > 0.0) sums.Add(p, w);
    }
  };
  return RefitWeighted(start->plane, start->centroid, noise, options, add_points);
}

std::vector<DetectedPlane> DetectOrganized(const DepthImage& depth, const PinholeCamera& camera,
                                           const PreprocessConfig& pre, const OrganizedConfig& cfg,
                                           const SensorConfig& sensor, OrganizedScratch& s) {
  const DepthNoiseModel& noise = sensor.depth_noise;
  const SampleGrid grid = MakeSampleGrid(camera, pre, cfg);
  const int min_samples = MinPlaneSamples(grid, camera, cfg);
  // 1. Down-sampling and distance filtration (P_d, P_f), cell statistics.
  SampleDepth(depth, camera, grid, sensor, pre.euclidean_range, s);
  AccumulateCellSums(grid, s);
  // 2-3. Planar cells, seeds in order of flatness, region growing.
  FitCells(grid, cfg, noise, s);
  OrderSeeds(grid, cfg, noise, s);
  GrowRegions(grid, cfg, s);
  // 4-5. One region per plane, then the merged planes collect the cells left over.
  MergeRegions(grid, camera, cfg, noise, s);
  Regrow(grid, cfg, s);
  // 6. Pixel-level assignment of the non-planar cells.
  RefineBoundaries(grid, cfg, noise, s);
  CompletePlanes(grid, cfg, noise, min_samples, s);
  // 7. Inliers and the weighted refit of every plane large enough to report.
  std::vector<int> out_of_region;
  std::vector<std::vector<int32_t>> pixels = GatherInliers(grid, min_samples, s, &out_of_region);
  std::vector<DetectedPlane> planes;
  planes.reserve(pixels.size());
  for (size_t r = 0; r < s.regions.size(); ++r) {
    const int o = out_of_region[r];
    if (o < 0) continue;
    auto dp = DetectedPlaneFromStats(s.regions[r].stats, std::move(pixels[o]));
    if (!dp) continue;
    if (cfg.weighted_refit) ApplyRefit(*dp, RefitRegion(grid, cfg, noise, static_cast<int>(r), s));
    planes.push_back(std::move(*dp));
  }
  return planes;
}

}  // namespace strux::detection::internal
