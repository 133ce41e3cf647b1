#include "strux/scene_graph/scene_graph.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>

namespace strux::scene_graph {
namespace {

using mapping::MapComponent;
using semantics::SemanticClass;

/// Two unit vectors that, with `up`, form a right-handed orthonormal frame: the horizontal
/// plane onto which room outlines and camera positions are projected.
std::pair<Eigen::Vector3d, Eigen::Vector3d> HorizontalAxes(const Eigen::Vector3d& up) {
  // Start from the world axis least aligned with up so that the cross product is well defined.
  Eigen::Vector3d seed = Eigen::Vector3d::UnitX();
  if (std::abs(up.x()) > std::abs(up.y())) seed = Eigen::Vector3d::UnitY();
  if (std::min(std::abs(up.x()), std::abs(up.y())) > std::abs(up.z())) {
    seed = Eigen::Vector3d::UnitZ();
  }
  const Eigen::Vector3d e1 = up.cross(seed).normalized();
  return {e1, up.cross(e1)};
}

/// Height of a floor component along up: its outline centroid (a floor without segments still
/// has a plane: then its point closest to the origin).
double FloorHeight(const MapComponent& c, const Eigen::Vector3d& up) {
  return up.dot(ComponentCentroidWorld(c));
}

/// Height of a space's floor along up (its outline points lie on the floor).
double SpaceHeight(const mapping::Room& r, const Eigen::Vector3d& up) {
  if (!r.polygon_world.empty()) return up.dot(VertexCentroid(r.polygon_world));
  return up.dot(r.center_world);
}

/// Something with a height that decides a storey: a floor component or a floorless space.
struct HeightItem {
  double height_m = 0.0;
  double weight = 1.0;
  bool is_floor = false;
  int id = 0;
};

void BuildStoreys(SceneGraph& g, const SceneGraphConfig& config) {
  std::vector<HeightItem> items;
  std::set<int> floor_ids;
  for (const auto& c : g.components) {
    if (c.label != SemanticClass::kFloor) continue;
    floor_ids.insert(c.id);
    items.push_back(
        {FloorHeight(c, g.up_world), std::max(1.0, double(c.observations)), true, c.id});
  }
  for (const auto& r : g.rooms) {
    if (r.floor_id >= 0 && floor_ids.count(r.floor_id)) continue;
    items.push_back({SpaceHeight(r, g.up_world), 1.0, false, r.id});
  }
  std::sort(items.begin(), items.end(), [](const HeightItem& a, const HeightItem& b) {
    return a.height_m < b.height_m || (a.height_m == b.height_m && a.id < b.id);
  });
  // Single linkage along one axis: a new storey starts wherever the sorted heights jump.
  std::map<int, int> storey_of_floor;
  for (size_t i = 0; i < items.size(); ++i) {
    if (i == 0 || items[i].height_m - items[i - 1].height_m >= config.storey_gap_m) {
      Storey s;
      s.id = static_cast<int>(g.storeys.size());
      g.storeys.push_back(s);
    }
    Storey& s = g.storeys.back();
    if (items[i].is_floor) {
      s.floor_ids.push_back(items[i].id);
      storey_of_floor[items[i].id] = s.id;
    } else {
      s.room_ids.push_back(items[i].id);
    }
  }
  // Height: floors decide it (weighted by evidence); floorless spaces only when alone.
  for (auto& s : g.storeys) {
    double sum = 0.0, weight = 0.0, room_sum = 0.0;
    int rooms = 0;
    for (const auto& it : items) {
      const bool mine = it.is_floor ? std::count(s.floor_ids.begin(), s.floor_ids.end(), it.id)
                                    : std::count(s.room_ids.begin(), s.room_ids.end(), it.id);
      if (!mine) continue;
      if (it.is_floor) {
        sum += it.weight * it.height_m;
        weight += it.weight;
      } else {
        room_sum += it.height_m;
        ++rooms;
      }
    }
    s.height_m = weight > 0.0 ? sum / weight : (rooms > 0 ? room_sum / rooms : 0.0);
  }
  for (const auto& r : g.rooms) {
    const auto it = storey_of_floor.find(r.floor_id);
    if (r.floor_id >= 0 && it != storey_of_floor.end()) {
      g.storeys[static_cast<size_t>(it->second)].room_ids.push_back(r.id);
    }
  }
  for (auto& s : g.storeys) {
    std::sort(s.floor_ids.begin(), s.floor_ids.end());
    std::sort(s.room_ids.begin(), s.room_ids.end());
  }
}

void AddKeyframeContainment(SceneGraph& g, const SceneGraphConfig& config) {
  if (config.keyframe_max_height_m <= 0.0) return;
  const auto [e1, e2] = HorizontalAxes(g.up_world);
  // Init-captures: clang before C++20 cannot capture structured bindings.
  const auto flat = [&a = e1, &b = e2](const Eigen::Vector3d& p) {
    return Eigen::Vector2d(a.dot(p), b.dot(p));
  };
  std::vector<Polygon2d> outlines;
  std::vector<double> heights;
  for (const auto& r : g.rooms) {
    Polygon2d poly;
    for (const auto& p : r.polygon_world) poly.push_back(flat(p));
    outlines.push_back(std::move(poly));
    heights.push_back(SpaceHeight(r, g.up_world));
  }
  // One space per keyframe (the first that holds it): spaces do not overlap in a valid layout.
  std::vector<std::vector<int>> keyframes_of(g.rooms.size());
  for (size_t k = 0; k < g.keyframes.size(); ++k) {
    const Eigen::Vector3d c = g.keyframes[k].T_world_camera.translation();
    for (size_t r = 0; r < g.rooms.size(); ++r) {
      const double above = g.up_world.dot(c) - heights[r];
      if (outlines[r].size() < 3 || above < 0.0 || above > config.keyframe_max_height_m) continue;
      if (!PointInPolygon(outlines[r], flat(c))) continue;
      keyframes_of[r].push_back(static_cast<int>(k));
      break;
    }
  }
  for (size_t r = 0; r < g.rooms.size(); ++r) {
    for (const int k : keyframes_of[r]) {
      g.edges.push_back({NodeName(NodeKind::kRoom, g.rooms[r].id), NodeName(NodeKind::kKeyframe, k),
                         EdgeType::kContains, -1});
    }
  }
}

}  // namespace

std::string NodeName(NodeKind kind, int id) { return ToString(kind) + ":" + std::to_string(id); }

std::optional<NodeRef> ParseNodeName(const std::string& name) {
  const size_t colon = name.find(':');
  if (colon == std::string::npos || colon + 1 >= name.size()) return std::nullopt;
  NodeRef ref;
  try {
    ref.kind = FromString<NodeKind>(name.substr(0, colon));
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
  const std::string digits = name.substr(colon + 1);
  const size_t start = digits[0] == '-' ? 1 : 0;
  if (start >= digits.size() || digits.size() > 10) return std::nullopt;
  for (size_t i = start; i < digits.size(); ++i) {
    if (digits[i] < '0' || digits[i] > '9') return std::nullopt;
  }
  const long long v = std::stoll(digits);
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
    return std::nullopt;
  }
  ref.id = static_cast<int>(v);
  return ref;
}

int LayerOf(NodeKind kind) {
  switch (kind) {
    case NodeKind::kKeyframe:
      return 0;
    case NodeKind::kComponent:
      return 1;
    case NodeKind::kRoom:
    case NodeKind::kDoor:
      return 2;
    case NodeKind::kStorey:
      return 3;
  }
  return 0;
}

void SceneGraphConfig::Validate() const {
  if (!(storey_gap_m > 0.0)) throw std::invalid_argument("scene_graph.storey_gap_m must be > 0");
  if (!(keyframe_max_height_m >= 0.0)) {
    throw std::invalid_argument("scene_graph.keyframe_max_height_m must be >= 0");
  }
}

namespace {

/// Step 1: the reliable wall and floor components, not rejected by the layout, ascending ids,
/// with their keyframe indices kept in range, sorted and unique.
void KeepReliableComponents(std::vector<MapComponent> components, const mapping::Layout& layout,
                            SceneGraph& g) {
  std::set<int> rejected(layout.rejected_wall_ids.begin(), layout.rejected_wall_ids.end());
  rejected.insert(layout.rejected_floor_ids.begin(), layout.rejected_floor_ids.end());
  for (auto& c : components) {
    const bool building = c.label == SemanticClass::kWall || c.label == SemanticClass::kFloor;
    if (!c.valid || !building || rejected.count(c.id)) continue;
    std::vector<int> kfs;
    for (const int k : c.keyframes) {
      if (k >= 0 && static_cast<size_t>(k) < g.keyframes.size()) kfs.push_back(k);
    }
    std::sort(kfs.begin(), kfs.end());
    kfs.erase(std::unique(kfs.begin(), kfs.end()), kfs.end());
    c.keyframes = std::move(kfs);
    g.components.push_back(std::move(c));
  }
  std::stable_sort(g.components.begin(), g.components.end(),
                   [](const MapComponent& a, const MapComponent& b) { return a.id < b.id; });
}

/// Step 2: the rooms and doors of `layout`, their references to components and spaces that are
/// not in the graph dropped.
void AddSpaces(mapping::Layout layout, SceneGraph& g) {
  std::map<int, SemanticClass> label_of;
  for (const auto& c : g.components) label_of[c.id] = c.label;
  const auto is = [&](int id, SemanticClass label) {
    const auto it = label_of.find(id);
    return it != label_of.end() && it->second == label;
  };

  g.rooms = std::move(layout.rooms);
  std::set<int> room_ids;
  for (auto& r : g.rooms) {
    std::vector<int> walls;
    for (const int w : r.wall_ids) {
      if (is(w, SemanticClass::kWall) && std::find(walls.begin(), walls.end(), w) == walls.end()) {
        walls.push_back(w);
      }
    }
    r.wall_ids = std::move(walls);
    if (!is(r.floor_id, SemanticClass::kFloor)) r.floor_id = -1;
    room_ids.insert(r.id);
  }
  g.doors = std::move(layout.doors);
  for (auto& d : g.doors) {
    if (!is(d.wall_id, SemanticClass::kWall)) d.wall_id = -1;
    std::vector<int> spaces;
    for (const int s : d.space_ids) {
      if (room_ids.count(s) && std::find(spaces.begin(), spaces.end(), s) == spaces.end()) {
        spaces.push_back(s);
      }
    }
    d.space_ids = std::move(spaces);
  }
}

/// Step 4: observed_in, bounds, adjacent_to and storey contains edges, bottom-up, each group in
/// the order of its source list (deterministic output).
void AddLayerEdges(SceneGraph& g) {
  for (const auto& c : g.components) {
    for (const int k : c.keyframes) {
      g.edges.push_back({NodeName(NodeKind::kComponent, c.id), NodeName(NodeKind::kKeyframe, k),
                         EdgeType::kObservedIn, -1});
    }
  }
  for (const auto& r : g.rooms) {
    for (const int w : r.wall_ids) {
      g.edges.push_back({NodeName(NodeKind::kComponent, w), NodeName(NodeKind::kRoom, r.id),
                         EdgeType::kBounds, -1});
    }
    if (r.floor_id >= 0) {
      g.edges.push_back({NodeName(NodeKind::kComponent, r.floor_id),
                         NodeName(NodeKind::kRoom, r.id), EdgeType::kBounds, -1});
    }
  }
  for (const auto& d : g.doors) {
    if (d.space_ids.size() < 2) continue;
    g.edges.push_back({NodeName(NodeKind::kRoom, d.space_ids[0]),
                       NodeName(NodeKind::kRoom, d.space_ids[1]), EdgeType::kAdjacentTo, d.id});
  }
  for (const auto& s : g.storeys) {
    for (const int r : s.room_ids) {
      g.edges.push_back({NodeName(NodeKind::kStorey, s.id), NodeName(NodeKind::kRoom, r),
                         EdgeType::kContains, -1});
    }
  }
}

}  // namespace

SceneGraph BuildSceneGraph(std::vector<mapping::MapComponent> components, mapping::Layout layout,
                           std::vector<mapping::Keyframe> keyframes,
                           const Eigen::Vector3d& up_world, const SceneGraphConfig& config) {
  config.Validate();
  if (!(up_world.norm() > 0.0)) throw std::invalid_argument("BuildSceneGraph: zero up_world");
  SceneGraph g;
  g.up_world = up_world.normalized();
  g.keyframes = std::move(keyframes);
  KeepReliableComponents(std::move(components), layout, g);
  AddSpaces(std::move(layout), g);
  BuildStoreys(g, config);  // step 3
  AddLayerEdges(g);
  AddKeyframeContainment(g, config);
  return g;
}

GraphCounts CountNodes(const SceneGraph& g) {
  GraphCounts n;
  n.keyframe = static_cast<int>(g.keyframes.size());
  n.component = static_cast<int>(g.components.size());
  n.room = static_cast<int>(g.rooms.size());
  n.door = static_cast<int>(g.doors.size());
  n.storey = static_cast<int>(g.storeys.size());
  n.edge = static_cast<int>(g.edges.size());
  return n;
}

std::vector<Eigen::Vector3d> PlaneToWorld(const mapping::PlaneBasis& basis, const Polygon2d& poly) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(poly.size());
  for (const auto& st : poly) {
    out.push_back(basis.origin_world + st.x() * basis.axis_u + st.y() * basis.axis_v);
  }
  return out;
}

