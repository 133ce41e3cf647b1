#include "strux/components/structural_validation.hpp"

#include <algorithm>
#include <cmath>

namespace strux::components {
namespace {

double Deg2Rad(double deg) { return deg * M_PI / 180.0; }

double AngleBetweenDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180.0 / M_PI;
}

}  // namespace

UpEstimate EstimateUp(const std::vector<DetectedPlane>& planes,
                      const std::vector<Candidate>& candidates, const ValidationConfig& config) {
  const Eigen::Vector3d prior = -Eigen::Vector3d::UnitY();
  UpEstimate out;
  // 1. The largest floor near the prior: its normal points up (toward the camera above it).
  int best_floor = -1;
  size_t best_inliers = 0;
  std::vector<int> walls;
  for (const auto& c : candidates) {
    const auto& p = planes[static_cast<size_t>(c.plane_index)];
    const double angle = AngleBetweenDeg(p.plane_cam.normal, prior);
    if (c.label == SemanticClass::kFloor && angle <= config.gravity_prior_tol_deg &&
        p.inlier_pixels.size() > best_inliers) {
      best_inliers = p.inlier_pixels.size();
      best_floor = c.plane_index;
    }
    if (c.label == SemanticClass::kWall && std::abs(angle - 90.0) <= config.gravity_prior_tol_deg)
      walls.push_back(c.plane_index);
  }
  if (best_floor >= 0) {
    out.up_cam = planes[static_cast<size_t>(best_floor)].plane_cam.normal.normalized();
    out.source = UpSource::kFloor;
    return out;
  }
  // 2. Two non-parallel walls share the vertical direction: their normals' cross product.
  double best_sin = std::sin(Deg2Rad(30.0));
  for (size_t a = 0; a < walls.size(); ++a) {
    for (size_t b = a + 1; b < walls.size(); ++b) {
      const Eigen::Vector3d cr = planes[static_cast<size_t>(walls[a])].plane_cam.normal.cross(
          planes[static_cast<size_t>(walls[b])].plane_cam.normal);
      if (cr.norm() > best_sin) {
        best_sin = cr.norm();
        out.up_cam = (cr.dot(prior) >= 0.0 ? cr : -cr).normalized();
        out.source = UpSource::kWalls;
      }
    }
  }
  if (out.source == UpSource::kWalls) return out;
  // 3. One wall: the prior made perpendicular to its normal.
  if (!walls.empty()) {
    const Eigen::Vector3d n = planes[static_cast<size_t>(walls[0])].plane_cam.normal;
    const Eigen::Vector3d up = prior - prior.dot(n) * n;
    if (up.norm() > 1e-6) {
      out.up_cam = up.normalized();
      out.source = UpSource::kWalls;
      return out;
    }
  }
  out.up_cam = prior;
  out.source = UpSource::kPrior;
  return out;
}

GeometryLabels LabelFromGeometry(const std::vector<DetectedPlane>& planes,
                                 const Eigen::Vector3d& up_cam, double tol_deg) {
  GeometryLabels out;
  for (size_t i = 0; i < planes.size(); ++i) {
    const Eigen::Vector3d& n = planes[i].plane_cam.normal;
    const double a = AngleBetweenDeg(n, up_cam);  // 0: faces up, 180: faces down, 90: vertical
    Candidate c{static_cast<int>(i), SemanticClass::kNone, -1, 0.0};
    if (a <= tol_deg) {
      c.label = SemanticClass::kFloor;
      c.score = 1.0 - a / tol_deg;
    } else if (180.0 - a <= tol_deg) {
      c.label = SemanticClass::kCeiling;
      c.score = 1.0 - (180.0 - a) / tol_deg;
    } else if (std::abs(a - 90.0) <= tol_deg) {
      c.label = SemanticClass::kWall;
      c.score = 1.0 - std::abs(a - 90.0) / tol_deg;
    } else {
      out.rejected.push_back(
          {static_cast<int>(i), planes[i].plane_cam, SemanticClass::kNone, RejectReason::kOblique});
      continue;
    }
    out.candidates.push_back(c);
  }
  return out;
}

