// The layered scene graph: node names, filtering, storeys, edges, outlines, triangulation.
#include "strux/scene_graph/scene_graph.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/scene_graph/fixture.hpp"

namespace strux::scene_graph {
namespace {

using semantics::SemanticClass;
using strux::testing::TwoSpacesMap;

int CountEdges(const SceneGraph& g, EdgeType type) {
  return static_cast<int>(
      std::count_if(g.edges.begin(), g.edges.end(), [&](const Edge& e) { return e.type == type; }));
}

bool HasEdge(const SceneGraph& g, const std::string& s, const std::string& t, EdgeType type) {
  return std::any_of(g.edges.begin(), g.edges.end(), [&](const Edge& e) {
    return e.source == s && e.target == t && e.type == type;
  });
}

double TriangleArea(const Polygon2d& p, const std::array<int, 3>& t) {
  return SignedArea(
      {p[static_cast<size_t>(t[0])], p[static_cast<size_t>(t[1])], p[static_cast<size_t>(t[2])]});
}

TEST(SceneGraphNames, EnumsRoundTrip) {
  for (const auto& [value, name] : EnumNames<NodeKind>::kTable) {
    EXPECT_EQ(ToString(value), name);
    EXPECT_EQ(FromString<NodeKind>(name), value);
  }
  for (const auto& [value, name] : EnumNames<EdgeType>::kTable) {
    EXPECT_EQ(ToString(value), name);
    EXPECT_EQ(FromString<EdgeType>(name), value);
  }
  EXPECT_EQ(ToString(EdgeType::kAdjacentTo), "adjacent_to");
  EXPECT_EQ(ToString(EdgeType::kObservedIn), "observed_in");
  EXPECT_THROW(FromString<EdgeType>("touches"), std::invalid_argument);
}

TEST(SceneGraphNames, NodeNamesRoundTrip) {
  EXPECT_EQ(NodeName(NodeKind::kComponent, 3), "component:3");
  EXPECT_EQ(NodeName(NodeKind::kStorey, 0), "storey:0");
  for (const auto& [kind, name] : EnumNames<NodeKind>::kTable) {
    for (const int id : {0, 7, 123456, -2}) {
      const auto ref = ParseNodeName(NodeName(kind, id));
      ASSERT_TRUE(ref.has_value()) << name << id;
      EXPECT_EQ(ref->kind, kind);
      EXPECT_EQ(ref->id, id);
    }
  }
  for (const std::string bad :
       {"", "room", "room:", ":3", "rooms:3", "room:3a", "room:-", "room:99999999999", "room: 3"}) {
    EXPECT_FALSE(ParseNodeName(bad).has_value()) << bad;
  }
}

TEST(SceneGraphNames, LayersStackBottomUp) {
  EXPECT_LT(LayerOf(NodeKind::kKeyframe), LayerOf(NodeKind::kComponent));
  EXPECT_LT(LayerOf(NodeKind::kComponent), LayerOf(NodeKind::kRoom));
  EXPECT_EQ(LayerOf(NodeKind::kRoom), LayerOf(NodeKind::kDoor));
  EXPECT_LT(LayerOf(NodeKind::kRoom), LayerOf(NodeKind::kStorey));
}

TEST(BuildSceneGraph, KeepsOnlyReliableComponentsSortedById) {
  const SceneGraph g = TwoSpacesMap().Build();
  std::vector<int> ids;
  for (const auto& c : g.components) ids.push_back(c.id);
  EXPECT_EQ(ids, (std::vector<int>{1, 2, 3, 4, 5, 10, 11, 12}));         // 6 invalid, 7 rejected
  EXPECT_EQ(g.components[0].keyframes, (std::vector<int>{0, 1, 2, 5}));  // unique, in range
  // References to dropped components vanish from the spaces.
  EXPECT_EQ(g.rooms[1].wall_ids, (std::vector<int>{1, 3, 4, 5}));
  EXPECT_EQ(g.rooms[0].floor_id, 10);
  const GraphCounts n = CountNodes(g);
  EXPECT_EQ(n.keyframe, 6);
  EXPECT_EQ(n.component, 8);
  EXPECT_EQ(n.room, 2);
  EXPECT_EQ(n.door, 2);
  EXPECT_EQ(n.storey, 2);
  EXPECT_EQ(n.edge, static_cast<int>(g.edges.size()));
}

TEST(BuildSceneGraph, StoreysClusterFloorHeights) {
  const SceneGraph g = TwoSpacesMap().Build();
  ASSERT_EQ(g.storeys.size(), 2u);
  // The 0.3 m step joins the main floor; the mezzanine 2.9 m above it is a storey of its own.
  EXPECT_EQ(g.storeys[0].id, 0);
  EXPECT_EQ(g.storeys[0].floor_ids, (std::vector<int>{10, 11}));
  EXPECT_EQ(g.storeys[0].room_ids, (std::vector<int>{0, 1}));
  EXPECT_NEAR(g.storeys[0].height_m, (20 * 0.0 + 2 * 0.3) / 22.0, 1e-12);  // by observations
  EXPECT_EQ(g.storeys[1].floor_ids, (std::vector<int>{12}));
  EXPECT_TRUE(g.storeys[1].room_ids.empty());
  EXPECT_NEAR(g.storeys[1].height_m, 3.2, 1e-12);
}

TEST(BuildSceneGraph, EdgesOfEveryLayer) {
  const SceneGraph g = TwoSpacesMap().Build();
  // observed_in: one per (component, keyframe) pair kept.
  int observed = 0;
  for (const auto& c : g.components) observed += static_cast<int>(c.keyframes.size());
  EXPECT_EQ(CountEdges(g, EdgeType::kObservedIn), observed);
  EXPECT_TRUE(HasEdge(g, "component:1", "keyframe:5", EdgeType::kObservedIn));
  EXPECT_FALSE(HasEdge(g, "component:7", "keyframe:4", EdgeType::kObservedIn));
  // bounds: walls and floor of each space.
  EXPECT_EQ(CountEdges(g, EdgeType::kBounds), 5 + 5);
  EXPECT_TRUE(HasEdge(g, "component:5", "room:0", EdgeType::kBounds));
  EXPECT_TRUE(HasEdge(g, "component:10", "room:1", EdgeType::kBounds));
  // adjacent_to: only the door that joins two spaces, and the edge names it.
  ASSERT_EQ(CountEdges(g, EdgeType::kAdjacentTo), 1);
  const auto adj = std::find_if(g.edges.begin(), g.edges.end(),
                                [](const Edge& e) { return e.type == EdgeType::kAdjacentTo; });
  EXPECT_EQ(adj->source, "room:0");
  EXPECT_EQ(adj->target, "room:1");
  EXPECT_EQ(adj->door_id, 0);
  // contains: storey -> spaces, space -> keyframes inside it (keyframe 5 is outside).
  EXPECT_TRUE(HasEdge(g, "storey:0", "room:0", EdgeType::kContains));
  EXPECT_TRUE(HasEdge(g, "storey:0", "room:1", EdgeType::kContains));
  for (const int k : {0, 1, 2}) {
    EXPECT_TRUE(HasEdge(g, "room:0", "keyframe:" + std::to_string(k), EdgeType::kContains));
  }
  for (const int k : {3, 4}) {
    EXPECT_TRUE(HasEdge(g, "room:1", "keyframe:" + std::to_string(k), EdgeType::kContains));
  }
  EXPECT_EQ(CountEdges(g, EdgeType::kContains), 2 + 5);
  // Every edge joins two nodes of the graph, and none is repeated.
  std::set<std::string> nodes;
  for (size_t k = 0; k < g.keyframes.size(); ++k) {
    nodes.insert(NodeName(NodeKind::kKeyframe, static_cast<int>(k)));
  }
  for (const auto& c : g.components) nodes.insert(NodeName(NodeKind::kComponent, c.id));
  for (const auto& r : g.rooms) nodes.insert(NodeName(NodeKind::kRoom, r.id));
  for (const auto& s : g.storeys) nodes.insert(NodeName(NodeKind::kStorey, s.id));
  std::set<std::string> seen;
  for (const auto& e : g.edges) {
    EXPECT_TRUE(nodes.count(e.source)) << e.source;
    EXPECT_TRUE(nodes.count(e.target)) << e.target;
    EXPECT_TRUE(seen.insert(e.source + ">" + e.target + ":" + ToString(e.type)).second);
  }
}

TEST(BuildSceneGraph, NoKeyframeContainmentWhenDisabled) {
  const auto m = TwoSpacesMap();
  SceneGraphConfig config;
  config.keyframe_max_height_m = 0.0;
  const SceneGraph g = BuildSceneGraph(m.components, m.layout, m.keyframes, m.up_world, config);
  EXPECT_EQ(CountEdges(g, EdgeType::kContains), 2);
}

TEST(BuildSceneGraph, EmptyMapGivesAnEmptyGraph) {
  const SceneGraph g = BuildSceneGraph({}, {}, {}, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(CountNodes(g), GraphCounts{});
  EXPECT_TRUE(g.edges.empty());
  EXPECT_EQ(g.up_world, Eigen::Vector3d::UnitZ());
}

TEST(BuildSceneGraph, FloorlessSpacesMakeTheirOwnStoreysAlongAnyUp) {
  // Up is -y (a camera-style world frame), given unnormalized; two spaces without floors at
  // heights 0 and 3 m along up.
  mapping::Layout layout;
  for (int i = 0; i < 2; ++i) {
    mapping::Room r;
    r.id = 5 + i;
    const double y = -3.0 * i;
    r.polygon_world = {{0, y, 0}, {2, y, 0}, {2, y, 2}, {0, y, 2}};
    r.center_world = {1, y, 1};
    r.floor_id = 42;  // not a component of the map: dropped
    layout.rooms.push_back(r);
  }
  const SceneGraph g = BuildSceneGraph({}, layout, {}, Eigen::Vector3d(0, -2, 0));
  EXPECT_EQ(g.up_world, Eigen::Vector3d(0, -1, 0));
  ASSERT_EQ(g.storeys.size(), 2u);
  EXPECT_EQ(g.storeys[0].room_ids, (std::vector<int>{5}));
  EXPECT_EQ(g.storeys[1].room_ids, (std::vector<int>{6}));
  EXPECT_NEAR(g.storeys[1].height_m, 3.0, 1e-12);
  EXPECT_EQ(g.rooms[0].floor_id, -1);
  EXPECT_TRUE(HasEdge(g, "storey:1", "room:6", EdgeType::kContains));
}

TEST(BuildSceneGraph, RejectsBadArguments) {
  EXPECT_THROW(BuildSceneGraph({}, {}, {}, Eigen::Vector3d::Zero()), std::invalid_argument);
  SceneGraphConfig config;
  config.storey_gap_m = 0.0;
  EXPECT_THROW(config.Validate(), std::invalid_argument);
  EXPECT_THROW(BuildSceneGraph({}, {}, {}, Eigen::Vector3d::UnitZ(), config),
               std::invalid_argument);
  config = {};
  config.keyframe_max_height_m = -1.0;
  EXPECT_THROW(config.Validate(), std::invalid_argument);
}

TEST(ComponentGeometry, OutlineIsTheHullOfAllSegmentsInTheWorld) {
  const auto m = TwoSpacesMap();
  const auto& partition = *std::find_if(m.components.begin(), m.components.end(),
                                        [](const auto& c) { return c.id == 5; });
  const auto outline = ComponentOutlineWorld(partition);
  ASSERT_EQ(outline.size(), 4u);  // spans the door gap: y 0..3, z 0..2.5
  for (const auto& p : outline) {
    EXPECT_NEAR(partition.plane_world.SignedDistance(p), 0.0, 1e-12);
    EXPECT_DOUBLE_EQ(p.x(), 4.0);
  }
  EXPECT_TRUE(std::any_of(outline.begin(), outline.end(),
                          [](const auto& p) { return p.isApprox(Eigen::Vector3d(4, 3, 2.5)); }));
  const auto segs = SegmentPolygonsWorld(partition);
  ASSERT_EQ(segs.size(), 2u);
  EXPECT_TRUE(segs[1][0].isApprox(Eigen::Vector3d(4, 2, 0)));
  EXPECT_TRUE(VertexCentroid(outline).isApprox(Eigen::Vector3d(4, 1.5, 1.25)));
  EXPECT_TRUE(ComponentCentroidWorld(partition).isApprox(Eigen::Vector3d(4, 1.5, 1.25)));
  mapping::MapComponent bare;
  bare.plane_world = {Eigen::Vector3d::UnitZ(), -2.0};
  EXPECT_TRUE(ComponentOutlineWorld(bare).empty());
  EXPECT_TRUE(ComponentCentroidWorld(bare).isApprox(Eigen::Vector3d(0, 0, 2)));
  // The area centroid, not the vertex mean: a triangle with many vertices along one side.
  mapping::MapComponent tri = partition;
  tri.segments = {{{{0, 0}, {1, 0}, {2, 0}, {3, 0}, {0, 3}}, 1}};
  EXPECT_TRUE(ComponentCentroidWorld(tri).isApprox(Eigen::Vector3d(4, 1, 1)));
}

TEST(Triangulation, CoversConvexAndNonConvexPolygonsOfEitherWinding) {
  const Polygon2d square = {{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  const Polygon2d ell = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};  // area 3
  for (Polygon2d poly : {square, ell}) {
    for (int flip = 0; flip < 2; ++flip) {
      if (flip) std::reverse(poly.begin(), poly.end());
      const auto tris = TriangulatePolygon(poly);
      EXPECT_EQ(tris.size(), poly.size() - 2);
      double area = 0.0;
      for (const auto& t : tris) {
        const double a = TriangleArea(poly, t);
        EXPECT_GT(a, 0.0);  // counter-clockwise, not degenerate
        area += a;
      }
      EXPECT_NEAR(area, Area(poly), 1e-12);
    }
  }
  EXPECT_TRUE(TriangulatePolygon({{0, 0}, {1, 0}}).empty());
}

TEST(ClassColors, WallsAndFloorsDiffer) {
  EXPECT_EQ(ClassColor(SemanticClass::kWall), (Rgb{80, 130, 200}));
  EXPECT_EQ(ClassColor(SemanticClass::kFloor), (Rgb{210, 170, 100}));
  EXPECT_FALSE(ClassColor(SemanticClass::kWall) == ClassColor(SemanticClass::kNone));
}

}  // namespace
}  // namespace strux::scene_graph
