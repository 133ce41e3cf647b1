#include "synth/scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace strux::synth {

namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

std::string Pt(const Vector2d& p) {
  std::ostringstream os;
  os << "(" << p.x() << ", " << p.y() << ")";
  return os.str();
}

[[noreturn]] void Fail(const std::string& what) {
  throw std::invalid_argument("scene description: " + what);
}

/// Straight wall pieces after expanding arcs: from, to, and the source wall index.
struct StraightWall {
  Vector2d from, to;
  double height_m;
  const WallSpec* spec;
  size_t source_index;
  bool has_openings;
};

std::vector<StraightWall> ExpandWalls(const SceneDescription& desc) {
  std::vector<StraightWall> out;
  for (size_t i = 0; i < desc.walls.size(); ++i) {
    const WallSpec& w = desc.walls[i];
    const double h = w.height_m > 0.0 ? w.height_m : desc.ceiling_height_m;
    if (!w.is_arc) {
      out.push_back({w.from, w.to, h, &w, i, true});
      continue;
    }
    const double a0 = w.arc_start_deg * M_PI / 180.0, a1 = w.arc_end_deg * M_PI / 180.0;
    for (int k = 0; k < w.arc_segments; ++k) {
      const double t0 = a0 + (a1 - a0) * k / w.arc_segments;
      const double t1 = a0 + (a1 - a0) * (k + 1) / w.arc_segments;
      out.push_back({w.arc_center + w.arc_radius_m * Vector2d(std::cos(t0), std::sin(t0)),
                     w.arc_center + w.arc_radius_m * Vector2d(std::cos(t1), std::sin(t1)), h, &w, i,
                     false});
    }
  }
  return out;
}

/// Collects surfaces, planes and components while the scene is built.
class Builder {
 public:
  explicit Builder(SceneModel& model) : m_(model) {}

  /// Plane id of `plane`, reusing an existing identical plane.
  int PlaneId(const Plane& plane) {
    auto& planes = m_.ground_truth.planes;
    for (size_t i = 0; i < planes.size(); ++i) {
      if (planes[i].normal.dot(plane.normal) > 1.0 - 1e-9 && std::abs(planes[i].d - plane.d) < 1e-6)
        return static_cast<int>(i);
    }
    planes.push_back(plane);
    return static_cast<int>(planes.size()) - 1;
  }

  int NewComponent(const std::string& type, int plane_id) {
    GtComponent c;
    c.id = static_cast<int>(m_.ground_truth.components.size());
    c.type = type;
    c.plane_id = plane_id;
    m_.ground_truth.components.push_back(c);
    return c.id;
  }

  /// Adds a surface: polygon in the local frame (origin, u, v) with normal u x v.
  int AddSurface(SemanticClass cls, const Vector3d& origin, const Vector3d& u, const Vector3d& v,
                 const std::vector<Vector2d>& poly_uv, Material mat, const Vector3d& color,
                 int component_id, uint32_t tex_seed) {
    SceneSurface s;
    s.gt.id = static_cast<int>(m_.surfaces.size()) + 1;
    s.gt.cls = cls;
    const Vector3d n = u.cross(v).normalized();
    s.gt.plane_world = Plane::FromPointNormal(origin, n);
    for (const auto& q : poly_uv) s.gt.polygon_world.push_back(origin + q.x() * u + q.y() * v);
    s.gt.component_id = component_id;
    if (component_id >= 0) {
      auto& comp = m_.ground_truth.components[static_cast<size_t>(component_id)];
      s.gt.plane_id = comp.plane_id;
      comp.surface_ids.push_back(s.gt.id);
    }
    s.origin = origin;
    s.axis_u = u;
    s.axis_v = v;
    s.polygon_uv = poly_uv;
    s.material = mat;
    s.color = color;
    s.glass = mat == Material::kGlass;
    s.texture_seed = tex_seed;
    // Rectangles [0,su] x [0,sv] get a fast inside test.
    if (poly_uv.size() == 4) {
      const auto& a = poly_uv[0];
      const auto& c = poly_uv[2];
      if (a.norm() < 1e-12 && std::abs(poly_uv[1].y()) < 1e-12 &&
          std::abs(poly_uv[1].x() - c.x()) < 1e-12 && std::abs(poly_uv[3].x()) < 1e-12 &&
          std::abs(poly_uv[3].y() - c.y()) < 1e-12) {
        s.is_rect = true;
        s.rect_size = c;
      }
    }
    m_.surfaces.push_back(s);
    m_.ground_truth.surfaces.push_back(s.gt);
    return s.gt.id;
  }

