#include "strux/slam/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace strux::slam {
namespace {

constexpr std::pair<TrackingState, const char*> kStateNames[] = {
    {TrackingState::kNotInitialised, "not_initialised"},
    {TrackingState::kOk, "ok"},
    {TrackingState::kRecovered, "recovered"},
    {TrackingState::kRelocalised, "relocalised"},
    {TrackingState::kLost, "lost"},
};

void Require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw std::invalid_argument("tracking." + field + ": " + what);
}

double RotationDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180.0 / M_PI;
}

int CountMatched(const std::vector<int>& point_of_keypoint) {
  return static_cast<int>(std::count_if(point_of_keypoint.begin(), point_of_keypoint.end(),
                                        [](int p) { return p >= 0; }));
}

}  // namespace

const char* TrackingStateName(TrackingState state) {
  for (const auto& [s, name] : kStateNames)
    if (s == state) return name;
  return "unknown";
}

std::optional<TrackingState> TrackingStateFromName(const std::string& name) {
  for (const auto& [s, n] : kStateNames)
    if (name == n) return s;
  return std::nullopt;
}

void TrackerConfig::Validate() const {
  Require(match.radius_px > 0 && match.radius_px < 200, "match.radius_px", "must be in (0, 200)");
  Require(match.max_distance > 0 && match.max_distance <= 256, "match.max_distance",
          "must be in (0, 256] bits");
  Require(match.ratio > 0 && match.ratio <= 1, "match.ratio", "must be in (0, 1]");
  Require(wide_radius_factor >= 1 && wide_radius_factor <= 20, "wide_radius_factor",
          "must be in [1, 20]");
  Require(ransac.iterations > 0 && ransac.iterations <= 100000, "ransac.iterations",
          "must be in (0, 100000]");
  try {
    noise.Validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("tracking.noise.") + e.what());
  }
  Require(min_keypoints_to_start >= 10, "min_keypoints_to_start", "must be >= 10");
  Require(min_inliers >= 6 && min_matches >= min_inliers, "min_inliers",
          "must be >= 6 and <= min_matches");
  Require(local_keyframes >= 1, "local_keyframes", "must be >= 1");
  Require(max_time_gap_s > 0, "max_time_gap_s", "must be > 0");
  Require(relocalisation_keyframes >= 1, "relocalisation_keyframes", "must be >= 1");
  Require(keyframe_tracked_ratio > 0 && keyframe_tracked_ratio <= 1, "keyframe_tracked_ratio",
          "must be in (0, 1]");
  Require(keyframe_max_frames >= 1, "keyframe_max_frames", "must be >= 1");
  Require(keyframe_min_translation_m > 0, "keyframe_min_translation_m", "must be > 0");
  Require(keyframe_min_rotation_deg > 0, "keyframe_min_rotation_deg", "must be > 0");
  Require(keyframe_close_depth_m > 0, "keyframe_close_depth_m", "must be > 0");
  Require(keyframe_min_tracked_close >= 0, "keyframe_min_tracked_close", "must be >= 0");
  Require(keyframe_untracked_close >= 0, "keyframe_untracked_close", "must be >= 0");
  motion_only.Validate();
}

Tracker::Tracker(TrackerConfig config, SensorConfig sensor)
    : config_(std::move(config)), sensor_(std::move(sensor)) {
  config_.Validate();
  sensor_.Validate();
}

std::optional<Eigen::Isometry3d> Tracker::PredictPose(double timestamp) const {
  if (lost_ || !last_T_world_camera_) return std::nullopt;
  if (!velocity_ || std::abs(timestamp - last_timestamp_) > config_.max_time_gap_s)
    return last_T_world_camera_;
  return *last_T_world_camera_ * *velocity_;
}

