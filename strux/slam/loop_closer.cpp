#include "strux/slam/loop_closer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_set>
#include <utility>

#include "strux/slam/keypoint_noise.hpp"

namespace strux::slam {
namespace {

void Require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw std::invalid_argument("loop_closing." + field + ": " + what);
}

/// Relative-pose edge a -> b from the current keyframe poses.
BaRelativePose EdgeOf(const Keyframe& a, const Keyframe& b,
                      const Eigen::Matrix<double, 6, 6>& sqrt_information) {
  return {a.id, b.id, a.T_world_camera.inverse() * b.T_world_camera, sqrt_information};
}

}  // namespace

void LoopClosingConfig::Validate() const {
  index.Validate();
  Require(min_keyframe_gap >= 1, "min_keyframe_gap", "must be >= 1");
  Require(min_relative_score > 0 && min_relative_score <= 10, "min_relative_score",
          "must be in (0, 10]");
  Require(candidates >= 1, "candidates", "must be >= 1");
  Require(min_inliers >= 10, "min_inliers", "must be >= 10");
  Require(edge_sigma_m > 0, "edge_sigma_m", "must be > 0");
  Require(edge_sigma_deg > 0, "edge_sigma_deg", "must be > 0");
  Require(covisible_edges >= 0, "covisible_edges", "must be >= 0");
  pose_graph.Validate();
}

LoopCloser::LoopCloser(LoopClosingConfig config, SensorConfig sensor)
    : config_(std::move(config)), sensor_(std::move(sensor)), index_(config_.index) {
  config_.Validate();
  sensor_.Validate();
}

std::optional<Loop> LoopCloser::DetectAndIndex(const SlamMap& map, int keyframe_id) {
  const Keyframe& kf = map.keyframes()[static_cast<size_t>(keyframe_id)];
  std::optional<Loop> found;
  if (config_.enabled && keyframe_id > config_.min_keyframe_gap) {
    std::unordered_set<int> near;
    for (const auto& [other, n] : map.CovisibleKeyframes(keyframe_id, 1)) near.insert(other);
    // The bar: how similar the keyframe looks to the keyframes it is known to share points with.
    const auto neighbours =
        index_.Query(kf.features.descriptors, 1, [&](int id) { return near.count(id) == 0; });
    const double bar = neighbours.empty() ? 0.0 : neighbours.front().second;
    const auto candidates = index_.Query(kf.features.descriptors, config_.candidates, [&](int id) {
      return near.count(id) > 0 || id > keyframe_id - config_.min_keyframe_gap ||
             map.keyframes()[static_cast<size_t>(id)].bad;
    });
    for (const auto& [candidate, score] : candidates) {
      if (score < config_.min_relative_score * bar) break;
      if ((found = Verify(map, keyframe_id, candidate))) break;
    }
  }
  index_.Add(keyframe_id, kf.features.descriptors);
  return found;
}

std::optional<Loop> LoopCloser::Verify(const SlamMap& map, int keyframe_id, int candidate) const {
  const Keyframe& kf = map.keyframes()[static_cast<size_t>(keyframe_id)];
  std::vector<Descriptor> query, train;
  std::vector<int> keypoint_of_query;
  for (size_t k = 0; k < kf.features.size(); ++k)
    if (kf.features.keypoints[k].depth_m > 0) {
      query.push_back(kf.features.descriptors[k]);
      keypoint_of_query.push_back(static_cast<int>(k));
    }
  const std::vector<int> points = map.PointsOf({candidate});
  for (int pid : points) train.push_back(map.points()[static_cast<size_t>(pid)].descriptor);
  const auto pairs = MatchDescriptors(query, train, config_.match);
  if (static_cast<int>(pairs.size()) < config_.min_inliers) return std::nullopt;
  std::vector<Eigen::Vector3d> p_world, p_cam;
  std::vector<double> sigma;
  for (const auto& [q, t] : pairs) {
    p_world.push_back(map.points()[static_cast<size_t>(points[static_cast<size_t>(t)])].p_world);
    p_cam.push_back(
        kf.features.PointCam(static_cast<size_t>(keypoint_of_query[static_cast<size_t>(q)])));
    const Keypoint& kp =
        kf.features.keypoints[static_cast<size_t>(keypoint_of_query[static_cast<size_t>(q)])];
    sigma.push_back(KeypointSigmaDepth(kf.features, kp, KeypointNoiseConfig{}, sensor_));
  }
  RigidRansacConfig ransac = config_.ransac;
  ransac.min_inliers = config_.min_inliers;
  const auto r = EstimateRigidRansac(p_world, p_cam, sigma, ransac);
  if (!r) return std::nullopt;
  return Loop{keyframe_id, candidate, r->T_world_camera, r->inliers};
}

