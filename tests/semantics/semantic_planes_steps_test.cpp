#include "strux/semantics/semantic_planes_steps.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "strux/semantics/class_map.hpp"

namespace strux::semantics::steps {
namespace {

constexpr int kWallId = 1, kFloorId = 2, kTableId = 7, kCeilingId = 22;  // NYU40

// ---- Class filtration (L_Psi) ----

TEST(FilterClasses, KeepsBuildingClassesAboveTheConfidence) {
  LabelMap lm;
  lm.labels = Image<uint16_t>(4, 2, 1, 0);
  lm.confidence = Image<float>(4, 2, 1, 1.0f);
  const uint16_t ids[8] = {kWallId, kFloorId, kCeilingId, kTableId, 0, kWallId, kWallId, kWallId};
  const float conf[8] = {1.0f, 1.0f, 1.0f, 1.0f, 1.0f, 0.2f, 0.3f, 0.9f};
  for (int i = 0; i < 8; ++i) {
    lm.labels.data[i] = ids[i];
    lm.confidence.data[i] = conf[i];
  }
  const auto img = FilterClasses(lm, ClassMap::Preset("nyu40"), 0.3);
  ASSERT_EQ(img.width, 4);
  ASSERT_EQ(img.height, 2);
  const SemanticClass want[8] = {SemanticClass::kWall,    SemanticClass::kFloor,
                                 SemanticClass::kCeiling, SemanticClass::kOther,
                                 SemanticClass::kNone,    SemanticClass::kNone,  // below 0.3
                                 SemanticClass::kWall,    SemanticClass::kWall};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(static_cast<SemanticClass>(img.data[i]), want[i]) << i;
  // Without a confidence map every pixel counts.
  lm.confidence = {};
  EXPECT_EQ(static_cast<SemanticClass>(FilterClasses(lm, ClassMap::Preset("nyu40"), 0.3).data[5]),
            SemanticClass::kWall);
}

TEST(FilterClasses, IdOutsideTheMapNamesPixelAndMap) {
  LabelMap lm;
  lm.labels = Image<uint16_t>(3, 2, 1, kWallId);
  lm.labels.data[5] = 41;  // pixel (2, 1)
  try {
    FilterClasses(lm, ClassMap::Preset("nyu40"), 0.0);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("(2, 1)"), std::string::npos) << msg;
    EXPECT_NE(msg.find("nyu40"), std::string::npos) << msg;
  }
}

TEST(CheckLabelMapSize, RejectsMismatchedImages) {
  LabelMap lm;
  lm.labels = Image<uint16_t>(8, 6, 1, 0);
  EXPECT_NO_THROW(CheckLabelMapSize(lm, 8, 6));
  EXPECT_THROW(CheckLabelMapSize(lm, 8, 5), std::invalid_argument);
  lm.confidence = Image<float>(4, 3, 1, 1.0f);
  EXPECT_THROW(CheckLabelMapSize(lm, 8, 6), std::invalid_argument);
  lm.confidence = {};
  lm.instances = Image<uint16_t>(8, 5, 1, 0);
  EXPECT_THROW(CheckLabelMapSize(lm, 8, 6), std::invalid_argument);
}

// ---- Sampling ----

/// A fronto-parallel wall at `z` metres seen by `cam`, all wall (id 1, confidence 0.8); the top
/// left quarter floor; a block without depth, [W/4, W/2) x [H/2, 3H/4); the right quarter at
/// 7 m (beyond the sensor).
struct WallImage {
  LabelMap labels;
  DepthImage depth;
  Image<uint8_t> classes;
};

WallImage MakeWallImage(const PinholeCamera& cam, double z) {
  WallImage w;
  const int W = cam.width, H = cam.height;
  w.labels.labels = Image<uint16_t>(W, H, 1, kWallId);
  w.labels.confidence = Image<float>(W, H, 1, 0.8f);
  w.depth.depth_scale = 5000.0;
  w.depth.raw = Image<uint16_t>(W, H, 1, static_cast<uint16_t>(std::lround(z * 5000.0)));
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const size_t i = static_cast<size_t>(v) * W + u;
      if (u < W / 4 && v < H / 4) w.labels.labels.data[i] = kFloorId;
      if (u >= 3 * W / 4) w.depth.raw.data[i] = 7 * 5000;
      if (u >= W / 4 && u < W / 2 && v >= H / 2 && v < 3 * H / 4) w.depth.raw.data[i] = 0;
    }
  }
  w.classes = FilterClasses(w.labels, ClassMap::Preset("nyu40"), 0.3);
  return w;
}

