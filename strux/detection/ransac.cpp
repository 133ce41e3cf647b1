/// \file ransac.cpp
/// The paper's geometric estimator: down-sampling (pixel stride, optional voxel grid), distance
/// filtration, then iterated RANSAC plane extraction with least-squares refits, followed by a
/// split of every plane's inliers into spatially connected pieces.
///
/// Speed: hypotheses are scored on a fixed random subset of the remaining points with an early
/// exit once they cannot beat the best score; the iteration count adapts to the best inlier
/// ratio (k = log(1 - p) / log(1 - w^3)); the generator is a seeded xorshift (deterministic).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "strux/detection/detector_internal.hpp"

namespace strux::detection::internal {

namespace {

/// Small deterministic generator (xorshift64*), far cheaper than std::mt19937 + distributions.
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed * 0x9E3779B97F4A7C15ull + 0x2545F4914F6CDD1Dull) {
    if (state_ == 0) state_ = 1;
  }
  uint32_t Next() {
    state_ ^= state_ >> 12;
    state_ ^= state_ << 25;
    state_ ^= state_ >> 27;
    return static_cast<uint32_t>((state_ * 0x2545F4914F6CDD1Dull) >> 32);
  }
  /// Uniform integer in [0, n).
  uint32_t Below(uint32_t n) {
    return static_cast<uint32_t>((static_cast<uint64_t>(Next()) * n) >> 32);
  }

 private:
  uint64_t state_;
};

struct Hypothesis {
  float nx = 0, ny = 0, nz = 1, d = 0;
};

/// Plane through three points; false when they are (nearly) collinear.
bool PlaneFrom3(const RansacScratch& s, int a, int b, int c, Hypothesis* h) {
  const float ux = s.x[b] - s.x[a], uy = s.y[b] - s.y[a], uz = s.z[b] - s.z[a];
  const float vx = s.x[c] - s.x[a], vy = s.y[c] - s.y[a], vz = s.z[c] - s.z[a];
  const float nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
  const float n2 = nx * nx + ny * ny + nz * nz;
  const float u2 = ux * ux + uy * uy + uz * uz, v2 = vx * vx + vy * vy + vz * vz;
  if (!(n2 > 1e-6f * u2 * v2) || n2 <= 0.0f) return false;  // sin(angle) < 1e-3
  const float inv = 1.0f / std::sqrt(n2);
  h->nx = nx * inv;
  h->ny = ny * inv;
  h->nz = nz * inv;
  h->d = -(h->nx * s.x[a] + h->ny * s.y[a] + h->nz * s.z[a]);
  return true;
}

/// A random not-yet-assigned point within `radius` grid steps of point `a`, or -1 after a few
/// misses.
int LocalPoint(const RansacScratch& s, Rng& rng, int a, int radius, int sw, int sh, int pad) {
  const int pw = sw + 2 * pad;
  const int g = s.grid_of_point[a];
  const int gi = g % pw - pad, gj = g / pw - pad;
  const uint32_t span = static_cast<uint32_t>(2 * radius + 1);
  for (int attempt = 0; attempt < 8; ++attempt) {
    const int i = gi + static_cast<int>(rng.Below(span)) - radius;
    const int j = gj + static_cast<int>(rng.Below(span)) - radius;
    if (i < 0 || j < 0 || i >= sw || j >= sh) continue;
    const int32_t q = s.point_of_grid[(j + pad) * pw + i + pad];
    if (q >= 0 && q != a && s.stamp[q] < 0) return q;
  }
  return -1;
}

/// Counts subset points within `eps` of `h`, giving up (returning a value <= best) as soon as
/// the remaining points cannot lift the count above `best`.
int ScoreSubset(const RansacScratch& s, const Hypothesis& h, float eps, int best) {
  const int m = static_cast<int>(s.sx.size());
  int count = 0;
  constexpr int kBlock = 64;
  for (int i0 = 0; i0 < m; i0 += kBlock) {
    const int i1 = std::min(m, i0 + kBlock);
    int block = 0;
    for (int i = i0; i < i1; ++i) {
      const float dist = h.nx * s.sx[i] + h.ny * s.sy[i] + h.nz * s.sz[i] + h.d;
      block += std::abs(dist) < eps ? 1 : 0;
    }
    count += block;
    if (count + (m - i1) <= best) return count;
  }
  return count;
}

