/// \file presets_furnished.cpp
/// The presets made as test material for walls that the view splits: "doors" (one wall plane
/// split by a door opening), "furnished" (chairs, plants and shelves standing in front of walls)
/// and "kitchen" (lower cabinets under a counter top in front of a wall, optional upper cabinets).
/// Every piece of furniture is a box of a non-building class, so the ground truth never calls it
/// wall or floor.

#include <algorithm>
#include <cmath>

#include "synth/preset_builder.hpp"

namespace strux::synth::preset_detail {

namespace {

constexpr double kDeg = M_PI / 180.0;

/// A straight wall seen from one room: start `a`, unit tangent `t`, unit normal `n` into the
/// room, length in metres.
struct WallLine {
  V2 a = V2::Zero();
  V2 t = V2::UnitX();
  V2 n = V2::UnitY();
  double length = 0.0;

  /// World (x, y) `s` metres along the wall and `off` metres into the room.
  V2 At(double s, double off) const { return a + s * t + off * n; }
  /// Yaw (degrees) of a box whose local x runs along the wall.
  double YawDeg() const { return std::atan2(t.y(), t.x()) / kDeg; }
  /// Yaw (degrees) of the direction into the room.
  double InwardDeg() const { return std::atan2(n.y(), n.x()) / kDeg; }
};

/// The wall from `a` to `b` seen from the side of `inside` (a point in the room), metres.
WallLine Line(const V2& a, const V2& b, const V2& inside) {
  WallLine w;
  w.a = a;
  w.length = (b - a).norm();
  w.t = (b - a) / w.length;
  w.n = V2(-w.t.y(), w.t.x());
  if ((inside - a).dot(w.n) < 0) w.n = -w.n;
  return w;
}

/// A box of one colour (no per-box tint), centre and full size in metres, yaw in degrees.
void Solid(PresetBuilder& p, SemanticClass cls, const Vector3d& center, const Vector3d& size,
           double yaw_deg, Material mat, const Vector3d& color) {
  p.d.boxes.push_back({cls, center, size, yaw_deg, mat, color});
}

/// A box against wall `w`: along-wall span starting at `s0` (metres), `off` metres from the wall,
/// size (along, across, height) in metres, bottom at `z0` metres.
void WallBox(PresetBuilder& p, const WallLine& w, SemanticClass cls, double s0, double off,
             double z0, const Vector3d& size, Material mat, const Vector3d& color) {
  const V2 c = w.At(s0 + 0.5 * size.x(), off + 0.5 * size.y());
  Solid(p, cls, {c.x(), c.y(), z0 + 0.5 * size.z()}, size, w.YawDeg(), mat, color);
}

/// A chair with four legs and a backrest centred at `c` (x, y metres); the sitter faces
/// `facing_deg` (degrees from +x), the backrest is behind the seat.
void ChairWithBack(PresetBuilder& p, const V2& c, double facing_deg) {
  static const Vector3d kColors[] = {{0.40, 0.28, 0.18}, {0.20, 0.22, 0.25}, {0.70, 0.20, 0.15}};
  const Vector3d color = p.Tint(kColors[p.rng.Index(3)]);
  const Material mat = p.rng.Index(2) ? Material::kWood : Material::kPlain;
  const V2 f(std::cos(facing_deg * kDeg), std::sin(facing_deg * kDeg)), l(-f.y(), f.x());
  Solid(p, SemanticClass::kChair, {c.x(), c.y(), 0.45}, {0.45, 0.45, 0.04}, facing_deg, mat, color);
  for (int i = 0; i < 4; ++i) {
    const V2 q = c + (i & 1 ? 0.19 : -0.19) * f + (i & 2 ? 0.19 : -0.19) * l;
    Solid(p, SemanticClass::kChair, {q.x(), q.y(), 0.215}, {0.04, 0.04, 0.43}, facing_deg, mat,
          color);
  }
  const V2 b = c - 0.205 * f;
  Solid(p, SemanticClass::kChair, {b.x(), b.y(), 0.69}, {0.04, 0.45, 0.44}, facing_deg, mat, color);
}

/// A potted plant at `c` (x, y metres), `height` metres tall: a pot and either a cone-ish stack
/// of turned boxes or an octagonal column (two boxes 45 degrees apart), class "other".
void Plant(PresetBuilder& p, const V2& c, double height) {
  auto& r = p.rng;
  const double pot = r.Uniform(0.26, 0.36), pot_h = r.Uniform(0.25, 0.35);
  const Vector3d terracotta(0.62, 0.35, 0.22), green(0.25, 0.45, 0.20);
  const double pot_yaw = r.Uniform(0, 90);
  Solid(p, SemanticClass::kOther, {c.x(), c.y(), 0.5 * pot_h}, {pot, pot, pot_h}, pot_yaw,
        Material::kPlain, p.Tint(terracotta));
  const double top = std::max(height, pot_h + 0.3);
  if (r.Index(2) == 0) {
    const int tiers = 3 + r.Index(3);
    const double step = (top - pot_h) / tiers;
    for (int k = 0; k < tiers; ++k) {
      // Tiers narrow from 0.5 to 0.2 m (half diagonal <= 0.39 m: clear of the wall behind).
      const double w = (0.5 - 0.3 * k / std::max(1, tiers - 1)) * r.Uniform(0.85, 1.1);
      const double yaw = r.Uniform(0, 90);
      Solid(p, SemanticClass::kOther, {c.x(), c.y(), pot_h + (k + 0.5) * step}, {w, w, 1.3 * step},
            yaw, Material::kPaint, p.Tint(green, 0.08));
    }
    return;
  }
  const double w = r.Uniform(0.32, 0.45), yaw = r.Uniform(0, 90);
  const Vector3d leaf = p.Tint(green, 0.08);
  for (double turn : {0.0, 45.0}) {
    Solid(p, SemanticClass::kOther, {c.x(), c.y(), 0.5 * (pot_h + top)}, {w, w, top - pot_h},
          yaw + turn, Material::kPaint, leaf);
  }
}

/// Books standing on a board: groups of random width and colour between `s0` and `s1` along
/// `w`, on a board at `z` metres, at most `max_h` metres tall, at the front of a shelf `depth`
/// metres deep whose back is `off` metres from the wall.
void Books(PresetBuilder& p, const WallLine& w, double s0, double s1, double z, double max_h,
           double off, double depth) {
  static const Vector3d kColors[] = {{0.60, 0.15, 0.12},
                                     {0.15, 0.25, 0.50},
                                     {0.85, 0.80, 0.65},
                                     {0.20, 0.40, 0.25},
                                     {0.25, 0.20, 0.18}};
  auto& r = p.rng;
  for (double s = s0; s < s1 - 0.06;) {
    if (r.Uniform() < 0.25) {
      s += r.Uniform(0.08, 0.3);
      continue;
    }
    const double bw = std::min(r.Uniform(0.08, 0.35), s1 - s);
    const double bh = r.Uniform(0.6, 1.0) * max_h, bd = r.Uniform(0.7, 0.95) * depth;
    WallBox(p, w, SemanticClass::kOther, s, off + depth - bd - 0.01, z, {bw, bd, bh},
            Material::kPlain, p.Tint(kColors[r.Index(5)], 0.05));
    s += bw + 0.01;
  }
}

/// A back-less bookcase against `w` from `s0` to `s0 + width` (metres), `height` metres tall:
/// side panels, a plinth and boards (class "shelves"), books on most levels (the wall shows
/// through between them).
void Bookcase(PresetBuilder& p, const WallLine& w, double s0, double width, double height) {
  static const Vector3d kColors[] = {{0.62, 0.45, 0.30}, {0.90, 0.90, 0.88}, {0.25, 0.22, 0.20}};
  auto& r = p.rng;
  const double depth = r.Uniform(0.28, 0.36), off = 0.01;
  const Vector3d color = p.Tint(kColors[r.Index(3)], 0.04);
  const SemanticClass cls = SemanticClass::kShelves;
  for (double s : {s0, s0 + width - 0.02}) {
    WallBox(p, w, cls, s, off, 0.0, {0.02, depth, height}, Material::kWood, color);
  }
  WallBox(p, w, cls, s0 + 0.02, off, 0.0, {width - 0.04, depth, 0.08}, Material::kWood, color);
  const int levels = std::max(3, static_cast<int>(height / 0.38));
  const double spacing = (height - 0.1) / levels;
  for (int k = 1; k <= levels; ++k) {
    const double z = 0.08 + k * spacing - 0.02;
    WallBox(p, w, cls, s0 + 0.02, off, z, {width - 0.04, depth, 0.02}, Material::kWood, color);
  }
  for (int k = 0; k < levels; ++k) {
    if (r.Uniform() < 0.2) continue;  // an empty level
    const double z = 0.08 + k * spacing;
    Books(p, w, s0 + 0.03, s0 + width - 0.03, z, std::min(0.3, spacing - 0.05), off, depth);
  }
}

/// One to three floating boards (class "shelves") on `w` from `s0` to `s0 + width` (metres),
/// the lowest 1.0..1.3 m above the floor, with a few small objects on them.
void WallShelf(PresetBuilder& p, const WallLine& w, double s0, double width) {
  auto& r = p.rng;
  const int boards = 1 + r.Index(3);
  const double depth = r.Uniform(0.2, 0.28), z0 = r.Uniform(1.0, 1.3), gap = r.Uniform(0.35, 0.45);
  const Vector3d color = p.Tint(Vector3d(0.62, 0.45, 0.30));
  for (int k = 0; k < boards; ++k) {
    const double z = z0 + k * gap;
    WallBox(p, w, SemanticClass::kShelves, s0, 0.01, z, {width, depth, 0.03}, Material::kWood,
            color);
    for (int j = r.Index(4); j > 0; --j) {
      const double ow = r.Uniform(0.08, 0.2);
      const double at = s0 + r.Uniform(0.02, width - ow - 0.02), oh = r.Uniform(0.08, 0.25);
      const Vector3d color = p.Tint(Vector3d(0.6, 0.6, 0.6), 0.3);
      WallBox(p, w, SemanticClass::kOther, at, 0.03, z + 0.03, {ow, std::min(ow, depth - 0.04), oh},
              Material::kPlain, color);
    }
  }
}

/// An along-wall interval [s0, s1] (metres) kept free of furniture (doors, windows).
struct Span {
  double s0, s1;
};

/// Which items FurnishWall may place (bit mask).
enum ItemKinds : int { kChairs = 1, kPlants = 2, kBookcases = 4, kWallShelves = 8, kAll = 15 };

/// Places a random row of chairs, plants, bookcases and wall shelves (the `kinds` allowed)
/// along `w`, 0.75 m clear of both ends and of the `blocked` spans; each slot is used with
/// probability `density`.
void FurnishWall(PresetBuilder& p, const WallLine& w, const std::vector<Span>& blocked, int kinds,
                 double density) {
  auto& r = p.rng;
  const double margin = 0.75;
  for (double s = margin + r.Uniform(0.0, 0.4);;) {
    const int kind = 1 << r.Index(4);
    const double width = kind == kChairs      ? 0.45
                         : kind == kPlants    ? 0.6
                         : kind == kBookcases ? r.Uniform(0.6, 1.2)
                                              : r.Uniform(0.7, 1.3);
    if (s + width > w.length - margin) break;
    const auto hit = std::find_if(blocked.begin(), blocked.end(),
                                  [&](const Span& b) { return s < b.s1 && s + width > b.s0; });
    if (hit != blocked.end()) {
      s = hit->s1 + 0.05;
      continue;
    }
    if ((kinds & kind) && r.Uniform() < density) {
      const double off = r.Uniform(0.1, 0.3);
      if (kind == kChairs) {
        ChairWithBack(p, w.At(s + 0.225, off + 0.225), w.InwardDeg() + r.Uniform(-25, 25));
      } else if (kind == kPlants) {
        Plant(p, w.At(s + 0.3, off + 0.3), r.Uniform(0.8, 1.7));
      } else if (kind == kBookcases) {
        Bookcase(p, w, s, width, r.Uniform(1.5, std::min(2.1, p.d.ceiling_height_m - 0.3)));
      } else {
        WallShelf(p, w, s, width);
      }
    }
    s += width + r.Uniform(0.25, 0.8);
  }
}

/// Adds a door to `w` (length `len`, metres) with at least 0.7 m of wall on both sides when the
/// wall is long enough (else centred). Returns the door's span along the wall.
Span DoorWithWallBothSides(PresetBuilder& p, WallSpec& w, double len) {
  const double width = p.rng.Uniform(0.85, 1.0), top = p.rng.Uniform(2.0, 2.1);
  const double lo = 0.7, hi = len - width - 0.7;
  const double offset = hi > lo ? p.rng.Uniform(lo, hi) : 0.5 * (len - width);
  PresetBuilder::Door(w, offset, width, top);
  return {offset, offset + width};
}

/// `span` along a wall of length `len` measured from its other end.
Span Reversed(const Span& span, double len) { return {len - span.s1, len - span.s0}; }

/// `span` widened by `m` metres on both sides.
Span Widened(const Span& span, double m) { return {span.s0 - m, span.s1 + m}; }

/// The side rooms of the "doors" preset above the hall (y from D to D + depth): walls, doors
/// (one into the hall each, some into the neighbour) and furniture along their back walls.
void DoorsSideRooms(PresetBuilder& p, const std::vector<double>& xs, double D, double depth) {
  const size_t n = xs.size() - 1;
  const double top = D + depth;
  std::vector<Span> into_hall(n);
  for (size_t k = 0; k < n; ++k) {
    const double len = xs[k + 1] - xs[k];
    into_hall[k] = DoorWithWallBothSides(p, p.Wall({xs[k], D}, {xs[k + 1], D}), len);
  }
  for (size_t k = 0; k < n; ++k) p.Wall({xs[k + 1], top}, {xs[k], top});
  p.Wall({0, top}, {0, D});
  p.Wall({xs[n], D}, {xs[n], top});
  for (size_t k = 1; k < n; ++k) {
    WallSpec& w = p.Wall({xs[k], D}, {xs[k], top});
    if (p.rng.Uniform() < 0.5) DoorWithWallBothSides(p, w, depth);
  }
  for (size_t k = 0; k < n; ++k) {
    const V2 mid(0.5 * (xs[k] + xs[k + 1]), D + 0.5 * depth);
    p.Room("side_" + std::to_string(k), "room", PresetBuilder::Rect(xs[k], D, xs[k + 1], top));
    FurnishWall(p, Line({xs[k], top}, {xs[k + 1], top}, mid), {}, kAll, 0.7);
  }
}

}  // namespace

SceneDescription DoorsPreset(uint64_t seed) {
  PresetBuilder p("doors", seed, Hash64(seed, 0xD0025ull));
  auto& r = p.rng;
  const double W = r.Uniform(6.0, 8.8), D = r.Uniform(4.0, 5.0);
  const double side_depth = r.Uniform(3.0, 3.6), end_width = r.Uniform(3.0, 3.8);
  const int n = W >= 8.0 ? 3 : 2;
  std::vector<double> xs{0.0};
  for (int k = 1; k < n; ++k) xs.push_back(W * k / n + r.Uniform(-0.15, 0.15));
  xs.push_back(W);
  // The hall (room 0: the walk starts there) and its end room behind the x = W wall.
  WallSpec& hall_bottom = p.Wall({0, 0}, {W, 0});
  PresetBuilder::Window(hall_bottom, r.Uniform(0.8, W - 2.2));
  p.Wall({0, D}, {0, 0});
  DoorWithWallBothSides(p, p.Wall({W, 0}, {W, D}), D);
  p.Wall({W, 0}, {W + end_width, 0});
  p.Wall({W + end_width, 0}, {W + end_width, D});
  p.Wall({W + end_width, D}, {W, D});
  p.Room("hall", "room", PresetBuilder::Rect(0, 0, W, D));
  p.Room("end", "room", PresetBuilder::Rect(W, 0, W + end_width, D));
  DoorsSideRooms(p, xs, D, side_depth);
  // A closed door leaf on the hall's x = 0 wall, chairs and plants along its y = 0 wall, a
  // cupboard in the end room.
  p.Box(SemanticClass::kDoor, {0.021, D * r.Uniform(0.35, 0.65), 1.025}, {0.04, 0.9, 2.05}, 0.0,
        Material::kWood, Vector3d(0.55, 0.36, 0.22));
  const V2 hall_mid(0.5 * W, 0.5 * D);
  // (Not within 2.5 m of the x = W wall, whose door is then seen unoccluded from the hall.)
  FurnishWall(p, Line({0, 0}, {W, 0}, hall_mid), {{W - 2.5, W}}, kChairs | kPlants, 0.6);
  p.Cupboard(W + end_width - 0.26, 0.5 * D, 90.0, r.Uniform(0.8, 1.2), r.Uniform(1.6, 2.1));
  return p.d;
}

SceneDescription FurnishedPreset(uint64_t seed) {
  PresetBuilder p("furnished", seed, Hash64(seed, 0xF0A11ull));
  auto& r = p.rng;
  const double W = r.Uniform(5.2, 6.5), D = r.Uniform(4.2, 5.0), Ws = r.Uniform(3.0, 3.8);
  const double window_at = r.Uniform(1.0, W - 2.4);
  PresetBuilder::Window(p.Wall({0, 0}, {W, 0}), window_at);
  p.Wall({W, 0}, {W + Ws, 0});
  p.Wall({W + Ws, 0}, {W + Ws, D});
  p.Wall({W + Ws, D}, {W, D});
  p.Wall({W, D}, {0, D});
  p.Wall({0, D}, {0, 0});
  const Span door = DoorWithWallBothSides(p, p.Wall({W, 0}, {W, D}), D);
  p.Room("living", "room", PresetBuilder::Rect(0, 0, W, D));
  p.Room("study", "room", PresetBuilder::Rect(W, 0, W + Ws, D));
  const V2 living(0.5 * W, 0.5 * D), study(W + 0.5 * Ws, 0.5 * D);
  const std::vector<Span> at_door{Widened(door, 0.5)};
  FurnishWall(p, Line({0, 0}, {W, 0}, living), {{window_at - 0.1, window_at + 1.3}}, kAll, 0.9);
  FurnishWall(p, Line({W, D}, {0, D}, living), {}, kAll, 0.9);
  FurnishWall(p, Line({0, D}, {0, 0}, living), {}, kAll, 0.9);
  FurnishWall(p, Line({W, 0}, {W, D}, living), at_door, kAll, 0.9);
  FurnishWall(p, Line({W, 0}, {W + Ws, 0}, study), {}, kAll, 0.9);
  FurnishWall(p, Line({W + Ws, 0}, {W + Ws, D}, study), {}, kAll, 0.9);
  FurnishWall(p, Line({W + Ws, D}, {W, D}, study), {}, kAll, 0.9);
  FurnishWall(p, Line({W, D}, {W, 0}, study), {Reversed(at_door[0], D)}, kAll, 0.9);
  // A table with two chairs in the middle of the living room.
  const double yaw = r.Uniform(-10, 10);
  p.Table(living.x(), living.y(), yaw);
  for (int side : {-1, 1}) {
    const double a = (yaw + 90.0 * side) * kDeg;
    ChairWithBack(p, living + 0.65 * V2(std::cos(a), std::sin(a)), yaw - 90.0 * side);
  }
  return p.d;
}

namespace {

/// The palette of cabinet fronts and of counter tops.
const Vector3d kFronts[] = {
    {0.92, 0.92, 0.90}, {0.45, 0.55, 0.50}, {0.62, 0.45, 0.30}, {0.30, 0.32, 0.36}};
const Vector3d kTops[] = {{0.85, 0.85, 0.82}, {0.20, 0.20, 0.22}, {0.55, 0.42, 0.30}};

/// Lower cabinets along `w` from `s0` to `s1` (metres): 0.6 m units (class "cabinet", vertical
/// fronts 0.59 m from the wall) on a recessed plinth, under a counter top (class "counter")
/// whose top is `counter_m` metres above the floor.
void LowerRun(PresetBuilder& p, const WallLine& w, double s0, double s1, double counter_m,
              const Vector3d& front, const Vector3d& top) {
  const double body_z0 = 0.1, body_h = counter_m - 0.04 - body_z0;
  for (double s = s0; s < s1 - 1e-6;) {
    double unit = std::min(0.6, s1 - s);
    if (s1 - s - unit < 0.3) unit = s1 - s;  // no sliver unit at the end
    WallBox(p, w, SemanticClass::kCabinet, s, 0.01, body_z0, {unit, 0.58, body_h}, Material::kPlain,
            front);
    WallBox(p, w, SemanticClass::kCabinet, s, 0.01, 0.0, {unit, 0.5, body_z0}, Material::kPlain,
            0.6 * front);
    s += unit;
  }
  WallBox(p, w, SemanticClass::kCounter, s0, 0.005, counter_m - 0.04, {s1 - s0, 0.63, 0.04},
          Material::kTiles, top);
}

/// Upper cabinets along `w` from `s0` to `s1` (metres), 0.35 m deep, bottom at `z0`, `height`
/// metres tall, with an optional gap of one unit (a hood, class "other") at `gap_s`.
void UpperRun(PresetBuilder& p, const WallLine& w, double s0, double s1, double z0, double height,
              const Vector3d& front, double gap_s) {
  for (double s = s0; s < s1 - 1e-6;) {
    double unit = std::min(0.6, s1 - s);
    if (s1 - s - unit < 0.3) unit = s1 - s;
    const bool hood = gap_s >= s && gap_s < s + unit;
    if (hood) {
      WallBox(p, w, SemanticClass::kOther, s + 0.05, 0.01, z0 + 0.25, {unit - 0.1, 0.45, 0.3},
              Material::kPlain, Vector3d(0.7, 0.7, 0.72));
    } else {
      WallBox(p, w, SemanticClass::kCabinet, s, 0.01, z0, {unit, 0.35, height}, Material::kPlain,
              front);
    }
    s += unit;
  }
}

/// A dining table with two to four chairs facing it, centred at `c` (x, y metres).
void DiningSet(PresetBuilder& p, const V2& c) {
  const double yaw = p.rng.Uniform(-8, 8);
  const double w = p.rng.Uniform(0.9, 1.3), dpt = p.rng.Uniform(0.75, 0.9);
  p.Table(c.x(), c.y(), yaw, w, dpt);
  const int chairs = 2 + p.rng.Index(3);
  for (int k = 0; k < chairs; ++k) {
    const double a = (yaw + 90.0 * (k % 2 ? 1 : -1) + (k >= 2 ? 90.0 : 0.0)) * kDeg;
    const double reach = (k >= 2 ? 0.5 * w : 0.5 * dpt) + 0.25;
    ChairWithBack(p, c + reach * V2(std::cos(a), std::sin(a)), a / kDeg + 180.0);
  }
}

}  // namespace

namespace {

/// Where the kitchen's counters run.
enum class KitchenLayout {
  kL,       ///< Along the y = D wall and down the x = 0 wall; a dining set in the room.
  kU,       ///< Along the y = D wall (full width) and down both side walls.
  kGalley,  ///< Along the y = D wall and the y = 0 wall (window over the counter).
};

/// The kitchen's random choices (metres).
struct KitchenPlan {
  double W, D, counter_m, run;  ///< Room size, counter top height, length of the y = D run.
  KitchenLayout layout;
  bool uppers;          ///< Upper cabinets over the y = D run.
  Vector3d front, top;  ///< Cabinet front and counter top colours.
};

/// The four walls of the kitchen, a window over the y = D run (no upper cabinets, 60 %) and
/// one in the y = 0 wall (over the counter in a galley; none in a U).
void KitchenWalls(PresetBuilder& p, const KitchenPlan& k) {
  auto& r = p.rng;
  const double H = p.d.ceiling_height_m, W = k.W, D = k.D, window_top = std::min(2.1, H - 0.3);
  WallSpec& back = p.Wall({W, D}, {0, D});
  if (!k.uppers && r.Uniform() < 0.6) {
    const double x0 = r.Uniform(0.3, k.run - 1.3);  // the window spans x0 .. x0 + 1 m
    back.openings.push_back({"window", W - x0 - 1.0, 1.0, k.counter_m + 0.15, window_top});
  }
  p.Wall({0, D}, {0, 0});
  WallSpec& front_wall = p.Wall({0, 0}, {W, 0});
  if (k.layout != KitchenLayout::kU) {
    const double bottom = k.layout == KitchenLayout::kGalley ? k.counter_m + 0.15 : 0.9;
    PresetBuilder::Window(front_wall, r.Uniform(0.8, W - 2.2), 1.2, bottom, window_top);
  }
  p.Wall({W, 0}, {W, D});
  p.Room("kitchen", "room", PresetBuilder::Rect(0, 0, W, D));
}

/// The counter runs, upper cabinets and tall unit of plan `k`.
void KitchenRuns(PresetBuilder& p, const KitchenPlan& k) {
  auto& r = p.rng;
  const double W = k.W, D = k.D, H = p.d.ceiling_height_m;
  const V2 mid(0.5 * W, 0.5 * D);
  const WallLine back = Line({0, D}, {W, D}, mid);
  LowerRun(p, back, 0.0, k.run, k.counter_m, k.front, k.top);
  if (k.layout != KitchenLayout::kGalley) {
    const double len = r.Uniform(1.2, D - 2.2);
    LowerRun(p, Line({0, D}, {0, 0}, mid), 0.62, 0.62 + len, k.counter_m, k.front, k.top);
  }
  if (k.layout == KitchenLayout::kU) {
    const double len = r.Uniform(1.2, D - 2.2);
    LowerRun(p, Line({W, D}, {W, 0}, mid), 0.62, 0.62 + len, k.counter_m, k.front, k.top);
  }
  if (k.layout == KitchenLayout::kGalley) {
    LowerRun(p, Line({0, 0}, {W, 0}, mid), 0.5, W - 0.5, k.counter_m, k.front, k.top);
  }
  if (k.uppers) {
    const double z0 = k.counter_m + r.Uniform(0.5, 0.6);
    const double height = std::min(r.Uniform(0.6, 0.75), H - 0.1 - z0);
    const double gap = r.Uniform() < 0.5 ? r.Uniform(0.6, k.run - 0.6) : -1.0;
    UpperRun(p, back, 0.0, k.run, z0, height, k.front, gap);
  }
  if (k.layout != KitchenLayout::kU && r.Uniform() < 0.6) {  // a tall unit after the run
    const double height = r.Uniform(1.75, 1.95);
    const Vector3d color = p.Tint(Vector3d(0.9, 0.9, 0.9));
    WallBox(p, back, SemanticClass::kCabinet, k.run + 0.02, 0.01, 0.0, {0.6, 0.65, height},
            Material::kPlain, color);
  }
}

}  // namespace

SceneDescription KitchenPreset(uint64_t seed) {
  PresetBuilder p("kitchen", seed, Hash64(seed, 0x4B17C4E7ull));
  auto& r = p.rng;
  KitchenPlan k;
  k.W = r.Uniform(4.4, 5.8);
  k.D = r.Uniform(3.8, 4.6);
  k.counter_m = r.Uniform(0.88, 0.92);
  const double pick = r.Uniform();
  k.layout =
      pick < 0.4 ? KitchenLayout::kL : (pick < 0.7 ? KitchenLayout::kU : KitchenLayout::kGalley);
  k.run = k.layout == KitchenLayout::kU ? k.W : r.Uniform(2.4, k.W - 1.3);
  k.uppers = r.Uniform() < 0.65;
  k.front = p.Tint(kFronts[r.Index(4)], 0.03);
  k.top = p.Tint(kTops[r.Index(3)], 0.03);
  KitchenWalls(p, k);
  KitchenRuns(p, k);
  // A closed door on a wall without counters; in the L layout a dining set and plants.
  const Vector3d door_size(0.04, 0.9, 2.05), wood(0.55, 0.36, 0.22);
  if (k.layout == KitchenLayout::kU) {
    p.Box(SemanticClass::kDoor, {r.Uniform(0.9, k.W - 0.9), 0.021, 1.025}, door_size, 90.0,
          Material::kWood, wood);
  } else {
    p.Box(SemanticClass::kDoor, {k.W - 0.021, r.Uniform(1.2, k.D - 1.2), 1.025}, door_size, 0.0,
          Material::kWood, wood);
  }
  if (k.layout == KitchenLayout::kL) {
    const double table_x = k.W * r.Uniform(0.55, 0.65), table_y = k.D * r.Uniform(0.42, 0.5);
    DiningSet(p, {table_x, table_y});
    FurnishWall(p, Line({0, 0}, {k.W, 0}, {0.5 * k.W, 0.5 * k.D}), {{table_x - 1.3, table_x + 1.3}},
                kPlants, 0.5);
  }
  return p.d;
}

}  // namespace strux::synth::preset_detail