TEST(SampleLabelledPoints, SamplesLabelledPixelsInRangeOnTheAngularGrid) {
  const PinholeCamera cam = PinholeCamera{}.Scaled(64, 48);  // f = 52.5
  const auto w = MakeWallImage(cam, 2.0);
  SemanticPlanesConfig cfg;
  cfg.sample_angle_deg = std::atan(4.0 / 52.5) * 180.0 / M_PI;
  const SensorConfig sensor;
  const SampleGrid g = SampleLabelledPoints(w.classes, w.labels, w.depth, cam, cfg, sensor);
  EXPECT_EQ(g.stride_px, 4);
  EXPECT_EQ(g.cols, 16);
  EXPECT_EQ(g.rows, 12);
  ASSERT_EQ(g.cell.size(), 16u * 12u);
  // Columns 0..11 have depth in range (12..15 are at 7 m), but for the 4 x 3 cells without depth.
  EXPECT_EQ(g.samples.size(), 12u * 12u - 4u * 3u);
  const double sigma = sensor.depth_noise.Sigma(2.0);
  int floors = 0;
  for (int gv = 0; gv < g.rows; ++gv) {
    for (int gu = 0; gu < g.cols; ++gu) {
      const int k = g.cell[static_cast<size_t>(gv) * g.cols + gu];
      if (gu >= 12 || (gu >= 4 && gu < 8 && gv >= 6 && gv < 9)) {
        EXPECT_EQ(k, -1) << gu << ", " << gv;
        continue;
      }
      ASSERT_GE(k, 0);
      const Sample& s = g.samples[static_cast<size_t>(k)];
      const Eigen::Vector3d want = cam.Backproject(gu * 4, gv * 4, 2.0);
      EXPECT_LT((s.p.cast<double>() - want).norm(), 1e-5);
      EXPECT_NEAR(s.weight, 0.8 / (sigma * sigma), 1e-3 * s.weight);
      EXPECT_NEAR(s.threshold, std::max(0.015, 3.0 * sigma), 1e-6);
      EXPECT_FLOAT_EQ(s.confidence, 0.8f);
      floors += s.cls == SemanticClass::kFloor;
      EXPECT_EQ(s.class_id, s.cls == SemanticClass::kFloor ? kFloorId : kWallId);
    }
  }
  EXPECT_EQ(floors, 4 * 3);  // the top-left quarter: 16 x 12 pixels
}

TEST(SampleLabelledPoints, NearSamplesKeepTheBandFloor) {
  const PinholeCamera cam = PinholeCamera{}.Scaled(64, 48);
  const auto w = MakeWallImage(cam, 1.0);
  const SampleGrid g =
      SampleLabelledPoints(w.classes, w.labels, w.depth, cam, SemanticPlanesConfig{}, {});
  ASSERT_FALSE(g.samples.empty());
  EXPECT_FLOAT_EQ(g.samples[0].threshold, 0.015f);  // 3 sigma(1 m) = 5.7 mm < the floor
}

/// Twice the resolution, same field of view: the same grid and the same samples.
TEST(SampleLabelledPoints, GridDoesNotDependOnTheResolution) {
  const PinholeCamera lo = PinholeCamera{}.Scaled(160, 120), hi = PinholeCamera{}.Scaled(320, 240);
  const auto wl = MakeWallImage(lo, 2.0), wh = MakeWallImage(hi, 2.0);
  const SemanticPlanesConfig cfg;  // 4 px at 640 x 480: 1 px at 160, 2 px at 320
  const SampleGrid gl = SampleLabelledPoints(wl.classes, wl.labels, wl.depth, lo, cfg, {});
  const SampleGrid gh = SampleLabelledPoints(wh.classes, wh.labels, wh.depth, hi, cfg, {});
  EXPECT_EQ(gl.stride_px, 1);
  EXPECT_EQ(gh.stride_px, 2);
  EXPECT_EQ(gl.cols, gh.cols);
  EXPECT_EQ(gl.rows, gh.rows);
  EXPECT_EQ(gl.samples.size(), gh.samples.size());
}

// ---- Segments ----

