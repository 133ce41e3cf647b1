/// \file cell_statistics.cpp
/// Steps 1-3a of the organized detector (organized_steps.hpp): the sampled grid, the paper's
/// down-sampling and distance filtration, per-cell sums and fits, and the seed order.

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

namespace {

/// Lanes of the sample loops: the column arrays are padded to a multiple of this, so that
/// whole-vector loads past the last column stay inside the buffers.
constexpr int kLanes = 4;

int PaddedCols(int cols) { return (cols + kLanes - 1) / kLanes * kLanes; }

/// Depth of raw value `r` when it lies in [lo, hi], else 0. The bounds fold the invalid raw
/// values into the range test (see SampleDepth), so the loops stay branch-free and vectorize.
inline float ValidDepth(uint32_t r, float inv_scale, float lo, float hi) {
  const float z = static_cast<float>(static_cast<int32_t>(r)) * inv_scale;
  return ((z >= lo) & (z <= hi)) ? z : 0.0f;
}

}  // namespace

void SampleDepth(const DepthImage& depth, const PinholeCamera& camera, const SampleGrid& grid,
                 const SensorConfig& sensor, bool euclidean_range, OrganizedScratch& s) {
  const int st = grid.stride_px, W = grid.width;
  const int padded = PaddedCols(grid.cols);
  s.x_of_col.assign(padded, 0.0f);
  s.y_of_row.resize(grid.rows);
  for (int i = 0; i < grid.cols; ++i) {
    s.x_of_col[i] = static_cast<float>((i * st - camera.cx) / camera.fx);
  }
  for (int j = 0; j < grid.rows; ++j) {
    s.y_of_row[j] = static_cast<float>((j * st - camera.cy) / camera.fy);
  }
  // kLanes spare samples after the last row: the cell sums load whole vectors.
  s.z.resize(static_cast<size_t>(grid.cols) * grid.rows + kLanes);
  std::fill(s.z.end() - kLanes, s.z.end(), 0.0f);
  const float inv_scale = static_cast<float>(1.0 / depth.depth_scale);
  const float zmin = static_cast<float>(sensor.min_depth_m);
  const float zmax = static_cast<float>(sensor.max_depth_m);
  // Raw 0 and 65535 are invalid. z = r inv_scale is monotone in r, so r >= 1 is z >= inv_scale
  // and r <= 65534 is z <= 65534 inv_scale: one range test on z covers both.
  const float lo = std::max(zmin, inv_scale), hi = std::min(zmax, 65534.0f * inv_scale);
  const float rmin2 = zmin * zmin, rmax2 = zmax * zmax;
  const uint16_t* raw = depth.raw.data.data();
  for (int j = 0; j < grid.rows; ++j) {
    const uint16_t* row = raw + static_cast<size_t>(j * st) * W;
    float* zrow = s.z.data() + static_cast<size_t>(j) * grid.cols;
    const float yf = s.y_of_row[j];
    if (euclidean_range) {
      const float lo_raw = inv_scale, hi_raw = 65534.0f * inv_scale;
      for (int i = 0; i < grid.cols; ++i) {
        const float z = ValidDepth(row[i * st], inv_scale, lo_raw, hi_raw);
        const float xf = s.x_of_col[i];
        const float r2 = z * z * (1.0f + xf * xf + yf * yf);
        zrow[i] = ((r2 >= rmin2) & (r2 <= rmax2)) ? z : 0.0f;
      }
    } else if (st == 2) {
      // Stride 2 (the default at VGA): each sample is the low half of a 32-bit pair of pixels
      // (little-endian), a load the compiler vectorizes; the last sample of an odd-width row
      // has no pair.
      const int pairs = W / 2;
      for (int i = 0; i < pairs; ++i) {
        uint32_t two;
        std::memcpy(&two, row + 2 * i, sizeof two);
        zrow[i] = ValidDepth(two & 0xffffu, inv_scale, lo, hi);
      }
      for (int i = pairs; i < grid.cols; ++i) zrow[i] = ValidDepth(row[2 * i], inv_scale, lo, hi);
    } else {
      for (int i = 0; i < grid.cols; ++i) zrow[i] = ValidDepth(row[i * st], inv_scale, lo, hi);
    }
  }
}

