/// The presets made as SLAM test material (long_corridor, loop, low_texture), the route laps of
/// the trajectory generator and the colour camera's photometric noise.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "synth/presets.hpp"
#include "synth/renderer.hpp"
#include "synth/trajectory.hpp"
#include "test_util.hpp"

namespace strux::synth {
namespace {

using testing::LookAt;
using testing::SmallConfig;

const std::vector<std::string> kSlamPresets{"long_corridor", "loop", "low_texture"};

/// A long walk (300 poses at 3 Hz: 100 s, about 45 m) of `name` for `seed`.
Trajectory LongWalk(const SceneModel& m, uint64_t seed, int laps = 0) {
  TrajectoryConfig cfg;
  cfg.frames = 300;
  cfg.rate_hz = 3.0;
  cfg.laps = laps;
  return GenerateTrajectory(m, cfg, seed);
}

/// Distance in metres from `p` to the nearest wall rectangle of `m` (furniture ignored).
double WallDistance(const SceneModel& m, const Eigen::Vector3d& p) {
  double best = 1e9;
  for (const auto& o : m.obstacles) {
    if (!o.is_box) best = std::min(best, o.Distance(p));
  }
  return best;
}

/// A cheap fingerprint of a description: walls, rooms and boxes with their coordinates.
std::vector<double> Fingerprint(const SceneDescription& d) {
  std::vector<double> f{static_cast<double>(d.walls.size()), static_cast<double>(d.boxes.size()),
                        static_cast<double>(d.rooms.size()), d.ceiling_height_m};
  for (const auto& w : d.walls) f.insert(f.end(), {w.from.x(), w.from.y(), w.to.x(), w.to.y()});
  for (const auto& b : d.boxes) f.insert(f.end(), {b.center.x(), b.center.y(), b.size.x()});
  for (const auto& p : d.waypoints) f.insert(f.end(), {p.x(), p.y()});
  return f;
}

/// Mean squared luminance gradient (central differences, 8-bit levels^2) over the pixels whose
/// 5 x 5 neighbourhood shows one surface of class `cls` in colour and depth.
struct GradientEnergy {
  double sum = 0.0;
  size_t pixels = 0;
  double Mean() const { return pixels ? sum / static_cast<double>(pixels) : 0.0; }
  void Add(const RenderedFrame& f, SemanticClass cls) {
    const int W = f.color.width, H = f.color.height;
    auto lum = [&](int u, int v) {
      const uint8_t* p = &f.color.data[(static_cast<size_t>(v) * W + u) * 3];
      return 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2];
    };
    for (int v = 2; v < H - 2; ++v) {
      for (int u = 2; u < W - 2; ++u) {
        const size_t i = static_cast<size_t>(v) * W + u;
        if (f.label.data[i] != static_cast<uint8_t>(cls)) continue;
        bool uniform = true;
        for (int dv = -2; dv <= 2 && uniform; ++dv) {
          for (int du = -2; du <= 2; ++du) {
            if (f.color_instance.data[i + dv * W + du] != f.color_instance.data[i]) {
              uniform = false;
              break;
            }
          }
        }
        if (!uniform) continue;
        const double gx = 0.5 * (lum(u + 1, v) - lum(u - 1, v));
        const double gy = 0.5 * (lum(u, v + 1) - lum(u, v - 1));
        sum += gx * gx + gy * gy;
        ++pixels;
      }
    }
  }
};

TEST(SynthSlamPresets, AreListedAndRender) {
  const auto names = PresetNames();
  for (const auto& name : kSlamPresets) {
    SCOPED_TRACE(name);
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end());
    const SceneModel m = BuildScene(MakePreset(name, 1));
    const Trajectory t = LongWalk(m, 1);
    Renderer r(m, SmallConfig());
    for (size_t i = 0; i < t.T_world_camera.size(); i += 60) {
      const RenderedFrame f = r.Render(t.T_world_camera[i], i);
      size_t valid = 0, wall = 0;
      for (size_t k = 0; k < f.depth.raw.data.size(); ++k) {
        valid += f.depth.raw.data[k] > 0;
        wall += f.label.data[k] == static_cast<uint8_t>(SemanticClass::kWall);
      }
      EXPECT_GT(valid, f.depth.raw.data.size() / 2) << "frame " << i;
      EXPECT_GT(wall, f.depth.raw.data.size() / 20) << "frame " << i << " sees almost no wall";
    }
  }
}