  /// Axis-aligned rectangle [0, su] x [0, sv] in the local frame.
  int AddRect(SemanticClass cls, const Vector3d& origin, const Vector3d& u, const Vector3d& v,
              double su, double sv, Material mat, const Vector3d& color, int component_id,
              uint32_t tex_seed) {
    return AddSurface(cls, origin, u, v, {{0, 0}, {su, 0}, {su, sv}, {0, sv}}, mat, color,
                      component_id, tex_seed);
  }

 private:
  SceneModel& m_;
};

/// Piece of a straight wall in wall coordinates: [s0, s1] along the wall, [z0, z1] in height.
struct WallRect {
  double s0, s1, z0, z1;
};

/// Splits a straight wall into components (separated by doors), each a list of rectangles.
std::vector<std::vector<WallRect>> SplitWall(const StraightWall& w, double length) {
  std::vector<WallOpening> ops;
  if (w.has_openings) ops = w.spec->openings;
  std::sort(ops.begin(), ops.end(),
            [](const WallOpening& a, const WallOpening& b) { return a.offset_m < b.offset_m; });
  const double H = w.height_m;
  std::vector<std::vector<WallRect>> comps(1);
  double s = 0.0;  // current start of the solid strip
  auto add = [](std::vector<WallRect>& c, WallRect r) {
    if (r.s1 - r.s0 > 1e-6 && r.z1 - r.z0 > 1e-6) c.push_back(r);
  };
  for (const auto& op : ops) {
    const double o0 = op.offset_m, o1 = op.offset_m + op.width_m;
    add(comps.back(), {s, o0, 0.0, H});
    if (op.type == "door") {
      // The lintel belongs to the component before the door (or after it, if that is empty).
      const WallRect lintel{o0, o1, std::min(op.top_m, H), H};
      if (comps.back().empty()) {
        comps.emplace_back();
        add(comps.back(), lintel);
      } else {
        add(comps.back(), lintel);
        comps.emplace_back();
      }
    } else {
      add(comps.back(), {o0, o1, 0.0, op.bottom_m});
      add(comps.back(), {o0, o1, std::min(op.top_m, H), H});
    }
    s = o1;
  }
  add(comps.back(), {s, length, 0.0, H});
  comps.erase(std::remove_if(comps.begin(), comps.end(), [](const auto& c) { return c.empty(); }),
              comps.end());
  return comps;
}

uint32_t Mix(uint64_t a, uint64_t b) {
  uint64_t x = a * 0x9E3779B97F4A7C15ull ^ (b + 0x632BE59BD9B4E019ull);
  x ^= x >> 31;
  x *= 0xBF58476D1CE4E5B9ull;
  x ^= x >> 29;
  return static_cast<uint32_t>(x);
}

}  // namespace

double Obstacle::Distance(const Vector3d& p) const {
  if (!is_box) {
    const double d2 = SegmentDistance(p.head<2>(), a, b);
    const double dz = p.z() < z0 ? z0 - p.z() : (p.z() > z1 ? p.z() - z1 : 0.0);
    return std::hypot(d2, dz);
  }
  const double c = std::cos(box_yaw_rad), s = std::sin(box_yaw_rad);
  const Vector3d q = p - box_center;
  const Vector3d local(c * q.x() + s * q.y(), -s * q.x() + c * q.y(), q.z());
  const Vector3d out = (local.cwiseAbs() - box_half).cwiseMax(0.0);
  return out.norm();
}

double SceneModel::Clearance(const Vector3d& p) const {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& o : obstacles) best = std::min(best, o.Distance(p));
  return best;
}

int SceneModel::RoomAt(const Vector2d& xy) const {
  for (size_t i = 0; i < description.rooms.size(); ++i) {
    if (PointInPolygon(description.rooms[i].floor, xy)) return static_cast<int>(i);
  }
  return -1;
}

