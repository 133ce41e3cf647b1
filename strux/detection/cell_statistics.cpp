/// \file cell_statistics.cpp
/// Steps 1-3a of the organized detector (organized_steps.hpp): the sampled grid, the paper's
/// down-sampling and distance filtration, per-cell sums and fits, and the seed order.

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "strux/detection/organized_steps.hpp"

namespace strux::detection::internal {

SampleGrid MakeSampleGrid(const PinholeCamera& camera, const PreprocessConfig& pre,
                          const OrganizedConfig& cfg) {
  SampleGrid g;
  g.width = camera.width;
  g.height = camera.height;
  g.stride_px = camera.PixelsForAngle(pre.sample_angle_deg);
  g.cols = (g.width + g.stride_px - 1) / g.stride_px;
  g.rows = (g.height + g.stride_px - 1) / g.stride_px;
  g.cell_samples = cfg.cell_size_samples;
  g.cells_x = (g.cols + g.cell_samples - 1) / g.cell_samples;
  g.cells_y = (g.rows + g.cell_samples - 1) / g.cell_samples;
  return g;
}

int MinPlaneSamples(const SampleGrid& grid, const PinholeCamera& camera,
                    const OrganizedConfig& cfg) {
  const double f = 0.5 * (std::abs(camera.fx) + std::abs(camera.fy));
  const double sample_deg = std::atan(grid.stride_px / f) * 180.0 / M_PI;
  return std::max(
      3, static_cast<int>(std::lround(cfg.min_plane_area_deg2 / (sample_deg * sample_deg))));
}

PlaneStats ToStats(const CellSums& c) {
  PlaneStats s;
  s.count = c.n;
  s.sum = Eigen::Vector3d(c.sx, c.sy, c.sz);
  s.sum_outer << c.sxx, c.sxy, c.sxz, c.sxy, c.syy, c.syz, c.sxz, c.syz, c.szz;
  return s;
}

void Region::Refit() {
  count_at_fit = stats.count;
  if (stats.count < 3.0) return;
  // Growth refits a region ~1000 times per frame: the trigonometry-free solver of the cells
  // instead of Eigen's closed form (same plane to float precision), Eigen when ill-conditioned.
  const Eigen::Vector3d mean = stats.sum / stats.count;
  const Eigen::Matrix3d cov = stats.sum_outer / stats.count - mean * mean.transpose();
  float l0 = 0.0f, l1 = 0.0f;
  Eigen::Vector3f n;
  if (!SmallestEigen(cov.cast<float>(), &l0, &l1, &n)) {
    const auto fit = stats.Fit();
    if (!fit) return;
    n = fit->plane.normal.cast<float>();
  }
  const Eigen::Vector3f m = mean.cast<float>();
  if (n.dot(m) > 0.0f) n = -n;  // toward the camera
  plane.n = n;
  plane.d = -n.dot(m);
}

void SampleDepth(const DepthImage& depth, const PinholeCamera& camera, const SampleGrid& grid,
                 const SensorConfig& sensor, bool euclidean_range, OrganizedScratch& s) {
  const int st = grid.stride_px, W = grid.width;
  s.x_of_col.resize(grid.cols);
  s.y_of_row.resize(grid.rows);
  for (int i = 0; i < grid.cols; ++i) {
    s.x_of_col[i] = static_cast<float>((i * st - camera.cx) / camera.fx);
  }
  for (int j = 0; j < grid.rows; ++j) {
    s.y_of_row[j] = static_cast<float>((j * st - camera.cy) / camera.fy);
  }
  s.z.resize(static_cast<size_t>(grid.cols) * grid.rows);
  const float inv_scale = static_cast<float>(1.0 / depth.depth_scale);
  const float zmin = static_cast<float>(sensor.min_depth_m);
  const float zmax = static_cast<float>(sensor.max_depth_m);
  const float rmin2 = zmin * zmin, rmax2 = zmax * zmax;
  const uint16_t* raw = depth.raw.data.data();
  for (int j = 0; j < grid.rows; ++j) {
    const uint16_t* row = raw + static_cast<size_t>(j * st) * W;
    float* zrow = s.z.data() + static_cast<size_t>(j) * grid.cols;
    const float yf = s.y_of_row[j];
    // Branch-free so that the loop vectorizes; raw 0 and 65535 are invalid.
    if (euclidean_range) {
      for (int i = 0; i < grid.cols; ++i) {
        const uint16_t r = row[i * st];
        const float z = static_cast<float>(r) * inv_scale;
        const float xf = s.x_of_col[i];
        const float r2 = z * z * (1.0f + xf * xf + yf * yf);
        zrow[i] = (r != 0 && r != 65535 && r2 >= rmin2 && r2 <= rmax2) ? z : 0.0f;
      }
    } else if (st == 2) {
      // Stride 2 (the default at VGA): each sample is the low half of a 32-bit pair of pixels
      // (little-endian), a load the compiler vectorizes; the last sample of an odd-width row
      // has no pair.
      const int pairs = W / 2;
      for (int i = 0; i < pairs; ++i) {
        uint32_t two;
        std::memcpy(&two, row + 2 * i, sizeof two);
        const uint32_t r = two & 0xffffu;
        const float z = static_cast<float>(r) * inv_scale;
        zrow[i] = (r != 0 && r != 65535 && z >= zmin && z <= zmax) ? z : 0.0f;
      }
      for (int i = pairs; i < grid.cols; ++i) {
        const uint16_t r = row[2 * i];
        const float z = static_cast<float>(r) * inv_scale;
        zrow[i] = (r != 0 && r != 65535 && z >= zmin && z <= zmax) ? z : 0.0f;
      }
    } else {
      for (int i = 0; i < grid.cols; ++i) {
        const uint16_t r = row[i * st];
        const float z = static_cast<float>(r) * inv_scale;
        zrow[i] = (r != 0 && r != 65535 && z >= zmin && z <= zmax) ? z : 0.0f;
      }
    }
  }
}

namespace {

/// Column sums of one row of cells: the ten sums of CellSums per sample column.
struct ColumnSums {
  float* t[10];
};

/// Adds one sample row (depths z, ray factors xf, row factor yf) to the column sums t[0..9]. The
/// restrict-qualified parameters let the compiler vectorize the loop without alias checks.
template <bool kFirst>
void AddRowToColumns(const float* __restrict z, const float* __restrict xf, float yf, int cols,
                     float* __restrict n, float* __restrict sx, float* __restrict sy,
                     float* __restrict sz, float* __restrict sxx, float* __restrict sxy,
                     float* __restrict sxz, float* __restrict syy, float* __restrict syz,
                     float* __restrict szz) {
  const float yy = yf * yf;
  // Within one row y = yf z, so every y term is a multiple of a z term.
  for (int i = 0; i < cols; ++i) {
    const float zi = z[i];
    const float x = xf[i] * zi;
    const float xz = x * zi, zz = zi * zi;
    // The first row of a cell row stores, the others add (no separate clearing pass).
    const float terms[10] = {
        zi > 0.0f ? 1.0f : 0.0f, x, yf * zi, zi, x * x, yf * xz, xz, yy * zz, yf * zz, zz};
    float* __restrict out[10] = {n, sx, sy, sz, sxx, sxy, sxz, syy, syz, szz};
    for (int t = 0; t < 10; ++t) {
      if constexpr (kFirst) {
        out[t][i] = terms[t];
      } else {
        out[t][i] += terms[t];
      }
    }
  }
}

}  // namespace

void AccumulateCellSums(const SampleGrid& grid, OrganizedScratch& s) {
  s.sums.assign(grid.num_cells(), CellSums{0, 0, 0, 0, 0, 0, 0, 0, 0, 0});
  const int cs = grid.cell_samples, cols = grid.cols;
  // Per row of cells: the rows' terms are summed down each sample column (whole-row loops the
  // compiler vectorizes), then the columns are summed across each cell. Float is ample for the
  // points of one cell.
  s.row_terms.resize(10 * static_cast<size_t>(cols));
  ColumnSums a;
  for (int k = 0; k < 10; ++k) a.t[k] = s.row_terms.data() + static_cast<size_t>(k) * cols;
  for (int gy = 0; gy < grid.cells_y; ++gy) {
    const int j0 = gy * cs, j1 = std::min(grid.rows, (gy + 1) * cs);
    for (int j = j0; j < j1; ++j) {
      auto add = j == j0 ? AddRowToColumns<true> : AddRowToColumns<false>;
      add(s.z.data() + static_cast<size_t>(j) * cols, s.x_of_col.data(), s.y_of_row[j], cols,
          a.t[0], a.t[1], a.t[2], a.t[3], a.t[4], a.t[5], a.t[6], a.t[7], a.t[8], a.t[9]);
    }
    CellSums* cell_row = s.sums.data() + static_cast<size_t>(gy) * grid.cells_x;
    for (int gx = 0; gx < grid.cells_x; ++gx) {
      const int i0 = gx * cs, i1 = std::min(cols, i0 + cs);
      float acc[10] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
      for (int k = 0; k < 10; ++k) {
        for (int i = i0; i < i1; ++i) acc[k] += a.t[k][i];
      }
      cell_row[gx] =
          CellSums{acc[0], acc[1], acc[2], acc[3], acc[4], acc[5], acc[6], acc[7], acc[8], acc[9]};
    }
  }
}

bool SmallestEigen(const Eigen::Matrix3f& cf, float* l0_out, float* l1_out, Eigen::Vector3f* v,
                   double max_l0, bool* above_limit) {
  const Eigen::Matrix3d c = cf.cast<double>();
  const double tr = c.trace();
  const double m2 = c(0, 0) * c(1, 1) - c(0, 1) * c(0, 1) + c(0, 0) * c(2, 2) - c(0, 2) * c(0, 2) +
                    c(1, 1) * c(2, 2) - c(1, 2) * c(1, 2);
  const double det = c.determinant();
  if (above_limit) *above_limit = false;
  // det / m2 (the first Newton step below) is a lower bound of the smallest eigenvalue: above
  // max_l0 nothing else is needed.
  if (m2 > 0.0 && det > max_l0 * m2) {
    if (above_limit) *above_limit = true;
    return false;
  }
  if (!(tr > 0.0)) return false;
  // p(l) = det(C - l I) is convex and decreasing on [0, l0] (l0 <= trace / 3), so Newton from 0
  // approaches the smallest root from below without overshoot. Its first step from 0 is
  // det / m2, where it starts. A relative step of 1e-5 is far below the float precision of the
  // cell sums.
  if (!(m2 > 0.0)) return false;
  double l = std::max(0.0, det / m2);
  for (int it = 0; it < 12; ++it) {
    const double p = ((-l + tr) * l - m2) * l + det;
    const double dp = (-3.0 * l + 2.0 * tr) * l - m2;
    if (!(dp < 0.0)) break;
    const double step = p / dp;
    l -= step;
    if (std::abs(step) <= 1e-5 * l + 1e-12 * tr) break;
  }
  l = std::max(0.0, l);
  // The eigenvector is the largest cross product of two rows of C - l I.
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

bool FitSums(const CellSums& cc, Eigen::Vector3f* mean, Eigen::Vector3f* normal, float* mse,
             float* cov6, float* lambda1, float max_mse) {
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
  bool above_limit = false;
  if (!SmallestEigen(cov, &l0, &l1, &nrm, max_mse, &above_limit)) {
    if (above_limit) return false;  // cannot pass the planarity test, whatever its normal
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
    const float c6[6] = {cov(0, 0), cov(0, 1), cov(0, 2), cov(1, 1), cov(1, 2), cov(2, 2)};
    std::memcpy(cov6, c6, sizeof c6);
  }
  return true;
}

void FitCells(const SampleGrid& grid, const OrganizedConfig& cfg, const DepthNoiseModel& noise,
              OrganizedScratch& s) {
  const int ncells = grid.num_cells();
  s.planar.assign(ncells, 0);
  s.cell_normal.resize(3 * static_cast<size_t>(ncells));
  s.cell_mean.resize(3 * static_cast<size_t>(ncells));
  s.cell_cov.resize(6 * static_cast<size_t>(ncells));
  s.cell_mse.resize(ncells);
  s.cell_sigma.resize(ncells);
  s.order.clear();
  const float planarity2 =
      static_cast<float>(cfg.planarity_sigma_factor * cfg.planarity_sigma_factor);
  for (int c = 0; c < ncells; ++c) {
    const int area = (grid.CellCol1(c) - grid.CellCol0(c)) * (grid.CellRow1(c) - grid.CellRow0(c));
    const CellSums& cc = s.sums[c];
    if (cc.n < 3.0f || cc.n < static_cast<float>(cfg.min_valid_fraction * area)) continue;
    Eigen::Vector3f m, nrm;
    float mse = 0.0f, lambda1 = 0.0f;
    // The planarity limit at the cell's mean depth; cells that cannot meet it skip the eigen
    // solve (only planar cells are used further on).
    const float sigma = noise.Sigma(cc.sz / cc.n);
    if (!FitSums(cc, &m, &nrm, &mse, &s.cell_cov[6 * static_cast<size_t>(c)], &lambda1,
                 planarity2 * sigma * sigma)) {
      continue;
    }
    std::memcpy(&s.cell_normal[3 * static_cast<size_t>(c)], nrm.data(), 3 * sizeof(float));
    std::memcpy(&s.cell_mean[3 * static_cast<size_t>(c)], m.data(), 3 * sizeof(float));
    s.cell_mse[c] = mse;
    s.cell_sigma[c] = sigma;
    // A degenerate cell (points along a line) has a second eigenvalue as small as the first.
    if (mse < planarity2 * sigma * sigma && lambda1 > mse) {
      s.planar[c] = 1;
      s.order.push_back(c);
    }
  }
}

namespace {

/// Seed normal and score of planar cell c from the fit of the planar cells of its 3x3 block:
/// one cell of a far surface holds few, disparity-quantized points, so its own normal can be
/// tens of degrees off.
void SmoothSeed(const SampleGrid& grid, const DepthNoiseModel& noise, float planarity2, int c,
                OrganizedScratch& s) {
  const int gx = c % grid.cells_x, gy = c / grid.cells_x;
  PlaneStats block;
  int members = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const int x = gx + dx, y = gy + dy;
      if (x < 0 || y < 0 || x >= grid.cells_x || y >= grid.cells_y) continue;
      if (!s.planar[y * grid.cells_x + x]) continue;
      block.Merge(ToStats(s.sums[y * grid.cells_x + x]));
      ++members;
    }
  }
  s.seed_score[c] = 4.0f * s.cell_mse[c] + 1.0f;  // isolated cells seed last
  if (members < 3) return;
  const auto fit = block.Fit();
  if (!fit) return;
  const float sigma = noise.Sigma(static_cast<float>(fit->centroid.z()));
  const float mse = static_cast<float>(fit->mse_m2);
  if (mse >= planarity2 * sigma * sigma) return;
  const Eigen::Vector3f n = fit->plane.normal.cast<float>();
  std::memcpy(&s.seed_normal[3 * static_cast<size_t>(c)], n.data(), 3 * sizeof(float));
  s.seed_score[c] = mse / (sigma * sigma) / static_cast<float>(members);
}

/// Sorts `keys` by their upper 32 bits: LSD radix sort, 4 passes of 8 bits. Stable, so keys
/// that enter in increasing lower word (cell index) keep that order among equal scores, which
/// is std::sort's order of the whole key.
void RadixSortByHighWord(std::vector<uint64_t>& keys, std::vector<uint64_t>& tmp) {
  tmp.resize(keys.size());
  for (int pass = 0; pass < 4; ++pass) {
    const int shift = 32 + 8 * pass;
    size_t count[257] = {0};
    for (const uint64_t k : keys) ++count[((k >> shift) & 0xff) + 1];
    for (int b = 0; b < 256; ++b) count[b + 1] += count[b];
    for (const uint64_t k : keys) tmp[count[(k >> shift) & 0xff]++] = k;
    keys.swap(tmp);
  }
}

}  // namespace

