/// The presets made as test material for split walls: doors, furnished, kitchen.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "synth/presets.hpp"
#include "synth/renderer.hpp"
#include "synth/trajectory.hpp"
#include "test_util.hpp"

namespace strux::synth {
namespace {

using testing::LookAt;
using testing::SmallConfig;

const std::vector<std::string> kRichPresets{"doors", "furnished", "kitchen"};

bool IsBuildingClass(SemanticClass c) {
  return c == SemanticClass::kWall || c == SemanticClass::kFloor || c == SemanticClass::kCeiling ||
         c == SemanticClass::kWindow;
}

/// Component id per pixel of `instance` (-1 for furniture and no depth).
std::vector<int> ComponentImage(const GroundTruthScene& gt, const Image<uint16_t>& instance) {
  std::vector<int> out(instance.data.size(), -1);
  for (size_t i = 0; i < out.size(); ++i) {
    const GtSurface* s = instance.data[i] ? gt.Surface(instance.data[i]) : nullptr;
    if (s) out[i] = s->component_id;
  }
  return out;
}

/// Exact depth, no colour: fast renders whose labels are the ground truth.
RenderConfig ExactSmall() {
  RenderConfig c = SmallConfig();
  c.noise.enabled = false;
  c.render_color = false;
  return c;
}

/// True when some plane carries two wall components with at least `min_fraction` of the pixels
/// each (a wall seen on both sides of a door).
bool SplitWallInView(const GroundTruthScene& gt, const RenderedFrame& f, double min_fraction) {
  std::map<int, int> pixels;  // component -> pixels
  for (int c : ComponentImage(gt, f.instance)) {
    if (c >= 0 && gt.components[static_cast<size_t>(c)].type == "wall") ++pixels[c];
  }
  std::map<int, int> big_per_plane;
  for (const auto& [c, n] : pixels) {
    if (n >= min_fraction * static_cast<double>(f.instance.pixels()))
      ++big_per_plane[gt.components[static_cast<size_t>(c)].plane_id];
  }
  for (const auto& [plane, n] : big_per_plane) {
    if (n >= 2) return true;
  }
  return false;
}

/// True when some image row shows a wall component, then furniture, then the same component
/// again (each run at least 3 pixels): furniture standing in front of the wall splits it.
bool FurnitureSplitsWall(const GroundTruthScene& gt, const RenderedFrame& f) {
  const std::vector<int> comp = ComponentImage(gt, f.instance);
  const int W = f.instance.width;
  for (int v = 0; v < f.instance.height; v += 2) {
    // Runs of (kind, length): kind = wall component id, -2 furniture, -3 anything else.
    std::vector<std::pair<int, int>> runs;
    for (int u = 0; u < W; ++u) {
      const size_t i = static_cast<size_t>(v) * W + u;
      const auto cls = static_cast<SemanticClass>(f.label.data[i]);
      const int kind = cls == SemanticClass::kWall                             ? comp[i]
                       : (cls == SemanticClass::kNone || IsBuildingClass(cls)) ? -3
                                                                               : -2;
      if (!runs.empty() && runs.back().first == kind) {
        ++runs.back().second;
      } else {
        runs.emplace_back(kind, 1);
      }
    }
    for (size_t k = 0; k + 2 < runs.size(); ++k) {
      if (runs[k].first >= 0 && runs[k + 1].first == -2 && runs[k + 2].first == runs[k].first &&
          runs[k].second >= 3 && runs[k + 1].second >= 3 && runs[k + 2].second >= 3)
        return true;
    }
  }
  return false;
}

/// Fraction of the rendered frames (every `step`-th pose of a `frames`-pose walk) for which
/// `pred` holds.
template <typename Pred>
double FractionOfWalk(const std::string& preset, uint64_t seed, int frames, int step, Pred pred) {
  const SceneModel m = BuildScene(MakePreset(preset, seed));
  TrajectoryConfig tc;
  tc.frames = frames;
  const Trajectory t = GenerateTrajectory(m, tc, seed);
  Renderer r(m, ExactSmall());
  int n = 0, hits = 0;
  for (size_t i = 0; i < t.T_world_camera.size(); i += static_cast<size_t>(step), ++n) {
    hits += pred(m.ground_truth, r.Render(t.T_world_camera[i], i)) ? 1 : 0;
  }
  return static_cast<double>(hits) / n;
}

TEST(SynthRichPresets, ListedBuiltAndWalkableForManySeeds) {
  const auto names = PresetNames();
  for (const auto& name : kRichPresets) {
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
    for (uint64_t seed = 1; seed <= 10; ++seed) {
      SCOPED_TRACE(name + " seed " + std::to_string(seed));
      const SceneDescription d = MakePreset(name, seed);
      EXPECT_EQ(d.name, name);
      const SceneModel m = BuildScene(d);
      TrajectoryConfig tc;
      tc.frames = 300;
      EXPECT_NO_THROW(GenerateTrajectory(m, tc, seed));
    }
  }
}

/// The ground truth classes furniture as furniture: only wall, floor, ceiling and glass
/// surfaces belong to components (of the matching type), nothing else has a plane or component.
TEST(SynthRichPresets, FurnitureIsNeverABuildingComponent) {
  const std::map<SemanticClass, std::string> type_of{{SemanticClass::kWall, "wall"},
                                                     {SemanticClass::kFloor, "floor"},
                                                     {SemanticClass::kCeiling, "ceiling"},
                                                     {SemanticClass::kWindow, "window"}};
  for (const auto& name : PresetNames()) {
    for (uint64_t seed = 1; seed <= 5; ++seed) {
      SCOPED_TRACE(name + " seed " + std::to_string(seed));
      const SceneModel m = BuildScene(MakePreset(name, seed));
      for (const auto& s : m.ground_truth.surfaces) {
        if (IsBuildingClass(s.cls)) {
          ASSERT_GE(s.component_id, 0) << "surface " << s.id;
          EXPECT_EQ(m.ground_truth.components[static_cast<size_t>(s.component_id)].type,
                    type_of.at(s.cls));
        } else {
          EXPECT_EQ(s.component_id, -1) << "surface " << s.id << " " << ToString(s.cls);
          EXPECT_EQ(s.plane_id, -1) << "surface " << s.id;
        }
      }
      for (const auto& b : m.description.boxes) EXPECT_FALSE(IsBuildingClass(b.cls));
    }
  }
  // The new presets carry the furniture they are made for.
  const std::map<std::string, std::vector<SemanticClass>> expected{
      {"doors", {SemanticClass::kDoor, SemanticClass::kCabinet}},
      {"furnished",
       {SemanticClass::kChair, SemanticClass::kShelves, SemanticClass::kOther,
        SemanticClass::kTable}},
      {"kitchen", {SemanticClass::kCabinet, SemanticClass::kCounter, SemanticClass::kDoor}}};
  for (const auto& [name, classes] : expected) {
    std::set<SemanticClass> seen;
    for (const auto& b : MakePreset(name, 1).boxes) seen.insert(b.cls);
    for (SemanticClass c : classes) EXPECT_TRUE(seen.count(c)) << name << " " << ToString(c);
  }
}

/// The world plane of wall `w` on the side of normal `n` (x, y), as its ground-truth plane id.
int WallPlaneId(const GroundTruthScene& gt, const WallSpec& w, const Eigen::Vector2d& n) {
  const Plane p = Plane::FromPointNormal({w.from.x(), w.from.y(), 0.0}, {n.x(), n.y(), 0.0});
  for (size_t i = 0; i < gt.planes.size(); ++i) {
    if (gt.planes[i].normal.dot(p.normal) > 1 - 1e-9 && std::abs(gt.planes[i].d - p.d) < 1e-6)
      return static_cast<int>(i);
  }
  return -1;
}

/// From 2 m in front of every door of the "doors" preset (both sides), the wall the door is in
/// is seen as two components on one plane, left and right of the opening, each on at least 3 %
/// of the image, and the opening itself shows something behind that plane.
TEST(SynthDoorsPreset, OneWallPlaneOnBothSidesOfEveryDoor) {
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    const SceneModel m = BuildScene(MakePreset("doors", seed));
    const auto& gt = m.ground_truth;
    Renderer r(m, ExactSmall());
    int views = 0;
    for (const auto& w : m.description.walls) {
      const Eigen::Vector2d t = (w.to - w.from).normalized(), nl(-t.y(), t.x());
      for (const auto& op : w.openings) {
        if (op.type != "door") continue;
        const Eigen::Vector2d c = w.from + (op.offset_m + 0.5 * op.width_m) * t;
        for (const Eigen::Vector2d& n : {nl, Eigen::Vector2d(-nl)}) {
          const Eigen::Vector2d eye = c + 2.0 * n;
          if (m.RoomAt(eye) < 0) continue;
          SCOPED_TRACE("seed " + std::to_string(seed) + " door at (" + std::to_string(c.x()) +
                       ", " + std::to_string(c.y()) + ")");
          const int plane = WallPlaneId(gt, w, n);
          ASSERT_GE(plane, 0);
          const RenderedFrame f = r.Render(LookAt({eye.x(), eye.y(), 1.4}, {c.x(), c.y(), 1.0}), 1);
          const std::vector<int> comp = ComponentImage(gt, f.instance);
          std::map<int, std::pair<double, int>> on_plane;  // component -> (sum of u, pixels)
          for (size_t i = 0; i < comp.size(); ++i) {
            if (comp[i] < 0 || gt.components[static_cast<size_t>(comp[i])].plane_id != plane)
              continue;
            on_plane[comp[i]].first += static_cast<double>(i % f.instance.width);
            ++on_plane[comp[i]].second;
          }
          double left = 1e9, right = -1e9;
          int big = 0;
          for (const auto& [cid, su] : on_plane) {
            if (su.second < 0.03 * static_cast<double>(f.instance.pixels())) continue;
            ++big;
            left = std::min(left, su.first / su.second);
            right = std::max(right, su.first / su.second);
          }
          EXPECT_GE(big, 2);
          EXPECT_LT(left, 0.5 * f.instance.width);
          EXPECT_GT(right, 0.5 * f.instance.width);
          const size_t centre = static_cast<size_t>(f.instance.height / 2) * f.instance.width +
                                static_cast<size_t>(f.instance.width / 2);
          EXPECT_NE(f.label.data[centre], 0);  // something is seen through the opening ...
          if (comp[centre] >= 0) {             // ... and it is not on the door's wall plane
            EXPECT_NE(gt.components[static_cast<size_t>(comp[centre])].plane_id, plane);
          }
          ++views;
        }
      }
    }
    EXPECT_GE(views, 2 * 3);  // at least three doors seen from both sides
  }
}

/// Along the generated walk, a wall split by a door is often in view.
TEST(SynthDoorsPreset, WalkOftenShowsAWallOnBothSidesOfADoor) {
  for (uint64_t seed : {1, 2}) {
    const double f = FractionOfWalk("doors", seed, 450, 5,
                                    [](const GroundTruthScene& gt, const RenderedFrame& fr) {
                                      return SplitWallInView(gt, fr, 0.02);
                                    });
    EXPECT_GE(f, 0.2) << "seed " << seed;
  }
}

/// Along the generated walk of "furnished", chairs, plants and shelves often stand in front of a
/// wall, so that the wall's visible area is split by them.
TEST(SynthFurnishedPreset, WalkOftenShowsFurnitureSplittingAWall) {
  for (uint64_t seed : {1, 2}) {
    const double f = FractionOfWalk("furnished", seed, 450, 5, FurnitureSplitsWall);
    EXPECT_GE(f, 0.5) << "seed " << seed;
  }
}

/// The kitchen seen from 1.6 m in front of its main counter run (dining set removed so nothing
/// stands in between): the cabinet fronts are furniture (class cabinet, no component), the
/// counter top is class counter at 0.88..0.92 m, and the wall just above the counter is the
/// back wall's component; every pixel labelled wall lies on its component's plane.
TEST(SynthKitchenPreset, CabinetFrontsAndCounterAreFurnitureTheWallBehindIsAWall) {
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    SceneDescription d = MakePreset("kitchen", seed);
    d.boxes.erase(std::remove_if(d.boxes.begin(), d.boxes.end(),
                                 [](const BoxSpec& b) {
                                   return b.cls == SemanticClass::kChair ||
                                          b.cls == SemanticClass::kTable;
                                 }),
                  d.boxes.end());
    double D = 0.0;
    for (const auto& p : d.rooms.at(0).floor) D = std::max(D, p.y());
    // The main run's counter: the counter box nearest the y = D wall.
    const BoxSpec* counter = nullptr;
    for (const auto& b : d.boxes) {
      if (b.cls == SemanticClass::kCounter && (!counter || b.center.y() > counter->center.y()))
        counter = &b;
    }
    ASSERT_NE(counter, nullptr);
    const double top = counter->center.z() + 0.5 * counter->size.z(), x = counter->center.x();
    EXPECT_GE(top, 0.88);
    EXPECT_LE(top, 0.92);
    const SceneModel m = BuildScene(d);
    const auto& gt = m.ground_truth;
    RenderConfig rc = ExactSmall();
    const Eigen::Isometry3d T = LookAt({x, D - 1.6, 1.5}, {x, D - 0.5, 0.7});
    const RenderedFrame f = Renderer(m, rc).Render(T, 1);
    auto pixel = [&](const Eigen::Vector3d& p_world) {
      const Eigen::Vector3d q = T.inverse() * p_world;
      const int u = static_cast<int>(std::lround(rc.fx * q.x() / q.z() + rc.cx));
      const int v = static_cast<int>(std::lround(rc.fy * q.y() / q.z() + rc.cy));
      EXPECT_TRUE(u >= 0 && u < rc.width && v >= 0 && v < rc.height) << u << " " << v;
      return static_cast<size_t>(std::clamp(v, 0, rc.height - 1)) * rc.width +
             static_cast<size_t>(std::clamp(u, 0, rc.width - 1));
    };
    const size_t front = pixel({x + 0.05, D - 0.595, 0.5});
    EXPECT_EQ(f.label.data[front], static_cast<uint8_t>(SemanticClass::kCabinet));
    const GtSurface* fs = gt.Surface(f.instance.data[front]);
    ASSERT_NE(fs, nullptr);
    EXPECT_EQ(fs->component_id, -1);
    EXPECT_NEAR(fs->plane_world.normal.y(), -1.0, 1e-9);  // a vertical front facing the room
    EXPECT_EQ(f.label.data[pixel({x + 0.05, D - 0.3, top})],
              static_cast<uint8_t>(SemanticClass::kCounter));
    const size_t above = pixel({x + 0.05, D, top + 0.06});
    EXPECT_EQ(f.label.data[above], static_cast<uint8_t>(SemanticClass::kWall));
    const GtSurface* ws = gt.Surface(f.instance.data[above]);
    ASSERT_NE(ws, nullptr);
    ASSERT_GE(ws->component_id, 0);
    EXPECT_NEAR(ws->plane_world.normal.y(), -1.0, 1e-9);
    EXPECT_NEAR(ws->plane_world.d, D, 1e-9);
    // Cabinet pixels are many; no pixel labelled wall lies off its wall's plane.
    int cabinet = 0;
    for (size_t i = 0; i < f.label.data.size(); ++i) {
      cabinet += f.label.data[i] == static_cast<uint8_t>(SemanticClass::kCabinet);
      if (f.label.data[i] != static_cast<uint8_t>(SemanticClass::kWall)) continue;
      const GtSurface* s = gt.Surface(f.instance.data[i]);
      ASSERT_TRUE(s && s->component_id >= 0);
      const double z = f.depth.MetresAt(i);
      const Eigen::Vector3d ray((static_cast<double>(i % rc.width) - rc.cx) / rc.fx,
                                (static_cast<double>(i / rc.width) - rc.cy) / rc.fy, 1.0);
      ASSERT_NEAR(s->plane_world.SignedDistance(T * (z * ray)), 0.0, 0.01) << "pixel " << i;
    }
    EXPECT_GT(cabinet, static_cast<int>(0.05 * f.label.pixels()));
  }
}