void ValidateSceneDescription(const SceneDescription& desc) {
  if (!(desc.ceiling_height_m >= 1.5 && desc.ceiling_height_m <= 10.0)) {
    Fail("ceiling_height_m " + std::to_string(desc.ceiling_height_m) + " is outside [1.5, 10] m");
  }
  if (desc.rooms.empty()) Fail("no rooms: at least one room or corridor floor is needed");
  for (size_t i = 0; i < desc.walls.size(); ++i) {
    const WallSpec& w = desc.walls[i];
    const std::string name = "wall " + std::to_string(i);
    if (w.height_m < 0.0) Fail(name + " has a negative height");
    if (w.is_arc) {
      if (!(w.arc_radius_m > 0.01)) Fail(name + ": arc radius must be > 0.01 m");
      if (w.arc_segments < 2 || w.arc_segments > 512) Fail(name + ": arc_segments must be 2..512");
      if (std::abs(w.arc_end_deg - w.arc_start_deg) < 1.0) Fail(name + ": arc spans < 1 degree");
      if (!w.openings.empty()) Fail(name + ": arcs cannot have openings");
      continue;
    }
    const double len = (w.to - w.from).norm();
    if (!(len > 1e-3)) {
      Fail(name + " from " + Pt(w.from) + " to " + Pt(w.to) + " has zero length");
    }
    const double h = w.height_m > 0.0 ? w.height_m : desc.ceiling_height_m;
    std::vector<std::pair<double, double>> spans;
    for (size_t k = 0; k < w.openings.size(); ++k) {
      const WallOpening& op = w.openings[k];
      const std::string on = name + " opening " + std::to_string(k);
      if (op.type != "door" && op.type != "window") {
        Fail(on + " has type '" + op.type + "' (valid: door, window)");
      }
      if (!(op.width_m > 0.0)) Fail(on + " has a width <= 0");
      if (op.offset_m < -1e-9 || op.offset_m + op.width_m > len + 1e-9) {
        Fail(on + " [" + std::to_string(op.offset_m) + ", " +
             std::to_string(op.offset_m + op.width_m) + "] m lies outside the wall (length " +
             std::to_string(len) + " m)");
      }
      if (!(op.top_m > op.bottom_m) || op.bottom_m < 0.0 || op.top_m > h + 1e-9) {
        Fail(on + " needs 0 <= bottom_m < top_m <= wall height");
      }
      if (op.type == "door" && op.bottom_m > 1e-9) Fail(on + ": a door must start at the floor");
      spans.emplace_back(op.offset_m, op.offset_m + op.width_m);
    }
    std::sort(spans.begin(), spans.end());
    for (size_t k = 1; k < spans.size(); ++k) {
      if (spans[k].first < spans[k - 1].second - 1e-9) Fail(name + " has overlapping openings");
    }
    if (w.material == Material::kGlass && !w.openings.empty()) {
      Fail(name + ": a glass wall cannot have openings");
    }
  }
  for (size_t i = 0; i < desc.rooms.size(); ++i) {
    const RoomSpec& r = desc.rooms[i];
    const std::string name = "room " + std::to_string(i) + " '" + r.name + "'";
    if (r.type != "room" && r.type != "corridor") {
      Fail(name + " has type '" + r.type + "' (valid: room, corridor)");
    }
    if (r.floor.size() < 3) Fail(name + " floor polygon has fewer than 3 vertices");
    if (std::abs(SignedArea(r.floor)) < 0.01) Fail(name + " floor polygon has no area");
  }
  // Overlap: a 5 cm grid of points strictly inside two floor polygons.
  for (size_t i = 0; i < desc.rooms.size(); ++i) {
    for (size_t j = i + 1; j < desc.rooms.size(); ++j) {
      const auto& A = desc.rooms[i].floor;
      const auto& B = desc.rooms[j].floor;
      Eigen::AlignedBox2d ba, bb;
      for (const auto& p : A) ba.extend(p);
      for (const auto& p : B) bb.extend(p);
      const Eigen::AlignedBox2d box = ba.intersection(bb);
      if (box.isEmpty()) continue;
      const double step = 0.05;
      for (double x = box.min().x() + step / 2; x < box.max().x(); x += step) {
        for (double y = box.min().y() + step / 2; y < box.max().y(); y += step) {
          const Vector2d p(x, y);
          if (PointInPolygon(A, p) && PointInPolygon(B, p) && BoundaryDistance(A, p) > 1e-3 &&
              BoundaryDistance(B, p) > 1e-3) {
            Fail("rooms '" + desc.rooms[i].name + "' and '" + desc.rooms[j].name +
                 "' overlap (near " + Pt(p) + ")");
          }
        }
      }
    }
  }
  for (size_t i = 0; i < desc.boxes.size(); ++i) {
    const BoxSpec& b = desc.boxes[i];
    if (!(b.size.minCoeff() > 1e-3)) Fail("box " + std::to_string(i) + " has a size <= 0");
    if (b.cls == SemanticClass::kNone || b.cls == SemanticClass::kWall ||
        b.cls == SemanticClass::kFloor || b.cls == SemanticClass::kCeiling) {
      Fail("box " + std::to_string(i) + " has class '" + ToString(b.cls) +
           "' (boxes are furniture, doors or windows)");
    }
  }
  for (size_t i = 0; i < desc.waypoints.size(); ++i) {
    bool inside = false;
    for (const auto& r : desc.rooms) inside = inside || PointInPolygon(r.floor, desc.waypoints[i]);
    if (!inside) {
      Fail("waypoint " + std::to_string(i) + " " + Pt(desc.waypoints[i]) +
           " is outside the building (in no room or corridor)");
    }
  }
}