/// A hand-made grid: `spec(gu, gv, sample)` fills a sample and returns false for an empty cell.
template <class Spec>
SampleGrid MakeGrid(int cols, int rows, Spec&& spec) {
  SampleGrid g;
  g.cols = cols;
  g.rows = rows;
  g.cell.assign(static_cast<size_t>(cols) * rows, -1);
  for (int gv = 0; gv < rows; ++gv) {
    for (int gu = 0; gu < cols; ++gu) {
      Sample s;
      s.cls = SemanticClass::kWall;
      s.p = Eigen::Vector3f(0.02f * gu, 0.02f * gv, 2.0f);
      if (!spec(gu, gv, s)) continue;
      g.cell[static_cast<size_t>(gv) * cols + gu] = static_cast<int>(g.samples.size());
      g.samples.push_back(s);
    }
  }
  return g;
}

/// The segment of every sample (-1 if none), checking each sample is in at most one segment.
std::vector<int> SegmentOf(const Segments& seg, size_t n) {
  std::vector<int> of(n, -1);
  for (size_t g = 0; g < seg.size(); ++g) {
    for (const int k : seg.Members(g)) {
      EXPECT_EQ(of[static_cast<size_t>(k)], -1) << "sample " << k << " in two segments";
      of[static_cast<size_t>(k)] = static_cast<int>(g);
    }
  }
  return of;
}

TEST(SplitSegments, OneClassWithoutJumpsIsOneSegment) {
  // Depth rises 4 cm per sample: below the 6 % jump ratio at 2 m (12 cm).
  const auto g = MakeGrid(6, 4, [](int gu, int, Sample& s) {
    s.p.z() = 2.0f + 0.04f * gu;
    return true;
  });
  const Segments seg = SplitSegments(g, 0.06);
  ASSERT_EQ(seg.size(), 1u);
  EXPECT_EQ(seg.Size(0), 24);
}

TEST(SplitSegments, DepthJumpClassChangeAndGapsSplit) {
  const auto jump = MakeGrid(6, 4, [](int gu, int, Sample& s) {
    s.p.z() = gu < 3 ? 2.0f : 2.5f;  // an occlusion edge between columns 2 and 3
    return true;
  });
  EXPECT_EQ(SplitSegments(jump, 0.06).size(), 2u);
  EXPECT_EQ(SplitSegments(jump, 0.3).size(), 1u);  // 0.5 m < 0.3 x 2 m
  const auto classes = MakeGrid(6, 4, [](int gu, int, Sample& s) {
    s.cls = gu < 3 ? SemanticClass::kWall : SemanticClass::kFloor;
    return true;
  });
  const Segments sc = SplitSegments(classes, 0.06);
  ASSERT_EQ(sc.size(), 2u);
  for (size_t g = 0; g < 2; ++g) {
    const auto m = sc.Members(g);
    for (const int k : m) EXPECT_EQ(classes.samples[k].cls, classes.samples[m[0]].cls);
  }
  const auto gap = MakeGrid(6, 4, [](int gu, int, Sample&) { return gu != 3; });
  EXPECT_EQ(SplitSegments(gap, 0.06).size(), 2u);
  // 4-connected only: two samples touching at a corner are two segments.
  const auto diagonal = MakeGrid(2, 2, [](int gu, int gv, Sample&) { return gu == gv; });
  EXPECT_EQ(SplitSegments(diagonal, 0.06).size(), 2u);
}

/// Samples of an instance form one segment wherever they are (even across a depth jump);
/// the rest is split into connected components.
TEST(SplitSegments, InstancesGroupFirst) {
  const auto g = MakeGrid(6, 4, [](int gu, int, Sample& s) {
    if (gu <= 1 || gu == 5) s.instance = 5;
    if (gu == 5) s.p.z() = 3.0f;
    return true;
  });
  const Segments seg = SplitSegments(g, 0.06);
  ASSERT_EQ(seg.size(), 2u);
  EXPECT_EQ(seg.Size(0), 12);  // instance 5: columns 0, 1 and 5, in order of appearance
  for (const int k : seg.Members(0)) EXPECT_EQ(g.samples[k].instance, 5);
  EXPECT_EQ(seg.Size(1), 12);  // columns 2..4
  const auto of = SegmentOf(seg, g.samples.size());
  for (const int s : of) EXPECT_GE(s, 0);
}

TEST(SplitSegments, ReusedBuffersGiveTheSameSegments) {
  const auto g = MakeGrid(5, 5, [](int gu, int gv, Sample& s) {
    s.cls = gu + gv < 5 ? SemanticClass::kWall : SemanticClass::kFloor;
    return true;
  });
  Segments seg = SplitSegments(g, 0.06);
  const auto first = seg.members;
  seg = SplitSegments(g, 0.06, std::move(seg));
  EXPECT_EQ(seg.members, first);
  EXPECT_EQ(seg.size(), 2u);
}

