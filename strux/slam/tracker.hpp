#pragma once
/// \file tracker.hpp
/// Tracking: the camera pose of every frame against the local map (ORB-SLAM's RGB-D tracking).
/// Per frame: predict the pose with a constant-velocity model, match the points of the local
/// map (the reference keyframe and its covisible keyframes) by projection, refine the pose on
/// their reprojection and depth residuals with outlier rejection (motion-only optimisation), and
/// decide whether the frame becomes a keyframe. The search radius widens only when the narrow
/// search gives no pose (too few matches, or too few inliers after refinement): in repeated
/// texture a wide search trades correct matches for look-alikes that can agree on a wrong pose.
/// When the prediction fails (a jump, a fast turn), the pose is recovered by 3D-3D RANSAC on
/// descriptor matches with the local map; when that fails the state is `lost`, and each later
/// frame is relocalised against past keyframes.
/// Single-threaded; the caller holds the map's lock during Track.

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "strux/geometry/sensor.hpp"
#include "strux/slam/keypoint_noise.hpp"
#include "strux/slam/matching.hpp"
#include "strux/slam/optimizer.hpp"
#include "strux/slam/rigid_ransac.hpp"
#include "strux/slam/slam_map.hpp"

namespace strux::slam {

/// Tracking state of a frame.
enum class TrackingState {
  kNotInitialised,  ///< No map yet (the frame had too few keypoints with depth to start one).
  kOk,              ///< Tracked against the local map.
  kRecovered,       ///< Prediction failed; pose recovered by RANSAC against the local map.
  kRelocalised,     ///< Was lost; pose found against a past keyframe.
  kLost,            ///< No pose.
};

/// Name of a state ("not_initialised", "ok", "recovered", "relocalised", "lost").
const char* TrackingStateName(TrackingState state);
/// Inverse of TrackingStateName; std::nullopt for an unknown name.
std::optional<TrackingState> TrackingStateFromName(const std::string& name);

/// Configuration of the tracker.
struct TrackerConfig {
  MatchConfig match;                     ///< Local-map search around the predicted projection.
  double wide_radius_factor = 3.0;       ///< Second search, radius times this, when the first
                                         ///< gives no pose.
  RigidRansacConfig ransac;              ///< Recovery and relocalisation.
  KeypointNoiseConfig noise;             ///< Keypoint pixel and depth noise.
  int min_keypoints_to_start = 300;      ///< Keypoints with depth needed to start the map.
  int min_matches = 30;                  ///< A search with fewer matches is not refined (the
                                         ///< next one runs: wide search, then recovery).
  int min_inliers = 25;                  ///< Fewer inliers after refinement: not tracked.
  int local_keyframes = 12;              ///< Covisible keyframes whose points form the local map.
  double max_time_gap_s = 0.5;           ///< A larger gap resets the constant-velocity model, s.
  int relocalisation_keyframes = 40;     ///< Past keyframes tried per lost frame (most recent
                                         ///< and evenly spread over the rest).
  double keyframe_tracked_ratio = 0.75;  ///< New keyframe when tracked points fall below this
                                         ///< fraction of the reference keyframe's ...
  int keyframe_min_inliers = 50;         ///< ... or below this many ...
  int keyframe_max_frames = 10;          ///< ... or this many frames after the last keyframe.
  double keyframe_min_translation_m = 0.25;  ///< ... or moved this far from it, metres ...
  double keyframe_min_rotation_deg = 15.0;   ///< ... or turned this far, degrees, ...
  double keyframe_close_depth_m = 3.0;       ///< ... or fewer than keyframe_min_tracked_close
  int keyframe_min_tracked_close = 100;      ///< keypoints closer than this are tracked while
  int keyframe_untracked_close = 70;         ///< this many close ones are not (ORB-SLAM RGB-D).
  BaConfig motion_only;                      ///< Optimiser settings of the motion-only refinement.

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;

  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("match", self.match);
    v("wide_radius_factor", self.wide_radius_factor);
    v("ransac", self.ransac);
    v("noise", self.noise);
    v("min_keypoints_to_start", self.min_keypoints_to_start);
    v("min_matches", self.min_matches);
    v("min_inliers", self.min_inliers);
    v("local_keyframes", self.local_keyframes);
    v("max_time_gap_s", self.max_time_gap_s);
    v("relocalisation_keyframes", self.relocalisation_keyframes);
    v("keyframe_tracked_ratio", self.keyframe_tracked_ratio);
    v("keyframe_min_inliers", self.keyframe_min_inliers);
    v("keyframe_max_frames", self.keyframe_max_frames);
    v("keyframe_min_translation_m", self.keyframe_min_translation_m);
    v("keyframe_min_rotation_deg", self.keyframe_min_rotation_deg);
    v("keyframe_close_depth_m", self.keyframe_close_depth_m);
    v("keyframe_min_tracked_close", self.keyframe_min_tracked_close);
    v("keyframe_untracked_close", self.keyframe_untracked_close);
    v("motion_only", self.motion_only);
  }
};

