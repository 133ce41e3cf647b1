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

/// Issue 9: a second predicted component on an already matched ground-truth wall is a false
/// positive (a duplicate), whichever order the detections come in and however the wall is
/// shared between them; a third one is a second false positive.
TEST(EvaluateFrame, SecondComponentOnAMatchedWallIsAFalsePositive) {
  Fixture f;
  f.Paint(0, 7, 1);   // 70 % of the wall
  f.Paint(7, 10, 2);  // the other 30 %: still above min_coverage
  const DetectionView big{"wall", Plane{{0, 0, -1}, 3.0}, 1};
  const DetectionView small{"wall", Plane{{0, 0, -1}, 3.02}, 2};
  for (const auto& det : {std::vector<DetectionView>{big, small}, {small, big}}) {
    const Counts c = EvaluateFrame(f.gt, f.gt_img, det, f.mask, Cfg());
    EXPECT_EQ(c.tp, 1);
    EXPECT_EQ(c.tp_det, 1);
    EXPECT_EQ(c.fp, 1);
    EXPECT_EQ(c.ignored, 0);
    EXPECT_DOUBLE_EQ(c.Precision(), 0.5);
  }
  Fixture g;
  g.Paint(0, 4, 1);
  g.Paint(4, 7, 2);
  g.Paint(7, 10, 3);
  const Counts c =
      EvaluateFrame(g.gt, g.gt_img, {big, small, DetectionView{"wall", Plane{{0, 0, -1}, 3.0}, 3}},
                    g.mask, Cfg());
  EXPECT_EQ(c.tp, 1);
  EXPECT_EQ(c.tp_det, 1);
  EXPECT_EQ(c.fp, 2);
}

/// A duplicate stays a false positive when it also covers a small ("don't care") coplanar
/// component, e.g. the sliver of wall on the far side of a door; a detection on that sliver alone
/// is still ignored. (Before issue 9 the duplicate was ignored.)
TEST(EvaluateFrame, DuplicateTouchingADontCareComponentIsStillAFalsePositive) {
  Fixture f;
  for (int v = 0; v < 10; ++v)
    for (int u = 8; u < 10; ++u) f.gt_img.at(u, v) = 2;  // 20 px of wall 2 on wall 0's plane
  f.gt[0].pixels = 80;
  f.gt.push_back({2, "wall", Plane{{0, 0, -1}, 3.0}, 20});
  f.Paint(0, 5, 1);   // 50 of wall 0's 80 pixels
  f.Paint(5, 10, 2);  // 30 of wall 0 (37.5 %) and all of wall 2
  const std::vector<DetectionView> det = {{"wall", Plane{{0, 0, -1}, 3.0}, 1},
                                          {"wall", Plane{{0, 0, -1}, 3.0}, 2}};
  Counts c = EvaluateFrame(f.gt, f.gt_img, det, f.mask, Cfg());  // wall 2 is below 50 px
  EXPECT_EQ(c.visible, 2);                                       // wall 0 and the floor
  EXPECT_EQ(c.tp, 1);
  EXPECT_EQ(c.tp_det, 1);
  EXPECT_EQ(c.fp, 1);
  EXPECT_EQ(c.ignored, 0);
  Fixture g = f;
  g.mask = Image<uint16_t>(20, 10, 1, 0);
  g.Paint(8, 10, 1);  // only the sliver
  c = EvaluateFrame(g.gt, g.gt_img, {det[0]}, g.mask, Cfg());
  EXPECT_EQ(c.fp, 0);
  EXPECT_EQ(c.ignored, 1);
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