/// Inliers of plane (n, d) among `s.remaining` into `s.inliers` (kept in index order, i.e.
/// row-major pixel order), with their running sums (accumulated relative to the first inlier for
/// precision, then shifted back).
PlaneStats CollectInliers(RansacScratch& s, const Eigen::Vector3f& n, float d, float eps) {
  s.inliers.clear();
  double c = 0, sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;
  const size_t nrem = s.remaining.size();
  // Distances over the compacted coordinates of the remaining points (sequential, vectorized).
  s.mask.resize(nrem);
  for (size_t k = 0; k < nrem; ++k) {
    const float dist = n.x() * s.rx[k] + n.y() * s.ry[k] + n.z() * s.rz[k] + d;
    s.mask[k] = std::abs(dist) < eps ? 1 : 0;
  }
  for (size_t k = 0; k < nrem; ++k) {
    if (!s.mask[k]) continue;
    s.inliers.push_back(s.remaining[k]);
    const double x = s.rx[k], y = s.ry[k], z = s.rz[k];
    c += 1;
    sx += x;
    sy += y;
    sz += z;
    sxx += x * x;
    sxy += x * y;
    sxz += x * z;
    syy += y * y;
    syz += y * z;
    szz += z * z;
  }
  PlaneStats stats;
  stats.count = c;
  stats.sum = Eigen::Vector3d(sx, sy, sz);
  stats.sum_outer << sxx, sxy, sxz, sxy, syy, syz, sxz, syz, szz;
  return stats;
}

}  // namespace