void OrderSeeds(const SampleGrid& grid, const OrganizedConfig& cfg, const DepthNoiseModel& noise,
                OrganizedScratch& s) {
  s.seed_score.resize(grid.num_cells());
  s.seed_normal = s.cell_normal;
  if (cfg.smooth_normals) {
    const float planarity2 =
        static_cast<float>(cfg.planarity_sigma_factor * cfg.planarity_sigma_factor);
    for (const int32_t c : s.order) SmoothSeed(grid, noise, planarity2, c, s);
  } else {
    for (const int32_t c : s.order) s.seed_score[c] = s.cell_mse[c];
  }
  // (score, cell) packed into one integer key: non-negative floats order like their bit
  // patterns, and the cell index breaks ties deterministically.
  s.sort_keys.resize(s.order.size());
  for (size_t k = 0; k < s.order.size(); ++k) {
    uint32_t bits;
    const float score = std::max(0.0f, s.seed_score[s.order[k]]);
    std::memcpy(&bits, &score, sizeof bits);
    s.sort_keys[k] = (static_cast<uint64_t>(bits) << 32) | static_cast<uint32_t>(s.order[k]);
  }
  RadixSortByHighWord(s.sort_keys, s.sort_tmp);
  for (size_t k = 0; k < s.order.size(); ++k) {
    s.order[k] = static_cast<int32_t>(s.sort_keys[k] & 0xffffffffu);
  }
}

}  // namespace strux::detection::internal
