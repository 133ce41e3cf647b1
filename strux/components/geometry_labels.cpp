#include "strux/components/geometry_labels.hpp"

#include <algorithm>
#include <cmath>

namespace strux::components {

double AngleBetweenDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180.0 / M_PI;
}

UpEstimate EstimateUp(const std::vector<DetectedPlane>& planes,
                      const std::vector<Candidate>& candidates, double prior_tol_deg) {
  const Eigen::Vector3d prior = -Eigen::Vector3d::UnitY();
  UpEstimate out;
  // 1. The largest floor near the prior: its normal points up (toward the camera above it).
  int best_floor = -1;
  size_t best_inliers = 0;
  std::vector<int> walls;
  for (const auto& c : candidates) {
    const auto& p = planes[static_cast<size_t>(c.plane_index)];
    const double angle = AngleBetweenDeg(p.plane_cam.normal, prior);
    if (c.label == SemanticClass::kFloor && angle <= prior_tol_deg &&
        p.inlier_pixels.size() > best_inliers) {
      best_inliers = p.inlier_pixels.size();
      best_floor = c.plane_index;
    }
    if (c.label == SemanticClass::kWall && std::abs(angle - 90.0) <= prior_tol_deg)
      walls.push_back(c.plane_index);
  }
  if (best_floor >= 0) {
    out.up_cam = planes[static_cast<size_t>(best_floor)].plane_cam.normal.normalized();
    out.source = UpSource::kFloor;
    return out;
  }
  // 2. Two non-parallel walls share the vertical direction: their normals' cross product.
  double best_sin = std::sin(30.0 * M_PI / 180.0);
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

}  // namespace strux::components
