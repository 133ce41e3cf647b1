#include "synth/ground_truth.hpp"

#include <gtest/gtest.h>

#include "synth/presets.hpp"
#include "synth/renderer.hpp"
#include "synth/seg_noise.hpp"
#include "test_util.hpp"

namespace strux::synth {
namespace {

using testing::LookAt;
using testing::SmallConfig;

struct Fixture {
  SceneModel scene = BuildScene(MakePreset("apartment", 1));
  RenderConfig cfg = SmallConfig();
  Eigen::Isometry3d T = LookAt({2.0, 1.5, 1.5}, {4.0, 3.8, 1.0});
  RenderedFrame frame = Renderer(scene, cfg).Render(T, 1);
};

/// A DetectedPlane with the given camera-frame plane and the pixels of component `cid`.
DetectedPlane PlaneFor(const Fixture& f, const Plane& p, int cid) {
  DetectedPlane dp;
  dp.plane_cam = p;
  for (size_t i = 0; i < f.frame.instance.data.size(); ++i) {
    const GtSurface* s = f.scene.ground_truth.Surface(f.frame.instance.data[i]);
    if (s && s->component_id == cid) dp.inlier_pixels.push_back(static_cast<int32_t>(i));
  }
  return dp;
}

TEST(SynthGroundTruth, VisibleComponentsFromInstances) {
  Fixture f;
  const auto vis = VisibleComponents(f.scene.ground_truth, f.frame.instance, f.T, 50);
  ASSERT_FALSE(vis.empty());
  int total = 0;
  for (const auto& v : vis) {
    EXPECT_GE(v.pixels, 50);
    EXPECT_GE(v.plane_cam.d, 0.0);
    total += v.pixels;
  }
  EXPECT_LE(total, static_cast<int>(f.frame.instance.pixels()));
  // Types filter.
  for (const auto& v :
       VisibleComponents(f.scene.ground_truth, f.frame.instance, f.T, 50, {"floor"}))
    EXPECT_EQ(v.type, "floor");
}

TEST(SynthGroundTruth, MatchingAcceptsExactAndRejectsWrongPlanes) {
  Fixture f;
  PlaneMatchConfig mc;
  mc.min_pixels = 50;
  const auto vis =
      VisibleComponents(f.scene.ground_truth, f.frame.instance, f.T, mc.min_pixels, mc.types);
  ASSERT_GE(vis.size(), 2u);
  std::vector<DetectedPlane> exact;
  for (const auto& v : vis) exact.push_back(PlaneFor(f, v.plane_cam, v.component_id));
  const auto all = MatchPlanesToGroundTruth(f.scene.ground_truth, f.frame.instance, f.T, exact, mc);
  EXPECT_EQ(all.visible, static_cast<int>(vis.size()));
  EXPECT_EQ(all.matched, all.visible);
  for (const auto& c : all.components) EXPECT_NEAR(c.overlap, 1.0, 1e-12);

  // A plane rotated by 15 degrees or shifted by 15 cm does not match.
  std::vector<DetectedPlane> wrong;
  const Plane p0 = vis[0].plane_cam;
  Plane rot = p0;
  rot.normal = Eigen::AngleAxisd(15 * M_PI / 180, p0.normal.unitOrthogonal()) * p0.normal;
  wrong.push_back(PlaneFor(f, rot, vis[0].component_id));
  wrong.push_back(PlaneFor(f, Plane{p0.normal, p0.d + 0.15}, vis[0].component_id));
  const auto none =
      MatchPlanesToGroundTruth(f.scene.ground_truth, f.frame.instance, f.T, wrong, mc);
  EXPECT_EQ(none.components[0].detected_index, -1);
  // 8 degrees / 8 cm is within tolerance.
  Plane near = p0;
  near.normal = Eigen::AngleAxisd(8 * M_PI / 180, p0.normal.unitOrthogonal()) * p0.normal;
  near.d += 0.08;
  const auto ok = MatchPlanesToGroundTruth(f.scene.ground_truth, f.frame.instance, f.T,
                                           {PlaneFor(f, near, vis[0].component_id)}, mc);
  EXPECT_EQ(ok.components[0].detected_index, 0);
  // With an overlap requirement, a plane whose inliers lie elsewhere does not match.
  mc.min_overlap = 0.5;
  const auto elsewhere = MatchPlanesToGroundTruth(f.scene.ground_truth, f.frame.instance, f.T,
                                                  {PlaneFor(f, p0, vis[1].component_id)}, mc);
  EXPECT_EQ(elsewhere.components[0].detected_index, -1);
  mc.min_overlap = 2.0;
  EXPECT_THROW(mc.Validate(), std::invalid_argument);
}

TEST(SynthSegNoise, LevelsBehave) {
  Fixture f;
  const auto& gt = f.scene.ground_truth;
  const SegPrediction exact = SimulateSegmentation(gt, f.frame.color_instance,
                                                   SegNoiseParamsFor(SegNoiseLevel::kNone), 1, 0);
  size_t n = exact.label.data.size();
  for (size_t i = 0; i < n; ++i) {
    const GtSurface* s = gt.Surface(f.frame.color_instance.data[i]);
    ASSERT_EQ(exact.label.data[i], s ? static_cast<int>(s->cls) : 0);
    if (s) {
      ASSERT_EQ(exact.confidence.data[i], 255);
    }
  }
  double prev_agree = 1.01;
  for (auto level : {SegNoiseLevel::kLow, SegNoiseLevel::kMedium, SegNoiseLevel::kHigh}) {
    double agree = 0;
    for (uint64_t seed = 1; seed <= 4; ++seed) {
      const SegPrediction p =
          SimulateSegmentation(gt, f.frame.color_instance, SegNoiseParamsFor(level), seed, 0);
      size_t same = 0;
      double conf_wrong = 0, conf_right = 0;
      size_t n_wrong = 0, n_right = 0;
      for (size_t i = 0; i < n; ++i) {
        const bool ok = p.label.data[i] == exact.label.data[i];
        same += ok;
        (ok ? conf_right : conf_wrong) += p.confidence.data[i];
        (ok ? n_right : n_wrong)++;
      }
      agree += static_cast<double>(same) / n / 4;
      if (n_wrong > 0) {
        EXPECT_LT(conf_wrong / n_wrong, conf_right / n_right);
      }
    }
    EXPECT_LT(agree, 1.0) << ToString(level);
    EXPECT_GT(agree, 0.6) << ToString(level);
    EXPECT_LT(agree, prev_agree) << ToString(level);
    prev_agree = agree;
  }
}

}  // namespace
}  // namespace strux::synth