// ---- RANSAC, refit, plane ----

/// Samples of planar patches with the noise model's weights and bands (confidence `conf`).
struct Cloud {
  std::vector<Sample> samples;
  std::vector<int> all;
  void Add(const Eigen::Vector3d& p, float conf = 1.0f, SemanticClass cls = SemanticClass::kWall,
           double noise_m = 0.0, Rng* rng = nullptr) {
    const DepthNoiseModel noise;
    Sample s;
    const double z = p.z() + (rng ? noise_m * rng->Normal() : 0.0);
    s.p = Eigen::Vector3d(p.x(), p.y(), z).cast<float>();
    const double sigma = noise.Sigma(z);
    s.confidence = conf;
    s.weight = static_cast<float>(conf / (sigma * sigma));
    s.threshold = static_cast<float>(std::max(0.015, 3.0 * sigma));
    s.cls = cls;
    s.class_id = cls == SemanticClass::kWall ? kWallId : kFloorId;
    all.push_back(static_cast<int>(samples.size()));
    samples.push_back(s);
  }
  /// A wall z = `z` over x, y in [-1, 1] x [-0.8, 0.8] with `nx` x `ny` points.
  void AddWall(double z, int nx, int ny, float conf = 1.0f, double noise_m = 0.0,
               Rng* rng = nullptr) {
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < ny; ++j)
        Add({-1.0 + 2.0 * i / (nx - 1), -0.8 + 1.6 * j / (ny - 1), z}, conf, SemanticClass::kWall,
            noise_m, rng);
  }
  /// A floor y = 1.5 (camera y down) for z in [z0, z0 + 1.5].
  void AddFloor(double z0, int nx, int nz, float conf = 1.0f) {
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < nz; ++j)
        Add({-1.0 + 2.0 * i / (nx - 1), 1.5, z0 + 1.5 * j / (nz - 1)}, conf, SemanticClass::kFloor);
  }
};

const Plane kWall2{Eigen::Vector3d(0, 0, -1), 2.0};  // z = 2
const Plane kFloor{Eigen::Vector3d(0, -1, 0), 1.5};  // y = 1.5

/// Angle between the planes' normal lines (RANSAC hypotheses are not oriented), degrees.
double UnsignedAngleDeg(const Plane& a, const Plane& b) {
  const double angle = a.AngleDeg(b);
  return std::min(angle, 180.0 - angle);
}

TEST(WeightedRansac, FindsTheBestSupportedPlaneDeterministically) {
  Cloud c;
  c.AddWall(2.0, 20, 15);   // 300 points
  c.AddFloor(2.5, 10, 10);  // 100 points
  const SemanticPlanesConfig cfg;
  Rng a(7), b(7);
  const auto pa = WeightedRansac(c.samples, c.all, cfg, a);
  const auto pb = WeightedRansac(c.samples, c.all, cfg, b);
  ASSERT_TRUE(pa && pb);
  EXPECT_LT(UnsignedAngleDeg(*pa, kWall2), 2.0);
  EXPECT_LT(std::abs(std::abs(pa->d) - 2.0), 0.02);
  EXPECT_EQ(pa->normal, pb->normal);
  EXPECT_EQ(pa->d, pb->d);
  Rng r(1);
  EXPECT_FALSE(WeightedRansac(c.samples, {0, 1}, cfg, r).has_value());
}

/// The score is the summed confidence / sigma^2: a low-confidence majority loses to a confident
/// minority.
TEST(WeightedRansac, ConfidenceWeightsTheScore) {
  Cloud c;
  c.AddWall(2.0, 20, 15, 0.05f);  // 300 points at 5 % confidence
  c.AddFloor(1.0, 10, 10, 1.0f);  // 100 confident points (floor from 1 to 2.5 m)
  Rng rng(3);
  const auto p = WeightedRansac(c.samples, c.all, SemanticPlanesConfig{}, rng);
  ASSERT_TRUE(p.has_value());
  EXPECT_GT(std::abs(p->normal.y()), 0.99) << p->normal.transpose();
}

