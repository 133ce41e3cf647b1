#pragma once
/// \file slam_runtime.hpp
/// The RGB-D keyframe SLAM as a system (the paper's third contribution): tracking on the
/// caller's thread, local mapping on its own thread (or inline, for deterministic tests), the
/// per-frame pipeline's building components on every keyframe, associated across frames by the
/// building map (mapping::ComponentMap, on the SLAM's own poses) into plane landmarks that the
/// bundle adjustments constrain. Threads live here, never in strux/slam.
///
/// Per frame (Step): extract features -> track against the local map -> when the tracker asks
/// for a keyframe, hand it to local mapping. Per keyframe (the mapping thread): building
/// components -> association (plane landmark ids) -> insert the keyframe and its points ->
/// local bundle adjustment -> write back, cull. At the end (Finish): drain, an optional global
/// bundle adjustment, and the trajectory of every tracked frame relative to its (optimised)
/// reference keyframe.

#include <Eigen/Geometry>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "strux/geometry/frame.hpp"
#include "strux/geometry/sensor.hpp"
#include "strux/pipeline/building_map.hpp"
#include "strux/pipeline/map_config.hpp"
#include "strux/pipeline/pipeline.hpp"
#include "strux/slam/local_mapper.hpp"
#include "strux/slam/loop_closer.hpp"
#include "strux/slam/slam_map.hpp"
#include "strux/slam/tracker.hpp"

namespace strux::pipeline {

/// Configuration of the SLAM (YAML section `slam:`).
struct SlamConfig {
  slam::TrackerConfig tracking;            ///< Tracking.
  slam::LocalMappingConfig local_mapping;  ///< Local mapping, its bundle adjustment and the
                                           ///< building-component constraints.
  slam::LoopClosingConfig loop_closing;    ///< Place recognition and pose-graph correction.
  bool global_bundle_adjustment = true;    ///< A global bundle adjustment at the end.
  int global_ba_iterations = 15;           ///< Its iteration limit.
  int max_queued_keyframes = 3;            ///< Tracking skips keyframes while this many wait.

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;

  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("tracking", self.tracking);
    v("local_mapping", self.local_mapping);
    v("loop_closing", self.loop_closing);
    v("global_bundle_adjustment", self.global_bundle_adjustment);
    v("global_ba_iterations", self.global_ba_iterations);
    v("max_queued_keyframes", self.max_queued_keyframes);
  }
};

/// What happened to one frame.
struct SlamFrameReport {
  size_t frame_index = 0;                                  ///< RgbdFrame::index.
  double timestamp = 0.0;                                  ///< Seconds.
  slam::TrackingState state = slam::TrackingState::kLost;  ///< Tracking state.
  int keypoints = 0;                                       ///< Features extracted.
  int matches = 0;                                         ///< Map points matched.
  int inliers = 0;                                         ///< Matches kept by the pose refinement.
  bool keyframe = false;                                   ///< Became a keyframe.
  double features_ms = 0;                                  ///< Feature extraction, milliseconds.
  double tracking_ms = 0;                                  ///< Tracking, milliseconds.
  std::optional<Eigen::Isometry3d> T_world_camera;         ///< Pose at tracking time, when tracked.
};

/// One entry of the final trajectory.
struct SlamPose {
  size_t frame_index = 0;                                            ///< RgbdFrame::index.
  double timestamp = 0.0;                                            ///< Seconds.
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();  ///< Camera to world.
};

/// Timing of local mapping, per keyframe.
struct SlamMappingStats {
  int keyframes = 0;                                ///< Keyframes processed.
  std::vector<double> components_ms;                ///< Building components + association.
  std::vector<double> ba_ms;                        ///< Local bundle adjustment solve.
  double global_ba_ms = 0.0;                        ///< Global bundle adjustment, when run.
  int plane_landmarks = 0;                          ///< Plane landmarks in the map.
  int loops = 0;                                    ///< Loops closed.
  std::vector<std::pair<int, int>> loop_keyframes;  ///< (new, old) keyframe of each loop.
};

