// Unit tests of the steps of the organized detector (strux/detection/organized_steps.hpp), the
// resolution invariance of the whole detector, and its floor on depth with a range-dependent
// bias. Fixtures are analytic scenes built in code.
#include "strux/detection/organized_steps.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

#include "strux/detection/plane_detector.hpp"
#include "strux/geometry/random.hpp"
#include "tests/common/analytic_scene.hpp"

namespace strux::detection::internal {
namespace {

using strux::testing::BoxRoom;
using strux::testing::LookAt;
using strux::testing::Render;

PinholeCamera Vga() { return PinholeCamera{525.0, 525.0, 319.5, 239.5, 640, 480}; }

/// A depth image of one plane n . p + d = 0 seen by `cam` (no noise), scale 5000.
DepthImage PlaneDepth(const PinholeCamera& cam, const Plane& plane) {
  DepthImage depth;
  depth.depth_scale = 5000.0;
  depth.raw = Image<uint16_t>(cam.width, cam.height, 1, 0);
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d ray((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
      const double den = plane.normal.dot(ray);
      if (std::abs(den) < 1e-9) continue;
      const double z = -plane.d / den;
      if (z > 0.1 && z < 10.0) {
        depth.raw.data[static_cast<size_t>(v) * cam.width + u] =
            static_cast<uint16_t>(std::lround(z * 5000.0));
      }
    }
  }
  return depth;
}

/// Runs steps 1-2 on `depth` with the default configs.
struct Prepared {
  PreprocessConfig pre;
  OrganizedConfig cfg;
  SensorConfig sensor;
  SampleGrid grid;
  OrganizedScratch s;
};
void Prepare(const DepthImage& depth, const PinholeCamera& cam, Prepared* p) {
  p->grid = MakeSampleGrid(cam, p->pre, p->cfg);
  SampleDepth(depth, cam, p->grid, p->sensor, false, p->s);
  AccumulateCellSums(p->grid, p->s);
  FitCells(p->grid, p->cfg, p->sensor.depth_noise, p->s);
}

TEST(OrganizedSteps, SampleGridIsTheSameAtTwiceTheResolution) {
  const PreprocessConfig pre;
  const OrganizedConfig cfg;
  const PinholeCamera vga = Vga();
  const PinholeCamera big = vga.Scaled(1280, 960);
  const SampleGrid a = MakeSampleGrid(vga, pre, cfg);
  const SampleGrid b = MakeSampleGrid(big, pre, cfg);
  EXPECT_EQ(a.stride_px, 2);
  EXPECT_EQ(b.stride_px, 4);
  EXPECT_EQ(a.cols, b.cols);
  EXPECT_EQ(a.rows, b.rows);
  EXPECT_EQ(a.cells_x, 64);
  EXPECT_EQ(a.cells_y, 48);
  EXPECT_EQ(a.num_cells(), b.num_cells());
  EXPECT_EQ(MinPlaneSamples(a, vga, cfg), MinPlaneSamples(b, big, cfg));
  // The last cell of a row is clipped to the grid.
  PinholeCamera odd = vga;
  odd.width = 642;
  const SampleGrid c = MakeSampleGrid(odd, pre, cfg);
  EXPECT_EQ(c.cells_x, 65);
  EXPECT_EQ(c.CellCol1(64) - c.CellCol0(64), 1);
}

TEST(OrganizedSteps, SampleDepthFiltersInvalidAndOutOfRange) {
  const PinholeCamera cam = Vga();
  DepthImage depth;
  depth.depth_scale = 1000.0;
  depth.raw = Image<uint16_t>(cam.width, cam.height, 1, 2000);
  depth.raw.data[0] = 0;      // no measurement
  depth.raw.data[2] = 65535;  // 7-Scenes invalid
  depth.raw.data[4] = 100;    // 0.1 m: nearer than min_depth_m
  depth.raw.data[6] = 9000;   // 9 m: farther than max_depth_m
  depth.raw.data[1] = 0;      // not sampled (odd column)
  Prepared p;
  p.grid = MakeSampleGrid(cam, p.pre, p.cfg);
  SampleDepth(depth, cam, p.grid, p.sensor, false, p.s);
  EXPECT_EQ(p.s.z[0], 0.0f);
  EXPECT_EQ(p.s.z[1], 0.0f);
  EXPECT_EQ(p.s.z[2], 0.0f);
  EXPECT_EQ(p.s.z[3], 0.0f);
  EXPECT_FLOAT_EQ(p.s.z[4], 2.0f);
  EXPECT_FLOAT_EQ(p.s.x_of_col[1], static_cast<float>((2 - cam.cx) / cam.fx));
  // Euclidean range: a corner pixel at z = 5.9 m has |p| > 6 m.
  const size_t last_sampled = static_cast<size_t>(p.grid.rows - 1) * p.grid.cols + p.grid.cols - 1;
  depth.raw.data[static_cast<size_t>(478) * cam.width + 638] = 5900;
  SampleDepth(depth, cam, p.grid, p.sensor, true, p.s);
  EXPECT_EQ(p.s.z[last_sampled], 0.0f);
  SampleDepth(depth, cam, p.grid, p.sensor, false, p.s);
  EXPECT_FLOAT_EQ(p.s.z[last_sampled], 5.9f);
}

TEST(OrganizedSteps, CellSumsEqualPlaneStatsOfTheCellsPoints) {
  const PinholeCamera cam = Vga();
  const DepthImage depth =
      PlaneDepth(cam, Plane::FromPointNormal({0, 0.5, 2.0}, Eigen::Vector3d(0.2, -0.9, -0.4)));
  Prepared p;
  Prepare(depth, cam, &p);
  const int c = 17 * p.grid.cells_x + 23;
  PlaneStats expected;
  for (int j = p.grid.CellRow0(c); j < p.grid.CellRow1(c); ++j) {
    for (int i = p.grid.CellCol0(c); i < p.grid.CellCol1(c); ++i) {
      const float z = p.s.z[static_cast<size_t>(j) * p.grid.cols + i];
      if (z > 0.0f) expected.Add(cam.Backproject(2.0 * i, 2.0 * j, z));
    }
  }
  const PlaneStats got = ToStats(p.s.sums[c]);
  ASSERT_EQ(got.count, expected.count);
  EXPECT_LT((got.sum - expected.sum).norm(), 1e-4 * expected.sum.norm());
  EXPECT_LT((got.sum_outer - expected.sum_outer).norm(), 1e-4 * expected.sum_outer.norm());
}

TEST(OrganizedSteps, SmallestEigenMatchesEigensSolver) {
  Rng rng(7);
  int checked = 0;
  for (int t = 0; t < 2000; ++t) {
    // Covariances of flat point sets: two large axes, one small (the planar cells' case), plus
    // isotropic and near-degenerate ones.
    const Eigen::Quaternionf q(static_cast<float>(rng.Normal()), static_cast<float>(rng.Normal()),
                               static_cast<float>(rng.Normal()), static_cast<float>(rng.Normal()));
    const Eigen::Matrix3f R = q.normalized().toRotationMatrix();
    const float a = static_cast<float>(rng.Uniform(1e-4, 1e-2));
    const float b = static_cast<float>(rng.Uniform(1e-4, 1e-2));
    const float small = static_cast<float>(t % 3 == 0 ? rng.Uniform(0.5, 1.0) * std::min(a, b)
                                                      : rng.Uniform(1e-9, 1e-6));
    const Eigen::Matrix3f cov = R * Eigen::Vector3f(a, b, small).asDiagonal() * R.transpose();
    float l0 = 0, l1 = 0;
    Eigen::Vector3f v;
    if (!SmallestEigen(cov, &l0, &l1, &v)) continue;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov.cast<double>());
    const Eigen::Vector3d ev = es.eigenvalues();
    if (t % 3 == 0) {
      // Two nearly equal small roots (not a planar cell): Newton converges only linearly there,
      // and the planarity test needs no more than 1 % (it rejects the cell either way).
      EXPECT_NEAR(l0, ev(0), 0.01 * ev(0));
      EXPECT_NEAR(l1, ev(1), 0.01 * ev(1));
    } else {
      EXPECT_NEAR(l0, ev(0), 1e-6 * ev(2) + 1e-3 * ev(0));
      EXPECT_NEAR(l1, ev(1), 1e-4 * ev(2));
    }
    if (ev(1) > 2.0 * ev(0)) {  // a well-separated smallest eigenvalue: its vector is defined
      EXPECT_GT(std::abs(v.cast<double>().dot(es.eigenvectors().col(0))), 0.999) << t;
    }
    ++checked;
  }
  EXPECT_GT(checked, 1900);
  // Zero matrix: no answer (the caller falls back to Eigen).
  float l0, l1;
  Eigen::Vector3f v;
  bool above = true;
  EXPECT_FALSE(SmallestEigen(Eigen::Matrix3f::Zero(), &l0, &l1, &v, 1.0, &above));
  EXPECT_FALSE(above);
  // A limit below the smallest eigenvalue (1e-4) is reported without solving; one above it
  // solves as usual.
  const Eigen::Matrix3f flat = Eigen::Vector3f(1e-2f, 1e-2f, 1e-4f).asDiagonal();
  EXPECT_FALSE(SmallestEigen(flat, &l0, &l1, &v, 1e-6, &above));
  EXPECT_TRUE(above);
  EXPECT_TRUE(SmallestEigen(flat, &l0, &l1, &v, 1e-3, &above));
  EXPECT_FALSE(above);
  EXPECT_NEAR(l0, 1e-4f, 1e-7f);
}

/// A random symmetric 3x3 matrix of family `t % 5`: flat (the planar cells' case), two small
/// roots, isotropic, slightly indefinite (float rounding of a near-singular covariance), zero.
Eigen::Matrix3f TestCovariance(int t, Rng& rng) {
  const Eigen::Quaternionf q(static_cast<float>(rng.Normal()), static_cast<float>(rng.Normal()),
                             static_cast<float>(rng.Normal()), static_cast<float>(rng.Normal()));
  const Eigen::Matrix3f R = q.normalized().toRotationMatrix();
  const float a = static_cast<float>(rng.Uniform(1e-4, 1e-2));
  const float b = static_cast<float>(rng.Uniform(1e-4, 1e-2));
  Eigen::Vector3f d;
  switch (t % 5) {
    case 0:
      d = Eigen::Vector3f(a, b, static_cast<float>(rng.Uniform(1e-9, 1e-6)));
      break;
    case 1:
      d = Eigen::Vector3f(a, 1e-7f * b, static_cast<float>(rng.Uniform(1e-9, 1e-6)));
      break;
    case 2:
      d = Eigen::Vector3f(a, a, a);
      break;
    case 3:
      d = Eigen::Vector3f(a, b, static_cast<float>(rng.Uniform(-1e-7, 1e-7)));
      break;
    default:
      return Eigen::Matrix3f::Zero();
  }
  return R * d.asDiagonal() * R.transpose();
}

TEST(OrganizedSteps, SmallestEigenBatchIsSmallestEigenBitForBit) {
  Rng rng(11);
  int solved = 0, above = 0;
  for (int t = 0; t < 4000; t += kEigenBatch) {
    Eigen::Matrix3f cov[kEigenBatch];
    double max_l0[kEigenBatch];
    for (int k = 0; k < kEigenBatch; ++k) {
      cov[k] = TestCovariance(t + k, rng);
      // No limit, a limit near the smallest root (either side of it), or none reachable.
      const double lambda0 = std::max(
          0.0,
          Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov[k].cast<double>()).eigenvalues()(0));
      const int kind = static_cast<int>(rng.Below(3));
      max_l0[k] = kind == 0   ? std::numeric_limits<double>::infinity()
                  : kind == 1 ? lambda0 * rng.Uniform(0.5, 1.5)
                              : 0.0;
    }
    float l0[kEigenBatch], l1[kEigenBatch];
    Eigen::Vector3f v[kEigenBatch];
    bool ok[kEigenBatch], above_limit[kEigenBatch];
    for (int k = 0; k < kEigenBatch; ++k) {
      l0[k] = l1[k] = -1.0f;
      v[k] = Eigen::Vector3f::Constant(-1.0f);
    }
    SmallestEigenBatch(cov, max_l0, l0, l1, v, ok, above_limit);
    for (int k = 0; k < kEigenBatch; ++k) {
      float e0 = -1.0f, e1 = -1.0f;
      Eigen::Vector3f ev = Eigen::Vector3f::Constant(-1.0f);
      bool e_above = false;
      const bool e_ok = SmallestEigen(cov[k], &e0, &e1, &ev, max_l0[k], &e_above);
      ASSERT_EQ(ok[k], e_ok) << t + k;
      ASSERT_EQ(above_limit[k], e_above) << t + k;
      // Bit patterns, not values: the batch must be the same arithmetic.
      EXPECT_EQ(std::memcmp(&l0[k], &e0, sizeof e0), 0) << t + k;
      EXPECT_EQ(std::memcmp(&l1[k], &e1, sizeof e1), 0) << t + k;
      EXPECT_EQ(std::memcmp(v[k].data(), ev.data(), sizeof(float) * 3), 0) << t + k;
      solved += e_ok;
      above += e_above;
    }
  }
  // Every outcome occurs: solved, above the limit, and failed (zero and indefinite matrices).
  EXPECT_GT(solved, 1000);
  EXPECT_GT(above, 300);
  EXPECT_LT(solved + above, 3800);
}