StructuralValidator::StructuralValidator(const ValidationConfig& config) : config_(config) {
  config_.Validate();
}

ValidationResult StructuralValidator::Validate(const std::vector<DetectedPlane>& planes,
                                               const std::vector<Candidate>& candidates,
                                               const ValidationContext& ctx) const {
  ValidationResult out;
  const Eigen::Vector3d up = ctx.up_cam.normalized();
  const bool posed = ctx.T_world_camera.has_value();
  Eigen::Vector3d up_world = up;
  double camera_h = 0.0;  // the camera centre's up coordinate
  if (posed) {
    up_world = ctx.up_world ? ctx.up_world->normalized()
                            : Eigen::Vector3d(ctx.T_world_camera->linear() * up);
    camera_h = up_world.dot(ctx.T_world_camera->translation());
  }
  // Height (up coordinate) of a camera-frame plane: its point nearest to the camera centre.
  auto height_of = [&](const Plane& plane_cam) {
    const Eigen::Vector3d foot_cam = -plane_cam.d * plane_cam.normal;
    return posed ? up_world.dot(*ctx.T_world_camera * foot_cam) : up.dot(foot_cam);
  };
  auto reject = [&](const Candidate& c, RejectReason r) {
    out.rejected.push_back(
        {c.plane_index, planes[static_cast<size_t>(c.plane_index)].plane_cam, c.label, r});
  };
  const double sin_wall = std::sin(Deg2Rad(config_.wall_tol_deg));
  const double sin_perp = std::sin(Deg2Rad(config_.perpendicular_tol_deg));

  // 1. Dangling removal D(.) and size; 2. floors: horizontal, facing up, below the camera.
  std::vector<const Candidate*> floors, walls;
  std::vector<double> floor_h;
  for (const auto& c : candidates) {
    const auto& p = planes[static_cast<size_t>(c.plane_index)];
    if (c.label != SemanticClass::kWall && c.label != SemanticClass::kFloor) {
      reject(c, RejectReason::kNotBuildingClass);
      continue;
    }
    if (p.extent_m.x() * p.extent_m.y() < config_.min_area_m2) {  // metric: any resolution
      reject(c, RejectReason::kTooSmall);
      continue;
    }
    if (c.label == SemanticClass::kWall) {
      walls.push_back(&c);
      continue;
    }
    const double a = AngleBetweenDeg(p.plane_cam.normal, up);
    if (180.0 - a <= config_.floor_tol_deg) {
      reject(c, RejectReason::kFloorNotBelowCamera);  // faces down: above the camera
      continue;
    }
    if (a > config_.floor_tol_deg) {
      reject(c, RejectReason::kFloorNotHorizontal);
      continue;
    }
    const double h = height_of(p.plane_cam);
    if (camera_h - h < config_.min_floor_below_camera_m) {
      reject(c, RejectReason::kFloorNotBelowCamera);
      continue;
    }
    floors.push_back(&c);
    floor_h.push_back(h);
  }
  // 3. Floor reference: the known camera height, else the lowest floor of the sequence / frame.
  std::optional<double> ref;
  if (config_.camera_height_m > 0.0) {
    ref = camera_h - config_.camera_height_m;
  } else {
    for (const double h : floor_h) ref = ref ? std::min(*ref, h) : h;
    if (posed && ctx.lowest_floor_height_m)
      ref = ref ? std::min(*ref, *ctx.lowest_floor_height_m) : *ctx.lowest_floor_height_m;
  }
  out.floor_height_m = ref;
  const Eigen::Vector3d* floor_normal = nullptr;
  size_t floor_inliers = 0;
  auto accept = [&](const Candidate& c) {
    const auto& p = planes[static_cast<size_t>(c.plane_index)];
    Component comp;
    comp.label = c.label;
    comp.plane_index = c.plane_index;
    comp.plane_indices = {c.plane_index};
    comp.semantic_index = c.semantic_index;
    comp.plane_cam = p.plane_cam;
    comp.centroid_cam = p.centroid_cam;
    if (posed) comp.plane_world = p.plane_cam.Transformed(*ctx.T_world_camera);
    comp.inliers = static_cast<int>(p.inlier_pixels.size());
    comp.score = c.score;
    out.components.push_back(comp);
  };
  for (size_t k = 0; k < floors.size(); ++k) {
    const Candidate& c = *floors[k];
    if (ref && floor_h[k] > *ref + config_.step_height_m) {
      reject(c, RejectReason::kAboveFloor);  // table top, bed, counter
      continue;
    }
    const auto& p = planes[static_cast<size_t>(c.plane_index)];
    if (p.inlier_pixels.size() > floor_inliers) {
      floor_inliers = p.inlier_pixels.size();
      floor_normal = &p.plane_cam.normal;
    }
    out.floor_heights_m.push_back(floor_h[k]);
    accept(c);
  }
  // 4. Walls: vertical, and perpendicular to this frame's (largest) floor.
  for (const Candidate* cp : walls) {
    const Eigen::Vector3d& n = planes[static_cast<size_t>(cp->plane_index)].plane_cam.normal;
    if (std::abs(n.dot(up)) > sin_wall) {
      reject(*cp, RejectReason::kWallNotVertical);
      continue;
    }
    if (floor_normal && std::abs(n.dot(*floor_normal)) > sin_perp) {
      reject(*cp, RejectReason::kWallNotPerpendicular);
      continue;
    }
    accept(*cp);
  }
  std::sort(out.components.begin(), out.components.end(),
            [](const Component& a, const Component& b) { return a.plane_index < b.plane_index; });
  // 5. Coplanar pieces of one label (a floor split by a table) become one component.
  const double cos_merge = std::cos(Deg2Rad(config_.merge_angle_deg));
  std::vector<Component> merged;
  std::vector<PlaneStats> merged_stats;
  for (const Component& c : out.components) {
    const bool may_merge = (c.label == SemanticClass::kFloor && config_.merge_coplanar_floors) ||
                           (c.label == SemanticClass::kWall && config_.merge_coplanar_walls);
    const PlaneStats& st = planes[static_cast<size_t>(c.plane_index)].stats;
    bool done = false;
    for (size_t m = 0; may_merge && m < merged.size(); ++m) {
      Component& into = merged[m];
      if (into.label != c.label || into.plane_cam.normal.dot(c.plane_cam.normal) < cos_merge ||
          std::abs(into.plane_cam.d - c.plane_cam.d) > config_.merge_offset_m)
        continue;
      merged_stats[m].Merge(st);
      into.plane_indices.push_back(c.plane_index);
      if (c.inliers > into.inliers) into.plane_index = c.plane_index;
      into.inliers += c.inliers;
      into.score = std::max(into.score, c.score);
      if (const auto fit = merged_stats[m].Fit(); fit && merged_stats[m].count >= 3.0) {
        into.plane_cam = fit->plane;
        into.centroid_cam = fit->centroid;
        if (posed) into.plane_world = into.plane_cam.Transformed(*ctx.T_world_camera);
      }
      done = true;
      break;
    }
    if (!done) {
      merged.push_back(c);
      merged_stats.push_back(st);
    }
  }
  out.components = std::move(merged);
  std::sort(
      out.rejected.begin(), out.rejected.end(),
      [](const RejectedPlane& a, const RejectedPlane& b) { return a.plane_index < b.plane_index; });
  return out;
}

void FloorTracker::Update(const std::vector<double>& floor_heights_m) {
  for (const double h : floor_heights_m) lowest_ = lowest_ ? std::min(*lowest_, h) : h;
}

}  // namespace strux::components