namespace {

using Lanes = Eigen::Array<float, kLanes, 1>;

/// Column sums of rows [j0, j1) for the kLanes sample columns from i: the ten sums of CellSums,
/// stored to t[k][i..]. The accumulators stay in registers over the cell's rows.
void SumColumns(const OrganizedScratch& s, int cols, int j0, int j1, int i, float* const t[10]) {
  const Lanes xf = Eigen::Map<const Lanes>(s.x_of_col.data() + i);
  Lanes acc[10];
  for (Lanes& a : acc) a.setZero();
  for (int j = j0; j < j1; ++j) {
    const Lanes z = Eigen::Map<const Lanes>(s.z.data() + static_cast<size_t>(j) * cols + i);
    const float yf = s.y_of_row[j];
    // Within one row y = yf z, so every y term is a multiple of a z term.
    const Lanes x = xf * z, xz = x * z, zz = z * z;
    // 1 for a valid sample, 0 for none, without a per-lane select (which Eigen does not
    // vectorize): a depth is 0 or far above 1 / FLT_MAX.
    acc[0] += (z * std::numeric_limits<float>::max()).min(1.0f);
    acc[1] += x;
    acc[2] += yf * z;
    acc[3] += z;
    acc[4] += x * x;
    acc[5] += yf * xz;
    acc[6] += xz;
    acc[7] += (yf * yf) * zz;
    acc[8] += yf * zz;
    acc[9] += zz;
  }
  for (int k = 0; k < 10; ++k) Eigen::Map<Lanes>(t[k] + i) = acc[k];
}

/// The fields of CellSums in the order of the column sums.
constexpr float CellSums::*kSumField[10] = {
    &CellSums::n,   &CellSums::sx,  &CellSums::sy,  &CellSums::sz,  &CellSums::sxx,
    &CellSums::sxy, &CellSums::sxz, &CellSums::syy, &CellSums::syz, &CellSums::szz};

/// The cells' sums of one cell row from its column sums t[k] (field kSumField[k]). kCs > 0 is
/// the cell edge known at compile time (an unrolled inner loop); 0 reads it from the grid.
template <int kCs>
void SumCells(const SampleGrid& grid, const float* const t[10], CellSums* cell_row) {
  const int cs = kCs > 0 ? kCs : grid.cell_samples;
  // The last cell of the row may be narrower than the others.
  const int full = grid.cols / cs;
  for (int k = 0; k < 10; ++k) {
    const float* tk = t[k];
    for (int gx = 0; gx < full; ++gx) {
      float acc = 0.0f;
      for (int i = 0; i < cs; ++i) acc += tk[gx * cs + i];
      cell_row[gx].*kSumField[k] = acc;
    }
    for (int gx = full; gx < grid.cells_x; ++gx) {
      float acc = 0.0f;
      for (int i = gx * cs; i < grid.cols; ++i) acc += tk[i];
      cell_row[gx].*kSumField[k] = acc;
    }
  }
}

}  // namespace

void AccumulateCellSums(const SampleGrid& grid, OrganizedScratch& s) {
  s.sums.resize(grid.num_cells());
  const int cs = grid.cell_samples, cols = grid.cols, padded = PaddedCols(cols);
  // Per row of cells: the rows' terms are summed down each sample column (kLanes columns at a
  // time), then the columns are summed across each cell. Float is ample for the points of one
  // cell.
  s.row_terms.resize(10 * static_cast<size_t>(padded));
  float* t[10];
  for (int k = 0; k < 10; ++k) t[k] = s.row_terms.data() + static_cast<size_t>(k) * padded;
  for (int gy = 0; gy < grid.cells_y; ++gy) {
    const int j0 = gy * cs, j1 = std::min(grid.rows, (gy + 1) * cs);
    for (int i = 0; i < padded; i += kLanes) SumColumns(s, cols, j0, j1, i, t);
    CellSums* cell_row = s.sums.data() + static_cast<size_t>(gy) * grid.cells_x;
    switch (cs) {  // the default cell edges unrolled
      case 4:
        SumCells<4>(grid, t, cell_row);
        break;
      case 5:
        SumCells<5>(grid, t, cell_row);
        break;
      case 6:
        SumCells<6>(grid, t, cell_row);
        break;
      default:
        SumCells<0>(grid, t, cell_row);
    }
  }
}