std::vector<Eigen::Vector3d> ComponentOutlineWorld(const mapping::MapComponent& c) {
  Polygon2d all;
  for (const auto& s : c.segments)
    all.insert(all.end(), s.polygon_plane.begin(), s.polygon_plane.end());
  if (all.empty()) return {};
  return PlaneToWorld(c.basis, ConvexHull(std::move(all)));
}

Eigen::Vector3d ComponentCentroidWorld(const mapping::MapComponent& c) {
  Polygon2d all;
  for (const auto& s : c.segments) {
    all.insert(all.end(), s.polygon_plane.begin(), s.polygon_plane.end());
  }
  if (all.empty()) return -c.plane_world.d * c.plane_world.normal;
  const Polygon2d hull = ConvexHull(std::move(all));
  const double area = SignedArea(hull);
  Eigen::Vector2d st = Eigen::Vector2d::Zero();
  if (std::abs(area) > 1e-12) {
    // Centroid of a simple polygon: sum over edges of (p_i + p_j) * cross(p_i, p_j) / (6 A).
    for (size_t i = 0, j = hull.size() - 1; i < hull.size(); j = i++) {
      const double cross = hull[j].x() * hull[i].y() - hull[i].x() * hull[j].y();
      st += (hull[j] + hull[i]) * cross;
    }
    st /= 6.0 * area;
  } else {
    for (const auto& p : hull) st += p;
    st /= static_cast<double>(hull.size());
  }
  return PlaneToWorld(c.basis, {st}).front();
}

