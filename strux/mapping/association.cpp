#include "strux/mapping/association.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "strux/mapping/segments.hpp"

namespace strux::mapping {
namespace {

double CosDeg(double deg) { return std::cos(deg * M_PI / 180.0); }

/// Angle between unit normals, degrees, or nullopt beyond the limit (one dot product).
std::optional<double> NormalAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                  const AssociationConfig& config) {
  const double c = std::clamp(a.dot(b), -1.0, 1.0);
  if (c < CosDeg(config.max_angle_deg)) return std::nullopt;
  return std::acos(c) * 180.0 / M_PI;
}

/// Centroid of a component's points (its basis origin when it has none), world.
Eigen::Vector3d ComponentCentroid(const MapComponent& c) {
  return c.stats_world.count > 0.0 ? Eigen::Vector3d(c.stats_world.sum / c.stats_world.count)
                                   : c.basis.origin_world;
}

/// The point of segment `index` of `comp` nearest to world point `p` (lifted to the world).
Eigen::Vector3d NearestOnSegment(const MapComponent& comp, int index, const Eigen::Vector3d& p) {
  const Polygon2d& poly = comp.segments[static_cast<size_t>(index)].polygon_plane;
  return ToWorld(comp.basis, NearestPoint(poly, ToPlane(comp.basis, p)));
}

/// Combines the three tests into one cost, or nullopt when the offsets disagree.
std::optional<double> Cost(double angle_deg, double d1_m, double d2_m, double tol_m, double gap_m,
                           double max_gap_m, const AssociationConfig& config) {
  const double offset = std::max(std::abs(d1_m), std::abs(d2_m));
  if (offset > tol_m) return std::nullopt;
  return angle_deg / config.max_angle_deg + offset / tol_m + gap_m / std::max(max_gap_m, 1e-3);
}

}  // namespace

double OffsetTolerance(const AssociationConfig& config, double sigma_a_m, double sigma_b_m) {
  const double k = config.offset_sigmas * std::sqrt(sigma_a_m * sigma_a_m + sigma_b_m * sigma_b_m);
  return std::min(std::max(config.min_offset_tol_m, k), config.max_offset_tol_m);
}

double MaxGap(const AssociationConfig& config, SemanticClass label) {
  const bool horizontal = label == SemanticClass::kFloor || label == SemanticClass::kCeiling;
  return horizontal ? config.floor_max_gap_m : config.wall_max_gap_m;
}

Eigen::Vector3d ObservationCentroid(const Observation& obs) {
  if (obs.stats_world.count > 0.0) return obs.stats_world.sum / obs.stats_world.count;
  if (!obs.footprint_world.empty()) {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : obs.footprint_world) m += p;
    return m / static_cast<double>(obs.footprint_world.size());
  }
  return -obs.plane_world.d * obs.plane_world.normal;
}

std::optional<double> MatchObservation(const Observation& obs, const Eigen::Vector3d& obs_centroid,
                                       const MapComponent& comp, double comp_sigma_m,
                                       const AssociationConfig& config) {
  // Cheap tests first: the normal, then the centroid's distance to the component's plane
  // (the tolerance never exceeds max_offset_tol_m).
  const auto angle = NormalAngle(obs.plane_world.normal, comp.plane_world.normal, config);
  if (!angle) return std::nullopt;
  const double d1 = comp.plane_world.SignedDistance(obs_centroid);
  const double tol = OffsetTolerance(config, obs.sigma_m, comp_sigma_m);
  if (std::abs(d1) > tol) return std::nullopt;
  if (comp.segments.empty()) return Cost(*angle, d1, d1, tol, 0.0, 1.0, config);
  Polygon2d foot = obs.footprint_world.empty() ? Polygon2d{ToPlane(comp.basis, obs_centroid)}
                                               : ProjectFootprint(comp.basis, obs.footprint_world);
  int nearest = -1;
  const double max_gap = MaxGap(config, comp.label);
  const double gap = DistanceToSegments(comp.segments, foot, &nearest, max_gap);
  if (nearest < 0) return std::nullopt;
  const double d2 = obs.plane_world.SignedDistance(NearestOnSegment(comp, nearest, obs_centroid));
  return Cost(*angle, d1, d2, tol, gap, max_gap, config);
}

std::optional<double> MatchComponents(const MapComponent& a, double sigma_a_m,
                                      const MapComponent& b, double sigma_b_m,
                                      const AssociationConfig& config) {
  const auto angle = NormalAngle(a.plane_world.normal, b.plane_world.normal, config);
  if (!angle || a.segments.empty() || b.segments.empty()) return std::nullopt;
  // Pre-filter on the centroids, allowing for the lever arm of the angle between the planes.
  const Eigen::Vector3d ca = ComponentCentroid(a), cb = ComponentCentroid(b);
  const double tol = OffsetTolerance(config, sigma_a_m, sigma_b_m);
  const double lever = (ca - cb).norm() * std::sin(*angle * M_PI / 180.0);
  if (std::abs(a.plane_world.SignedDistance(cb)) > tol + lever) return std::nullopt;
  // The nearest pair of segments, both in a's basis.
  const double max_gap = MaxGap(config, a.label);
  std::vector<Segment> b_in_a = b.segments;
  Rebase(b_in_a, b.basis, a.basis);
  double gap = std::numeric_limits<double>::infinity();
  int ia = -1, jb = -1;
  for (size_t j = 0; j < b_in_a.size(); ++j) {
    int i = -1;
    const double g = DistanceToSegments(a.segments, b_in_a[j].polygon_plane, &i, max_gap);
    if (i >= 0 && g < gap) gap = g, ia = i, jb = static_cast<int>(j);
  }
  if (ia < 0) return std::nullopt;
  // Anchors where the two meet, so that a long segment's tilt has no lever arm.
  const Eigen::Vector3d anchor_a =
      ToWorld(a.basis, NearestPoint(a.segments[static_cast<size_t>(ia)].polygon_plane,
                                    VertexMean(b_in_a[static_cast<size_t>(jb)].polygon_plane)));
  const Eigen::Vector3d anchor_b = NearestOnSegment(b, jb, anchor_a);
  const double d1 = b.plane_world.SignedDistance(anchor_a);
  const double d2 = a.plane_world.SignedDistance(anchor_b);
  return Cost(*angle, d1, d2, tol, gap, max_gap, config);
}

}  // namespace strux::mapping