namespace {

/// The smallest root of p(l) = det(C - l I) = -l^3 + tr l^2 - m2 l + det (tr, m2 > 0), or a
/// lower bound of it above max_l0. p is convex and decreasing on [0, l0] (l0 <= trace / 3), so
/// Newton from 0 approaches the smallest root from below without overshoot; its first step
/// from 0 is det / m2, where it starts.
double SmallestRoot(double tr, double m2, double det, double max_l0) {
  double l = std::max(0.0, det / m2);
  for (int it = 0; it < 12; ++it) {
    const double p = ((-l + tr) * l - m2) * l + det;
    const double dp = (-3.0 * l + 2.0 * tr) * l - m2;
    if (!(dp < 0.0)) break;
    const double step = p / dp;
    l -= step;
    // Newton's error after a step s is about s^2 p'' / (2 |p'|): stop once that is below
    // 1e-7 l, about the float precision of the returned eigenvalue. Testing the predicted
    // error rather than the step saves the last, confirming iteration of most cells, and the
    // divisions of this loop are the solver's critical path.
    const double tol = 1e-7 * l + 1e-12 * tr;
    const double ddp = 2.0 * tr - 6.0 * l;
    if (l > max_l0 || step * step * ddp <= -2.0 * tol * dp || std::abs(step) <= tol) break;
  }
  return std::max(0.0, l);
}

/// The unit null vector of A = C - l0 I (rank 2): the largest cross product of two of its rows.
/// False when every cross product is negligible against trace^4 (ill-conditioned).
bool NullVector(const Eigen::Matrix3d& a, double tr, Eigen::Vector3f* v) {
  const Eigen::Vector3d c01 = a.row(0).cross(a.row(1)).transpose();
  const Eigen::Vector3d c02 = a.row(0).cross(a.row(2)).transpose();
  const Eigen::Vector3d c12 = a.row(1).cross(a.row(2)).transpose();
  const double n01 = c01.squaredNorm(), n02 = c02.squaredNorm(), n12 = c12.squaredNorm();
  const double nmax = std::max(n01, std::max(n02, n12));
  if (!(nmax > 1e-24 * tr * tr * tr * tr)) return false;
  // The choice as 0/1 weights rather than a branch: it follows the cells' orientation, which
  // the branch predictor cannot.
  const bool b01 = n01 == nmax, b02 = !b01 && n02 == nmax;
  const double w01 = b01, w02 = b02, w12 = !b01 && !b02;
  const Eigen::Vector3d e = w01 * c01 + w02 * c02 + w12 * c12;
  *v = (e / std::sqrt(nmax)).cast<float>();
  return true;
}

}  // namespace

bool SmallestEigen(const Eigen::Matrix3f& cf, float* l0_out, float* l1_out, Eigen::Vector3f* v,
                   double max_l0, bool* above_limit) {
  const Eigen::Matrix3d c = cf.cast<double>();
  const double tr = c.trace();
  const double m2 = c(0, 0) * c(1, 1) - c(0, 1) * c(0, 1) + c(0, 0) * c(2, 2) - c(0, 2) * c(0, 2) +
                    c(1, 1) * c(2, 2) - c(1, 2) * c(1, 2);
  const double det = c.determinant();
  if (above_limit) *above_limit = false;
  // det / m2 (the first Newton step) is a lower bound of the smallest eigenvalue: above
  // max_l0 nothing else is needed.
  if (m2 > 0.0 && det > max_l0 * m2) {
    if (above_limit) *above_limit = true;
    return false;
  }
  if (!(tr > 0.0) || !(m2 > 0.0)) return false;
  const double l = SmallestRoot(tr, m2, det, max_l0);
  // Every iterate is a lower bound too: past max_l0 the eigenvector is not needed.
  if (l > max_l0) {
    if (above_limit) *above_limit = true;
    return false;
  }
  if (!NullVector(c - l * Eigen::Matrix3d::Identity(), tr, v)) return false;
  // The other two roots from the trace and the sum of principal minors.
  const double s12 = tr - l, p12 = m2 - l * s12;
  const double disc = std::max(0.0, s12 * s12 - 4.0 * p12);
  *l0_out = static_cast<float>(l);
  *l1_out = static_cast<float>(0.5 * (s12 - std::sqrt(disc)));
  return true;
}

#if defined(__SSE2__)

