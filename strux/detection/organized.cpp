/// \file organized.cpp
/// Organized plane detection on the depth grid (CAPE / PEAC style):
///  1. fused back-projection + distance filtration + per-cell running sums (one pass),
///  2. per-cell least-squares fit and planarity test against the depth noise sigma(z),
///  3. seeding by lowest cell MSE and region growing over the 4-neighbour cell graph with an
///     explicit queue (O(1) merges of running sums),
///  4. merging of regions on the same plane that touch or are separated only by occluders,
///     then one regrowth pass with the merged planes,
///  5. pixel-level refinement of the non-planar cells bordering a plane, then completion of
///     every reported plane with the unclaimed pixels within its noise band,
///  6. row-major inlier gathering and final refit of every region, weighted by 1 / sigma(z)^2
///     with robust reweighting (IRLS) passes.

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <vector>

#include "strux/detection/detector_internal.hpp"

namespace strux::detection::internal {

namespace {

/// Converts float cell sums to double running sums.
PlaneStats ToStats(const CellSums& c) {
  PlaneStats s;
  s.count = c.n;
  s.sum = Eigen::Vector3d(c.sx, c.sy, c.sz);
  s.sum_outer << c.sxx, c.sxy, c.sxz, c.sxy, c.syy, c.syz, c.sxz, c.syz, c.szz;
  return s;
}

/// Smallest eigenvalue, second eigenvalue and unit eigenvector of the smallest of a symmetric
/// PSD 3x3 matrix, without trigonometry: Newton on the characteristic polynomial
/// p(l) = det(C - l I) from l = 0 converges monotonically to the smallest root (p is convex and
/// decreasing on [0, l0] because l0 <= trace / 3); the eigenvector is the largest cross product
/// of two rows of C - l0 I. False when ill-conditioned (the caller falls back to Eigen).
bool SmallestEigen(const Eigen::Matrix3f& cf, float* l0_out, float* l1_out, Eigen::Vector3f* v) {
  const Eigen::Matrix3d c = cf.cast<double>();
  const double tr = c.trace();
  const double m2 = c(0, 0) * c(1, 1) - c(0, 1) * c(0, 1) + c(0, 0) * c(2, 2) - c(0, 2) * c(0, 2) +
                    c(1, 1) * c(2, 2) - c(1, 2) * c(1, 2);
  const double det = c.determinant();
  if (!(tr > 0.0)) return false;
  double l = 0.0;
  for (int it = 0; it < 12; ++it) {
    const double p = ((-l + tr) * l - m2) * l + det;
    const double dp = (-3.0 * l + 2.0 * tr) * l - m2;
    if (!(dp < 0.0)) break;
    const double step = p / dp;
    l -= step;
    if (std::abs(step) <= 1e-9 * tr) break;
  }
  l = std::max(0.0, l);
  const Eigen::Matrix3d a = c - l * Eigen::Matrix3d::Identity();
  const Eigen::Vector3d c01 = a.row(0).cross(a.row(1)).transpose();
  const Eigen::Vector3d c02 = a.row(0).cross(a.row(2)).transpose();
  const Eigen::Vector3d c12 = a.row(1).cross(a.row(2)).transpose();
  const double n01 = c01.squaredNorm(), n02 = c02.squaredNorm(), n12 = c12.squaredNorm();
  const double nmax = std::max(n01, std::max(n02, n12));
  if (!(nmax > 1e-24 * tr * tr * tr * tr)) return false;
  const Eigen::Vector3d e = n01 == nmax ? c01 : (n02 == nmax ? c02 : c12);
  *v = (e / std::sqrt(nmax)).cast<float>();
  // The other two roots from the trace and the sum of principal minors.
  const double s12 = tr - l, p12 = m2 - l * s12;
  const double disc = std::max(0.0, s12 * s12 - 4.0 * p12);
  *l0_out = static_cast<float>(l);
  *l1_out = static_cast<float>(0.5 * (s12 - std::sqrt(disc)));
  return true;
}

/// Mean, normal (toward the camera) and own-fit MSE of float sums; false for < 3 points.
/// `cov6` (optional) receives the covariance (xx, xy, xz, yy, yz, zz).
bool FitSums(const CellSums& cc, Eigen::Vector3f* mean, Eigen::Vector3f* normal, float* mse,
             float* cov6, float* lambda1 = nullptr) {
  if (cc.n < 3.0f) return false;
  const float inv = 1.0f / cc.n;
  const Eigen::Vector3f m(cc.sx * inv, cc.sy * inv, cc.sz * inv);
  Eigen::Matrix3f cov;
  cov(0, 0) = cc.sxx * inv - m.x() * m.x();
  cov(0, 1) = cc.sxy * inv - m.x() * m.y();
  cov(0, 2) = cc.sxz * inv - m.x() * m.z();
  cov(1, 1) = cc.syy * inv - m.y() * m.y();
  cov(1, 2) = cc.syz * inv - m.y() * m.z();
  cov(2, 2) = cc.szz * inv - m.z() * m.z();
  cov(1, 0) = cov(0, 1);
  cov(2, 0) = cov(0, 2);
  cov(2, 1) = cov(1, 2);
  Eigen::Vector3f nrm;
  float l0 = 0.0f, l1 = 0.0f;
  if (!SmallestEigen(cov, &l0, &l1, &nrm)) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> es;
    es.computeDirect(cov);
    l0 = es.eigenvalues()(0);
    l1 = es.eigenvalues()(1);
    nrm = es.eigenvectors().col(0);
  }
  *mse = std::max(0.0f, l0);
  if (lambda1) *lambda1 = l1;
  if (nrm.dot(m) > 0.0f) nrm = -nrm;  // toward the camera
  *normal = nrm;
  *mean = m;
  if (cov6) {
    cov6[0] = cov(0, 0);
    cov6[1] = cov(0, 1);
    cov6[2] = cov(0, 2);
    cov6[3] = cov(1, 1);
    cov6[4] = cov(1, 2);
    cov6[5] = cov(2, 2);
  }
  return true;
}

/// A plane in the working form of region growing (float, camera frame).
struct WorkPlane {
  Eigen::Vector3f n = Eigen::Vector3f::UnitZ();
  float d = 0.0f;
};

/// Least-squares plane of running sums (normal toward the camera).
bool FitWork(const PlaneStats& s, WorkPlane* out) {
  const auto fit = s.Fit();
  if (!fit) return false;
  out->n = fit->plane.normal.cast<float>();
  out->d = static_cast<float>(fit->plane.d);
  return true;
}

/// One region being grown.
struct Region {
  PlaneStats stats;         ///< Sums of the region's cells (and later refined pixels).
  WorkPlane plane;          ///< Current fit.
  double count_at_fit = 0;  ///< stats.count when `plane` was fitted.
  std::vector<int32_t> cells;
  int parent = -1;       ///< Union-find parent during region merging (-1 = root).
  int merged_into = -1;  ///< Region this one was folded into (-1 = none).
  bool alive = true;
};

/// Weighted running sums relative to a reference point (the region's unweighted centroid, so
/// that the covariance does not cancel catastrophically), for the final refit of section 6.
struct WeightedSums {
  double w = 0, x = 0, y = 0, z = 0, xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
  int n = 0;  ///< Unweighted number of points.
  void Add(double wi, double px, double py, double pz) {
    w += wi;
    x += wi * px;
    y += wi * py;
    z += wi * pz;
    xx += wi * px * px;
    xy += wi * px * py;
    xz += wi * px * pz;
    yy += wi * py * py;
    yz += wi * py * pz;
    zz += wi * pz * pz;
    ++n;
  }
};

/// Weighted least-squares plane of `ws` (points relative to `ref`), normal toward the camera.
/// False for fewer than three points.
bool FitWeighted(const WeightedSums& ws, const Eigen::Vector3d& ref, Plane* out) {
  if (ws.n < 3 || !(ws.w > 0.0)) return false;
  const double inv = 1.0 / ws.w;
  const Eigen::Vector3d m(ws.x * inv, ws.y * inv, ws.z * inv);
  Eigen::Matrix3d cov;
  cov << ws.xx * inv, ws.xy * inv, ws.xz * inv, ws.xy * inv, ws.yy * inv, ws.yz * inv, ws.xz * inv,
      ws.yz * inv, ws.zz * inv;
  cov -= m * m.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov);
  *out = Plane::FromPointNormal(m + ref, es.eigenvectors().col(0))
             .OrientedToward(Eigen::Vector3d::Zero());
  return true;
}