std::vector<std::vector<Eigen::Vector3d>> SegmentPolygonsWorld(const mapping::MapComponent& c) {
  std::vector<std::vector<Eigen::Vector3d>> out;
  out.reserve(c.segments.size());
  for (const auto& s : c.segments) out.push_back(PlaneToWorld(c.basis, s.polygon_plane));
  return out;
}

Eigen::Vector3d VertexCentroid(const std::vector<Eigen::Vector3d>& polygon) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& p : polygon) sum += p;
  return polygon.empty() ? sum : Eigen::Vector3d(sum / static_cast<double>(polygon.size()));
}

std::vector<std::array<int, 3>> TriangulatePolygon(const Polygon2d& polygon) {
  const int n = static_cast<int>(polygon.size());
  std::vector<std::array<int, 3>> tris;
  if (n < 3) return tris;
  // Work counter-clockwise so that a convex (ear) corner has a positive cross product.
  std::vector<int> idx(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) idx[static_cast<size_t>(i)] = i;
  if (SignedArea(polygon) < 0.0) std::reverse(idx.begin(), idx.end());
  const auto cross = [&](int o, int a, int b) {
    const Eigen::Vector2d& po = polygon[static_cast<size_t>(o)];
    const Eigen::Vector2d& pa = polygon[static_cast<size_t>(a)];
    const Eigen::Vector2d& pb = polygon[static_cast<size_t>(b)];
    return (pa.x() - po.x()) * (pb.y() - po.y()) - (pa.y() - po.y()) * (pb.x() - po.x());
  };
  const auto inside = [&](int p, int a, int b, int c) {
    // Strictly inside or on the triangle a, b, c (counter-clockwise).
    return cross(a, b, p) >= 0.0 && cross(b, c, p) >= 0.0 && cross(c, a, p) >= 0.0;
  };
  while (idx.size() > 3) {
    const size_t m = idx.size();
    bool clipped = false;
    for (size_t i = 0; i < m && !clipped; ++i) {
      const int a = idx[(i + m - 1) % m], b = idx[i], c = idx[(i + 1) % m];
      if (cross(a, b, c) <= 0.0) continue;  // reflex or degenerate corner
      bool empty = true;
      for (size_t j = 0; j < m && empty; ++j) {
        const int p = idx[j];
        if (p == a || p == b || p == c) continue;
        if (polygon[static_cast<size_t>(p)] == polygon[static_cast<size_t>(a)] ||
            polygon[static_cast<size_t>(p)] == polygon[static_cast<size_t>(b)] ||
            polygon[static_cast<size_t>(p)] == polygon[static_cast<size_t>(c)]) {
          continue;  // repeated vertices do not block an ear
        }
        empty = !inside(p, a, b, c);
      }
      if (!empty) continue;
      tris.push_back({a, b, c});
      idx.erase(idx.begin() + static_cast<long>(i));
      clipped = true;
    }
    if (!clipped) {
      // No ear left: collinear leftovers or a self-intersecting outline. A fan over what is
      // left still covers the area of a polygon that is only degenerate, never loops forever.
      for (size_t i = 1; i + 1 < idx.size(); ++i) tris.push_back({idx[0], idx[i], idx[i + 1]});
      return tris;
    }
  }
  if (cross(idx[0], idx[1], idx[2]) != 0.0) tris.push_back({idx[0], idx[1], idx[2]});
  return tris;
}

Rgb ClassColor(semantics::SemanticClass label) {
  switch (label) {
    case SemanticClass::kWall:
      return {80, 130, 200};
    case SemanticClass::kFloor:
      return {210, 170, 100};
    case SemanticClass::kCeiling:
      return {190, 190, 190};
    case SemanticClass::kOther:
      return {150, 150, 150};
    case SemanticClass::kNone:
      break;
  }
  return {110, 110, 110};
}

}  // namespace strux::scene_graph
