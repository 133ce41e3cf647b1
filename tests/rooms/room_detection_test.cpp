// DetectLayout: rooms, corridors and doors from hand-built wall and floor layouts, and the
// room-aware rejection of walls that cannot bound a room.
#include "strux/rooms/room_detection.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <string>

namespace strux::rooms {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using mapping::Layout;
using mapping::MapComponent;
using mapping::Room;
using mapping::SpaceType;
using semantics::SemanticClass;

/// A wall from plan point `a` to `b` (z up, floor at z = 0), `height` tall, facing the side of
/// `inside`, with openings `gaps` (intervals along a -> b, metres) cut out of its segments.
MapComponent Wall(int id, const Vector2d& a, const Vector2d& b, const Vector2d& inside,
                  double height = 2.5, const std::vector<std::pair<double, double>>& gaps = {}) {
  MapComponent c;
  c.id = id;
  c.label = SemanticClass::kWall;
  const Vector3d a3(a.x(), a.y(), 0.0), u = Vector3d(b.x() - a.x(), b.y() - a.y(), 0).normalized();
  const Vector3d n = Vector3d::UnitZ().cross(u);
  c.plane_world = Plane::FromPointNormal(a3, n).OrientedToward(Vector3d(inside.x(), inside.y(), 1));
  c.basis.origin_world = a3;
  c.basis.axis_u = u;
  c.basis.axis_v = Vector3d::UnitZ();
  const double len = (b - a).norm();
  double s = 0.0;
  std::vector<std::pair<double, double>> cuts = gaps;
  cuts.emplace_back(len, len);
  for (const auto& [g0, g1] : cuts) {
    if (g0 > s) c.segments.push_back({{{s, 0.0}, {g0, 0.0}, {g0, height}, {s, height}}, 5});
    s = g1;
  }
  return c;
}

/// The walls of a closed loop of plan vertices (counter-clockwise: the inside is on the left),
/// ids from `first_id`.
std::vector<MapComponent> WallLoop(int first_id, const std::vector<Vector2d>& loop) {
  std::vector<MapComponent> out;
  for (size_t i = 0; i < loop.size(); ++i) {
    const Vector2d a = loop[i], b = loop[(i + 1) % loop.size()];
    const Vector2d d = (b - a).normalized();
    out.push_back(
        Wall(first_id + static_cast<int>(i), a, b, 0.5 * (a + b) + Vector2d(-d.y(), d.x())));
  }
  return out;
}

/// A floor component at z = 0 covering `outline`.
MapComponent Floor(int id, const std::vector<Vector2d>& outline) {
  MapComponent c;
  c.id = id;
  c.label = SemanticClass::kFloor;
  c.plane_world = {Vector3d::UnitZ(), 0.0};
  c.basis.origin_world = Vector3d::Zero();
  c.basis.axis_u = Vector3d::UnitX();
  c.basis.axis_v = Vector3d::UnitY();
  c.segments.push_back({outline, 5});
  return c;
}

std::vector<Vector2d> Rect(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

/// A camera path at 1.4 m through the plan points, one pose every 0.25 m.
std::vector<Vector3d> Path(const std::vector<Vector2d>& waypoints) {
  std::vector<Vector3d> out;
  for (size_t i = 0; i + 1 < waypoints.size(); ++i) {
    const Vector2d a = waypoints[i], b = waypoints[i + 1];
    const int n = std::max(1, static_cast<int>((b - a).norm() / 0.25));
    for (int k = 0; k < n; ++k) {
      const Vector2d p = a + (b - a) * k / n;
      out.emplace_back(p.x(), p.y(), 1.4);
    }
  }
  out.emplace_back(waypoints.back().x(), waypoints.back().y(), 1.4);
  return out;
}

/// Intersection over union of two plan polygons by sampling on a 2 cm grid.
double IoU(const Polygon2d& a, const Polygon2d& b) {
  Vector2d lo = a.front(), hi = a.front();
  for (const auto* poly : {&a, &b}) {
    for (const Vector2d& p : *poly) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  }
  int both = 0, any = 0;
  for (double y = lo.y() + 0.01; y < hi.y(); y += 0.02) {
    for (double x = lo.x() + 0.01; x < hi.x(); x += 0.02) {
      const bool ia = PointInPolygon(a, {x, y}), ib = PointInPolygon(b, {x, y});
      both += ia && ib;
      any += ia || ib;
    }
  }
  return any ? static_cast<double>(both) / any : 0.0;
}

Polygon2d PlanOf(const Room& room) {
  Polygon2d out;
  for (const Vector3d& p : room.polygon_world) out.emplace_back(p.x(), p.y());
  return out;
}

bool HasWall(const Room& room, int id) {
  return std::find(room.wall_ids.begin(), room.wall_ids.end(), id) != room.wall_ids.end();
}

bool Rejected(const Layout& layout, int id) {
  return std::find(layout.rejected_wall_ids.begin(), layout.rejected_wall_ids.end(), id) !=
         layout.rejected_wall_ids.end();
}

const std::vector<Vector3d> kRoomWalk = Path({{1, 1}, {4, 1}, {4, 3}, {1, 3}, {1, 1.5}});

TEST(DetectLayout, EmptyInputGivesAnEmptyLayout) {
  const Layout layout = DetectLayout({}, {}, Vector3d::UnitZ());
  EXPECT_TRUE(layout.rooms.empty());
  EXPECT_TRUE(layout.doors.empty());
  EXPECT_TRUE(layout.rejected_wall_ids.empty());
  // Walls without segments are ignored.
  MapComponent bare = Wall(1, {0, 0}, {5, 0}, {1, 1});
  bare.segments.clear();
  EXPECT_TRUE(DetectLayout({bare}, kRoomWalk, Vector3d::UnitZ()).rooms.empty());
}

TEST(DetectLayout, RectangleRoom) {
  std::vector<MapComponent> map = WallLoop(1, Rect(0, 0, 5, 4));
  map.push_back(Floor(10, Rect(0, 0, 5, 4)));
  const Layout layout = DetectLayout(map, kRoomWalk, Vector3d::UnitZ());
  ASSERT_EQ(layout.rooms.size(), 1u);
  const Room& room = layout.rooms[0];
  EXPECT_EQ(room.type, SpaceType::kRoom);
  EXPECT_EQ(std::set<int>(room.wall_ids.begin(), room.wall_ids.end()), (std::set<int>{1, 2, 3, 4}));
  EXPECT_EQ(room.floor_id, 10);
  EXPECT_EQ(room.polygon_world.size(), 4u);
  EXPECT_GE(IoU(PlanOf(room), Rect(0, 0, 5, 4)), 0.9);
  EXPECT_NEAR((room.center_world - Vector3d(2.5, 2.0, 0.0)).norm(), 0.0, 0.1);
  for (const Vector3d& p : room.polygon_world) EXPECT_NEAR(p.z(), 0.0, 1e-9);
  EXPECT_TRUE(layout.doors.empty());
  EXPECT_TRUE(layout.rejected_wall_ids.empty());
}

TEST(DetectLayout, LShapedRoomFollowsItsSixWalls) {
  const std::vector<Vector2d> l{{0, 0}, {6, 0}, {6, 3}, {3, 3}, {3, 6}, {0, 6}};
  std::vector<MapComponent> map = WallLoop(1, l);
  map.push_back(Floor(10, Rect(0, 0, 6, 6)));  // the floor's hull may cover the notch
  const Layout layout =
      DetectLayout(map, Path({{1, 1}, {5, 1}, {5, 2}, {1.5, 2}, {1.5, 5}}), Vector3d::UnitZ());
  ASSERT_EQ(layout.rooms.size(), 1u);
  const Room& room = layout.rooms[0];
  EXPECT_EQ(room.type, SpaceType::kRoom);
  EXPECT_EQ(room.wall_ids.size(), 6u);
  EXPECT_EQ(room.polygon_world.size(), 6u);
  EXPECT_GE(IoU(PlanOf(room), l), 0.9);
  EXPECT_LT(Area(PlanOf(room)), 0.8 * 36.0);  // not the bounding box
}

// Apartment: rooms A [0, 4.5] x [0, 4] and B [4.5, 9] x [0, 4] below a corridor [0, 9] x
// [4, 5.5]; a door from each room into the corridor. Zero-thickness partitions have a face on
// either side.
std::vector<MapComponent> Apartment() {
  const std::vector<std::pair<double, double>> doors{{1.5, 2.4}, {6.0, 6.9}};
  return {Wall(1, {0, 0}, {9, 0}, {1, 1}),
          Wall(2, {9, 0}, {9, 5.5}, {8, 1}),
          Wall(3, {9, 5.5}, {0, 5.5}, {1, 5}),
          Wall(4, {0, 5.5}, {0, 0}, {1, 1}),
          Wall(5, {0, 4}, {9, 4}, {1, 3}, 2.5, doors),  // rooms' side
          Wall(6, {0, 4}, {9, 4}, {1, 5}, 2.5, doors),  // corridor's side
          Wall(7, {4.5, 0}, {4.5, 4}, {4, 1}),          // room A's side
          Wall(8, {4.5, 0}, {4.5, 4}, {5, 1}),          // room B's side
          Floor(20, Rect(0, 0, 9, 5.5))};
}

const std::vector<Vector3d> kApartmentWalk = Path({{1, 1},
                                                   {3.5, 1},
                                                   {3.5, 3},
                                                   {1.95, 3},
                                                   {1.95, 4.75},
                                                   {8, 4.75},
                                                   {6.45, 4.75},
                                                   {6.45, 3},
                                                   {8, 2},
                                                   {5.5, 1}});

TEST(DetectLayout, CorridorWithTwoRoomsThroughDoors) {
  const Layout layout = DetectLayout(Apartment(), kApartmentWalk, Vector3d::UnitZ());
  ASSERT_EQ(layout.rooms.size(), 3u);
  int corridor = -1, room_a = -1, room_b = -1;
  for (const Room& r : layout.rooms) {
    const Polygon2d plan = PlanOf(r);
    if (IoU(plan, Rect(0, 4, 9, 5.5)) >= 0.8) corridor = r.id;
    if (IoU(plan, Rect(0, 0, 4.5, 4)) >= 0.9) room_a = r.id;
    if (IoU(plan, Rect(4.5, 0, 9, 4)) >= 0.9) room_b = r.id;
  }
  ASSERT_GE(corridor, 0);
  ASSERT_GE(room_a, 0);
  ASSERT_GE(room_b, 0);
  EXPECT_EQ(layout.rooms[corridor].type, SpaceType::kCorridor);
  EXPECT_EQ(layout.rooms[room_a].type, SpaceType::kRoom);
  EXPECT_EQ(layout.rooms[room_b].type, SpaceType::kRoom);
  EXPECT_TRUE(HasWall(layout.rooms[corridor], 6));
  EXPECT_FALSE(HasWall(layout.rooms[corridor], 5));
  EXPECT_TRUE(HasWall(layout.rooms[room_a], 7));
  EXPECT_TRUE(HasWall(layout.rooms[room_b], 8));
  ASSERT_EQ(layout.doors.size(), 2u);
  std::set<std::vector<int>> joins;
  for (const mapping::Door& d : layout.doors) {
    joins.insert(d.space_ids);
    EXPECT_NEAR(d.width_m, 0.9, 1e-6);
    EXPECT_NEAR(d.center_world.z(), 0.0, 1e-9);
    EXPECT_NEAR(d.center_world.y(), 4.0, 1e-6);
  }
  std::vector<int> a{corridor, room_a}, b{corridor, room_b};
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  EXPECT_EQ(joins, (std::set<std::vector<int>>{a, b}));
}

TEST(DetectLayout, DoorCrossedByTheCameraWithoutAnObservedGap) {
  // The map joined the pieces either side of room A's door over the lintel: no gap remains,
  // but the camera walked through it.
  std::vector<MapComponent> map = Apartment();
  map[4] = Wall(5, {0, 4}, {9, 4}, {1, 3}, 2.5, {});
  map[5] = Wall(6, {0, 4}, {9, 4}, {1, 5}, 2.5, {{6.0, 6.9}});
  const Layout layout = DetectLayout(map, kApartmentWalk, Vector3d::UnitZ());
  ASSERT_EQ(layout.rooms.size(), 3u);
  EXPECT_EQ(layout.doors.size(), 2u);
  for (const mapping::Door& d : layout.doors) EXPECT_EQ(d.space_ids.size(), 2u);
}

TEST(DetectLayout, RingOfCorridorsBecomesFourCorridors) {
  const double L = 14.0, W = 10.0, c = 1.7;
  std::vector<MapComponent> map = WallLoop(1, Rect(0, 0, L, W));
  // The inner block: its faces look out into the corridors (clockwise loop).
  const std::vector<Vector2d> block{{c, c}, {c, W - c}, {L - c, W - c}, {L - c, c}};
  for (MapComponent& w : WallLoop(11, block)) map.push_back(w);
  map.push_back(Floor(30, Rect(0, 0, L, W)));
  const double h = c / 2;
  const Layout layout = DetectLayout(
      map, Path({{h, h}, {L - h, h}, {L - h, W - h}, {h, W - h}, {h, h + 0.5}}), Vector3d::UnitZ());
  ASSERT_EQ(layout.rooms.size(), 4u);
  const std::vector<Polygon2d> truth{Rect(0, 0, L, c), Rect(L - c, c, L, W - c),
                                     Rect(0, W - c, L, W), Rect(0, c, c, W - c)};
  for (const Polygon2d& t : truth) {
    double best = 0.0;
    for (const Room& r : layout.rooms) best = std::max(best, IoU(PlanOf(r), t));
    EXPECT_GE(best, 0.5);
  }
  for (const Room& r : layout.rooms) EXPECT_EQ(r.type, SpaceType::kCorridor);
}

TEST(DetectLayout, OpenLayoutHasNoRoom) {
  const std::vector<MapComponent> map{Wall(1, {0, 0}, {5, 0}, {1, 1}),
                                      Wall(2, {0, 0}, {0, 4}, {1, 1}), Floor(10, Rect(0, 0, 5, 4))};
  EXPECT_TRUE(DetectLayout(map, kRoomWalk, Vector3d::UnitZ()).rooms.empty());
  // Without the floor as well.
  EXPECT_TRUE(DetectLayout({map[0], map[1]}, kRoomWalk, Vector3d::UnitZ()).rooms.empty());
}

TEST(DetectLayout, RoomWithAMissingGlassWallIsClosedByTheObservedFloor) {
  std::vector<MapComponent> map = WallLoop(1, Rect(0, 0, 5, 4));
  map.erase(map.begin());  // the y = 0 wall is glass: no depth, no map wall
  map.push_back(Floor(10, Rect(0, 0, 5, 4)));
  const Layout layout = DetectLayout(map, kRoomWalk, Vector3d::UnitZ());
  ASSERT_EQ(layout.rooms.size(), 1u);
  EXPECT_GE(IoU(PlanOf(layout.rooms[0]), Rect(0, 0, 5, 4)), 0.9);
  // Without the floor nothing closes it.
  map.pop_back();
  EXPECT_TRUE(DetectLayout(map, kRoomWalk, Vector3d::UnitZ()).rooms.empty());
}

TEST(DetectLayout, CupboardFrontInsideARoomIsRejected) {
  std::vector<MapComponent> map = WallLoop(1, Rect(0, 0, 5, 4));
  map.push_back(Wall(7, {1.5, 2.2}, {3.2, 2.2}, {2, 1}, 1.9));  // a free-standing cupboard
  map.push_back(Floor(10, Rect(0, 0, 5, 4)));
  const Layout layout =
      DetectLayout(map, Path({{1, 1}, {4, 1}, {4, 3}, {1, 3}, {0.7, 1.5}}), Vector3d::UnitZ());
  ASSERT_EQ(layout.rooms.size(), 1u);
  EXPECT_TRUE(Rejected(layout, 7));
  EXPECT_FALSE(HasWall(layout.rooms[0], 7));
  EXPECT_EQ(layout.rooms[0].wall_ids.size(), 4u);
  EXPECT_GE(IoU(PlanOf(layout.rooms[0]), Rect(0, 0, 5, 4)), 0.9);
}

TEST(DetectLayout, CabinetRunInFrontOfTheBackWallIsRejected) {
  std::vector<MapComponent> map = WallLoop(1, Rect(0, 0, 5, 4));  // wall 3 is the y = 4 wall
  map.push_back(Wall(7, {0, 3.41}, {5, 3.41}, {2, 1}, 0.86));     // lower cabinet fronts
  map.push_back(Floor(10, Rect(0, 0, 5, 4)));
  const Layout layout = DetectLayout(map, kRoomWalk, Vector3d::UnitZ());
  ASSERT_EQ(layout.rooms.size(), 1u);
  EXPECT_TRUE(Rejected(layout, 7));
  EXPECT_FALSE(Rejected(layout, 3));
  EXPECT_TRUE(HasWall(layout.rooms[0], 3));
  EXPECT_FALSE(HasWall(layout.rooms[0], 7));
  EXPECT_GE(IoU(PlanOf(layout.rooms[0]), Rect(0, 0, 5, 4)), 0.9);
}

TEST(DetectLayout, FullHeightWallInFrontOfAnotherIsKept) {
  // The same geometry with a full-height near wall: nothing was seen above it, so it stays.
  std::vector<MapComponent> map = WallLoop(1, Rect(0, 0, 5, 4));
  map.push_back(Wall(7, {0, 3.41}, {5, 3.41}, {2, 1}, 2.5));
  const Layout layout = DetectLayout(map, kRoomWalk, Vector3d::UnitZ());
  EXPECT_FALSE(Rejected(layout, 7));
  ASSERT_EQ(layout.rooms.size(), 1u);
  EXPECT_TRUE(HasWall(layout.rooms[0], 7));
}

TEST(DetectLayout, PlaneFittedAcrossAWallIsRejected) {
  // A 0.9 m piece at 20 deg to the x = 0 wall, half of it behind that wall's face (a per-frame
  // fit across the wall and a door leaf or a shelf standing at it).
  std::vector<MapComponent> map = WallLoop(1, Rect(0, 0, 5, 4));  // wall 4 is the x = 0 wall
  const Vector2d dir(std::sin(20 * M_PI / 180), std::cos(20 * M_PI / 180));
  map.push_back(Wall(7, Vector2d(0, 2) - 0.45 * dir, Vector2d(0, 2) + 0.45 * dir, {1, 2}));
  map.push_back(Floor(10, Rect(0, 0, 5, 4)));
  const Layout layout = DetectLayout(map, kRoomWalk, Vector3d::UnitZ());
  EXPECT_TRUE(Rejected(layout, 7));
  EXPECT_FALSE(Rejected(layout, 4));
  ASSERT_EQ(layout.rooms.size(), 1u);
  EXPECT_EQ(layout.rooms[0].wall_ids.size(), 4u);
  // The same piece standing in front of the wall, touching it, is not rejected by this test.
  map[4] = Wall(7, Vector2d(0.1, 2), Vector2d(0.1, 2) + 0.9 * dir, {1, 2});
  EXPECT_FALSE(Rejected(DetectLayout(map, kRoomWalk, Vector3d::UnitZ()), 7));
}

TEST(DetectLayout, WallsMeetingAtATWithNoisyEndsAreKept) {
  // The wall of the next room ends at the room's x = 5 wall from behind, its outline poking
  // 0.15 m into the room; the room's y = 0 wall pokes 0.2 m past its corner. Neither crosses.
  std::vector<MapComponent> map = WallLoop(1, Rect(0, 0, 5, 4));
  map[0] = Wall(1, {-0.2, 0}, {5, 0}, {2, 1});
  map.push_back(Wall(7, {8, 2}, {4.85, 2}, {6, 3}));
  map.push_back(Floor(10, Rect(0, 0, 5, 4)));
  const Layout layout = DetectLayout(map, kRoomWalk, Vector3d::UnitZ());
  EXPECT_FALSE(Rejected(layout, 7));
  EXPECT_FALSE(Rejected(layout, 1));
  EXPECT_FALSE(Rejected(layout, 4));
}

TEST(DetectLayout, FloorAboveTheMainFloorIsRejected) {
  std::vector<MapComponent> map = WallLoop(1, Rect(0, 0, 5, 4));
  map.push_back(Floor(10, Rect(0, 0, 5, 4)));
  MapComponent shelf_base = Floor(11, Rect(0.05, 1, 0.35, 3));  // 8 cm up, against a wall
  shelf_base.plane_world.d = -0.08;
  MapComponent noisy = Floor(12, Rect(3, 1, 4, 2));  // 2 cm up: the floor itself
  noisy.plane_world.d = -0.02;
  MapComponent upstairs = Floor(13, Rect(1, 1, 4, 3));  // the next storey
  upstairs.plane_world.d = -2.8;
  MapComponent outside = Floor(14, Rect(7, 0, 9, 2));  // a raised floor beyond this floor
  outside.plane_world.d = -0.15;
  for (const MapComponent& f : {shelf_base, noisy, upstairs, outside}) map.push_back(f);
  const Layout layout = DetectLayout(map, kRoomWalk, Vector3d::UnitZ());
  EXPECT_EQ(layout.rejected_floor_ids, std::vector<int>{11});
  ASSERT_EQ(layout.rooms.size(), 1u);
  EXPECT_EQ(layout.rooms[0].floor_id, 10);
  // Without walls the floors are still checked.
  map.erase(map.begin(), map.begin() + 4);
  EXPECT_EQ(DetectLayout(map, kRoomWalk, Vector3d::UnitZ()).rejected_floor_ids,
            std::vector<int>{11});
}

TEST(DetectLayout, UnobservedCornersAreClosed) {
  // Every wall stops 0.5 m short of both corners; no floor to fall back on.
  const std::vector<MapComponent> map{
      Wall(1, {0.5, 0}, {4.5, 0}, {1, 1}), Wall(2, {5, 0.5}, {5, 3.5}, {1, 1}),
      Wall(3, {4.5, 4}, {0.5, 4}, {1, 1}), Wall(4, {0, 3.5}, {0, 0.5}, {1, 1})};
  const Layout layout = DetectLayout(map, kRoomWalk, Vector3d::UnitZ());
  ASSERT_EQ(layout.rooms.size(), 1u);
  EXPECT_GE(IoU(PlanOf(layout.rooms[0]), Rect(0, 0, 5, 4)), 0.9);
  EXPECT_EQ(layout.rooms[0].floor_id, -1);
  EXPECT_NEAR(layout.rooms[0].center_world.z(), 0.0, 1e-9);  // 1.4 m camera minus 1.4 m
}

/// A 5 x 4 m room as `strux map` sees it: no wall top seen above 1.65-2.75 m, the back wall
/// (y = 4) seen only beside a 1.6 m tall cupboard that hides its left part, the left wall ending
/// short of the back corner, the floor seen in two pieces.
std::vector<MapComponent> PartlySeenRoomWithCupboard() {
  return {Wall(1, {0, 0}, {5, 0}, {1, 1}, 2.75),
          Wall(2, {5, 0}, {5, 4}, {1, 1}, 2.75),
          Wall(3, {5, 4}, {1.3, 4}, {1, 1}, 1.65),        // back wall, right of the cupboard only
          Wall(4, {0, 3.75}, {0, 0}, {1, 1}, 2.1),        // left wall, 0.25 m short of the corner
          Wall(7, {1.35, 3.5}, {0.3, 3.5}, {1, 1}, 1.6),  // cupboard front, 0.5 m before it
          Floor(10, {{0, 0}, {1.5, 0}, {0.6, 4}, {0, 4}}),
          Floor(11, {{2.8, 0}, {5, 0}, {5, 4}, {4.2, 4}})};
}

TEST(DetectLayout, PartlySeenRoomWithACupboardAsTallAsTheSeenWall) {
  const std::vector<MapComponent> map = PartlySeenRoomWithCupboard();
  const Layout layout = DetectLayout(map, kRoomWalk, Vector3d::UnitZ());
  // The cupboard front ends no lower than the back wall's seen top, but well below the walls'.
  EXPECT_TRUE(Rejected(layout, 7));
  EXPECT_FALSE(Rejected(layout, 3));
  ASSERT_EQ(layout.rooms.size(), 1u);
  EXPECT_EQ(layout.rooms[0].type, SpaceType::kRoom);
  EXPECT_TRUE(HasWall(layout.rooms[0], 3));
  EXPECT_FALSE(HasWall(layout.rooms[0], 7));
  // The back wall hidden behind the cupboard runs on to the corner.
  EXPECT_GE(IoU(PlanOf(layout.rooms[0]), Rect(0, 0, 5, 4)), 0.9);
}

TEST(DetectLayout, CameraBehindASameFacingWallKeepsIt) {
  // A 1 m wide corridor behind the room's back wall: its far wall faces the same way as the
  // back wall, 1 m behind it. The camera walked in the corridor, so the back wall is no
  // cupboard front even though its top was seen lower than the other walls'.
  std::vector<MapComponent> map = WallLoop(1, Rect(0, 0, 5, 4));
  map[2] = Wall(3, {5, 4}, {0, 4}, {1, 1}, 1.8);
  map.push_back(Wall(7, {5, 5}, {0, 5}, {1, 4.5}, 2.5));  // corridor wall facing -y
  std::vector<Vector3d> walk = kRoomWalk;
  for (const Vector3d& p : Path({{1, 4.5}, {4, 4.5}})) walk.push_back(p);
  const Layout layout = DetectLayout(map, walk, Vector3d::UnitZ());
  EXPECT_FALSE(Rejected(layout, 3));
  // Without the walk in the corridor it is rejected.
  EXPECT_TRUE(Rejected(DetectLayout(map, kRoomWalk, Vector3d::UnitZ()), 3));
}

TEST(DetectLayout, HiddenWallEndsAtACornerCloseOnlyWhenTheOtherWallNearlyReachesIt) {
  // The back wall stops 1.3 m short of the corner; the left wall reaches to 0.25 m of it.
  std::vector<MapComponent> map{Wall(1, {0, 0}, {5, 0}, {1, 1}), Wall(2, {5, 0}, {5, 4}, {1, 1}),
                                Wall(3, {5, 4}, {1.3, 4}, {1, 1}),
                                Wall(4, {0, 3.75}, {0, 0}, {1, 1})};
  Layout layout = DetectLayout(map, kRoomWalk, Vector3d::UnitZ());
  ASSERT_EQ(layout.rooms.size(), 1u);
  EXPECT_GE(IoU(PlanOf(layout.rooms[0]), Rect(0, 0, 5, 4)), 0.9);
  // Left wall 1.3 m short as well: 2.6 m unobserved at the corner, more than a door gap.
  map[3] = Wall(4, {0, 2.7}, {0, 0}, {1, 1});
  EXPECT_TRUE(DetectLayout(map, kRoomWalk, Vector3d::UnitZ()).rooms.empty());
}

/// A living room (0..5 x 0..3.8) whose left wall was never seen and a corridor above it
/// (3.8..5.1) seen from one wall: the partition between them is seen only right of x = 2.6
/// (over its door, whose lintel joins the pieces); the floor, seen through the door, is one
/// convex piece across both.
std::vector<MapComponent> LivingRoomAndCorridorFloorSeenThroughTheDoor() {
  return {Wall(1, {2.4, 0}, {5, 0}, {3, 1}), Wall(2, {5, 0}, {5, 3.8}, {3, 1}),
          Wall(3, {5, 3.8}, {2.6, 3.8}, {3, 1}),  // the living-room face of the partition
          Wall(4, {4.7, 5.1}, {0, 5.1}, {3, 4.5}),
          Floor(10, {{3.0, 0}, {4.9, 0}, {4.9, 4.0}, {4.7, 5.1}, {0, 5.1}, {0.15, 4.6}})};
}

const std::vector<Vector3d> kLivingRoomToCorridorWalk =
    Path({{2.5, 1.7}, {3.0, 1.2}, {3.3, 2.3}, {3.5, 3.3}, {3.45, 4.4}});

TEST(DetectLayout, PartitionSeenInPartSplitsTheFloorSeenThroughItsDoor) {
  RoomConfig config;
  // Off by default: one space over both.
  EXPECT_EQ(DetectLayout(LivingRoomAndCorridorFloorSeenThroughTheDoor(), kLivingRoomToCorridorWalk,
                         Vector3d::UnitZ(), config)
                .rooms.size(),
            1u);
  config.continue_crossed_walls = true;
  const Layout layout = DetectLayout(LivingRoomAndCorridorFloorSeenThroughTheDoor(),
                                     kLivingRoomToCorridorWalk, Vector3d::UnitZ(), config);
  ASSERT_EQ(layout.rooms.size(), 2u);
  const Room* room = nullptr;
  const Room* corridor = nullptr;
  for (const Room& r : layout.rooms) (r.type == SpaceType::kRoom ? room : corridor) = &r;
  ASSERT_NE(room, nullptr);
  ASSERT_NE(corridor, nullptr);
  for (const Vector3d& p : room->polygon_world) EXPECT_LE(p.y(), 3.8 + 0.1);
  for (const Vector3d& p : corridor->polygon_world) EXPECT_GE(p.y(), 3.8 - 0.1);
  EXPECT_TRUE(PointInPolygon(PlanOf(*room), {3.3, 2.3}));
  EXPECT_TRUE(PointInPolygon(PlanOf(*corridor), {3.45, 4.4}));
  EXPECT_TRUE(HasWall(*corridor, 4));
  ASSERT_EQ(layout.doors.size(), 1u);
  EXPECT_EQ(layout.doors[0].space_ids.size(), 2u);
}

TEST(DetectLayout, BlockWhoseWallsAllFaceAwayIsNoSpace) {
  // The inner block of a ring of corridors: its walls face the corridors around it. A camera
  // position over it (a pose drifted onto the block) seeds no space there.
  std::vector<MapComponent> map;
  const std::vector<Vector2d> loop{{0, 0}, {5, 0}, {5, 4}, {0, 4}};
  for (size_t i = 0; i < loop.size(); ++i) {
    const Vector2d a = loop[i], b = loop[(i + 1) % loop.size()];
    const Vector2d d = (b - a).normalized();
    map.push_back(Wall(static_cast<int>(i) + 1, a, b, 0.5 * (a + b) - Vector2d(-d.y(), d.x())));
  }
  EXPECT_TRUE(DetectLayout(map, kRoomWalk, Vector3d::UnitZ()).rooms.empty());
  // Facing in, the same walls bound a room.
  EXPECT_EQ(DetectLayout(WallLoop(1, loop), kRoomWalk, Vector3d::UnitZ()).rooms.size(), 1u);
}

TEST(DetectLayout, AnyUpDirection) {
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(1.2, Vector3d(1, 2, 0.5).normalized()).toRotationMatrix();
  std::vector<MapComponent> map = WallLoop(1, Rect(0, 0, 5, 4));
  map.push_back(Floor(10, Rect(0, 0, 5, 4)));
  for (MapComponent& c : map) {
    c.plane_world.normal = R * c.plane_world.normal;  // a rotation about the origin keeps d
    c.basis.origin_world = R * c.basis.origin_world;
    c.basis.axis_u = R * c.basis.axis_u;
    c.basis.axis_v = R * c.basis.axis_v;
  }
  std::vector<Vector3d> path;
  for (const Vector3d& p : kRoomWalk) path.push_back(R * p);
  const Layout layout = DetectLayout(map, path, R * Vector3d::UnitZ());
  ASSERT_EQ(layout.rooms.size(), 1u);
  const Room& room = layout.rooms[0];
  Polygon2d plan;
  for (const Vector3d& p : room.polygon_world) {
    const Vector3d q = R.transpose() * p;
    EXPECT_NEAR(q.z(), 0.0, 1e-9);
    plan.emplace_back(q.x(), q.y());
  }
  EXPECT_EQ(plan.size(), 4u);
  EXPECT_GE(IoU(plan, Rect(0, 0, 5, 4)), 0.9);
  EXPECT_EQ(room.wall_ids.size(), 4u);
  EXPECT_EQ(room.floor_id, 10);
  EXPECT_GT(SignedArea(plan), 0.0);  // counter-clockwise about up
}

TEST(DetectLayout, ThreeRoomApartmentIsFast) {
  std::vector<MapComponent> map = Apartment();
  const auto t0 = std::chrono::steady_clock::now();
  const int runs = 5;
  for (int k = 0; k < runs; ++k) {
    ASSERT_EQ(DetectLayout(map, kApartmentWalk, Vector3d::UnitZ()).rooms.size(), 3u);
  }
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() /
      runs;
  RecordProperty("detect_layout_ms", std::to_string(ms));
  EXPECT_LT(ms, 100.0);  // loose: shared CI machines; ~20 ms is the target on one core
}

TEST(RoomConfig, DefaultsAreValidAndBadFieldsAreNamed) {
  EXPECT_NO_THROW(RoomConfig{}.Validate());
  RoomConfig c;
  c.cell_m = 0.0;
  try {
    c.Validate();
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cell_m"), std::string::npos);
  }
  c = RoomConfig{};
  c.door_max_width_m = 0.5 * c.door_min_width_m;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  c = RoomConfig{};
  c.corridor_max_width_m = 0.5;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  EXPECT_THROW(DetectLayout({}, {}, Vector3d::UnitZ(), c), std::invalid_argument);
}

struct CountingVisitor {
  std::set<std::string> names;
  int doubles = 0, ints = 0, bools = 0;
  void operator()(const char* name, bool& v) {
    names.insert(name);
    ++bools;
    v = v || false;
  }
  void operator()(const char* name, double& v) {
    names.insert(name);
    ++doubles;
    v += 0.0;
  }
  void operator()(const char* name, int& v) {
    names.insert(name);
    ++ints;
    v += 0;
  }
};

TEST(RoomConfig, VisitFieldsVisitsEveryFieldOnce) {
  RoomConfig c;
  CountingVisitor v;
  RoomConfig::VisitFields(c, v);
  EXPECT_EQ(v.names.size(), static_cast<size_t>(v.doubles + v.ints + v.bools));
  // Every field of the struct: doubles, one int and one bool (sharing 8 bytes), nothing else.
  EXPECT_EQ(sizeof(RoomConfig), v.doubles * sizeof(double) + sizeof(double));
  EXPECT_EQ(v.ints, 1);
  EXPECT_EQ(v.bools, 1);
  EXPECT_TRUE(v.names.count("cell_m"));
  EXPECT_TRUE(v.names.count("door_dedupe_m"));
  // Writes through the visitor reach the fields.
  struct Setter {
    void operator()(const char* name, double& v) {
      if (std::string(name) == "corner_reach_m") v = 0.42;
    }
    void operator()(const char*, int&) {}
    void operator()(const char*, bool&) {}
  } set;
  RoomConfig::VisitFields(c, set);
  EXPECT_DOUBLE_EQ(c.corner_reach_m, 0.42);
}

}  // namespace
}  // namespace strux::rooms
