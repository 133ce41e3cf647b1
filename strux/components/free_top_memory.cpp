#include "strux/components/free_top_memory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace strux::components {
namespace {

/// Unit horizontal direction within a vertical plane (up x n), or std::nullopt when the plane
/// is too close to horizontal for one to be defined.
std::optional<Eigen::Vector3d> AlongDirection(const Eigen::Vector3d& up,
                                              const Eigen::Vector3d& normal) {
  const Eigen::Vector3d t = up.cross(normal);
  const double len = t.norm();
  if (!(len > 0.3)) return std::nullopt;  // within ~17 deg of horizontal: not a wall
  return Eigen::Vector3d(t / len);
}

}  // namespace

std::optional<WallView> MakeWallView(const Plane& plane_cam, const std::vector<int32_t>& pixels,
                                     const DepthImage& depth, const PinholeCamera& camera,
                                     const Eigen::Isometry3d& T_world_camera,
                                     const Eigen::Vector3d& up_world, TopEdge top) {
  WallView view;
  view.plane_world = plane_cam.Transformed(T_world_camera);
  view.top = top;
  const auto along = AlongDirection(up_world, view.plane_world.normal);
  if (!along) return std::nullopt;
  // Extremes along the wall, measured in the camera frame (one rotation instead of one per
  // point): along_cam . p_cam = along_world . p_world - along_world . t.
  const Eigen::Vector3d along_cam = T_world_camera.linear().transpose() * *along;
  const int W = depth.width(), H = depth.height();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  Eigen::Vector3d p_lo = Eigen::Vector3d::Zero(), p_hi = Eigen::Vector3d::Zero();
  for (const int32_t px : pixels) {
    if (px < 0 || px >= W * H) continue;
    const float z = depth.MetresAt(static_cast<size_t>(px));
    if (!(z > 0.0f)) continue;
    const Eigen::Vector3d p = camera.Backproject(px % W, px / W, z);
    const double s = along_cam.dot(p);
    if (s < lo) {
      lo = s;
      p_lo = p;
    }
    if (s > hi) {
      hi = s;
      p_hi = p;
    }
  }
  if (!(lo <= hi)) return std::nullopt;
  view.end_a_world = T_world_camera * p_lo;
  view.end_b_world = T_world_camera * p_hi;
  return view;
}

FreeTopMemory::FreeTopMemory(const FreeTopMemoryConfig& config) : config_(config) {
  config_.Validate();
}

int FreeTopMemory::Match(const WallView& view) const {
  const double cos_tol = std::cos(config_.angle_tol_deg * M_PI / 180.0);
  const Eigen::Vector3d mid = 0.5 * (view.end_a_world + view.end_b_world);
  int best = -1;
  double best_dist = config_.offset_tol_m;
  for (size_t i = 0; i < surfaces_.size(); ++i) {
    const Surface& s = surfaces_[i];
    // Same orientation: a wall seen from its two sides is two surfaces (a partition's two faces).
    if (s.plane_world.normal.dot(view.plane_world.normal) < cos_tol) continue;
    const double dist = std::abs(s.plane_world.SignedDistance(mid));
    if (dist > best_dist) continue;
    const double a = s.along_dir.dot(view.end_a_world), b = s.along_dir.dot(view.end_b_world);
    if (std::min(a, b) > s.along_max + config_.gap_tol_m ||
        std::max(a, b) < s.along_min - config_.gap_tol_m)
      continue;
    best = static_cast<int>(i);
    best_dist = dist;
  }
  return best;
}

FreeTopMemoryResult FreeTopMemory::Update(const std::vector<WallView>& views,
                                          const Eigen::Vector3d& up_world) {
  ++tick_;
  FreeTopMemoryResult out;
  out.reject.assign(views.size(), 0);
  if (!config_.enabled) return out;
  // Judge the views that could not judge themselves by the memory as it was before this frame.
  for (size_t i = 0; i < views.size(); ++i) {
    if (views[i].top != TopEdge::kUnknown) continue;
    const int mi = Match(views[i]);
    if (mi < 0) continue;
    const Surface& s = surfaces_[static_cast<size_t>(mi)];
    out.reject[i] = s.free_views >= config_.min_free_views &&
                    s.closed_views <= config_.max_closed_ratio * s.free_views;
  }
  // Fold the views in.
  for (size_t i = 0; i < views.size(); ++i) {
    const WallView& v = views[i];
    const auto along = AlongDirection(up_world, v.plane_world.normal);
    if (!along) continue;
    // Matched again against the memory as updated so far: views of one surface in one frame
    // (a wall split by an occluder) fold into one surface.
    const int mi = Match(v);
    if (mi < 0) {
      Surface s;
      s.plane_world = v.plane_world;
      s.along_dir = *along;
      const double a = s.along_dir.dot(v.end_a_world), b = s.along_dir.dot(v.end_b_world);
      s.along_min = std::min(a, b);
      s.along_max = std::max(a, b);
      s.views = 1;
      s.free_views = v.top == TopEdge::kFree || v.top == TopEdge::kFurniture;
      s.closed_views = v.top == TopEdge::kClosed;
      s.last_seen = tick_;
      if (surfaces_.size() >= static_cast<size_t>(config_.max_surfaces)) {
        const auto oldest = std::min_element(
            surfaces_.begin(), surfaces_.end(),
            [](const Surface& x, const Surface& y) { return x.last_seen < y.last_seen; });
        *oldest = s;
      } else {
        surfaces_.push_back(s);
      }
      continue;
    }
    Surface& s = surfaces_[static_cast<size_t>(mi)];
    // Running mean of the plane through the views' mid points, weighted by the view count.
    const double w = 1.0 / (s.views + 1);
    const Eigen::Vector3d mid = 0.5 * (v.end_a_world + v.end_b_world);
    const Eigen::Vector3d on_s = mid - s.plane_world.SignedDistance(mid) * s.plane_world.normal;
    const Eigen::Vector3d n =
        ((1.0 - w) * s.plane_world.normal + w * v.plane_world.normal).normalized();
    const Eigen::Vector3d point = on_s + w * (mid - on_s);
    s.plane_world = {n, -n.dot(point)};
    if (const auto dir = AlongDirection(up_world, n)) s.along_dir = *dir;
    const double a = s.along_dir.dot(v.end_a_world), b = s.along_dir.dot(v.end_b_world);
    s.along_min = std::min({s.along_min, a, b});
    s.along_max = std::max({s.along_max, a, b});
    ++s.views;
    s.free_views += v.top == TopEdge::kFree || v.top == TopEdge::kFurniture;
    s.closed_views += v.top == TopEdge::kClosed;
    s.last_seen = tick_;
  }
  return out;
}

}  // namespace strux::components