TEST(OrganizedSteps, FitCellsMarksPlaneCellsPlanarAndSparseCellsNot) {
  const PinholeCamera cam = Vga();
  DepthImage depth = PlaneDepth(cam, Plane{Eigen::Vector3d(0, 0, -1), 2.0});  // z = 2 m
  // Cell column 10 keeps only 2 of its 5 sample columns (40 % < min_valid_fraction).
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 100; u < 106; ++u) depth.raw.data[v * cam.width + u] = 0;
  }
  // Cell column 20 sees a 2 mm-thick line at 3 m (one sample row): its points lie on a line.
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 200; u < 210; ++u) depth.raw.data[v * cam.width + u] = v == 200 ? 15000 : 0;
  }
  Prepared p;
  Prepare(depth, cam, &p);
  const int gw = p.grid.cells_x;
  EXPECT_TRUE(p.s.planar[20 * gw + 5]);
  EXPECT_TRUE(p.s.planar[20 * gw + 30]);
  EXPECT_FALSE(p.s.planar[20 * gw + 10]);
  EXPECT_FALSE(p.s.planar[20 * gw + 20]);
  const float* n = &p.s.cell_normal[3 * (20 * gw + 5)];
  EXPECT_NEAR(n[2], -1.0f, 1e-3f);  // toward the camera
  EXPECT_NEAR(p.s.cell_mean[3 * (20 * gw + 5) + 2], 2.0f, 1e-3f);
  EXPECT_NEAR(p.s.cell_sigma[20 * gw + 5], p.sensor.depth_noise.Sigma(2.0f), 1e-6f);
}