TEST(RefitSegmentPlane, RefitsTheHypothesisOnItsBandInliers) {
  Cloud c;
  c.AddWall(2.0, 20, 15);
  c.AddFloor(2.5, 10, 10);
  // A hypothesis 5 mm and 0.2 deg off the wall: every wall point is within its 18 mm band.
  const Plane hyp = Plane::FromPointNormal({0, 0, 2.005}, {0.0035, 0, -1});
  const SemanticPlanesConfig cfg;
  const auto fit = RefitSegmentPlane(c.samples, c.all, hyp, cfg, SensorConfig{});
  ASSERT_TRUE(fit.has_value());
  EXPECT_LT(fit->plane.AngleDeg(kWall2), 1e-4);
  EXPECT_NEAR(fit->plane.d, 2.0, 1e-5);
  ASSERT_EQ(fit->inliers.size(), 300u);
  for (size_t i = 0; i < fit->inliers.size(); ++i) EXPECT_EQ(fit->inliers[i], static_cast<int>(i));
  // Too few inliers for a plane: nothing.
  SemanticPlanesConfig strict;
  strict.min_plane_samples = 301;
  EXPECT_FALSE(RefitSegmentPlane(c.samples, c.all, hyp, strict, SensorConfig{}).has_value());
}

/// A floor y = 1.5 from 1 to 5 m whose points beyond 3.5 m are 3 cm high (within their band,
/// sigma(z) is 2-4 cm there): weighted by 1 / sigma(z)^2 the near points decide the plane; an
/// unweighted fit tilts toward the far ones. The refit is the 1 / sigma(z)^2-weighted fit.
TEST(RefitSegmentPlane, WeightsByTheDepthNoise) {
  Cloud c;
  PlaneStats plain, weighted;
  const DepthNoiseModel noise;
  for (int i = 0; i < 20; ++i) {
    for (int j = 0; j < 40; ++j) {
      const double z = 1.0 + 0.1 * j;
      const Eigen::Vector3d p(-1.0 + 0.1 * i, z >= 3.5 ? 1.47 : 1.5, z);
      c.Add(p, 1.0f, SemanticClass::kFloor);
      plain.Add(p);
      weighted.Add(p, 1.0 / (noise.Sigma(z) * noise.Sigma(z)));
    }
  }
  const auto fit = RefitSegmentPlane(c.samples, c.all, kFloor, SemanticPlanesConfig{}, {});
  ASSERT_TRUE(fit.has_value());
  ASSERT_EQ(fit->inliers.size(), c.samples.size());
  const auto unweighted = plain.Fit();
  ASSERT_TRUE(unweighted.has_value());
  const auto reference = weighted.Fit();
  ASSERT_TRUE(reference.has_value());
  EXPECT_LT(fit->plane.AngleDeg(reference->plane), 1e-3);
  EXPECT_NEAR(fit->plane.d, reference->plane.d, 1e-5);
  const double a_w = fit->plane.AngleDeg(kFloor), a_u = unweighted->plane.AngleDeg(kFloor);
  EXPECT_LT(a_w, a_u / 2.0) << a_w << " vs " << a_u;
  EXPECT_LT(std::abs(fit->plane.d - 1.5), std::abs(unweighted->plane.d - 1.5) / 2.0);
}

/// Same depth, two layers 1 cm apart: the confident one decides the plane.
TEST(RefitSegmentPlane, WeightsByTheConfidence) {
  Cloud c;
  c.AddWall(2.0, 15, 10, 1.0f);
  c.AddWall(2.01, 15, 10, 0.01f);
  const auto fit = RefitSegmentPlane(c.samples, c.all, kWall2, SemanticPlanesConfig{}, {});
  ASSERT_TRUE(fit.has_value());
  EXPECT_EQ(fit->inliers.size(), 300u);    // both layers are within the 18 mm band
  EXPECT_NEAR(fit->plane.d, 2.0, 0.0002);  // unweighted: 2.005
}

