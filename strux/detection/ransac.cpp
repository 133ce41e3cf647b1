/// \file ransac.cpp
/// The paper's geometric estimator: down-sampling (angular stride, optional voxel grid), distance
/// filtration, then iterated RANSAC plane extraction with least-squares refits (repeated while
/// the inlier set grows), followed by a split of every plane's inliers into spatially connected
/// pieces, each reported on the noise-weighted plane of its round. DetectRansac at the bottom
/// reads as that sequence; every step above it is its own function (declared in
/// detector_internal.hpp for the unit tests).
///
/// Speed: hypotheses are scored on a fixed random subset of the remaining points with an early
/// exit once they cannot beat the best score; the iteration count adapts to the best inlier
/// ratio (k = log(1 - p) / log(1 - w^3)); the draws come from strux::Rng (seeded, deterministic
/// on every platform).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "strux/detection/detector_internal.hpp"
#include "strux/geometry/plane_refit.hpp"

namespace strux::detection::internal {

namespace {

// ---- Step 1 helpers: the point buffers. ----

/// Stride down-sampling, distance filtration and back-projection into the point buffers.
void BackprojectSampled(const DepthImage& depth, const PinholeCamera& camera, int stride,
                        const SensorConfig& sensor, bool euclidean_range, const RansacGrid& grid,
                        RansacScratch& s) {
  s.x.clear();
  s.y.clear();
  s.z.clear();
  s.pixel.clear();
  s.grid_of_point.clear();
  const int W = depth.width();
  const int pw = grid.padded_width();
  const float inv_scale = static_cast<float>(1.0 / depth.depth_scale);
  const float zmin = static_cast<float>(sensor.min_depth_m);
  const float zmax = static_cast<float>(sensor.max_depth_m);
  const float fxi = static_cast<float>(1.0 / camera.fx), fyi = static_cast<float>(1.0 / camera.fy);
  const float cx = static_cast<float>(camera.cx), cy = static_cast<float>(camera.cy);
  for (int j = 0; j < grid.height; ++j) {
    const int v = j * stride;
    const float yf = (static_cast<float>(v) - cy) * fyi;
    const uint16_t* row = depth.raw.data.data() + static_cast<size_t>(v) * W;
    for (int i = 0; i < grid.width; ++i) {
      const uint16_t r = row[i * stride];
      if (!DepthImage::IsValid(r)) continue;
      const float z = static_cast<float>(r) * inv_scale;
      const float xf = (static_cast<float>(i * stride) - cx) * fxi;
      const float range = euclidean_range ? z * std::sqrt(1.0f + xf * xf + yf * yf) : z;
      if (range < zmin || range > zmax) continue;
      s.x.push_back(xf * z);
      s.y.push_back(yf * z);
      s.z.push_back(z);
      s.pixel.push_back(v * W + i * stride);
      s.grid_of_point.push_back((j + grid.pad) * pw + i + grid.pad);
    }
  }
}

/// Keeps the first point (in point order) of every occupied voxel of edge `voxel_m`.
void VoxelDownsample(double voxel_m, RansacScratch& s) {
  const float inv_voxel = static_cast<float>(1.0 / voxel_m);
  const size_t n = s.x.size();
  s.voxel_keys.resize(n);
  s.voxel_order.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const int64_t kx = static_cast<int64_t>(std::floor(s.x[i] * inv_voxel)) & 0x1FFFFF;
    const int64_t ky = static_cast<int64_t>(std::floor(s.y[i] * inv_voxel)) & 0x1FFFFF;
    const int64_t kz = static_cast<int64_t>(std::floor(s.z[i] * inv_voxel)) & 0x1FFFFF;
    s.voxel_keys[i] = (kx << 42) | (ky << 21) | kz;
    s.voxel_order[i] = static_cast<int32_t>(i);
  }
  std::sort(s.voxel_order.begin(), s.voxel_order.end(), [&](int32_t a, int32_t b) {
    return s.voxel_keys[a] < s.voxel_keys[b] || (s.voxel_keys[a] == s.voxel_keys[b] && a < b);
  });
  std::vector<uint8_t> keep(n, 0);
  for (size_t k = 0; k < n; ++k) {
    if (k == 0 || s.voxel_keys[s.voxel_order[k]] != s.voxel_keys[s.voxel_order[k - 1]]) {
      keep[s.voxel_order[k]] = 1;
    }
  }
  size_t out = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!keep[i]) continue;
    s.x[out] = s.x[i];
    s.y[out] = s.y[i];
    s.z[out] = s.z[i];
    s.pixel[out] = s.pixel[i];
    s.grid_of_point[out] = s.grid_of_point[i];
    ++out;
  }
  s.x.resize(out);
  s.y.resize(out);
  s.z.resize(out);
  s.pixel.resize(out);
  s.grid_of_point.resize(out);
}