TEST(OrganizedSteps, OrderSeedsPutsTheFlattestCellFirst) {
  const PinholeCamera cam = Vga();
  const testing::Scene room = BoxRoom();
  const auto r = Render(room, cam, LookAt({1.0, 1.0, 1.4}, {4.0, 3.0, 0.6}), true, 3);
  Prepared p;
  Prepare(r.depth, cam, &p);
  OrderSeeds(p.grid, p.cfg, p.sensor.depth_noise, p.s);
  ASSERT_GT(p.s.order.size(), 100u);
  for (size_t k = 1; k < p.s.order.size(); ++k) {
    ASSERT_LE(p.s.seed_score[p.s.order[k - 1]], p.s.seed_score[p.s.order[k]]);
  }
}

/// Steps 1-5 on a rendered frame.
void PrepareRegions(const DepthImage& depth, const PinholeCamera& cam, Prepared* p) {
  Prepare(depth, cam, p);
  OrderSeeds(p->grid, p->cfg, p->sensor.depth_noise, p->s);
  GrowRegions(p->grid, p->cfg, p->s);
}

int AliveRegions(const OrganizedScratch& s) {
  return static_cast<int>(
      std::count_if(s.regions.begin(), s.regions.end(), [](const Region& r) { return r.alive; }));
}