TEST(SynthSlamPresets, WalksStayInFreeSpaceAndLookAtWalls) {
  RenderConfig cfg = SmallConfig();
  cfg.render_color = false;
  cfg.noise.enabled = false;
  for (const auto& name : kSlamPresets) {
    for (uint64_t seed = 1; seed <= 4; ++seed) {
      SCOPED_TRACE(name + " seed " + std::to_string(seed));
      const SceneModel m = BuildScene(MakePreset(name, seed));
      Renderer r(m, cfg);
      for (int laps : {0, 1}) {
        const Trajectory t = LongWalk(m, seed, laps);
        ASSERT_EQ(t.T_world_camera.size(), 300u);
        int views = 0, wall_views = 0;
        for (size_t i = 0; i < t.T_world_camera.size(); ++i) {
          const Eigen::Vector3d p = t.T_world_camera[i].translation();
          ASSERT_GE(m.RoomAt(p.head<2>()), 0) << "pose " << i << " outside the building";
          ASSERT_GE(WallDistance(m, p), 0.2) << "pose " << i << " within 0.2 m of a wall";
          ASSERT_GE(m.Clearance(p), 0.2) << "pose " << i << " within 0.2 m of furniture";
          if (i % 10 != 0) continue;
          // The view shows walls: at least 15 % of the pixels.
          const RenderedFrame f = r.Render(t.T_world_camera[i], i);
          size_t wall = 0;
          for (uint8_t l : f.label.data) wall += l == static_cast<uint8_t>(SemanticClass::kWall);
          ++views;
          wall_views += wall >= f.label.data.size() * 15 / 100;
        }
        EXPECT_GE(wall_views, views * 9 / 10) << "laps " << laps;
      }
    }
  }
}

TEST(SynthSlamPresets, LoopVisitsEveryRoomAndReturnsToItsStart) {
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const SceneModel m = BuildScene(MakePreset("loop", seed));
    const size_t rooms = m.description.rooms.size();
    EXPECT_GE(rooms, 4u);
    const Trajectory once = LongWalk(m, seed, 1);
    std::set<int> visited;
    for (const auto& T : once.T_world_camera) visited.insert(m.RoomAt(T.translation().head<2>()));
    EXPECT_EQ(visited.size(), rooms);
    const Eigen::Vector3d start = once.T_world_camera.front().translation();
    const Eigen::Vector3d end = once.T_world_camera.back().translation();
    EXPECT_LT((end - start).head<2>().norm(), 0.5);
    // Halfway round the ring the walk is far from the start: a real loop, not a shuttle.
    double farthest = 0.0;
    for (const auto& T : once.T_world_camera)
      farthest = std::max(farthest, (T.translation() - start).head<2>().norm());
    EXPECT_GT(farthest, 4.0);
    // Without laps the walk keeps going round and passes its start again.
    const Trajectory repeat = LongWalk(m, seed, 0);
    const Eigen::Vector3d s0 = repeat.T_world_camera.front().translation();
    bool revisit = false;
    for (size_t i = repeat.T_world_camera.size() / 3; i < repeat.T_world_camera.size(); ++i)
      revisit = revisit || (repeat.T_world_camera[i].translation() - s0).head<2>().norm() < 0.5;
    EXPECT_TRUE(revisit);
  }
}

