// Systematic depth bias of the simulator (DepthBiasConfig): off = unchanged depth; on = the
// configured range and radial offsets on a floor at known distance.
#include <gtest/gtest.h>

#include <cmath>

#include "synth/presets.hpp"
#include "synth/renderer.hpp"
#include "synth/scene.hpp"
#include "synth/trajectory.hpp"
#include "test_util.hpp"

namespace strux::synth {
namespace {

using testing::SmallConfig;

/// A 12 x 4 m hall (one room, four walls, no furniture), ceiling 2.7 m: the floor reaches 11 m
/// from a camera at one end.
SceneModel Hall() {
  SceneDescription d;
  d.name = "hall";
  const std::vector<Eigen::Vector2d> c{{0, 0}, {12, 0}, {12, 4}, {0, 4}};
  for (size_t i = 0; i < c.size(); ++i) {
    WallSpec w;
    w.from = c[i];
    w.to = c[(i + 1) % c.size()];
    d.walls.push_back(w);
  }
  RoomSpec r;
  r.name = "hall";
  r.floor = c;
  d.rooms.push_back(r);
  return BuildScene(d);
}

/// Camera at (x, 2, height) looking along +x, pitched down by `pitch_deg`.
Eigen::Isometry3d View(double x, double height, double pitch_deg) {
  return PoseFromYawPitchRoll({x, 2.0, height}, 0.0, -pitch_deg * M_PI / 180.0, 0.0);
}

/// Camera at (6, 2, height) looking straight down (image x along world +x).
Eigen::Isometry3d LookDown(double height) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = Eigen::Vector3d::UnitX();
  T.linear().col(1) = -Eigen::Vector3d::UnitY();
  T.linear().col(2) = -Eigen::Vector3d::UnitZ();
  T.translation() = Eigen::Vector3d(6.0, 2.0, height);
  return T;
}

/// True depth of pixel (u, v) on the floor z = 0 seen from `T` (camera-to-world), metres; <= 0
/// when the ray misses the floor.
double FloorDepth(const RenderConfig& c, const Eigen::Isometry3d& T, int u, int v) {
  const Eigen::Vector3d ray_w =
      T.linear() * Eigen::Vector3d((u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0);
  if (ray_w.z() >= -1e-9) return -1.0;
  return -T.translation().z() / ray_w.z();  // z component of the ray in the camera is 1
}

/// Mean of measured - true depth over the floor pixels of `f` with true depth in [z0, z1) and
/// pixel in the box [u0, u1) x [v0, v1); `count` returns their number.
double MeanFloorError(const RenderedFrame& f, const RenderConfig& c, const Eigen::Isometry3d& T,
                      double z0, double z1, int u0, int u1, int v0, int v1, int* count) {
  double sum = 0.0;
  *count = 0;
  for (int v = v0; v < v1; ++v) {
    for (int u = u0; u < u1; ++u) {
      const uint16_t raw = f.depth.raw.at(u, v);
      if (raw == 0 || f.label.at(u, v) != static_cast<uint8_t>(SemanticClass::kFloor)) continue;
      const double z = FloorDepth(c, T, u, v);
      if (z < z0 || z >= z1) continue;
      sum += raw / c.depth_scale - z;
      ++*count;
    }
  }
  return *count > 0 ? sum / *count : 0.0;
}

TEST(SynthDepthBias, OffLeavesTheDepthUnchanged) {
  const SceneModel hall = Hall();
  const RenderConfig plain = SmallConfig();
  RenderConfig zero = plain;
  zero.depth_bias = DepthBiasFor(DepthBiasPreset::kNone);
  zero.depth_bias.range_z0_m = 3.0;  // irrelevant while every coefficient is zero
  EXPECT_FALSE(zero.depth_bias.Any());
  Renderer a(hall, plain), b(hall, zero);
  const Eigen::Isometry3d T = View(0.5, 1.4, 20.0);
  const RenderedFrame fa = a.Render(T, 7), fb = b.Render(T, 7);
  EXPECT_EQ(fa.depth.raw.data, fb.depth.raw.data);
  // With the noise off the depth is the exact floor depth (quantised): no bias crept in.
  RenderConfig exact = plain;
  exact.noise.enabled = false;
  const RenderedFrame fe = Renderer(hall, exact).Render(T, 7);
  int n = 0;
  const double mean = MeanFloorError(fe, exact, T, 0.0, 100.0, 0, exact.width, 0, exact.height, &n);
  ASSERT_GT(n, 1000);
  EXPECT_LT(std::abs(mean), 1e-4);
}

TEST(SynthDepthBias, RangeTermOffsetsTheFarFloorByTheConfiguredAmount) {
  const SceneModel hall = Hall();
  RenderConfig c = SmallConfig();
  c.noise.enabled = false;
  c.depth_bias.range_quad_per_m = 0.002;
  c.depth_bias.range_z0_m = 1.0;
  Renderer r(hall, c);
  const Eigen::Isometry3d T = View(0.5, 1.4, 30.0);
  const RenderedFrame f = r.Render(T, 3);
  // Far floor 4.5-5 m, near floor 1.5-1.8 m (the nearest the view sees is 1.56 m).
  int n_far = 0, n_near = 0;
  const double far = MeanFloorError(f, c, T, 4.5, 5.0, 0, c.width, 0, c.height, &n_far);
  const double near = MeanFloorError(f, c, T, 1.5, 1.8, 0, c.width, 0, c.height, &n_near);
  ASSERT_GT(n_far, 50);
  ASSERT_GT(n_near, 50);
  // 0.002 (z - 1)^2 is 2.45 cm at 4.5 m and 3.2 cm at 5 m.
  EXPECT_GT(far, 0.0245 - 1e-3);
  EXPECT_LT(far, 0.0320 + 1e-3);
  EXPECT_LT(std::abs(near), 1.5e-3);  // 0.002 (0.8)^2 = 1.3 mm at most
  // Pixel by pixel the error is the configured bias at the true depth (quantisation 0.1 mm).
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      if (f.depth.raw.at(u, v) == 0 || f.label.at(u, v) != 2) continue;
      const double z = FloorDepth(c, T, u, v);
      const double x = (u - c.cx) / c.fx, y = (v - c.cy) / c.fy;
      ASSERT_NEAR(f.depth.raw.at(u, v) / c.depth_scale - z, c.depth_bias.BiasM(z, x, y),
                  0.5 / c.depth_scale + 2e-5 * z)
          << "pixel " << u << "," << v;
    }
  }
}

