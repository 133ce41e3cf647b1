#pragma once
/// \file analytic_scene.hpp
/// Test fixtures built in code: analytic scenes of planar rectangles, rendered to depth by exact
/// ray casting, with the Kinect-like axial noise sigma(z) = 0.0012 + 0.0019 (z - 0.4)^2 m.

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "strux/geometry/camera.hpp"
#include "strux/geometry/image.hpp"
#include "strux/geometry/plane.hpp"
#include "strux/geometry/random.hpp"

namespace strux::testing {

/// A planar rectangle in world coordinates: centre + s * axis_u + t * axis_v, |s| <= half_u etc.
struct Rect {
  Eigen::Vector3d centre;
  Eigen::Vector3d axis_u;  ///< Unit.
  Eigen::Vector3d axis_v;  ///< Unit, orthogonal to axis_u.
  double half_u;
  double half_v;
  int label = 0;  ///< Free-form class tag for tests (e.g. 1 wall, 2 floor, 7 table).
  Eigen::Vector3d Normal() const { return axis_u.cross(axis_v).normalized(); }
  Plane PlaneWorld() const { return Plane::FromPointNormal(centre, Normal()); }
};

/// A scene: rectangles in a world frame with z up.
struct Scene {
  std::vector<Rect> rects;
};

/// A closed box room [0, sx] x [0, sy] x [0, sz] (floor z = 0): floor, ceiling, four walls.
/// Labels: floor 2, walls 1, ceiling 22. Rect order: floor, ceiling, x=0, x=sx, y=0, y=sy.
inline Scene BoxRoom(double sx = 5.0, double sy = 4.0, double sz = 2.7) {
  using V = Eigen::Vector3d;
  Scene s;
  s.rects.push_back({V(sx / 2, sy / 2, 0), V::UnitX(), V::UnitY(), sx / 2, sy / 2, 2});
  s.rects.push_back({V(sx / 2, sy / 2, sz), V::UnitX(), V::UnitY(), sx / 2, sy / 2, 22});
  s.rects.push_back({V(0, sy / 2, sz / 2), V::UnitY(), V::UnitZ(), sy / 2, sz / 2, 1});
  s.rects.push_back({V(sx, sy / 2, sz / 2), V::UnitY(), V::UnitZ(), sy / 2, sz / 2, 1});
  s.rects.push_back({V(sx / 2, 0, sz / 2), V::UnitX(), V::UnitZ(), sx / 2, sz / 2, 1});
  s.rects.push_back({V(sx / 2, sy, sz / 2), V::UnitX(), V::UnitZ(), sx / 2, sz / 2, 1});
  return s;
}

/// Adds an axis-aligned box [min, max] as five rectangles (no bottom), all with `label`.
inline void AddBox(Scene& s, const Eigen::Vector3d& mn, const Eigen::Vector3d& mx, int label) {
  using V = Eigen::Vector3d;
  const V c = (mn + mx) / 2, h = (mx - mn) / 2;
  s.rects.push_back({V(c.x(), c.y(), mx.z()), V::UnitX(), V::UnitY(), h.x(), h.y(), label});
  s.rects.push_back({V(mn.x(), c.y(), c.z()), V::UnitY(), V::UnitZ(), h.y(), h.z(), label});
  s.rects.push_back({V(mx.x(), c.y(), c.z()), V::UnitY(), V::UnitZ(), h.y(), h.z(), label});
  s.rects.push_back({V(c.x(), mn.y(), c.z()), V::UnitX(), V::UnitZ(), h.x(), h.z(), label});
  s.rects.push_back({V(c.x(), mx.y(), c.z()), V::UnitX(), V::UnitZ(), h.x(), h.z(), label});
}

/// Camera-to-world pose for a camera at `eye` looking at `target`, with world z up
/// (camera y down points toward -z as far as possible).
inline Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

/// A rendered frame: raw depth (scale 5000), the index of the rect seen per pixel (-1 none).
struct Rendered {
  DepthImage depth;
  std::vector<int> rect_index;
};

/// Ray-casts `scene` from T_world_camera. `noise` enables the axial Kinect model (seeded).
inline Rendered Render(const Scene& scene, const PinholeCamera& cam,
                       const Eigen::Isometry3d& T_world_camera, bool noise = true,
                       uint32_t seed = 1, double max_range_m = 10.0) {
  Rendered out;
  out.depth.depth_scale = 5000.0;
  out.depth.raw = Image<uint16_t>(cam.width, cam.height, 1, 0);
  out.rect_index.assign(out.depth.raw.pixels(), -1);
  Rng rng(seed);
  const Eigen::Matrix3d R = T_world_camera.linear();
  const Eigen::Vector3d o = T_world_camera.translation();
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d ray_cam((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
      const Eigen::Vector3d dir = R * ray_cam;  // z-component in camera = 1 -> t is depth z
      double best = std::numeric_limits<double>::infinity();
      int best_i = -1;
      for (size_t i = 0; i < scene.rects.size(); ++i) {
        const Rect& r = scene.rects[i];
        const Eigen::Vector3d n = r.Normal();
        const double den = n.dot(dir);
        if (std::abs(den) < 1e-9) continue;
        const double t = n.dot(r.centre - o) / den;
        if (t <= 0.05 || t >= best) continue;
        const Eigen::Vector3d q = o + t * dir - r.centre;
        if (std::abs(q.dot(r.axis_u)) > r.half_u || std::abs(q.dot(r.axis_v)) > r.half_v) continue;
        best = t;
        best_i = static_cast<int>(i);
      }
      if (best_i < 0 || best > max_range_m) continue;
      double z = best;
      if (noise) z += (0.0012 + 0.0019 * (z - 0.4) * (z - 0.4)) * rng.Normal();
      const size_t idx = static_cast<size_t>(v) * cam.width + u;
      out.depth.raw.data[idx] = static_cast<uint16_t>(std::lround(z * 5000.0));
      out.rect_index[idx] = best_i;
    }
  }
  return out;
}

}  // namespace strux::testing
