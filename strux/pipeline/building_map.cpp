#include "strux/pipeline/building_map.hpp"

#include <chrono>

#include "strux/pipeline/map_observations.hpp"
#include "strux/rooms/room_detection.hpp"

namespace strux::pipeline {

BuildingMap::BuildingMap(const MapConfig& config, const SensorConfig& sensor,
                         std::optional<Eigen::Vector3d> up_world)
    : config_(config),
      sensor_(sensor),
      up_world_(up_world),
      map_((config.Validate(), config.components)) {
  if (up_world_) {
    if (!(up_world_->norm() > 0.0) || !up_world_->allFinite())
      throw std::invalid_argument("BuildingMap: up_world must be a finite non-zero vector");
    up_world_ = up_world_->normalized();
  }
}

std::vector<int> BuildingMap::Add(const RgbdFrame& frame, const FrameResult& result) {
  std::vector<int> id_of_component(result.components.size(), -1);
  if (!result.T_world_camera) {
    ++frames_unposed_;
    return id_of_component;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const auto obs = MakeFrameObservations(frame, result, sensor_, up_world_, config_.observations);
  const std::vector<int> ids = map_.Update(*obs);
  for (size_t o = 0; o < ids.size() && o < obs->observations.size(); ++o) {
    const int c = obs->observations[o].frame_component;
    if (c >= 0 && static_cast<size_t>(c) < id_of_component.size()) id_of_component[c] = ids[o];
  }
  add_ms_.push_back(
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  ++frames_mapped_;
  const Eigen::Isometry3d& T = *result.T_world_camera;
  if (trajectory_.empty() ||
      (trajectory_.back().translation() - T.translation()).norm() >= kTrajectoryStepM)
    trajectory_.push_back(T);
  return id_of_component;
}

scene_graph::SceneGraph BuildingMap::BuildGraph() {
  map_.Finish();
  const std::vector<mapping::MapComponent> reliable = map_.ReliableComponents();
  std::vector<Eigen::Vector3d> path;
  for (const mapping::Keyframe& k : map_.keyframes())
    path.push_back(k.T_world_camera.translation());
  const Eigen::Vector3d up = up_world_ ? *up_world_ : map_.up_world();
  mapping::Layout layout = rooms::DetectLayout(reliable, path, up, config_.rooms);
  return scene_graph::BuildSceneGraph(reliable, std::move(layout), map_.keyframes(), up,
                                      config_.scene_graph);
}

}  // namespace strux::pipeline