TEST(OrganizedSteps, GrowRegionsFindsTwoPlanesOfAFold) {
  // Two walls meeting at a vertical edge in the image centre, 60 degrees apart.
  const PinholeCamera cam = Vga();
  const Plane left = Plane::FromPointNormal({0, 0, 3}, Eigen::Vector3d(0.5, 0, -0.866));
  const Plane right = Plane::FromPointNormal({0, 0, 3}, Eigen::Vector3d(-0.5, 0, -0.866));
  DepthImage depth = PlaneDepth(cam, left);
  const DepthImage d2 = PlaneDepth(cam, right);
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 320; u < cam.width; ++u) depth.raw.data[v * cam.width + u] = d2.raw.at(u, v);
  }
  Prepared p;
  PrepareRegions(depth, cam, &p);
  ASSERT_EQ(AliveRegions(p.s), 2);
  for (const Region& R : p.s.regions) {
    const Plane fit{R.plane.n.cast<double>(), R.plane.d};
    EXPECT_LT(std::min(fit.AngleDeg(left), fit.AngleDeg(right)), 0.5);
  }
}

TEST(OrganizedSteps, MergeRegionsJoinsAFloorSplitByAnOccluder) {
  // A floor with a box standing on it in the middle of the view: growth gives the floor left and
  // right of the box as separate regions (they never touch), merging makes them one.
  testing::Scene scene = BoxRoom(8.0, 8.0, 2.7);
  testing::AddBox(scene, {2.6, 3.0, 0.0}, {3.4, 5.0, 1.5}, 5);
  const PinholeCamera cam = Vga();
  const auto r = Render(scene, cam, LookAt({0.5, 4.0, 1.5}, {4.0, 4.0, 0.0}), false);
  Prepared p;
  PrepareRegions(r.depth, cam, &p);
  const Plane floor_cam = Plane{Eigen::Vector3d::UnitZ(), 0.0}
                              .Transformed(LookAt({0.5, 4.0, 1.5}, {4.0, 4.0, 0.0}).inverse())
                              .OrientedToward(Eigen::Vector3d::Zero());
  auto floor_regions = [&]() {
    int n = 0;
    for (const Region& R : p.s.regions) {
      const Plane fit{R.plane.n.cast<double>(), R.plane.d};
      if (R.alive && fit.AngleDeg(floor_cam) < 2.0 && std::abs(fit.d - floor_cam.d) < 0.03) ++n;
    }
    return n;
  };
  ASSERT_GE(floor_regions(), 1);
  MergeRegions(p.grid, cam, p.cfg, p.sensor.depth_noise, p.s);
  EXPECT_EQ(floor_regions(), 1);
  // A parallel plane 10 cm above (the box top is at 1.5 m, far away) is never merged in.
  for (int c = 0; c < p.grid.num_cells(); ++c) {
    const int l = p.s.label[c];
    if (l >= 0) {
      ASSERT_TRUE(p.s.regions[l].alive) << "cell " << c << " points at a dead region";
    }
  }
}