/// Counter tops lie on lower cabinets; the layouts differ across seeds (two or three runs,
/// with and without upper cabinets).
TEST(SynthKitchenPreset, CountersOnCabinetsAndVariedLayouts) {
  std::set<size_t> runs_seen;
  std::set<bool> uppers_seen;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const SceneDescription d = MakePreset("kitchen", seed);
    size_t runs = 0;
    bool uppers = false;
    for (const auto& c : d.boxes) {
      if (c.cls == SemanticClass::kCabinet && c.center.z() - 0.5 * c.size.z() > 1.2) uppers = true;
      if (c.cls != SemanticClass::kCounter) continue;
      ++runs;
      const double top = c.center.z() + 0.5 * c.size.z();
      EXPECT_GE(top, 0.88);
      EXPECT_LE(top, 0.92);
      // Some lower cabinet stands right under the counter top, its top 4 cm lower.
      int under = 0;
      for (const auto& b : d.boxes) {
        const Eigen::Vector2d off = (b.center - c.center).head<2>();
        under += b.cls == SemanticClass::kCabinet &&
                 std::abs(b.center.z() + 0.5 * b.size.z() - (top - 0.04)) < 1e-9 &&
                 off.norm() < 0.5 * c.size.head<2>().norm();
      }
      EXPECT_GE(under, 1);
    }
    runs_seen.insert(runs);
    uppers_seen.insert(uppers);
  }
  EXPECT_EQ(runs_seen, (std::set<size_t>{2, 3}));
  EXPECT_EQ(uppers_seen.size(), 2u);
}

/// Along the generated walk, cabinet fronts, the counter and the wall behind are often in view.
TEST(SynthKitchenPreset, WalkOftenShowsCabinetsCounterAndWall) {
  double sum = 0.0;
  for (uint64_t seed : {1, 2, 3}) {
    const double f = FractionOfWalk(
        "kitchen", seed, 450, 5, [](const GroundTruthScene&, const RenderedFrame& fr) {
          std::map<uint8_t, int> n;
          for (uint8_t l : fr.label.data) ++n[l];
          const double px = static_cast<double>(fr.label.pixels());
          return n[static_cast<uint8_t>(SemanticClass::kCabinet)] > 0.03 * px &&
                 n[static_cast<uint8_t>(SemanticClass::kCounter)] > 0.01 * px &&
                 n[static_cast<uint8_t>(SemanticClass::kWall)] > 0.1 * px;
        });
    EXPECT_GE(f, 0.2) << "seed " << seed;
    sum += f;
  }
  EXPECT_GE(sum / 3, 0.4);
}

}  // namespace
}  // namespace strux::synth