/// The SLAM system (see the file comment).
class SlamRuntime {
 public:
  /// Features of a frame (the app injects backends/orb).
  using FeatureFn = std::function<slam::FeatureFrame(const RgbdFrame&)>;
  /// Building components of a posed frame (the app injects the pipeline and its segmenter);
  /// empty function: no components, no plane landmarks.
  using ComponentsFn = std::function<FrameResult(const RgbdFrame&)>;

  /// Validates `config` (std::invalid_argument). `threaded`: local mapping on its own thread;
  /// otherwise inline, and the solvers' wall-time limits (`max_solver_time_s`) are lifted so
  /// that every run gives the same result.
  SlamRuntime(SlamConfig config, const SensorConfig& sensor, const MapConfig& map_config,
              FeatureFn features, ComponentsFn components, bool threaded);
  ~SlamRuntime();
  SlamRuntime(const SlamRuntime&) = delete;
  SlamRuntime& operator=(const SlamRuntime&) = delete;

  /// Processes one frame (in sequence order).
  SlamFrameReport Step(const RgbdFrame& frame);
  /// Ends the sequence: waits for local mapping, runs the global bundle adjustment.
  void Finish();
  /// The trajectory of every tracked frame, in frame order (call after Finish).
  std::vector<SlamPose> Trajectory() const;
  /// Keyframes (call after Finish).
  const slam::SlamMap& map() const { return map_; }
  const SlamMappingStats& mapping_stats() const { return stats_; }
  /// Unit up in the SLAM's world frame as the keyframes' components estimate it, if any.
  std::optional<Eigen::Vector3d> UpWorld() const;

 private:
  struct Job;
  struct TrackedFrame {
    size_t frame_index = 0;
    double timestamp = 0.0;
    int reference_keyframe = -1;  ///< Keyframe it was tracked against, -1: none.
    int job = -1;                 ///< Its own keyframe job, when it became a keyframe.
    Eigen::Isometry3d T_ref_camera = Eigen::Isometry3d::Identity();    ///< Relative to the ref.
    Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();  ///< At tracking time.
  };

  void ApplyMapperFeedback();
  void Enqueue(Job job);
  void MappingLoop();
  void ProcessJob(Job& job);
  void CloseLoop(int keyframe_id);
  void NoteMoved(const slam::BaResult& result);
  std::vector<slam::PlaneSighting> Sightings(const FrameResult& result,
                                             const std::vector<int>& ids) const;
  void Associate(const Job& job, slam::Keyframe* keyframe);
  void NoteUp(const FrameResult& result, const Eigen::Isometry3d& T_world_camera);
  std::optional<Eigen::Vector3d> UpWorldLocked() const;  ///< UpWorld; map_mutex_ held.

  SlamConfig config_;
  SensorConfig sensor_;
  FeatureFn features_;
  ComponentsFn components_;
  bool threaded_;
  slam::Tracker tracker_;
  slam::LocalMapper mapper_;
  slam::LoopCloser closer_;
  BuildingMap building_map_;
  slam::SlamMap map_;
  SlamMappingStats stats_;
  std::vector<TrackedFrame> frames_;
  std::vector<int> keyframe_of_job_;  ///< Keyframe id per enqueued job (-1 until inserted).
  Eigen::Vector3d up_sum_ = Eigen::Vector3d::Zero();
  int up_count_ = 0;

  mutable std::mutex map_mutex_;  ///< Guards map_, stats_, up_*, feedback_.
  std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<Job> queue_;
  bool stopping_ = false;
  bool busy_ = false;
  struct Feedback {
    int latest_keyframe = -1;
    std::vector<std::pair<int, std::pair<Eigen::Isometry3d, Eigen::Isometry3d>>> moved;
  } feedback_;
  std::thread mapping_thread_;
};

}  // namespace strux::pipeline