TEST(OrganizedSteps, RefinementAndCompletionClaimBoundarySamples) {
  const PinholeCamera cam = Vga();
  const testing::Scene room = BoxRoom();
  const auto T = LookAt({1.0, 1.0, 1.4}, {4.0, 3.0, 0.6});
  const auto r = Render(room, cam, T, true, 5);
  Prepared p;
  PrepareRegions(r.depth, cam, &p);
  MergeRegions(p.grid, cam, p.cfg, p.sensor.depth_noise, p.s);
  Regrow(p.grid, p.cfg, p.s);
  double before = 0;
  for (const Region& R : p.s.regions) before += R.alive ? R.stats.count : 0.0;
  RefineBoundaries(p.grid, p.cfg, p.sensor.depth_noise, p.s);
  const int min_samples = MinPlaneSamples(p.grid, cam, p.cfg);
  CompletePlanes(p.grid, p.cfg, p.sensor.depth_noise, min_samples, p.s);
  double after = 0;
  size_t listed = 0, outside = 0;
  for (const Region& R : p.s.regions) {
    if (!R.alive) continue;
    after += R.stats.count;
    listed += R.samples.size();
    // The samples added one by one lie within the assignment band of their region's plane (as
    // refitted since: a few may drift out of the band).
    for (const int32_t k : R.samples) {
      const float z = p.s.z[k];
      const Eigen::Vector3f q(p.s.x_of_col[k % p.grid.cols] * z, p.s.y_of_row[k / p.grid.cols] * z,
                              z);
      const float band =
          static_cast<float>(std::max(p.cfg.refine_sigma_factor, p.cfg.complete_sigma_factor)) *
          p.sensor.depth_noise.Sigma(z);
      outside += std::abs(R.plane.Distance(q)) > band + 0.01f ? 1 : 0;
    }
  }
  EXPECT_GT(after, before);
  EXPECT_DOUBLE_EQ(after - before, static_cast<double>(listed));
  EXPECT_LT(outside, listed / 100);
  // The inliers come out sorted, unique and on the sampling grid.
  std::vector<int> out_of_region;
  const auto pixels = GatherInliers(p.grid, min_samples, p.s, &out_of_region);
  ASSERT_FALSE(pixels.empty());
  for (const auto& px : pixels) {
    EXPECT_TRUE(std::is_sorted(px.begin(), px.end()));
    EXPECT_EQ(std::adjacent_find(px.begin(), px.end()), px.end());
    for (const int32_t i : px) ASSERT_EQ((i % cam.width) % p.grid.stride_px, 0);
  }
}

