#pragma once
/// \file building_map.hpp
/// The building map over a sequence (the paper's second contribution, mapping::ComponentMap),
/// fed with the per-frame pipeline's results, and the 3D scene graph built from it on demand:
/// rooms, corridors and doors from the layout of the walls (rooms::DetectLayout, with its
/// room-aware validation), then storeys and the edges of all layers
/// (scene_graph::BuildSceneGraph).

#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "strux/geometry/sensor.hpp"
#include "strux/mapping/component_map.hpp"
#include "strux/pipeline/map_config.hpp"
#include "strux/pipeline/pipeline.hpp"
#include "strux/scene_graph/scene_graph.hpp"

namespace strux::pipeline {

/// The map of one sequence. Single-threaded: call Add in frame order from one thread.
class BuildingMap {
 public:
  /// Validates `config` (std::invalid_argument). `up_world`: unit up of the world frame of the
  /// poses when known (minus the dataset's gravity); std::nullopt takes each frame's up.
  BuildingMap(const MapConfig& config, const SensorConfig& sensor,
              std::optional<Eigen::Vector3d> up_world);

  /// Adds one frame's result. Frames without a pose are counted and not mapped. Returns, per
  /// component of `result`, the id of the map component it created or grew (-1: none, or an
  /// unposed frame); ids may later be merged away (map().Resolve).
  std::vector<int> Add(const RgbdFrame& frame, const FrameResult& result);

  /// The scene graph of the map so far: a final re-association pass, the layout from the
  /// reliable components and the keyframe path, and the graph. May be called repeatedly.
  scene_graph::SceneGraph BuildGraph();

  /// The components pass map::ComponentMap's evidence filter but are not yet room-validated.
  const mapping::ComponentMap& map() const { return map_; }
  /// Poses of the mapped frames, thinned to one per `kTrajectoryStepM` of motion (the viewer's
  /// trajectory line; bounded by the path length, not the frame count).
  const std::vector<Eigen::Isometry3d>& trajectory() const { return trajectory_; }
  size_t frames_mapped() const { return frames_mapped_; }    ///< Posed frames added.
  size_t frames_unposed() const { return frames_unposed_; }  ///< Frames without a pose.
  /// Wall-clock time of each Add of a posed frame (observations + association), milliseconds.
  const std::vector<double>& add_ms() const { return add_ms_; }

  static constexpr double kTrajectoryStepM = 0.05;  ///< Thinning of trajectory(), metres.

 private:
  MapConfig config_;
  SensorConfig sensor_;
  std::optional<Eigen::Vector3d> up_world_;
  mapping::ComponentMap map_;
  std::vector<Eigen::Isometry3d> trajectory_;
  size_t frames_mapped_ = 0;
  size_t frames_unposed_ = 0;
  std::vector<double> add_ms_;
};

}  // namespace strux::pipeline
