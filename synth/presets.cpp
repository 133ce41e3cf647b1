#include "synth/presets.hpp"

#include <cmath>
#include <stdexcept>

#include "synth/preset_builder.hpp"

namespace strux::synth {

namespace {

using preset_detail::PresetBuilder;
using preset_detail::V2;
using preset_detail::Vector2d;
using preset_detail::Vector3d;

SceneDescription Room(uint64_t seed) {
  PresetBuilder p("room", seed);
  const double W = 5.0 + p.rng.Uniform(-0.4, 0.4), D = 4.0 + p.rng.Uniform(-0.3, 0.3);
  p.WallLoop(PresetBuilder::Rect(0, 0, W, D));
  PresetBuilder::Window(p.d.walls[0], p.rng.Uniform(0.8, W - 2.2));
  p.Room("room", "room", PresetBuilder::Rect(0, 0, W, D));
  p.Table(W * p.rng.Uniform(0.45, 0.6), D * p.rng.Uniform(0.4, 0.55), p.rng.Uniform(-15, 15));
  p.Cupboard(p.rng.Uniform(0.7, W - 0.7), D - 0.26, 0.0);  // back against the y = D wall
  p.Bed(0.71, D * 0.5, 90.0);                              // head against the x = 0 wall
  p.Chair(W - 0.6, 0.6, p.rng.Uniform(0, 90));
  // A closed door leaf against the x = W wall.
  p.Box(SemanticClass::kDoor, {W - 0.021, D * 0.5, 1.025}, {0.04, 0.9, 2.05}, 0.0, Material::kWood,
        Vector3d(0.55, 0.36, 0.22));
  return p.d;
}

SceneDescription Apartment(uint64_t seed) {
  PresetBuilder p("apartment", seed);
  auto& r = p.rng;
  const double wa = 5.0 + r.Uniform(-0.3, 0.3), wb = 4.0 + r.Uniform(-0.3, 0.3);
  const double ha = 4.0 + r.Uniform(-0.3, 0.3), cw = r.Uniform(1.3, 1.6);
  const double hc = 3.6 + r.Uniform(-0.2, 0.2), wc = 4.5 + r.Uniform(-0.3, 0.3);
  const double X = wa + wb, y1 = ha, y2 = ha + cw, y3 = ha + cw + hc;
  // Outer walls, split where rooms meet so every wall segment faces one room.
  auto& a_bottom = p.Wall({0, 0}, {wa, 0});
  PresetBuilder::Window(a_bottom, r.Uniform(0.8, wa - 2.2));
  p.Wall({wa, 0}, {X, 0});
  p.Wall({X, 0}, {X, y1});
  p.Wall({X, y1}, {X, y2});
  p.Wall({X, y2}, {wc, y2});
  p.Wall({wc, y2}, {wc, y3});
  auto& c_top = p.Wall({wc, y3}, {0, y3});
  PresetBuilder::Window(c_top, r.Uniform(0.8, wc - 2.2));
  p.Wall({0, y3}, {0, y2});
  p.Wall({0, y2}, {0, y1});
  p.Wall({0, y1}, {0, 0});
  // Interior walls with doors into the corridor.
  p.Wall({wa, 0}, {wa, y1});
  auto& a_top = p.Wall({0, y1}, {wa, y1});
  PresetBuilder::Door(a_top, r.Uniform(1.5, wa - 1.2));
  auto& b_top = p.Wall({wa, y1}, {X, y1});
  PresetBuilder::Door(b_top, r.Uniform(0.4, wb - 1.4));
  auto& c_bottom = p.Wall({0, y2}, {wc, y2});
  PresetBuilder::Door(c_bottom, r.Uniform(0.5, wc - 1.5));
  p.Room("living", "room", PresetBuilder::Rect(0, 0, wa, y1));
  p.Room("bedroom", "room", PresetBuilder::Rect(wa, 0, X, y1));
  p.Room("corridor", "corridor", PresetBuilder::Rect(0, y1, X, y2));
  p.Room("study", "room", PresetBuilder::Rect(0, y2, wc, y3));
  p.Table(wa * 0.5, y1 * 0.45, r.Uniform(-10, 10));
  p.Chair(wa * 0.5 - 0.3, y1 * 0.45 - 0.75, r.Uniform(0, 90));
  p.Cupboard(0.26, y1 * 0.5, 90.0, 1.2);
  p.Bed(X - 1.0 - 0.01, 0.71 + 0.01, 0.0);
  p.Cupboard(X - 0.26, y1 - 1.2, 90.0);
  p.Table(wc * 0.6, y2 + hc * 0.5, 90.0 + r.Uniform(-10, 10), 1.4, 0.7);
  p.Cupboard(wc - 0.26, y3 - 0.8, 90.0, 1.0, 1.8);
  return p.d;
}

SceneDescription LRoom(uint64_t seed) {
  PresetBuilder p("l_room", seed);
  auto& r = p.rng;
  const double a = 6.0 + r.Uniform(-0.4, 0.4), b = 6.0 + r.Uniform(-0.4, 0.4);
  const double ca = 3.0 + r.Uniform(-0.3, 0.3), cb = 3.0 + r.Uniform(-0.3, 0.3);
  const std::vector<V2> poly{{0, 0}, {a, 0}, {a, cb}, {ca, cb}, {ca, b}, {0, b}};
  p.WallLoop(poly);
  PresetBuilder::Window(p.d.walls[0], r.Uniform(0.8, a - 2.2));
  p.Room("l_room", "room", poly);
  p.Table(ca * 0.5, cb * 0.5, r.Uniform(-20, 20));
  p.Cupboard(a - 1.0, 0.26, 0.0);
  p.Cupboard(0.26, b - 1.0, 90.0);
  p.Chair(ca * 0.5, b - 1.0, r.Uniform(0, 90));
  return p.d;
}

SceneDescription Corridors(uint64_t seed) {
  PresetBuilder p("corridors", seed);
  auto& r = p.rng;
  const double L = 14.0 + r.Uniform(-1, 1), W = 10.0 + r.Uniform(-1, 1), c = r.Uniform(1.5, 1.9);
  // Outer walls split at the corridor regions (each piece faces one corridor).
  p.Wall({0, 0}, {L, 0});
  p.Wall({L, 0}, {L, c});
  p.Wall({L, c}, {L, W - c});
  p.Wall({L, W - c}, {L, W});
  p.Wall({L, W}, {0, W});
  p.Wall({0, W}, {0, W - c});
  p.Wall({0, W - c}, {0, c});
  p.Wall({0, c}, {0, 0});
  // The inner block (its outward sides face the corridors).
  p.WallLoop(PresetBuilder::Rect(c, c, L - c, W - c));
  p.Room("south", "corridor", PresetBuilder::Rect(0, 0, L, c));
  p.Room("east", "corridor", PresetBuilder::Rect(L - c, c, L, W - c));
  p.Room("north", "corridor", PresetBuilder::Rect(0, W - c, L, W));
  p.Room("west", "corridor", PresetBuilder::Rect(0, c, c, W - c));
  // Distinct wall colours per side help loop closure.
  for (size_t i = 0; i < p.d.walls.size(); ++i) p.d.walls[i].color = p.Tint(p.wall_color, 0.12);
  p.Cupboard(L * 0.3, W - 0.26, 0.0, 1.2, 1.0);
  p.Cupboard(L - 0.26, W * 0.5, 90.0, 1.0, 1.2);
  p.Box(SemanticClass::kOther, {L * 0.6, 0.25, 0.4}, {0.8, 0.4, 0.8}, 0.0, Material::kPaint,
        Vector3d(0.7, 0.3, 0.25));
  const double h = c / 2 + 0.05;
  p.d.waypoints = {{h, h},         {L * 0.5, h},     {L - h, h}, {L - h, W * 0.5},
                   {L - h, W - h}, {L * 0.5, W - h}, {h, W - h}, {h, W * 0.5}};
  p.d.waypoints_loop = true;
  return p.d;
}

SceneDescription Curved(uint64_t seed) {
  PresetBuilder p("curved", seed);
  auto& r = p.rng;
  const double W = 6.0 + r.Uniform(-0.3, 0.3), D = 5.0 + r.Uniform(-0.3, 0.3);
  const double R = 2.5 + r.Uniform(-0.3, 0.3);
  const int n = 24;
  p.Wall({0, 0}, {W, 0});
  p.Wall({W, 0}, {W, D - R});
  WallSpec arc;
  arc.is_arc = true;
  arc.arc_center = {W - R, D - R};
  arc.arc_radius_m = R;
  arc.arc_start_deg = 0.0;
  arc.arc_end_deg = 90.0;
  arc.arc_segments = n;
  arc.color = p.Tint(Vector3d(0.75, 0.80, 0.88));
  p.d.walls.push_back(arc);
  p.Wall({W - R, D}, {0, D});
  p.Wall({0, D}, {0, 0});
  std::vector<V2> floor{{0, 0}, {W, 0}};
  for (int k = 0; k <= n; ++k) {
    const double t = 0.5 * M_PI * k / n;
    floor.push_back(arc.arc_center + R * V2(std::cos(t), std::sin(t)));
  }
  floor.push_back({0, D});
  p.Room("curved", "room", floor);
  p.Table(W * 0.4, D * 0.45, r.Uniform(-15, 15));
  p.Cupboard(0.26, D * 0.5, 90.0);
  return p.d;
}

SceneDescription Glass(uint64_t seed) {
  PresetBuilder p("glass", seed);
  auto& r = p.rng;
  const double W = 5.5 + r.Uniform(-0.4, 0.4), D = 4.0 + r.Uniform(-0.3, 0.3);
  p.WallLoop(PresetBuilder::Rect(0, 0, W, D));
  p.d.walls[0].material = Material::kGlass;  // the y = 0 wall
  p.d.walls[0].color = Vector3d(0.55, 0.70, 0.85);
  p.Room("glass", "room", PresetBuilder::Rect(0, 0, W, D));
  p.Table(W * 0.5, D * 0.5, r.Uniform(-15, 15));
  p.Cupboard(W * 0.3, D - 0.26, 0.0);
  p.Chair(W * 0.7, D * 0.3, r.Uniform(0, 90));
  return p.d;
}

}  // namespace

std::vector<std::string> PresetNames() {
  return {"room",  "apartment", "l_room",  "corridors",     "curved", "glass",
          "doors", "furnished", "kitchen", "long_corridor", "loop",   "low_texture"};
}

SceneDescription MakePreset(const std::string& name, uint64_t seed) {
  if (name == "room") return Room(seed);
  if (name == "apartment") return Apartment(seed);
  if (name == "l_room") return LRoom(seed);
  if (name == "corridors") return Corridors(seed);
  if (name == "curved") return Curved(seed);
  if (name == "glass") return Glass(seed);
  if (name == "doors") return preset_detail::DoorsPreset(seed);
  if (name == "furnished") return preset_detail::FurnishedPreset(seed);
  if (name == "kitchen") return preset_detail::KitchenPreset(seed);
  if (name == "long_corridor") return preset_detail::LongCorridorPreset(seed);
  if (name == "loop") return preset_detail::LoopPreset(seed);
  if (name == "low_texture") return preset_detail::LowTexturePreset(seed);
  std::string valid;
  for (const auto& n : PresetNames()) valid += (valid.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown preset '" + name + "' (valid: " + valid + ")");
}

}  // namespace strux::synth