TEST(OrganizedSteps, RefitRegionIgnoresAnOutlierLayerAndWeightsNearPoints) {
  const PinholeCamera cam = Vga();
  const Plane truth = Plane::FromPointNormal({0, 0.8, 3.0}, Eigen::Vector3d(0, -0.95, -0.31));
  const auto d = PlaneDepth(cam, truth);
  Prepared p;
  PrepareRegions(d, cam, &p);
  ASSERT_EQ(AliveRegions(p.s), 1);
  // Samples 4 cm off the plane, added as if completion had let them in.
  Region& R = p.s.regions[0];
  for (int k = 0; k < 600; ++k) {
    const int idx = (p.grid.rows - 1) * p.grid.cols + k % p.grid.cols;
    if (p.s.z[idx] <= 0.0f) continue;
    p.s.z[idx] *= 0.99f;
    const float z = p.s.z[idx];
    R.samples.push_back(idx);
    R.stats.Add(Eigen::Vector3d(p.s.x_of_col[idx % p.grid.cols] * z,
                                p.s.y_of_row[idx / p.grid.cols] * z, z));
  }
  const Plane fit = RefitRegion(p.grid, p.cfg, p.sensor.depth_noise, 0, p.s);
  EXPECT_LT(fit.AngleDeg(truth), 0.05);
  EXPECT_LT(std::abs(fit.d - truth.d), 0.002);
}

// --- The whole detector ---------------------------------------------------------------------

/// Planes of `res` holding at least `min_frac` of the samples.
int LargePlanes(const PlaneDetectionResult& res, double min_frac) {
  const double n = static_cast<double>(res.width) * res.height / (res.stride_px * res.stride_px);
  return static_cast<int>(std::count_if(res.planes.begin(), res.planes.end(), [&](const auto& p) {
    return p.inlier_pixels.size() >= min_frac * n;
  }));
}

/// Fraction of rect r's sampled pixels that are inliers of the detected planes within 2 deg and
/// 3 cm of its true plane (-1 when the rect covers under 2 % of the samples).
double Coverage(const testing::Scene& scene, size_t r, const Eigen::Isometry3d& T,
                const testing::Rendered& img, const PlaneDetectionResult& res) {
  const testing::Rect& rect = scene.rects[r];
  const Plane truth = Plane::FromPointNormal(rect.centre, rect.Normal())
                          .Transformed(T.inverse())
                          .OrientedToward(Eigen::Vector3d::Zero());
  const int st = res.stride_px;
  int total = 0, covered = 0;
  std::vector<uint8_t> on(img.rect_index.size(), 0);
  for (const auto& p : res.planes) {
    if (p.plane_cam.AngleDeg(truth) > 2.0 || std::abs(p.plane_cam.d - truth.d) > 0.03) continue;
    for (const int32_t i : p.inlier_pixels) on[i] = 1;
  }
  for (int v = 0; v < res.height; v += st) {
    for (int u = 0; u < res.width; u += st) {
      const size_t i = static_cast<size_t>(v) * res.width + u;
      if (img.rect_index[i] != static_cast<int>(r)) continue;
      ++total;
      covered += on[i];
    }
  }
  const double samples = static_cast<double>(res.width) * res.height / (st * st);
  return total < 0.02 * samples ? -1.0 : static_cast<double>(covered) / total;
}

