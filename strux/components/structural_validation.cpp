#include "strux/components/structural_validation.hpp"

#include <algorithm>
#include <cmath>

namespace strux::components {
namespace {

double Deg2Rad(double deg) { return deg * M_PI / 180.0; }

void Reject(const std::vector<DetectedPlane>& planes, const Candidate& c, RejectReason reason,
            std::vector<RejectedPlane>* rejected) {
  rejected->push_back(
      {c.plane_index, planes[static_cast<size_t>(c.plane_index)].plane_cam, c.label, reason});
}

/// Inlier count of a candidate's plane (its support).
double Inliers(const std::vector<DetectedPlane>& planes, const Candidate& c) {
  return static_cast<double>(planes[static_cast<size_t>(c.plane_index)].inlier_pixels.size());
}

}  // namespace

double HeightFrame::HeightOf(const Eigen::Vector3d& point_cam) const {
  return T_world_camera ? up_world.dot(*T_world_camera * point_cam) : up_cam.dot(point_cam);
}

HeightFrame MakeHeightFrame(const ValidationContext& ctx) {
  HeightFrame hf;
  hf.up_cam = ctx.up_cam.normalized();
  hf.T_world_camera = ctx.T_world_camera;
  if (ctx.T_world_camera) {
    hf.up_world = ctx.up_world ? ctx.up_world->normalized()
                               : Eigen::Vector3d(ctx.T_world_camera->linear() * hf.up_cam);
    hf.camera_height_m = hf.up_world.dot(ctx.T_world_camera->translation());
  }
  return hf;
}

Component MakeComponent(const std::vector<DetectedPlane>& planes, const Candidate& c,
                        const std::optional<Eigen::Isometry3d>& T_world_camera) {
  const auto& p = planes[static_cast<size_t>(c.plane_index)];
  Component comp;
  comp.label = c.label;
  comp.plane_index = c.plane_index;
  comp.plane_indices = {c.plane_index};
  comp.semantic_index = c.semantic_index;
  comp.plane_cam = p.plane_cam;
  comp.centroid_cam = p.centroid_cam;
  if (T_world_camera) comp.plane_world = p.plane_cam.Transformed(*T_world_camera);
  comp.inliers = static_cast<int>(p.inlier_pixels.size());
  comp.score = c.score;
  return comp;
}

bool IsEdgeOn(const DetectedPlane& plane, double max_view_angle_deg) {
  if (max_view_angle_deg >= 90.0) return false;
  // For the centroid c on the plane, |n . c| = d: the cosine of the viewing angle is d / |c|.
  const double range = plane.centroid_cam.norm();
  return range > 0.0 && plane.plane_cam.d < std::cos(Deg2Rad(max_view_angle_deg)) * range;
}

BuildingCandidates RemoveDangling(const std::vector<DetectedPlane>& planes,
                                  const std::vector<Candidate>& candidates,
                                  const ValidationConfig& config,
                                  std::vector<RejectedPlane>* rejected) {
  BuildingCandidates out;
  for (const auto& c : candidates) {
    const auto& p = planes[static_cast<size_t>(c.plane_index)];
    if (c.label != SemanticClass::kWall && c.label != SemanticClass::kFloor) {
      Reject(planes, c, RejectReason::kNotBuildingClass, rejected);
    } else if (p.extent_m.x() * p.extent_m.y() < config.min_area_m2) {  // metric: any resolution
      Reject(planes, c, RejectReason::kTooSmall, rejected);
    } else if (IsEdgeOn(p, config.max_view_angle_deg)) {
      Reject(planes, c, RejectReason::kEdgeOn, rejected);
    } else {
      (c.label == SemanticClass::kWall ? out.walls : out.floors).push_back(&c);
    }
  }
  return out;
}

std::vector<FloorCandidate> CheckFloorCandidates(const std::vector<DetectedPlane>& planes,
                                                 const std::vector<const Candidate*>& floors,
                                                 const HeightFrame& hf,
                                                 std::optional<double> tracked_floor_m,
                                                 const ValidationConfig& config,
                                                 std::vector<RejectedPlane>* rejected) {
  std::vector<FloorCandidate> out;
  for (const Candidate* c : floors) {
    const Plane& plane = planes[static_cast<size_t>(c->plane_index)].plane_cam;
    const double a = AngleBetweenDeg(plane.normal, hf.up_cam);
    if (180.0 - a <= config.floor_tol_deg) {
      Reject(planes, *c, RejectReason::kFloorNotBelowCamera, rejected);  // faces down: above
      continue;
    }
    if (a > config.floor_tol_deg) {
      Reject(planes, *c, RejectReason::kFloorNotHorizontal, rejected);
      continue;
    }
    const double h = hf.HeightOf(planes[static_cast<size_t>(c->plane_index)].centroid_cam);
    // The camera height prior decides until the floor is known; then the camera may go low.
    const bool near_tracked =
        tracked_floor_m && std::abs(h - *tracked_floor_m) <= config.step_height_m;
    if (hf.camera_height_m - h < (near_tracked ? 0.0 : config.min_floor_below_camera_m)) {
      Reject(planes, *c, RejectReason::kFloorNotBelowCamera, rejected);
      continue;
    }
    out.push_back({c, h});
  }
  return out;
}

std::optional<double> ChooseFloorReference(const std::vector<DetectedPlane>& planes,
                                           const std::vector<FloorCandidate>& floors,
                                           const HeightFrame& hf,
                                           std::optional<double> tracked_floor_m,
                                           const ValidationConfig& config) {
  if (config.camera_height_m > 0.0) return hf.camera_height_m - config.camera_height_m;
  if (tracked_floor_m) return tracked_floor_m;
  double best = 0.0;
  for (const FloorCandidate& f : floors) best = std::max(best, Inliers(planes, *f.candidate));
  std::optional<double> ref;
  for (const FloorCandidate& f : floors) {
    if (Inliers(planes, *f.candidate) >= config.frame_floor_min_share * best)
      ref = ref ? std::min(*ref, f.height_m) : f.height_m;
  }
  return ref;
}

StructuralValidator::StructuralValidator(const ValidationConfig& config, const SensorConfig& sensor)
    : config_(config), sensor_(sensor) {
  config_.Validate();
  sensor_.Validate();
}

ValidationResult StructuralValidator::Validate(const std::vector<DetectedPlane>& planes,
                                               const std::vector<Candidate>& candidates,
                                               const ValidationContext& ctx) const {
  ValidationResult out;
  const HeightFrame hf = MakeHeightFrame(ctx);
  const std::optional<double> tracked = ctx.T_world_camera ? ctx.floor_reference_m : std::nullopt;
  // 1-2. Dangling removal and size; floors horizontal, facing up, below the camera.
  const BuildingCandidates building = RemoveDangling(planes, candidates, config_, &out.rejected);
  const std::vector<FloorCandidate> floors =
      CheckFloorCandidates(planes, building.floors, hf, tracked, config_, &out.rejected);
  double total = 0.0;
  for (const FloorCandidate& f : floors) total += Inliers(planes, *f.candidate);
  for (const FloorCandidate& f : floors) {
    FloorObservation o{f.height_m, Inliers(planes, *f.candidate) / total, hf.up_world,
                       Eigen::Vector3d::Zero()};
    const auto& p = planes[static_cast<size_t>(f.candidate->plane_index)];
    if (hf.T_world_camera) {
      o.normal_world = hf.T_world_camera->linear() * p.plane_cam.normal;
      if (o.normal_world.dot(hf.up_world) < 0.0) o.normal_world = -o.normal_world;
      o.centroid_world = *hf.T_world_camera * p.centroid_cam;
    }
    out.floor_observations.push_back(o);
  }
  // 3-4. The floor height, and the floors at it.
  out.floor_height_m = ChooseFloorReference(planes, floors, hf, tracked, config_);
  const Plane* floor_plane = nullptr;  // the largest accepted floor: walls are perpendicular
  size_t floor_inliers = 0;
  for (const FloorCandidate& f : floors) {
    const double above = out.floor_height_m ? f.height_m - *out.floor_height_m : 0.0;
    if (above > config_.step_height_m) {
      Reject(planes, *f.candidate, RejectReason::kAboveFloor, &out.rejected);  // table, counter
      continue;
    }
    if (above < -config_.max_below_floor_m) {
      Reject(planes, *f.candidate, RejectReason::kBelowFloor, &out.rejected);
      continue;
    }
    const auto& p = planes[static_cast<size_t>(f.candidate->plane_index)];
    if (p.inlier_pixels.size() > floor_inliers) {
      floor_inliers = p.inlier_pixels.size();
      floor_plane = &p.plane_cam;
    }
    out.components.push_back(MakeComponent(planes, *f.candidate, ctx.T_world_camera));
  }
  // 5. Walls: vertical, and perpendicular to this frame's (largest) floor.
  const double sin_wall = std::sin(Deg2Rad(config_.wall_tol_deg));
  const double sin_perp = std::sin(Deg2Rad(config_.perpendicular_tol_deg));
  for (const Candidate* c : building.walls) {
    const Eigen::Vector3d& n = planes[static_cast<size_t>(c->plane_index)].plane_cam.normal;
    if (std::abs(n.dot(hf.up_cam)) > sin_wall) {
      Reject(planes, *c, RejectReason::kWallNotVertical, &out.rejected);
    } else if (floor_plane && std::abs(n.dot(floor_plane->normal)) > sin_perp) {
      Reject(planes, *c, RejectReason::kWallNotPerpendicular, &out.rejected);
    } else {
      out.components.push_back(MakeComponent(planes, *c, ctx.T_world_camera));
    }
  }
  // 6. One component per plane.
  out.components = MergeCoplanarComponents(planes, std::move(out.components), config_.merge,
                                           sensor_.depth_noise, ctx.T_world_camera);
  std::sort(
      out.rejected.begin(), out.rejected.end(),
      [](const RejectedPlane& a, const RejectedPlane& b) { return a.plane_index < b.plane_index; });
  return out;
}

}  // namespace strux::components
