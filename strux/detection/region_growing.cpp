/// \file region_growing.cpp
/// Steps 3b-5 of the organized detector (organized_steps.hpp): region growing over the cell
/// graph, merging of regions on one plane, and regrowth with the merged planes.

#include <algorithm>
#include <cmath>

#include "strux/detection/organized_steps.hpp"

namespace strux::detection::internal {

void GrowRegion(const SampleGrid& grid, const OrganizedConfig& cfg, int rid,
                const std::vector<float>& normals, float cos_min, bool refit_while_growing,
                OrganizedScratch& s) {
  Region& R = s.regions[rid];
  const int gw = grid.cells_x, gh = grid.cells_y;
  const float merge_off = static_cast<float>(cfg.merge_offset_m);
  const float merge_k = static_cast<float>(cfg.merge_sigma_factor);
  // Breadth-first over an explicit queue (never recursion).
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
      if (CellMeanSquaredDistance(s, q, R.plane) > tol * tol) continue;
      s.label[q] = rid;
      R.cells.push_back(q);
      R.stats.Merge(ToStats(s.sums[q]));
      s.queue.push_back(q);
      // Refit whenever the region has grown by a quarter: amortized O(1) per merge.
      if (refit_while_growing && R.stats.count > 1.25 * R.count_at_fit) {
        R.Refit();
      }
    }
  }
}

void GrowRegions(const SampleGrid& grid, const OrganizedConfig& cfg, OrganizedScratch& s) {
  const int ncells = grid.num_cells();
  s.label.assign(ncells, -1);
  s.seeded.assign(ncells, 0);
  // The last frame's cell and sample lists keep their capacity for this frame's regions: no
  // allocation per region in the steady state.
  for (Region& R : s.regions) {
    R.cells.clear();
    R.samples.clear();
    s.spare_lists.push_back(std::move(R.cells));
    s.spare_lists.push_back(std::move(R.samples));
  }
  s.regions.clear();
  auto take_list = [&s]() {
    std::vector<int32_t> v;
    if (!s.spare_lists.empty()) {
      v = std::move(s.spare_lists.back());
      s.spare_lists.pop_back();
    }
    return v;
  };
  const float cos_merge = static_cast<float>(std::cos(cfg.merge_angle_deg * M_PI / 180.0));
  for (const int32_t seed : s.order) {
    if (s.label[seed] >= 0 || s.seeded[seed]) continue;
    s.seeded[seed] = 1;
    const int rid = static_cast<int>(s.regions.size());
    s.regions.emplace_back();
    Region& R = s.regions.back();
    R.cells = take_list();
    R.samples = take_list();
    R.stats = ToStats(s.sums[seed]);
    const float* n = &s.seed_normal[3 * static_cast<size_t>(seed)];
    const float* m = &s.cell_mean[3 * static_cast<size_t>(seed)];
    R.plane.n = Eigen::Vector3f(n[0], n[1], n[2]);
    R.plane.d = -R.plane.n.dot(Eigen::Vector3f(m[0], m[1], m[2]));
    R.count_at_fit = R.stats.count;
    s.label[seed] = rid;
    R.cells.push_back(seed);
    s.queue.assign(1, seed);
    GrowRegion(grid, cfg, rid, s.seed_normal, cos_merge, /*refit_while_growing=*/true, s);
    Region& G = s.regions[rid];
    if (static_cast<int>(G.cells.size()) < cfg.min_region_cells) {
      // Too small to be a region: release its cells (they may still join a later region or be
      // refined into a neighbour) but never seed from them again.
      for (const int c : G.cells) {
        s.label[c] = -1;
        s.seeded[c] = 1;
      }
      G.cells.clear();
      s.spare_lists.push_back(std::move(G.cells));
      s.spare_lists.push_back(std::move(G.samples));
      s.regions.pop_back();
      continue;
    }
    G.Refit();
  }
}