/// Puts every point on the grid and in the pool of unassigned points.
void ResetPool(const RansacGrid& grid, RansacScratch& s) {
  const int npts = static_cast<int>(s.x.size());
  s.point_of_grid.assign(static_cast<size_t>(grid.padded_width()) * (grid.height + 2 * grid.pad),
                         -1);
  for (int i = 0; i < npts; ++i) s.point_of_grid[s.grid_of_point[i]] = i;
  s.remaining.resize(npts);
  for (int i = 0; i < npts; ++i) s.remaining[i] = i;
  s.rx = s.x;
  s.ry = s.y;
  s.rz = s.z;
  s.stamp.assign(npts, -1);
  s.visited.assign(npts, -1);
  s.piece.resize(npts);
}

// ---- Step 2 helpers: hypotheses. ----

/// Plane through points a, b, c; std::nullopt when they are (nearly) collinear.
std::optional<RansacHypothesis> PlaneFrom3(const RansacScratch& s, int a, int b, int c) {
  const float ux = s.x[b] - s.x[a], uy = s.y[b] - s.y[a], uz = s.z[b] - s.z[a];
  const float vx = s.x[c] - s.x[a], vy = s.y[c] - s.y[a], vz = s.z[c] - s.z[a];
  const float nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
  const float n2 = nx * nx + ny * ny + nz * nz;
  const float u2 = ux * ux + uy * uy + uz * uz, v2 = vx * vx + vy * vy + vz * vz;
  if (!(n2 > 1e-6f * u2 * v2) || n2 <= 0.0f) return std::nullopt;  // sin(angle) < 1e-3
  RansacHypothesis h;
  h.normal = Eigen::Vector3f(nx, ny, nz) / std::sqrt(n2);
  h.d = -(h.normal.x() * s.x[a] + h.normal.y() * s.y[a] + h.normal.z() * s.z[a]);
  return h;
}

/// A random unassigned point within `radius` grid steps of point `a`, or -1 after a few misses.
int LocalPoint(const RansacScratch& s, const RansacGrid& grid, Rng& rng, int a, int radius) {
  const int pw = grid.padded_width();
  const int g = s.grid_of_point[a];
  const int gi = g % pw - grid.pad, gj = g / pw - grid.pad;
  const uint32_t span = static_cast<uint32_t>(2 * radius + 1);
  for (int attempt = 0; attempt < 8; ++attempt) {
    const int i = gi + static_cast<int>(rng.Below(span)) - radius;
    const int j = gj + static_cast<int>(rng.Below(span)) - radius;
    if (i < 0 || j < 0 || i >= grid.width || j >= grid.height) continue;
    const int32_t q = s.point_of_grid[(j + grid.pad) * pw + i + grid.pad];
    if (q >= 0 && q != a && s.stamp[q] < 0) return q;
  }
  return -1;
}

/// Three distinct unassigned points: the first uniform over the pool, the other two from its
/// image neighbourhood (NAPSAC-style: small planes such as a floor strip are hit with far fewer
/// draws than uniform sampling) or uniform with cfg.local_sampling_radius = 0. std::nullopt
/// when the draw failed.
std::optional<std::array<int, 3>> DrawSample(const RansacConfig& cfg, const RansacGrid& grid,
                                             Rng& rng, const RansacScratch& s) {
  const uint32_t nrem = static_cast<uint32_t>(s.remaining.size());
  const int a = s.remaining[rng.Below(nrem)];
  int b, c;
  if (cfg.local_sampling_radius > 0) {
    b = LocalPoint(s, grid, rng, a, cfg.local_sampling_radius);
    c = LocalPoint(s, grid, rng, a, cfg.local_sampling_radius);
    if (b < 0 || c < 0) return std::nullopt;
  } else {
    b = s.remaining[rng.Below(nrem)];
    c = s.remaining[rng.Below(nrem)];
  }
  if (a == b || a == c || b == c) return std::nullopt;
  return std::array<int, 3>{a, b, c};
}

/// The scoring subset of this round into s.sx/sy/sz: `sample_size` random pool points (with
/// repetition), or the whole pool for 0 or a pool no larger. Returns its size.
int DrawScoringSubset(int sample_size, Rng& rng, RansacScratch& s) {
  const int nrem = static_cast<int>(s.remaining.size());
  const int m = sample_size > 0 ? std::min(nrem, sample_size) : nrem;
  s.sx.resize(m);
  s.sy.resize(m);
  s.sz.resize(m);
  for (int k = 0; k < m; ++k) {
    const uint32_t r = m == nrem ? static_cast<uint32_t>(k) : rng.Below(nrem);
    s.sx[k] = s.rx[r];
    s.sy[k] = s.ry[r];
    s.sz[k] = s.rz[r];
  }
  return m;
}