std::vector<MatchCandidate> Tracker::LocalMapCandidates(const SlamMap& map) const {
  const int ref =
      reference_keyframe_ >= 0 ? reference_keyframe_ : static_cast<int>(map.keyframes().size()) - 1;
  std::vector<int> kfs = {ref};
  for (const auto& [kf, n] : map.CovisibleKeyframes(ref, 5)) {
    if (static_cast<int>(kfs.size()) >= config_.local_keyframes) break;
    kfs.push_back(kf);
  }
  std::vector<MatchCandidate> out;
  for (int pid : map.PointsOf(kfs)) {
    const MapPoint& p = map.points()[static_cast<size_t>(pid)];
    out.push_back({pid, p.p_world, p.descriptor});
  }
  return out;
}

int Tracker::RefinePose(const FeatureFrame& frame, const SlamMap& map,
                        Eigen::Isometry3d* T_world_camera,
                        std::vector<int>* point_of_keypoint) const {
  BaProblem problem;
  problem.camera = frame.camera;
  problem.poses.push_back({0, T_world_camera->inverse(), false});
  std::vector<int> keypoint_of_observation;
  for (int k = 0; k < static_cast<int>(frame.size()); ++k) {
    const int pid = (*point_of_keypoint)[static_cast<size_t>(k)];
    if (pid < 0) continue;
    const Keypoint& kp = frame.keypoints[static_cast<size_t>(k)];
    problem.points.push_back({pid, map.points()[static_cast<size_t>(pid)].p_world, true});
    problem.observations.push_back(
        {0, pid, kp.uv, kp.depth_m, KeypointSigmaPx(frame, kp, config_.noise),
         kp.depth_m > 0 ? KeypointSigmaDepth(frame, kp, config_.noise, sensor_) : 1.0});
    keypoint_of_observation.push_back(k);
  }
  if (static_cast<int>(keypoint_of_observation.size()) < config_.min_inliers) return 0;
  const BaResult result = SolveBundleAdjustment(problem, config_.motion_only);
  *T_world_camera = result.poses.front().T_camera_world.inverse();
  int inliers = 0;
  for (size_t o = 0; o < keypoint_of_observation.size(); ++o) {
    if (result.observation_inlier[o]) {
      ++inliers;
    } else {
      (*point_of_keypoint)[static_cast<size_t>(keypoint_of_observation[o])] = -1;
    }
  }
  return inliers;
}

std::optional<Eigen::Isometry3d> Tracker::RansacAgainst(
    const FeatureFrame& frame, const std::vector<MatchCandidate>& candidates,
    std::vector<int>* point_of_keypoint) const {
  std::vector<Descriptor> query, train;
  std::vector<int> keypoint_of_query;
  for (int k = 0; k < static_cast<int>(frame.size()); ++k) {
    if (frame.keypoints[static_cast<size_t>(k)].depth_m <= 0) continue;
    query.push_back(frame.descriptors[static_cast<size_t>(k)]);
    keypoint_of_query.push_back(k);
  }
  for (const MatchCandidate& c : candidates) train.push_back(c.descriptor);
  const auto pairs = MatchDescriptors(query, train, config_.match);
  std::vector<Eigen::Vector3d> p_world, p_cam;
  std::vector<double> sigma;
  for (const auto& [q, t] : pairs) {
    const int k = keypoint_of_query[static_cast<size_t>(q)];
    p_world.push_back(candidates[static_cast<size_t>(t)].p_world);
    p_cam.push_back(frame.PointCam(static_cast<size_t>(k)));
    sigma.push_back(
        KeypointSigmaDepth(frame, frame.keypoints[static_cast<size_t>(k)], config_.noise, sensor_));
  }
  const auto ransac = EstimateRigidRansac(p_world, p_cam, sigma, config_.ransac);
  if (!ransac) return std::nullopt;
  point_of_keypoint->assign(frame.size(), -1);
  for (size_t i = 0; i < pairs.size(); ++i)
    if (ransac->inlier[i])
      (*point_of_keypoint)[static_cast<size_t>(
          keypoint_of_query[static_cast<size_t>(pairs[i].first)])] =
          candidates[static_cast<size_t>(pairs[i].second)].point_id;
  return ransac->T_world_camera;
}