TEST(SynthSlamPresets, LongCorridorHasItsSizeAndIsWalkedDownAndBack) {
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const SceneDescription d = MakePreset("long_corridor", seed);
    const SceneModel m = BuildScene(d);
    int corridors = 0;
    double length = 0.0, width = 0.0;
    for (const auto& r : d.rooms) {
      if (r.type != "corridor") continue;
      ++corridors;
      Eigen::AlignedBox2d box;
      for (const auto& p : r.floor) box.extend(p);
      length = box.sizes().maxCoeff();
      width = box.sizes().minCoeff();
    }
    ASSERT_EQ(corridors, 1);
    EXPECT_GE(length, 25.0);
    EXPECT_LE(length, 40.0);
    EXPECT_GE(width, 1.8);
    EXPECT_LE(width, 2.4);
    size_t doors = 0;
    for (const auto& w : d.walls) doors += w.openings.size();
    EXPECT_GE(doors, 2u);
    EXPECT_GE(d.rooms.size(), 3u);  // the corridor and side rooms
    // One lap: to the far end and back to the start.
    TrajectoryConfig cfg;
    cfg.frames = 600;
    cfg.rate_hz = 6.0;
    cfg.laps = 1;
    const Trajectory t = GenerateTrajectory(m, cfg, seed);
    double xmin = 1e9, xmax = -1e9;
    for (const auto& T : t.T_world_camera) {
      xmin = std::min(xmin, T.translation().x());
      xmax = std::max(xmax, T.translation().x());
    }
    EXPECT_LT(xmin, 1.5);
    EXPECT_GT(xmax, length - 1.5);
    EXPECT_LT((t.T_world_camera.back().translation() - t.T_world_camera.front().translation())
                  .head<2>()
                  .norm(),
              0.5);
    EXPECT_NEAR(RouteLengthM(t), 2.0 * length, 0.25 * length);
  }
}

TEST(SynthSlamPresets, LowTextureWallsHaveFarLessGradientThanRoomWalls) {
  RenderConfig cfg = SmallConfig();
  GradientEnergy low_wall, low_floor, room_wall;
  for (uint64_t seed = 1; seed <= 2; ++seed) {
    for (const std::string name : {"low_texture", "room"}) {
      const SceneModel m = BuildScene(MakePreset(name, seed));
      const Trajectory t = LongWalk(m, seed);
      Renderer r(m, cfg);
      for (size_t i = 0; i < t.T_world_camera.size(); i += 30) {
        const RenderedFrame f = r.Render(t.T_world_camera[i], i);
        if (name == "room") {
          room_wall.Add(f, SemanticClass::kWall);
        } else {
          low_wall.Add(f, SemanticClass::kWall);
          low_floor.Add(f, SemanticClass::kFloor);
        }
      }
    }
  }
  ASSERT_GT(low_wall.pixels, 10000u);
  ASSERT_GT(room_wall.pixels, 10000u);
  EXPECT_LT(low_wall.Mean(), 0.25 * room_wall.Mean())
      << "low_texture " << low_wall.Mean() << " vs room " << room_wall.Mean();
  EXPECT_GT(low_floor.Mean(), 3.0 * low_wall.Mean()) << "the floor keeps its texture";
}

TEST(SynthSlamPresets, SeedsVaryTheSceneAndTheSameSeedRepeatsIt) {
  for (const auto& name : kSlamPresets) {
    SCOPED_TRACE(name);
    std::set<std::vector<double>> seen;
    for (uint64_t seed = 1; seed <= 5; ++seed) seen.insert(Fingerprint(MakePreset(name, seed)));
    EXPECT_EQ(seen.size(), 5u);
    EXPECT_EQ(Fingerprint(MakePreset(name, 9)), Fingerprint(MakePreset(name, 9)));
    EXPECT_EQ(MakePreset(name, 9).name, name);
  }
}