/// Counts subset points within `eps` of `h`, giving up (returning a value <= best) as soon as
/// the remaining points cannot lift the count above `best`.
int ScoreSubset(const RansacScratch& s, const RansacHypothesis& h, float eps, int best) {
  const int m = static_cast<int>(s.sx.size());
  const float nx = h.normal.x(), ny = h.normal.y(), nz = h.normal.z();
  int count = 0;
  constexpr int kBlock = 64;
  for (int i0 = 0; i0 < m; i0 += kBlock) {
    const int i1 = std::min(m, i0 + kBlock);
    int block = 0;
    for (int i = i0; i < i1; ++i) {
      const float dist = nx * s.sx[i] + ny * s.sy[i] + nz * s.sz[i] + h.d;
      block += std::abs(dist) < eps ? 1 : 0;
    }
    count += block;
    if (count + (m - i1) <= best) return count;
  }
  return count;
}

// ---- Step 3 helper: inliers. ----

/// Pool points within `eps` of plane (n, d) into s.inliers, in point order. The distances run
/// over the compacted pool coordinates (sequential, vectorized); the gather comes after.
void CollectInliers(const Eigen::Vector3f& n, float d, float eps, RansacScratch& s) {
  const size_t nrem = s.remaining.size();
  s.mask.resize(nrem);
  for (size_t k = 0; k < nrem; ++k) {
    const float dist = n.x() * s.rx[k] + n.y() * s.ry[k] + n.z() * s.rz[k] + d;
    s.mask[k] = std::abs(dist) < eps ? 1 : 0;
  }
  // Branchless compaction: every point is written, only inliers advance the end.
  s.inliers.resize(nrem);
  size_t count = 0;
  for (size_t k = 0; k < nrem; ++k) {
    s.inliers[count] = s.remaining[k];
    count += s.mask[k];
  }
  s.inliers.resize(count);
}

/// Point `i` of the buffers, double precision.
Eigen::Vector3d PointAt(const RansacScratch& s, int32_t i) {
  return {static_cast<double>(s.x[i]), static_cast<double>(s.y[i]), static_cast<double>(s.z[i])};
}

// ---- Bookkeeping between rounds. ----

/// Marks this round's inliers as assigned.
void MarkAssigned(int round, RansacScratch& s) {
  for (const int32_t i : s.inliers) s.stamp[i] = round;
}

/// Returns `points` to the pool: they may belong to a smaller plane found later (e.g. floor
/// points grazed by a plane through the cupboard plinth).
void ReturnToPool(const std::vector<int32_t>& points, RansacScratch& s) {
  for (const int32_t i : points) s.stamp[i] = -1;
}

/// Removes the points assigned in `round` from the pool (and its compacted coordinates).
void RemoveAssigned(int round, RansacScratch& s) {
  size_t out = 0;
  for (size_t k = 0; k < s.remaining.size(); ++k) {
    const int32_t i = s.remaining[k];
    if (s.stamp[i] == round) continue;
    s.remaining[out] = i;
    s.rx[out] = s.rx[k];
    s.ry[out] = s.ry[k];
    s.rz[out] = s.rz[k];
    ++out;
  }
  s.remaining.resize(out);
  s.rx.resize(out);
  s.ry.resize(out);
  s.rz.resize(out);
}

}  // namespace

RansacGrid SamplePoints(const DepthImage& depth, const PinholeCamera& camera,
                        const PreprocessConfig& pre, const SensorConfig& sensor, int pad,
                        RansacScratch& s) {
  const int st = camera.PixelsForAngle(pre.sample_angle_deg);
  RansacGrid grid;
  grid.width = (depth.width() + st - 1) / st;
  grid.height = (depth.height() + st - 1) / st;
  grid.pad = pad;
  BackprojectSampled(depth, camera, st, sensor, pre.euclidean_range, grid, s);
  if (pre.voxel_size_m > 0.0 && !s.x.empty()) VoxelDownsample(pre.voxel_size_m, s);
  ResetPool(grid, s);
  return grid;
}

