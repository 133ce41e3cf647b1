#pragma once
/// \file loop_closer.hpp
/// Loop closure: each new keyframe is looked up in the place index among keyframes that are
/// old and not covisible with it; a candidate is verified geometrically (descriptor matches
/// with the candidate's map points, 3D-3D RANSAC), and a verified loop corrects the keyframe
/// poses by a pose-graph optimisation (consecutive and covisible keyframes as relative-pose
/// edges, the loop as one more edge), moving each map point with the keyframe that created it.
/// The global bundle adjustment at the end then refines poses, points and planes together.
/// Single-threaded steps; the runtime runs them on the mapping thread.

#include <Eigen/Geometry>
#include <optional>

#include "strux/geometry/sensor.hpp"
#include "strux/slam/matching.hpp"
#include "strux/slam/optimizer.hpp"
#include "strux/slam/place_index.hpp"
#include "strux/slam/rigid_ransac.hpp"
#include "strux/slam/slam_map.hpp"

namespace strux::slam {

/// Configuration of loop closing.
struct LoopClosingConfig {
  bool enabled = true;              ///< Detect and close loops.
  PlaceIndexConfig index;           ///< Place recognition.
  int min_keyframe_gap = 15;        ///< Candidates are at least this many keyframes older.
  double min_relative_score = 0.8;  ///< Candidate score / best covisible neighbour's score.
  int candidates = 3;               ///< Candidates verified per keyframe.
  int min_inliers = 60;             ///< RANSAC inliers that accept a loop.
  MatchConfig match;                ///< Descriptor matching for the verification.
  RigidRansacConfig ransac;         ///< Verification RANSAC.
  double edge_sigma_m = 0.01;       ///< Pose-graph edge noise, translation, metres.
  double edge_sigma_deg = 0.3;      ///< Pose-graph edge noise, rotation, degrees.
  int covisible_edges = 5;          ///< Covisible keyframes linked to each keyframe.
  BaConfig pose_graph;              ///< Optimiser settings of the pose graph.

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("enabled", self.enabled);
    v("index", self.index);
    v("min_keyframe_gap", self.min_keyframe_gap);
    v("min_relative_score", self.min_relative_score);
    v("candidates", self.candidates);
    v("min_inliers", self.min_inliers);
    v("match", self.match);
    v("ransac", self.ransac);
    v("edge_sigma_m", self.edge_sigma_m);
    v("edge_sigma_deg", self.edge_sigma_deg);
    v("covisible_edges", self.covisible_edges);
    v("pose_graph", self.pose_graph);
  }
};

/// A verified loop.
struct Loop {
  int current = -1;  ///< The new keyframe.
  int loop = -1;     ///< The old keyframe it sees again.
  Eigen::Isometry3d T_world_current = Eigen::Isometry3d::Identity();  ///< The new keyframe's
                                                                      ///< pose in the old map.
  int inliers = 0;                                                    ///< RANSAC inliers.
};

/// Loop closing steps (see the file comment).
class LoopCloser {
 public:
  /// Validates `config` and `sensor` (std::invalid_argument).
  LoopCloser(LoopClosingConfig config, SensorConfig sensor);

  /// Looks for a loop of keyframe `keyframe_id` (which must be in `map`), then adds it to the
  /// index. std::nullopt when none is verified.
  std::optional<Loop> DetectAndIndex(const SlamMap& map, int keyframe_id);
  /// The pose graph that closes `loop` (keyframe 0 fixed).
  BaProblem BuildPoseGraph(const SlamMap& map, const Loop& loop) const;
  /// Moves keyframes to the pose graph's result and every point with its creating keyframe.
  /// Returns the keyframes moved.
  int ApplyPoseGraph(SlamMap& map, const BaResult& result) const;

  const LoopClosingConfig& config() const { return config_; }

 private:
  std::optional<Loop> Verify(const SlamMap& map, int keyframe_id, int candidate) const;

  LoopClosingConfig config_;
  SensorConfig sensor_;
  PlaceIndex index_;
};

}  // namespace strux::slam