std::optional<Eigen::Isometry3d> Tracker::Relocalise(const FeatureFrame& frame, const SlamMap& map,
                                                     std::vector<int>* point_of_keypoint,
                                                     int* keyframe) const {
  const int n = static_cast<int>(map.keyframes().size());
  const int budget = std::min(n, config_.relocalisation_keyframes);
  std::vector<int> tried;
  for (int i = 0; i < budget; ++i) {
    // Half the budget on the most recent keyframes, half spread evenly over the older ones.
    const int kf = i < budget / 2
                       ? n - 1 - i
                       : (n - 1 - budget / 2) * (i - budget / 2) / std::max(1, budget - budget / 2);
    if (kf < 0 || std::find(tried.begin(), tried.end(), kf) != tried.end()) continue;
    tried.push_back(kf);
    if (map.keyframes()[static_cast<size_t>(kf)].bad) continue;
    std::vector<MatchCandidate> candidates;
    for (int pid : map.PointsOf({kf})) {
      const MapPoint& p = map.points()[static_cast<size_t>(pid)];
      candidates.push_back({pid, p.p_world, p.descriptor});
    }
    auto T = RansacAgainst(frame, candidates, point_of_keypoint);
    if (!T) continue;
    if (RefinePose(frame, map, &*T, point_of_keypoint) >= 2 * config_.min_inliers) {
      *keyframe = kf;
      return T;
    }
  }
  return std::nullopt;
}

void Tracker::TrackLocalMap(const FeatureFrame& frame, const SlamMap& map,
                            const std::vector<MatchCandidate>& candidates,
                            const Eigen::Isometry3d& T_world_pred, TrackResult* r) const {
  const KeypointGrid grid(frame);
  const Eigen::Isometry3d T_camera_pred = T_world_pred.inverse();
  MatchConfig wide = config_.match;
  wide.radius_px *= config_.wide_radius_factor;
  // Narrow search first; the wide one only when the narrow matches do not give a pose, since in
  // repeated texture (floor planks, tiles) a wider radius trades correct matches for look-alikes.
  // Refines `T` on `matched` and keeps the result when it has the most inliers so far.
  auto refine_and_keep = [&](Eigen::Isometry3d T, std::vector<int> matched, TrackingState state) {
    const int n = CountMatched(matched);
    const int inliers = RefinePose(frame, map, &T, &matched);
    if (inliers < r->inliers) return;
    r->matches = n;
    r->inliers = inliers;
    r->point_of_keypoint = std::move(matched);
    r->state = state;
    r->T_world_camera = T;
  };
  const MatchConfig* searches[] = {&config_.match, &wide};
  for (const MatchConfig* search : searches) {
    std::vector<int> matched = MatchByProjection(frame, grid, T_camera_pred, candidates, *search);
    if (CountMatched(matched) < config_.min_matches) continue;
    refine_and_keep(T_world_pred, std::move(matched), TrackingState::kOk);
    if (r->inliers >= config_.min_inliers) return;
  }
  // The prediction is wrong (a jump, a fast turn): descriptor matches with the local map.
  std::vector<int> matched;
  if (auto T = RansacAgainst(frame, candidates, &matched)) {
    refine_and_keep(*T, std::move(matched), TrackingState::kRecovered);
  }
  if (r->inliers < config_.min_inliers) {
    r->T_world_camera.reset();
    r->point_of_keypoint.assign(frame.size(), -1);
  }
}

