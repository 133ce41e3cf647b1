/// \file pixel_assignment.cpp
/// Step 6 of the organized detector (organized_steps.hpp): the samples of non-planar cells are
/// assigned one by one, first to the regions next to them (boundary refinement: thin planes and
/// plane edges), then to any large plane within its noise band (completion: a floor seen in
/// pieces between chair legs gets its whole visible extent).

#include <algorithm>
#include <cmath>

#include "strux/detection/organized_steps.hpp"

namespace strux::detection::internal {

namespace {

/// Candidate planes of one sample: the n (<= 32) planes (x, y, z, d packed) and their regions.
struct Candidates {
  int n = 0;
  int region[32];
  const float* plane[32];
};

/// Assigns every free sample of cell c to the closest candidate within k sigma(z); the sample
/// joins that region's stats and sample list. `reset` clears the cell's sample labels first.
/// The cell's samples are summed per candidate in float (as the cells are) and merged into the
/// regions' double PlaneStats once per cell.
void AssignCellSamples(const SampleGrid& grid, const DepthNoiseModel& noise_model, float k, int c,
                       const Candidates& cand, bool reset, OrganizedScratch& s) {
  // A local copy: the stores below cannot alias it, so sigma(z)'s coefficients stay in
  // registers instead of being reloaded and converted for every sample.
  const DepthNoiseModel noise = noise_model;
  const float* x_of_col = s.x_of_col.data();
  CellSums acc[32];
  for (int t = 0; t < cand.n; ++t) acc[t] = CellSums{0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  const int i0 = grid.CellCol0(c), i1 = grid.CellCol1(c);
  for (int j = grid.CellRow0(c); j < grid.CellRow1(c); ++j) {
    const float yf = s.y_of_row[j];
    const float* zrow = s.z.data() + static_cast<size_t>(j) * grid.cols;
    int32_t* lrow = s.pixel_region.data() + static_cast<size_t>(j) * grid.cols;
    for (int i = i0; i < i1; ++i) {
      if (reset) lrow[i] = -1;
      const float z = zrow[i];
      if (z <= 0.0f || lrow[i] >= 0) continue;
      const float x = x_of_col[i] * z, y = yf * z;
      float best_d = k * noise.Sigma(z);
      int best = -1;
      for (int t = 0; t < cand.n; ++t) {
        const float* P = cand.plane[t];
        const float dist = std::abs(P[0] * x + P[1] * y + P[2] * z + P[3]);
        if (dist < best_d) {
          best_d = dist;
          best = t;
        }
      }
      if (best < 0) continue;
      CellSums& a = acc[best];
      a.n += 1.0f;
      a.sx += x;
      a.sy += y;
      a.sz += z;
      a.sxx += x * x;
      a.sxy += x * y;
      a.sxz += x * z;
      a.syy += y * y;
      a.syz += y * z;
      a.szz += z * z;
      s.regions[cand.region[best]].samples.push_back(j * grid.cols + i);
      lrow[i] = cand.region[best];
    }
  }
  for (int t = 0; t < cand.n; ++t) {
    if (acc[t].n > 0.0f) s.regions[cand.region[t]].stats.Merge(ToStats(acc[t]));
  }
}

/// The largest distance from plane P at which a sample of cell c can lie, for a band of k
/// sigma(z): the cell mean's distance plus ~2.5 standard deviations of the cell's spread. Planes
/// farther than this from the cell's mean cannot take any of its samples, so the cell skips them.
struct CellReach {
  Eigen::Vector3f mean;
  float reach = 0.0f;
};
CellReach ReachOf(const CellSums& cc, const DepthNoiseModel& noise, float k) {
  const float inv = 1.0f / cc.n;
  CellReach r;
  r.mean = Eigen::Vector3f(cc.sx * inv, cc.sy * inv, cc.sz * inv);
  const float spread2 = std::max(0.0f, (cc.sxx + cc.syy + cc.szz) * inv - r.mean.squaredNorm());
  r.reach = 2.5f * std::sqrt(spread2) + 2.0f * k * noise.Sigma(r.mean.z());
  return r;
}
bool Reaches(const CellReach& r, const float* P) {
  return std::abs(P[0] * r.mean.x() + P[1] * r.mean.y() + P[2] * r.mean.z() + P[3]) < r.reach;
}

}  // namespace

void RefineBoundaries(const SampleGrid& grid, const OrganizedConfig& cfg,
                      const DepthNoiseModel& noise, OrganizedScratch& s) {
  s.refined.assign(grid.num_cells(), 0);
  s.pixel_region.resize(static_cast<size_t>(grid.cols) * grid.rows);
  if (!cfg.refine_boundaries || s.regions.empty()) return;
  // The planes as they were after regrowth: a sample's assignment must not depend on the order
  // in which earlier cells were refined.
  std::vector<float> planes(4 * s.regions.size());
  for (size_t r = 0; r < s.regions.size(); ++r) {
    const WorkPlane& P = s.regions[r].plane;
    planes[4 * r] = P.n.x();
    planes[4 * r + 1] = P.n.y();
    planes[4 * r + 2] = P.n.z();
    planes[4 * r + 3] = P.d;
  }
  const int gw = grid.cells_x, gh = grid.cells_y;
  const float k = static_cast<float>(cfg.refine_sigma_factor);
  for (int c = 0; c < grid.num_cells(); ++c) {
    if (s.label[c] >= 0 || s.sums[c].n < 1.0f) continue;
    Candidates cand;
    const CellReach reach = ReachOf(s.sums[c], noise, k);
    const int gx = c % gw, gy = c / gw;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = gx + dx, y = gy + dy;
        if ((dx == 0 && dy == 0) || x < 0 || y < 0 || x >= gw || y >= gh) continue;
        const int l = s.label[y * gw + x];
        if (l < 0 || std::find(cand.region, cand.region + cand.n, l) != cand.region + cand.n) {
          continue;
        }
        if (!Reaches(reach, &planes[4 * static_cast<size_t>(l)])) continue;
        cand.plane[cand.n] = &planes[4 * static_cast<size_t>(l)];
        cand.region[cand.n++] = l;
      }
    }
    if (cand.n == 0) continue;
    s.refined[c] = 1;
    AssignCellSamples(grid, noise, k, c, cand, /*reset=*/true, s);
  }
}