TEST(MakeSemanticPlane, FillsLabelSupportAndUncertainty) {
  auto make = [](int nx, int ny) {
    Cloud c;
    Rng rng(5);
    c.AddWall(2.0, nx, ny, 0.5f, 0.004, &rng);
    for (auto& s : c.samples) s.instance = 3;
    const auto fit =
        RefitSegmentPlane(c.samples, c.all, kWall2, SemanticPlanesConfig{}, SensorConfig{});
    EXPECT_TRUE(fit.has_value());
    return MakeSemanticPlane(c.samples, *fit, c.samples[0], static_cast<int>(c.samples.size()) + 5);
  };
  const SemanticPlane sp = make(20, 15);
  EXPECT_EQ(sp.label, SemanticClass::kWall);
  EXPECT_EQ(sp.class_id, kWallId);
  EXPECT_EQ(sp.instance_id, 3);
  EXPECT_EQ(sp.inlier_samples, 300);
  EXPECT_EQ(sp.segment_samples, 305);
  EXPECT_NEAR(sp.mean_confidence, 0.5, 1e-6);
  EXPECT_LT(sp.plane_cam.AngleDeg(kWall2), 0.5);
  EXPECT_LT(sp.centroid_cam.head<2>().norm(), 0.01);  // the wall's centre
  EXPECT_NEAR(sp.centroid_cam.z(), 2.0, 0.002);
  // Angle std ~ sigma / (sqrt(N) * extent): 4 mm over 300 points and a 1 m half-extent.
  EXPECT_GT(sp.normal_std_deg, 0.005);
  EXPECT_LT(sp.normal_std_deg, 0.1);
  EXPECT_GT(sp.offset_std_m, 0.0001);
  EXPECT_LT(sp.offset_std_m, 0.002);
  // Four times the points: half the uncertainty.
  const SemanticPlane more = make(40, 30);
  EXPECT_NEAR(more.normal_std_deg / sp.normal_std_deg, 0.5, 0.1);
  EXPECT_NEAR(more.offset_std_m / sp.offset_std_m, 0.5, 0.1);
}

TEST(RemoveInliers, KeepsTheRestInOrder) {
  EXPECT_EQ(RemoveInliers({1, 3, 5, 7, 9}, {3, 9}), (std::vector<int>{1, 5, 7}));
  EXPECT_EQ(RemoveInliers({1, 3}, {}), (std::vector<int>{1, 3}));
  EXPECT_TRUE(RemoveInliers({1, 3}, {1, 3}).empty());
}

/// A corner segment (two walls) gives both planes; a small segment none.
TEST(SegmentPlanes, CornerGivesTwoPlanesSmallSegmentNone) {
  Cloud c;
  for (int i = 0; i < 20; ++i) {
    for (int j = 0; j < 15; ++j) {
      const double y = -0.8 + 0.1 * j;
      c.Add({-1.0 + 0.05 * i, y, 3.0});  // wall z = 3 for x in [-1, 0)
      c.Add({0.0, y, 3.0 - 0.05 * i});   // wall x = 0 for z in (2, 3]
    }
  }
  const SemanticPlanesConfig cfg;
  Rng rng(SegmentSeed(cfg.seed, 0, 0));
  const auto planes = SegmentPlanes(c.samples, c.all, cfg, SensorConfig{}, rng);
  ASSERT_EQ(planes.size(), 2u);
  const Plane z3{Eigen::Vector3d(0, 0, -1), 3.0};
  const Plane x0{Eigen::Vector3d(1, 0, 0), 0.0};
  int found_z3 = 0, found_x0 = 0;
  for (const auto& p : planes) {
    found_z3 += p.plane_cam.AngleDeg(z3) < 1.0 && std::abs(p.plane_cam.d - 3.0) < 0.01;
    found_x0 += UnsignedAngleDeg(p.plane_cam, x0) < 1.0 && std::abs(p.plane_cam.d) < 0.02;
    EXPECT_EQ(p.segment_samples, 600);
    EXPECT_GE(p.inlier_samples, 280);
  }
  EXPECT_EQ(found_z3, 1);
  EXPECT_EQ(found_x0, 1);
  SemanticPlanesConfig one = cfg;
  one.max_planes_per_segment = 1;
  Rng rng1(1);
  EXPECT_EQ(SegmentPlanes(c.samples, c.all, one, SensorConfig{}, rng1).size(), 1u);
  SemanticPlanesConfig big = cfg;
  big.min_segment_samples = 601;
  Rng rng2(1);
  EXPECT_TRUE(SegmentPlanes(c.samples, c.all, big, SensorConfig{}, rng2).empty());
}

TEST(SegmentSeed, DependsOnEveryInput) {
  const uint64_t s = SegmentSeed(1, 0, 0);
  EXPECT_EQ(s, SegmentSeed(1, 0, 0));
  std::set<uint64_t> seen{s, SegmentSeed(2, 0, 0), SegmentSeed(1, 1, 0), SegmentSeed(1, 0, 1)};
  EXPECT_EQ(seen.size(), 4u);
}

}  // namespace
}  // namespace strux::semantics::steps