TEST(SynthTrajectoryLaps, EndAtTheStartWithTheFittedSpeed) {
  const SceneModel m = BuildScene(MakePreset("corridors", 2));
  TrajectoryConfig cfg;
  cfg.frames = 500;
  cfg.rate_hz = 5.0;
  const Trajectory free_walk = GenerateTrajectory(m, cfg, 2);
  for (int laps : {1, 2}) {
    SCOPED_TRACE("laps " + std::to_string(laps));
    cfg.laps = laps;
    const Trajectory t = GenerateTrajectory(m, cfg, 2);
    ASSERT_EQ(t.T_world_camera.size(), 500u);
    EXPECT_LT((t.T_world_camera.back().translation() - t.T_world_camera.front().translation())
                  .head<2>()
                  .norm(),
              0.1);
    double loop_m = 0.0;
    const auto& w = m.description.waypoints;
    for (size_t i = 0; i < w.size(); ++i) loop_m += (w[(i + 1) % w.size()] - w[i]).norm();
    EXPECT_NEAR(RouteLengthM(t), laps * loop_m, 0.1 * laps * loop_m);
  }
  // laps = 0 is the free walk, whatever laps was before.
  cfg.laps = 0;
  const Trajectory again = GenerateTrajectory(m, cfg, 2);
  EXPECT_TRUE(again.T_world_camera.back().isApprox(free_walk.T_world_camera.back()));
  cfg.laps = -1;
  EXPECT_THROW(cfg.Validate(), std::invalid_argument);
}

/// A textured view for the photometric tests: the room preset, looking at its bed and walls.
struct PhotoScene {
  SceneModel m = BuildScene(MakePreset("room", 1));
  Eigen::Isometry3d T = LookAt({2.5, 2.0, 1.4}, {0.3, 2.0, 0.8});
};

/// Mean absolute difference of two colour images, levels.
double MeanAbsDiff(const ColorImage& a, const ColorImage& b) {
  double s = 0.0;
  for (size_t i = 0; i < a.data.size(); ++i) s += std::abs(int(a.data[i]) - int(b.data[i]));
  return s / static_cast<double>(a.data.size());
}

TEST(SynthColorNoise, OffByDefaultAndIdenticalWithNeutralPhotometry) {
  PhotoScene s;
  RenderConfig cfg = SmallConfig();
  EXPECT_FALSE(cfg.color_noise.Any());
  Renderer r(s.m, cfg);
  FramePhotometry neutral;
  neutral.has_previous = true;
  neutral.T_world_previous = s.T * Eigen::Translation3d(0.05, 0, 0);
  const RenderedFrame a = r.Render(s.T, 5), b = r.Render(s.T, 5, neutral);
  EXPECT_EQ(a.color.data, b.color.data);  // blur is off: the previous pose changes nothing
  EXPECT_EQ(a.depth.raw.data, b.depth.raw.data);
}

TEST(SynthColorNoise, SensorNoiseIsSeededAndOfTheRightSize) {
  PhotoScene s;
  RenderConfig off = SmallConfig(), on = SmallConfig();
  on.color_noise = ColorNoiseFor(ImageNoisePreset::kRealistic);
  on.color_noise.blur_shutter = 0.0;
  on.color_noise.exposure_sigma = 0.0;
  const RenderedFrame clean = Renderer(s.m, off).Render(s.T, 5);
  Renderer noisy(s.m, on);
  const RenderedFrame a = noisy.Render(s.T, 5), b = noisy.Render(s.T, 5), c = noisy.Render(s.T, 6);
  EXPECT_EQ(a.color.data, b.color.data);
  EXPECT_NE(a.color.data, c.color.data);
  EXPECT_EQ(a.depth.raw.data, clean.depth.raw.data);  // depth is untouched
  // Expected |noise| ~ 0.8 sigma with sigma^2 = 2^2 + 0.06 level (levels ~ 100..230).
  const double mad = MeanAbsDiff(a.color, clean.color);
  EXPECT_GT(mad, 1.8);
  EXPECT_LT(mad, 5.0);
}