bool Tracker::NeedKeyframe(const FeatureFrame& frame, const TrackResult& result,
                           const SlamMap& map) const {
  if (!result.T_world_camera || result.reference_keyframe < 0) return false;
  int tracked_close = 0, untracked_close = 0;
  for (size_t k = 0; k < frame.size(); ++k) {
    const double z = frame.keypoints[k].depth_m;
    if (z <= 0 || z > config_.keyframe_close_depth_m) continue;
    (result.point_of_keypoint[k] >= 0 ? tracked_close : untracked_close)++;
  }
  if (tracked_close < config_.keyframe_min_tracked_close &&
      untracked_close > config_.keyframe_untracked_close)
    return true;
  const Keyframe& ref = map.keyframes()[static_cast<size_t>(result.reference_keyframe)];
  // As ORB-SLAM: the reference's points that several keyframes confirm (a new keyframe's own
  // fresh points would otherwise demand a keyframe every frame).
  const int ref_points = map.TrackedPoints(ref.id, map.keyframes().size() > 2 ? 3 : 2);
  const Eigen::Isometry3d& T = *result.T_world_camera;
  return result.state == TrackingState::kRelocalised ||
         result.inliers < config_.keyframe_tracked_ratio * ref_points ||
         result.inliers < config_.keyframe_min_inliers ||
         frames_since_keyframe_ + 1 >= config_.keyframe_max_frames ||
         (T.translation() - ref.T_world_camera.translation()).norm() >
             config_.keyframe_min_translation_m ||
         RotationDeg(T, ref.T_world_camera) > config_.keyframe_min_rotation_deg;
}

TrackResult Tracker::Track(const FeatureFrame& frame, double timestamp, const SlamMap& map) {
  TrackResult r;
  r.point_of_keypoint.assign(frame.size(), -1);
  if (map.keyframes().empty()) {
    r.state = TrackingState::kNotInitialised;
    const int with_depth =
        static_cast<int>(std::count_if(frame.keypoints.begin(), frame.keypoints.end(),
                                       [](const Keypoint& k) { return k.depth_m > 0; }));
    r.new_keyframe = with_depth >= config_.min_keypoints_to_start;
    if (r.new_keyframe) r.T_world_camera = initial_T_world_camera;
    Remember(r, timestamp);
    return r;
  }
  const std::vector<MatchCandidate> candidates = LocalMapCandidates(map);
  r.reference_keyframe = reference_keyframe_;
  if (const auto pred = PredictPose(timestamp)) TrackLocalMap(frame, map, candidates, *pred, &r);
  if (!r.T_world_camera) {
    int kf = -1;
    if (auto T = Relocalise(frame, map, &r.point_of_keypoint, &kf)) {
      r.T_world_camera = T;
      r.state = TrackingState::kRelocalised;
      r.reference_keyframe = kf;
      r.inliers = r.matches = CountMatched(r.point_of_keypoint);
    }
  }
  if (!r.T_world_camera) {
    r.state = TrackingState::kLost;
    r.point_of_keypoint.assign(frame.size(), -1);
  }
  r.new_keyframe = NeedKeyframe(frame, r, map);
  Remember(r, timestamp);
  return r;
}

void Tracker::Remember(const TrackResult& result, double timestamp) {
  ++frames_since_keyframe_;
  if (!result.T_world_camera) {
    lost_ = !last_T_world_camera_ ? false : true;
    velocity_.reset();
    return;
  }
  if (result.reference_keyframe >= 0) reference_keyframe_ = result.reference_keyframe;
  if (last_T_world_camera_ && !lost_ &&
      std::abs(timestamp - last_timestamp_) <= config_.max_time_gap_s)
    velocity_ = last_T_world_camera_->inverse() * *result.T_world_camera;
  else
    velocity_.reset();
  last_T_world_camera_ = result.T_world_camera;
  last_timestamp_ = timestamp;
  lost_ = false;
}

void Tracker::OnKeyframe(int keyframe_id) {
  reference_keyframe_ = keyframe_id;
  frames_since_keyframe_ = 0;
}

void Tracker::OnKeyframeMoved(int keyframe_id, const Eigen::Isometry3d& old_T_world_camera,
                              const Eigen::Isometry3d& new_T_world_camera) {
  if (keyframe_id != reference_keyframe_ || !last_T_world_camera_) return;
  last_T_world_camera_ = new_T_world_camera * old_T_world_camera.inverse() * *last_T_world_camera_;
}

}  // namespace strux::slam
