#include "strux/components/coplanar_merge.hpp"

#include <algorithm>
#include <cmath>

namespace strux::components {

bool Coplanar(const Plane& plane_a, const Eigen::Vector3d& centroid_a, const Plane& plane_b,
              const Eigen::Vector3d& centroid_b, const CoplanarMergeOptions& options,
              const DepthNoiseModel& noise) {
  if (std::abs(plane_a.normal.dot(plane_b.normal)) < std::cos(options.angle_deg * M_PI / 180.0))
    return false;
  // Distances of each centroid to the other's plane, not the offsets d: a far piece that is
  // 1 deg off moves d by its distance x 1 deg although it lies on the plane.
  auto tol = [&](const Eigen::Vector3d& c) {
    return options.offset_m + options.offset_sigmas * noise.Sigma(std::max(0.0, c.z()));
  };
  return std::abs(plane_b.SignedDistance(centroid_a)) <= tol(centroid_a) &&
         std::abs(plane_a.SignedDistance(centroid_b)) <= tol(centroid_b);
}

std::vector<Component> MergeCoplanarComponents(
    const std::vector<DetectedPlane>& planes, std::vector<Component> components,
    const CoplanarMergeOptions& options, const DepthNoiseModel& noise,
    const std::optional<Eigen::Isometry3d>& T_world_camera) {
  std::stable_sort(components.begin(), components.end(),
                   [](const Component& a, const Component& b) { return a.inliers > b.inliers; });
  std::vector<Component> merged;
  std::vector<PlaneStats> sums;
  for (Component& c : components) {
    const bool may_merge = (c.label == SemanticClass::kFloor && options.floors) ||
                           (c.label == SemanticClass::kWall && options.walls);
    Component* into = nullptr;
    size_t m = 0;
    for (; may_merge && m < merged.size(); ++m) {
      if (merged[m].label == c.label && Coplanar(merged[m].plane_cam, merged[m].centroid_cam,
                                                 c.plane_cam, c.centroid_cam, options, noise)) {
        into = &merged[m];
        break;
      }
    }
    if (!into) {
      PlaneStats st;
      for (const int pi : c.plane_indices) st.Merge(planes[static_cast<size_t>(pi)].stats);
      sums.push_back(st);
      merged.push_back(std::move(c));
      continue;
    }
    for (const int pi : c.plane_indices) sums[m].Merge(planes[static_cast<size_t>(pi)].stats);
    into->plane_indices.insert(into->plane_indices.end(), c.plane_indices.begin(),
                               c.plane_indices.end());
    std::sort(into->plane_indices.begin(), into->plane_indices.end());
    into->inliers += c.inliers;
    into->score = std::max(into->score, c.score);
    if (const auto fit = sums[m].Fit(); fit && sums[m].count >= 3.0) {
      into->plane_cam = fit->plane.OrientedToward(Eigen::Vector3d::Zero());
      into->centroid_cam = fit->centroid;
      if (T_world_camera) into->plane_world = into->plane_cam.Transformed(*T_world_camera);
    }
  }
  std::sort(merged.begin(), merged.end(),
            [](const Component& a, const Component& b) { return a.plane_index < b.plane_index; });
  return merged;
}

}  // namespace strux::components
