#include <gtest/gtest.h>

#include <algorithm>
#include <optional>

#include "strux/components/completion.hpp"
#include "strux/components/fusion.hpp"
#include "strux/components/structural_validation.hpp"
#include "strux/semantics/semantic_planes.hpp"
#include "tests/semantics/labelled_scene.hpp"

namespace strux::components {
namespace {

using semantics::ClassMap;
using testing::LabelledFrame;

struct FusedKitchen {
  LabelledFrame lf;
  std::vector<DetectedPlane> planes;
  semantics::SemanticPlanesResult semantic;
  FusionResult fused;
};

FusedKitchen FuseKitchen(const Eigen::Isometry3d& pose) {
  FusedKitchen k;
  const auto cam = PinholeCamera{}.Scaled(320, 240);
  k.lf = testing::RenderLabelled(testing::KitchenScene(), cam, pose, 0, 0.03);
  k.planes = testing::PlanesFromRects(k.lf, 300);
  semantics::SemanticPlaneExtractor ex({}, ClassMap::Preset("nyu40"));
  k.semantic = ex.Extract(k.lf.labels, k.lf.frame.depth, cam);
  FusionConfig fc;
  fc.Validate();
  k.fused = Fuse(k.planes, k.semantic, cam.width, cam.height, fc);
  return k;
}

int LabelOfRect(const FusedKitchen& k, const DetectedPlane& p) {
  return testing::KitchenScene().rects[static_cast<size_t>(testing::RectOf(k.lf, p))].label;
}

/// Fusion keeps the wall the labels call wall, and rejects the table top and the cupboard front
/// that the labels call furniture.
TEST(Fuse, KeepsLabelledWallRejectsFurniture) {
  const auto k = FuseKitchen(testing::KitchenPose());
  int walls_kept = 0, floors_kept = 0, table_seen = 0, cupboard_seen = 0;
  for (const auto& c : k.fused.validated) {
    const int label = LabelOfRect(k, k.planes[static_cast<size_t>(c.plane_index)]);
    EXPECT_TRUE(label == testing::kNyuWall || label == testing::kNyuFloor ||
                label == testing::kNyuCeiling)
        << "validated a plane of class " << label;
    if (label == testing::kNyuWall) {
      EXPECT_EQ(c.label, SemanticClass::kWall);
      ++walls_kept;
    }
    if (label == testing::kNyuFloor) {
      EXPECT_EQ(c.label, SemanticClass::kFloor);
      ++floors_kept;
    }
  }
  for (const auto& r : k.fused.rejected) {
    const auto& p = k.planes[static_cast<size_t>(r.plane_index)];
    const int label = LabelOfRect(k, p);
    if (label == testing::kNyuTable &&
        std::abs(p.plane_cam.normal.dot(-Eigen::Vector3d::UnitY())) > 0.5)
      ++table_seen;  // the table top (horizontal)
    if (label == testing::kNyuCabinet) ++cupboard_seen;
    if (label == testing::kNyuTable || label == testing::kNyuCabinet) {
      EXPECT_EQ(r.reason, RejectReason::kNotBuildingClass);
      EXPECT_EQ(r.label, SemanticClass::kOther);
    }
  }
  EXPECT_GE(walls_kept, 1);
  EXPECT_EQ(floors_kept, 1);
  EXPECT_EQ(table_seen, 1) << "the table top must be among the rejected planes";
  EXPECT_GE(cupboard_seen, 1) << "the cupboard front must be among the rejected planes";
}

/// A wall whose geometry disagrees with every semantic plane (shifted 0.5 m) is not validated.
TEST(Fuse, GeometryDisagreementIsNotAMatch) {
  auto k = FuseKitchen(testing::KitchenPose());
  ASSERT_FALSE(k.fused.validated.empty());
  const int idx = k.fused.validated[0].plane_index;
  auto planes = k.planes;
  planes[static_cast<size_t>(idx)].plane_cam.d += 0.5;
  const auto fused =
      Fuse(planes, k.semantic, k.lf.frame.camera.width, k.lf.frame.camera.height, FusionConfig{});
  for (const auto& c : fused.validated) EXPECT_NE(c.plane_index, idx);
  bool found = false;
  for (const auto& r : fused.rejected) found |= r.plane_index == idx;
  EXPECT_TRUE(found);
}

TEST(Fuse, AssignmentIsOneToOneWithoutFragments) {
  auto k = FuseKitchen(testing::KitchenPose());
  FusionConfig fc;
  fc.accept_fragments = false;
  k.fused = Fuse(k.planes, k.semantic, k.lf.frame.camera.width, k.lf.frame.camera.height, fc);
  std::vector<int> used;
  for (const auto& m : k.fused.matches) {
    for (const int u : used) EXPECT_NE(u, m.semantic_index);
    used.push_back(m.semantic_index);
    EXPECT_GE(m.score, FusionConfig{}.min_score);
    EXPECT_LE(m.score, 1.0);
  }
  EXPECT_EQ(k.fused.matches.size(), k.fused.validated.size());
}

/// One semantic wall plane, two coplanar geometric pieces: a large wall whose inliers are 80 %
/// labelled wall (a wrong blob on it) and a 20-pixel fragment labelled wall throughout. The
/// fragment scores higher, but the one-to-one assignment goes by support (score x inliers): the
/// wall is validated, the fragment is not.
TEST(Fuse, LargeWallWinsOverACoplanarFragment) {
  const int W = 100, H = 100;
  const Plane wall_cam{Eigen::Vector3d(0, 0, -1), 3.0};
  semantics::SemanticPlanesResult sem;
  sem.has_segmentation = true;
  sem.class_image = Image<uint8_t>(W, H, 1, static_cast<uint8_t>(SemanticClass::kWall));
  for (int v = 0; v < 20; ++v)  // a 20 % blob of another class over the big wall
    for (int u = 0; u < W; ++u) sem.class_image.data[static_cast<size_t>(v) * W + u] = 0;
  semantics::SemanticPlane sp;
  sp.label = SemanticClass::kWall;
  sp.plane_cam = wall_cam;
  sem.planes.push_back(sp);
  DetectedPlane big, fragment;
  big.plane_cam = fragment.plane_cam = wall_cam;
  for (int i = 0; i < 90 * W; ++i) big.inlier_pixels.push_back(i);  // rows 0..89
  for (int i = 95 * W; i < 95 * W + 20; ++i) fragment.inlier_pixels.push_back(i);
  FusionConfig fc;
  fc.accept_fragments = false;
  const FusionResult fused = Fuse({fragment, big}, sem, W, H, fc);
  ASSERT_EQ(fused.validated.size(), 1u);
  EXPECT_EQ(fused.validated[0].plane_index, 1);
  ASSERT_EQ(fused.rejected.size(), 1u);
  EXPECT_EQ(fused.rejected[0].plane_index, 0);
  EXPECT_EQ(fused.rejected[0].reason, RejectReason::kNoSemanticMatch);
}

TEST(FusionConfig, RejectsBadValues) {
  FusionConfig c;
  c.min_overlap = 2.0;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  c = {};
  c.max_angle_deg = 0.0;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
}

TEST(RejectReason, NamesRoundTrip) {
  for (const auto& [value, name] : EnumNames<RejectReason>::kTable) {
    EXPECT_EQ(ToString(value), name);
    EXPECT_EQ(FromString<RejectReason>(name), value);
  }
  for (const auto& [value, name] : EnumNames<UpSource>::kTable)
    EXPECT_EQ(FromString<UpSource>(name), value);
  EXPECT_THROW(FromString<RejectReason>("tilted"), std::invalid_argument);
}

// --- Structural validation on hand-built planes (camera frame, y down, camera 1.5 m high) ---

DetectedPlane MakePlane(const Eigen::Vector3d& normal, double d, int inliers = 1000) {
  DetectedPlane p;
  p.plane_cam = Plane{normal.normalized(), d}.OrientedToward(Eigen::Vector3d::Zero());
  p.centroid_cam = -p.plane_cam.d * p.plane_cam.normal + Eigen::Vector3d(0, 0, 2);
  p.inlier_pixels.assign(static_cast<size_t>(inliers), 0);
  return p;
}

Eigen::Vector3d Tilted(double deg) {  // up (-y) tilted about x by `deg`
  const double r = deg * M_PI / 180.0;
  return {0.0, -std::cos(r), std::sin(r)};
}

ValidationContext UprightContext() {
  ValidationContext ctx;
  ctx.up_cam = -Eigen::Vector3d::UnitY();
  return ctx;
}

/// With accept_fragments the same fragment is validated as well, and the coplanar merge after
/// validation makes the two pieces one wall component.
TEST(Fuse, AcceptedFragmentJoinsItsWallInValidation) {
  const int W = 100, H = 100;
  const Plane wall_cam{Eigen::Vector3d(0, 0, -1), 3.0};
  semantics::SemanticPlanesResult sem;
  sem.has_segmentation = true;
  sem.class_image = Image<uint8_t>(W, H, 1, static_cast<uint8_t>(SemanticClass::kWall));
  semantics::SemanticPlane sp;
  sp.label = SemanticClass::kWall;
  sp.plane_cam = wall_cam;
  sem.planes.push_back(sp);
  DetectedPlane big, fragment;
  big.plane_cam = fragment.plane_cam = wall_cam;
  big.centroid_cam = Eigen::Vector3d(0.0, 0.0, 3.0);
  fragment.centroid_cam = Eigen::Vector3d(1.0, 0.5, 3.0);
  for (int i = 0; i < 90 * W; ++i) big.inlier_pixels.push_back(i);
  for (int i = 95 * W; i < 95 * W + 20; ++i) fragment.inlier_pixels.push_back(i);
  for (int i = 0; i < 30; ++i) {
    big.stats.Add(Eigen::Vector3d(0.05 * i, 0.03 * (i % 5), 3.0));
    fragment.stats.Add(Eigen::Vector3d(1.0 + 0.01 * i, 0.5 + 0.01 * (i % 3), 3.0));
  }
  FusionConfig fc;
  fc.accept_fragments = true;
  const std::vector<DetectedPlane> planes{fragment, big};
  const FusionResult fused = Fuse(planes, sem, W, H, fc);
  ASSERT_EQ(fused.validated.size(), 2u);
  EXPECT_TRUE(fused.rejected.empty());
  const StructuralValidator v(ValidationConfig{});
  const auto res = v.Validate(planes, fused.validated, UprightContext());
  ASSERT_EQ(res.components.size(), 1u);
  EXPECT_EQ(res.components[0].plane_index, 1);  // the larger piece
  EXPECT_EQ(res.components[0].plane_indices, (std::vector<int>{0, 1}));
  EXPECT_EQ(res.components[0].inliers, 90 * W + 20);
}

TEST(StructuralValidator, RejectsTiltedFloorKeepsLevelFloorAndWall) {
  const std::vector<DetectedPlane> planes = {MakePlane(Tilted(0), 1.5), MakePlane(Tilted(20), 1.4),
                                             MakePlane({0, 0, -1}, 3.0)};
  const std::vector<Candidate> cands = {{0, SemanticClass::kFloor, 0, 0.9},
                                        {1, SemanticClass::kFloor, 1, 0.9},
                                        {2, SemanticClass::kWall, 2, 0.9}};
  const StructuralValidator v(ValidationConfig{});
  const auto res = v.Validate(planes, cands, UprightContext());
  ASSERT_EQ(res.components.size(), 2u);
  EXPECT_EQ(res.components[0].plane_index, 0);
  EXPECT_EQ(res.components[1].plane_index, 2);
  ASSERT_EQ(res.rejected.size(), 1u);
  EXPECT_EQ(res.rejected[0].plane_index, 1);
  EXPECT_EQ(res.rejected[0].reason, RejectReason::kFloorNotHorizontal);
}

TEST(StructuralValidator, RejectsTableHeightFloor) {
  // Floor 1.5 m below the camera, "floor" 0.75 m below (a table top).
  const std::vector<DetectedPlane> planes = {MakePlane(Tilted(0), 1.5), MakePlane(Tilted(1), 0.75)};
  const std::vector<Candidate> cands = {{0, SemanticClass::kFloor, 0, 0.9},
                                        {1, SemanticClass::kFloor, 1, 0.9}};
  ValidationConfig cfg;
  cfg.min_floor_below_camera_m = 0.2;  // a robot's camera: the floor of the frame decides
  const auto res = StructuralValidator(cfg).Validate(planes, cands, UprightContext());
  ASSERT_EQ(res.components.size(), 1u);
  EXPECT_EQ(res.components[0].plane_index, 0);
  ASSERT_EQ(res.rejected.size(), 1u);
  EXPECT_EQ(res.rejected[0].reason, RejectReason::kAboveFloor);
  ASSERT_TRUE(res.floor_height_m.has_value());
  EXPECT_NEAR(*res.floor_height_m, -1.5, 1e-9);
  // With the default hand-held camera height prior the table is no floor candidate at all.
  const auto prior =
      StructuralValidator(ValidationConfig{}).Validate(planes, cands, UprightContext());
  ASSERT_EQ(prior.rejected.size(), 1u);
  EXPECT_EQ(prior.rejected[0].reason, RejectReason::kFloorNotBelowCamera);
}

Eigen::Isometry3d WorldZUpCamera(double height_m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // World z up; camera y down = world -z: rotate camera so that camera -y is world +z.
  T.linear() << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  T.translation() = Eigen::Vector3d(0, 0, height_m);
  return T;
}

TEST(StructuralValidator, TableAloneIsRejectedOnceTheTrackerKnowsTheFloor) {
  ValidationContext ctx = UprightContext();
  ctx.T_world_camera = WorldZUpCamera(1.5);
  ctx.up_world = Eigen::Vector3d::UnitZ();
  ValidationConfig cfg;
  cfg.min_floor_below_camera_m = 0.2;  // no camera height prior: the tracker alone decides
  const StructuralValidator v(cfg);
  FloorTracker tracker;
  const std::vector<DetectedPlane> floor_frame = {MakePlane(Tilted(0), 1.5)};
  for (int i = 0; i < 3; ++i) {
    const auto r1 = v.Validate(floor_frame, {{0, SemanticClass::kFloor, 0, 1.0}}, ctx);
    ASSERT_EQ(r1.components.size(), 1u);
    ASSERT_TRUE(r1.components[0].plane_world.has_value());
    EXPECT_NEAR(r1.components[0].plane_world->normal.z(), 1.0, 1e-9);
    tracker.Update(r1.floor_observations);
  }
  ASSERT_TRUE(tracker.Reference().has_value());
  EXPECT_NEAR(*tracker.Reference(), 0.0, 1e-9);
  ctx.floor_reference_m = tracker.Reference();
  const std::vector<DetectedPlane> table_frame = {MakePlane(Tilted(0), 0.75)};
  const auto r2 = v.Validate(table_frame, {{0, SemanticClass::kFloor, 0, 1.0}}, ctx);
  EXPECT_TRUE(r2.components.empty());
  ASSERT_EQ(r2.rejected.size(), 1u);
  EXPECT_EQ(r2.rejected[0].reason, RejectReason::kAboveFloor);
}

// A sequence that starts at a table: without the floor in view, the camera height prior keeps
// the table top (0.6 m below a hand-held camera) from becoming the floor, in every frame.
TEST(StructuralValidator, SequenceStartingAtATableNeverCallsItFloor) {
  ValidationContext ctx = UprightContext();
  ctx.T_world_camera = WorldZUpCamera(1.35);
  ctx.up_world = Eigen::Vector3d::UnitZ();
  const StructuralValidator v(ValidationConfig{});
  FloorTracker tracker;
  for (int i = 0; i < 20; ++i) {
    ctx.floor_reference_m = tracker.Reference();
    const auto r =
        v.Validate({MakePlane(Tilted(0), 0.6, 20000)}, {{0, SemanticClass::kFloor, 0, 1.0}}, ctx);
    EXPECT_TRUE(r.components.empty()) << "frame " << i;
    tracker.Update(r.floor_observations);
  }
  EXPECT_FALSE(tracker.Reference().has_value());
  // Then the floor comes into view under the table: it is the floor, the table is not.
  for (int i = 0; i < 5; ++i) {
    ctx.floor_reference_m = tracker.Reference();
    const auto r =
        v.Validate({MakePlane(Tilted(0), 0.6, 20000), MakePlane(Tilted(0), 1.35, 3000)},
                   {{0, SemanticClass::kFloor, 0, 1.0}, {1, SemanticClass::kFloor, 1, 1.0}}, ctx);
    ASSERT_EQ(r.components.size(), 1u);
    EXPECT_EQ(r.components[0].plane_index, 1);
    tracker.Update(r.floor_observations);
  }
  ASSERT_TRUE(tracker.Reference().has_value());
  EXPECT_NEAR(*tracker.Reference(), 0.0, 1e-9);
}

// One early frame with a false floor 30 cm too low (depth distortion, a reflection) does not
// become the floor: the later true floors are kept, and the low one is rejected.
TEST(StructuralValidator, OneFalseLowFloorDoesNotRejectTheLaterTrueFloors) {
  ValidationContext ctx = UprightContext();
  ctx.T_world_camera = WorldZUpCamera(1.5);
  ctx.up_world = Eigen::Vector3d::UnitZ();
  const StructuralValidator v(ValidationConfig{});
  FloorTracker tracker;
  for (int i = 0; i < 30; ++i) {
    ctx.floor_reference_m = tracker.Reference();
    const double d = i == 2 ? 1.8 : 1.5;  // frame 2: the false low floor
    const auto r = v.Validate({MakePlane(Tilted(0), d)}, {{0, SemanticClass::kFloor, 0, 1.0}}, ctx);
    if (i != 2) {
      EXPECT_EQ(r.components.size(), 1u) << "frame " << i;
    }
    tracker.Update(r.floor_observations);
  }
  ASSERT_TRUE(tracker.Reference().has_value());
  EXPECT_NEAR(*tracker.Reference(), 0.0, 1e-9);
  ctx.floor_reference_m = tracker.Reference();
  const auto low =
      v.Validate({MakePlane(Tilted(0), 1.8)}, {{0, SemanticClass::kFloor, 0, 1.0}}, ctx);
  ASSERT_EQ(low.rejected.size(), 1u);
  EXPECT_EQ(low.rejected[0].reason, RejectReason::kBelowFloor);
}

// Without a pose, a small low plane does not beat the real floor as the frame's floor.
TEST(StructuralValidator, UnposedFrameTakesTheSupportedFloorNotASmallLowOutlier) {
  const StructuralValidator v(ValidationConfig{});
  const auto r = v.Validate(
      {MakePlane(Tilted(0), 1.5, 20000), MakePlane(Tilted(0), 1.9, 500)},
      {{0, SemanticClass::kFloor, 0, 1.0}, {1, SemanticClass::kFloor, 1, 1.0}}, UprightContext());
  ASSERT_EQ(r.components.size(), 1u);
  EXPECT_EQ(r.components[0].plane_index, 0);
  ASSERT_TRUE(r.floor_height_m.has_value());
  EXPECT_NEAR(*r.floor_height_m, -1.5, 1e-9);
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_EQ(r.rejected[0].reason, RejectReason::kBelowFloor);
}

TEST(StructuralValidator, KnownCameraHeightRejectsTableWithoutAFloor) {
  ValidationConfig c;
  c.camera_height_m = 1.5;
  c.min_floor_below_camera_m = 0.2;
  const StructuralValidator v(c);
  const auto res = v.Validate({MakePlane(Tilted(0), 0.75)}, {{0, SemanticClass::kFloor, 0, 1.0}},
                              UprightContext());
  EXPECT_TRUE(res.components.empty());
  ASSERT_EQ(res.rejected.size(), 1u);
  EXPECT_EQ(res.rejected[0].reason, RejectReason::kAboveFloor);
}

TEST(StructuralValidator, WallChecksAndDanglingRemoval) {
  const std::vector<DetectedPlane> planes = {
      MakePlane(Tilted(0), 1.5),      // floor
      MakePlane({0, -0.5, -1}, 3.0),  // "wall" tilted ~27 deg
      MakePlane({1, 0, -1}, 2.0),     // vertical wall
      MakePlane(-Tilted(0), 1.2),     // ceiling
      MakePlane({0, 0, -1}, 2.5)};    // furniture
  const std::vector<Candidate> cands = {{0, SemanticClass::kFloor, 0, 1.0},
                                        {1, SemanticClass::kWall, 1, 1.0},
                                        {2, SemanticClass::kWall, 2, 1.0},
                                        {3, SemanticClass::kCeiling, 3, 1.0},
                                        {4, SemanticClass::kOther, -1, 1.0}};
  const StructuralValidator v(ValidationConfig{});
  const auto res = v.Validate(planes, cands, UprightContext());
  ASSERT_EQ(res.components.size(), 2u);
  EXPECT_EQ(res.components[0].plane_index, 0);
  EXPECT_EQ(res.components[1].plane_index, 2);
  ASSERT_EQ(res.rejected.size(), 3u);
  EXPECT_EQ(res.rejected[0].reason, RejectReason::kWallNotVertical);
  EXPECT_EQ(res.rejected[1].reason, RejectReason::kNotBuildingClass);
  EXPECT_EQ(res.rejected[2].reason, RejectReason::kNotBuildingClass);
}

TEST(StructuralValidator, FloorFacingDownOrAboveCameraIsRejected) {
  const StructuralValidator v(ValidationConfig{});
  const auto res = v.Validate({MakePlane(-Tilted(0), 1.0)}, {{0, SemanticClass::kFloor, 0, 1.0}},
                              UprightContext());
  ASSERT_EQ(res.rejected.size(), 1u);
  EXPECT_EQ(res.rejected[0].reason, RejectReason::kFloorNotBelowCamera);
}

TEST(GeometryLabels, HorizontalIsFloorVerticalIsWallObliqueIsRejected) {
  const std::vector<DetectedPlane> planes = {MakePlane(Tilted(3), 1.5), MakePlane({1, 0, -1}, 2.0),
                                             MakePlane(Tilted(45), 1.0)};
  const auto g = LabelFromGeometry(planes, -Eigen::Vector3d::UnitY(), 30.0);
  ASSERT_EQ(g.candidates.size(), 2u);
  EXPECT_EQ(g.candidates[0].label, SemanticClass::kFloor);
  EXPECT_EQ(g.candidates[1].label, SemanticClass::kWall);
  ASSERT_EQ(g.rejected.size(), 1u);
  EXPECT_EQ(g.rejected[0].reason, RejectReason::kOblique);
}

TEST(EstimateUp, FromFloorOrFromTwoWalls) {
  const ValidationConfig c;
  const Eigen::Vector3d up = Tilted(12);
  const auto from_floor = EstimateUp({MakePlane(up, 1.5)}, {{0, SemanticClass::kFloor, 0, 1.0}},
                                     c.gravity_prior_tol_deg);
  EXPECT_EQ(from_floor.source, UpSource::kFloor);
  EXPECT_LT(std::acos(std::min(1.0, from_floor.up_cam.dot(up))), 1e-6);
  // Two walls, both perpendicular to `up`.
  const Eigen::Vector3d w1 = up.cross(Eigen::Vector3d::UnitX()).normalized();
  const Eigen::Vector3d w2 = (Eigen::Vector3d::UnitX() + 0.3 * w1).normalized();
  const auto from_walls =
      EstimateUp({MakePlane(w1, 2.0), MakePlane(w2, 3.0)},
                 {{0, SemanticClass::kWall, 0, 1.0}, {1, SemanticClass::kWall, 1, 1.0}},
                 c.gravity_prior_tol_deg);
  EXPECT_EQ(from_walls.source, UpSource::kWalls);
  EXPECT_GT(from_walls.up_cam.dot(up), std::cos(0.5 * M_PI / 180.0));
}

/// The size check is metric (plane extent), so it does not depend on the image resolution.
TEST(StructuralValidator, RejectsPlanesSeenEdgeOn) {
  // A vertical plane through the camera centre's neighbourhood (d = 5 cm) whose points lie 3 m
  // ahead: the fan of flying pixels along a depth edge. Next to it a wall seen at 60 deg.
  DetectedPlane fan = MakePlane({1, 0, 0}, 0.05);
  fan.centroid_cam = Eigen::Vector3d(-0.05, 0.0, 3.0);
  DetectedPlane oblique =
      MakePlane(Eigen::Vector3d(std::sin(M_PI / 3), 0, -std::cos(M_PI / 3)), 1.5);
  oblique.centroid_cam = -1.5 * oblique.plane_cam.normal;  // the foot point: seen head-on ...
  oblique.centroid_cam += Eigen::Vector3d(std::cos(M_PI / 3), 0, std::sin(M_PI / 3)) * 2.0;
  const std::vector<DetectedPlane> planes = {fan, oblique};
  const std::vector<Candidate> cands = {{0, SemanticClass::kWall, 0, 1.0},
                                        {1, SemanticClass::kWall, 1, 1.0}};
  EXPECT_TRUE(IsEdgeOn(fan, 80.0));
  EXPECT_FALSE(IsEdgeOn(oblique, 80.0));
  EXPECT_FALSE(IsEdgeOn(fan, 90.0));  // 90 = off
  const auto res =
      StructuralValidator(ValidationConfig{}).Validate(planes, cands, UprightContext());
  ASSERT_EQ(res.components.size(), 1u);
  EXPECT_EQ(res.components[0].plane_index, 1);
  ASSERT_EQ(res.rejected.size(), 1u);
  EXPECT_EQ(res.rejected[0].reason, RejectReason::kEdgeOn);
  ValidationConfig bad;
  bad.max_view_angle_deg = 0.0;
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
}

TEST(StructuralValidator, MinAreaRejectsSmallPlanes) {
  std::vector<DetectedPlane> planes = {MakePlane({0, 0, -1}, 3.0), MakePlane({1, 0, -1}, 2.0)};
  planes[0].extent_m = {2.0, 1.5};  // 3 m^2
  planes[1].extent_m = {0.5, 0.4};  // 0.2 m^2
  const std::vector<Candidate> cands = {{0, SemanticClass::kWall, 0, 1.0},
                                        {1, SemanticClass::kWall, 1, 1.0}};
  ValidationConfig c;
  c.min_area_m2 = 1.0;
  const auto res = StructuralValidator(c).Validate(planes, cands, UprightContext());
  ASSERT_EQ(res.components.size(), 1u);
  EXPECT_EQ(res.components[0].plane_index, 0);
  ASSERT_EQ(res.rejected.size(), 1u);
  EXPECT_EQ(res.rejected[0].reason, RejectReason::kTooSmall);
  // The default keeps every size.
  EXPECT_EQ(StructuralValidator(ValidationConfig{})
                .Validate(planes, cands, UprightContext())
                .components.size(),
            2u);
}

TEST(ValidationConfig, RejectsBadValues) {
  ValidationConfig c;
  c.floor_tol_deg = 95.0;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  c = {};
  c.min_area_m2 = -1.0;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  c = {};
  c.step_height_m = 0.0;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  EXPECT_THROW(StructuralValidator{c}, std::invalid_argument);
}

// ---- Completion and the free-top test (completion.hpp). ----

struct KitchenParts {
  LabelledFrame lf;
  std::vector<DetectedPlane> planes;
  int wall = -1, front = -1;  // planes of the x = 5 wall and of the cupboard front (x = 4.4)
};

KitchenParts RenderKitchenParts(const Eigen::Isometry3d& pose,
                                const PinholeCamera& cam = PinholeCamera{}.Scaled(320, 240)) {
  KitchenParts k;
  k.lf = testing::RenderLabelled(testing::KitchenScene(), cam, pose);
  k.planes = testing::PlanesFromRects(k.lf, 300);
  for (size_t i = 0; i < k.planes.size(); ++i) {
    const Plane w = k.planes[i].plane_cam.Transformed(pose);
    if (w.normal.x() < -0.99 && std::abs(w.d - 5.0) < 0.05) k.wall = static_cast<int>(i);
    if (w.normal.x() < -0.99 && std::abs(w.d - 4.4) < 0.05) k.front = static_cast<int>(i);
  }
  return k;
}

Component WallComponent(const std::vector<DetectedPlane>& planes, int index) {
  Component c;
  c.label = SemanticClass::kWall;
  c.plane_index = index;
  c.plane_indices = {index};
  c.plane_cam = planes[static_cast<size_t>(index)].plane_cam;
  c.centroid_cam = planes[static_cast<size_t>(index)].centroid_cam;
  c.inliers = static_cast<int>(planes[static_cast<size_t>(index)].inlier_pixels.size());
  return c;
}

Image<uint8_t> ClassImage(const LabelledFrame& lf) {
  Image<uint8_t> img(lf.labels.labels.width, lf.labels.labels.height, 1, 0);
  const auto table = ClassMap::Preset("nyu40").Table();
  for (size_t i = 0; i < img.data.size(); ++i)
    img.data[i] = static_cast<uint8_t>(table[lf.labels.labels.data[i]]);
  return img;
}

/// A wall whose detector kept only the left half of its pixels gets the right half back from
/// the labels; no pixel of another surface (floor, cupboard) joins it.
TEST(CompleteComponents, AddsLabelledPixelsOnThePlaneOnly) {
  KitchenParts k = RenderKitchenParts(testing::KitchenPose());
  ASSERT_GE(k.wall, 0);
  const int W = k.lf.frame.depth.width();
  const int wall_rect = testing::RectOf(k.lf, k.planes[static_cast<size_t>(k.wall)]);
  auto& px = k.planes[static_cast<size_t>(k.wall)].inlier_pixels;
  std::vector<int32_t> left, right;
  for (const int32_t p : px) (p % W < W / 2 ? left : right).push_back(p);
  ASSERT_GT(right.size(), 1000u);
  px = left;
  const std::vector<Component> comps = {WallComponent(k.planes, k.wall)};
  CompletionConfig cfg;
  cfg.Validate();
  const CompletionResult r =
      CompleteComponents(k.planes, comps, ClassImage(k.lf), k.lf.frame.depth, k.lf.frame.camera, 1,
                         -Eigen::Vector3d::UnitY(), SensorConfig{}, cfg);
  ASSERT_EQ(r.pixels.size(), 1u);
  size_t on_wall = 0;
  for (const int32_t p : r.pixels[0]) {
    EXPECT_GE(p % W, W / 2 - 1);
    on_wall += k.lf.rect_index[static_cast<size_t>(p)] == wall_rect;
  }
  EXPECT_EQ(on_wall, r.pixels[0].size());  // nothing of another surface
  // The sums of the added points refit to the wall's plane.
  ASSERT_EQ(r.stats.size(), 1u);
  EXPECT_DOUBLE_EQ(r.stats[0].count, static_cast<double>(r.pixels[0].size()));
  const auto refit = r.stats[0].Fit();
  ASSERT_TRUE(refit.has_value());
  EXPECT_LT(refit->plane.AngleDeg(comps[0].plane_cam), 1.0);
  EXPECT_NEAR(refit->plane.d, comps[0].plane_cam.d, 0.02);
  EXPECT_GT(r.pixels[0].size(), right.size() * 9 / 10);  // most of the missing half
  // Without labels nothing is completed.
  const CompletionResult none =
      CompleteComponents(k.planes, comps, Image<uint8_t>(), k.lf.frame.depth, k.lf.frame.camera, 1,
                         -Eigen::Vector3d::UnitY(), SensorConfig{}, cfg);
  EXPECT_TRUE(none.pixels[0].empty());
}

/// A cupboard front called "wall" has the wall behind it above its top edge: free. The real wall
/// meets the ceiling (a concave junction) where its top is in view: closed; out of view: unknown.
TEST(CompleteComponents, FreeTopRejectsCupboardFrontKeepsWall) {
  for (const double target_z : {0.6, 2.2}) {
    const Eigen::Isometry3d pose =
        testing::LookAt(Eigen::Vector3d(0.8, 1.2, 1.5), Eigen::Vector3d(4.5, 0.9, target_z));
    KitchenParts k = RenderKitchenParts(pose);
    ASSERT_GE(k.wall, 0);
    ASSERT_GE(k.front, 0);
    const std::vector<Component> comps = {WallComponent(k.planes, k.wall),
                                          WallComponent(k.planes, k.front)};
    CompletionConfig cfg;
    const Eigen::Vector3d up_cam = pose.linear().transpose() * Eigen::Vector3d::UnitZ();
    const CompletionResult r =
        CompleteComponents(k.planes, comps, Image<uint8_t>(), k.lf.frame.depth, k.lf.frame.camera,
                           1, up_cam, SensorConfig{}, cfg);
    // Looking down (target z 0.6) the wall's top is above the image: nothing to say. Looking
    // up, it meets the ceiling: closed.
    EXPECT_EQ(r.top_edge[0], target_z < 1.0 ? TopEdge::kUnknown : TopEdge::kClosed)
        << "wall, target z " << target_z;
    EXPECT_EQ(r.top_edge[1], TopEdge::kFree) << "cupboard front, target z " << target_z;
    cfg.reject_free_top_walls = false;
    const CompletionResult off =
        CompleteComponents(k.planes, comps, Image<uint8_t>(), k.lf.frame.depth, k.lf.frame.camera,
                           1, up_cam, SensorConfig{}, cfg);
    EXPECT_EQ(off.top_edge[1], TopEdge::kUnknown);
  }
}

/// Keeps the inliers on the detector's sampling grid of step `stride` (u, v multiples of it).
void KeepGrid(std::vector<DetectedPlane>& planes, int width, int stride) {
  for (auto& p : planes) {
    std::vector<int32_t> kept;
    for (const int32_t px : p.inlier_pixels)
      if ((px % width) % stride == 0 && (px / width) % stride == 0) kept.push_back(px);
    p.inlier_pixels = std::move(kept);
  }
}

/// The detector kept the left half of a wall and tilted its plane by 1 deg: the refit over the
/// inliers and the completed right half turns it back onto the wall; it keeps the old plane when
/// off, when turning too much, or with nothing completed.
TEST(RefitCompletedComponent, RecoversTheWallFromAllItsPixels) {
  KitchenParts k = RenderKitchenParts(testing::KitchenPose());
  ASSERT_GE(k.wall, 0);
  const auto& cam = k.lf.frame.camera;
  const Plane truth = k.planes[static_cast<size_t>(k.wall)].plane_cam;
  const int W = cam.width;
  auto& px = k.planes[static_cast<size_t>(k.wall)].inlier_pixels;
  px.erase(std::remove_if(px.begin(), px.end(), [&](int32_t p) { return p % W >= W / 2; }),
           px.end());
  Component c = WallComponent(k.planes, k.wall);
  // A plane tilted 1 deg about the camera's y axis through the wall's centroid.
  const Eigen::Vector3d centroid = k.planes[static_cast<size_t>(k.wall)].centroid_cam;
  const Eigen::Vector3d n =
      Eigen::AngleAxisd(1.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()) * truth.normal;
  c.plane_cam = Plane::FromPointNormal(centroid, n).OrientedToward(Eigen::Vector3d::Zero());
  const CompletionConfig cfg;
  const CompletionResult r = CompleteComponents(k.planes, {c}, ClassImage(k.lf), k.lf.frame.depth,
                                                cam, 1, -Eigen::Vector3d::UnitY(), {}, cfg);
  c.completed_pixels = r.pixels[0];
  ASSERT_GT(c.completed_pixels.size(), 1000u);
  const auto refit = RefitCompletedComponent(k.planes, c, k.lf.frame.depth, cam, {}, cfg);
  ASSERT_TRUE(refit.has_value());
  EXPECT_LT(refit->plane_cam.AngleDeg(truth), 0.2);
  EXPECT_NEAR(refit->plane_cam.d, truth.d, 0.01);
  EXPECT_GT(refit->plane_cam.d, 0.0);
  CompletionConfig off = cfg;
  off.refit_planes = false;
  EXPECT_FALSE(RefitCompletedComponent(k.planes, c, k.lf.frame.depth, cam, {}, off).has_value());
  CompletionConfig tight = cfg;
  tight.max_refit_angle_deg = 0.5;  // the refit turns 1 deg: keep the old plane
  EXPECT_FALSE(RefitCompletedComponent(k.planes, c, k.lf.frame.depth, cam, {}, tight).has_value());
  c.completed_pixels.resize(2);  // nothing completed to speak of
  EXPECT_FALSE(RefitCompletedComponent(k.planes, c, k.lf.frame.depth, cam, {}, cfg).has_value());
}

/// Drops the inliers of `plane` whose world point lies less than `margin_m` below `top_z` (the
/// detector's inliers end raggedly below a surface's top edge).
void TrimTop(DetectedPlane& plane, const LabelledFrame& lf, const Eigen::Isometry3d& pose,
             double top_z, double margin_m) {
  const int W = lf.frame.depth.width();
  auto& px = plane.inlier_pixels;
  px.erase(std::remove_if(px.begin(), px.end(),
                          [&](int32_t p) {
                            const double z = lf.frame.depth.MetresAt(static_cast<size_t>(p));
                            const Eigen::Vector3d w =
                                pose * lf.frame.camera.Backproject(p % W, p / W, z);
                            return w.z() > top_z - margin_m;
                          }),
           px.end());
}

/// The kitchen at 640 x 480 and at 1280 x 960 (same field of view, detector grid of 0.22 deg:
/// 2 px and 4 px): the same free-top verdicts, the same share of the wall completed and the same
/// refitted plane; with a fixed 2 px grid at both resolutions the verdicts stay the same too.
/// The inliers end 12 cm below the tops of the wall and the cupboard front (about 1.7 deg, 16 px
/// at 640 x 480), so the walk up must cross them: a walk limit in pixels would not reach the
/// edge at 1280 x 960.
TEST(CompleteComponents, SameVerdictsAtTwiceTheResolution) {
  const PinholeCamera lo;
  const PinholeCamera hi = lo.Scaled(1280, 960);
  for (const double target_z : {0.6, 2.2}) {
    const Eigen::Isometry3d pose =
        testing::LookAt(Eigen::Vector3d(0.8, 1.2, 1.5), Eigen::Vector3d(4.5, 0.9, target_z));
    const Eigen::Vector3d up_cam = pose.linear().transpose() * Eigen::Vector3d::UnitZ();
    struct Outcome {
      std::vector<TopEdge> top;
      double completed_fraction = 0.0;  // completed pixels x stride^2 / image pixels
      std::optional<ComponentRefit> refit;
    };
    auto run = [&](KitchenParts k, int stride) {
      const PinholeCamera cam = k.lf.frame.camera;
      EXPECT_GE(k.wall, 0);
      EXPECT_GE(k.front, 0);
      Outcome o;
      if (k.wall < 0 || k.front < 0) return o;
      KeepGrid(k.planes, cam.width, stride);
      const CompletionConfig cfg;
      // Free-top verdicts on the trimmed inliers (no labels: nothing completed back).
      auto trimmed = k.planes;
      TrimTop(trimmed[static_cast<size_t>(k.wall)], k.lf, pose, 2.7, 0.12);
      TrimTop(trimmed[static_cast<size_t>(k.front)], k.lf, pose, 0.9, 0.12);
      const std::vector<Component> both = {WallComponent(trimmed, k.wall),
                                           WallComponent(trimmed, k.front)};
      o.top = CompleteComponents(trimmed, both, Image<uint8_t>(), k.lf.frame.depth, cam, stride,
                                 up_cam, {}, cfg)
                  .top_edge;
      // Completion of a wall whose detector kept only its left half, then the refit.
      auto& px = k.planes[static_cast<size_t>(k.wall)].inlier_pixels;
      px.erase(std::remove_if(px.begin(), px.end(),
                              [&](int32_t p) { return p % cam.width >= cam.width / 2; }),
               px.end());
      std::vector<Component> wall = {WallComponent(k.planes, k.wall)};
      const CompletionResult r = CompleteComponents(k.planes, wall, ClassImage(k.lf),
                                                    k.lf.frame.depth, cam, stride, up_cam, {}, cfg);
      o.completed_fraction = static_cast<double>(r.pixels[0].size()) * stride * stride /
                             (static_cast<double>(cam.width) * cam.height);
      wall[0].completed_pixels = r.pixels[0];
      o.refit = RefitCompletedComponent(k.planes, wall[0], k.lf.frame.depth, cam, {}, cfg);
      return o;
    };
    const KitchenParts k_hi = RenderKitchenParts(pose, hi);
    const Outcome a = run(RenderKitchenParts(pose, lo), 2), b = run(k_hi, 4), c = run(k_hi, 2);
    ASSERT_EQ(a.top.size(), 2u);
    EXPECT_EQ(a.top[0], target_z < 1.0 ? TopEdge::kUnknown : TopEdge::kClosed) << target_z;
    EXPECT_EQ(a.top[1], TopEdge::kFree) << target_z;
    EXPECT_EQ(b.top, a.top) << target_z;
    EXPECT_EQ(c.top, a.top) << target_z;
    EXPECT_GT(a.completed_fraction, 0.01);
    EXPECT_NEAR(b.completed_fraction, a.completed_fraction, 0.05 * a.completed_fraction);
    EXPECT_NEAR(c.completed_fraction, a.completed_fraction, 0.05 * a.completed_fraction);
    ASSERT_TRUE(a.refit && b.refit);
    EXPECT_LT(b.refit->plane_cam.AngleDeg(a.refit->plane_cam), 0.2);
    EXPECT_NEAR(b.refit->plane_cam.d, a.refit->plane_cam.d, 0.005);
  }
}

TEST(CompletionConfig, ValidateRejectsBadValues) {
  CompletionConfig c;
  EXPECT_NO_THROW(c.Validate());
  c.sigma_factor = 0.0;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  c = CompletionConfig{};
  c.max_band_m = 0.001;  // below min_band_m
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  c = CompletionConfig{};
  c.max_free_top_fraction = 1.5;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  c = CompletionConfig{};
  c.top_gap_angle_deg = 0.0;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  c = CompletionConfig{};
  c.refit_irls_passes = -1;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace strux::components

namespace strux::components {
namespace {

// ---- Floor completion from the tracked floor, coplanar merge, ApplyCompletion. ----

/// The kitchen's floor seen only near the camera by the detector (its inliers cut to the rows
/// below 80 % of the image), with a plane tilted by 5 deg (a distorted far piece), and a second
/// piece of it that validation dropped: with the tracked floor, the pieces become one component
/// and the completion refit recovers the floor.
TEST(CompleteFloorFromTrack, PiecesAndPixelsOfTheTrackedFloorRecoverIt) {
  KitchenParts k = RenderKitchenParts(testing::KitchenPose());
  const Eigen::Isometry3d pose = testing::KitchenPose();
  int floor = -1;
  for (size_t i = 0; i < k.planes.size(); ++i) {
    const Plane w = k.planes[i].plane_cam.Transformed(pose);
    if (w.normal.z() > 0.99 && std::abs(w.d) < 0.05) floor = static_cast<int>(i);
  }
  ASSERT_GE(floor, 0);
  const Plane truth = k.planes[static_cast<size_t>(floor)].plane_cam;
  const int W = k.lf.frame.depth.width(), H = k.lf.frame.depth.height();
  // Split the floor's inliers: the bottom rows stay its plane, a band above becomes a second
  // (rejected) plane, the rest is left to completion.
  DetectedPlane& near = k.planes[static_cast<size_t>(floor)];
  DetectedPlane piece = near;
  std::vector<int32_t> bottom, band;
  for (const int32_t p : near.inlier_pixels) {
    if (p / W >= H * 8 / 10)
      bottom.push_back(p);
    else if (p / W >= H * 7 / 10)
      band.push_back(p);
  }
  ASSERT_GT(bottom.size(), 200u);
  ASSERT_GT(band.size(), 200u);
  near.inlier_pixels = bottom;
  piece.inlier_pixels = band;
  const Eigen::Vector3d tilted_n =
      Eigen::AngleAxisd(5.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()) * truth.normal;
  near.plane_cam =
      Plane::FromPointNormal(near.centroid_cam, tilted_n).OrientedToward(Eigen::Vector3d::Zero());
  k.planes.push_back(piece);
  const int piece_index = static_cast<int>(k.planes.size()) - 1;

  Component c = WallComponent(k.planes, floor);
  c.label = SemanticClass::kFloor;
  std::vector<Component> comps{c};
  std::vector<RejectedPlane> rejected{
      {piece_index, piece.plane_cam, SemanticClass::kFloor, RejectReason::kFloorNotHorizontal}};
  const CompletionConfig cfg;
  const SensorConfig sensor;
  AbsorbTrackedFloorPieces(k.planes, truth, sensor, cfg, pose, &comps, &rejected);
  ASSERT_EQ(comps.size(), 1u);
  EXPECT_TRUE(rejected.empty());
  EXPECT_EQ(comps[0].plane_indices, (std::vector<int>{floor, piece_index}));
  CompletionResult r =
      CompleteComponents(k.planes, comps, Image<uint8_t>(), k.lf.frame.depth, k.lf.frame.camera, 1,
                         -Eigen::Vector3d::UnitY(), sensor, cfg);
  EXPECT_TRUE(r.pixels[0].empty());  // no labels: nothing completed by class
  CompleteFloorFromTrack(k.planes, comps, truth, k.lf.frame.depth, k.lf.frame.camera, 1, sensor,
                         cfg, &r);
  ASSERT_GT(r.pixels[0].size(), 1000u);
  size_t on_floor = 0;
  const int floor_rect = testing::RectOf(k.lf, k.planes[static_cast<size_t>(floor)]);
  for (const int32_t p : r.pixels[0])
    on_floor += k.lf.rect_index[static_cast<size_t>(p)] == floor_rect;
  EXPECT_GT(on_floor, r.pixels[0].size() * 95 / 100);  // floor pixels, not the table or cupboard
  const auto finished = ApplyCompletion(k.planes, comps, r, {0}, k.lf.frame.depth,
                                        k.lf.frame.camera, pose, sensor, cfg);
  ASSERT_EQ(finished.kept.size(), 1u);
  EXPECT_LT(finished.kept[0].plane_cam.AngleDeg(truth), 0.5);  // was 5 deg off
  EXPECT_NEAR(finished.kept[0].plane_cam.d, truth.d, 0.01);
  ASSERT_TRUE(finished.kept[0].plane_world.has_value());
  EXPECT_GT(finished.kept[0].plane_world->normal.z(), 0.999);
  // Without a floor component, the largest dropped piece of the tracked floor becomes it.
  std::vector<Component> none;
  std::vector<RejectedPlane> dropped{
      {piece_index, piece.plane_cam, SemanticClass::kFloor, RejectReason::kFloorNotHorizontal},
      {k.wall, k.planes[static_cast<size_t>(k.wall)].plane_cam, SemanticClass::kWall,
       RejectReason::kWallFreeTop}};
  AbsorbTrackedFloorPieces(k.planes, truth, sensor, cfg, pose, &none, &dropped);
  ASSERT_EQ(none.size(), 1u);
  EXPECT_EQ(none[0].label, SemanticClass::kFloor);
  EXPECT_EQ(none[0].plane_index, piece_index);
  ASSERT_TRUE(none[0].plane_world.has_value());
  ASSERT_EQ(dropped.size(), 1u);  // the wall stays rejected
  EXPECT_EQ(dropped[0].plane_index, k.wall);
  // Off: nothing is absorbed or added.
  CompletionConfig off = cfg;
  off.complete_floor_from_track = false;
  std::vector<Component> comps2{c};
  std::vector<RejectedPlane> rejected2 = {
      {piece_index, piece.plane_cam, SemanticClass::kFloor, RejectReason::kFloorNotHorizontal}};
  AbsorbTrackedFloorPieces(k.planes, truth, sensor, off, pose, &comps2, &rejected2);
  EXPECT_EQ(rejected2.size(), 1u);
  EXPECT_EQ(comps2[0].plane_indices.size(), 1u);
}

/// ApplyCompletion drops a wall with a free top (each of its planes, with the reason) and one
/// the free-top memory marked, and keeps the rest.
TEST(ApplyCompletion, DropsFreeTopWallsWithTheirReasons) {
  KitchenParts k = RenderKitchenParts(testing::KitchenPose());
  ASSERT_GE(k.wall, 0);
  ASSERT_GE(k.front, 0);
  std::vector<Component> comps{WallComponent(k.planes, k.wall), WallComponent(k.planes, k.front),
                               WallComponent(k.planes, k.wall)};
  CompletionResult r;
  r.pixels.resize(3);
  r.stats.resize(3);
  r.top_edge = {TopEdge::kClosed, TopEdge::kFree, TopEdge::kUnknown};
  const auto f = ApplyCompletion(k.planes, comps, r, {0, 0, 1}, k.lf.frame.depth, k.lf.frame.camera,
                                 std::nullopt, SensorConfig{}, CompletionConfig{});
  ASSERT_EQ(f.kept.size(), 1u);
  EXPECT_EQ(f.kept[0].plane_index, k.wall);
  ASSERT_EQ(f.rejected.size(), 2u);
  EXPECT_EQ(f.rejected[0].plane_index, k.front);
  EXPECT_EQ(f.rejected[0].reason, RejectReason::kWallFreeTop);
  EXPECT_EQ(f.rejected[1].reason, RejectReason::kWallFreeTopSeen);
}

/// A wall seen either side of a door (two planes of one infinite plane) and a chair in front of
/// it: one wall component; a parallel wall 10 cm behind it stays separate.
TEST(MergeCoplanarComponents, OneComponentPerPlane) {
  auto piece = [](double x, double d, int inliers) {
    DetectedPlane p;
    p.plane_cam = Plane{{0, 0, -1}, d};
    p.centroid_cam = Eigen::Vector3d(x, 0.0, d);
    p.inlier_pixels.assign(static_cast<size_t>(inliers), 0);
    for (int i = 0; i < 50; ++i) p.stats.Add(Eigen::Vector3d(x + 0.01 * i, 0.02 * (i % 7), d));
    return p;
  };
  // Left of the door, right of the door (1 cm off: noise), and a partition 10 cm behind.
  const std::vector<DetectedPlane> planes{piece(-1.0, 3.0, 4000), piece(1.2, 3.01, 2500),
                                          piece(0.2, 3.1, 800)};
  std::vector<Component> comps;
  for (int i = 0; i < 3; ++i) {
    Component c;
    c.label = SemanticClass::kWall;
    c.plane_index = i;
    c.plane_indices = {i};
    c.plane_cam = planes[static_cast<size_t>(i)].plane_cam;
    c.centroid_cam = planes[static_cast<size_t>(i)].centroid_cam;
    c.inliers = static_cast<int>(planes[static_cast<size_t>(i)].inlier_pixels.size());
    comps.push_back(c);
  }
  const CoplanarMergeOptions opt;
  const DepthNoiseModel noise;
  const auto merged = MergeCoplanarComponents(planes, comps, opt, noise, std::nullopt);
  ASSERT_EQ(merged.size(), 2u);
  EXPECT_EQ(merged[0].plane_indices, (std::vector<int>{0, 1}));
  EXPECT_EQ(merged[0].inliers, 6500);
  EXPECT_NEAR(merged[0].plane_cam.d, 3.005, 0.006);
  EXPECT_EQ(merged[1].plane_indices, (std::vector<int>{2}));
  // Walls off: the door splits the wall again.
  CoplanarMergeOptions no_walls = opt;
  no_walls.walls = false;
  EXPECT_EQ(MergeCoplanarComponents(planes, comps, no_walls, noise, std::nullopt).size(), 3u);
  // The tolerance grows with sigma(z): the same pieces 4 cm apart merge at 5 m, not at 1 m.
  EXPECT_TRUE(Coplanar(Plane{{0, 0, -1}, 5.0}, {0, 0, 5.0}, Plane{{0, 0, -1}, 5.04}, {1, 0, 5.04},
                       opt, noise));
  EXPECT_FALSE(Coplanar(Plane{{0, 0, -1}, 1.0}, {0, 0, 1.0}, Plane{{0, 0, -1}, 1.04}, {1, 0, 1.04},
                        opt, noise));
}

}  // namespace
}  // namespace strux::components

namespace strux::components {
namespace {

/// The kitchen's cupboard front (top edge in view at 0.9 m, under the cupboard's top) is
/// furniture; the wall behind it, whose top is at the ceiling, is not. Without a floor height
/// nothing is decided; the front alone with a furniture height below the cupboard's is not
/// furniture, but seen before the wall it stands against it is.
TEST(FurnitureTopTest, CupboardFrontUnderItsTopIsFurnitureTheWallIsNot) {
  KitchenParts k = RenderKitchenParts(testing::KitchenPose());
  ASSERT_GE(k.wall, 0);
  ASSERT_GE(k.front, 0);
  const std::vector<Component> comps = {WallComponent(k.planes, k.wall),
                                        WallComponent(k.planes, k.front)};
  const Eigen::Isometry3d pose = testing::KitchenPose();
  const Eigen::Vector3d up_cam = pose.linear().transpose() * Eigen::Vector3d::UnitZ();
  const double floor_cam = -pose.translation().z();  // floor at z = 0, camera at 1.5 m
  const CompletionConfig cfg;
  auto run = [&](std::optional<double> floor, const CompletionConfig& c,
                 const std::vector<Component>& walls) {
    CompletionResult r;
    r.pixels.resize(walls.size());
    r.stats.resize(walls.size());
    r.top_edge.assign(walls.size(), TopEdge::kClosed);  // as the free-top test says
    FurnitureTopTest(k.planes, walls, k.lf.frame.depth, k.lf.frame.camera, 1, up_cam, floor,
                     SensorConfig{}, c, &r);
    return r.top_edge;
  };
  const auto verdict = run(floor_cam, cfg, comps);
  EXPECT_EQ(verdict[0], TopEdge::kClosed);     // the wall
  EXPECT_EQ(verdict[1], TopEdge::kFurniture);  // the cupboard front
  EXPECT_EQ(run(std::nullopt, cfg, comps)[1], TopEdge::kClosed);
  // The front alone (no wall behind it to see above it): its top surface decides.
  const std::vector<Component> front_only = {comps[1]};
  EXPECT_EQ(run(floor_cam, cfg, front_only)[0], TopEdge::kFurniture);
  CompletionConfig low = cfg;
  low.furniture_max_top_m = 0.8;  // the cupboard top (0.9 m) is above furniture height now
  EXPECT_EQ(run(floor_cam, low, front_only)[0], TopEdge::kClosed);
  // With the wall behind it, seen above it, the front is furniture at any height.
  EXPECT_EQ(run(floor_cam, low, comps)[1], TopEdge::kFurniture);
  // ApplyCompletion rejects it with its reason.
  CompletionResult r;
  r.pixels.resize(2);
  r.stats.resize(2);
  r.top_edge = verdict;
  const auto f = ApplyCompletion(k.planes, comps, r, {0, 0}, k.lf.frame.depth, k.lf.frame.camera,
                                 std::nullopt, SensorConfig{}, cfg);
  ASSERT_EQ(f.kept.size(), 1u);
  EXPECT_EQ(f.kept[0].plane_index, k.wall);
  ASSERT_EQ(f.rejected.size(), 1u);
  EXPECT_EQ(f.rejected[0].reason, RejectReason::kWallFurnitureTop);
}

/// The same cupboard with its top not among the planes (far, or seen edge-on): the wall it
/// stands against, 0.6 m behind and seen above its top edge, is the evidence instead. Without
/// that wall among the components, or with the wall nearer than the tolerance, nothing is
/// decided.
TEST(FurnitureTopTest, CupboardFrontBeforeAWallSeenAboveItIsFurnitureWithoutItsTop) {
  KitchenParts k = RenderKitchenParts(testing::KitchenPose());
  ASSERT_GE(k.wall, 0);
  ASSERT_GE(k.front, 0);
  const Eigen::Isometry3d pose = testing::KitchenPose();
  const Eigen::Vector3d up_cam = pose.linear().transpose() * Eigen::Vector3d::UnitZ();
  const double floor_cam = -pose.translation().z();
  // Drop every up-facing horizontal plane (the cupboard top, the floor).
  std::vector<DetectedPlane> planes;
  int wall = -1, front = -1;
  for (size_t i = 0; i < k.planes.size(); ++i) {
    if (k.planes[i].plane_cam.normal.dot(up_cam) > 0.98) continue;
    if (static_cast<int>(i) == k.wall) wall = static_cast<int>(planes.size());
    if (static_cast<int>(i) == k.front) front = static_cast<int>(planes.size());
    planes.push_back(k.planes[i]);
  }
  ASSERT_LT(planes.size(), k.planes.size());
  auto run = [&](const std::vector<Component>& comps, const CompletionConfig& c) {
    CompletionResult r;
    r.pixels.resize(comps.size());
    r.stats.resize(comps.size());
    r.top_edge.assign(comps.size(), TopEdge::kClosed);
    FurnitureTopTest(planes, comps, k.lf.frame.depth, k.lf.frame.camera, 1, up_cam, floor_cam,
                     SensorConfig{}, c, &r);
    return r.top_edge;
  };
  const CompletionConfig cfg;
  const auto both = run({WallComponent(planes, wall), WallComponent(planes, front)}, cfg);
  EXPECT_EQ(both[0], TopEdge::kClosed);     // the wall
  EXPECT_EQ(both[1], TopEdge::kFurniture);  // the cupboard front
  // The front alone: no top surface, no wall behind it.
  EXPECT_EQ(run({WallComponent(planes, front)}, cfg)[0], TopEdge::kClosed);
  // The wall 0.6 m behind counts only beyond the tolerance.
  CompletionConfig wide = cfg;
  wide.furniture_surface_tol_m = 0.7;
  EXPECT_EQ(run({WallComponent(planes, wall), WallComponent(planes, front)}, wide)[1],
            TopEdge::kClosed);
}

}  // namespace
}  // namespace strux::components