void CompletePlanes(const SampleGrid& grid, const OrganizedConfig& cfg,
                    const DepthNoiseModel& noise, int min_samples, OrganizedScratch& s) {
  if (!cfg.complete_planes) return;
  std::vector<int> big;
  for (int r = 0; r < static_cast<int>(s.regions.size()); ++r) {
    if (s.regions[r].alive && s.regions[r].stats.count >= min_samples) big.push_back(r);
  }
  std::sort(big.begin(), big.end(), [&](int a, int b) {
    const double ca = s.regions[a].stats.count, cb = s.regions[b].stats.count;
    return ca > cb || (ca == cb && a < b);
  });
  if (big.size() > 32) big.resize(32);
  std::vector<float> planes(4 * big.size());
  for (size_t t = 0; t < big.size(); ++t) {
    Region& R = s.regions[big[t]];
    R.Refit();  // with the refined samples
    planes[4 * t] = R.plane.n.x();
    planes[4 * t + 1] = R.plane.n.y();
    planes[4 * t + 2] = R.plane.n.z();
    planes[4 * t + 3] = R.plane.d;
  }
  const float k = static_cast<float>(cfg.complete_sigma_factor);
  for (int c = 0; c < grid.num_cells() && !big.empty(); ++c) {
    if (s.label[c] >= 0 || s.sums[c].n < 1.0f) continue;
    const CellReach reach = ReachOf(s.sums[c], noise, k);
    Candidates cand;
    for (size_t t = 0; t < big.size(); ++t) {
      const float* P = &planes[4 * t];
      if (!Reaches(reach, P)) continue;
      cand.plane[cand.n] = P;
      cand.region[cand.n++] = big[t];
    }
    if (cand.n == 0) continue;
    const bool was_refined = s.refined[c] != 0;
    s.refined[c] = 1;
    AssignCellSamples(grid, noise, k, c, cand, /*reset=*/!was_refined, s);
  }
}

}  // namespace strux::detection::internal
