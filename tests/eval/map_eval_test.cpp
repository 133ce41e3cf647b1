// Map-level matching of strux map's components and spaces (eval/map_eval.hpp) on hand-built
// ground truth and predictions.
#include "eval/map_eval.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

namespace strux::eval {
namespace {

/// A required (or don't-care) ground-truth unit with the plane n . p + d = 0.
GtPlaneUnit Unit(int id, const std::string& label, const Eigen::Vector3d& n, double d,
                 bool required = true) {
  GtPlaneUnit u;
  u.plane_id = id;
  u.label = label;
  u.plane_world = Plane{n.normalized(), d};
  u.visible_frames = required ? 10 : 1;
  u.required = required;
  return u;
}

MapComponentView Comp(int id, const std::string& label, const Eigen::Vector3d& n, double d,
                      const Eigen::Vector3d& centroid) {
  return {id, label, Plane{n.normalized(), d}, centroid};
}

// The wall x = 2 (normal -x, facing the room at x < 2) and the floor z = 0.
const Eigen::Vector3d kWallN(-1, 0, 0);
constexpr double kWallD = 2.0;
const Eigen::Vector3d kOnWall(2.0, 1.0, 1.2);
const Eigen::Vector3d kFloorN(0, 0, 1);
const Eigen::Vector3d kOnFloor(1.0, 1.0, 0.0);

TEST(MatchComponents, PerfectMatchIsTruePositive) {
  const std::vector<GtPlaneUnit> gt = {Unit(0, "wall", kWallN, kWallD),
                                       Unit(1, "floor", kFloorN, 0.0)};
  const std::vector<MapComponentView> pred = {Comp(5, "wall", kWallN, kWallD, kOnWall),
                                              Comp(6, "floor", kFloorN, 0.0, kOnFloor)};
  const MatchCounts c = MatchComponents(gt, pred, MapEvalConfig{});
  EXPECT_EQ(c.tp, 2);
  EXPECT_EQ(c.fp, 0);
  EXPECT_EQ(c.fn, 0);
  EXPECT_EQ(c.ignored, 0);
  EXPECT_DOUBLE_EQ(c.Precision(), 1.0);
  EXPECT_DOUBLE_EQ(c.Recall(), 1.0);
  EXPECT_DOUBLE_EQ(c.F1(), 1.0);
}

TEST(MatchComponents, SecondComponentOnMatchedPlaneIsFalsePositive) {
  const std::vector<GtPlaneUnit> gt = {Unit(0, "wall", kWallN, kWallD)};
  // Two pieces of the same wall; the closer one (2 cm off) gets the credit.
  const std::vector<MapComponentView> pred = {
      Comp(1, "wall", kWallN, kWallD, kOnWall + Eigen::Vector3d(0.02, 0, 0)),
      Comp(2, "wall", kWallN, kWallD, Eigen::Vector3d(2.0, 3.0, 1.0))};
  const MatchCounts c = MatchComponents(gt, pred, MapEvalConfig{});
  EXPECT_EQ(c.tp, 1);
  EXPECT_EQ(c.fp, 1);
  EXPECT_EQ(c.fn, 0);
  EXPECT_DOUBLE_EQ(c.Precision(), 0.5);
}

TEST(MatchComponents, ComponentOnDontCarePlaneIsIgnored) {
  const std::vector<GtPlaneUnit> gt = {Unit(0, "wall", kWallN, kWallD),
                                       Unit(1, "wall", Eigen::Vector3d(0, -1, 0), 4.0, false)};
  const std::vector<MapComponentView> pred = {
      Comp(1, "wall", kWallN, kWallD, kOnWall),
      Comp(2, "wall", Eigen::Vector3d(0, -1, 0), 4.0, Eigen::Vector3d(1.0, 4.0, 1.0))};
  const MatchCounts c = MatchComponents(gt, pred, MapEvalConfig{});
  EXPECT_EQ(c.tp, 1);
  EXPECT_EQ(c.fp, 0);
  EXPECT_EQ(c.fn, 0);  // the don't-care plane is not required either
  EXPECT_EQ(c.ignored, 1);
}

TEST(MatchComponents, UnfoundDontCarePlaneIsNoMiss) {
  const std::vector<GtPlaneUnit> gt = {Unit(1, "wall", kWallN, kWallD, false)};
  const MatchCounts c = MatchComponents(gt, {}, MapEvalConfig{});
  EXPECT_EQ(c.tp + c.fp + c.fn + c.ignored, 0);
}

TEST(MatchComponents, WrongLabelIsFalsePositiveAndMiss) {
  const std::vector<GtPlaneUnit> gt = {Unit(0, "wall", kWallN, kWallD)};
  const std::vector<MapComponentView> pred = {Comp(1, "floor", kWallN, kWallD, kOnWall)};
  const MatchCounts c = MatchComponents(gt, pred, MapEvalConfig{});
  EXPECT_EQ(c.tp, 0);
  EXPECT_EQ(c.fp, 1);
  EXPECT_EQ(c.fn, 1);
  EXPECT_DOUBLE_EQ(c.F1(), 0.0);
}

TEST(MatchComponents, NormalOffByFifteenDegreesDoesNotMatch) {
  const std::vector<GtPlaneUnit> gt = {Unit(0, "wall", kWallN, kWallD)};
  const double a = 15.0 * M_PI / 180.0;
  // Rotated about z through the wall point kOnWall: the centroid lies on both planes.
  const Eigen::Vector3d n(-std::cos(a), std::sin(a), 0.0);
  const Plane p = Plane::FromPointNormal(kOnWall, n);
  const std::vector<MapComponentView> pred = {{1, "wall", p, kOnWall}};
  MapEvalConfig cfg;
  EXPECT_EQ(MatchComponents(gt, pred, cfg).tp, 0);
  EXPECT_EQ(MatchComponents(gt, pred, cfg).fp, 1);
  EXPECT_EQ(MatchComponents(gt, pred, cfg).fn, 1);
  // ... but does within a 20 degree tolerance (the angle is what fails).
  cfg.angle_tol_deg = 20.0;
  EXPECT_EQ(MatchComponents(gt, pred, cfg).tp, 1);
}

TEST(MatchComponents, CentroidTwentyCentimetresOffThePlaneDoesNotMatch) {
  const std::vector<GtPlaneUnit> gt = {Unit(0, "wall", kWallN, kWallD)};
  const Eigen::Vector3d off = kOnWall - Eigen::Vector3d(0.20, 0, 0);  // 20 cm into the room
  const std::vector<MapComponentView> pred = {Comp(1, "wall", kWallN, kWallD - 0.20, off)};
  MapEvalConfig cfg;
  MatchCounts c = MatchComponents(gt, pred, cfg);
  EXPECT_EQ(c.tp, 0);
  EXPECT_EQ(c.fp, 1);
  EXPECT_EQ(c.fn, 1);
  cfg.offset_tol_m = 0.25;
  c = MatchComponents(gt, pred, cfg);
  EXPECT_EQ(c.tp, 1);
  EXPECT_EQ(c.fp, 0);
}

TEST(MatchComponents, EachPredictionCreditsOneUnit) {
  // Two required units on parallel planes 5 cm apart: one prediction between them matches one.
  const std::vector<GtPlaneUnit> gt = {Unit(0, "wall", kWallN, kWallD),
                                       Unit(1, "wall", kWallN, kWallD + 0.05)};
  const std::vector<MapComponentView> pred = {
      Comp(1, "wall", kWallN, kWallD, kOnWall - Eigen::Vector3d(0.01, 0, 0))};
  const MatchCounts c = MatchComponents(gt, pred, MapEvalConfig{});
  EXPECT_EQ(c.tp, 1);
  EXPECT_EQ(c.fp, 0);
  EXPECT_EQ(c.fn, 1);
}

Polygon2d Rect(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

GtSpace Space(int id, const std::string& type, Polygon2d poly, bool visited = true) {
  GtSpace s;
  s.id = id;
  s.type = type;
  s.polygon_xy = std::move(poly);
  s.visited = visited;
  return s;
}

TEST(PolygonIoU, IdenticalSquaresAreOne) {
  EXPECT_NEAR(PolygonIoU(Rect(0, 0, 2, 2), Rect(0, 0, 2, 2)), 1.0, 1e-9);
}

TEST(PolygonIoU, HalfOverlapIsOneThird) {
  // Intersection 2, union 6.
  EXPECT_NEAR(PolygonIoU(Rect(0, 0, 2, 2), Rect(1, 0, 3, 2)), 1.0 / 3.0, 0.01);
  EXPECT_NEAR(PolygonIoU(Rect(1, 0, 3, 2), Rect(0, 0, 2, 2)), 1.0 / 3.0, 0.01);
}

TEST(PolygonIoU, DisjointIsZero) {
  EXPECT_DOUBLE_EQ(PolygonIoU(Rect(0, 0, 1, 1), Rect(2, 2, 3, 3)), 0.0);
}

TEST(PolygonIoU, LShapeVersusItsBoundingBox) {
  // A 2 x 2 square without its 1 x 1 top-right quarter: area 3 of 4.
  const Polygon2d l = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  EXPECT_NEAR(PolygonIoU(l, Rect(0, 0, 2, 2)), 0.75, 0.01);
  // Clockwise order gives the same.
  const Polygon2d l_cw(l.rbegin(), l.rend());
  EXPECT_NEAR(PolygonIoU(l_cw, Rect(0, 0, 2, 2)), 0.75, 0.01);
}

TEST(PolygonIoU, DegeneratePolygonIsZero) {
  EXPECT_DOUBLE_EQ(PolygonIoU({{0, 0}, {1, 1}}, Rect(0, 0, 1, 1)), 0.0);
}

TEST(MatchSpaces, OneToOneByIoUAndType) {
  const std::vector<GtSpace> gt = {Space(0, "room", Rect(0, 0, 4, 3)),
                                   Space(1, "corridor", Rect(4, 0, 8, 1.2))};
  const std::vector<MapSpaceView> pred = {{10, "room", Rect(0.1, 0.1, 3.9, 3.0)},
                                          {11, "corridor", Rect(4.0, 0.0, 7.5, 1.2)}};
  const MatchCounts rooms = MatchSpaces(gt, pred, "room", MapEvalConfig{});
  EXPECT_EQ(rooms.tp, 1);
  EXPECT_EQ(rooms.fp, 0);
  EXPECT_EQ(rooms.fn, 0);
  const MatchCounts corridors = MatchSpaces(gt, pred, "corridor", MapEvalConfig{});
  EXPECT_EQ(corridors.tp, 1);
  EXPECT_EQ(corridors.fp, 0);
  EXPECT_EQ(corridors.fn, 0);
}

TEST(MatchSpaces, LowIoUIsNoMatch) {
  const std::vector<GtSpace> gt = {Space(0, "room", Rect(0, 0, 2, 2))};
  const std::vector<MapSpaceView> pred = {{1, "room", Rect(1, 0, 3, 2)}};  // IoU 1/3
  MatchCounts c = MatchSpaces(gt, pred, "room", MapEvalConfig{});
  EXPECT_EQ(c.tp, 0);
  EXPECT_EQ(c.fp, 1);
  EXPECT_EQ(c.fn, 1);
  MapEvalConfig loose;
  loose.min_room_iou = 0.3;
  c = MatchSpaces(gt, pred, "room", loose);
  EXPECT_EQ(c.tp, 1);
}

TEST(MatchSpaces, CorridorPredictedAsRoomIsFalsePositiveAndMiss) {
  const std::vector<GtSpace> gt = {Space(0, "corridor", Rect(0, 0, 6, 1.2))};
  const std::vector<MapSpaceView> pred = {{1, "room", Rect(0, 0, 6, 1.2)}};
  const MatchCounts rooms = MatchSpaces(gt, pred, "room", MapEvalConfig{});
  const MatchCounts corridors = MatchSpaces(gt, pred, "corridor", MapEvalConfig{});
  EXPECT_EQ(rooms.tp, 0);
  EXPECT_EQ(rooms.fp, 1);
  EXPECT_EQ(rooms.fn, 0);
  EXPECT_EQ(corridors.tp, 0);
  EXPECT_EQ(corridors.fp, 0);
  EXPECT_EQ(corridors.fn, 1);
}

TEST(MatchSpaces, TwoPredictionsOnOneRoomAreOneTruePositiveAndOneFalsePositive) {
  const std::vector<GtSpace> gt = {Space(0, "room", Rect(0, 0, 4, 4))};
  const std::vector<MapSpaceView> pred = {{1, "room", Rect(0, 0, 4, 3.5)},   // IoU 0.875
                                          {2, "room", Rect(0, 0, 4, 3.9)}};  // IoU 0.975
  const MatchCounts c = MatchSpaces(gt, pred, "room", MapEvalConfig{});
  EXPECT_EQ(c.tp, 1);
  EXPECT_EQ(c.fp, 1);
  EXPECT_EQ(c.fn, 0);
}

TEST(MatchSpaces, UnvisitedRoomIsNotRequired) {
  const std::vector<GtSpace> gt = {Space(0, "room", Rect(0, 0, 4, 4)),
                                   Space(1, "room", Rect(4, 0, 8, 4), /*visited=*/false)};
  const std::vector<MapSpaceView> pred = {{1, "room", Rect(0, 0, 4, 4)}};
  const MatchCounts c = MatchSpaces(gt, pred, "room", MapEvalConfig{});
  EXPECT_EQ(c.tp, 1);
  EXPECT_EQ(c.fn, 0);
  EXPECT_EQ(c.fp, 0);
}

TEST(FormatMapJson, ParsesAndTotalsAddUp) {
  MapSequenceResult a, b;
  a.sequence = "room";
  a.required_units = 5;
  a.map_components = 6;
  a.components = {4, 2, 1, 0};
  a.rooms = {1, 0, 0, 0};
  a.corridors = {0, 0, 0, 0};
  b.sequence = "apartment";
  b.required_units = 20;
  b.map_components = 19;
  b.components = {15, 4, 5, 2};
  b.rooms = {3, 1, 1, 0};
  b.corridors = {1, 0, 0, 0};
  const nlohmann::json j = nlohmann::json::parse(FormatMapJson({a, b}));
  ASSERT_EQ(j["sequences"].size(), 2u);
  EXPECT_EQ(j["sequences"][0]["sequence"], "room");
  EXPECT_EQ(j["sequences"][1]["required_planes"], 20);
  EXPECT_EQ(j["sequences"][1]["map_components"], 19);
  const auto& tc = j["total"]["components"];
  EXPECT_EQ(tc["tp"], 19);
  EXPECT_EQ(tc["fp"], 6);
  EXPECT_EQ(tc["fn"], 6);
  EXPECT_EQ(tc["ignored"], 2);
  EXPECT_NEAR(tc["precision"].get<double>(), 19.0 / 25.0, 1e-9);
  EXPECT_NEAR(tc["recall"].get<double>(), 19.0 / 25.0, 1e-9);
  EXPECT_NEAR(tc["f1"].get<double>(), 19.0 / 25.0, 1e-9);
  EXPECT_EQ(j["total"]["rooms"]["tp"], 4);
  EXPECT_EQ(j["total"]["rooms"]["fp"], 1);
  EXPECT_EQ(j["total"]["rooms"]["fn"], 1);
  EXPECT_EQ(j["total"]["corridors"]["tp"], 1);
  EXPECT_NEAR(j["total"]["corridors"]["recall"].get<double>(), 1.0, 1e-9);
  // Per-sequence counts sum to the totals.
  for (const char* kind : {"components", "rooms", "corridors"})
    for (const char* k : {"tp", "fp", "fn", "ignored"}) {
      int sum = 0;
      for (const auto& s : j["sequences"]) sum += s[kind][k].get<int>();
      EXPECT_EQ(sum, j["total"][kind][k].get<int>()) << kind << "." << k;
    }
}

TEST(FormatMapTable, HasOneRowPerSequenceAndTotal) {
  MapSequenceResult a;
  a.sequence = "room";
  a.components = {4, 1, 1, 0};
  const std::string t = FormatMapTable({a});
  EXPECT_NE(t.find("room"), std::string::npos);
  EXPECT_NE(t.find("Total"), std::string::npos);
  EXPECT_NE(t.find("TP 4, FP 1, FN 1"), std::string::npos) << t;
}

TEST(MapEvalConfig, ValidateNamesTheOption) {
  MapEvalConfig c;
  EXPECT_NO_THROW(c.Validate());
  c.min_room_iou = 0.0;
  try {
    c.Validate();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--min-room-iou"), std::string::npos);
  }
}

}  // namespace
}  // namespace strux::eval