long RequiredIterations(double inlier_ratio, double log_fail) {
  const double p_all = inlier_ratio * inlier_ratio * inlier_ratio;
  if (p_all >= 1.0) return 0;
  if (!(p_all > 0.0)) return std::numeric_limits<long>::max();
  const double k = std::ceil(log_fail / std::log(1.0 - p_all));
  return k < static_cast<double>(std::numeric_limits<long>::max())
             ? static_cast<long>(k)
             : std::numeric_limits<long>::max();
}

std::optional<RansacHypothesis> FindBestHypothesis(const RansacConfig& cfg, const RansacGrid& grid,
                                                   Rng& rng, RansacScratch& s) {
  const int nrem = static_cast<int>(s.remaining.size());
  if (nrem < cfg.min_inliers || nrem < 3) return std::nullopt;
  const int m = DrawScoringSubset(cfg.score_sample_size, rng, s);
  const float eps = static_cast<float>(cfg.distance_threshold_m);
  const double log_fail = std::log(1.0 - cfg.confidence);
  RansacHypothesis best;
  best.subset_size = m;
  long max_it = cfg.max_iterations;
  for (long it = 0; it < max_it; ++it) {
    const auto abc = DrawSample(cfg, grid, rng, s);
    if (!abc) continue;
    auto h = PlaneFrom3(s, (*abc)[0], (*abc)[1], (*abc)[2]);
    if (!h) continue;
    const int score = ScoreSubset(s, *h, eps, best.subset_inliers);
    if (score <= best.subset_inliers) continue;
    best = *h;
    best.subset_inliers = score;
    best.subset_size = m;
    // Adaptive iteration count (at least this draw, at most cfg.max_iterations).
    const double w = static_cast<double>(score) / m;
    max_it = std::min(max_it, std::max(it + 1, RequiredIterations(w, log_fail)));
  }
  // The best plane, scaled to the whole pool, is the largest left: none when too small.
  if (best.subset_inliers == 0 ||
      static_cast<double>(best.subset_inliers) * nrem / m < 0.5 * cfg.min_inliers) {
    return std::nullopt;
  }
  return best;
}

Plane RefineAndCollect(const RansacHypothesis& h, const RansacConfig& cfg, RansacScratch& s) {
  const float eps = static_cast<float>(cfg.distance_threshold_m);
  Plane plane{h.normal.cast<double>(), static_cast<double>(h.d)};
  CollectInliers(h.normal, h.d, eps, s);
  for (int refit = 0; refit < cfg.max_refits; ++refit) {
    PlaneStats stats;
    for (const int32_t i : s.inliers) stats.Add(PointAt(s, i));
    const auto fit = stats.Fit();
    if (!fit) break;
    const size_t before = s.inliers.size();
    plane = fit->plane;
    CollectInliers(plane.normal.cast<float>(), static_cast<float>(plane.d), eps, s);
    if (s.inliers.size() <= before) break;
  }
  return plane;
}

ConnectedPieces SplitConnected(const RansacConfig& cfg, const RansacGrid& grid, int round,
                               RansacScratch& s) {
  // Breadth-first search with an explicit queue; every inlier gets a piece id.
  const float gap2 = static_cast<float>(cfg.connectivity_max_gap_m * cfg.connectivity_max_gap_m);
  const int rad = cfg.connectivity_radius, pw = grid.padded_width();
  std::vector<int> offsets;  // neighbour offsets on the padded grid
  for (int dj = -rad; dj <= rad; ++dj) {
    for (int di = -rad; di <= rad; ++di) {
      if (di != 0 || dj != 0) offsets.push_back(dj * pw + di);
    }
  }
  s.piece_sizes.clear();
  for (const int32_t start : s.inliers) {
    if (s.visited[start] == round) continue;
    const int piece = static_cast<int>(s.piece_sizes.size());
    s.visited[start] = round;
    s.piece[start] = piece;
    s.queue.assign(1, start);
    for (size_t qi = 0; qi < s.queue.size(); ++qi) {
      const int32_t p = s.queue[qi];
      const int g = s.grid_of_point[p];
      for (const int off : offsets) {
        const int32_t q = s.point_of_grid[g + off];
        if (q < 0 || s.stamp[q] != round || s.visited[q] == round) continue;
        const float ex = s.x[q] - s.x[p], ey = s.y[q] - s.y[p], ez = s.z[q] - s.z[p];
        if (ex * ex + ey * ey + ez * ez > gap2) continue;
        s.visited[q] = round;
        s.piece[q] = piece;
        s.queue.push_back(q);
      }
    }
    s.piece_sizes.push_back(static_cast<int32_t>(s.queue.size()));
  }
  // Gathered in inlier (row-major) order, so every piece's pixels come out sorted.
  ConnectedPieces out;
  std::vector<int> slot(s.piece_sizes.size(), -1);
  for (size_t k = 0; k < s.piece_sizes.size(); ++k) {
    if (s.piece_sizes[k] < cfg.min_inliers) continue;
    slot[k] = static_cast<int>(out.kept.size());
    out.kept.emplace_back().reserve(s.piece_sizes[k]);
  }
  for (const int32_t i : s.inliers) {
    const int k = slot[s.piece[i]];
    (k >= 0 ? out.kept[k] : out.fragments).push_back(i);
  }
  return out;
}

