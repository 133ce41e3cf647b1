#include "strux/slam/matching.hpp"

#include <algorithm>
#include <climits>
#include <cmath>

namespace strux::slam {

KeypointGrid::KeypointGrid(const FeatureFrame& frame, int cell_px)
    : frame_(&frame), cell_px_(std::max(1, cell_px)) {
  cols_ = std::max(1, (frame.camera.width + cell_px_ - 1) / cell_px_);
  rows_ = std::max(1, (frame.camera.height + cell_px_ - 1) / cell_px_);
  cells_.assign(static_cast<size_t>(cols_ * rows_), {});
  for (int i = 0; i < static_cast<int>(frame.size()); ++i) {
    const Eigen::Vector2d& uv = frame.keypoints[static_cast<size_t>(i)].uv;
    const int c = std::clamp(static_cast<int>(uv.x()) / cell_px_, 0, cols_ - 1);
    const int r = std::clamp(static_cast<int>(uv.y()) / cell_px_, 0, rows_ - 1);
    cells_[static_cast<size_t>(r * cols_ + c)].push_back(i);
  }
}

void KeypointGrid::Query(const Eigen::Vector2d& uv, double radius_px, std::vector<int>* out) const {
  out->clear();
  const int c0 = std::max(0, static_cast<int>(std::floor((uv.x() - radius_px) / cell_px_)));
  const int c1 = std::min(cols_ - 1, static_cast<int>(std::floor((uv.x() + radius_px) / cell_px_)));
  const int r0 = std::max(0, static_cast<int>(std::floor((uv.y() - radius_px) / cell_px_)));
  const int r1 = std::min(rows_ - 1, static_cast<int>(std::floor((uv.y() + radius_px) / cell_px_)));
  const double r2 = radius_px * radius_px;
  for (int r = r0; r <= r1; ++r)
    for (int c = c0; c <= c1; ++c)
      for (int i : cells_[static_cast<size_t>(r * cols_ + c)])
        if ((frame_->keypoints[static_cast<size_t>(i)].uv - uv).squaredNorm() <= r2)
          out->push_back(i);
}

namespace {

/// Best and second-best keypoint of `near` for descriptor `d`.
struct Best {
  int index = -1;
  int distance = INT_MAX;
  int second = INT_MAX;
};

Best BestOf(const FeatureFrame& frame, const std::vector<int>& near, const Descriptor& d,
            double depth_pred_m, double max_depth_ratio) {
  Best best;
  for (int i : near) {
    const Keypoint& kp = frame.keypoints[static_cast<size_t>(i)];
    if (kp.depth_m > 0 && std::abs(kp.depth_m - depth_pred_m) > max_depth_ratio * depth_pred_m)
      continue;
    const int dist = HammingDistance(d, frame.descriptors[static_cast<size_t>(i)]);
    if (dist < best.distance) {
      best.second = best.distance;
      best.distance = dist;
      best.index = i;
    } else if (dist < best.second) {
      best.second = dist;
    }
  }
  return best;
}

bool Passes(const Best& b, const MatchConfig& config) {
  return b.index >= 0 && b.distance <= config.max_distance &&
         (b.second == INT_MAX || b.distance < config.ratio * b.second);
}

}  // namespace

std::vector<int> MatchByProjection(const FeatureFrame& frame, const KeypointGrid& grid,
                                   const Eigen::Isometry3d& T_camera_world,
                                   const std::vector<MatchCandidate>& candidates,
                                   const MatchConfig& config) {
  std::vector<int> point_of(frame.size(), -1);
  std::vector<int> distance_of(frame.size(), INT_MAX);
  std::vector<int> near;
  const PinholeCamera& cam = frame.camera;
  for (const MatchCandidate& c : candidates) {
    const Eigen::Vector3d p_cam = T_camera_world * c.p_world;
    if (p_cam.z() <= 0.05) continue;
    const Eigen::Vector2d uv = cam.Project(p_cam);
    if (uv.x() < 0 || uv.y() < 0 || uv.x() >= cam.width || uv.y() >= cam.height) continue;
    grid.Query(uv, config.radius_px, &near);
    const Best b = BestOf(frame, near, c.descriptor, p_cam.z(), config.max_depth_ratio);
    if (!Passes(b, config) || b.distance >= distance_of[static_cast<size_t>(b.index)]) continue;
    distance_of[static_cast<size_t>(b.index)] = b.distance;
    point_of[static_cast<size_t>(b.index)] = c.point_id;
  }
  return point_of;
}

std::vector<std::pair<int, int>> MatchDescriptors(const std::vector<Descriptor>& query,
                                                  const std::vector<Descriptor>& train,
                                                  const MatchConfig& config) {
  std::vector<int> query_of(train.size(), -1);
  std::vector<int> distance_of(train.size(), INT_MAX);
  for (int q = 0; q < static_cast<int>(query.size()); ++q) {
    int best = -1, d1 = INT_MAX, d2 = INT_MAX;
    for (int t = 0; t < static_cast<int>(train.size()); ++t) {
      const int d = HammingDistance(query[static_cast<size_t>(q)], train[static_cast<size_t>(t)]);
      if (d < d1) {
        d2 = d1;
        d1 = d;
        best = t;
      } else if (d < d2) {
        d2 = d;
      }
    }
    if (best < 0 || d1 > config.max_distance || (d2 != INT_MAX && d1 >= config.ratio * d2))
      continue;
    if (d1 < distance_of[static_cast<size_t>(best)]) {
      distance_of[static_cast<size_t>(best)] = d1;
      query_of[static_cast<size_t>(best)] = q;
    }
  }
  std::vector<std::pair<int, int>> out;
  for (int t = 0; t < static_cast<int>(train.size()); ++t)
    if (query_of[static_cast<size_t>(t)] >= 0)
      out.emplace_back(query_of[static_cast<size_t>(t)], t);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace strux::slam