float CosDeg(double angle_deg) { return static_cast<float>(std::cos(angle_deg * M_PI / 180.0)); }

namespace {

int FindRoot(std::vector<Region>& regions, int r) {
  while (regions[r].parent >= 0) {
    const int p = regions[r].parent;
    if (regions[p].parent >= 0) regions[r].parent = regions[p].parent;  // path halving
    r = p;
  }
  return r;
}

/// Unites the sets of regions a and b (the lower index becomes the root).
void Unite(std::vector<Region>& regions, int a, int b) {
  const int ra = FindRoot(regions, a), rb = FindRoot(regions, b);
  if (ra != rb) regions[std::max(ra, rb)].parent = std::min(ra, rb);
}

/// Folds every region into its union-find root, relabels the cells and refits the roots.
void ApplyMerges(const SampleGrid& grid, OrganizedScratch& s) {
  std::vector<Region>& regions = s.regions;
  bool any = false;
  for (int r = 0; r < static_cast<int>(regions.size()); ++r) {
    const int root = FindRoot(regions, r);
    if (root == r) continue;
    Region& dst = regions[root];
    Region& src = regions[r];
    dst.stats.Merge(src.stats);
    dst.cells.insert(dst.cells.end(), src.cells.begin(), src.cells.end());
    src.cells.clear();
    src.stats = PlaneStats();
    src.alive = false;
    src.merged_into = root;
    any = true;
  }
  for (Region& R : regions) R.parent = -1;
  if (!any) return;
  for (int c = 0; c < grid.num_cells(); ++c) {
    int l = s.label[c];
    if (l < 0) continue;
    while (regions[l].merged_into >= 0) l = regions[l].merged_into;
    s.label[c] = l;
  }
  for (Region& R : regions) {
    if (R.alive) R.Refit();
  }
}

/// Regions whose cells are within one cell of each other (right / down neighbours and the
/// cells beyond them) and on the same plane are united.
void UniteTouching(const SampleGrid& grid, const OrganizedConfig& cfg, const DepthNoiseModel& noise,
                   OrganizedScratch& s) {
  const int gw = grid.cells_x, gh = grid.cells_y;
  const float cos_rmerge = CosDeg(cfg.region_merge_angle_deg);
  for (int c = 0; c < grid.num_cells(); ++c) {
    const int a = s.label[c];
    if (a < 0) continue;
    const int gx = c % gw, gy = c / gw;
    const int cand[4] = {gx + 1 < gw ? c + 1 : -1, gx + 2 < gw ? c + 2 : -1,
                         gy + 1 < gh ? c + gw : -1, gy + 2 < gh ? c + 2 * gw : -1};
    for (const int q : cand) {
      if (q < 0) continue;
      const int b = s.label[q];
      if (b < 0 || b == a || FindRoot(s.regions, a) == FindRoot(s.regions, b)) continue;
      if (SamePlane(cfg, noise, cos_rmerge, s.regions[a], s.regions[b])) Unite(s.regions, a, b);
    }
  }
}

/// True when every cell on the straight cell-grid path between the projected centroids of
/// regions a and b is empty, part of a or b, or has its mean in front of (or on) a's plane.
bool PathUnoccluded(const SampleGrid& grid, const OrganizedConfig& cfg,
                    const DepthNoiseModel& noise, const std::vector<int>& centre_cell, int a, int b,
                    const OrganizedScratch& s) {
  const WorkPlane& P = s.regions[a].plane;
  const int gw = grid.cells_x;
  const int x0 = centre_cell[a] % gw, y0 = centre_cell[a] / gw;
  const int x1 = centre_cell[b] % gw, y1 = centre_cell[b] / gw;
  const int steps = std::max(std::abs(x1 - x0), std::abs(y1 - y0));
  const float off = static_cast<float>(cfg.region_merge_offset_m);
  for (int k = 0; k <= steps; ++k) {
    const int x = steps ? x0 + (x1 - x0) * k / steps : x0;
    const int y = steps ? y0 + (y1 - y0) * k / steps : y0;
    const int c = y * gw + x;
    const int l = s.label[c];
    if (l == a || l == b) continue;
    const CellSums& cc = s.sums[c];
    if (cc.n < 1.0f) continue;
    const Eigen::Vector3f m(cc.sx / cc.n, cc.sy / cc.n, cc.sz / cc.n);
    if (P.Distance(m) < -(off + 3.0f * noise.Sigma(m.z()))) return false;  // behind the plane
  }
  return true;
}

/// Unites same-plane regions separated in the image only by occluders in front of the plane
/// (the floor on both sides of a chair).
void UniteOccluded(const SampleGrid& grid, const PinholeCamera& camera, const OrganizedConfig& cfg,
                   const DepthNoiseModel& noise, OrganizedScratch& s) {
  std::vector<Region>& regions = s.regions;
  const float cos_rmerge = CosDeg(cfg.region_merge_angle_deg);
  // Only the regions alive after UniteTouching take part (all pairs of them).
  std::vector<int> alive;
  std::vector<int> centre_cell(regions.size(), -1);
  for (size_t r = 0; r < regions.size(); ++r) {
    if (!regions[r].alive) continue;
    alive.push_back(static_cast<int>(r));
    const Eigen::Vector3d c = regions[r].stats.sum / regions[r].stats.count;
    const Eigen::Vector2d uv = camera.Project(c);
    const int i = std::clamp(static_cast<int>(uv.x() / grid.stride_px), 0, grid.cols - 1);
    const int j = std::clamp(static_cast<int>(uv.y() / grid.stride_px), 0, grid.rows - 1);
    centre_cell[r] = (j / grid.cell_samples) * grid.cells_x + i / grid.cell_samples;
  }
  for (size_t ai = 0; ai < alive.size(); ++ai) {
    const int a = alive[ai];
    for (size_t bi = ai + 1; bi < alive.size(); ++bi) {
      const int b = alive[bi];
      if (FindRoot(regions, a) == FindRoot(regions, b)) continue;
      if (!SamePlane(cfg, noise, cos_rmerge, regions[a], regions[b])) continue;
      if (!PathUnoccluded(grid, cfg, noise, centre_cell, a, b, s) ||
          !PathUnoccluded(grid, cfg, noise, centre_cell, b, a, s)) {
        continue;
      }
      Unite(regions, a, b);
    }
  }
}

}  // namespace

