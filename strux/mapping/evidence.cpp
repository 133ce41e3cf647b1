#include "strux/mapping/evidence.hpp"

#include <algorithm>
#include <cmath>

#include "strux/mapping/segments.hpp"

namespace strux::mapping {
namespace {

/// What the grid shows at a sample point.
enum class SampleView { kHidden, kSeen, kSeenThrough };

/// Whether world point `p` of a plane with normal `n` would have been seen (see
/// VisibleFraction), and if so whether the depth there lies behind it (seen through); `cos_max`
/// is the cosine of the largest viewing angle.
SampleView ViewSample(const Eigen::Vector3d& p, const Eigen::Vector3d& n,
                      const VisibilityGrid& grid, const Eigen::Isometry3d& T_camera_world,
                      const Eigen::Vector3d& camera_world, double cos_max, double occlusion_m,
                      double min_depth_m) {
  const Eigen::Vector3d to_camera = camera_world - p;
  const double range = to_camera.norm();
  if (!(range > 0.0) || n.dot(to_camera) < cos_max * range) return SampleView::kHidden;
  const Eigen::Vector3d q = T_camera_world * p;
  if (!(q.z() > min_depth_m && q.z() < grid.max_depth_m)) return SampleView::kHidden;
  // Grid pixel centres are at integer coordinates.
  const long col = std::lround(grid.fx * q.x() / q.z() + grid.cx);
  const long row = std::lround(grid.fy * q.y() / q.z() + grid.cy);
  if (col < 0 || row < 0 || col >= grid.width || row >= grid.height) return SampleView::kHidden;
  const float depth = grid.depth_m[static_cast<size_t>(row) * grid.width + col];
  if (!(depth > 0.0f) || depth < q.z() - occlusion_m) return SampleView::kHidden;
  // Depth beyond the sample: the camera saw through where the surface should be. The grid
  // holds each cell's nearest depth, so this is the whole cell seeing past the plane.
  return depth > q.z() + occlusion_m ? SampleView::kSeenThrough : SampleView::kSeen;
}

}  // namespace

std::vector<Eigen::Vector3d> SamplePoints(const MapComponent& comp, int samples_per_segment) {
  std::vector<Eigen::Vector3d> out;
  for (const Segment& s : comp.segments) {
    const Polygon2d& poly = s.polygon_plane;
    if (poly.empty()) continue;
    const Eigen::Vector2d c = VertexMean(poly);
    out.push_back(ToWorld(comp.basis, c));
    const int extra = samples_per_segment - 1;
    for (int k = 0; k < extra; ++k) {
      const size_t i = static_cast<size_t>(k) * poly.size() / static_cast<size_t>(extra);
      out.push_back(ToWorld(comp.basis, c + 0.6 * (poly[i] - c)));
    }
  }
  return out;
}

double VisibleFraction(const MapComponent& comp, double sigma_m, const VisibilityGrid& grid,
                       const Eigen::Isometry3d& T_world_camera, const EvidenceConfig& config) {
  return ViewOf(comp, sigma_m, grid, T_world_camera, config).visible;
}

ComponentView ViewOf(const MapComponent& comp, double sigma_m, const VisibilityGrid& grid,
                     const Eigen::Isometry3d& T_world_camera, const EvidenceConfig& config) {
  const size_t cells =
      static_cast<size_t>(std::max(grid.width, 0)) * static_cast<size_t>(std::max(grid.height, 0));
  if (cells == 0 || grid.depth_m.size() < cells || !(grid.fx > 0.0 && grid.fy > 0.0)) return {};
  const Eigen::Vector3d camera = T_world_camera.translation();
  // Cheap rejection: the camera behind the plane or the plane out of range.
  const double camera_side = comp.plane_world.SignedDistance(camera);
  if (!(camera_side > 0.0) || camera_side > grid.max_depth_m) return {};
  const std::vector<Eigen::Vector3d> samples = SamplePoints(comp, config.samples_per_segment);
  if (samples.empty()) return {};
  const Eigen::Isometry3d T_camera_world = T_world_camera.inverse();
  const double cos_max = std::cos(config.max_view_angle_deg * M_PI / 180.0);
  const double occlusion_m = std::max(config.occlusion_margin_m, config.occlusion_sigmas * sigma_m);
  int seen = 0, through = 0;
  for (const Eigen::Vector3d& p : samples) {
    const SampleView v = ViewSample(p, comp.plane_world.normal, grid, T_camera_world, camera,
                                    cos_max, occlusion_m, config.min_depth_m);
    seen += v != SampleView::kHidden;
    through += v == SampleView::kSeenThrough;
  }
  const double n = static_cast<double>(samples.size());
  return {seen / n, through / n};
}

bool IsReliable(const MapComponent& comp, const EvidenceConfig& config) {
  if (comp.observations < config.min_observations) return false;
  const double labelled = comp.observations + comp.other_label_votes;
  if (comp.observations / labelled < config.min_label_fraction) return false;
  const double seen_or_missed = comp.observations + comp.missed;
  if (comp.missed / seen_or_missed > config.max_missed_fraction) return false;
  const double seen_or_through = comp.observations + comp.seen_through;
  return comp.seen_through / seen_or_through <= config.max_seen_through_fraction;
}

}  // namespace strux::mapping