std::optional<Plane> FitPlane(const std::vector<int32_t>& points, const RansacConfig& cfg,
                              const SensorConfig& sensor, const RansacScratch& s) {
  PlaneStats stats;
  for (const int32_t i : points) stats.Add(PointAt(s, i));
  const auto fit = stats.Fit();
  if (!fit) return std::nullopt;
  if (!cfg.weighted_refit) return fit->plane;
  // Maximum likelihood under the depth noise: the far points' larger noise no longer tilts the
  // plane; the robust passes drop the points that are within the RANSAC band but not within the
  // noise of the plane.
  const RefitOptions options{cfg.refit_irls_passes, cfg.refit_sigma_factor};
  return RefitWeighted(fit->plane, fit->centroid, sensor.depth_noise, options,
                       [&](const RefitPass& pass, CentredPlaneStats& sums) {
                         for (const int32_t i : points) {
                           const Eigen::Vector3d p = PointAt(s, i);
                           const double w = pass.Weight(p);
                           if (w > 0.0) sums.Add(p, w);
                         }
                       });
}

std::optional<DetectedPlane> EmitPlane(const std::vector<int32_t>& members, const Plane& plane,
                                       const RansacScratch& s) {
  PlaneStats stats;
  std::vector<int32_t> pixels;
  pixels.reserve(members.size());
  for (const int32_t i : members) {
    stats.Add(PointAt(s, i));
    pixels.push_back(s.pixel[i]);
  }
  auto dp = DetectedPlaneFromStats(stats, std::move(pixels));
  if (dp) ApplyRefit(*dp, plane);
  return dp;
}

namespace {

/// Step 5 for one round: every kept piece as a reported plane, on the plane of all the round's
/// inliers (cfg.pieces_share_plane) or on its own.
std::vector<DetectedPlane> EmitPieces(const ConnectedPieces& pieces, const RansacConfig& cfg,
                                      const SensorConfig& sensor, const RansacScratch& s) {
  std::vector<DetectedPlane> planes;
  if (pieces.kept.empty()) return planes;
  const std::optional<Plane> shared =
      cfg.pieces_share_plane ? FitPlane(s.inliers, cfg, sensor, s) : std::nullopt;
  for (const auto& members : pieces.kept) {
    const auto plane = shared ? shared : FitPlane(members, cfg, sensor, s);
    if (!plane) continue;
    if (auto dp = EmitPlane(members, *plane, s)) planes.push_back(std::move(*dp));
  }
  return planes;
}

}  // namespace

std::vector<DetectedPlane> DetectRansac(const DepthImage& depth, const PinholeCamera& camera,
                                        const PreprocessConfig& pre, const RansacConfig& cfg,
                                        const SensorConfig& sensor, RansacScratch& s) {
  // Down-sampling and distance filtration: the point cloud P_f, all of it unassigned.
  const RansacGrid grid = SamplePoints(depth, camera, pre, sensor, cfg.connectivity_radius, s);
  Rng rng(static_cast<uint64_t>(static_cast<uint32_t>(cfg.seed)));
  std::vector<DetectedPlane> planes;
  // Iterated RANSAC: the largest plane left, refitted, until none is large enough.
  for (int round = 0; round < cfg.max_planes; ++round) {
    const auto best = FindBestHypothesis(cfg, grid, rng, s);
    if (!best) break;
    RefineAndCollect(*best, cfg, s);
    if (static_cast<int>(s.inliers.size()) < cfg.min_inliers) break;
    MarkAssigned(round, s);
    // Connectivity split: one reported plane per connected piece.
    const ConnectedPieces pieces = cfg.split_connected ? SplitConnected(cfg, grid, round, s)
                                                       : ConnectedPieces{{s.inliers}, {}};
    for (auto& dp : EmitPieces(pieces, cfg, sensor, s)) planes.push_back(std::move(dp));
    // Fragments too small to report go back to the pool, unless nothing was kept, which would
    // only redraw the same plane.
    if (!pieces.kept.empty() && cfg.return_fragments) ReturnToPool(pieces.fragments, s);
    RemoveAssigned(round, s);
  }
  return planes;
}

}  // namespace strux::detection::internal