namespace {

/// Two doubles, one per matrix of a pair in SmallestEigenBatch. Every operation below is the one of
/// the scalar solver (SmallestEigen, SmallestRoot, NullVector), in the same order, on both lanes at
/// once (IEEE arithmetic per lane, no FMA), so each lane's results are the scalar solver's bit for
/// bit; a change to one must go to the other (SmallestEigenBatchIsSmallestEigenBitForBit).
using Lanes2 = __m128d;
static_assert(kEigenBatch % 2 == 0, "SmallestEigenBatch solves pairs");

inline Lanes2 Select2(Lanes2 mask, Lanes2 a, Lanes2 b) {
  return _mm_or_pd(_mm_and_pd(mask, a), _mm_andnot_pd(mask, b));
}
/// std::max(a, b) per lane: a < b ? b : a.
inline Lanes2 Max2(Lanes2 a, Lanes2 b) { return Select2(_mm_cmplt_pd(a, b), b, a); }
inline Lanes2 Add(Lanes2 a, Lanes2 b) { return _mm_add_pd(a, b); }
inline Lanes2 Sub(Lanes2 a, Lanes2 b) { return _mm_sub_pd(a, b); }
inline Lanes2 Mul(Lanes2 a, Lanes2 b) { return _mm_mul_pd(a, b); }

/// The coefficients of kEigenBatch / 2 pairs of matrices, and which lanes need a root.
struct PairProblem {
  Lanes2 c[3][3];
  Lanes2 tr, m2, det, max_l0;
  Lanes2 above_first;  ///< det / m2 already exceeds max_l0.
  Lanes2 solve;        ///< A root is sought (SmallestEigen goes on to SmallestRoot).
};

/// The Newton iterations of SmallestRoot on every lane of `q`, in one loop: a lane stops
/// (keeps its iterate) where SmallestRoot breaks, and the loop ends when all have stopped. The
/// chains of the pairs are independent, so they overlap, and the loop's exit (after 2 to 4
/// steps, which the branch predictor cannot foresee) is taken once for all of them.
template <int kPairs>
void SmallestRoots(const PairProblem (&q)[kPairs], Lanes2 (&l)[kPairs]) {
  const Lanes2 zero = _mm_setzero_pd(), all = _mm_castsi128_pd(_mm_set1_epi32(-1));
  const Lanes2 abs_mask = _mm_castsi128_pd(_mm_set1_epi64x(0x7fffffffffffffffLL));
  Lanes2 done[kPairs], two_tr[kPairs], tol_tr[kPairs];
  for (int g = 0; g < kPairs; ++g) {
    l[g] = Max2(zero, _mm_div_pd(q[g].det, q[g].m2));
    done[g] = _mm_xor_pd(q[g].solve, all);
    two_tr[g] = Mul(_mm_set1_pd(2.0), q[g].tr);
    tol_tr[g] = Mul(_mm_set1_pd(1e-12), q[g].tr);
  }
  for (int it = 0; it < 12; ++it) {
    int all_done = 3;
    for (int g = 0; g < kPairs; ++g) {
      const Lanes2 x = l[g];
      const Lanes2 p = Add(
          Mul(Sub(Mul(Add(_mm_xor_pd(x, _mm_set1_pd(-0.0)), q[g].tr), x), q[g].m2), x), q[g].det);
      const Lanes2 dp = Sub(Mul(Add(Mul(_mm_set1_pd(-3.0), x), two_tr[g]), x), q[g].m2);
      const Lanes2 descends = _mm_cmplt_pd(dp, zero);
      const Lanes2 step = _mm_div_pd(p, dp);
      const Lanes2 next = Sub(x, step);
      const Lanes2 tol = Add(Mul(_mm_set1_pd(1e-7), next), tol_tr[g]);
      const Lanes2 ddp = Sub(two_tr[g], Mul(_mm_set1_pd(6.0), next));
      const Lanes2 converged = _mm_or_pd(
          _mm_or_pd(_mm_cmpgt_pd(next, q[g].max_l0),
                    _mm_cmple_pd(Mul(Mul(step, step), ddp), Mul(Mul(_mm_set1_pd(-2.0), tol), dp))),
          _mm_cmple_pd(_mm_and_pd(step, abs_mask), tol));
      l[g] = Select2(_mm_andnot_pd(done[g], descends), next, x);
      done[g] = _mm_or_pd(done[g], _mm_or_pd(_mm_xor_pd(descends, all), converged));
      all_done &= _mm_movemask_pd(done[g]);
    }
    if (all_done == 3) break;
  }
  for (int g = 0; g < kPairs; ++g) l[g] = Max2(zero, l[g]);
}

/// Row r x row s of A (Eigen's cross product, per lane).
void Cross2(const Lanes2 a[3][3], int r, int s, Lanes2 out[3]) {
  out[0] = Sub(Mul(a[r][1], a[s][2]), Mul(a[r][2], a[s][1]));
  out[1] = Sub(Mul(a[r][2], a[s][0]), Mul(a[r][0], a[s][2]));
  out[2] = Sub(Mul(a[r][0], a[s][1]), Mul(a[r][1], a[s][0]));
}

/// Eigen's squaredNorm of a 3-vector: (x^2 + y^2) + z^2.
Lanes2 SquaredNorm2(const Lanes2 e[3]) {
  return Add(Add(Mul(e[0], e[0]), Mul(e[1], e[1])), Mul(e[2], e[2]));
}

/// NullVector on both lanes: the unit vector (v[3]) and whether it is well-conditioned.
Lanes2 NullVector2(const Lanes2 a[3][3], Lanes2 tr, Lanes2 v[3]) {
  Lanes2 c01[3], c02[3], c12[3];
  Cross2(a, 0, 1, c01);
  Cross2(a, 0, 2, c02);
  Cross2(a, 1, 2, c12);
  const Lanes2 n01 = SquaredNorm2(c01), n02 = SquaredNorm2(c02), n12 = SquaredNorm2(c12);
  const Lanes2 nmax = Max2(n01, Max2(n02, n12));
  const Lanes2 limit = Mul(Mul(Mul(Mul(_mm_set1_pd(1e-24), tr), tr), tr), tr);
  const Lanes2 one = _mm_set1_pd(1.0), all = _mm_castsi128_pd(_mm_set1_epi32(-1));
  const Lanes2 b01 = _mm_cmpeq_pd(n01, nmax);
  const Lanes2 b02 = _mm_andnot_pd(b01, _mm_cmpeq_pd(n02, nmax));
  const Lanes2 w01 = _mm_and_pd(b01, one), w02 = _mm_and_pd(b02, one);
  const Lanes2 w12 = _mm_and_pd(_mm_xor_pd(_mm_or_pd(b01, b02), all), one);
  const Lanes2 norm = _mm_sqrt_pd(nmax);
  for (int k = 0; k < 3; ++k) {
    v[k] = _mm_div_pd(Add(Add(Mul(w01, c01[k]), Mul(w02, c02[k])), Mul(w12, c12[k])), norm);
  }
  return _mm_cmpgt_pd(nmax, limit);
}

/// The coefficients of matrices cov[0] and cov[1] as in SmallestEigen (Eigen's trace and 3x3
/// determinant) and its early outcomes.
void PreparePair(const Eigen::Matrix3f* cov, const double* max_l0, PairProblem* q) {
  Lanes2(&c)[3][3] = q->c;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      c[i][j] = _mm_set_pd(static_cast<double>(cov[1](i, j)), static_cast<double>(cov[0](i, j)));
    }
  }
  q->tr = Add(Add(c[0][0], c[1][1]), c[2][2]);
  q->m2 = Sub(Add(Sub(Add(Sub(Mul(c[0][0], c[1][1]), Mul(c[0][1], c[0][1])), Mul(c[0][0], c[2][2])),
                      Mul(c[0][2], c[0][2])),
                  Mul(c[1][1], c[2][2])),
              Mul(c[1][2], c[1][2]));
  q->det = Add(Sub(Mul(c[0][0], Sub(Mul(c[1][1], c[2][2]), Mul(c[1][2], c[2][1]))),
                   Mul(c[0][1], Sub(Mul(c[1][0], c[2][2]), Mul(c[1][2], c[2][0])))),
               Mul(c[0][2], Sub(Mul(c[1][0], c[2][1]), Mul(c[1][1], c[2][0]))));
  q->max_l0 = _mm_set_pd(max_l0[1], max_l0[0]);
  const Lanes2 zero = _mm_setzero_pd();
  const Lanes2 m2_positive = _mm_cmpgt_pd(q->m2, zero);
  q->above_first = _mm_and_pd(m2_positive, _mm_cmpgt_pd(q->det, Mul(q->max_l0, q->m2)));
  q->solve = _mm_andnot_pd(q->above_first, _mm_and_pd(_mm_cmpgt_pd(q->tr, zero), m2_positive));
}

