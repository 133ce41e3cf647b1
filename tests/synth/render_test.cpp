#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "synth/presets.hpp"
#include "synth/renderer.hpp"
#include "synth/trajectory.hpp"
#include "test_util.hpp"

namespace strux::synth {
namespace {

using testing::LookAt;
using testing::SmallConfig;

/// Depth along the ray through pixel (u, v) to the plane (camera frame), metres.
double PlaneDepth(const Plane& p, const RenderConfig& c, double u, double v) {
  const Eigen::Vector3d r((u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0);
  return -p.d / p.normal.dot(r);
}

/// All 8 neighbours carry the same instance id.
bool Interior(const Image<uint16_t>& inst, int u, int v) {
  if (u < 1 || v < 1 || u + 1 >= inst.width || v + 1 >= inst.height) return false;
  for (int dv = -1; dv <= 1; ++dv)
    for (int du = -1; du <= 1; ++du)
      if (inst.at(u + du, v + dv) != inst.at(u, v)) return false;
  return true;
}

struct Views {
  SceneModel scene;
  Trajectory traj;
};

Views MakeViews(const std::string& preset, int frames) {
  Views v{BuildScene(MakePreset(preset, 2)), {}};
  TrajectoryConfig tc;
  tc.frames = frames;
  v.traj = GenerateTrajectory(v.scene, tc, 2);
  return v;
}

TEST(SynthRender, ExactDepthLiesOnTheGroundTruthPlanes) {
  const Views views = MakeViews("apartment", 60);
  RenderConfig cfg = SmallConfig();
  cfg.noise.enabled = false;
  Renderer r(views.scene, cfg);
  size_t checked = 0;
  for (size_t i = 0; i < views.traj.T_world_camera.size(); i += 10) {
    const auto& T = views.traj.T_world_camera[i];
    const RenderedFrame f = r.Render(T, i);
    for (int v = 0; v < cfg.height; ++v) {
      for (int u = 0; u < cfg.width; ++u) {
        const uint16_t raw = f.depth.raw.at(u, v);
        if (raw == 0) continue;
        const GtSurface* s = views.scene.ground_truth.Surface(f.instance.at(u, v));
        ASSERT_NE(s, nullptr);
        const Plane p = s->plane_world.Transformed(T.inverse());
        EXPECT_GT(p.d, 0.0) << "surface " << s->id << " seen from behind";
        EXPECT_NEAR(raw / 5000.0, PlaneDepth(p, cfg, u, v), 0.5 / 5000.0 + 1e-6);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 6u * 160 * 120 / 2);
}

TEST(SynthRender, NoisyDepthResidualsMatchTheNoiseModel) {
  const Views views = MakeViews("room", 90);
  RenderConfig cfg = SmallConfig();
  const DepthNoiseConfig& nz = cfg.noise;
  Renderer r(views.scene, cfg);
  // Lateral jitter N(0, s^2) clamped at 1 px = 2 s has variance 0.921 s^2 per axis.
  const double lat_var = 0.921 * nz.lateral_sigma_px * nz.lateral_sigma_px;
  const double q_var = 1.0 / (5000.0 * 5000.0 * 12.0);
  double sum = 0, sum2 = 0;
  size_t n = 0;
  for (size_t i = 0; i < views.traj.T_world_camera.size(); i += 15) {
    const auto& T = views.traj.T_world_camera[i];
    const RenderedFrame f = r.Render(T, 100 + i);
    for (int v = 0; v < cfg.height; ++v) {
      for (int u = 0; u < cfg.width; ++u) {
        if (f.depth.raw.at(u, v) == 0 || !Interior(f.instance, u, v)) continue;
        const GtSurface* s = views.scene.ground_truth.Surface(f.instance.at(u, v));
        const Plane p = s->plane_world.Transformed(T.inverse());
        const double z = PlaneDepth(p, cfg, u, v);
        const double gu = 0.5 * (PlaneDepth(p, cfg, u + 1, v) - PlaneDepth(p, cfg, u - 1, v));
        const double gv = 0.5 * (PlaneDepth(p, cfg, u, v + 1) - PlaneDepth(p, cfg, u, v - 1));
        const double sigma = std::sqrt(nz.AxialSigmaM(z) * nz.AxialSigmaM(z) + q_var +
                                       lat_var * (gu * gu + gv * gv));
        const double e = (f.depth.raw.at(u, v) / 5000.0 - z) / sigma;
        sum += e;
        sum2 += e * e;
        ++n;
      }
    }
  }
  ASSERT_GT(n, 20000u);
  const double mean = sum / n, std = std::sqrt(sum2 / n - mean * mean);
  RecordProperty("normalized_residual_mean", std::to_string(mean));
  RecordProperty("normalized_residual_std", std::to_string(std));
  EXPECT_NEAR(mean, 0.0, 0.1);
  EXPECT_NEAR(std, 1.0, 0.2);
}

TEST(SynthRender, LabelsAndInstancesAgreeWithDepth) {
  for (const char* preset : {"apartment", "glass"}) {
    SCOPED_TRACE(preset);
    const Views views = MakeViews(preset, 40);
    Renderer r(views.scene, SmallConfig());
    size_t zeros = 0;
    for (size_t i = 0; i < views.traj.T_world_camera.size(); i += 8) {
      const RenderedFrame f = r.Render(views.traj.T_world_camera[i], i);
      for (size_t k = 0; k < f.depth.raw.data.size(); ++k) {
        const bool no_depth = f.depth.raw.data[k] == 0;
        zeros += no_depth;
        ASSERT_EQ(no_depth, f.label.data[k] == 0);
        ASSERT_EQ(no_depth, f.instance.data[k] == 0);
        if (!no_depth) {
          const GtSurface* s = views.scene.ground_truth.Surface(f.instance.data[k]);
          ASSERT_NE(s, nullptr);
          EXPECT_EQ(static_cast<int>(s->cls), f.label.data[k]);
          EXPECT_NE(s->cls, SemanticClass::kWindow);  // glass never returns depth
        }
      }
    }
    EXPECT_GT(zeros, 0u);  // random dropouts at least
  }
}

TEST(SynthRender, GlassGivesNoDepthButIsSeenInColour) {
  const SceneModel m = BuildScene(MakePreset("glass", 1));
  const RenderConfig cfg = SmallConfig();
  Renderer r(m, cfg);
  // Stand in the room and look at the glass wall (y = 0).
  const RenderedFrame f = r.Render(LookAt({2.5, 3.0, 1.4}, {2.5, 0.0, 1.4}), 1);
  int glass_id = 0;
  for (const auto& s : m.ground_truth.surfaces)
    if (s.cls == SemanticClass::kWindow) glass_id = s.id;
  ASSERT_GT(glass_id, 0);
  const int u = cfg.width / 2, v = cfg.height / 2;
  EXPECT_EQ(f.color_instance.at(u, v), glass_id);
  EXPECT_EQ(f.depth.raw.at(u, v), 0);
  EXPECT_EQ(f.label.at(u, v), 0);
}

TEST(SynthRender, PosesAgreeWithReprojectedCorners) {
  const SceneModel m = BuildScene(MakePreset("room", 4));
  RenderConfig cfg = SmallConfig();
  cfg.noise.enabled = false;
  Renderer r(m, cfg);
  const auto& floor = m.description.rooms[0].floor;  // rectangle (0,0) (W,0) (W,D) (0,D)
  const double W = floor[1].x(), D = floor[2].y();
  // Surface ids of the x = W and y = D walls.
  int wall_x = 0, wall_y = 0;
  for (const auto& s : m.ground_truth.surfaces) {
    if (s.cls != SemanticClass::kWall) continue;
    if (s.plane_world.normal.isApprox(-Eigen::Vector3d::UnitX()) &&
        std::abs(s.plane_world.d - W) < 1e-9)
      wall_x = s.id;
    if (s.plane_world.normal.isApprox(-Eigen::Vector3d::UnitY()) &&
        std::abs(s.plane_world.d - D) < 1e-9)
      wall_y = s.id;
  }
  ASSERT_GT(wall_x, 0);
  ASSERT_GT(wall_y, 0);
  // The vertical corner where the two walls meet, above the cupboard, seen from several poses.
  const Eigen::Vector3d corner(W, D, 2.3);
  for (const Eigen::Vector3d& eye :
       {Eigen::Vector3d(W * 0.5, D * 0.35, 1.4), Eigen::Vector3d(W * 0.3, D * 0.6, 1.2),
        Eigen::Vector3d(W * 0.7, D * 0.2, 1.6)}) {
    const Eigen::Isometry3d T = LookAt(eye, corner + Eigen::Vector3d(-0.4, -0.3, -0.2));
    const Eigen::Vector3d pc = T.inverse() * corner;
    const Eigen::Vector2d px = cfg.Camera().Project(pc);
    const int u = static_cast<int>(std::lround(px.x())), v = static_cast<int>(std::lround(px.y()));
    ASSERT_TRUE(u > 2 && v > 2 && u < cfg.width - 3 && v < cfg.height - 3);
    const RenderedFrame f = r.Render(T, 0);
    // The corner's pixel has the corner's depth, and both walls meet around it.
    EXPECT_NEAR(f.depth.raw.at(u, v) / 5000.0, pc.z(), 0.03);
    bool saw_x = false, saw_y = false;
    for (int dv = -2; dv <= 2; ++dv) {
      for (int du = -2; du <= 2; ++du) {
        saw_x |= f.instance.at(u + du, v + dv) == wall_x;
        saw_y |= f.instance.at(u + du, v + dv) == wall_y;
      }
    }
    EXPECT_TRUE(saw_x && saw_y);
    // Far from the corner, the pixel of a point on the x = W wall shows that wall at its depth.
    const Eigen::Vector3d on_wall(W, D - 0.8, 2.3);
    const Eigen::Vector3d qc = T.inverse() * on_wall;
    const Eigen::Vector2d qx = cfg.Camera().Project(qc);
    const int qu = static_cast<int>(std::lround(qx.x())),
              qv = static_cast<int>(std::lround(qx.y()));
    if (qu >= 0 && qv >= 0 && qu < cfg.width && qv < cfg.height) {
      EXPECT_EQ(f.instance.at(qu, qv), wall_x);
      EXPECT_NEAR(f.depth.raw.at(qu, qv) / 5000.0, qc.z(), 0.03);
    }
  }
}

TEST(SynthRender, DeterministicForASeed) {
  const Views views = MakeViews("curved", 10);
  Renderer r(views.scene, SmallConfig());
  const auto& T = views.traj.T_world_camera[5];
  const RenderedFrame a = r.Render(T, 9), b = r.Render(T, 9), c = r.Render(T, 10);
  EXPECT_EQ(a.depth.raw.data, b.depth.raw.data);
  EXPECT_EQ(a.color.data, b.color.data);
  EXPECT_EQ(a.instance.data, b.instance.data);
  EXPECT_NE(a.depth.raw.data, c.depth.raw.data);
}

TEST(SynthRender, ConfigValidation) {
  RenderConfig c;
  EXPECT_NO_THROW(c.Validate());
  c.noise.dropout_prob = 2.0;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  c = RenderConfig{};
  c.width = 0;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  c = RenderConfig{};
  c.noise.grazing_start_deg = 85;
  c.noise.grazing_full_deg = 80;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace strux::synth