BaProblem LoopCloser::BuildPoseGraph(const SlamMap& map, const Loop& loop) const {
  BaProblem problem;
  problem.camera = map.keyframes().front().features.camera;
  Eigen::Matrix<double, 6, 6> info = Eigen::Matrix<double, 6, 6>::Identity();
  info.topLeftCorner<3, 3>() /= config_.edge_sigma_m;
  info.bottomRightCorner<3, 3>() /= config_.edge_sigma_deg * M_PI / 180.0;
  int previous = -1;
  for (const Keyframe& kf : map.keyframes()) {
    if (kf.bad) continue;
    problem.poses.push_back({kf.id, kf.T_world_camera.inverse(), kf.id == 0});
    if (previous >= 0)
      problem.relative_poses.push_back(
          EdgeOf(map.keyframes()[static_cast<size_t>(previous)], kf, info));
    int added = 0;
    for (const auto& [other, n] : map.CovisibleKeyframes(kf.id, 30)) {
      if (added >= config_.covisible_edges) break;
      if (other >= kf.id || other == previous) continue;
      problem.relative_poses.push_back(
          EdgeOf(map.keyframes()[static_cast<size_t>(other)], kf, info));
      ++added;
    }
    previous = kf.id;
  }
  const Keyframe& old = map.keyframes()[static_cast<size_t>(loop.loop)];
  problem.relative_poses.push_back(
      {old.id, loop.current, old.T_world_camera.inverse() * loop.T_world_current, info});
  return problem;
}

int LoopCloser::ApplyPoseGraph(SlamMap& map, const BaResult& result) const {
  std::vector<Eigen::Isometry3d> correction(map.keyframes().size(), Eigen::Isometry3d::Identity());
  int moved = 0;
  for (const BaPose& p : result.poses) {
    Keyframe& kf = map.keyframes()[static_cast<size_t>(p.id)];
    const Eigen::Isometry3d T_new = p.T_camera_world.inverse();
    correction[static_cast<size_t>(p.id)] = T_new * kf.T_world_camera.inverse();
    kf.T_world_camera = T_new;
    moved += !p.fixed;
  }
  for (MapPoint& point : map.points())
    if (!point.bad && point.first_keyframe >= 0)
      point.p_world = correction[static_cast<size_t>(point.first_keyframe)] * point.p_world;
  // Planes move with the first keyframe that saw them (the global bundle adjustment refines).
  std::vector<char> moved_plane(map.planes().size(), 0);
  for (const Keyframe& kf : map.keyframes())
    for (const PlaneSighting& s : kf.planes) {
      if (s.plane_id < 0 || moved_plane[static_cast<size_t>(s.plane_id)]) continue;
      moved_plane[static_cast<size_t>(s.plane_id)] = 1;
      PlaneLandmark& plane = map.planes()[static_cast<size_t>(s.plane_id)];
      if (plane.initialised)
        plane.plane_world = plane.plane_world.Transformed(correction[static_cast<size_t>(kf.id)]);
    }
  return moved;
}

}  // namespace strux::slam