/// The rest of SmallestEigen for one pair from its roots l.
void FinishPair(const PairProblem& q, Lanes2 l, float* l0, float* l1, Eigen::Vector3f* v, bool* ok,
                bool* above_limit) {
  const Lanes2 above_root = _mm_and_pd(q.solve, _mm_cmpgt_pd(l, q.max_l0));
  Lanes2 a[3][3];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) a[i][j] = i == j ? Sub(q.c[i][j], l) : q.c[i][j];
  }
  Lanes2 e[3];
  const Lanes2 conditioned = NullVector2(a, q.tr, e);
  // The other two roots from the trace and the sum of principal minors.
  const Lanes2 zero = _mm_setzero_pd();
  const Lanes2 s12 = Sub(q.tr, l), p12 = Sub(q.m2, Mul(l, s12));
  const Lanes2 disc = Max2(zero, Sub(Mul(s12, s12), Mul(_mm_set1_pd(4.0), p12)));
  const Lanes2 l1_lanes = Mul(_mm_set1_pd(0.5), Sub(s12, _mm_sqrt_pd(disc)));
  const int solved = _mm_movemask_pd(q.solve);
  const int above = _mm_movemask_pd(_mm_or_pd(q.above_first, above_root));
  const int good = _mm_movemask_pd(conditioned);
  alignas(16) float f_l0[4], f_l1[4], f_v[3][4];
  _mm_store_ps(f_l0, _mm_cvtpd_ps(l));
  _mm_store_ps(f_l1, _mm_cvtpd_ps(l1_lanes));
  for (int k = 0; k < 3; ++k) _mm_store_ps(f_v[k], _mm_cvtpd_ps(e[k]));
  for (int k = 0; k < 2; ++k) {
    above_limit[k] = (above >> k) & 1;
    ok[k] = ((solved >> k) & 1) && !above_limit[k] && ((good >> k) & 1);
    if (!ok[k]) continue;
    l0[k] = f_l0[k];
    l1[k] = f_l1[k];
    v[k] = Eigen::Vector3f(f_v[0][k], f_v[1][k], f_v[2][k]);
  }
}

}  // namespace