void MergeRegions(const SampleGrid& grid, const PinholeCamera& camera, const OrganizedConfig& cfg,
                  const DepthNoiseModel& noise, OrganizedScratch& s) {
  if (s.regions.size() < 2) return;
  UniteTouching(grid, cfg, noise, s);
  ApplyMerges(grid, s);
  if (!cfg.region_merge_occluded) return;
  UniteOccluded(grid, camera, cfg, noise, s);
  ApplyMerges(grid, s);
}

void Regrow(const SampleGrid& grid, const OrganizedConfig& cfg, OrganizedScratch& s) {
  if (!cfg.regrow) return;
  // The merged planes are fitted on many cells; the cells' own normals, unreliable far away,
  // only need to be within twice the merge angle.
  const float cos_regrow =
      static_cast<float>(std::cos(std::min(89.0, 2.0 * cfg.merge_angle_deg) * M_PI / 180.0));
  for (int r = 0; r < static_cast<int>(s.regions.size()); ++r) {
    if (!s.regions[r].alive) continue;
    s.queue.assign(s.regions[r].cells.begin(), s.regions[r].cells.end());
    const size_t before = s.regions[r].cells.size();
    GrowRegion(grid, cfg, r, s.cell_normal, cos_regrow, /*refit_while_growing=*/false, s);
    if (s.regions[r].cells.size() != before) s.regions[r].Refit();
  }
}

}  // namespace strux::detection::internal