TEST(SynthColorNoise, ExposureScalesTheImageSmoothlyOverTime) {
  PhotoScene s;
  RenderConfig cfg = SmallConfig();
  cfg.color_noise.exposure_sigma = 0.1;
  Renderer r(s.m, cfg);
  FramePhotometry dim;  // darker, so that no pixel saturates
  dim.exposure_gain = 0.9;
  const RenderedFrame a = r.Render(s.T, 5), b = r.Render(s.T, 5, dim);
  double sa = 0, sb = 0;
  for (size_t i = 0; i < a.color.data.size(); ++i) {
    sa += a.color.data[i];
    sb += b.color.data[i];
  }
  EXPECT_NEAR(sb / sa, 0.9, 0.01);
  double lo = 10, hi = 0, step = 0;
  for (int i = 0; i < 900; ++i) {
    const double g = ExposureGainAt(cfg.color_noise, 3, i / 30.0);
    lo = std::min(lo, g);
    hi = std::max(hi, g);
    if (i > 0)
      step = std::max(step, std::abs(g - ExposureGainAt(cfg.color_noise, 3, (i - 1) / 30.0)));
  }
  EXPECT_GE(lo, std::exp(-0.1) - 1e-9);
  EXPECT_LE(hi, std::exp(0.1) + 1e-9);
  EXPECT_GT(hi - lo, 0.1);
  EXPECT_LT(step, 0.01);  // smooth at 30 Hz
  EXPECT_NE(ExposureGainAt(cfg.color_noise, 3, 1.0), ExposureGainAt(cfg.color_noise, 4, 1.0));
  EXPECT_EQ(ExposureGainAt(ColorNoiseConfig{}, 3, 1.0), 1.0);
}

TEST(SynthColorNoise, MotionBlurSmoothsAlongTheMotionOnly) {
  PhotoScene s;
  RenderConfig cfg = SmallConfig();
  cfg.color_noise.blur_shutter = 1.0;
  Renderer r(s.m, cfg);
  FramePhotometry still, turning;
  still.has_previous = true;
  still.T_world_previous = s.T;
  turning.has_previous = true;
  // 3 degrees of yaw per frame (90 deg/s at 30 Hz): about 9 pixels at 160 px width.
  turning.T_world_previous = s.T * Eigen::AngleAxisd(3.0 * M_PI / 180, Eigen::Vector3d::UnitY());
  const RenderedFrame sharp = r.Render(s.T, 5, still), blurred = r.Render(s.T, 5, turning);
  GradientEnergy gs, gb;
  gs.Add(sharp, SemanticClass::kWall);
  gs.Add(sharp, SemanticClass::kBed);
  gb.Add(blurred, SemanticClass::kWall);
  gb.Add(blurred, SemanticClass::kBed);
  EXPECT_LT(gb.Mean(), 0.7 * gs.Mean()) << gb.Mean() << " vs " << gs.Mean();
  // Horizontal motion blurs horizontal gradients much more than vertical ones.
  double gx_s = 0, gx_b = 0, gy_s = 0, gy_b = 0;
  const int W = sharp.color.width, H = sharp.color.height;
  for (int v = 1; v < H - 1; ++v) {
    for (int u = 1; u < W - 1; ++u) {
      auto at = [&](const RenderedFrame& f, int uu, int vv) {
        return double(f.color.data[(static_cast<size_t>(vv) * W + uu) * 3 + 1]);
      };
      gx_s += std::abs(at(sharp, u + 1, v) - at(sharp, u - 1, v));
      gx_b += std::abs(at(blurred, u + 1, v) - at(blurred, u - 1, v));
      gy_s += std::abs(at(sharp, u, v + 1) - at(sharp, u, v - 1));
      gy_b += std::abs(at(blurred, u, v + 1) - at(blurred, u, v - 1));
    }
  }
  EXPECT_LT(gx_b / gx_s, gy_b / gy_s);
}

TEST(SynthColorNoise, ValidationAndPresets) {
  EXPECT_FALSE(ColorNoiseFor(ImageNoisePreset::kNone).Any());
  const ColorNoiseConfig real = ColorNoiseFor(ImageNoisePreset::kRealistic);
  const ColorNoiseConfig strong = ColorNoiseFor(ImageNoisePreset::kStrong);
  EXPECT_TRUE(real.Any());
  EXPECT_GT(strong.read_sigma, real.read_sigma);
  EXPECT_GT(strong.blur_shutter, real.blur_shutter);
  RenderConfig cfg;
  cfg.color_noise.blur_shutter = 1.5;
  EXPECT_THROW(cfg.Validate(), std::invalid_argument);
  cfg.color_noise.blur_shutter = 0.0;
  cfg.color_noise.read_sigma = -1.0;
  EXPECT_THROW(cfg.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace strux::synth