void SmallestEigenBatch(const Eigen::Matrix3f cov[kEigenBatch], const double max_l0[kEigenBatch],
                        float l0[kEigenBatch], float l1[kEigenBatch],
                        Eigen::Vector3f v[kEigenBatch], bool ok[kEigenBatch],
                        bool above_limit[kEigenBatch]) {
  constexpr int kPairs = kEigenBatch / 2;
  PairProblem q[kPairs];
  for (int g = 0; g < kPairs; ++g) PreparePair(cov + 2 * g, max_l0 + 2 * g, &q[g]);
  Lanes2 l[kPairs];
  SmallestRoots(q, l);
  for (int g = 0; g < kPairs; ++g) {
    const int k = 2 * g;
    FinishPair(q[g], l[g], l0 + k, l1 + k, v + k, ok + k, above_limit + k);
  }
}

#else

void SmallestEigenBatch(const Eigen::Matrix3f cov[kEigenBatch], const double max_l0[kEigenBatch],
                        float l0[kEigenBatch], float l1[kEigenBatch],
                        Eigen::Vector3f v[kEigenBatch], bool ok[kEigenBatch],
                        bool above_limit[kEigenBatch]) {
  for (int k = 0; k < kEigenBatch; ++k) {
    ok[k] = SmallestEigen(cov[k], &l0[k], &l1[k], &v[k], max_l0[k], &above_limit[k]);
  }
}

#endif

