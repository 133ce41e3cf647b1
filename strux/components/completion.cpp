#include "strux/components/completion.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "strux/geometry/plane_refit.hpp"

namespace strux::components {
namespace {

/// Step 1: unclaimed labelled pixels within the noise band join the closest component.
void CompleteInto(const std::vector<DetectedPlane>& planes,
                  const std::vector<Component>& components, const Image<uint8_t>& class_image,
                  const DepthImage& depth, const PinholeCamera& camera, int s,
                  const SensorConfig& sensor, const CompletionConfig& config,
                  CompletionResult& out) {
  const int W = depth.width(), H = depth.height();
  const int gw = (W + s - 1) / s, gh = (H + s - 1) / s;
  // Pixels some geometric plane already claimed (any plane: a rejected cabinet front keeps its
  // pixels out of the wall behind it).
  std::vector<uint8_t> claimed(static_cast<size_t>(gw) * gh, 0);
  for (const auto& p : planes) {
    for (const int32_t px : p.inlier_pixels) {
      if (px < 0 || px >= W * H) continue;
      const int u = px % W, v = px / W;
      claimed[static_cast<size_t>(v / s) * gw + u / s] = 1;
    }
  }
  struct Cand {
    Eigen::Vector3f n;
    float d;
    uint8_t label;
  };
  std::vector<Cand> cand;
  cand.reserve(components.size());
  for (const auto& c : components) {
    cand.push_back({c.plane_cam.normal.cast<float>(), static_cast<float>(c.plane_cam.d),
                    static_cast<uint8_t>(c.label)});
  }
  const DepthNoiseModel& noise = sensor.depth_noise;
  const float k = static_cast<float>(config.sigma_factor);
  const float bmin = static_cast<float>(config.min_band_m);
  const float bmax = static_cast<float>(config.max_band_m);
  const float zmin = static_cast<float>(sensor.min_depth_m);
  const float zmax = static_cast<float>(sensor.max_depth_m);
  const float fx = static_cast<float>(camera.fx), fy = static_cast<float>(camera.fy);
  const float cx = static_cast<float>(camera.cx), cy = static_cast<float>(camera.cy);
  const uint8_t* cls = class_image.data.data();
  for (int gv = 0; gv < gh; ++gv) {
    const int v = gv * s;
    const float yf = (static_cast<float>(v) - cy) / fy;
    for (int gu = 0; gu < gw; ++gu) {
      if (claimed[static_cast<size_t>(gv) * gw + gu]) continue;
      const int u = gu * s;
      const size_t i = static_cast<size_t>(v) * W + u;
      const uint8_t label = cls[i];
      if (label != static_cast<uint8_t>(SemanticClass::kWall) &&
          label != static_cast<uint8_t>(SemanticClass::kFloor))
        continue;
      const float z = depth.MetresAt(i);
      if (!(z >= zmin && z <= zmax)) continue;
      const Eigen::Vector3f p((static_cast<float>(u) - cx) / fx * z, yf * z, z);
      const float band = std::clamp(k * noise.Sigma(z), bmin, bmax);
      int best = -1;
      float best_r = 1.0f;  // residual / band
      for (size_t c = 0; c < cand.size(); ++c) {
        if (cand[c].label != label) continue;
        const float r = std::abs(cand[c].n.dot(p) + cand[c].d) / band;
        if (r <= best_r) {
          best_r = r;
          best = static_cast<int>(c);
        }
      }
      if (best < 0) continue;
      out.pixels[static_cast<size_t>(best)].push_back(static_cast<int32_t>(i));
      out.stats[static_cast<size_t>(best)].Add(p.cast<double>());
    }
  }
}

/// What one column shows above a wall's topmost pixel.
enum class ColumnTop { kUndecided, kFree, kClosed };

/// Limits of the walk up a column, pixels (from the config's angles).
struct WalkLimits {
  int top_gap_px = 1;   ///< Most ambiguous pixels crossed.
  int max_walk_px = 1;  ///< Longest walk.
};

/// Walks up column `u` from the wall's topmost pixel `vt` while the pixels still lie on the
/// continued plane (the detector's inliers end raggedly below the true edge), through at most
/// top_gap_px ambiguous pixels (mixed depths at the edge), to the first pixel clearly off the
/// plane: behind it = free, nearer (the ceiling of a concave junction) = closed. A column that
/// reaches the image top, or walks more than max_walk_px (then the top inlier is not near the
/// surface's edge: a window sill, a split component), says nothing.
ColumnTop WalkUpColumn(const DepthImage& depth, const PinholeCamera& camera, const Plane& plane,
                       int u, int vt, const WalkLimits& limits, const DepthNoiseModel& noise,
                       const CompletionConfig& config) {
  const int W = depth.width();
  int ambiguous = 0;
  for (int v = vt - 1; v >= 0 && v >= vt - limits.max_walk_px; --v) {
    const float z = depth.MetresAt(static_cast<size_t>(v) * W + u);
    if (!(z > 0.0f)) {  // no measurement (glass, range, dropout)
      if (++ambiguous > limits.top_gap_px) break;
      continue;
    }
    const Eigen::Vector3d p = camera.Backproject(u, v, z);
    const double band = std::max(config.min_band_m, 3.0 * noise.Sigma(static_cast<double>(z)));
    // Signed distance of the measured point from the continued plane (the normal faces the
    // camera: < 0 is behind it). Perpendicular, not along the ray: a wall seen at a grazing
    // angle has large depth differences for points just off its plane.
    const double r = -plane.SignedDistance(p);
    if (r > std::max(config.top_margin_m, band)) return ColumnTop::kFree;
    if (r < -band) return ColumnTop::kClosed;
    if (std::abs(r) > band && ++ambiguous > limits.top_gap_px) break;
  }
  return ColumnTop::kUndecided;
}

/// Step 2: the free-top test of each wall (see the header).
void FreeTopTest(const std::vector<DetectedPlane>& planes, const std::vector<Component>& components,
                 const DepthImage& depth, const PinholeCamera& camera, int stride_px,
                 const Eigen::Vector3d& up_cam, const SensorConfig& sensor,
                 const CompletionConfig& config, CompletionResult& out) {
  // Image up is -y: test only when the camera roll keeps it near world up.
  const double roll_deg = std::atan2(std::abs(up_cam.x()), -up_cam.y()) * 180.0 / M_PI;
  if (!(roll_deg <= config.max_roll_deg)) return;
  const int W = depth.width(), H = depth.height();
  std::vector<int> top(static_cast<size_t>(W));
  const int k = 2 * stride_px;  // half-width of the edge slope check, pixels
  // The walk's limits and the decided width are angles of view: the same at every resolution.
  const WalkLimits limits{camera.PixelsForAngle(config.top_gap_angle_deg),
                          camera.PixelsForAngle(config.max_walk_angle_deg)};
  const int min_top_width_px = camera.PixelsForAngle(config.min_top_width_deg);
  for (size_t ci = 0; ci < components.size(); ++ci) {
    const Component& c = components[ci];
    if (c.label != SemanticClass::kWall) continue;
    // Topmost pixel of the component per image column.
    std::fill(top.begin(), top.end(), H);
    auto note = [&](int32_t px) {
      if (px < 0 || px >= W * H) return;
      const int u = px % W, v = px / W;
      top[static_cast<size_t>(u)] = std::min(top[static_cast<size_t>(u)], v);
    };
    for (const int pi : c.plane_indices)
      for (const int32_t px : planes[static_cast<size_t>(pi)].inlier_pixels) note(px);
    for (const int32_t px : out.pixels[ci]) note(px);
    int decided = 0, free = 0, spanned = 0;
    for (int u = 0; u < W; ++u) {
      const int vt = top[static_cast<size_t>(u)];
      if (vt >= H) continue;
      ++spanned;
      // Only columns where the top is an edge across the columns (the image of a horizontal
      // edge, slope below ~56 deg): at a side edge, which vertical perspective or roll slants,
      // the topmost pixel of a column has the side's neighbour (a door opening) above it.
      if (u < k || u + k >= W) continue;
      const int vl = top[static_cast<size_t>(u - k)], vr = top[static_cast<size_t>(u + k)];
      if (vl >= H || vr >= H || std::abs(vr - vl) > 3 * k) continue;
      const ColumnTop t =
          WalkUpColumn(depth, camera, c.plane_cam, u, vt, limits, sensor.depth_noise, config);
      decided += t != ColumnTop::kUndecided;
      free += t == ColumnTop::kFree;
    }
    // Decide only when the top edge is in view over a fair share of the wall's width (a wall
    // whose top leaves the image is judged by a few ragged columns otherwise). Columns are those
    // of the inlier grid, so their width is decided x stride_px pixels.
    if (decided * stride_px >= min_top_width_px && decided >= config.min_decided_fraction * spanned)
      out.top_edge[ci] =
          free > config.max_free_top_fraction * decided ? TopEdge::kFree : TopEdge::kClosed;
  }
}

}  // namespace

CompletionResult CompleteComponents(const std::vector<DetectedPlane>& planes,
                                    const std::vector<Component>& components,
                                    const Image<uint8_t>& class_image, const DepthImage& depth,
                                    const PinholeCamera& camera, int stride_px,
                                    const Eigen::Vector3d& up_cam, const SensorConfig& sensor,
                                    const CompletionConfig& config) {
  CompletionResult out;
  out.pixels.resize(components.size());
  out.stats.resize(components.size());
  out.top_edge.assign(components.size(), TopEdge::kUnknown);
  if (components.empty()) return out;
  if (stride_px < 1) throw std::invalid_argument("CompleteComponents: stride_px must be >= 1");
  if (!class_image.empty() &&
      (class_image.width != depth.width() || class_image.height != depth.height())) {
    throw std::invalid_argument(
        "CompleteComponents: class image is " + std::to_string(class_image.width) + "x" +
        std::to_string(class_image.height) + ", depth " + std::to_string(depth.width()) + "x" +
        std::to_string(depth.height()));
  }
  if (!class_image.empty() && config.enabled)
    CompleteInto(planes, components, class_image, depth, camera, stride_px, sensor, config, out);
  if (config.reject_free_top_walls)
    FreeTopTest(planes, components, depth, camera, stride_px, up_cam, sensor, config, out);
  return out;
}

std::optional<ComponentRefit> RefitCompletedComponent(
    const std::vector<DetectedPlane>& planes, const Component& component, const DepthImage& depth,
    const PinholeCamera& camera, const SensorConfig& sensor, const CompletionConfig& config) {
  if (!config.refit_planes || component.completed_pixels.size() < 3) return std::nullopt;
  const int W = depth.width();
  const size_t n_pix = static_cast<size_t>(W) * depth.height();
  // Every point of the component: inliers of its geometric planes, then the completed pixels.
  auto for_each_point = [&](auto&& f) {
    auto visit = [&](const std::vector<int32_t>& pixels) {
      for (const int32_t px : pixels) {
        if (px < 0 || static_cast<size_t>(px) >= n_pix) continue;
        const double z = depth.MetresAt(static_cast<size_t>(px));
        if (!(z > 0.0)) continue;
        f(camera.Backproject(px % W, px / W, z));
      }
    };
    for (const int pi : component.plane_indices)
      visit(planes[static_cast<size_t>(pi)].inlier_pixels);
    visit(component.completed_pixels);
  };
  // Unweighted sums (the centroid, and the origin of the weighted sums): the geometric planes
  // carry theirs, so only the completed pixels are back-projected for them.
  PlaneStats all;
  for (const int pi : component.plane_indices) all.Merge(planes[static_cast<size_t>(pi)].stats);
  for (const int32_t px : component.completed_pixels) {
    if (px < 0 || static_cast<size_t>(px) >= n_pix) continue;
    const double z = depth.MetresAt(static_cast<size_t>(px));
    if (z > 0.0) all.Add(camera.Backproject(px % W, px / W, z));
  }
  if (all.count < 3.0) return std::nullopt;
  ComponentRefit out;
  out.centroid_cam = all.sum / all.count;
  const RefitOptions options{config.refit_irls_passes, config.refit_cut_sigmas};
  out.plane_cam = RefitWeighted(component.plane_cam, out.centroid_cam, sensor.depth_noise, options,
                                [&](const RefitPass& pass, CentredPlaneStats& sums) {
                                  for_each_point([&](const Eigen::Vector3d& p) {
                                    const double w = pass.Weight(p);
                                    if (w > 0.0) sums.Add(p, w);
                                  });
                                });
  if (out.plane_cam.AngleDeg(component.plane_cam) > config.max_refit_angle_deg) return std::nullopt;
  return out;
}

}  // namespace strux::components