int FindRoot(std::vector<Region>& regions, int r) {
  while (regions[r].parent >= 0) {
    const int p = regions[r].parent;
    if (regions[p].parent >= 0) regions[r].parent = regions[p].parent;  // path halving
    r = p;
  }
  return r;
}

}  // namespace

std::vector<DetectedPlane> DetectOrganized(const DepthImage& depth, const PinholeCamera& camera,
                                           const PreprocessConfig& pre, const OrganizedConfig& cfg,
                                           OrganizedScratch& s) {
  const int W = depth.width(), H = depth.height();
  const int st = pre.stride_px;
  const int sw = (W + st - 1) / st, sh = (H + st - 1) / st;    // sampled grid
  const int cs = cfg.cell_size_px / st;                        // cell edge, sampled pixels
  const int gw = (sw + cs - 1) / cs, gh = (sh + cs - 1) / cs;  // cell grid
  const int ncells = gw * gh;
  const DepthNoiseModel noise = cfg.depth_noise();

  // ---- 1. Fused back-projection, range filter and per-cell sums. ----
  s.x_of_col.resize(sw);
  for (int i = 0; i < sw; ++i) {
    s.x_of_col[i] = static_cast<float>((i * st - camera.cx) / camera.fx);
  }
  s.z.resize(static_cast<size_t>(sw) * sh);
  s.sums.assign(ncells, CellSums{0, 0, 0, 0, 0, 0, 0, 0, 0, 0});
  const float inv_scale = static_cast<float>(1.0 / depth.depth_scale);
  const float zmin = static_cast<float>(pre.min_depth_m),
              zmax = static_cast<float>(pre.max_depth_m);
  const float rmin2 = zmin * zmin, rmax2 = zmax * zmax;
  const uint16_t* raw = depth.raw.data.data();
  for (int j = 0; j < sh; ++j) {
    const int v = j * st;
    const float yf = static_cast<float>((v - camera.cy) / camera.fy);
    const uint16_t* row = raw + static_cast<size_t>(v) * W;
    float* zrow = s.z.data() + static_cast<size_t>(j) * sw;
    // Depth in metres with invalid / out-of-range pixels set to 0 (vectorizable).
    if (pre.euclidean_range) {
      for (int i = 0; i < sw; ++i) {
        const uint16_t r = row[i * st];
        const float z = static_cast<float>(r) * inv_scale;
        const float xf = s.x_of_col[i];
        const float r2 = z * z * (1.0f + xf * xf + yf * yf);
        zrow[i] = (r != 0 && r != 65535 && r2 >= rmin2 && r2 <= rmax2) ? z : 0.0f;
      }
    } else {
      for (int i = 0; i < sw; ++i) {
        const uint16_t r = row[i * st];
        const float z = static_cast<float>(r) * inv_scale;
        zrow[i] = (r != 0 && r != 65535 && z >= zmin && z <= zmax) ? z : 0.0f;
      }
    }
    CellSums* cell_row = s.sums.data() + static_cast<size_t>(j / cs) * gw;
    for (int gx = 0; gx < gw; ++gx) {
      const int i0 = gx * cs, i1 = std::min(sw, i0 + cs);
      // Sums relative to the ray through the cell corner are not needed: float is ample for
      // 100 points; accumulate x = xf z, y = yf z on the fly.
      float n = 0, sx = 0, sz = 0, sxx = 0, sxz = 0, szz = 0;
      for (int i = i0; i < i1; ++i) {
        const float z = zrow[i];
        const float x = s.x_of_col[i] * z;
        n += z > 0.0f ? 1.0f : 0.0f;
        sx += x;
        sz += z;
        sxx += x * x;
        sxz += x * z;
        szz += z * z;
      }
      // y = yf z within one row, so its sums follow from the z sums.
      CellSums& c = cell_row[gx];
      c.n += n;
      c.sx += sx;
      c.sy += yf * sz;
      c.sz += sz;
      c.sxx += sxx;
      c.sxy += yf * sxz;
      c.sxz += sxz;
      c.syy += yf * yf * szz;
      c.syz += yf * szz;
      c.szz += szz;
    }
  }

  // ---- 2. Per-cell fit and planarity test. ----
  s.planar.assign(ncells, 0);
  s.cell_normal.resize(3 * static_cast<size_t>(ncells));
  s.cell_mean.resize(3 * static_cast<size_t>(ncells));
  s.cell_cov.resize(6 * static_cast<size_t>(ncells));
  s.cell_mse.resize(ncells);
  s.cell_sigma.resize(ncells);
  s.order.clear();
  const float planarity2 =
      static_cast<float>(cfg.planarity_sigma_factor * cfg.planarity_sigma_factor);
  for (int gy = 0; gy < gh; ++gy) {
    const int rows = std::min(sh, (gy + 1) * cs) - gy * cs;
    for (int gx = 0; gx < gw; ++gx) {
      const int c = gy * gw + gx;
      const int cols = std::min(sw, (gx + 1) * cs) - gx * cs;
      const CellSums& cc = s.sums[c];
      if (cc.n < 3.0f || cc.n < static_cast<float>(cfg.min_valid_fraction * rows * cols)) continue;
      Eigen::Vector3f m, nrm;
      float mse = 0.0f, lambda1 = 0.0f;
      float* cv = &s.cell_cov[6 * static_cast<size_t>(c)];
      if (!FitSums(cc, &m, &nrm, &mse, cv, &lambda1)) continue;
      const float sigma = noise.Sigma(m.z());
      s.cell_normal[3 * c] = nrm.x();
      s.cell_normal[3 * c + 1] = nrm.y();
      s.cell_normal[3 * c + 2] = nrm.z();
      s.cell_mean[3 * c] = m.x();
      s.cell_mean[3 * c + 1] = m.y();
      s.cell_mean[3 * c + 2] = m.z();
      s.cell_mse[c] = mse;
      s.cell_sigma[c] = sigma;
      // A degenerate cell (points along a line) has a second eigenvalue as small as the first.
      if (mse < planarity2 * sigma * sigma && lambda1 > mse) {
        s.planar[c] = 1;
        s.order.push_back(c);
      }
    }
  }
  // Neighbourhood-smoothed normals: a single cell of a far surface holds few points, and Kinect
  // disparity quantization makes it step-like, so its own normal can be tens of degrees off.
  // The fit of the planar cells of its 3x3 block (when that block is itself planar) replaces it
  // for the seed choice and the angle test; its MSE ranks the seeds.
  s.seed_score.resize(ncells);
  if (cfg.smooth_normals) {
    s.smooth_normal.resize(3 * static_cast<size_t>(ncells));
    for (const int32_t c : s.order) {
      const int gx = c % gw, gy = c / gw;
      CellSums acc{0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
      int members = 0;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = gx + dx, y = gy + dy;
          if (x < 0 || y < 0 || x >= gw || y >= gh || !s.planar[y * gw + x]) continue;
          const CellSums& q = s.sums[y * gw + x];
          acc.n += q.n;
          acc.sx += q.sx;
          acc.sy += q.sy;
          acc.sz += q.sz;
          acc.sxx += q.sxx;
          acc.sxy += q.sxy;
          acc.sxz += q.sxz;
          acc.syy += q.syy;
          acc.syz += q.syz;
          acc.szz += q.szz;
          ++members;
        }
      }
      float* sn = &s.smooth_normal[3 * static_cast<size_t>(c)];
      sn[0] = s.cell_normal[3 * c];
      sn[1] = s.cell_normal[3 * c + 1];
      sn[2] = s.cell_normal[3 * c + 2];
      s.seed_score[c] = 4.0f * s.cell_mse[c] + 1.0f;  // isolated cells seed last
      if (members < 3) continue;
      Eigen::Vector3f m;
      float mse = 0.0f;
      Eigen::Vector3f nrm;
      if (!FitSums(acc, &m, &nrm, &mse, nullptr)) continue;
      const float sigma = noise.Sigma(m.z());
      if (mse >= planarity2 * sigma * sigma) continue;
      sn[0] = nrm.x();
      sn[1] = nrm.y();
      sn[2] = nrm.z();
      s.seed_score[c] = mse / (sigma * sigma) / static_cast<float>(members);
    }
  } else {
    s.smooth_normal = s.cell_normal;
    for (const int32_t c : s.order) s.seed_score[c] = s.cell_mse[c];
  }
  // Sort by (score, cell) packed into one integer key: non-negative floats order like their bit
  // patterns, and the cell index breaks ties deterministically.
  s.sort_keys.resize(s.order.size());
  for (size_t k = 0; k < s.order.size(); ++k) {
    uint32_t bits;
    const float score = std::max(0.0f, s.seed_score[s.order[k]]);
    std::memcpy(&bits, &score, sizeof bits);
    s.sort_keys[k] = (static_cast<uint64_t>(bits) << 32) | static_cast<uint32_t>(s.order[k]);
  }
  std::sort(s.sort_keys.begin(), s.sort_keys.end());
  for (size_t k = 0; k < s.order.size(); ++k) {
    s.order[k] = static_cast<int32_t>(s.sort_keys[k] & 0xffffffffu);
  }

  // ---- 3. Seeded region growing over the 4-neighbour cell graph (explicit queue). ----
  s.label.assign(ncells, -1);
  s.seeded.assign(ncells, 0);
  std::vector<Region> regions;
  const float cos_merge = static_cast<float>(std::cos(cfg.merge_angle_deg * M_PI / 180.0));
  const float merge_off = static_cast<float>(cfg.merge_offset_m);
  const float merge_k = static_cast<float>(cfg.merge_sigma_factor);
  // Mean squared distance of cell c's points to plane p, from the cell's covariance (O(1)).
  auto cell_ms_dist = [&](int c, const WorkPlane& p) {
    const float* cv = &s.cell_cov[6 * static_cast<size_t>(c)];
    const float* m = &s.cell_mean[3 * static_cast<size_t>(c)];
    const Eigen::Vector3f& n = p.n;
    const float var =
        n.x() * n.x() * cv[0] + n.y() * n.y() * cv[3] + n.z() * n.z() * cv[5] +
        2.0f * (n.x() * n.y() * cv[1] + n.x() * n.z() * cv[2] + n.y() * n.z() * cv[4]);
    const float off = n.x() * m[0] + n.y() * m[1] + n.z() * m[2] + p.d;
    return var + off * off;
  };
  // Breadth-first growth of region R (label `rid`) from the cells in s.queue over the 4-neighbour
  // cell graph (explicit queue, never recursion). A free planar neighbour joins when its normal
  // (from `normals`) is within acos(cos_min) of R's plane and its points lie within the noise
  // band of that plane. With `refit_while_growing`, R is refitted whenever it has grown by a
  // quarter (amortized O(1) per merge).
  auto grow = [&](Region& R, int rid, const std::vector<float>& normals, float cos_min,
                  bool refit_while_growing) {
    for (size_t qi = 0; qi < s.queue.size(); ++qi) {
      const int c = s.queue[qi];
      const int cx = c % gw, cy = c / gw;
      const int nb[4] = {cx > 0 ? c - 1 : -1, cx + 1 < gw ? c + 1 : -1, cy > 0 ? c - gw : -1,
                         cy + 1 < gh ? c + gw : -1};
      for (const int q : nb) {
        if (q < 0 || !s.planar[q] || s.label[q] >= 0) continue;
        const float cosang = R.plane.n.x() * normals[3 * q] + R.plane.n.y() * normals[3 * q + 1] +
                             R.plane.n.z() * normals[3 * q + 2];
        if (cosang < cos_min) continue;
        const float tol = merge_off + merge_k * s.cell_sigma[q];
        if (cell_ms_dist(q, R.plane) > tol * tol) continue;
        s.label[q] = rid;
        R.cells.push_back(q);
        R.stats.Merge(ToStats(s.sums[q]));
        s.queue.push_back(q);
        if (refit_while_growing && R.stats.count > 1.25 * R.count_at_fit) {
          FitWork(R.stats, &R.plane);
          R.count_at_fit = R.stats.count;
        }
      }
    }
  };
  for (const int32_t seed : s.order) {
    if (s.label[seed] >= 0 || s.seeded[seed]) continue;
    s.seeded[seed] = 1;
    const int rid = static_cast<int>(regions.size());
    regions.emplace_back();
    Region& R = regions.back();
    R.stats = ToStats(s.sums[seed]);
    R.plane.n = Eigen::Vector3f(s.smooth_normal[3 * seed], s.smooth_normal[3 * seed + 1],
                                s.smooth_normal[3 * seed + 2]);
    R.plane.d = -R.plane.n.dot(Eigen::Vector3f(s.cell_mean[3 * seed], s.cell_mean[3 * seed + 1],
                                               s.cell_mean[3 * seed + 2]));
    R.count_at_fit = R.stats.count;
    s.label[seed] = rid;
    R.cells.push_back(seed);
    s.queue.clear();
    s.queue.push_back(seed);
    grow(R, rid, s.smooth_normal, cos_merge, /*refit_while_growing=*/true);
    if (static_cast<int>(R.cells.size()) < cfg.min_region_cells) {
      // Too small to be a region: release its cells (they may still join a later region or be
      // refined into a neighbour) but never seed from them again.
      for (const int c : R.cells) {
        s.label[c] = -1;
        s.seeded[c] = 1;
      }
      regions.pop_back();
      continue;
    }
    FitWork(R.stats, &R.plane);
    R.count_at_fit = R.stats.count;
  }

  // ---- 4. Merge regions on the same plane that touch (within one cell gap), or that are only
  // separated in the image by things in front of the plane (occluders such as a chair in front
  // of the floor): both are one physical surface. ----
  const float cos_rmerge = static_cast<float>(std::cos(cfg.region_merge_angle_deg * M_PI / 180.0));
  const float rmerge_off = static_cast<float>(cfg.region_merge_offset_m);
  auto same_plane = [&](int a, int b) {
    const Region& A = regions[a];
    const Region& B = regions[b];
    if (A.plane.n.dot(B.plane.n) < cos_rmerge) return false;
    const Eigen::Vector3f ca = (A.stats.sum / A.stats.count).cast<float>();
    const Eigen::Vector3f cb = (B.stats.sum / B.stats.count).cast<float>();
    return std::abs(B.plane.n.dot(ca) + B.plane.d) < rmerge_off &&
           std::abs(A.plane.n.dot(cb) + A.plane.d) < rmerge_off;
  };
  // Folds every region into its union-find root and refits the roots.
  auto apply_merges = [&]() {
    bool any = false;
    std::vector<int> roots(regions.size());
    for (int r = 0; r < static_cast<int>(regions.size()); ++r) roots[r] = FindRoot(regions, r);
    for (int r = 0; r < static_cast<int>(regions.size()); ++r) {
      const int root = roots[r];
      if (root == r) continue;
      Region& dst = regions[root];
      Region& src = regions[r];
      dst.stats.Merge(src.stats);
      dst.cells.insert(dst.cells.end(), src.cells.begin(), src.cells.end());
      src.cells.clear();
      src.stats = PlaneStats();
      src.alive = false;
      src.parent = -1;
      src.merged_into = root;
      any = true;
    }
    if (!any) return;
    for (int c = 0; c < ncells; ++c) {
      int l = s.label[c];
      if (l < 0) continue;
      while (regions[l].merged_into >= 0) l = regions[l].merged_into;
      s.label[c] = l;
    }
    for (Region& R : regions) {
      if (R.alive) FitWork(R.stats, &R.plane);
    }
  };
  if (regions.size() > 1) {
    for (int gy = 0; gy < gh; ++gy) {
      for (int gx = 0; gx < gw; ++gx) {
        const int c = gy * gw + gx;
        const int a = s.label[c];
        if (a < 0) continue;
        const int cand[4] = {gx + 1 < gw ? c + 1 : -1, gx + 2 < gw ? c + 2 : -1,
                             gy + 1 < gh ? c + gw : -1, gy + 2 < gh ? c + 2 * gw : -1};
        for (const int q : cand) {
          if (q < 0) continue;
          const int b = s.label[q];
          if (b < 0 || b == a) continue;
          const int ra = FindRoot(regions, a), rb = FindRoot(regions, b);
          if (ra == rb || !same_plane(a, b)) continue;
          regions[std::max(ra, rb)].parent = std::min(ra, rb);
        }
      }
    }
    apply_merges();
  }
  if (cfg.region_merge_occluded && regions.size() > 1) {
    // Cell of the projected centroid of each region.
    std::vector<int> centre_cell(regions.size(), -1);
    for (size_t r = 0; r < regions.size(); ++r) {
      if (!regions[r].alive) continue;
      const Eigen::Vector3d c = regions[r].stats.sum / regions[r].stats.count;
      const int i =
          std::clamp(static_cast<int>((camera.fx * c.x() / c.z() + camera.cx) / st), 0, sw - 1);
      const int j =
          std::clamp(static_cast<int>((camera.fy * c.y() / c.z() + camera.cy) / st), 0, sh - 1);
      centre_cell[r] = (j / cs) * gw + i / cs;
    }
    // True when every cell on the straight cell-grid path between the two centroids is empty,
    // part of a or b, or has its mean point in front of (or on) plane P.
    auto path_unoccluded = [&](int a, int b) {
      const WorkPlane& P = regions[a].plane;
      const int x0 = centre_cell[a] % gw, y0 = centre_cell[a] / gw;
      const int x1 = centre_cell[b] % gw, y1 = centre_cell[b] / gw;
      const int steps = std::max(std::abs(x1 - x0), std::abs(y1 - y0));
      for (int k = 0; k <= steps; ++k) {
        const int x = steps ? x0 + (x1 - x0) * k / steps : x0;
        const int y = steps ? y0 + (y1 - y0) * k / steps : y0;
        const int c = y * gw + x;
        const int l = s.label[c];
        if (l == a || l == b) continue;
        const CellSums& cc = s.sums[c];
        if (cc.n < 1.0f) continue;
        const Eigen::Vector3f m(cc.sx / cc.n, cc.sy / cc.n, cc.sz / cc.n);
        const float dist = P.n.dot(m) + P.d;  // > 0: between camera and plane
        if (dist < -(rmerge_off + 3.0f * noise.Sigma(m.z()))) return false;
      }
      return true;
    };
    for (size_t a = 0; a < regions.size(); ++a) {
      if (!regions[a].alive) continue;
      for (size_t b = a + 1; b < regions.size(); ++b) {
        if (!regions[b].alive) continue;
        const int ra = FindRoot(regions, static_cast<int>(a));
        const int rb = FindRoot(regions, static_cast<int>(b));
        if (ra == rb || !same_plane(static_cast<int>(a), static_cast<int>(b))) continue;
        if (!path_unoccluded(static_cast<int>(a), static_cast<int>(b)) ||
            !path_unoccluded(static_cast<int>(b), static_cast<int>(a))) {
          continue;
        }
        regions[std::max(ra, rb)].parent = std::min(ra, rb);
      }
    }
    apply_merges();
  }

  // ---- 4b. Regrowth: with the regions' planes now fitted on many cells, unassigned planar
  // cells next to a region join it when their points lie within the noise of its plane (their
  // own normals, unreliable far away, only need to be within twice the merge angle). ----
  if (cfg.regrow && !regions.empty()) {
    const float cos_regrow =
        static_cast<float>(std::cos(std::min(89.0, 2.0 * cfg.merge_angle_deg) * M_PI / 180.0));
    for (int r = 0; r < static_cast<int>(regions.size()); ++r) {
      Region& R = regions[r];
      if (!R.alive) continue;
      s.queue.assign(R.cells.begin(), R.cells.end());
      const size_t before = R.cells.size();
      grow(R, r, s.cell_normal, cos_regrow, /*refit_while_growing=*/false);
      if (R.cells.size() != before) FitWork(R.stats, &R.plane);
    }
  }

  // ---- 5. Pixel-level refinement of unassigned cells bordering a plane. ----
  // Refined pixels are recorded in s.pixel_region (written only inside refined cells).
  s.refined.assign(ncells, 0);
  s.pixel_region.resize(static_cast<size_t>(sw) * sh);
  if (cfg.refine_boundaries && !regions.empty()) {
    const float refine_k = static_cast<float>(cfg.refine_sigma_factor);
    for (int gy = 0; gy < gh; ++gy) {
      for (int gx = 0; gx < gw; ++gx) {
        const int c = gy * gw + gx;
        if (s.label[c] >= 0 || s.sums[c].n < 1.0f) continue;
        int cand[8];
        int ncand = 0;
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int x = gx + dx, y = gy + dy;
            if ((dx == 0 && dy == 0) || x < 0 || y < 0 || x >= gw || y >= gh) continue;
            const int l = s.label[y * gw + x];
            if (l < 0 || std::find(cand, cand + ncand, l) != cand + ncand) continue;
            cand[ncand++] = l;
          }
        }
        if (ncand == 0) continue;
        s.refined[c] = 1;
        const int i0 = gx * cs, i1 = std::min(sw, i0 + cs);
        const int j0 = gy * cs, j1 = std::min(sh, j0 + cs);
        for (int j = j0; j < j1; ++j) {
          const float yf = static_cast<float>((j * st - camera.cy) / camera.fy);
          const float* zrow = s.z.data() + static_cast<size_t>(j) * sw;
          int32_t* lrow = s.pixel_region.data() + static_cast<size_t>(j) * sw;
          for (int i = i0; i < i1; ++i) {
            lrow[i] = -1;
            const float z = zrow[i];
            if (z <= 0.0f) continue;
            const Eigen::Vector3f p(s.x_of_col[i] * z, yf * z, z);
            const float tol = refine_k * noise.Sigma(z);
            int best = -1;
            float best_d = tol;
            for (int k = 0; k < ncand; ++k) {
              const WorkPlane& P = regions[cand[k]].plane;
              const float dist = std::abs(P.n.dot(p) + P.d);
              if (dist < best_d) {
                best_d = dist;
                best = cand[k];
              }
            }
            if (best < 0) continue;
            regions[best].stats.Add(p.cast<double>());
            lrow[i] = best;
          }
        }
      }
    }
  }

  // ---- 5b. Plane completion: every still unclaimed pixel joins the closest reportable plane
  // within complete_sigma_factor * sigma(z). A floor seen in pieces (between chair legs,
  // through chair backs) or a wall behind clutter then gets all its pixels and a fit over its
  // whole visible extent, which matters on real sensors whose depth is distorted toward the
  // image borders. ----
  if (cfg.complete_planes) {
    std::vector<int> cand;
    for (int r = 0; r < static_cast<int>(regions.size()); ++r) {
      if (regions[r].alive && regions[r].stats.count >= cfg.min_inliers) cand.push_back(r);
    }
    std::sort(cand.begin(), cand.end(), [&](int a, int b) {
      return regions[a].stats.count > regions[b].stats.count ||
             (regions[a].stats.count == regions[b].stats.count && a < b);
    });
    if (cand.size() > 32) cand.resize(32);
    std::vector<float> pn(4 * cand.size());
    for (size_t k = 0; k < cand.size(); ++k) {
      FitWork(regions[cand[k]].stats, &regions[cand[k]].plane);
      const WorkPlane& P = regions[cand[k]].plane;
      pn[4 * k] = P.n.x();
      pn[4 * k + 1] = P.n.y();
      pn[4 * k + 2] = P.n.z();
      pn[4 * k + 3] = P.d;
    }
    const float complete_k = static_cast<float>(cfg.complete_sigma_factor);
    const int ncand = static_cast<int>(cand.size());
    for (int c = 0; c < ncells && ncand > 0; ++c) {
      if (s.label[c] >= 0 || s.sums[c].n < 1.0f) continue;
      // Planes that can hold a point of this cell: the cell's mean is within the largest
      // tolerance plus ~2.5 standard deviations of its spread from the plane.
      const CellSums& cc = s.sums[c];
      const float inv = 1.0f / cc.n;
      const Eigen::Vector3f m(cc.sx * inv, cc.sy * inv, cc.sz * inv);
      const float spread2 = std::max(0.0f, (cc.sxx + cc.syy + cc.szz) * inv - m.squaredNorm());
      const float reach = 2.5f * std::sqrt(spread2) + complete_k * noise.Sigma(m.z()) * 2.0f;
      int local[32];
      int nlocal = 0;
      for (int k = 0; k < ncand; ++k) {
        const float dist =
            pn[4 * k] * m.x() + pn[4 * k + 1] * m.y() + pn[4 * k + 2] * m.z() + pn[4 * k + 3];
        if (std::abs(dist) < reach) local[nlocal++] = k;
      }
      if (nlocal == 0) continue;
      const bool was_refined = s.refined[c] != 0;
      s.refined[c] = 1;
      const int gx = c % gw, gy = c / gw;
      const int i0 = gx * cs, i1 = std::min(sw, i0 + cs);
      const int j0 = gy * cs, j1 = std::min(sh, j0 + cs);
      for (int j = j0; j < j1; ++j) {
        const float yf = static_cast<float>((j * st - camera.cy) / camera.fy);
        const float* zrow = s.z.data() + static_cast<size_t>(j) * sw;
        int32_t* lrow = s.pixel_region.data() + static_cast<size_t>(j) * sw;
        for (int i = i0; i < i1; ++i) {
          if (!was_refined) lrow[i] = -1;
          const float z = zrow[i];
          if (z <= 0.0f || lrow[i] >= 0) continue;
          const float x = s.x_of_col[i] * z, y = yf * z;
          float best_d = complete_k * noise.Sigma(z);
          int best = -1;
          for (int t = 0; t < nlocal; ++t) {
            const int k = local[t];
            const float dist =
                std::abs(pn[4 * k] * x + pn[4 * k + 1] * y + pn[4 * k + 2] * z + pn[4 * k + 3]);
            if (dist < best_d) {
              best_d = dist;
              best = k;
            }
          }
          if (best < 0) continue;
          regions[cand[best]].stats.Add(Eigen::Vector3d(x, y, z));
          lrow[i] = cand[best];
        }
      }
    }
  }

  // ---- 6. Drop small regions, gather inliers in row-major order, final least-squares refit. ----
  std::vector<int> out_of_region(regions.size(), -1);
  std::vector<std::vector<int32_t>> pixels;
  for (size_t r = 0; r < regions.size(); ++r) {
    if (!regions[r].alive || regions[r].stats.count < cfg.min_inliers) continue;
    out_of_region[r] = static_cast<int>(pixels.size());
    pixels.emplace_back();
    pixels.back().reserve(static_cast<size_t>(regions[r].stats.count));
  }
  if (pixels.empty()) return {};
  for (int j = 0; j < sh; ++j) {
    const float* zrow = s.z.data() + static_cast<size_t>(j) * sw;
    const int32_t* lrow = s.pixel_region.data() + static_cast<size_t>(j) * sw;
    const int32_t base = static_cast<int32_t>(j * st) * W;
    const int gy = j / cs;
    for (int gx = 0; gx < gw; ++gx) {
      const int c = gy * gw + gx;
      const int i0 = gx * cs, i1 = std::min(sw, i0 + cs);
      if (s.label[c] >= 0) {
        const int o = out_of_region[s.label[c]];
        if (o < 0) continue;
        std::vector<int32_t>& px = pixels[o];
        for (int i = i0; i < i1; ++i) {
          if (zrow[i] > 0.0f) px.push_back(base + i * st);
        }
      } else if (s.refined[c]) {
        for (int i = i0; i < i1; ++i) {
          if (lrow[i] < 0) continue;
          const int o = out_of_region[lrow[i]];
          if (o >= 0) pixels[o].push_back(base + i * st);
        }
      }
    }
  }
  // ---- 6b. Inverse-variance weighted refit with robust reweighting (IRLS). The depth noise
  // grows as sigma(z)^2 with range, so an equally weighted fit lets the far points of a plane
  // seen at a grazing angle tilt it; the maximum-likelihood plane under the noise model weights
  // every point by 1 / sigma(z)^2. Each further pass drops the points beyond
  // refit_sigma_factor * sigma(z) of the current fit (outliers the tolerant growth let in). ----
  const size_t nout = pixels.size();
  std::vector<Plane> refit(nout);
  if (cfg.weighted_refit) {
    std::vector<Eigen::Vector3d> ref(nout);
    for (size_t r = 0; r < regions.size(); ++r) {
      const int o = out_of_region[r];
      if (o < 0) continue;
      ref[o] = regions[r].stats.sum / regions[r].stats.count;
      const auto fit = regions[r].stats.Fit();
      refit[o] = fit ? fit->plane : Plane{};
    }
    std::vector<WeightedSums> ws(nout);
    for (int pass = 0; pass <= cfg.refit_irls_passes; ++pass) {
      std::fill(ws.begin(), ws.end(), WeightedSums{});
      // No cut in the first pass: the equally weighted start plane may be the tilted one.
      const double cut = pass > 0 ? cfg.refit_sigma_factor : 1e30;
      // Adds one sampled pixel (camera-frame point) to output plane o.
      auto add_pixel = [&](int o, double x, double y, double z) {
        const double sigma = noise.Sigma(static_cast<float>(z));
        if (std::abs(refit[o].SignedDistance(Eigen::Vector3d(x, y, z))) > cut * sigma) return;
        ws[o].Add(1.0 / (sigma * sigma), x - ref[o].x(), y - ref[o].y(), z - ref[o].z());
      };
      // Cells of a region (planar, so sigma(z) barely varies inside one): their points enter
      // through the cell's mean and covariance with the weight at the cell's mean depth, and the
      // robust cut applies to the cell's RMS distance to the plane (O(1) per cell).
      for (int c = 0; c < ncells; ++c) {
        if (s.label[c] < 0) continue;
        const int o = out_of_region[s.label[c]];
        if (o < 0) continue;
        const float sigma = s.cell_sigma[c];
        if (pass > 0) {
          const WorkPlane P{refit[o].normal.cast<float>(), static_cast<float>(refit[o].d)};
          if (cell_ms_dist(c, P) > static_cast<float>(cut * cut) * sigma * sigma) continue;
        }
        const double wi = static_cast<double>(s.sums[c].n) / (static_cast<double>(sigma) * sigma);
        const float* m = &s.cell_mean[3 * static_cast<size_t>(c)];
        const float* cv = &s.cell_cov[6 * static_cast<size_t>(c)];
        const double mx = m[0] - ref[o].x(), my = m[1] - ref[o].y(), mz = m[2] - ref[o].z();
        WeightedSums& a = ws[o];
        a.w += wi;
        a.x += wi * mx;
        a.y += wi * my;
        a.z += wi * mz;
        a.xx += wi * (cv[0] + mx * mx);
        a.xy += wi * (cv[1] + mx * my);
        a.xz += wi * (cv[2] + mx * mz);
        a.yy += wi * (cv[3] + my * my);
        a.yz += wi * (cv[4] + my * mz);
        a.zz += wi * (cv[5] + mz * mz);
        a.n += static_cast<int>(s.sums[c].n);
      }
      // Refined and completed pixels, one by one.
      for (int j = 0; j < sh; ++j) {
        const float yf = static_cast<float>((j * st - camera.cy) / camera.fy);
        const float* zrow = s.z.data() + static_cast<size_t>(j) * sw;
        const int32_t* lrow = s.pixel_region.data() + static_cast<size_t>(j) * sw;
        const int gy = j / cs;
        for (int gx = 0; gx < gw; ++gx) {
          const int c = gy * gw + gx;
          if (s.label[c] >= 0 || !s.refined[c]) continue;
          const int i0 = gx * cs, i1 = std::min(sw, i0 + cs);
          for (int i = i0; i < i1; ++i) {
            if (lrow[i] < 0) continue;
            const int o = out_of_region[lrow[i]];
            const double z = zrow[i];
            if (o >= 0) add_pixel(o, s.x_of_col[i] * z, yf * z, z);
          }
        }
      }
      for (size_t o = 0; o < nout; ++o) {
        Plane p;
        if (FitWeighted(ws[o], ref[o], &p)) refit[o] = p;
      }
    }
  }
  std::vector<DetectedPlane> planes;
  planes.reserve(pixels.size());
  for (size_t r = 0; r < regions.size(); ++r) {
    const int o = out_of_region[r];
    if (o < 0) continue;
    auto dp = DetectedPlaneFromStats(regions[r].stats, std::move(pixels[o]));
    if (!dp) continue;
    if (cfg.weighted_refit) {
      // Inliers, stats, centroid and extent stay those of all (unweighted) points; the plane is
      // the weighted fit and the RMSE is measured against it.
      const PlaneStats& st_r = regions[r].stats;
      const Eigen::Vector3d mean = st_r.sum / st_r.count;
      const Eigen::Matrix3d cov = st_r.sum_outer / st_r.count - mean * mean.transpose();
      const Eigen::Vector3d& n = refit[o].normal;
      const double off = refit[o].SignedDistance(mean);
      dp->plane_cam = refit[o];
      dp->rmse_m = std::sqrt(std::max(0.0, n.dot(cov * n) + off * off));
    }
    planes.push_back(std::move(*dp));
  }
  return planes;
}

}  // namespace strux::detection::internal