SceneModel BuildScene(const SceneDescription& desc) {
  ValidateSceneDescription(desc);
  SceneModel m;
  m.description = desc;
  m.ground_truth.preset = desc.name;
  m.ground_truth.seed = desc.seed;
  Builder b(m);
  const Vector3d Z = Vector3d::UnitZ();
  const double H = desc.ceiling_height_m;

  // Rooms first so that floors/ceilings get low ids, then walls, then furniture.
  m.ground_truth.rooms.resize(desc.rooms.size());
  const int floor_plane = b.PlaneId(Plane{Z, 0.0});
  const int ceiling_plane = b.PlaneId(Plane{-Z, H});
  for (size_t i = 0; i < desc.rooms.size(); ++i) {
    const RoomSpec& r = desc.rooms[i];
    GtRoom& room = m.ground_truth.rooms[i];
    room.id = static_cast<int>(i);
    room.name = r.name;
    room.type = r.type;
    room.floor_polygon = r.floor;
    room.floor_id = b.NewComponent("floor", floor_plane);
    std::vector<Vector2d> fl = r.floor, ce;
    if (SignedArea(fl) < 0) std::reverse(fl.begin(), fl.end());
    for (const auto& p : fl) ce.emplace_back(p.y(), p.x());  // u = y, v = x: normal -z
    std::reverse(ce.begin(), ce.end());
    b.AddSurface(SemanticClass::kFloor, Vector3d::Zero(), Vector3d::UnitX(), Vector3d::UnitY(), fl,
                 r.floor_material, r.floor_color, room.floor_id, Mix(desc.seed, 1000 + i));
    room.ceiling_id = b.NewComponent("ceiling", ceiling_plane);
    b.AddSurface(SemanticClass::kCeiling, Vector3d(0, 0, H), Vector3d::UnitY(), Vector3d::UnitX(),
                 ce, Material::kPaint, r.ceiling_color, room.ceiling_id, Mix(desc.seed, 2000 + i));
  }

  const std::vector<StraightWall> walls = ExpandWalls(desc);
  for (size_t wi = 0; wi < walls.size(); ++wi) {
    const StraightWall& w = walls[wi];
    const double len = (w.to - w.from).norm();
    const Vector2d t2 = (w.to - w.from) / len;
    const Vector2d nl(-t2.y(), t2.x());
    const bool glass = w.spec->material == Material::kGlass;
    const auto pieces = SplitWall(w, len);
    for (const auto& piece : pieces) {
      for (const auto& r : piece) {
        Obstacle o;
        o.a = w.from + r.s0 * t2;
        o.b = w.from + r.s1 * t2;
        o.z0 = r.z0;
        o.z1 = r.z1;
        m.obstacles.push_back(o);
      }
    }
    for (int side = 0; side < 2; ++side) {
      const Vector2d n2 = side == 0 ? nl : Vector2d(-nl);
      const Vector3d n(n2.x(), n2.y(), 0.0);
      const Vector3d u = Z.cross(n);  // u x Z = n
      const Plane plane = Plane::FromPointNormal(Vector3d(w.from.x(), w.from.y(), 0), n);
      for (const auto& piece : pieces) {
        // The side faces the room containing a point 5 cm off the piece's middle.
        const double smid = 0.5 * (piece.front().s0 + piece.back().s1);
        const Vector2d probe = w.from + smid * t2 + 0.05 * n2;
        int room = -1;
        for (size_t ri = 0; ri < desc.rooms.size(); ++ri) {
          if (PointInPolygon(desc.rooms[ri].floor, probe)) room = static_cast<int>(ri);
        }
        if (room < 0) continue;
        const int comp = b.NewComponent(glass ? "window" : "wall", b.PlaneId(plane));
        // A facet of an arc approximates a curved wall: not a planar component of its own.
        m.ground_truth.components[static_cast<size_t>(comp)].curved = w.spec->is_arc;
        m.ground_truth.rooms[static_cast<size_t>(room)].wall_ids.push_back(comp);
        for (const auto& r : piece) {
          // Rectangle corner with the smallest u: u runs along -t2 for side 0, +t2 for side 1.
          const double s_origin = side == 0 ? r.s1 : r.s0;
          const Vector2d o2 = w.from + s_origin * t2;
          b.AddRect(glass ? SemanticClass::kWindow : SemanticClass::kWall,
                    Vector3d(o2.x(), o2.y(), r.z0), u, Z, r.s1 - r.s0, r.z1 - r.z0,
                    w.spec->material, w.spec->color, comp,
                    Mix(desc.seed, 3000 + 2 * w.source_index + side));
        }
      }
    }
  }

  for (size_t bi = 0; bi < desc.boxes.size(); ++bi) {
    const BoxSpec& bx = desc.boxes[bi];
    const double yaw = bx.yaw_deg * M_PI / 180.0;
    const Vector3d ex(std::cos(yaw), std::sin(yaw), 0), ey(-std::sin(yaw), std::cos(yaw), 0);
    const Vector3d h = bx.size / 2;
    const uint32_t ts = Mix(desc.seed, 5000 + bi);
    const Vector3d c = bx.center;
    // Top (normal +z): u = ex, v = ey.
    b.AddRect(bx.cls, c - h.x() * ex - h.y() * ey + h.z() * Z, ex, ey, bx.size.x(), bx.size.y(),
              bx.material, bx.color, -1, ts);
    if (c.z() - h.z() > 0.02) {  // raised boxes show their bottom
      b.AddRect(bx.cls, c - h.x() * ex - h.y() * ey - h.z() * Z, ey, ex, bx.size.y(), bx.size.x(),
                bx.material, bx.color, -1, ts);
    }
    const Vector3d normals[4] = {ex, -ex, ey, -ey};
    const double half_n[4] = {h.x(), h.x(), h.y(), h.y()};
    const double width[4] = {bx.size.y(), bx.size.y(), bx.size.x(), bx.size.x()};
    for (int f = 0; f < 4; ++f) {
      const Vector3d n = normals[f];
      const Vector3d u = Z.cross(n);
      const Vector3d origin = c + half_n[f] * n - 0.5 * width[f] * u - h.z() * Z;
      b.AddRect(bx.cls, origin, u, Z, width[f], bx.size.z(), bx.material, bx.color, -1, ts + f);
    }
    Obstacle o;
    o.is_box = true;
    o.box_center = c;
    o.box_half = h;
    o.box_yaw_rad = yaw;
    m.obstacles.push_back(o);
  }
  if (m.surfaces.size() > 65535) Fail("more than 65535 surfaces");
  m.ground_truth.Validate();
  return m;
}

}  // namespace strux::synth