namespace {

/// Mean and covariance of the points of `cc` (n >= 3), in float.
void CellMoments(const CellSums& cc, Eigen::Vector3f* mean, Eigen::Matrix3f* cov_out) {
  const float inv = 1.0f / cc.n;
  const Eigen::Vector3f m(cc.sx * inv, cc.sy * inv, cc.sz * inv);
  Eigen::Matrix3f& cov = *cov_out;
  cov(0, 0) = cc.sxx * inv - m.x() * m.x();
  cov(0, 1) = cc.sxy * inv - m.x() * m.y();
  cov(0, 2) = cc.sxz * inv - m.x() * m.z();
  cov(1, 1) = cc.syy * inv - m.y() * m.y();
  cov(1, 2) = cc.syz * inv - m.y() * m.z();
  cov(2, 2) = cc.szz * inv - m.z() * m.z();
  cov(1, 0) = cov(0, 1);
  cov(2, 0) = cov(0, 2);
  cov(2, 1) = cov(1, 2);
  *mean = m;
}

/// Up to kEigenBatch cells of FitCells waiting for their eigen solve (SmallestEigenBatch).
struct PendingCells {
  int n = 0;
  int cell[kEigenBatch] = {};
  float sigma[kEigenBatch] = {};
  double max_mse[kEigenBatch] = {};
  Eigen::Vector3f mean[kEigenBatch];
  Eigen::Matrix3f cov[kEigenBatch];
};

/// Stores the fit of pending cell k from its SmallestEigen outcome (Eigen's closed form when
/// that is ill-conditioned), and marks the cell planar when its RMS residual is below the
/// planarity limit and its points are not on a line.
void StoreCellFit(const PendingCells& p, int k, bool solved, bool above_limit, float l0, float l1,
                  Eigen::Vector3f nrm, float planarity2, OrganizedScratch& s) {
  if (!solved) {
    if (above_limit) return;  // cannot pass the planarity test, whatever its normal
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> es;
    es.computeDirect(p.cov[k]);
    l0 = es.eigenvalues()(0);
    l1 = es.eigenvalues()(1);
    nrm = es.eigenvectors().col(0);
  }
  const int c = p.cell[k];
  const Eigen::Vector3f& m = p.mean[k];
  if (nrm.dot(m) > 0.0f) nrm = -nrm;  // toward the camera
  const Eigen::Matrix3f& cov = p.cov[k];
  const float c6[6] = {cov(0, 0), cov(0, 1), cov(0, 2), cov(1, 1), cov(1, 2), cov(2, 2)};
  std::memcpy(&s.cell_cov[6 * static_cast<size_t>(c)], c6, sizeof c6);
  std::memcpy(&s.cell_normal[3 * static_cast<size_t>(c)], nrm.data(), 3 * sizeof(float));
  std::memcpy(&s.cell_mean[3 * static_cast<size_t>(c)], m.data(), 3 * sizeof(float));
  const float mse = s.cell_mse[c] = std::max(0.0f, l0);
  const float sigma = s.cell_sigma[c] = p.sigma[k];
  // A degenerate cell (points along a line) has a second eigenvalue as small as the first.
  if (mse < planarity2 * sigma * sigma && l1 > mse) {
    s.planar[c] = 1;
    s.order.push_back(c);
  }
}

/// Solves and stores the pending cells, in cell order.
void SolvePending(float planarity2, PendingCells& p, OrganizedScratch& s) {
  if (p.n == 0) return;
  float l0[kEigenBatch] = {}, l1[kEigenBatch] = {};
  Eigen::Vector3f v[kEigenBatch];
  bool ok[kEigenBatch] = {}, above[kEigenBatch] = {};
  // A partial batch (the frame's last cells) solves zero matrices in its free slots: nothing
  // to solve there, so they are done from the start.
  for (int k = p.n; k < kEigenBatch; ++k) {
    p.cov[k].setZero();
    p.max_mse[k] = 0.0;
  }
  SmallestEigenBatch(p.cov, p.max_mse, l0, l1, v, ok, above);
  for (int k = 0; k < p.n; ++k) {
    StoreCellFit(p, k, ok[k], above[k], l0[k], l1[k], v[k], planarity2, s);
  }
  p.n = 0;
}

}  // namespace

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
  // Cells are solved kEigenBatch at a time (SmallestEigenBatch, SmallestEigen's results bit
  // for bit): the solves are independent, and one solve is a chain of dependent divisions and
  // square roots, so the batch's SIMD lanes and parallel chains add throughput.
  PendingCells pending;
  for (int c = 0; c < ncells; ++c) {
    const int area = (grid.CellCol1(c) - grid.CellCol0(c)) * (grid.CellRow1(c) - grid.CellRow0(c));
    const CellSums& cc = s.sums[c];
    if (cc.n < 3.0f || cc.n < static_cast<float>(cfg.min_valid_fraction * area)) continue;
    // The planarity limit at the cell's mean depth; cells that cannot meet it skip the eigen
    // solve (only planar cells are used further on).
    const float sigma = noise.Sigma(cc.sz / cc.n);
    const int k = pending.n++;
    pending.cell[k] = c;
    pending.sigma[k] = sigma;
    pending.max_mse[k] = planarity2 * sigma * sigma;
    CellMoments(cc, &pending.mean[k], &pending.cov[k]);
    if (pending.n == kEigenBatch) SolvePending(planarity2, pending, s);
  }
  SolvePending(planarity2, pending, s);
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