std::vector<DetectedPlane> DetectRansac(const DepthImage& depth, const PinholeCamera& camera,
                                        const PreprocessConfig& pre, const RansacConfig& cfg,
                                        RansacScratch& s) {
  const int W = depth.width(), H = depth.height();
  const int st = pre.stride_px;
  const int sw = (W + st - 1) / st, sh = (H + st - 1) / st;

  // ---- Preprocessing: stride down-sampling, distance filtration, back-projection. ----
  s.x.clear();
  s.y.clear();
  s.z.clear();
  s.pixel.clear();
  s.grid_of_point.clear();
  // The sampled grid is padded by `pad` empty cells on every side so that the connectivity
  // search needs no bounds checks (neighbours are fixed index offsets).
  const int pad = cfg.connectivity_radius;
  const int pw = sw + 2 * pad, ph = sh + 2 * pad;
  s.point_of_grid.assign(static_cast<size_t>(pw) * ph, -1);
  const float inv_scale = static_cast<float>(1.0 / depth.depth_scale);
  const float zmin = static_cast<float>(pre.min_depth_m),
              zmax = static_cast<float>(pre.max_depth_m);
  const float fxi = static_cast<float>(1.0 / camera.fx), fyi = static_cast<float>(1.0 / camera.fy);
  const float cx = static_cast<float>(camera.cx), cy = static_cast<float>(camera.cy);
  for (int j = 0; j < sh; ++j) {
    const int v = j * st;
    const float yf = (static_cast<float>(v) - cy) * fyi;
    const uint16_t* row = depth.raw.data.data() + static_cast<size_t>(v) * W;
    for (int i = 0; i < sw; ++i) {
      const uint16_t r = row[i * st];
      if (r == 0 || r == 65535) continue;
      const float z = static_cast<float>(r) * inv_scale;
      const float xf = (static_cast<float>(i * st) - cx) * fxi;
      const float range = pre.euclidean_range ? z * std::sqrt(1.0f + xf * xf + yf * yf) : z;
      if (range < zmin || range > zmax) continue;
      s.x.push_back(xf * z);
      s.y.push_back(yf * z);
      s.z.push_back(z);
      s.pixel.push_back(v * W + i * st);
      s.grid_of_point.push_back((j + pad) * pw + i + pad);
    }
  }
  // Optional voxel grid: keep the first point of every occupied voxel.
  if (pre.voxel_size_m > 0.0 && !s.x.empty()) {
    const float inv_voxel = static_cast<float>(1.0 / pre.voxel_size_m);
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
  const int npts = static_cast<int>(s.x.size());
  for (int i = 0; i < npts; ++i) s.point_of_grid[s.grid_of_point[i]] = i;
  s.remaining.resize(npts);
  for (int i = 0; i < npts; ++i) s.remaining[i] = i;
  s.rx = s.x;
  s.ry = s.y;
  s.rz = s.z;
  s.stamp.assign(npts, -1);
  s.visited.assign(npts, -1);
  s.piece.resize(npts);

  // ---- Iterated RANSAC. ----
  std::vector<DetectedPlane> planes;
  Rng rng(static_cast<uint64_t>(static_cast<uint32_t>(cfg.seed)));
  const float eps = static_cast<float>(cfg.distance_threshold_m);
  const double log_fail = std::log(1.0 - cfg.confidence);
  const float gap2 = static_cast<float>(cfg.connectivity_max_gap_m * cfg.connectivity_max_gap_m);
  const int rad = cfg.connectivity_radius;
  std::vector<int> offsets;  // neighbour offsets on the padded grid
  for (int dj = -rad; dj <= rad; ++dj) {
    for (int di = -rad; di <= rad; ++di) {
      if (di != 0 || dj != 0) offsets.push_back(dj * pw + di);
    }
  }
  const int local = cfg.local_sampling_radius;
  for (int round = 0; round < cfg.max_planes; ++round) {
    const int nrem = static_cast<int>(s.remaining.size());
    if (nrem < cfg.min_inliers || nrem < 3) break;
    // Scoring subset: a fixed random sample of the remaining points for this round.
    const int m = cfg.score_sample_size > 0 ? std::min(nrem, cfg.score_sample_size) : nrem;
    s.sx.resize(m);
    s.sy.resize(m);
    s.sz.resize(m);
    for (int k = 0; k < m; ++k) {
      const uint32_t r = m == nrem ? static_cast<uint32_t>(k) : rng.Below(nrem);
      s.sx[k] = s.rx[r];
      s.sy[k] = s.ry[r];
      s.sz[k] = s.rz[r];
    }
    int best = 0;
    Hypothesis best_h;
    long max_it = cfg.max_iterations;
    for (long it = 0; it < max_it; ++it) {
      const int a = s.remaining[rng.Below(nrem)];
      int b, c;
      if (local > 0) {
        // NAPSAC-style local sampling: the other two points come from a's image neighbourhood,
        // so small planes (a floor strip) are hit with far fewer draws than uniform sampling.
        b = LocalPoint(s, rng, a, local, sw, sh, pad);
        c = LocalPoint(s, rng, a, local, sw, sh, pad);
        if (b < 0 || c < 0) continue;
      } else {
        b = s.remaining[rng.Below(nrem)];
        c = s.remaining[rng.Below(nrem)];
      }
      if (a == b || a == c || b == c) continue;
      Hypothesis h;
      if (!PlaneFrom3(s, a, b, c, &h)) continue;
      const int score = ScoreSubset(s, h, eps, best);
      if (score <= best) continue;
      best = score;
      best_h = h;
      // Adaptive iteration count from the inlier ratio w: k = log(1 - p) / log(1 - w^3).
      const double w = static_cast<double>(best) / m;
      const double p_all = w * w * w;
      if (p_all >= 1.0) {
        max_it = std::min<long>(max_it, it + 1);
      } else if (p_all > 0.0) {
        const double k = log_fail / std::log(1.0 - p_all);
        max_it = std::min<long>(max_it, static_cast<long>(std::ceil(k)));
      }
    }
    // The best plane, scaled to all remaining points, is the largest left: stop when too small.
    if (best == 0 || static_cast<double>(best) * nrem / m < 0.5 * cfg.min_inliers) break;
    // Least-squares refit on the inliers, then the final inlier set of the refined plane.
    Eigen::Vector3f n(best_h.nx, best_h.ny, best_h.nz);
    float d = best_h.d;
    const PlaneStats first = CollectInliers(s, n, d, eps);
    if (const auto fit = first.Fit()) {
      n = fit->plane.normal.cast<float>();
      d = static_cast<float>(fit->plane.d);
      CollectInliers(s, n, d, eps);
    }
    if (static_cast<int>(s.inliers.size()) < cfg.min_inliers) break;
    for (const int32_t i : s.inliers) s.stamp[i] = round;

    // Connectivity split on the sampled image grid (explicit queue, 3D gap check). Each inlier
    // gets a piece id in s.visited's companion s.queue order; pixels are then gathered in inlier
    // (row-major) order so every piece's inlier_pixels come out sorted without a sort.
    auto emit = [&](const std::vector<int32_t>& members) {
      PlaneStats ps;
      std::vector<int32_t> pixels;
      pixels.reserve(members.size());
      for (const int32_t i : members) {
        ps.Add(Eigen::Vector3d(s.x[i], s.y[i], s.z[i]));
        pixels.push_back(s.pixel[i]);
      }
      auto dp = DetectedPlaneFromStats(ps, std::move(pixels));
      if (!dp) return;
      if (cfg.weighted_refit) {
        // Inverse-variance weighted refit (weight 1 / sigma(z)^2, relative to the centroid for
        // precision): the far inliers' larger depth noise no longer tilts the plane. Inliers,
        // stats, centroid and extent stay unweighted; the RMSE is measured against the new plane.
        const Eigen::Vector3d ref = dp->centroid_cam;
        const DepthNoiseModel noise = cfg.depth_noise();
        PlaneStats ws;
        for (const int32_t i : members) {
          const double sigma = noise.Sigma(static_cast<double>(s.z[i]));
          ws.Add(Eigen::Vector3d(s.x[i] - ref.x(), s.y[i] - ref.y(), s.z[i] - ref.z()),
                 1.0 / (sigma * sigma));
        }
        if (const auto fit = ws.Fit()) {
          const Plane plane = Plane::FromPointNormal(fit->centroid + ref, fit->plane.normal)
                                  .OrientedToward(Eigen::Vector3d::Zero());
          const Eigen::Matrix3d cov = ps.sum_outer / ps.count - ref * ref.transpose();
          const double off = plane.SignedDistance(ref);
          dp->plane_cam = plane;
          dp->rmse_m = std::sqrt(std::max(0.0, plane.normal.dot(cov * plane.normal) + off * off));
        }
      }
      planes.push_back(std::move(*dp));
    };
    if (!cfg.split_connected) {
      emit(s.inliers);
    } else {
      s.piece_sizes.clear();
      for (const int32_t start : s.inliers) {
        if (s.visited[start] == round) continue;
        const int piece = static_cast<int>(s.piece_sizes.size());
        s.visited[start] = round;
        s.piece[start] = piece;
        s.queue.clear();
        s.queue.push_back(start);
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
      // Pieces large enough to report, in inlier (row-major) order.
      std::vector<std::vector<int32_t>> members(s.piece_sizes.size());
      for (size_t k = 0; k < s.piece_sizes.size(); ++k) {
        if (s.piece_sizes[k] >= cfg.min_inliers) members[k].reserve(s.piece_sizes[k]);
      }
      for (const int32_t i : s.inliers) {
        if (s.piece_sizes[s.piece[i]] >= cfg.min_inliers) members[s.piece[i]].push_back(i);
      }
      bool kept_any = false;
      for (const auto& m : members) {
        if (m.empty()) continue;
        emit(m);
        kept_any = true;
      }
      // Fragments too small to report go back to the pool (they may belong to a smaller plane
      // found later, e.g. floor points grazed by a plane through the cupboard plinth), unless
      // nothing was kept, which would only redraw the same plane.
      if (kept_any && cfg.return_fragments) {
        for (const int32_t i : s.inliers) {
          if (s.piece_sizes[s.piece[i]] < cfg.min_inliers) s.stamp[i] = -1;
        }
      }
    }
    // Remove this round's assigned inliers.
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
  return planes;
}

}  // namespace strux::detection::internal