/// The outcome of tracking one frame.
struct TrackResult {
  TrackingState state = TrackingState::kLost;       ///< See TrackingState.
  std::optional<Eigen::Isometry3d> T_world_camera;  ///< Camera to world, when tracked.
  int matches = 0;                                  ///< Map points matched before refinement.
  int inliers = 0;                                  ///< Matches kept by the refinement.
  bool new_keyframe = false;                        ///< The frame should become a keyframe.
  int reference_keyframe = -1;         ///< Keyframe whose local map it was tracked against.
  std::vector<int> point_of_keypoint;  ///< Map point id per keypoint (inliers), -1 otherwise.
};

/// Frame-to-local-map tracking (see the file comment).
class Tracker {
 public:
  /// Validates `config` (std::invalid_argument).
  Tracker(TrackerConfig config, SensorConfig sensor);

  /// Tracks `frame` (timestamp in seconds) against `map`. With an empty map, the result is
  /// kNotInitialised and new_keyframe is set when the frame can start the map (the caller adds
  /// it as the first keyframe at `initial_T_world_camera`, the world origin by default).
  TrackResult Track(const FeatureFrame& frame, double timestamp, const SlamMap& map);

  /// Tells the tracker that the frame it last tracked became keyframe `keyframe_id`.
  void OnKeyframe(int keyframe_id);
  /// Tells the tracker that the local mapper moved keyframe `keyframe_id` (its reference) to
  /// T_world_camera, so that the next prediction starts from the corrected pose.
  void OnKeyframeMoved(int keyframe_id, const Eigen::Isometry3d& old_T_world_camera,
                       const Eigen::Isometry3d& new_T_world_camera);

  /// Pose given to the first keyframe (default: identity, the SLAM's own world frame).
  Eigen::Isometry3d initial_T_world_camera = Eigen::Isometry3d::Identity();

 private:
  std::optional<Eigen::Isometry3d> PredictPose(double timestamp) const;
  std::vector<MatchCandidate> LocalMapCandidates(const SlamMap& map) const;
  /// Narrow search, wide search, RANSAC recovery, until one gives min_inliers (fills `r`;
  /// leaves r->T_world_camera empty when none does).
  void TrackLocalMap(const FeatureFrame& frame, const SlamMap& map,
                     const std::vector<MatchCandidate>& candidates,
                     const Eigen::Isometry3d& T_world_pred, TrackResult* r) const;
  int RefinePose(const FeatureFrame& frame, const SlamMap& map, Eigen::Isometry3d* T_world_camera,
                 std::vector<int>* point_of_keypoint) const;
  std::optional<Eigen::Isometry3d> RansacAgainst(const FeatureFrame& frame,
                                                 const std::vector<MatchCandidate>& candidates,
                                                 std::vector<int>* point_of_keypoint) const;
  std::optional<Eigen::Isometry3d> Relocalise(const FeatureFrame& frame, const SlamMap& map,
                                              std::vector<int>* point_of_keypoint,
                                              int* keyframe) const;
  bool NeedKeyframe(const FeatureFrame& frame, const TrackResult& result, const SlamMap& map) const;
  void Remember(const TrackResult& result, double timestamp);

  TrackerConfig config_;
  SensorConfig sensor_;
  bool lost_ = false;
  std::optional<Eigen::Isometry3d> last_T_world_camera_;
  std::optional<Eigen::Isometry3d> velocity_;  ///< T_last_previous: previous to last camera.
  double last_timestamp_ = 0.0;
  int reference_keyframe_ = -1;
  int frames_since_keyframe_ = 0;
};

}  // namespace strux::slam