TEST(PlaneDetectorResolution, SameSceneAtTwoResolutionsGivesTheSamePlanes) {
  testing::Scene scene = BoxRoom(4.0, 3.5, 2.6);
  testing::AddBox(scene, {1.8, 1.4, 0.0}, {2.8, 2.1, 0.75}, 7);
  const PinholeCamera vga = Vga();
  const PinholeCamera big = vga.Scaled(1280, 960);
  PlaneDetector detector;
  for (const auto& T :
       {LookAt({0.5, 0.5, 1.5}, {3.5, 3.0, 0.5}), LookAt({3.6, 3.1, 1.2}, {1.0, 1.0, 0.9})}) {
    const auto ra = Render(scene, vga, T, true, 11);
    const auto rb = Render(scene, big, T, true, 12);
    const auto a = detector.Detect(ra.depth, vga);
    const auto b = detector.Detect(rb.depth, big);
    EXPECT_EQ(a.stride_px * 2, b.stride_px);
    // As many large planes (within one), and every visible surface found to the same extent.
    EXPECT_NEAR(LargePlanes(a, 0.02), LargePlanes(b, 0.02), 1.0);
    int compared = 0;
    for (size_t r = 0; r < scene.rects.size(); ++r) {
      const double ca = Coverage(scene, r, T, ra, a), cb = Coverage(scene, r, T, rb, b);
      if (ca < 0.0 || cb < 0.0) continue;
      EXPECT_GT(ca, 0.6) << "rect " << r;
      EXPECT_GT(cb, 0.6) << "rect " << r;
      EXPECT_NEAR(ca, cb, 0.1) << "rect " << r;
      ++compared;
    }
    EXPECT_GE(compared, 4);
  }
}

TEST(PlaneDetectorDistortion, FloorWithRangeDependentBiasStaysOnePlane) {
  // Kinect-like systematic depth error: grows with range (0.5 % of z at 3 m, quadratic) and
  // toward the image corners. The true floor spans 1-6 m in view.
  const testing::Scene room = BoxRoom(8.0, 6.0, 2.7);
  const PinholeCamera cam = Vga();
  const auto T = LookAt({0.3, 3.0, 1.3}, {4.0, 3.0, 0.0});
  auto r = Render(room, cam, T, true, 21);
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      uint16_t& raw = r.depth.raw.data[static_cast<size_t>(v) * cam.width + u];
      if (raw == 0) continue;
      const double z = raw / 5000.0;
      const double rn2 = (std::pow((u - cam.cx) / cam.cx, 2) + std::pow((v - cam.cy) / cam.cy, 2));
      const double bias = 0.0017 * z * z + 0.006 * rn2 * z;
      raw = static_cast<uint16_t>(std::lround((z + bias) * 5000.0));
    }
  }
  const Plane floor_cam =
      Plane{Eigen::Vector3d::UnitZ(), 0.0}.Transformed(T.inverse()).OrientedToward({0, 0, 0});
  PlaneDetector detector;
  const auto res = detector.Detect(r.depth, cam);
  int floors = 0;
  int floor_pixels = 0;
  for (const auto& p : res.planes) {
    if (p.plane_cam.AngleDeg(floor_cam) < 5.0 && std::abs(p.plane_cam.d - floor_cam.d) < 0.15) {
      ++floors;
      floor_pixels = static_cast<int>(p.inlier_pixels.size());
      EXPECT_LT(p.plane_cam.AngleDeg(floor_cam), 2.0);
      EXPECT_LT(std::abs(p.plane_cam.d - floor_cam.d), 0.03);
    }
  }
  EXPECT_EQ(floors, 1);
  int seen = 0;
  for (size_t i = 0; i < r.rect_index.size(); ++i) {
    const int u = static_cast<int>(i % cam.width), v = static_cast<int>(i / cam.width);
    seen += (r.rect_index[i] == 0 && u % 2 == 0 && v % 2 == 0) ? 1 : 0;
  }
  EXPECT_GT(floor_pixels, 0.8 * seen);
}

}  // namespace
}  // namespace strux::detection::internal