TEST(SynthDepthBias, RadialTermSeparatesCornersFromTheCentre) {
  const SceneModel hall = Hall();
  RenderConfig c = SmallConfig();  // 160 x 120, f = 131.25: corner x^2 + y^2 = 0.58
  c.noise.enabled = false;
  c.depth_bias.radial_per_tan2 = 0.02;
  const double h = 2.5;
  const Eigen::Isometry3d T = LookDown(h);
  const RenderedFrame f = Renderer(hall, c).Render(T, 1);
  int n_centre = 0, n_corner = 0;
  const double centre = MeanFloorError(f, c, T, 0, 100, 75, 85, 55, 65, &n_centre);
  const double corner = MeanFloorError(f, c, T, 0, 100, 0, 6, 0, 6, &n_corner);
  ASSERT_EQ(n_centre, 100);
  ASSERT_EQ(n_corner, 36);
  EXPECT_LT(std::abs(centre), 3e-4);  // r^2 <= 0.003 in the centre patch
  // Corner patch: r^2 from 0.50 to 0.58 at 2.5 m, 0.02 r^2 z = 2.5 to 2.9 cm.
  EXPECT_GT(corner, 0.024);
  EXPECT_LT(corner, 0.0295);
}

TEST(SynthDepthBias, WithNoiseTheMeanErrorIsTheBias) {
  const SceneModel hall = Hall();
  RenderConfig c = SmallConfig();
  c.depth_bias = DepthBiasFor(DepthBiasPreset::kKinect);
  Renderer r(hall, c);
  const Eigen::Isometry3d T = View(0.5, 1.4, 30.0);
  double sum = 0.0;
  int n = 0;
  for (uint64_t seed = 0; seed < 8; ++seed) {
    int k = 0;
    const RenderedFrame f = r.Render(T, seed);
    // Centre columns: the radial term adds at most 0.008 * 0.3 * 5 m = 1.2 cm there (top rows).
    const double mean = MeanFloorError(f, c, T, 4.5, 5.0, 70, 90, 0, c.height, &k);
    sum += mean * k;
    n += k;
  }
  ASSERT_GT(n, 100);
  const double expected = 0.002 * (4.75 - 1.0) * (4.75 - 1.0);  // 2.8 cm at the band's middle
  EXPECT_NEAR(sum / n, expected, 0.005);
}

TEST(SynthDepthBias, PresetsAndValidation) {
  EXPECT_FALSE(DepthBiasFor(DepthBiasPreset::kNone).Any());
  const DepthBiasConfig k = DepthBiasFor(DepthBiasPreset::kKinect);
  const DepthBiasConfig s = DepthBiasFor(DepthBiasPreset::kStrong);
  // Kinect: a few cm at 4-5 m on the axis; strong: more everywhere.
  EXPECT_GT(k.BiasM(5.0, 0, 0), 0.02);
  EXPECT_LT(k.BiasM(5.0, 0, 0), 0.05);
  EXPECT_GT(s.BiasM(5.0, 0.6, 0.45), k.BiasM(5.0, 0.6, 0.45));
  EXPECT_NO_THROW(k.Validate());
  EXPECT_NO_THROW(s.Validate());
  RenderConfig c;
  c.depth_bias.scale_error = 0.5;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  c = RenderConfig{};
  c.depth_bias.radial_per_tan2 = std::nan("");
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  c = RenderConfig{};
  c.depth_bias.range_z0_m = -1.0;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  for (const auto& [value, name] : EnumNames<DepthBiasPreset>::kTable)
    EXPECT_EQ(FromString<DepthBiasPreset>(name), value);
}

TEST(SynthCamera, HorizontalFovKeepsSquarePixelsAndTheDefault) {
  RenderConfig c;
  c.SetHorizontalFov(640, 480, 2.0 * std::atan(320.0 / 525.0) * 180.0 / M_PI);
  EXPECT_NEAR(c.fx, 525.0, 1e-9);
  EXPECT_NEAR(c.fy, 525.0, 1e-9);
  EXPECT_NEAR(c.cx, 319.5, 1e-12);
  EXPECT_NEAR(c.cy, 239.5, 1e-12);
  c.SetHorizontalFov(1280, 720, 2.0 * std::atan(320.0 / 525.0) * 180.0 / M_PI);
  EXPECT_NEAR(c.fx, 1050.0, 1e-9);
  EXPECT_EQ(c.fx, c.fy);
  EXPECT_NEAR(c.cy, 359.5, 1e-12);
  EXPECT_THROW(c.SetHorizontalFov(640, 480, 0.0), std::invalid_argument);
  EXPECT_THROW(c.SetHorizontalFov(0, 480, 60.0), std::invalid_argument);
}

}  // namespace
}  // namespace strux::synth
