#pragma once
/// \file preset_builder.hpp
/// Internal to the presets (synth/presets*.cpp): the helper that writes scene descriptions
/// compactly, and the presets defined outside presets.cpp. Not part of the public API.

#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "synth/random.hpp"
#include "synth/scene.hpp"

namespace strux::synth::preset_detail {

using Eigen::Vector2d;
using Eigen::Vector3d;
using V2 = Vector2d;

/// Small helpers to write presets compactly (world frame: z up, floor at z = 0, metres).
struct PresetBuilder {
  SceneDescription d;   ///< The description being built.
  Rng rng;              ///< The preset's one generator.
  Vector3d wall_color;  ///< Base wall colour, RGB in [0, 1].

  /// The builder of the original presets (their generator is seeded from `seed` and the name).
  PresetBuilder(const std::string& name, uint64_t seed)
      : PresetBuilder(name, seed, seed * 7919 + name.size()) {}
  /// A builder whose generator is seeded with `rng_seed`; draws the ceiling height
  /// (2.5..3 m) and the wall colour first.
  PresetBuilder(const std::string& name, uint64_t seed, uint64_t rng_seed) : rng(rng_seed) {
    d.name = name;
    d.seed = seed;
    d.ceiling_height_m = rng.Uniform(2.5, 3.0);
    static const Vector3d kPalette[] = {{0.86, 0.84, 0.78},
                                        {0.80, 0.84, 0.86},
                                        {0.88, 0.80, 0.72},
                                        {0.78, 0.84, 0.76},
                                        {0.90, 0.88, 0.86}};
    wall_color = kPalette[rng.Index(5)];
  }
  /// `c` with each channel moved by up to +-amount, clamped to [0.05, 0.98].
  Vector3d Tint(const Vector3d& c, double amount = 0.06) {
    return (c + Vector3d(rng.Uniform(-amount, amount), rng.Uniform(-amount, amount),
                         rng.Uniform(-amount, amount)))
        .cwiseMax(0.05)
        .cwiseMin(0.98);
  }
  /// Adds a straight wall from `a` to `b` (x, y metres); the reference is valid until the next
  /// wall is added.
  WallSpec& Wall(const V2& a, const V2& b) {
    WallSpec w;
    w.from = a;
    w.to = b;
    w.color = Tint(wall_color, 0.03);
    d.walls.push_back(w);
    return d.walls.back();
  }
  /// Adds a door opening `offset` metres along `w` from its start.
  static void Door(WallSpec& w, double offset, double width = 0.9, double top = 2.05) {
    w.openings.push_back({"door", offset, width, 0.0, top});
  }
  /// Adds a window opening `offset` metres along `w` from its start.
  static void Window(WallSpec& w, double offset, double width = 1.2, double bottom = 0.9,
                     double top = 2.1) {
    w.openings.push_back({"window", offset, width, bottom, top});
  }
  /// Closed polygon of walls through `pts` (in order).
  void WallLoop(const std::vector<V2>& pts) {
    for (size_t i = 0; i < pts.size(); ++i) Wall(pts[i], pts[(i + 1) % pts.size()]);
  }
  /// Adds a room or corridor with a random wood or tile floor.
  RoomSpec& Room(const std::string& name, const std::string& type, std::vector<V2> floor) {
    RoomSpec r;
    r.name = name;
    r.type = type;
    r.floor = std::move(floor);
    const int kind = rng.Index(3);
    r.floor_material = kind == 0 ? Material::kTiles : Material::kWood;
    r.floor_color = kind == 0 ? Tint(Vector3d(0.70, 0.68, 0.62)) : Tint(Vector3d(0.55, 0.38, 0.24));
    d.rooms.push_back(r);
    return d.rooms.back();
  }
  /// The rectangle [x0, x1] x [y0, y1] as a counter-clockwise polygon, metres.
  static std::vector<V2> Rect(double x0, double y0, double x1, double y1) {
    return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  }
  /// Adds a box (centre and full size in metres, yaw about z in degrees) with a tinted colour.
  void Box(SemanticClass cls, const Vector3d& center, const Vector3d& size, double yaw_deg,
           Material mat, const Vector3d& color) {
    d.boxes.push_back({cls, center, size, yaw_deg, mat, Tint(color)});
  }
  /// A table: top slab and four legs, centred at (x, y).
  void Table(double x, double y, double yaw_deg, double w = 1.2, double dpt = 0.8,
             double h = 0.75) {
    const Vector3d wood(0.62, 0.45, 0.30);
    Box(SemanticClass::kTable, {x, y, h - 0.02}, {w, dpt, 0.04}, yaw_deg, Material::kWood, wood);
    const double c = std::cos(yaw_deg * M_PI / 180), s = std::sin(yaw_deg * M_PI / 180);
    for (int i = 0; i < 4; ++i) {
      const double lx = (i & 1 ? 1 : -1) * (w / 2 - 0.06), ly = (i & 2 ? 1 : -1) * (dpt / 2 - 0.06);
      Box(SemanticClass::kTable, {x + c * lx - s * ly, y + s * lx + c * ly, (h - 0.04) / 2},
          {0.05, 0.05, h - 0.04}, yaw_deg, Material::kWood, wood);
    }
  }
  /// A tall cupboard with its back against a wall, front facing `yaw_deg` + 90 degrees.
  void Cupboard(double x, double y, double yaw_deg, double w = 1.0, double h = 2.0) {
    Box(SemanticClass::kCabinet, {x, y, h / 2}, {w, 0.5, h}, yaw_deg, Material::kPlain,
        Vector3d(0.80, 0.78, 0.74));
  }
  /// A bed (2 x 1.4 x 0.5 m) centred at (x, y).
  void Bed(double x, double y, double yaw_deg) {
    Box(SemanticClass::kBed, {x, y, 0.25}, {2.0, 1.4, 0.5}, yaw_deg, Material::kPaint,
        Vector3d(0.35, 0.45, 0.65));
  }
  /// A chair as one 0.45 m cube centred at (x, y) (the original presets' chair).
  void Chair(double x, double y, double yaw_deg) {
    Box(SemanticClass::kChair, {x, y, 0.225}, {0.45, 0.45, 0.45}, yaw_deg, Material::kWood,
        Vector3d(0.40, 0.28, 0.18));
  }
};

/// "doors": a hall with doors into two or three side rooms and one end room (synth/presets.hpp).
SceneDescription DoorsPreset(uint64_t seed);
/// "furnished": a living room and a study with chairs, plants and shelves along the walls.
SceneDescription FurnishedPreset(uint64_t seed);
/// "kitchen": lower cabinets under a counter top in an L, U or galley, optional upper cabinets.
SceneDescription KitchenPreset(uint64_t seed);
/// "long_corridor": a 25-40 m corridor with side rooms, walked down and back (presets_slam.cpp).
SceneDescription LongCorridorPreset(uint64_t seed);
/// "loop": a ring of four or six rooms joined by doors, walked around to the start.
SceneDescription LoopPreset(uint64_t seed);
/// "low_texture": two or three rooms in a row with plain, nearly textureless walls.
SceneDescription LowTexturePreset(uint64_t seed);

}  // namespace strux::synth::preset_detail
