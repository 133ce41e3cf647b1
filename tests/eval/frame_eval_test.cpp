#include "eval/frame_eval.hpp"

#include <gtest/gtest.h>

namespace strux::eval {
namespace {

/// A 20 x 10 frame: component 0 (wall) in columns 0..9, component 1 (floor) in 10..19.
struct Fixture {
  Image<int> gt_img{20, 10, 1, -1};
  Image<uint16_t> mask{20, 10, 1, 0};
  std::vector<GtView> gt;
  Fixture() {
    for (int v = 0; v < 10; ++v)
      for (int u = 0; u < 20; ++u) gt_img.at(u, v) = u < 10 ? 0 : 1;
    gt.push_back({0, "wall", Plane{{0, 0, -1}, 3.0}, 100});
    gt.push_back({1, "floor", Plane{{0, -1, 0}, 1.5}, 100});
  }
  void Paint(int u0, int u1, uint16_t id) {
    for (int v = 0; v < 10; ++v)
      for (int u = u0; u < u1; ++u) mask.at(u, v) = id;
  }
};

FrameEvalConfig Cfg() {
  FrameEvalConfig c;
  c.min_visible_pixels = 50;
  return c;
}

TEST(EvaluateFrame, CountsTpFpFn) {
  Fixture f;
  f.Paint(0, 8, 1);    // wall detection covering 80 %
  f.Paint(10, 12, 2);  // floor detection covering 20 %: too little
  const std::vector<DetectionView> det = {{"wall", Plane{{0, 0, -1}, 3.05}, 1},
                                          {"floor", Plane{{0, -1, 0}, 1.5}, 2}};
  const Counts c = EvaluateFrame(f.gt, f.gt_img, det, f.mask, Cfg());
  EXPECT_EQ(c.tp, 1);
  EXPECT_EQ(c.fn, 1);
  EXPECT_EQ(c.tp_det, 1);
  EXPECT_EQ(c.fp, 1);
  EXPECT_DOUBLE_EQ(c.Precision(), 0.5);
  EXPECT_DOUBLE_EQ(c.Recall(), 0.5);
}

TEST(EvaluateFrame, WrongLabelAngleOrOffsetIsNoMatch) {
  Fixture f;
  f.Paint(0, 10, 1);
  for (const DetectionView& d :
       {DetectionView{"floor", Plane{{0, 0, -1}, 3.0}, 1},
        DetectionView{"wall", Plane{Eigen::Vector3d(0.2, 0, -1).normalized(), 3.0}, 1},
        DetectionView{"wall", Plane{{0, 0, -1}, 3.2}, 1}}) {
    const Counts c = EvaluateFrame(f.gt, f.gt_img, {d}, f.mask, Cfg());
    EXPECT_EQ(c.tp, 0);
    EXPECT_EQ(c.fp, 1);
  }
}

TEST(EvaluateFrame, DuplicatesAreFalsePositivesSmallComponentsDontCare) {
  Fixture f;
  f.Paint(0, 5, 1);
  f.Paint(5, 10, 2);  // two detections of the same wall, 50 % each
  const std::vector<DetectionView> det = {{"wall", Plane{{0, 0, -1}, 3.0}, 1},
                                          {"wall", Plane{{0, 0, -1}, 3.0}, 2}};
  Counts c = EvaluateFrame(f.gt, f.gt_img, det, f.mask, Cfg());
  EXPECT_EQ(c.tp, 1);
  EXPECT_EQ(c.tp_det, 1);
  EXPECT_EQ(c.fp, 1);
  // The same with the wall below min_visible_pixels: nothing counts.
  FrameEvalConfig cfg = Cfg();
  cfg.min_visible_pixels = 150;
  c = EvaluateFrame(f.gt, f.gt_img, det, f.mask, cfg);
  EXPECT_EQ(c.tp + c.fp + c.fn, 0);
  EXPECT_EQ(c.ignored, 2);
}

TEST(EvaluateFrame, SizeMismatchThrows) {
  Fixture f;
  EXPECT_THROW(EvaluateFrame(f.gt, f.gt_img, {}, Image<uint16_t>(5, 5, 1, 0), Cfg()),
               std::invalid_argument);
}

/// Curved facets are "don't care": not evaluated, and a detection lying mostly on them is
/// ignored whatever its plane; one lying mostly elsewhere is still a false positive.
TEST(EvaluateFrame, CurvedFacetsDontCare) {
  Fixture f;
  f.gt[0].curved = true;
  f.Paint(0, 6, 1);  // 60 % on the curved facet, plane far off any facet
  const std::vector<DetectionView> det = {{"wall", Plane{{1, 0, 0}, 1.0}, 1}};
  Counts c = EvaluateFrame(f.gt, f.gt_img, det, f.mask, Cfg());
  EXPECT_EQ(c.fp, 0);
  EXPECT_EQ(c.ignored, 1);
  EXPECT_EQ(c.visible, 1);  // only the floor is evaluated
  EXPECT_EQ(c.fn, 1);
  // Mostly on the (evaluated) floor with the wrong plane: a false positive.
  Fixture g;
  g.gt[0].curved = true;
  g.Paint(8, 20, 1);
  c = EvaluateFrame(g.gt, g.gt_img, det, g.mask, Cfg());
  EXPECT_EQ(c.fp, 1);
  EXPECT_EQ(c.ignored, 0);
}

/// min_visible_fraction makes components below that share of the image "don't care".
TEST(EvaluateFrame, MinVisibleFraction) {
  Fixture f;
  f.Paint(0, 10, 1);
  const std::vector<DetectionView> det = {{"wall", Plane{{0, 0, -1}, 3.0}, 1}};
  FrameEvalConfig cfg = Cfg();
  cfg.min_visible_fraction = 0.6;  // each component holds 50 % of the 200 pixels
  Counts c = EvaluateFrame(f.gt, f.gt_img, det, f.mask, cfg);
  EXPECT_EQ(c.visible, 0);
  EXPECT_EQ(c.ignored, 1);
  EXPECT_EQ(c.fp, 0);
  cfg.min_visible_fraction = 0.4;
  c = EvaluateFrame(f.gt, f.gt_img, det, f.mask, cfg);
  EXPECT_EQ(c.visible, 2);
  EXPECT_EQ(c.tp, 1);
  cfg.min_visible_fraction = 1.5;
  EXPECT_THROW(cfg.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace strux::eval
