#include "strux/components/completion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "strux/geometry/plane_refit.hpp"

namespace strux::components {
namespace {

/// Cells of the stride-`s` grid (row-major, ceil(W / s) per row) holding a pixel that some
/// geometric plane claimed: any plane, so that a rejected cabinet front keeps its pixels out of
/// the wall behind it.
std::vector<uint8_t> ClaimedCells(const std::vector<DetectedPlane>& planes, int W, int H, int s) {
  const int gw = (W + s - 1) / s, gh = (H + s - 1) / s;
  std::vector<uint8_t> claimed(static_cast<size_t>(gw) * gh, 0);
  for (const auto& p : planes) {
    for (const int32_t px : p.inlier_pixels) {
      if (px < 0 || px >= W * H) continue;
      claimed[static_cast<size_t>(px / W / s) * gw + (px % W) / s] = 1;
    }
  }
  return claimed;
}

/// Step 1: unclaimed labelled pixels within the noise band join the closest component.
void CompleteInto(const std::vector<DetectedPlane>& planes,
                  const std::vector<Component>& components, const Image<uint8_t>& class_image,
                  const DepthImage& depth, const PinholeCamera& camera, int s,
                  const SensorConfig& sensor, const CompletionConfig& config,
                  CompletionResult& out) {
  const int W = depth.width();
  const int gw = (W + s - 1) / s, gh = (depth.height() + s - 1) / s;
  const std::vector<uint8_t> claimed = ClaimedCells(planes, W, depth.height(), s);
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

namespace {

/// The largest floor component within max_refit_angle_deg of the tracked floor, or -1.
int TrackedFloorComponent(const std::vector<Component>& components, const Plane& floor_cam,
                          const CompletionConfig& config) {
  int target = -1;
  for (size_t c = 0; c < components.size(); ++c) {
    const Component& comp = components[c];
    if (comp.label != SemanticClass::kFloor ||
        comp.plane_cam.AngleDeg(floor_cam) > config.max_refit_angle_deg)
      continue;
    if (target < 0 || comp.inliers > components[static_cast<size_t>(target)].inliers)
      target = static_cast<int>(c);
  }
  return target;
}

/// Half-width of the tracked floor's band at depth z, metres: max(track_band_m, the clamped
/// noise band of the labelled completion).
double TrackBand(double z, const SensorConfig& sensor, const CompletionConfig& config) {
  return std::max(config.track_band_m, std::clamp(config.sigma_factor * sensor.depth_noise.Sigma(z),
                                                  config.min_band_m, config.max_band_m));
}

/// True when plane `p` is a piece of the tracked floor: normal within max_refit_angle_deg,
/// centroid within the track band.
bool OnTrackedFloor(const DetectedPlane& p, const Plane& floor_cam, const SensorConfig& sensor,
                    const CompletionConfig& config) {
  const double band = TrackBand(p.centroid_cam.z(), sensor, config);
  return p.plane_cam.AngleDeg(floor_cam) <= config.max_refit_angle_deg &&
         std::abs(floor_cam.SignedDistance(p.centroid_cam)) <= band;
}

/// The pieces of the tracked floor that validation dropped (tilted by depth distortion, or
/// measured off the floor height) and the other floor components on it join component `target`.
void AbsorbFloorPieces(const std::vector<DetectedPlane>& planes, int target, const Plane& floor_cam,
                       const SensorConfig& sensor, const CompletionConfig& config,
                       std::vector<Component>* components, std::vector<RejectedPlane>* rejected) {
  Component& into = (*components)[static_cast<size_t>(target)];
  auto absorb = [&](int pi) {
    into.plane_indices.push_back(pi);
    into.inliers += static_cast<int>(planes[static_cast<size_t>(pi)].inlier_pixels.size());
  };
  std::vector<RejectedPlane> kept_rejected;
  for (const RejectedPlane& r : *rejected) {
    const bool piece =
        r.label != SemanticClass::kWall &&
        OnTrackedFloor(planes[static_cast<size_t>(r.plane_index)], floor_cam, sensor, config);
    if (piece) {
      absorb(r.plane_index);
    } else {
      kept_rejected.push_back(r);
    }
  }
  *rejected = std::move(kept_rejected);
  std::vector<Component> kept;
  for (size_t c = 0; c < components->size(); ++c) {
    Component& comp = (*components)[c];
    if (static_cast<int>(c) != target && comp.label == SemanticClass::kFloor &&
        OnTrackedFloor(planes[static_cast<size_t>(comp.plane_index)], floor_cam, sensor, config)) {
      for (const int pi : comp.plane_indices) absorb(pi);
      comp.label = SemanticClass::kNone;  // marked: dropped below
    }
  }
  std::sort(into.plane_indices.begin(), into.plane_indices.end());
  components->erase(
      std::remove_if(components->begin(), components->end(),
                     [](const Component& c) { return c.label == SemanticClass::kNone; }),
      components->end());
}

}  // namespace

namespace {

/// Heights (along up_cam, camera-relative, metres) of a component's points, and the share of
/// its columns whose topmost pixel is in the image's top rows (the wall leaves the image).
struct ComponentHeights {
  std::vector<double> heights;
  std::vector<int> top_row;  ///< Per image column its topmost pixel's row; height if none.
  double top_at_border = 0.0;
};

ComponentHeights HeightsOf(const std::vector<DetectedPlane>& planes, const Component& c,
                           const std::vector<int32_t>& completed, const DepthImage& depth,
                           const PinholeCamera& camera, int stride_px,
                           const Eigen::Vector3d& up_cam) {
  ComponentHeights out;
  const int W = depth.width(), H = depth.height();
  std::vector<int>& top = out.top_row;
  top.assign(static_cast<size_t>(W), H);
  auto visit = [&](const std::vector<int32_t>& pixels) {
    for (const int32_t px : pixels) {
      if (px < 0 || px >= W * H) continue;
      const double z = depth.MetresAt(static_cast<size_t>(px));
      if (!(z > 0.0)) continue;
      out.heights.push_back(up_cam.dot(camera.Backproject(px % W, px / W, z)));
      top[static_cast<size_t>(px % W)] = std::min(top[static_cast<size_t>(px % W)], px / W);
    }
  };
  for (const int pi : c.plane_indices) visit(planes[static_cast<size_t>(pi)].inlier_pixels);
  visit(completed);
  int columns = 0, at_border = 0;
  for (const int v : top) {
    if (v >= H) continue;
    ++columns;
    at_border += v <= 2 * stride_px;
  }
  out.top_at_border = columns > 0 ? static_cast<double>(at_border) / columns : 0.0;
  return out;
}

/// True when an up-facing horizontal plane of `planes` lies at height `top_cam` (camera-relative
/// along up_cam) within the tolerance, its centroid within reach of `wall_cam`.
bool SurfaceOnTop(const std::vector<DetectedPlane>& planes, const Plane& wall_cam, double top_cam,
                  const Eigen::Vector3d& up_cam, const CompletionConfig& config) {
  const double cos_horizontal = std::cos(10.0 * M_PI / 180.0);
  for (const auto& p : planes) {
    if (p.plane_cam.normal.dot(up_cam) < cos_horizontal) continue;  // faces up (to the camera)
    if (std::abs(up_cam.dot(p.centroid_cam) - top_cam) > config.furniture_surface_tol_m) continue;
    if (std::abs(wall_cam.SignedDistance(p.centroid_cam)) > config.furniture_surface_reach_m)
      continue;
    return true;
  }
  return false;
}

/// A wall's top edge as FurnitureTopTest sees it: its height and its per-column top rows.
struct WallTop {
  double top_cam = 0.0;      ///< 95th percentile height along up_cam; +inf if it leaves the image.
  std::vector<int> top_row;  ///< Per column the topmost pixel's row (no_row if none).
  int no_row = 0;            ///< The image height.
};

/// True when the wall `behind` stands behind `front` as the wall a cabinet or shelf stands
/// against: parallel (within 10 degrees); behind the front's centroid by more than
/// furniture_surface_tol_m plus three sigma of two depth measurements there (pieces of one noisy
/// far wall are not a wall behind another), and by at most furniture_surface_reach_m; higher by
/// more than the tolerance; and seen above the front's top edge in most of the front's columns.
/// Then the front's top edge is real, not where an occluder cuts a wall off.
bool StandsAgainst(const Component& front, const WallTop& front_top, const Component& behind,
                   const WallTop& behind_top, int stride_px, const SensorConfig& sensor,
                   const CompletionConfig& config) {
  if (behind.plane_cam.normal.dot(front.plane_cam.normal) < std::cos(10.0 * M_PI / 180.0))
    return false;
  // Canonical planes face the camera: a point in front of `behind` has a positive distance.
  const double gap_m = behind.plane_cam.SignedDistance(front.centroid_cam);
  const double noise_m =
      3.0 * std::sqrt(2.0) * sensor.depth_noise.Sigma(std::max(0.0, front.centroid_cam.z()));
  if (gap_m <= config.furniture_surface_tol_m + noise_m || gap_m > config.furniture_surface_reach_m)
    return false;
  if (!(behind_top.top_cam > front_top.top_cam + config.furniture_surface_tol_m)) return false;
  int columns = 0, above = 0;
  for (size_t u = 0; u < front_top.top_row.size(); ++u) {
    const int v = front_top.top_row[u];
    if (v >= front_top.no_row) continue;  // the front has no pixel in this column
    ++columns;
    above += behind_top.top_row[u] < v - 2 * stride_px;
  }
  return columns > 0 && 2 * above > columns;
}

/// FurnitureTopTest's verdict for wall `ci` (its top in view): at furniture height under an
/// up-facing surface, or standing against a wall seen above it (at any height: a wardrobe).
bool IsFurniture(const std::vector<DetectedPlane>& planes, const std::vector<Component>& components,
                 const std::vector<std::optional<WallTop>>& tops, size_t ci,
                 double floor_height_cam_m, const Eigen::Vector3d& up_cam, int stride_px,
                 const SensorConfig& sensor, const CompletionConfig& config) {
  const WallTop& front = *tops[ci];
  if (front.top_cam - floor_height_cam_m < config.furniture_max_top_m &&
      SurfaceOnTop(planes, components[ci].plane_cam, front.top_cam, up_cam, config))
    return true;
  for (size_t j = 0; j < components.size(); ++j) {
    if (j != ci && tops[j] &&
        StandsAgainst(components[ci], front, components[j], *tops[j], stride_px, sensor, config))
      return true;
  }
  return false;
}

}  // namespace

void FurnitureTopTest(const std::vector<DetectedPlane>& planes,
                      const std::vector<Component>& components, const DepthImage& depth,
                      const PinholeCamera& camera, int stride_px, const Eigen::Vector3d& up_cam,
                      std::optional<double> floor_height_cam_m, const SensorConfig& sensor,
                      const CompletionConfig& config, CompletionResult* result) {
  if (!config.reject_furniture_height_walls || !floor_height_cam_m || stride_px < 1) return;
  // Every wall's top edge first (one leaving the image upward counts as high), so that the
  // verdicts do not depend on the order of the components.
  std::vector<std::optional<WallTop>> tops(components.size());
  for (size_t ci = 0; ci < components.size(); ++ci) {
    const Component& c = components[ci];
    if (c.label != SemanticClass::kWall) continue;
    ComponentHeights h = HeightsOf(planes, c, result->pixels[ci], depth, camera, stride_px, up_cam);
    if (h.heights.size() < 20) continue;
    WallTop& t = tops[ci].emplace();
    t.top_row = std::move(h.top_row);
    t.no_row = depth.height();
    if (h.top_at_border > 0.3) {
      t.top_cam = std::numeric_limits<double>::infinity();
      continue;
    }
    const size_t k = h.heights.size() * 95 / 100;
    std::nth_element(h.heights.begin(), h.heights.begin() + static_cast<long>(k), h.heights.end());
    t.top_cam = h.heights[k];
  }
  for (size_t ci = 0; ci < components.size(); ++ci) {
    const bool top_in_view = tops[ci] && std::isfinite(tops[ci]->top_cam);
    if (!top_in_view || result->top_edge[ci] == TopEdge::kFree) continue;
    if (IsFurniture(planes, components, tops, ci, *floor_height_cam_m, up_cam, stride_px, sensor,
                    config))
      result->top_edge[ci] = TopEdge::kFurniture;
  }
}

void AbsorbTrackedFloorPieces(const std::vector<DetectedPlane>& planes,
                              const Plane& tracked_floor_cam, const SensorConfig& sensor,
                              const CompletionConfig& config,
                              const std::optional<Eigen::Isometry3d>& T_world_camera,
                              std::vector<Component>* components,
                              std::vector<RejectedPlane>* rejected) {
  if (!config.complete_floor_from_track) return;
  const Plane floor = tracked_floor_cam.OrientedToward(Eigen::Vector3d::Zero());
  int target = TrackedFloorComponent(*components, floor, config);
  if (target < 0) {
    // No floor component: the largest dropped piece of the tracked floor becomes it.
    const RejectedPlane* best = nullptr;
    for (const RejectedPlane& r : *rejected) {
      const DetectedPlane& p = planes[static_cast<size_t>(r.plane_index)];
      if (r.label == SemanticClass::kWall || !OnTrackedFloor(p, floor, sensor, config)) continue;
      if (!best || p.inlier_pixels.size() >
                       planes[static_cast<size_t>(best->plane_index)].inlier_pixels.size())
        best = &r;
    }
    if (!best) return;
    const DetectedPlane& p = planes[static_cast<size_t>(best->plane_index)];
    Component c;
    c.label = SemanticClass::kFloor;
    c.plane_index = best->plane_index;
    c.plane_indices = {best->plane_index};
    c.plane_cam = p.plane_cam;
    c.centroid_cam = p.centroid_cam;
    if (T_world_camera) c.plane_world = p.plane_cam.Transformed(*T_world_camera);
    c.inliers = static_cast<int>(p.inlier_pixels.size());
    const int index = best->plane_index;
    rejected->erase(std::remove_if(rejected->begin(), rejected->end(),
                                   [&](const RejectedPlane& r) { return r.plane_index == index; }),
                    rejected->end());
    components->push_back(std::move(c));
    target = static_cast<int>(components->size()) - 1;
  }
  AbsorbFloorPieces(planes, target, floor, sensor, config, components, rejected);
  std::sort(components->begin(), components->end(),
            [](const Component& a, const Component& b) { return a.plane_index < b.plane_index; });
}

namespace {

/// The free grid pixels (not in `taken`) within max(track_band_m, the noise band) of `plane`.
void CollectBand(const DepthImage& depth, const PinholeCamera& camera, int s,
                 const std::vector<uint8_t>& taken, const Plane& plane, const SensorConfig& sensor,
                 const CompletionConfig& config, std::vector<int32_t>* pixels, PlaneStats* stats) {
  const int W = depth.width();
  const int gw = (W + s - 1) / s, gh = (depth.height() + s - 1) / s;
  pixels->clear();
  *stats = PlaneStats{};
  for (int gv = 0; gv < gh; ++gv) {
    for (int gu = 0; gu < gw; ++gu) {
      if (taken[static_cast<size_t>(gv) * gw + gu]) continue;
      const int u = gu * s, v = gv * s;
      const size_t i = static_cast<size_t>(v) * W + u;
      const double z = depth.MetresAt(i);
      if (!(z >= sensor.min_depth_m && z <= sensor.max_depth_m)) continue;
      const Eigen::Vector3d p = camera.Backproject(u, v, z);
      if (std::abs(plane.SignedDistance(p)) > TrackBand(z, sensor, config)) continue;
      pixels->push_back(static_cast<int32_t>(i));
      stats->Add(p);
    }
  }
}

}  // namespace

void CompleteFloorFromTrack(const std::vector<DetectedPlane>& planes,
                            const std::vector<Component>& components,
                            const Plane& tracked_floor_cam, const DepthImage& depth,
                            const PinholeCamera& camera, int stride_px, const SensorConfig& sensor,
                            const CompletionConfig& config, CompletionResult* result) {
  if (!config.complete_floor_from_track || stride_px < 1) return;
  const Plane floor = tracked_floor_cam.OrientedToward(Eigen::Vector3d::Zero());
  const int target = TrackedFloorComponent(components, floor, config);
  if (target < 0) return;
  const int W = depth.width(), s = stride_px;
  const int gw = (W + s - 1) / s;
  std::vector<uint8_t> taken = ClaimedCells(planes, W, depth.height(), s);
  for (const auto& pixels : result->pixels) {
    for (const int32_t px : pixels) taken[static_cast<size_t>(px / W / s) * gw + (px % W) / s] = 1;
  }
  auto& out_pixels = result->pixels[static_cast<size_t>(target)];
  auto& out_stats = result->stats[static_cast<size_t>(target)];
  std::vector<int32_t> band_pixels;
  PlaneStats band_stats;
  CollectBand(depth, camera, s, taken, floor, sensor, config, &band_pixels, &band_stats);
  // The tracked floor is a few cm / 1-2 deg off this frame's floor (pose error, depth
  // distortion): collect once more around the fit of the component and the first collection.
  PlaneStats all = band_stats;
  for (const int pi : components[static_cast<size_t>(target)].plane_indices)
    all.Merge(planes[static_cast<size_t>(pi)].stats);
  if (const auto fit = all.Fit();
      fit && all.count >= 3.0 && fit->plane.AngleDeg(floor) <= config.max_refit_angle_deg) {
    CollectBand(depth, camera, s, taken, fit->plane, sensor, config, &band_pixels, &band_stats);
  }
  out_pixels.insert(out_pixels.end(), band_pixels.begin(), band_pixels.end());
  out_stats.Merge(band_stats);
  std::sort(out_pixels.begin(), out_pixels.end());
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

FinishedComponents ApplyCompletion(const std::vector<DetectedPlane>& planes,
                                   std::vector<Component> components, CompletionResult completed,
                                   const std::vector<uint8_t>& seen_free, const DepthImage& depth,
                                   const PinholeCamera& camera,
                                   const std::optional<Eigen::Isometry3d>& T_world_camera,
                                   const SensorConfig& sensor, const CompletionConfig& config) {
  FinishedComponents out;
  for (size_t i = 0; i < components.size(); ++i) {
    Component& c = components[i];
    const TopEdge top = completed.top_edge[i];
    if (top == TopEdge::kFree || top == TopEdge::kFurniture || seen_free[i]) {
      const auto reason = top == TopEdge::kFurniture ? RejectReason::kWallFurnitureTop
                          : top == TopEdge::kFree    ? RejectReason::kWallFreeTop
                                                     : RejectReason::kWallFreeTopSeen;
      for (const int pi : c.plane_indices)
        out.rejected.push_back({pi, planes[static_cast<size_t>(pi)].plane_cam, c.label, reason});
      continue;
    }
    c.completed_pixels = std::move(completed.pixels[i]);
    // Refit over the whole visible extent: inliers of the plane(s) + the completed points.
    if (const auto refit = RefitCompletedComponent(planes, c, depth, camera, sensor, config)) {
      c.plane_cam = refit->plane_cam;
      c.centroid_cam = refit->centroid_cam;
      if (T_world_camera) c.plane_world = c.plane_cam.Transformed(*T_world_camera);
    }
    out.kept.push_back(std::move(c));
  }
  return out;
}

}  // namespace strux::components
