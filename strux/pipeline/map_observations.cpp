#include "strux/pipeline/map_observations.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "strux/geometry/polygon.hpp"

namespace strux::pipeline {
namespace {

using Eigen::Vector3d;

/// Two unit axes spanning the plane with normal `n`.
std::pair<Vector3d, Vector3d> InPlaneAxes(const Vector3d& n) {
  const Vector3d helper = std::abs(n.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  const Vector3d u = n.cross(helper).normalized();
  return {u, n.cross(u)};
}

/// One observation of a planar piece: world sums, world plane, footprint and depth noise.
mapping::Observation MakeObservation(const RgbdFrame& frame, const DetectedPlane& piece,
                                     const Plane& plane_cam, const Eigen::Isometry3d& T_world_cam,
                                     const SensorConfig& sensor, int max_samples) {
  mapping::Observation o;
  o.plane_world = plane_cam.Transformed(T_world_cam);
  o.stats_world = piece.stats.Transformed(T_world_cam);
  o.sigma_m = sensor.depth_noise.Sigma(std::max(piece.centroid_cam.z(), 0.0));
  for (const Vector3d& p : FootprintCam(frame, piece.inlier_pixels, plane_cam, max_samples)) {
    o.footprint_world.push_back(T_world_cam * p);
  }
  return o;
}

/// True for a plane to be passed as a label vote: it had a building label or came from a
/// semantic/geometric check that saw it (every rejected plane with a label).
bool VotesOnLabel(const components::RejectedPlane& rp) {
  return rp.label != semantics::SemanticClass::kNone ||
         rp.reason == components::RejectReason::kNotBuildingClass;
}

/// Drops the samples at either end of `pts` along `axis` that a gap of more than `gap_m`
/// separates from the rest, when they are at most `max_fraction` of all samples: the pixels
/// that a plane's inlier test picks up along its intersection line with another surface (a
/// strip of the next wall, metres away), which would stretch a convex footprint across a room.
void TrimIsolatedEnds(Polygon2d& pts, int axis, double gap_m, double max_fraction) {
  if (pts.size() < 10) return;
  std::sort(pts.begin(), pts.end(), [axis](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a[axis] < b[axis];
  });
  const size_t n = pts.size();
  const size_t reach = static_cast<size_t>(max_fraction * static_cast<double>(n));
  size_t lo = 0, hi = n;  // keep [lo, hi)
  for (size_t i = 0; i < reach && i + 1 < n; ++i)
    if (pts[i + 1][axis] - pts[i][axis] > gap_m) lo = i + 1;
  for (size_t i = n - 1; i > n - 1 - reach && i > lo; --i)
    if (pts[i][axis] - pts[i - 1][axis] > gap_m) hi = i;
  pts = Polygon2d(pts.begin() + static_cast<long>(lo), pts.begin() + static_cast<long>(hi));
}

}  // namespace

std::vector<Vector3d> FootprintCam(const RgbdFrame& frame, const std::vector<int32_t>& pixels,
                                   const Plane& plane_cam, int max_samples) {
  const int w = frame.depth.width();
  const size_t n_px = static_cast<size_t>(w) * static_cast<size_t>(frame.depth.height());
  const size_t step = std::max<size_t>(1, pixels.size() / static_cast<size_t>(max_samples));
  const auto [au, av] = InPlaneAxes(plane_cam.normal);
  const Vector3d origin = -plane_cam.d * plane_cam.normal;  // foot of the camera centre
  Polygon2d pts;
  pts.reserve(pixels.size() / step + 1);
  for (size_t k = 0; k < pixels.size(); k += step) {
    const int32_t i = pixels[k];
    if (i < 0 || static_cast<size_t>(i) >= n_px) continue;
    const float z = frame.depth.MetresAt(static_cast<size_t>(i));
    if (!(z > 0.0f)) continue;
    const Vector3d p = frame.camera.Backproject(i % w, i / w, z);
    const Vector3d q = p - plane_cam.SignedDistance(p) * plane_cam.normal;  // onto the plane
    pts.emplace_back((q - origin).dot(au), (q - origin).dot(av));
  }
  for (const int axis : {0, 1}) TrimIsolatedEnds(pts, axis, kFootprintGapM, kFootprintMaxOutliers);
  std::vector<Vector3d> out;
  const Polygon2d hull = ConvexHull(std::move(pts));
  if (hull.size() < 3) return out;
  out.reserve(hull.size());
  for (const auto& h : hull) out.push_back(origin + h.x() * au + h.y() * av);
  return out;
}

mapping::VisibilityGrid MakeVisibilityGrid(const RgbdFrame& frame, const SensorConfig& sensor,
                                           double cell_deg) {
  mapping::VisibilityGrid g;
  const int w = frame.depth.width(), h = frame.depth.height();
  if (w <= 0 || h <= 0) return g;
  const int block = std::max(1, frame.camera.PixelsForAngle(cell_deg));
  g.width = (w + block - 1) / block;
  g.height = (h + block - 1) / block;
  const double s = 1.0 / block;
  g.fx = frame.camera.fx * s;
  g.fy = frame.camera.fy * s;
  g.cx = (frame.camera.cx + 0.5) * s - 0.5;
  g.cy = (frame.camera.cy + 0.5) * s - 0.5;
  g.max_depth_m = sensor.max_depth_m;
  // The nearest depth of a block is its smallest valid raw value: raw - 1 in uint16 sends the
  // invalid 0 to 65535, and the invalid 65535 to 65534, above every measurement. Every other
  // pixel in u and v is enough for cells of many pixels.
  const int step = block >= 4 ? 2 : 1;
  std::vector<uint16_t> nearest(static_cast<size_t>(g.width) * g.height, 0xFFFF);
  const uint16_t* raw = frame.depth.raw.data.data();
  for (int v = 0; v < h; v += step) {
    uint16_t* row = nearest.data() + static_cast<size_t>(v / block) * g.width;
    const uint16_t* in = raw + static_cast<size_t>(v) * w;
    for (int u = 0; u < w; u += step) {
      const uint16_t r = static_cast<uint16_t>(in[u] - 1u);
      uint16_t& cell = row[u / block];
      cell = std::min(cell, r);
    }
  }
  g.depth_m.resize(nearest.size());
  const double to_m = 1.0 / frame.depth.depth_scale;
  for (size_t i = 0; i < nearest.size(); ++i) {
    const double z = (nearest[i] + 1.0) * to_m;
    g.depth_m[i] = nearest[i] >= 0xFFFE || z > sensor.max_depth_m ? 0.0f : static_cast<float>(z);
  }
  return g;
}

std::optional<mapping::FrameObservations> MakeFrameObservations(
    const RgbdFrame& frame, const FrameResult& result, const SensorConfig& sensor,
    const std::optional<Eigen::Vector3d>& up_world, const MapObservationConfig& config) {
  if (!result.T_world_camera) return std::nullopt;
  const Eigen::Isometry3d& T = *result.T_world_camera;
  mapping::FrameObservations f;
  f.frame_index = result.frame_index;
  f.timestamp = result.timestamp;
  f.T_world_camera = T;
  f.up_world = up_world ? up_world->normalized() : (T.linear() * result.up_cam).normalized();
  for (size_t c = 0; c < result.components.size(); ++c) {
    const components::Component& comp = result.components[c];
    for (const int pi : comp.plane_indices) {
      if (pi < 0 || static_cast<size_t>(pi) >= result.planes.size()) continue;
      mapping::Observation o =
          MakeObservation(frame, result.planes[static_cast<size_t>(pi)], comp.plane_cam, T, sensor,
                          config.max_footprint_samples);
      o.label = comp.label;
      o.accepted = true;
      o.frame_component = static_cast<int>(c);
      o.score = comp.score;
      f.observations.push_back(std::move(o));
    }
  }
  if (config.rejected_votes) {
    for (const components::RejectedPlane& rp : result.rejected) {
      if (!VotesOnLabel(rp) || rp.plane_index < 0 ||
          static_cast<size_t>(rp.plane_index) >= result.planes.size())
        continue;
      mapping::Observation o =
          MakeObservation(frame, result.planes[static_cast<size_t>(rp.plane_index)], rp.plane_cam,
                          T, sensor, config.max_footprint_samples);
      o.label = rp.label;
      o.accepted = false;
      f.observations.push_back(std::move(o));
    }
  }
  f.visibility = MakeVisibilityGrid(frame, sensor, config.visibility_cell_deg);
  return f;
}

}  // namespace strux::pipeline
