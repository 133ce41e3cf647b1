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

std::vector<std::vector<int32_t>> GatherInliers(const SampleGrid& grid, int min_samples,
                                                const OrganizedScratch& s,
                                                std::vector<int>* out_of_region) {
  out_of_region->assign(s.regions.size(), -1);
  std::vector<std::vector<int32_t>> pixels;
  for (size_t r = 0; r < s.regions.size(); ++r) {
    if (!s.regions[r].alive || s.regions[r].stats.count < min_samples) continue;
    (*out_of_region)[r] = static_cast<int>(pixels.size());
    // stats.count is exactly the number of the region's valid samples; one spare slot takes the
    // branch-free store of a trailing invalid sample.
    pixels.emplace_back(static_cast<size_t>(s.regions[r].stats.count) + 1);
  }
  if (pixels.empty()) return pixels;
  std::vector<int32_t*> out(pixels.size());
  for (size_t o = 0; o < pixels.size(); ++o) out[o] = pixels[o].data();
  const int cs = grid.cell_samples, st = grid.stride_px;
  // One row-major sweep, so every plane's inliers come out sorted without a sort.
  for (int j = 0; j < grid.rows; ++j) {
    const float* zrow = s.z.data() + static_cast<size_t>(j) * grid.cols;
    const int32_t* lrow = s.pixel_region.data() + static_cast<size_t>(j) * grid.cols;
    const int32_t base = static_cast<int32_t>(j * st) * grid.width;
    const int gy = j / cs;
    for (int gx = 0; gx < grid.cells_x; ++gx) {
      const int c = gy * grid.cells_x + gx;
      const int i0 = gx * cs, i1 = std::min(grid.cols, i0 + cs);
      if (s.label[c] >= 0) {
        const int o = (*out_of_region)[s.label[c]];
        if (o < 0) continue;
        int32_t* dst = out[o];
        for (int i = i0; i < i1; ++i) {
          *dst = base + i * st;
          dst += zrow[i] > 0.0f ? 1 : 0;
        }
        out[o] = dst;
      } else if (s.refined[c]) {
        for (int i = i0; i < i1; ++i) {
          if (lrow[i] < 0) continue;
          const int o = (*out_of_region)[lrow[i]];
          if (o >= 0) *out[o]++ = base + i * st;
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
  auto add_points = [&](const RefitPass& pass, CentredPlaneStats& sums) {
    const WorkPlane P{pass.plane.normal.cast<float>(), static_cast<float>(pass.plane.d)};
    // Cells of a planar region (sigma(z) barely varies inside one) enter through their mean and
    // covariance with the weight at their mean depth; the cut applies to their RMS distance.
    for (const int32_t c : R.cells) {
      const double sigma = s.cell_sigma[c];
      if (!pass.Keeps(CellMeanSquaredDistance(s, c, P), sigma)) continue;
      const float* m = &s.cell_mean[3 * static_cast<size_t>(c)];
      const float* cv = &s.cell_cov[6 * static_cast<size_t>(c)];
      Eigen::Matrix3d cov;
      cov << cv[0], cv[1], cv[2], cv[1], cv[3], cv[4], cv[2], cv[4], cv[5];
      sums.AddMoments(s.sums[c].n / (sigma * sigma), Eigen::Vector3d(m[0], m[1], m[2]), cov);
    }
    // Samples assigned one by one (boundary refinement and completion).
    for (const int32_t k : R.samples) {
      const int i = k % grid.cols, j = k / grid.cols;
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
