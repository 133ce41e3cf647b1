#include "strux/components/free_top_memory.hpp"

#include <gtest/gtest.h>

#include "tests/common/analytic_scene.hpp"

namespace strux::components {
namespace {

const Eigen::Vector3d kUp = Eigen::Vector3d::UnitZ();

/// A view of the vertical world plane x = x0 (normal toward -x) spanning y in [y0, y1].
WallView ViewX(double x0, double y0, double y1, TopEdge top) {
  WallView v;
  v.plane_world = Plane{-Eigen::Vector3d::UnitX(), x0};
  v.end_a_world = {x0, y0, 1.0};
  v.end_b_world = {x0, y1, 1.2};
  v.top = top;
  return v;
}

TEST(FreeTopMemory, UndecidedViewOfAFreeSurfaceIsRejected) {
  FreeTopMemory m(FreeTopMemoryConfig{});
  // Two views of a cupboard front at x = 4.4 with its top in view and free.
  EXPECT_EQ(m.Update({ViewX(4.4, 0.2, 1.4, TopEdge::kFree)}, kUp).reject[0], 0);
  EXPECT_EQ(m.Update({ViewX(4.41, 0.3, 1.3, TopEdge::kFree)}, kUp).reject[0], 0);
  EXPECT_EQ(m.size(), 1u);
  // Close up, top out of view: the same surface (3 cm off, part of its extent) is rejected; the
  // wall 0.6 m behind it, a surface 2 m further along and the back face are not.
  const auto r =
      m.Update({ViewX(4.43, 0.5, 0.9, TopEdge::kUnknown), ViewX(5.0, 0.0, 4.0, TopEdge::kUnknown),
                ViewX(4.4, 3.0, 3.8, TopEdge::kUnknown),
                [] {
                  WallView back = ViewX(4.4, 0.2, 1.4, TopEdge::kUnknown);
                  back.plane_world = Plane{Eigen::Vector3d::UnitX(), -4.4};
                  return back;
                }()},
               kUp);
  EXPECT_EQ(r.reject, (std::vector<uint8_t>{1, 0, 0, 0}));
  // A view that decides its own top is never overruled.
  EXPECT_EQ(m.Update({ViewX(4.4, 0.2, 1.4, TopEdge::kClosed)}, kUp).reject[0], 0);
  m.Reset();
  EXPECT_EQ(m.size(), 0u);
  EXPECT_EQ(m.Update({ViewX(4.4, 0.5, 0.9, TopEdge::kUnknown)}, kUp).reject[0], 0);
}

TEST(FreeTopMemory, NeedsEnoughFreeViewsAndFewClosedOnes) {
  FreeTopMemory m(FreeTopMemoryConfig{});  // min_free_views 2, max_closed_ratio 0.5
  m.Update({ViewX(3.0, 0.0, 2.0, TopEdge::kFree)}, kUp);
  EXPECT_EQ(m.Update({ViewX(3.0, 0.5, 1.0, TopEdge::kUnknown)}, kUp).reject[0], 0);  // one view
  m.Update({ViewX(3.0, 0.0, 2.0, TopEdge::kFree)}, kUp);
  EXPECT_EQ(m.Update({ViewX(3.0, 0.5, 1.0, TopEdge::kUnknown)}, kUp).reject[0], 1);
  // As many closed-top views as free ones: a wall with a noisy top edge, not a cupboard.
  m.Update({ViewX(3.0, 0.0, 2.0, TopEdge::kClosed)}, kUp);
  m.Update({ViewX(3.0, 0.0, 2.0, TopEdge::kClosed)}, kUp);
  EXPECT_EQ(m.Update({ViewX(3.0, 0.5, 1.0, TopEdge::kUnknown)}, kUp).reject[0], 0);
}

TEST(FreeTopMemory, ExtentsGrowAndTheOldestSurfaceIsDropped) {
  FreeTopMemoryConfig cfg;
  cfg.max_surfaces = 1;
  FreeTopMemory m(cfg);
  m.Update({ViewX(2.0, 0.0, 1.0, TopEdge::kFree), ViewX(2.0, 1.2, 2.0, TopEdge::kFree)}, kUp);
  EXPECT_EQ(m.size(), 1u);  // the second view is 0.2 m from the first: the same surface
  EXPECT_EQ(m.Update({ViewX(2.0, 1.8, 2.2, TopEdge::kUnknown)}, kUp).reject[0], 1);
  // A new surface evicts it (max_surfaces 1): the first one is forgotten.
  m.Update({ViewX(-1.0, 0.0, 1.0, TopEdge::kUnknown)}, kUp);
  EXPECT_EQ(m.size(), 1u);
  EXPECT_EQ(m.Update({ViewX(2.0, 0.0, 1.0, TopEdge::kUnknown)}, kUp).reject[0], 0);
}

TEST(FreeTopMemory, DisabledJudgesNothing) {
  FreeTopMemoryConfig cfg;
  cfg.enabled = false;
  FreeTopMemory m(cfg);
  for (int i = 0; i < 3; ++i) m.Update({ViewX(1.0, 0.0, 1.0, TopEdge::kFree)}, kUp);
  EXPECT_EQ(m.Update({ViewX(1.0, 0.0, 1.0, TopEdge::kUnknown)}, kUp).reject[0], 0);
}

TEST(FreeTopMemoryConfig, ValidateRejectsBadValues) {
  FreeTopMemoryConfig c;
  EXPECT_NO_THROW(c.Validate());
  c.angle_tol_deg = 0.0;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  c = FreeTopMemoryConfig{};
  c.min_free_views = 0;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  c = FreeTopMemoryConfig{};
  c.max_surfaces = 0;
  EXPECT_THROW(FreeTopMemory{c}, std::invalid_argument);
}

/// The view of the x = 5 wall of a rendered room: end points on the world plane, spanning the
/// wall's visible width along y.
TEST(MakeWallView, EndPointsOnTheWorldPlaneAlongTheWall) {
  const testing::Scene scene = testing::BoxRoom(5.0, 4.0, 2.7);
  const auto cam = PinholeCamera{}.Scaled(320, 240);
  const Eigen::Isometry3d T_world_camera =
      testing::LookAt(Eigen::Vector3d(1.0, 2.0, 1.5), Eigen::Vector3d(5.0, 2.0, 1.4));
  const testing::Rendered r = testing::Render(scene, cam, T_world_camera, false, 1);
  std::vector<int32_t> pixels;  // pixels of rect 3, the x = 5 wall (BoxRoom's rect order)
  for (size_t i = 0; i < r.rect_index.size(); ++i)
    if (r.rect_index[i] == 3) pixels.push_back(static_cast<int32_t>(i));
  ASSERT_GT(pixels.size(), 1000u);
  const Plane plane_cam = Plane{-Eigen::Vector3d::UnitX(), 5.0}
                              .Transformed(T_world_camera.inverse())
                              .OrientedToward(Eigen::Vector3d::Zero());
  const auto view =
      MakeWallView(plane_cam, pixels, r.depth, cam, T_world_camera, kUp, TopEdge::kClosed);
  ASSERT_TRUE(view.has_value());
  EXPECT_EQ(view->top, TopEdge::kClosed);
  EXPECT_NEAR(view->end_a_world.x(), 5.0, 2e-3);  // depth quantised to 0.2 mm
  EXPECT_NEAR(view->end_b_world.x(), 5.0, 2e-3);
  EXPECT_NEAR(std::abs(view->plane_world.normal.x()), 1.0, 1e-9);
  // Horizontal half field of view ~31 deg at 4 m: the wall is seen from y = 2 -/+ 2.4, so all
  // of its 4 m width (y in [0, 4]).
  const double y_lo = std::min(view->end_a_world.y(), view->end_b_world.y());
  const double y_hi = std::max(view->end_a_world.y(), view->end_b_world.y());
  EXPECT_NEAR(y_lo, 0.0, 0.05);
  EXPECT_NEAR(y_hi, 4.0, 0.05);
  // A horizontal plane has no direction along it: no view.
  EXPECT_FALSE(MakeWallView(Plane{Eigen::Vector3d(0, -1, 0), 1.5}, pixels, r.depth, cam,
                            T_world_camera, kUp, TopEdge::kUnknown)
                   .has_value());
}

}  // namespace
}  // namespace strux::components
