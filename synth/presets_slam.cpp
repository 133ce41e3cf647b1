/// \file presets_slam.cpp
/// The presets made as test material for RGB-D SLAM with building constraints (issue 11):
/// "long_corridor" (a 25-40 m corridor walked down and back), "loop" (a ring of rooms joined by
/// doors, walked around back to the start) and "low_texture" (rooms with plain, nearly
/// textureless walls). Walls are split wherever rooms meet, so every wall segment faces one room
/// on each side; furniture and posters are boxes of non-building classes.

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "synth/preset_builder.hpp"

namespace strux::synth::preset_detail {

namespace {

constexpr double kDeg = M_PI / 180.0;

/// One side of a rectangular room seen from inside: start `a`, unit tangent `t`, unit normal
/// `n` into the room, length in metres, and the door spans [s0, s1] (metres along the side).
struct Side {
  V2 a = V2::Zero();
  V2 t = V2::UnitX();
  V2 n = V2::UnitY();
  double length = 0.0;
  std::vector<std::pair<double, double>> doors;
  std::vector<std::pair<double, double>> used;  ///< Spans taken by furniture, metres.

  /// World (x, y) `s` metres along the side and `off` metres into the room.
  V2 At(double s, double off) const { return a + s * t + off * n; }
  /// Yaw (degrees) of a box whose local x runs along the side.
  double YawDeg() const { return std::atan2(t.y(), t.x()) / kDeg; }
  /// True when [s0, s1] keeps `end_gap` metres from the corners, `door_gap` metres from every
  /// door and 0.15 m from furniture already placed.
  bool Free(double s0, double s1, double end_gap, double door_gap) const {
    if (s0 < end_gap || s1 > length - end_gap) return false;
    for (const auto& [d0, d1] : doors) {
      if (s1 > d0 - door_gap && s0 < d1 + door_gap) return false;
    }
    for (const auto& [u0, u1] : used) {
      if (s1 > u0 - 0.15 && s0 < u1 + 0.15) return false;
    }
    return true;
  }
};

/// The side from `a` to `b` of a room containing `inside` (x, y metres).
Side MakeSide(const V2& a, const V2& b, const V2& inside) {
  Side s;
  s.a = a;
  s.length = (b - a).norm();
  s.t = (b - a) / s.length;
  s.n = V2(-s.t.y(), s.t.x());
  if ((inside - a).dot(s.n) < 0) s.n = -s.n;
  return s;
}

/// The four sides of the rectangle [x0, x1] x [y0, y1] seen from inside.
std::vector<Side> RectSides(double x0, double y0, double x1, double y1) {
  const V2 c(0.5 * (x0 + x1), 0.5 * (y0 + y1));
  return {MakeSide({x0, y0}, {x1, y0}, c), MakeSide({x1, y0}, {x1, y1}, c),
          MakeSide({x1, y1}, {x0, y1}, c), MakeSide({x0, y1}, {x0, y0}, c)};
}

/// A box against side `w`: along-side span from `s0`, `off` metres from the wall, size (along,
/// across, height) in metres, bottom at `z0` metres; the colour is used as given.
void SideBox(PresetBuilder& p, const Side& w, SemanticClass cls, double s0, double off, double z0,
             const Vector3d& size, Material mat, const Vector3d& color) {
  const V2 c = w.At(s0 + 0.5 * size.x(), off + 0.5 * size.y());
  p.d.boxes.push_back({cls, {c.x(), c.y(), z0 + 0.5 * size.z()}, size, w.YawDeg(), mat, color});
}

/// A random saturated colour for posters, RGB in [0, 1].
Vector3d PosterColor(Rng& r) {
  static const Vector3d kColors[] = {{0.85, 0.20, 0.15}, {0.15, 0.35, 0.75}, {0.95, 0.80, 0.20},
                                     {0.15, 0.55, 0.30}, {0.10, 0.10, 0.12}, {0.95, 0.95, 0.92},
                                     {0.55, 0.25, 0.60}, {0.90, 0.50, 0.15}};
  return kColors[r.Index(8)];
}

/// A framed poster (class "other") `width` x `height` metres on side `w`, its left edge `s0`
/// metres along the side, centred at 1.2-1.6 m: a backing board and 3-6 coloured patches of
/// mixed materials in front of it, so that it carries corners for a feature detector.
void Poster(PresetBuilder& p, const Side& w, double s0, double width, double height) {
  auto& r = p.rng;
  const double zc = r.Uniform(1.2, 1.6), z0 = zc - 0.5 * height;
  SideBox(p, w, SemanticClass::kOther, s0, 0.005, z0, {width, 0.012, height}, Material::kPlain,
          p.Tint(Vector3d(0.92, 0.92, 0.90), 0.04));
  const int patches = 3 + r.Index(4);
  static const Material kMats[] = {Material::kPaint, Material::kWood, Material::kTiles,
                                   Material::kPlain};
  for (int k = 0; k < patches; ++k) {
    const double pw = width * r.Uniform(0.2, 0.55), ph = height * r.Uniform(0.2, 0.55);
    const double ps = s0 + r.Uniform(0.04, width - pw - 0.04);
    const double pz = z0 + r.Uniform(0.04, height - ph - 0.04);
    // Later patches stand a little further out, so overlapping patches never z-fight.
    SideBox(p, w, SemanticClass::kOther, ps, 0.018 + 0.004 * k, pz, {pw, 0.004, ph},
            kMats[r.Index(4)], PosterColor(r));
  }
}

/// A low radiator (class "other", 0.1 m deep, bottom at 0.15 m) with vertical fins on side `w`.
void Radiator(PresetBuilder& p, const Side& w, double s0, double width) {
  const Vector3d white(0.93, 0.93, 0.90);
  SideBox(p, w, SemanticClass::kOther, s0, 0.03, 0.15, {width, 0.05, 0.6}, Material::kPlain, white);
  for (double s = s0 + 0.04; s + 0.03 < s0 + width; s += 0.09) {
    SideBox(p, w, SemanticClass::kOther, s, 0.08, 0.17, {0.03, 0.02, 0.56}, Material::kPlain,
            Vector3d(0.80, 0.80, 0.78));
  }
}

/// A bookcase (class shelves, wood) `width` metres wide, `depth` deep, against side `w`: side
/// panels, boards and coloured "book" blocks on every board.
void Bookcase(PresetBuilder& p, const Side& w, double s0, double width, double depth) {
  auto& r = p.rng;
  const double h = r.Uniform(1.6, 2.0);
  const Vector3d wood = p.Tint(Vector3d(0.60, 0.44, 0.30));
  for (double s : {s0, s0 + width - 0.02}) {
    SideBox(p, w, SemanticClass::kShelves, s, 0.01, 0.0, {0.02, depth, h}, Material::kWood, wood);
  }
  const int boards = 4 + r.Index(2);
  for (int b = 0; b <= boards; ++b) {
    const double z = b * (h - 0.03) / boards;
    SideBox(p, w, SemanticClass::kShelves, s0 + 0.02, 0.01, z, {width - 0.04, depth, 0.03},
            Material::kWood, wood);
    if (b == boards) break;
    // Books: a run of blocks of random widths and heights on the board.
    const double gap = (h - 0.03) / boards - 0.03;
    for (double s = s0 + 0.03; s < s0 + width - 0.08;) {
      const double bw = r.Uniform(0.04, 0.14);
      if (s + bw > s0 + width - 0.03) break;
      SideBox(p, w, SemanticClass::kOther, s, 0.03, z + 0.03,
              {bw, depth - 0.06, gap * r.Uniform(0.55, 0.9)}, Material::kPlain, PosterColor(r));
      s += bw + (r.Uniform() < 0.15 ? r.Uniform(0.05, 0.2) : 0.002);
    }
  }
}

/// Tries up to 30 random spans of `width` metres on side `w` (keeping `end_gap` from the
/// corners and 0.5 m from doors); returns the span's start, or a negative value.
double FindSpan(PresetBuilder& p, Side& w, double width, double end_gap) {
  if (w.length - 2 * end_gap < width) return -1.0;
  for (int k = 0; k < 30; ++k) {
    const double s0 = p.rng.Uniform(end_gap, w.length - end_gap - width);
    if (w.Free(s0, s0 + width, end_gap, 0.5)) {
      w.used.emplace_back(s0, s0 + width);
      return s0;
    }
  }
  return -1.0;
}

/// Furnishes a room through its sides: 2-4 posters, a bookcase or a cupboard, and a desk; no
/// item is deeper than 0.55 m, so a path 1 m from the walls stays clear.
void FurnishRoom(PresetBuilder& p, std::vector<Side>& sides) {
  auto& r = p.rng;
  const int posters = 2 + r.Index(3);
  for (int k = 0; k < posters; ++k) {
    Side& w = sides[r.Index(static_cast<int>(sides.size()))];
    const double pw = r.Uniform(0.5, 1.0);
    const double s0 = FindSpan(p, w, pw, 0.6);
    if (s0 >= 0) Poster(p, w, s0, pw, r.Uniform(0.5, 0.9));
  }
  Side& big = sides[r.Index(static_cast<int>(sides.size()))];
  const double bw = r.Uniform(0.8, 1.3);
  const double s0 = FindSpan(p, big, bw, 0.6);
  if (s0 >= 0) {
    if (r.Uniform() < 0.6) {
      Bookcase(p, big, s0, bw, 0.35);
    } else {
      SideBox(p, big, SemanticClass::kCabinet, s0, 0.01, 0.0, {bw, 0.5, r.Uniform(1.2, 2.0)},
              Material::kPlain, p.Tint(Vector3d(0.80, 0.78, 0.74)));
    }
  }
  Side& desk = sides[r.Index(static_cast<int>(sides.size()))];
  const double dw = r.Uniform(1.0, 1.4);
  const double d0 = FindSpan(p, desk, dw, 0.6);
  if (d0 >= 0) {
    const V2 c = desk.At(d0 + 0.5 * dw, 0.32);
    p.Table(c.x(), c.y(), desk.YawDeg(), dw, 0.6, 0.74);
  }
}

// ---------------------------------------------------------------------------------------------
// long_corridor

/// A side room of the corridor: along-corridor span [x0, x1], depth, north (y > w) or south.
struct SideRoom {
  double x0, x1, depth;
  bool north;
  double door_offset, door_width;  ///< Door span along the shared wall (from x0), metres.
};

/// 2-4 side rooms in slots along the corridor of length `L`, on random sides.
std::vector<SideRoom> PlanSideRooms(Rng& r, double L) {
  const int n = 2 + r.Index(3);
  std::vector<SideRoom> rooms;
  const double slot = L / n;
  for (int k = 0; k < n; ++k) {
    SideRoom s;
    const double width = std::min(slot - 0.6, r.Uniform(3.0, 4.2));
    s.x0 = k * slot + r.Uniform(0.3, slot - width - 0.3);
    s.x1 = s.x0 + width;
    s.depth = r.Uniform(2.8, 3.6);
    s.north = r.Uniform() < 0.5;
    // One in three is an open side opening (1.4-1.8 m), the rest 0.9 m doors.
    s.door_width = r.Uniform() < 0.33 ? r.Uniform(1.4, 1.8) : 0.9;
    s.door_offset = r.Uniform(0.4, width - s.door_width - 0.4);
    rooms.push_back(s);
  }
  return rooms;
}

/// The corridor's long wall at y = `y` (0 south, w north), from x = 0 to L, split at the side
/// rooms on that side (each piece faces one room behind it), with their doors.
void CorridorLongWall(PresetBuilder& p, const std::vector<SideRoom>& rooms, bool north, double y,
                      double L) {
  std::vector<const SideRoom*> mine;
  for (const auto& s : rooms) {
    if (s.north == north) mine.push_back(&s);
  }
  std::sort(mine.begin(), mine.end(), [](auto* a, auto* b) { return a->x0 < b->x0; });
  double x = 0.0;
  for (const SideRoom* s : mine) {
    if (s->x0 > x + 1e-6) p.Wall({x, y}, {s->x0, y});
    auto& w = p.Wall({s->x0, y}, {s->x1, y});
    PresetBuilder::Door(w, s->door_offset, s->door_width, s->door_width > 1.0 ? 2.2 : 2.05);
    x = s->x1;
  }
  if (x < L - 1e-6) p.Wall({x, y}, {L, y});
}

/// Posters and radiators along the corridor walls every 2.5-5 m (shallow items only: the
/// corridor is narrow), and a poster or notice board on each end wall.
void DecorateCorridor(PresetBuilder& p, const std::vector<SideRoom>& rooms, double L, double w) {
  auto& r = p.rng;
  std::vector<Side> sides = RectSides(0, 0, L, w);  // south, east end, north, west end
  for (const auto& s : rooms) {
    Side& side = sides[s.north ? 2 : 0];
    // The north side runs from x = L to 0.
    const double a = s.north ? L - s.x0 - s.door_offset - s.door_width : s.x0 + s.door_offset;
    side.doors.emplace_back(a, a + s.door_width);
  }
  for (int si : {0, 2}) {
    Side& side = sides[static_cast<size_t>(si)];
    for (double s = r.Uniform(0.8, 2.5); s < side.length - 1.5; s += r.Uniform(2.5, 5.0)) {
      const bool radiator = r.Uniform() < 0.3;
      const double width = radiator ? r.Uniform(0.8, 1.4) : r.Uniform(0.5, 1.1);
      if (!side.Free(s, s + width, 0.3, 0.3)) continue;
      side.used.emplace_back(s, s + width);
      if (radiator) {
        Radiator(p, side, s, width);
      } else {
        Poster(p, side, s, width, r.Uniform(0.5, 0.9));
      }
    }
  }
  for (int si : {1, 3}) {
    Side& side = sides[static_cast<size_t>(si)];
    const double width = std::min(w - 0.5, r.Uniform(0.7, 1.2));
    Poster(p, side, 0.5 * (w - width), width, r.Uniform(0.6, 1.0));
  }
}

/// Camera route: down the corridor on one lane, a U-turn before the far end, back on the other
/// lane and a U-turn before the near end (a closed loop: the walk revisits everything).
std::vector<V2> CorridorRoute(Rng& r, double L, double w) {
  const double lane = 0.22 * std::min(w, 2.0) / 2.0 + 0.05;
  std::vector<V2> pts;
  const int n = std::max(3, static_cast<int>((L - 2.4) / 4.0));
  for (int k = 0; k <= n; ++k) {
    pts.emplace_back(1.2 + (L - 2.4) * k / n, 0.5 * w - lane + r.Uniform(-0.06, 0.06));
  }
  pts.emplace_back(L - 0.9, 0.5 * w);
  for (int k = n; k >= 0; --k) {
    pts.emplace_back(1.2 + (L - 2.4) * k / n, 0.5 * w + lane + r.Uniform(-0.06, 0.06));
  }
  pts.emplace_back(0.9, 0.5 * w);
  return pts;
}

// ---------------------------------------------------------------------------------------------
// loop

/// Ring order of the rooms of an nx x 2 grid, as (column, row): along row 0, back along row 1.
std::vector<std::pair<int, int>> RingOrder(int nx) {
  std::vector<std::pair<int, int>> ring;
  for (int i = 0; i < nx; ++i) ring.emplace_back(i, 0);
  for (int i = nx - 1; i >= 0; --i) ring.emplace_back(i, 1);
  return ring;
}

/// A door of the loop: the wall segment it is on and its centre and normal (x, y).
struct LoopDoor {
  double offset, width;
  V2 center, normal;  ///< normal points from ring room k to ring room k + 1
};

}  // namespace

SceneDescription LongCorridorPreset(uint64_t seed) {
  PresetBuilder p("long_corridor", seed);
  auto& r = p.rng;
  const double L = r.Uniform(25.0, 40.0), w = r.Uniform(1.8, 2.4);
  const std::vector<SideRoom> rooms = PlanSideRooms(r, L);
  CorridorLongWall(p, rooms, false, 0.0, L);
  CorridorLongWall(p, rooms, true, w, L);
  p.Wall({L, 0}, {L, w});
  p.Wall({0, w}, {0, 0});
  // The corridor walls vary a little in colour along the way (repainted sections).
  for (auto& wall : p.d.walls) wall.color = p.Tint(p.wall_color, 0.05);
  p.Room("corridor", "corridor", PresetBuilder::Rect(0, 0, L, w));
  for (size_t k = 0; k < rooms.size(); ++k) {
    const SideRoom& s = rooms[k];
    const double y0 = s.north ? w : -s.depth, y1 = s.north ? w + s.depth : 0.0;
    // The three walls other than the shared corridor wall.
    if (s.north) {
      p.Wall({s.x1, w}, {s.x1, y1});
      p.Wall({s.x1, y1}, {s.x0, y1});
      p.Wall({s.x0, y1}, {s.x0, w});
    } else {
      p.Wall({s.x0, 0}, {s.x0, y0});
      p.Wall({s.x0, y0}, {s.x1, y0});
      p.Wall({s.x1, y0}, {s.x1, 0});
    }
    p.Room("office_" + std::to_string(k), "room", PresetBuilder::Rect(s.x0, y0, s.x1, y1));
    std::vector<Side> sides = RectSides(s.x0, y0, s.x1, y1);
    Side& shared = sides[s.north ? 0 : 2];  // the side on the corridor
    const double a = s.north ? s.door_offset : s.x1 - s.x0 - s.door_offset - s.door_width;
    shared.doors.emplace_back(a, a + s.door_width);
    FurnishRoom(p, sides);
  }
  DecorateCorridor(p, rooms, L, w);
  p.d.waypoints = CorridorRoute(r, L, w);
  p.d.waypoints_loop = true;
  return p.d;
}

namespace {

/// The loop's wall grid: column edges xs (nx + 1) and row edges ys (3), with a door in every
/// wall between consecutive ring rooms; returns the doors in ring order (door k joins ring
/// room k and k + 1, the last one closes the ring).
std::vector<LoopDoor> LoopWalls(PresetBuilder& p, const std::vector<double>& xs,
                                const std::vector<double>& ys) {
  auto& r = p.rng;
  const int nx = static_cast<int>(xs.size()) - 1;
  const auto ring = RingOrder(nx);
  const size_t n = ring.size();
  std::vector<LoopDoor> doors(n);
  auto ring_index = [&](int i, int j) {
    for (size_t k = 0; k < n; ++k) {
      if (ring[k] == std::make_pair(i, j)) return static_cast<int>(k);
    }
    return -1;
  };
  // A wall segment between cells (i0, j0) and (i1, j1) (either may be outside the grid).
  auto segment = [&](const V2& a, const V2& b, int i0, int j0, int i1, int j1) {
    auto& wall = p.Wall(a, b);
    const int k0 = ring_index(i0, j0), k1 = ring_index(i1, j1);
    if (k0 < 0 || k1 < 0) return;
    const int dk = (k1 - k0 + static_cast<int>(n)) % static_cast<int>(n);
    if (dk != 1 && dk != static_cast<int>(n) - 1) return;  // not neighbours on the ring
    const int from = dk == 1 ? k0 : k1;                    // door `from` joins from, from + 1
    const double len = (b - a).norm(), width = r.Uniform(0.85, 1.0);
    const double off = r.Uniform(0.8, len - width - 0.8);
    PresetBuilder::Door(wall, off, width);
    const V2 t = (b - a) / len;
    LoopDoor& d = doors[static_cast<size_t>(from)];
    d.offset = off;
    d.width = width;
    d.center = a + (off + 0.5 * width) * t;
    const auto [fi, fj] = ring[static_cast<size_t>(from)];
    const V2 from_center(0.5 * (xs[fi] + xs[fi + 1]), 0.5 * (ys[fj] + ys[fj + 1]));
    d.normal = V2(-t.y(), t.x());
    if ((from_center - d.center).dot(d.normal) > 0) d.normal = -d.normal;
  };
  for (int i = 0; i <= nx; ++i) {  // vertical lines, one segment per row
    for (int j = 0; j < 2; ++j) segment({xs[i], ys[j]}, {xs[i], ys[j + 1]}, i - 1, j, i, j);
  }
  for (int j = 0; j <= 2; ++j) {  // horizontal lines, one segment per column
    for (int i = 0; i < nx; ++i) segment({xs[i], ys[j]}, {xs[i + 1], ys[j]}, i, j - 1, i, j);
  }
  return doors;
}

/// The sides of grid cell (i, j) with the spans of the loop doors on them marked.
std::vector<Side> CellSides(const std::vector<double>& xs, const std::vector<double>& ys, int i,
                            int j, const std::vector<LoopDoor>& doors) {
  std::vector<Side> sides = RectSides(xs[i], ys[j], xs[i + 1], ys[j + 1]);
  for (Side& s : sides) {
    for (const LoopDoor& d : doors) {
      const V2 q = d.center - s.a;
      if (std::abs(q.dot(s.n)) > 1e-6) continue;  // not on this side's line
      const double c = q.dot(s.t);
      if (c < 0 || c > s.length) continue;
      s.doors.emplace_back(c - 0.5 * d.width, c + 0.5 * d.width);
    }
  }
  return sides;
}

}  // namespace

SceneDescription LoopPreset(uint64_t seed) {
  PresetBuilder p("loop", seed);
  auto& r = p.rng;
  const int nx = r.Uniform() < 0.5 ? 2 : 3;  // a ring of 4 or 6 rooms
  std::vector<double> xs{0.0}, ys{0.0};
  for (int i = 0; i < nx; ++i) xs.push_back(xs.back() + r.Uniform(3.6, 5.0));
  for (int j = 0; j < 2; ++j) ys.push_back(ys.back() + r.Uniform(3.4, 4.6));
  const std::vector<LoopDoor> doors = LoopWalls(p, xs, ys);
  // Every room its own wall colour (a cue for place recognition).
  for (auto& wall : p.d.walls) wall.color = p.Tint(p.wall_color, 0.08);
  const auto ring = RingOrder(nx);
  const size_t n = ring.size();
  for (size_t k = 0; k < n; ++k) {
    const auto [i, j] = ring[k];
    p.Room("room_" + std::to_string(k), "room",
           PresetBuilder::Rect(xs[i], ys[j], xs[i + 1], ys[j + 1]));
  }
  for (size_t k = 0; k < n; ++k) {
    const auto [i, j] = ring[k];
    std::vector<Side> sides = CellSides(xs, ys, i, j, doors);
    FurnishRoom(p, sides);
  }
  // Route: in each ring room, from the door in to an inner point to the door out.
  for (size_t k = 0; k < n; ++k) {
    const auto [i, j] = ring[k];
    const LoopDoor& in = doors[(k + n - 1) % n];
    const LoopDoor& out = doors[k];
    const V2 c(0.5 * (xs[i] + xs[i + 1]), 0.5 * (ys[j] + ys[j + 1]));
    const V2 half(0.5 * (xs[i + 1] - xs[i]) - 1.2, 0.5 * (ys[j + 1] - ys[j]) - 1.2);
    p.d.waypoints.push_back(in.center + 0.7 * in.normal);
    p.d.waypoints.push_back(c + V2(r.Uniform(-1, 1) * half.x(), r.Uniform(-1, 1) * half.y()));
    p.d.waypoints.push_back(out.center - 0.7 * out.normal);
    p.d.waypoints.push_back(out.center);
  }
  p.d.waypoints_loop = true;
  return p.d;
}

namespace {

/// What a plain wall still has: a skirting board (8 cm, interrupted by the doors), a door frame
/// round every door and two or three small sockets and light switches (class "other"). They
/// add edges and a few corners; the paint between them stays plain.
void WallFittings(PresetBuilder& p, const Side& w) {
  auto& r = p.rng;
  const Vector3d white = p.Tint(Vector3d(0.90, 0.90, 0.88), 0.03);
  std::vector<std::pair<double, double>> doors = w.doors;
  std::sort(doors.begin(), doors.end());
  double s = 0.0;
  for (const auto& [d0, d1] : doors) {
    if (d0 - s > 0.05) {
      SideBox(p, w, SemanticClass::kOther, s, 0.0, 0.0, {d0 - s, 0.015, 0.08}, Material::kPlain,
              white);
    }
    for (double e : {d0 - 0.06, d1}) {
      SideBox(p, w, SemanticClass::kOther, e, 0.0, 0.0, {0.06, 0.015, 2.11}, Material::kPlain,
              white);
    }
    SideBox(p, w, SemanticClass::kOther, d0, 0.0, 2.05, {d1 - d0, 0.015, 0.06}, Material::kPlain,
            white);
    s = d1;
  }
  if (w.length - s > 0.05) {
    SideBox(p, w, SemanticClass::kOther, s, 0.0, 0.0, {w.length - s, 0.015, 0.08}, Material::kPlain,
            white);
  }
  const int fittings = 2 + r.Index(2);
  for (int k = 0; k < fittings; ++k) {
    const double at = r.Uniform(0.3, w.length - 0.4);
    if (!w.Free(at, at + 0.09, 0.3, 0.2)) continue;
    const bool socket = r.Uniform() < 0.5;
    SideBox(p, w, SemanticClass::kOther, at, 0.0, socket ? 0.3 : 1.05, {0.085, 0.012, 0.085},
            Material::kPlain, Vector3d(0.96, 0.96, 0.95));
  }
}

/// A few objects for the low-texture rooms: a table with a chair, sometimes a wood bookcase
/// without books, sometimes a rug (a thin tiled box on the floor).
void FewObjects(PresetBuilder& p, std::vector<Side>& sides, double x0, double y0, double x1,
                double y1) {
  auto& r = p.rng;
  Side& desk = sides[r.Index(static_cast<int>(sides.size()))];
  const double dw = r.Uniform(1.0, 1.4);
  const double d0 = FindSpan(p, desk, dw, 0.6);
  if (d0 >= 0) {
    const V2 c = desk.At(d0 + 0.5 * dw, 0.32);
    p.Table(c.x(), c.y(), desk.YawDeg(), dw, 0.6, 0.74);
    const V2 ch = desk.At(d0 + 0.5 * dw, 0.55);
    p.Chair(ch.x(), ch.y(), desk.YawDeg() + r.Uniform(-20, 20));
  }
  if (r.Uniform() < 0.5) {
    Side& s = sides[r.Index(static_cast<int>(sides.size()))];
    const double bw = r.Uniform(0.8, 1.2);
    const double b0 = FindSpan(p, s, bw, 0.6);
    if (b0 >= 0) {
      SideBox(p, s, SemanticClass::kShelves, b0, 0.01, 0.0, {bw, 0.35, r.Uniform(0.8, 1.8)},
              Material::kWood, p.Tint(Vector3d(0.60, 0.44, 0.30)));
    }
  }
  if (r.Uniform() < 0.5) {
    const V2 c(0.5 * (x0 + x1), 0.5 * (y0 + y1));
    p.Box(SemanticClass::kOther, {c.x(), c.y(), 0.005},
          {r.Uniform(1.2, 2.0), r.Uniform(0.8, 1.4), 0.01}, r.Uniform(-10, 10), Material::kTiles,
          Vector3d(0.55, 0.25, 0.20));
  }
}

}  // namespace

SceneDescription LowTexturePreset(uint64_t seed) {
  PresetBuilder p("low_texture", seed);
  auto& r = p.rng;
  const int n = 2 + r.Index(2);  // two or three rooms in a row
  const double D = r.Uniform(4.4, 5.4);
  std::vector<double> xs{0.0};
  for (int i = 0; i < n; ++i) xs.push_back(xs.back() + r.Uniform(4.4, 6.0));
  std::vector<double> door_at(static_cast<size_t>(n), 0.0);
  for (int i = 0; i < n; ++i) {
    p.Wall({xs[i], 0}, {xs[i + 1], 0});
    p.Wall({xs[i + 1], D}, {xs[i], D});
  }
  p.Wall({0, D}, {0, 0});
  p.Wall({xs[n], 0}, {xs[n], D});
  for (int i = 1; i < n; ++i) {
    auto& w = p.Wall({xs[i], 0}, {xs[i], D});
    door_at[i] = r.Uniform(0.8, D - 1.7);
    PresetBuilder::Door(w, door_at[i], 0.9);
  }
  // Plain paint: one colour for all walls, the nearly textureless material.
  const Vector3d paint = p.Tint(p.wall_color, 0.02);
  for (auto& wall : p.d.walls) {
    wall.material = Material::kPlain;
    wall.color = paint;
  }
  for (int i = 0; i < n; ++i) {
    p.Room("room_" + std::to_string(i), "room", PresetBuilder::Rect(xs[i], 0, xs[i + 1], D));
  }
  for (int i = 0; i < n; ++i) {
    std::vector<Side> sides = RectSides(xs[i], 0, xs[i + 1], D);
    // Door spans: side 1 is x = xs[i + 1] from y = 0 up, side 3 is x = xs[i] from y = D down.
    if (i + 1 < n) sides[1].doors.emplace_back(door_at[i + 1], door_at[i + 1] + 0.9);
    if (i > 0) sides[3].doors.emplace_back(D - door_at[i] - 0.9, D - door_at[i]);
    FewObjects(p, sides, xs[i], 0, xs[i + 1], D);
    for (const Side& side : sides) WallFittings(p, side);
  }
  return p.d;
}

}  // namespace strux::synth::preset_detail
